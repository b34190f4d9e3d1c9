//! The simulation loop as stages, called in this order each control period
//! by [`simulate`]:
//!
//! reference → `Sensor` → `Estimator` → controller → `Actuators` →
//! `Estimator` (published order) → log → `Plant` (private stage types of
//! this file; docs/architecture.md).
//!
//! The filter order and the estimate delay live in `Estimator` only.

use crate::config::{
    Config, DivergenceConfig, FilterInput, ReferenceDerivatives, SimulationConfig,
};
use crate::faults::{ActuatorFaults, SensorFaults, Wind};
use crate::noise::NoiseSources;
use hsmc_core::controllers::{AnyController, Controller, ControllerKind};
use hsmc_core::ekf::{ChannelMask, Ekf, EkfError, ALL_CHANNELS};
use hsmc_core::math::all_finite;
use hsmc_core::mixer::{apply_actuators, ActuatorOutput};
use hsmc_core::model::{integrate_with, Disturbance};
use hsmc_core::params::{RotorParams, VehicleParams};
use hsmc_core::reference::{RefSample, Reference};
use hsmc_core::{idx, Input, State};
use std::collections::VecDeque;

/// Everything recorded for one control step (time `t`, before integrating).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LogRow {
    pub t: f64,
    /// True state.
    pub x: State,
    /// This step's a posteriori estimate (with `estimate_delay` d the
    /// controller used the one of d steps earlier).
    pub x_hat: State,
    /// The measurement (only the first `dim` components are measured).
    pub y: State,
    pub reference: RefSample,
    /// Attitude reference [phi_r, theta_r, psi_r].
    pub attitude_ref: [f64; 3],
    /// Controller command (before limits).
    pub u_cmd: Input,
    /// Applied input.
    pub u: Input,
    /// Rotor speeds implied by the applied input (rad/s, negative = w² < 0).
    pub w: [f64; 4],
    pub thrust_clamped: bool,
    pub rotor_saturated: bool,
    /// Position-loop surfaces (HSMCs: the last is the top surface).
    pub surfaces: [f64; 5],
    pub n_surfaces: usize,
    /// Top surface and its Lyapunov value, HSMC controllers only.
    pub s_top: Option<f64>,
    pub lyapunov: Option<f64>,
    /// Normalized innovation squared of this step's update.
    pub nis: f64,
    /// NEES of the a posteriori estimate (computed when asked for).
    pub nees: Option<f64>,
    /// What the EKF did with this step's measurement.
    pub ekf_status: EkfStatus,
}

/// What the EKF did with a step's measurement.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum EkfStatus {
    /// Fused (all channels that arrived).
    #[default]
    Updated,
    /// No channel arrived (dropout, lower rate): prediction only.
    Predicted,
    /// The innovation gate rejected the update: prediction only.
    Rejected,
}

impl EkfStatus {
    /// The CSV code: 1 updated, 0 predicted only, -1 rejected by the gate.
    pub fn code(self) -> i8 {
        match self {
            EkfStatus::Updated => 1,
            EkfStatus::Predicted => 0,
            EkfStatus::Rejected => -1,
        }
    }
}

/// Why a run stopped early, and when.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("simulation diverged at t = {t:.2} s: {kind}")]
pub struct Divergence {
    pub t: f64,
    pub kind: DivergenceKind,
}

/// What made a run stop.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum DivergenceKind {
    #[error("{controller} produced a non-finite command {command:?}")]
    NonFiniteCommand {
        controller: &'static str,
        command: [f64; 4],
    },
    #[error("the plant state {state} became {value} while integrating a finite state and input (the plant's dynamics overflowed)")]
    NonFiniteState { state: &'static str, value: f64 },
    #[error("the measurement of {state} is {value} (sensor stage, before the EKF)")]
    NonFiniteMeasurement { state: &'static str, value: f64 },
    #[error("the EKF estimate of {state} became {value} in its {stage} from finite inputs")]
    NonFiniteEstimate {
        state: &'static str,
        value: f64,
        stage: &'static str,
    },
    #[error("lost: the {axis} tracking error {error:.2} m exceeds divergence.max_tracking_error = {bound} m")]
    Lost {
        axis: &'static str,
        error: f64,
        bound: f64,
    },
    #[error("|{state}| = {value:.4} exceeds {limit} = {bound}")]
    LimitExceeded {
        state: &'static str,
        value: f64,
        limit: &'static str,
        bound: f64,
    },
    #[error("EKF update failed: {0}")]
    Ekf(EkfError),
}

impl Divergence {
    fn at(t: f64, kind: DivergenceKind) -> Self {
        Self { t, kind }
    }
}

/// One run's inputs; build with [`RunSpec::new`] and the setters.
pub struct RunSpec<'a, R: Reference> {
    pub config: &'a Config,
    pub controller: ControllerKind,
    pub reference: &'a R,
    pub duration: f64,
    pub seed: u64,
    /// Also compute the NEES each step (needs a 12×12 Cholesky).
    pub nees: bool,
    /// The plant's parameters when they differ from the nominal ones the
    /// EKF and the controller use (robustness studies).
    pub plant: Option<VehicleParams>,
    /// Recorded measurement noise to replay instead of the seeded draws
    /// (see [`NoiseSources::with_replay`]).
    pub noise_replay: Option<&'a [f64]>,
}

