//! The flight-loop API: estimator, controller and actuator limits behind one
//! call per control period, as firmware runs them (and as the simulator
//! does: the f64 loop of `examples/firmware_loop.rs` reproduces `hsmc run`
//! byte for byte).
//!
//! ```
//! use hsmc_core::flight::{FlightConfig, FlightController, Measurement};
//! use hsmc_core::reference::RefSample;
//! use hsmc_core::State;
//!
//! let mut fc = FlightController::<f32>::new(&FlightConfig::default()).unwrap();
//! let hold = RefSample::hold([0.0, 0.0, 1.0, 0.0]).cast::<f32>();
//! let cmd = fc.step(&Measurement::full(State::zeros()), &hold, 0.01);
//! assert!(cmd.fz > 0.0 && cmd.rotor_speed.iter().all(|w| w.is_finite()));
//! let bad = Measurement::full(State::from_element(f32::NAN));
//! let cmd = fc.step(&bad, &hold, 0.01); // skipped and counted, never fused
//! assert!(cmd.measurement_rejected && fc.counters().skipped_channels == 12);
//! ```
//!
//! No allocation, no panic: every input is accepted. A non-finite
//! measurement channel is dropped before the update and counted; a
//! non-finite or non-positive `dt` skips the prediction; a non-finite
//! reference is replaced by the last finite one; an update that would leave
//! the estimate or covariance non-finite is undone; a non-finite command is
//! replaced by the last applied one. Each is counted in [`Counters`].

use crate::controllers::{
    AnyController, ControlOutput, Controller, ControllerGains, ControllerKind, GainError,
};
use crate::ekf::{ChannelMask, Ekf, EkfConfig, ALL_CHANNELS};
pub use crate::estimator::UpdateStatus;
use crate::estimator::{Estimator, FilterInput, FilterStep, Filtered};
use crate::math::all_finite;
use crate::mixer::ActuatorOutput;
use crate::params::{RotorParams, VehicleParams};
use crate::period::{period, Actuators, LastFiniteReference, ReplaceNonFinite};
use crate::real::Real;
use crate::reference::RefSample;
use crate::{Input, State};
use nalgebra::SimdValue;

/// Everything a [`FlightController`] is built from (in f64, as configured;
/// rounded once for an f32 controller).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FlightConfig {
    pub controller: ControllerKind,
    pub gains: ControllerGains,
    /// The vehicle the EKF and the controller model (and whose Fz limits
    /// the actuator stage applies).
    pub vehicle: VehicleParams,
    pub rotors: RotorParams,
    pub ekf: EkfConfig,
    /// Control period the controllers are built for (s); the integrators
    /// and differences inside the controllers use it.
    pub ts: f64,
    /// Innovation-gate thresholds by degrees of freedom (index 1..=12), or
    /// `None` for no gate (the chi-square quantiles need `std`; hsmc-sim's
    /// `Config::flight_config` computes them from `ekf.gate_probability`).
    pub gate: Option<[f64; 13]>,
    /// Initial estimate x̂0.
    pub initial_estimate: [f64; 12],
}

impl Default for FlightConfig {
    /// AHSMC-EKF with the paper's gains and filter, 100 Hz, no gate.
    fn default() -> Self {
        Self {
            controller: ControllerKind::Ahsmc,
            gains: ControllerGains::default(),
            vehicle: VehicleParams::default(),
            rotors: RotorParams::default(),
            ekf: EkfConfig::default(),
            ts: 0.01,
            gate: None,
            initial_estimate: [0.0; 12],
        }
    }
}

/// Why a configuration was refused.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FlightError {
    /// A controller gain (section, error).
    Gains(&'static str, GainError),
    /// `ts` must be finite and in (0, 1] s.
    Period(f64),
    /// A vehicle, rotor or filter parameter (name) is not finite or out of range.
    Parameter(&'static str),
}

impl core::fmt::Display for FlightError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            FlightError::Gains(section, e) => write!(f, "controllers.{section}.{}: {e}", e.path()),
            FlightError::Period(ts) => write!(f, "ts: must be in (0, 1] s (got {ts})"),
            FlightError::Parameter(name) => write!(f, "{name}: must be finite and in range"),
        }
    }
}

/// One control period's measurement: the first `dim()` components of the
/// measurement model, and which of them arrived (bit i = state component i).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Measurement<T: Real = f64> {
    pub values: State<T>,
    pub channels: ChannelMask,
}

