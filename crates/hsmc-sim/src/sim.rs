//! The simulation loop, top to bottom in [`simulate`]:
//! reference → measure → estimate → control → mix → log → integrate → predict.

use crate::config::{Config, FilterInput, ReferenceDerivatives};
use crate::noise::NoiseSources;
use hsmc_core::controllers::{AnyController, Controller, ControllerKind};
use hsmc_core::ekf::Ekf;
use hsmc_core::mixer::apply_actuators;
use hsmc_core::model::integrate_with;
use hsmc_core::params::VehicleParams;
use hsmc_core::reference::{RefSample, Reference};
use hsmc_core::{idx, Input, State};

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
}

/// Why a run stopped early.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("simulation diverged at t = {t:.2} s: {reason}")]
pub struct Divergence {
    pub t: f64,
    pub reason: String,
}

/// One run's inputs.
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
    let ts = cfg.simulation.ts;
    let steps = (spec.duration / ts).round() as usize;
    let vehicle = cfg.vehicle;
    let plant = spec.plant.unwrap_or(vehicle);
    let mut noise = NoiseSources::with_replay(&cfg.noise, spec.seed, spec.noise_replay);
    let mut x = State::from(cfg.initial.state);
    let mut x0_hat = State::from(cfg.initial.estimate);
    // (x0_hat is also what a delayed controller sees before the first estimate arrives.)
    if cfg.initial.sample_estimate_error {
        x0_hat += noise.initial_error(&cfg.ekf.p0);
    }
    let mut ekf = Ekf::new(vehicle, &cfg.ekf, x0_hat);
    let mut controller = AnyController::new(spec.controller, &cfg.controllers, &vehicle, ts);
    let dim = cfg.ekf.measurement.dim();
    let sim = &cfg.simulation;
    // Posteriors not yet seen by the controller (estimate_delay of them).
    let delay = sim.estimate_delay as usize;
    let mut pending = std::collections::VecDeque::with_capacity(delay + 1);
    let mut prev_ref: Option<RefSample> = None;
    // Update before the controller (then predict after it with the applied
    // input), or the published order: control, predict with it, update.
    let filter_first = sim.filter_input == FilterInput::Previous;
    for k in 0..=steps {
        let t = k as f64 * ts;
        let r = reference_seen(
            sim.reference_derivatives,
            spec.reference.sample(t),
            prev_ref.as_ref(),
            ts,
        );
        prev_ref = Some(r);
        let y = noise.measure(&x, dim);
        let mut nis = 0.0;
        if filter_first {
            nis = filter_update(&mut ekf, &y, t)?;
            pending.push_back(ekf.x);
        }
        // The controller sees the posterior of `delay` steps ago (the
        // initial estimate before there is one).
        let x_ctrl = if pending.len() > delay.saturating_sub(usize::from(!filter_first)) {
            pending.pop_front().unwrap_or(ekf.x)
        } else {
            x0_hat
        };
        let out = controller.update(&x_ctrl, &r);
        if out.u.iter().any(|v| !v.is_finite()) {
            return Err(Divergence {
                t,
                reason: format!(
                    "{} produced a non-finite command {:?}",
                    spec.controller.name(),
                    out.u.as_slice()
                ),
            });
        }
        let act = apply_actuators(&plant, &cfg.rotors, &out.u);
        if !filter_first {
            ekf.predict(&act.u, ts);
            nis = filter_update(&mut ekf, &y, t)?;
            pending.push_back(ekf.x);
        }
        sink(&LogRow {
            t,
            x,
            x_hat: ekf.x,
            y,
            reference: r,
            attitude_ref: out.attitude_ref,
            u_cmd: out.u,
            u: act.u,
            w: act.w,
            thrust_clamped: act.thrust_clamped,
            rotor_saturated: act.rotor_saturated,
            surfaces: out.surfaces.values,
            n_surfaces: out.surfaces.len,
            s_top: out.top,
            lyapunov: out.lyapunov,
            nis,
            nees: if spec.nees { ekf.nees(&x) } else { None },
        });
        if k == steps {
            break;
        }
        let dist = noise.disturbance();
        x = integrate_with(sim.integrator, &x, &act.u, &plant, &dist, ts, sim.substeps);
        if sim.ground_clamp && x[idx::Z] < 0.0 {
            x[idx::Z] = 0.0;
        }
        if let Some(reason) = runaway(&x, cfg) {
            return Err(Divergence { t: t + ts, reason });
        }
        if filter_first {
            ekf.predict(&act.u, ts);
        }
    }
    Ok(())
}

#[inline(always)]
fn filter_update(ekf: &mut Ekf, y: &State, t: f64) -> Result<f64, Divergence> {
    ekf.update(y).map(|i| i.nis).map_err(|e| Divergence {
        t,
        reason: format!("EKF update failed: {e:?}"),
    })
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
fn runaway(x: &State, cfg: &Config) -> Option<String> {
    if let Some(i) = x.iter().position(|v| !v.is_finite()) {
        return Some(format!("state {} is {}", idx::NAMES[i], x[i]));
    }
    let d = &cfg.divergence;
    let checks: [(usize, f64, &str); 12] = [
        (idx::X, d.max_position, "divergence.max_position"),
        (idx::Y, d.max_position, "divergence.max_position"),
        (idx::Z, d.max_position, "divergence.max_position"),
        (idx::PHI, d.max_tilt, "divergence.max_tilt"),
        (idx::THETA, d.max_tilt, "divergence.max_tilt"),
        (idx::VX, d.max_velocity, "divergence.max_velocity"),
        (idx::VY, d.max_velocity, "divergence.max_velocity"),
        (idx::VZ, d.max_velocity, "divergence.max_velocity"),
        (idx::P, d.max_rate, "divergence.max_rate"),
        (idx::Q, d.max_rate, "divergence.max_rate"),
        (idx::R, d.max_rate, "divergence.max_rate"),
        (idx::PSI, f64::INFINITY, ""),
    ];
    checks
        .iter()
        .find(|(i, lim, _)| x[*i].abs() > *lim)
        .map(|(i, lim, name)| {
            format!(
                "|{}| = {:.4} exceeds {name} = {lim}",
                idx::NAMES[*i],
                x[*i].abs()
            )
        })
}