impl<'a, R: Reference> RunSpec<'a, R> {
    /// A run of `controller` on `reference` for `duration` seconds with
    /// seed 1, the nominal plant, seeded noise and no NEES.
    pub fn new(
        config: &'a Config,
        controller: ControllerKind,
        reference: &'a R,
        duration: f64,
    ) -> Self {
        Self {
            config,
            controller,
            reference,
            duration,
            seed: 1,
            nees: false,
            plant: None,
            noise_replay: None,
        }
    }
    pub fn seed(mut self, seed: u64) -> Self {
        self.seed = seed;
        self
    }
    pub fn nees(mut self, on: bool) -> Self {
        self.nees = on;
        self
    }
    /// Fly a plant other than the nominal vehicle.
    pub fn plant(mut self, plant: Option<VehicleParams>) -> Self {
        self.plant = plant;
        self
    }
    pub fn noise_replay(mut self, noise: Option<&'a [f64]>) -> Self {
        self.noise_replay = noise;
        self
    }
}

/// Applies [`ReferenceDerivatives`] to the sampled reference; `prev` is the
/// previous step's result (None on the first step).
fn reference_seen(
    mode: ReferenceDerivatives,
    r: RefSample,
    prev: Option<&RefSample>,
    ts: f64,
) -> RefSample {
    match mode {
        ReferenceDerivatives::Analytic => r,
        ReferenceDerivatives::Zero => RefSample::hold(r.pos),
        ReferenceDerivatives::BackwardDifference => {
            let mut out = RefSample::hold(r.pos);
            if let Some(p) = prev {
                for i in 0..4 {
                    out.vel[i] = (r.pos[i] - p.pos[i]) / ts;
                    out.acc[i] = (out.vel[i] - p.vel[i]) / ts;
                    out.jerk[i] = (out.acc[i] - p.acc[i]) / ts;
                }
            }
            out
        }
    }
}

/// Sensor stage: the measurement of the true state (its first `dim`
/// components) with the run's measurement noise.
struct Sensor {
    dim: usize,
    faults: SensorFaults,
}

impl Sensor {
    /// The measurement and the channels that arrive.
    #[inline(always)]
    fn measure(
        &mut self,
        noise: &mut NoiseSources<'_>,
        x: &State,
        t: f64,
    ) -> Result<(State, ChannelMask), Divergence> {
        let mut y = noise.measure(x, self.dim);
        let mask = if self.faults.is_empty() {
            ALL_CHANNELS
        } else {
            self.faults.apply(t, &mut y)
        };
        if !all_finite(&y.as_slice()[..self.dim]) {
            if let Some(i) = (0..self.dim).position(|i| !y[i].is_finite()) {
                let kind = DivergenceKind::NonFiniteMeasurement {
                    state: idx::NAMES[i],
                    value: y[i],
                };
                return Err(Divergence::at(t, kind));
            }
        }
        Ok((y, mask))
    }
}

/// Estimator stage: the EKF, the order of its prediction and update around
/// the controller, and the delay before the controller sees an estimate.
///
/// - [`FilterInput::Previous`] (a correct EKF): before the controller,
///   predict with the input applied over the last period, then update with
///   this step's measurement.
/// - [`FilterInput::Current`] (the published model): after the controller,
///   predict with the input just computed, then update.
///
/// The controller sees the posterior of `delay` steps ago, or the initial
/// estimate before there is one.
struct Estimator {
    ekf: Ekf,
    order: FilterInput,
    delay: usize,
    /// Posteriors not yet seen by the controller.
    pending: VecDeque<State>,
    initial: State,
    /// Input to predict with before the next update (order `Previous`).
    last_input: Option<Input>,
    nis: f64,
    status: EkfStatus,
}