impl<T: Real> Measurement<T> {
    /// Every channel present.
    pub fn full(values: State<T>) -> Self {
        Self {
            values,
            channels: ALL_CHANNELS,
        }
    }
}

/// The output of one [`FlightController::step`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Command<T: Real = f64> {
    /// Total thrust after the Fz limits (N).
    pub fz: T,
    /// Body torques [C1, C2, C3] (N·m).
    pub torque: [T; 3],
    /// Rotor speeds through the inverse mixer (rad/s; negative where w² < 0
    /// would be needed).
    pub rotor_speed: [T; 4],
    /// The thrust was clamped or a rotor speed is outside its limits.
    pub saturated: bool,
    /// Some of this period's measurement was not fused (non-finite channel,
    /// innovation gate, filter error).
    pub measurement_rejected: bool,
}

impl<T: Real + SimdValue<SimdBool = bool>> Command<T> {
    /// The command of the actuator stage's output `act`.
    pub fn of(act: &ActuatorOutput<T>, measurement_rejected: bool) -> Self {
        Command {
            fz: act.u[0],
            torque: [act.u[1], act.u[2], act.u[3]],
            rotor_speed: act.w,
            saturated: act.thrust_clamped || act.rotor_saturated,
            measurement_rejected,
        }
    }
}

/// Counts of everything the controller refused or repaired since `new` or
/// `reset`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Counters {
    pub steps: u64,
    /// Measurement channels dropped because they were NaN or infinite.
    pub skipped_channels: u64,
    /// Updates the innovation gate rejected.
    pub gate_rejections: u64,
    /// Updates the filter refused (innovation covariance not positive definite).
    pub filter_errors: u64,
    /// Steps whose prediction or update was undone (non-finite estimate).
    pub estimate_restored: u64,
    /// Steps with a non-finite, zero or negative `dt` (no prediction).
    pub invalid_dt: u64,
    /// Steps with a non-finite reference (the last finite one used).
    pub invalid_reference: u64,
    /// Commands or rotor speeds that came out non-finite, replaced by the
    /// last applied command (hover thrust before the first).
    pub invalid_commands: u64,
}

/// The estimator, the controller and the actuator stage of one vehicle.
#[derive(Clone, Debug)]
pub struct FlightController<T: Real = f64> {
    /// The simulator's estimator stage in the correct filter order with no
    /// delay: it predicts with the last applied input.
    estimator: Estimator<T, 1>,
    controller: AnyController<T>,
    limits: Actuators<T>,
    ekf_config: EkfConfig,
    gate: Option<[T; 13]>,
    reference: LastFiniteReference<T>,
    guard: ReplaceNonFinite<T>,
    output: ControlOutput<T>,
    actuators: ActuatorOutput<T>,
    nis: T,
    status: UpdateStatus,
    counters: Counters,
}

impl<T: Real + SimdValue<SimdBool = bool>> FlightController<T> {
    /// A controller in its initial state; the configuration is checked.
    pub fn new(cfg: &FlightConfig) -> Result<Self, FlightError> {
        if !(cfg.ts.is_finite() && cfg.ts > 0.0 && cfg.ts <= 1.0) {
            return Err(FlightError::Period(cfg.ts));
        }
        cfg.gains
            .validate()
            .map_err(|(s, e)| FlightError::Gains(s, e))?;
        check_parameters(cfg)?;
        let vehicle = cfg.vehicle.cast::<T>();
        let initial_estimate = State::from(cfg.initial_estimate.map(T::lit));
        let gate = cfg.gate.map(|g| g.map(T::lit));
        let limits = Actuators {
            vehicle,
            rotors: cfg.rotors.cast::<T>(),
        };
        Ok(Self {
            estimator: initial_estimator(&vehicle, &cfg.ekf, &initial_estimate, gate),
            controller: AnyController::new(cfg.controller, &cfg.gains, &vehicle, T::lit(cfg.ts)),
            limits,
            ekf_config: cfg.ekf,
            gate,
            reference: LastFiniteReference::default(),
            guard: ReplaceNonFinite::new(),
            output: ControlOutput::default(),
            actuators: limits.apply(&Input::zeros()),
            nis: T::zero(),
            status: UpdateStatus::Updated,
            counters: Counters::default(),
        })
    }

