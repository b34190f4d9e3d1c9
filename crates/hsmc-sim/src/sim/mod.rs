//! The simulation loop as stages, called in this order each control period
//! (`run.rs`, once for every lane width):
//!
//! reference → sensor → estimator → controller → actuators and their
//! faults → estimator (published order) → log → plant with wind (the
//! sensor and the checks are in `stages.rs`, the divergence in
//! `divergence.rs`; docs/architecture.md). With `[estimator] kind =
//! "imu"` the estimator is `onboard.rs`'s: the IMU and the aiding sensors
//! read the rigid body during the last period, and the IMU EKF's estimate
//! goes to the controller.
//!
//! The filter order and the estimate delay live in the core's
//! [`hsmc_core::estimator::Estimator`] only.

mod divergence;
mod estimation;
pub mod lanes;
pub mod onboard;
#[cfg(test)]
mod onboard_f32_tests;
#[cfg(test)]
mod onboard_period_tests;
#[cfg(test)]
mod onboard_tests;
pub(crate) mod plant;
pub(crate) mod rigid;
mod run;
mod stages;

pub use divergence::{Divergence, DivergenceKind};
pub use plant::log_columns;
pub use stages::gate_thresholds;

pub use hsmc_core::estimator::UpdateStatus;

use crate::config::{Config, ReferenceDerivatives};
use hsmc_core::controllers::ControllerKind;
use hsmc_core::params::VehicleParams;
use hsmc_core::reference::{RefSample, Reference};
use hsmc_core::{Input, State};
use run::Stop;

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
    pub ekf_status: UpdateStatus,
    /// What the plant logs beyond the 12 Euler quantities (its own
    /// columns: none for the paper plant).
    pub plant: PlantLog,
}

/// A plant's own logged quantities: the names of its columns (after the
/// others in the CSV, [`log_columns`]) and
/// their values this step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlantLog {
    columns: &'static [&'static str],
    values: [f64; PlantLog::CAPACITY],
}

impl PlantLog {
    /// The most columns a plant logs.
    pub const CAPACITY: usize = 16;

    /// No columns (the paper plant).
    pub const NONE: Self = Self {
        columns: &[],
        values: [0.0; Self::CAPACITY],
    };

    /// `values`, one per name of `columns`.
    pub fn new(columns: &'static [&'static str], values: &[f64]) -> Self {
        assert!(columns.len() == values.len() && values.len() <= Self::CAPACITY);
        let mut v = [0.0; Self::CAPACITY];
        v[..values.len()].copy_from_slice(values);
        Self { columns, values: v }
    }

    /// The names of the columns, in order.
    pub fn columns(&self) -> &'static [&'static str] {
        self.columns
    }

    /// The values, one per column.
    pub fn values(&self) -> &[f64] {
        &self.values[..self.columns.len()]
    }

    /// The value of column `name`, if the plant logs it.
    pub fn get(&self, name: &str) -> Option<f64> {
        let i = self.columns.iter().position(|c| *c == name)?;
        Some(self.values[i])
    }
}

impl LogRow {
    /// A row at `t` with true state, estimate and measurement `x`, the
    /// reference `reference` and no input: for the tests of what reads rows
    /// (metrics and the studies' folds).
    pub fn test_row(t: f64, x: State, reference: RefSample) -> Self {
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
            plant: PlantLog::NONE,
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
    /// Run the copy of the loop compiled for the baseline target (SSE2 on
    /// x86-64) even where the CPU has AVX2: the bench's pair and the test
    /// that both copies agree bit for bit.
    pub baseline_isa: bool,
}

// By hand: a derive would ask `R: Copy`, but only `&R` is held.
impl<R: Reference> Clone for RunSpec<'_, R> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<R: Reference> Copy for RunSpec<'_, R> {}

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
            baseline_isa: false,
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
    pub fn baseline_isa(mut self, on: bool) -> Self {
        self.baseline_isa = on;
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
/// and scenario ([`Config::resolve`]); its patches are ignored here. The
/// public way in is [`crate::runner::run_spec`], which adds the metrics.
///
/// On x86-64 CPUs with AVX2 the loop runs in a copy compiled for AVX2
/// (4-wide instead of 2-wide vectors) unless `spec.baseline_isa`; it uses
/// no fused multiply-add, so both copies give bit-identical results
/// (tested).
pub(crate) fn simulate<R: Reference>(
    spec: &RunSpec<'_, R>,
    sink: &mut dyn FnMut(&LogRow),
) -> Result<(), Divergence> {
    #[cfg(target_arch = "x86_64")]
    if !spec.baseline_isa && std::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU supports AVX and AVX2, checked just above.
        return unsafe { simulate_avx2(spec, sink) };
    }
    simulate_body(spec, sink)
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

/// The one-lane run of the loop.
#[inline(always)]
fn simulate_body<R: Reference>(
    spec: &RunSpec<'_, R>,
    sink: &mut dyn FnMut(&LogRow),
) -> Result<(), Divergence> {
    match run::run::<R, f64, run::Inlined>(&[spec], &mut |_, row| sink(row)) {
        Ok(()) => Ok(()),
        Err(Stop::Diverged(mut d)) => Err(d.swap_remove(0).1),
        Err(Stop::Filter(t, e)) => Err(Divergence::at(t, DivergenceKind::Ekf(e))),
    }
}