/// Chi-square quantiles of probability `p` for 1..=12 degrees of freedom
/// (index = dof), the innovation gate's thresholds; None if `p` is 0.
pub fn gate_thresholds(p: f64) -> Option<[f64; 13]> {
    use statrs::distribution::{ChiSquared, ContinuousCDF};
    (p > 0.0).then(|| {
        let mut th = [f64::INFINITY; 13];
        for (k, t) in th.iter_mut().enumerate().skip(1) {
            *t = ChiSquared::new(k as f64)
                .map(|d| d.inverse_cdf(p))
                .unwrap_or(f64::INFINITY);
        }
        th
    })
}

impl Estimator {
    fn new(mut ekf: Ekf, sim: &SimulationConfig, gate_probability: f64, initial: State) -> Self {
        let delay = sim.estimate_delay as usize;
        ekf.set_gate(gate_thresholds(gate_probability));
        Self {
            ekf,
            status: EkfStatus::Updated,
            order: sim.filter_input,
            delay,
            pending: VecDeque::with_capacity(delay + 1),
            initial,
            last_input: None,
            nis: 0.0,
        }
    }

    #[inline(always)]
    fn filter(
        &mut self,
        u: &Input,
        y: &State,
        mask: ChannelMask,
        ts: f64,
        t: f64,
    ) -> Result<(), Divergence> {
        self.ekf.predict(u, ts);
        self.check_finite("prediction", t)?;
        self.update(y, mask, t)
    }

    #[inline(always)]
    fn update(&mut self, y: &State, mask: ChannelMask, t: f64) -> Result<(), Divergence> {
        let g = self
            .ekf
            .update_gated(y, mask)
            .map_err(|e| Divergence::at(t, DivergenceKind::Ekf(e)))?;
        self.nis = g.nis;
        self.status = if g.dof == 0 {
            EkfStatus::Predicted
        } else if g.accepted {
            EkfStatus::Updated
        } else {
            EkfStatus::Rejected
        };
        self.check_finite("update", t)?;
        self.pending.push_back(self.ekf.x);
        Ok(())
    }

    /// Names the first estimate component that is not finite.
    #[inline(always)]
    fn check_finite(&self, stage: &'static str, t: f64) -> Result<(), Divergence> {
        if all_finite(self.ekf.x.as_slice()) {
            return Ok(());
        }
        match self.ekf.x.iter().position(|v| !v.is_finite()) {
            None => Ok(()),
            Some(i) => Err(Divergence::at(
                t,
                DivergenceKind::NonFiniteEstimate {
                    state: idx::NAMES[i],
                    value: self.ekf.x[i],
                    stage,
                },
            )),
        }
    }

    /// The estimate the controller uses this step (order `Previous`: after
    /// filtering `y`).
    #[inline(always)]
    fn before_control(
        &mut self,
        y: &State,
        mask: ChannelMask,
        ts: f64,
        t: f64,
    ) -> Result<State, Divergence> {
        // Posteriors that must stay queued: `delay` of them, one fewer in the
        // published order, whose posterior of this step comes later.
        let keep = match self.order {
            FilterInput::Previous => {
                match self.last_input {
                    Some(u) => self.filter(&u, y, mask, ts, t)?,
                    None => self.update(y, mask, t)?,
                }
                self.delay
            }
            FilterInput::Current => self.delay.saturating_sub(1),
        };
        Ok(if self.pending.len() > keep {
            self.pending.pop_front().unwrap_or(self.ekf.x)
        } else {
            self.initial
        })
    }

    /// After the actuators: the published order filters here; the correct
    /// order keeps the applied input for the next prediction.
    #[inline(always)]
    fn after_control(
        &mut self,
        u: &Input,
        y: &State,
        mask: ChannelMask,
        ts: f64,
        t: f64,
    ) -> Result<(), Divergence> {
        match self.order {
            FilterInput::Previous => {
                self.last_input = Some(*u);
                Ok(())
            }
            FilterInput::Current => self.filter(u, y, mask, ts, t),
        }
    }
}

/// Actuator stage: the thrust limit, the mixer and the rotor limits of the
/// plant's vehicle.
struct Actuators<'a> {
    vehicle: VehicleParams,
    rotors: &'a RotorParams,
    faults: ActuatorFaults,
}

impl Actuators<'_> {
    /// The limited command (what the flight computer knows it applied)
    /// and the wrench the rotors produce (different under actuator faults).
    #[inline(always)]
    fn apply(&mut self, cmd: &Input, t: f64) -> (ActuatorOutput, Input) {
        let act = apply_actuators(&self.vehicle, self.rotors, cmd);
        let produced = if self.faults.is_empty() {
            act.u
        } else {
            self.faults.apply(t, &act.w, self.rotors)
        };
        (act, produced)
    }
}