    /// Back to the state `new` built: estimate, covariance, controller
    /// memories, last outputs, counters.
    pub fn reset(&mut self) {
        let x0 = *self.estimator.initial();
        let vehicle = self.limits.vehicle;
        self.estimator = initial_estimator(&vehicle, &self.ekf_config, &x0, self.gate);
        self.controller.reset();
        self.reference = LastFiniteReference::default();
        self.guard = ReplaceNonFinite::new();
        self.output = ControlOutput::default();
        self.actuators = self.limits.apply(&Input::zeros());
        self.nis = T::zero();
        self.status = UpdateStatus::Updated;
        self.counters = Counters::default();
    }

    /// One control period: predict over `dt` with the input applied since
    /// the last step, fuse `y`, control from the estimate towards `r`,
    /// apply the thrust and rotor limits.
    pub fn step(&mut self, y: &Measurement<T>, r: &RefSample<T>, dt: T) -> Command<T> {
        self.counters.steps += 1;
        let r = self.reference.pass(r);
        let mut step = GuardedFilter {
            dt,
            y,
            counters: &mut self.counters,
            nis: self.nis,
            status: self.status,
            rejected: false,
        };
        let mut stage = Filtered {
            estimator: &mut self.estimator,
            step: &mut step,
        };
        let Ok(p) = period(
            &mut stage,
            &mut self.controller,
            &mut self.guard,
            &self.limits,
            &r,
        );
        let rejected = step.rejected;
        (self.nis, self.status) = (step.nis, step.status);
        self.counters.invalid_reference = self.reference.replaced;
        self.counters.invalid_commands = self.guard.replaced;
        self.output = p.control;
        self.actuators = p.actuators;
        Command::of(&p.actuators, rejected)
    }

    /// The a posteriori estimate of the last step (the one the controller used).
    pub fn estimate(&self) -> &State<T> {
        &self.estimator.ekf.x
    }
    /// The filter itself (estimate, covariance).
    pub fn ekf(&self) -> &Ekf<T> {
        &self.estimator.ekf
    }
    /// The controller's full output of the last step (command before the
    /// limits, attitude reference, surfaces, Lyapunov value).
    pub fn output(&self) -> &ControlOutput<T> {
        &self.output
    }
    /// The actuator stage's output of the last step.
    pub fn actuators(&self) -> &ActuatorOutput<T> {
        &self.actuators
    }
    /// NIS of the last fused or rejected update.
    pub fn nis(&self) -> T {
        self.nis
    }
    pub fn update_status(&self) -> UpdateStatus {
        self.status
    }
    pub fn counters(&self) -> &Counters {
        &self.counters
    }
    pub fn kind(&self) -> ControllerKind {
        self.controller.kind()
    }
}

/// The flight loop's filtering of one period: predict over `dt` (skipped
/// for a bad `dt`), fuse the usable channels of `y`, and undo a prediction
/// or update that leaves the estimate or covariance non-finite; everything
/// refused is counted.
struct GuardedFilter<'a, T: Real> {
    dt: T,
    y: &'a Measurement<T>,
    counters: &'a mut Counters,
    nis: T,
    status: UpdateStatus,
    /// Some of `y` was not fused.
    rejected: bool,
}

impl<T: Real + SimdValue<SimdBool = bool>> FilterStep<T> for GuardedFilter<'_, T> {
    type Error = core::convert::Infallible;

    #[inline(always)]
    fn filter(&mut self, ekf: &mut Ekf<T>, u: Option<&Input<T>>) -> Result<(), Self::Error> {
        let (dt, y) = (self.dt, self.y);
        let counters = &mut *self.counters;
        let (x0, p0) = (ekf.x, ekf.p);
        if let Some(u) = u {
            if dt.finite() && dt.simd_gt(T::zero()) && dt.simd_le(T::one()) {
                ekf.predict(u, dt);
            } else {
                counters.invalid_dt += 1;
            }
        }
        if !estimate_finite(ekf) {
            restore(ekf, x0, p0, counters);
        }
        let skipped_before = counters.skipped_channels;
        let mask = usable_channels(ekf, y, counters);
        let (xp, pp) = (ekf.x, ekf.p);
        self.rejected = counters.skipped_channels != skipped_before;
        self.status = match ekf.update_gated(&y.values, mask) {
            Ok(g) => {
                self.nis = g.nis;
                let s = UpdateStatus::of(g.dof, g.accepted);
                if s == UpdateStatus::Rejected {
                    counters.gate_rejections += 1;
                }
                s
            }
            Err(_) => {
                counters.filter_errors += 1;
                UpdateStatus::Rejected
            }
        };
        if !estimate_finite(ekf) {
            restore(ekf, xp, pp, counters);
            self.status = UpdateStatus::Rejected;
        }
        self.rejected |= self.status == UpdateStatus::Rejected;
        Ok(())
    }
}

