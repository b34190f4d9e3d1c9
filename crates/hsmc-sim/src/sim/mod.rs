//! The simulation loop as stages, called in this order each control period
//! by [`simulate`]:
//!
//! reference → `Sensor` → `Estimator` → controller → `Actuators` →
//! `Estimator` (published order) → log → `Plant` (the stage types are in
//! `stages.rs`, the divergence in `divergence.rs`; docs/architecture.md).
//!
//! The filter order and the estimate delay live in `Estimator` only.

mod divergence;
pub mod lanes;
mod stages;

pub use divergence::{Divergence, DivergenceKind};
pub use stages::gate_thresholds;

use crate::config::{Config, ReferenceDerivatives};
use crate::faults::{ActuatorFaults, SensorFaults, Wind};
use crate::noise::NoiseSources;
use hsmc_core::controllers::{AnyController, Controller, ControllerKind};
use hsmc_core::ekf::Ekf;
use hsmc_core::math::all_finite;
use hsmc_core::params::VehicleParams;
use hsmc_core::reference::{RefSample, Reference};
use hsmc_core::{Input, State};
use stages::{Actuators, Estimator, Plant, Sensor};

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

#[cfg(test)]
impl LogRow {
    /// A row at `t` with true state, estimate and measurement `x`, the
    /// reference `reference` and no input (for unit tests of what reads rows).
    pub(crate) fn test_row(t: f64, x: State, reference: RefSample) -> Self {
        LogRow {
            t,
            x,
            x_hat: x,
            y: x,
            reference,
            attitude_ref: [0.0; 3],
            u_cmd: Input::zeros(),
            u: Input::zeros(),
            w: [0.0; 4],
            thrust_clamped: false,
            rotor_saturated: false,
            surfaces: [0.0; 5],
            n_surfaces: 0,
            s_top: None,
            lyapunov: None,
            nis: 0.0,
            nees: None,
            ekf_status: Default::default(),
        }
    }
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
    /// What an update over `dof` channels did: none arrived, or the gate
    /// accepted or rejected it.
    pub fn of(dof: usize, accepted: bool) -> Self {
        if dof == 0 {
            EkfStatus::Predicted
        } else if accepted {
            EkfStatus::Updated
        } else {
            EkfStatus::Rejected
        }
    }

    /// The CSV code: 1 updated, 0 predicted only, -1 rejected by the gate.
    pub fn code(self) -> i8 {
        match self {
            EkfStatus::Updated => 1,
            EkfStatus::Predicted => 0,
            EkfStatus::Rejected => -1,
        }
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

/// The reference as the controller sees it, step by step:
/// [`ReferenceDerivatives`] applied to each sample (the backward
/// difference needs the previous step's result, kept here).
struct ReferenceSeen<'r, R> {
    reference: &'r R,
    mode: ReferenceDerivatives,
    ts: f64,
    prev: Option<RefSample>,
}

impl<'r, R: Reference> ReferenceSeen<'r, R> {
    fn new(reference: &'r R, mode: ReferenceDerivatives, ts: f64) -> Self {
        Self {
            reference,
            mode,
            ts,
            prev: None,
        }
    }

    /// The sample at `t`, the next step after the previous call's.
    #[inline(always)]
    fn at(&mut self, t: f64) -> RefSample {
        let r = self.reference.sample(t);
        let seen = match self.mode {
            ReferenceDerivatives::Analytic => r,
            ReferenceDerivatives::Zero => RefSample::hold(r.pos),
            ReferenceDerivatives::BackwardDifference => {
                let ts = self.ts;
                let mut out = RefSample::hold(r.pos);
                if let Some(p) = &self.prev {
                    for i in 0..4 {
                        out.vel[i] = (r.pos[i] - p.pos[i]) / ts;
                        out.acc[i] = (out.vel[i] - p.vel[i]) / ts;
                        out.jerk[i] = (out.acc[i] - p.acc[i]) / ts;
                    }
                }
                out
            }
        };
        self.prev = Some(seen);
        seen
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
    let mut references = ReferenceSeen::new(spec.reference, sim.reference_derivatives, ts);
    for k in 0..=steps {
        let t = k as f64 * ts;
        let r = references.at(t);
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