/// Plant stage: the true state, its integrator, the ground and the
/// divergence limits.
struct Plant<'a> {
    x: State,
    params: VehicleParams,
    sim: &'a SimulationConfig,
    limits: &'a DivergenceConfig,
    wind: Wind,
}

impl Plant<'_> {
    /// Integrates one control period with `u` and the disturbance `dist`
    /// held; `t` is the period's end.
    #[inline(always)]
    fn step(&mut self, u: &Input, dist: &Disturbance, t: f64) -> Result<(), Divergence> {
        let sim = self.sim;
        let mut dist = *dist;
        if !self.wind.is_empty() {
            // Drag on the air-relative velocity: -K (v - w) = -K v + K w.
            let w = self.wind.velocity(t - sim.ts);
            for i in 0..3 {
                dist.force[i] += self.params.drag[i] * w[i];
            }
        }
        let dist = &dist;
        self.x = integrate_with(
            sim.integrator,
            &self.x,
            u,
            &self.params,
            dist,
            sim.ts,
            sim.substeps,
        );
        if sim.ground_clamp && self.x[idx::Z] < 0.0 {
            self.x[idx::Z] = 0.0;
        }
        match runaway(&self.x, self.limits) {
            Some(kind) => Err(Divergence::at(t, kind)),
            None => Ok(()),
        }
    }

    /// Stops a run whose vehicle is far from its reference.
    #[inline(always)]
    fn check_tracking(&self, r: &RefSample, t: f64) -> Result<(), Divergence> {
        let bound = self.limits.max_tracking_error;
        for (a, axis) in ["x", "y", "z"].iter().enumerate() {
            let error = (self.x[a] - r.pos[a]).abs();
            if error > bound {
                let kind = DivergenceKind::Lost { axis, error, bound };
                return Err(Divergence::at(t, kind));
            }
        }
        Ok(())
    }
}

/// Runs one closed-loop simulation, handing every step to `sink`. Returns
/// the divergence if the run stopped early; the rows already handed over
/// stay valid. `spec.config` must already be resolved for the controller
/// and scenario ([`Config::resolve`]); its patches are ignored here.
///
/// On x86-64 CPUs with AVX2 the loop runs in a copy compiled for AVX2
/// (4-wide instead of 2-wide vectors); it uses no fused multiply-add, so
/// both copies give bit-identical results (tested).
pub fn simulate<R: Reference>(
    spec: &RunSpec<'_, R>,
    sink: &mut dyn FnMut(&LogRow),
) -> Result<(), Divergence> {
    #[cfg(target_arch = "x86_64")]
    if std::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU supports AVX and AVX2, checked just above.
        return unsafe { simulate_avx2(spec, sink) };
    }
    simulate_baseline(spec, sink)
}

/// [`simulate`] compiled for AVX2 (and everything inlined into it).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx,avx2")]
fn simulate_avx2<R: Reference>(
    spec: &RunSpec<'_, R>,
    sink: &mut dyn FnMut(&LogRow),
) -> Result<(), Divergence> {
    simulate_body(spec, sink)
}

/// [`simulate`] for the baseline target (SSE2 on x86-64), whatever the CPU.
pub fn simulate_baseline<R: Reference>(
    spec: &RunSpec<'_, R>,
    sink: &mut dyn FnMut(&LogRow),
) -> Result<(), Divergence> {
    simulate_body(spec, sink)
}