fn estimate_finite<T: Real>(ekf: &Ekf<T>) -> bool {
    all_finite(ekf.x.as_slice()) && all_finite(ekf.p.as_slice())
}

fn restore<T: Real>(ekf: &mut Ekf<T>, x: State<T>, p: crate::Mat12<T>, counters: &mut Counters) {
    ekf.x = x;
    ekf.p = p;
    counters.estimate_restored += 1;
}

/// The channels of `y` that arrived and are finite; the others are counted.
fn usable_channels<T: Real + SimdValue<SimdBool = bool>>(
    ekf: &Ekf<T>,
    y: &Measurement<T>,
    counters: &mut Counters,
) -> ChannelMask {
    let dim = ekf.measurement_model().dim();
    let mut mask = y.channels & (ALL_CHANNELS >> (12 - dim));
    if all_finite(&y.values.as_slice()[..dim]) {
        return mask;
    }
    for i in 0..dim {
        if mask & (1 << i) != 0 && !y.values[i].finite() {
            mask &= !(1 << i);
            counters.skipped_channels += 1;
        }
    }
    mask
}

/// The estimator at the initial estimate, with the gate if one is set.
fn initial_estimator<T: Real>(
    vehicle: &VehicleParams<T>,
    cfg: &EkfConfig,
    x0: &State<T>,
    gate: Option<[T; 13]>,
) -> Estimator<T, 1> {
    let mut ekf = Ekf::new(*vehicle, cfg, *x0);
    ekf.set_gate(gate);
    Estimator::new(ekf, FilterInput::Previous, 0)
}

fn check_parameters(cfg: &FlightConfig) -> Result<(), FlightError> {
    let v = &cfg.vehicle;
    let positive = |x: f64| x.is_finite() && x > 0.0;
    let checks: [(&'static str, bool); 10] = [
        ("vehicle.mass", positive(v.mass)),
        ("vehicle.gravity", v.gravity.is_finite()),
        ("vehicle.inertia", v.inertia.iter().all(|&i| positive(i))),
        ("vehicle.drag", v.drag.iter().all(|d| d.is_finite())),
        (
            "vehicle.fz_max",
            v.fz_max.is_finite() && v.fz_min.is_finite() && v.fz_min <= v.fz_max,
        ),
        (
            "rotors",
            positive(cfg.rotors.kt) && positive(cfg.rotors.kd) && positive(cfg.rotors.arm),
        ),
        (
            "ekf.q",
            cfg.ekf
                .q
                .iter()
                .chain(&cfg.ekf.q_cross)
                .all(|q| q.is_finite()),
        ),
        ("ekf.r", cfg.ekf.r.iter().all(|&r| positive(r))),
        (
            "ekf.p0",
            cfg.ekf.p0.iter().all(|p| p.is_finite() && *p >= 0.0),
        ),
        (
            "initial_estimate",
            cfg.initial_estimate.iter().all(|x| x.is_finite()),
        ),
    ];
    match checks.iter().find(|(_, ok)| !ok) {
        Some((name, _)) => Err(FlightError::Parameter(name)),
        None => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A covariance that is not positive definite makes the update fail:
    /// the failure is counted and the step reports the measurement rejected.
    #[test]
    fn a_filter_error_is_counted_and_rejects_the_update() {
        let mut fc = FlightController::<f64>::new(&FlightConfig::default()).unwrap();
        fc.estimator.ekf.p = -crate::Mat12::identity();
        let cmd = fc.step(
            &Measurement::full(State::zeros()),
            &RefSample::default(),
            0.01,
        );
        assert_eq!(fc.counters().filter_errors, 1);
        assert_eq!(fc.update_status(), UpdateStatus::Rejected);
        assert!(cmd.measurement_rejected);
        assert_eq!(fc.counters().gate_rejections, 0);
    }
}