#[inline(always)]
fn simulate_body<R: Reference>(
    spec: &RunSpec<'_, R>,
    sink: &mut dyn FnMut(&LogRow),
) -> Result<(), Divergence> {
    let cfg = spec.config;
    let sim = &cfg.simulation;
    let ts = sim.ts;
    // Capped for safety; the configuration's validation rejects longer runs.
    let steps = (spec.duration / ts).round().min(crate::config::MAX_STEPS) as usize;
    let vehicle = cfg.vehicle;
    let plant_params = spec.plant.unwrap_or(vehicle);
    // One generator per run; each of its sources (measurement, disturbance,
    // initial error) draws from its own stream of the seed.
    let mut noise = NoiseSources::with_replay(&cfg.noise, spec.seed, spec.noise_replay);
    let mut x0_hat = State::from(cfg.initial.estimate);
    if cfg.initial.sample_estimate_error {
        x0_hat += noise.initial_error(&cfg.ekf.p0);
    }
    let dim = cfg.ekf.measurement.dim();
    let mut sensor = Sensor {
        dim,
        faults: SensorFaults::new(&cfg.faults, &cfg.noise.measurement_std, dim, ts, spec.seed),
    };
    let mut estimator = Estimator::new(
        Ekf::new(vehicle, &cfg.ekf, x0_hat),
        sim,
        cfg.ekf.gate_probability,
        x0_hat,
    );
    let mut controller = AnyController::new(spec.controller, &cfg.controllers, &vehicle, ts);
    let mut actuators = Actuators {
        vehicle: plant_params,
        rotors: &cfg.rotors,
        faults: ActuatorFaults::new(&cfg.faults, ts),
    };
    let mut plant = Plant {
        x: State::from(cfg.initial.state),
        params: plant_params,
        sim,
        limits: &cfg.divergence,
        wind: Wind::new(&cfg.faults, ts, spec.seed),
    };
    let mut prev_ref: Option<RefSample> = None;
    for k in 0..=steps {
        let t = k as f64 * ts;
        let r = reference_seen(
            sim.reference_derivatives,
            spec.reference.sample(t),
            prev_ref.as_ref(),
            ts,
        );
        prev_ref = Some(r);
        let (y, mask) = sensor.measure(&mut noise, &plant.x, t)?;
        let x_ctrl = estimator.before_control(&y, mask, ts, t)?;
        let out = controller.update(&x_ctrl, &r);
        if !all_finite(out.u.as_slice()) {
            let kind = DivergenceKind::NonFiniteCommand {
                controller: spec.controller.name(),
                command: [out.u[0], out.u[1], out.u[2], out.u[3]],
            };
            return Err(Divergence::at(t, kind));
        }
        let (act, produced) = actuators.apply(&out.u, t);
        estimator.after_control(&act.u, &y, mask, ts, t)?;
        let ekf = &estimator.ekf;
        sink(&LogRow {
            t,
            x: plant.x,
            x_hat: ekf.x,
            y,
            reference: r,
            attitude_ref: out.attitude_ref,
            u_cmd: out.u,
            u: produced,
            w: act.w,
            thrust_clamped: act.thrust_clamped,
            rotor_saturated: act.rotor_saturated,
            surfaces: out.surfaces.values,
            n_surfaces: out.surfaces.len,
            s_top: out.top,
            lyapunov: out.lyapunov,
            nis: estimator.nis,
            nees: if spec.nees { ekf.nees(&plant.x) } else { None },
            ekf_status: estimator.status,
        });
        plant.check_tracking(&r, t)?;
        if k == steps {
            break;
        }
        plant.step(&produced, &noise.disturbance(), t + ts)?;
    }
    Ok(())
}

/// Runs and keeps every row in memory.
pub fn simulate_logged<R: Reference>(
    spec: &RunSpec<'_, R>,
) -> (Vec<LogRow>, Result<(), Divergence>) {
    let steps = (spec.duration / spec.config.simulation.ts).round() as usize + 1;
    let mut rows = Vec::with_capacity(steps);
    let res = simulate(spec, &mut |r| rows.push(*r));
    (rows, res)
}

/// The first divergence limit the state violates, if any.
fn runaway(x: &State, d: &DivergenceConfig) -> Option<DivergenceKind> {
    if let Some(i) = x.iter().position(|v| !v.is_finite()) {
        return Some(DivergenceKind::NonFiniteState {
            state: idx::NAMES[i],
            value: x[i],
        });
    }
    let checks: [(usize, f64, &'static str); 12] = [
        (idx::X, d.max_position, "divergence.max_position"),
        (idx::Y, d.max_position, "divergence.max_position"),
        (idx::Z, d.max_position, "divergence.max_position"),
        (idx::PHI, d.max_tilt, "divergence.max_tilt"),
        (idx::THETA, d.max_tilt, "divergence.max_tilt"),
        (idx::XD, d.max_velocity, "divergence.max_velocity"),
        (idx::YD, d.max_velocity, "divergence.max_velocity"),
        (idx::ZD, d.max_velocity, "divergence.max_velocity"),
        (idx::PHID, d.max_rate, "divergence.max_rate"),
        (idx::THETAD, d.max_rate, "divergence.max_rate"),
        (idx::PSID, d.max_rate, "divergence.max_rate"),
        (idx::PSI, f64::INFINITY, ""),
    ];
    checks
        .iter()
        .find(|(i, lim, _)| x[*i].abs() > *lim)
        .map(|&(i, bound, limit)| DivergenceKind::LimitExceeded {
            state: idx::NAMES[i],
            value: x[i].abs(),
            limit,
            bound,
        })
}
