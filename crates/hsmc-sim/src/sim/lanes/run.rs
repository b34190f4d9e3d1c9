//! The loop of [`super::simulate_batch_width`] over one group of lanes.

use crate::config::{DivergenceConfig, FilterInput};
use crate::faults::{ActuatorFaults, SensorFaults, Wind};
use crate::noise::NoiseSources;
use crate::sim::divergence::{runaway, state_limits, Divergence, DivergenceKind};
use crate::sim::stages::{estimate_finite, gate_thresholds, tracking, Sensor};
use crate::sim::{simulate, EkfStatus, LogRow, ReferenceSeen, RunSpec};
use hsmc_core::controllers::{AnyController, Controller};
use hsmc_core::ekf::{ChannelMask, Ekf};
use hsmc_core::math::all_finite;
use hsmc_core::mixer::apply_actuators;
use hsmc_core::model::Disturbance;
use hsmc_core::params::VehicleParams;
use hsmc_core::real::{lane_of, pack, Lanes};
use hsmc_core::reference::{RefSample, Reference};
use hsmc_core::{Input, State};
use std::collections::VecDeque;

/// The widest lane type the loop runs in.
const MAX_LANES: usize = 8;

/// Whether any lane might have lost its reference: the scalar
/// [`tracking`] test in lane arithmetic (the same comparisons), so the
/// per-lane checks run only when one lane fails.
#[inline(always)]
fn lost_any<L: Lanes>(x: &State<L>, r: &RefSample, d: &DivergenceConfig) -> bool {
    let bound = L::lit(d.max_tracking_error);
    let far = |a: usize| (x[a] - L::lit(r.pos[a])).abs().simd_gt(bound);
    L::any_lane(far(0) | far(1) | far(2))
}

/// Whether any lane might have run away: [`runaway`]'s tests (a state not
/// finite, or above its limit) in lane arithmetic.
#[inline(always)]
fn runaway_any<L: Lanes>(x: &State<L>, d: &DivergenceConfig) -> bool {
    if !all_finite(x.as_slice()) {
        return true;
    }
    state_limits(d)
        .iter()
        .any(|&(i, lim, _)| L::any_lane(x[i].abs().simd_gt(L::lit(lim))))
}

/// Why a group stopped early.
enum Stop {
    /// These lanes diverged (index, divergence).
    Diverged(Vec<(usize, Divergence)>),
    /// A filter error of the whole group (which lane is not known).
    Filter,
}

/// The per-lane checks of one stage over `lanes` lanes (all running: a
/// group stops at its first divergence): `Err` if any lane failed.
fn check(lanes: usize, mut f: impl FnMut(usize) -> Result<(), Divergence>) -> Result<(), Stop> {
    let failed: Vec<(usize, Divergence)> = (0..lanes)
        .filter_map(|l| f(l).err().map(|d| (l, d)))
        .collect();
    if failed.is_empty() {
        Ok(())
    } else {
        Err(Stop::Diverged(failed))
    }
}

/// The scalar loop's estimator (filter order, delay) over lanes.
struct LaneEstimator<L: Lanes> {
    ekf: Ekf<L>,
    order: FilterInput,
    delay: usize,
    pending: VecDeque<State<L>>,
    initial: State<L>,
    last_input: Option<Input<L>>,
    nis: L,
    status: Vec<EkfStatus>,
}

impl<L: Lanes> LaneEstimator<L> {
    #[inline(always)]
    fn filter(
        &mut self,
        u: &Input<L>,
        y: &State<L>,
        masks: &[ChannelMask],
        ts: f64,
        t: f64,
    ) -> Result<(), Stop> {
        self.ekf.predict(u, L::lit(ts));
        if !all_finite(self.ekf.x.as_slice()) {
            check(L::WIDTH, |l| {
                estimate_finite(&lane_of(&self.ekf.x, l), "prediction", t)
            })?;
        }
        self.update(y, masks, t)
    }

    #[inline(always)]
    fn update(&mut self, y: &State<L>, masks: &[ChannelMask], t: f64) -> Result<(), Stop> {
        if masks.iter().all(|&m| m == masks[0]) {
            let g = self
                .ekf
                .update_gated(y, masks[0])
                .map_err(|_| Stop::Filter)?;
            self.nis = g.nis;
            for l in 0..L::WIDTH {
                self.status[l] = EkfStatus::of(g.dof, L::mask_lane(g.accepted, l));
            }
        } else {
            // Channels differ between lanes (dropouts): each lane alone.
            let mut nis = [0.0; MAX_LANES];
            for l in 0..L::WIDTH {
                let mut f = self.ekf.lane(l);
                let g = f
                    .update_gated(&lane_of(y, l), masks[l])
                    .map_err(|_| Stop::Filter)?;
                self.ekf.set_lane(l, &f);
                nis[l] = g.nis;
                self.status[l] = EkfStatus::of(g.dof, g.accepted);
            }
            self.nis = L::from_lanes(|l| nis[l]);
        }
        if !all_finite(self.ekf.x.as_slice()) {
            check(L::WIDTH, |l| {
                estimate_finite(&lane_of(&self.ekf.x, l), "update", t)
            })?;
        }
        self.pending.push_back(self.ekf.x);
        Ok(())
    }
}

/// Per-lane scalar state of the stages that stay scalar.
struct LaneIo<'a> {
    noise: NoiseSources<'a>,
    sensor: Sensor,
    actuator_faults: ActuatorFaults,
    wind: Wind,
    plant: VehicleParams,
}

#[inline(always)]
pub(super) fn lanes_body<R: Reference, L: Lanes>(
    specs: &[&RunSpec<'_, R>],
    sink: &mut dyn FnMut(usize, &LogRow),
) -> Vec<Result<(), Divergence>> {
    let lanes = L::WIDTH;
    let mut delivered = vec![0usize; lanes];
    let stop = {
        let mut deliver = |l: usize, row: &LogRow| {
            delivered[l] += 1;
            sink(l, row);
        };
        run_lanes::<R, L>(specs, &mut deliver)
    };
    let mut out: Vec<Result<(), Divergence>> = vec![Ok(()); lanes];
    let diverged = match stop {
        Ok(()) => return out,
        Err(Stop::Diverged(d)) => d,
        Err(Stop::Filter) => Vec::new(),
    };
    for (l, d) in diverged.iter() {
        out[*l] = Err(d.clone());
    }
    // The others again by the scalar loop, skipping the rows they gave.
    for l in 0..lanes {
        if diverged.iter().any(|(d, _)| *d == l) {
            continue;
        }
        let mut seen = 0usize;
        let skip = delivered[l];
        out[l] = simulate(specs[l], &mut |r| {
            if seen >= skip {
                sink(l, r);
            }
            seen += 1;
        });
    }
    out
}

#[inline(always)]
fn run_lanes<R: Reference, L: Lanes>(
    specs: &[&RunSpec<'_, R>],
    deliver: &mut dyn FnMut(usize, &LogRow),
) -> Result<(), Stop> {
    let first = specs[0];
    let cfg = first.config;
    let sim = &cfg.simulation;
    let ts = sim.ts;
    let lanes = L::WIDTH;
    let steps = (first.duration / ts).round().min(crate::config::MAX_STEPS) as usize;
    let vehicle = cfg.vehicle;
    let dim = cfg.ekf.measurement.dim();
    let mut io: Vec<LaneIo> = specs
        .iter()
        .map(|s| LaneIo {
            noise: NoiseSources::with_replay(&cfg.noise, s.seed, s.noise_replay),
            sensor: Sensor {
                dim,
                faults: SensorFaults::new(&cfg.faults, &cfg.noise.measurement_std, dim, ts, s.seed),
            },
            actuator_faults: ActuatorFaults::new(&cfg.faults, ts),
            wind: Wind::new(&cfg.faults, ts, s.seed),
            plant: s.plant.unwrap_or(vehicle),
        })
        .collect();
    let x0_hat: Vec<State> = io
        .iter_mut()
        .map(|io| {
            let mut x = State::from(cfg.initial.estimate);
            if cfg.initial.sample_estimate_error {
                x += io.noise.initial_error(&cfg.ekf.p0);
            }
            x
        })
        .collect();
    let x0_hat_l: State<L> = pack(|l| x0_hat[l]);
    let mut ekf = Ekf::new(vehicle.cast::<L>(), &cfg.ekf, x0_hat_l);
    ekf.set_gate(gate_thresholds(cfg.ekf.gate_probability).map(|th| th.map(L::lit)));
    let delay = sim.estimate_delay as usize;
    let mut est = LaneEstimator {
        ekf,
        order: sim.filter_input,
        delay,
        pending: VecDeque::with_capacity(delay + 1),
        initial: x0_hat_l,
        last_input: None,
        nis: L::zero(),
        status: vec![EkfStatus::Updated; lanes],
    };
    let mut controller = AnyController::<L>::new(
        first.controller,
        &cfg.controllers,
        &vehicle.cast::<L>(),
        L::lit(ts),
    );
    let plant_params = VehicleParams::<L>::from_lanes(|l| io[l].plant);
    let rotors = cfg.rotors.cast::<L>();
    let mut x: State<L> = pack(|_| State::from(cfg.initial.state));
    let mut references = ReferenceSeen::new(first.reference, sim.reference_derivatives, ts);
    let mut y = vec![State::zeros(); lanes];
    let mut masks = vec![0 as ChannelMask; lanes];
    let mut produced = vec![Input::zeros(); lanes];
    for k in 0..=steps {
        let t = k as f64 * ts;
        let r = references.at(t);
        check(lanes, |l| {
            let LaneIo { sensor, noise, .. } = &mut io[l];
            let (yl, m) = sensor.measure(noise, &lane_of(&x, l), t)?;
            y[l] = yl;
            masks[l] = m;
            Ok(())
        })?;
        let y_l: State<L> = pack(|l| y[l]);
        // Posteriors that must stay queued (as the scalar estimator).
        let keep = match est.order {
            FilterInput::Previous => {
                match est.last_input {
                    Some(u) => est.filter(&u, &y_l, &masks, ts, t)?,
                    None => est.update(&y_l, &masks, t)?,
                }
                est.delay
            }
            FilterInput::Current => est.delay.saturating_sub(1),
        };
        let x_ctrl = if est.pending.len() > keep {
            est.pending.pop_front().unwrap_or(est.ekf.x)
        } else {
            est.initial
        };
        let out = controller.update(&x_ctrl, &r.cast::<L>());
        if !all_finite(out.u.as_slice()) {
            check(lanes, |l| {
                let u = lane_of(&out.u, l);
                if all_finite(u.as_slice()) {
                    return Ok(());
                }
                let kind = DivergenceKind::NonFiniteCommand {
                    controller: first.controller.name(),
                    command: [u[0], u[1], u[2], u[3]],
                };
                Err(Divergence::at(t, kind))
            })?;
        }
        let act = apply_actuators(&plant_params, &rotors, &out.u);
        for (l, p) in produced.iter_mut().enumerate() {
            *p = if io[l].actuator_faults.is_empty() {
                lane_of(&act.u, l)
            } else {
                let w = act.w.each_ref().map(|v| v.lane(l));
                io[l].actuator_faults.apply(t, &w, &cfg.rotors)
            };
        }
        match est.order {
            FilterInput::Previous => est.last_input = Some(act.u),
            FilterInput::Current => est.filter(&act.u, &y_l, &masks, ts, t)?,
        }
        for l in 0..lanes {
            let lane = |v: &L| v.lane(l);
            deliver(
                l,
                &LogRow {
                    t,
                    x: lane_of(&x, l),
                    x_hat: lane_of(&est.ekf.x, l),
                    y: y[l],
                    reference: r,
                    attitude_ref: out.attitude_ref.each_ref().map(lane),
                    u_cmd: lane_of(&out.u, l),
                    u: produced[l],
                    w: act.w.each_ref().map(lane),
                    thrust_clamped: L::mask_lane(act.thrust_clamped, l),
                    rotor_saturated: L::mask_lane(act.rotor_saturated, l),
                    surfaces: out.surfaces.values.each_ref().map(lane),
                    n_surfaces: out.surfaces.len,
                    s_top: out.top.as_ref().map(lane),
                    lyapunov: out.lyapunov.as_ref().map(lane),
                    nis: est.nis.lane(l),
                    nees: None,
                    ekf_status: est.status[l],
                },
            );
        }
        if lost_any(&x, &r, &cfg.divergence) {
            check(lanes, |l| tracking(&lane_of(&x, l), &r, &cfg.divergence, t))?;
        }
        if k == steps {
            break;
        }
        let mut dist = [Disturbance::default(); MAX_LANES];
        for (d, io) in dist.iter_mut().zip(io.iter_mut()) {
            *d = {
                let mut d = io.noise.disturbance();
                if !io.wind.is_empty() {
                    // The scalar plant's time argument, rounded the same way.
                    let w = io.wind.velocity((t + ts) - ts);
                    for i in 0..3 {
                        d.force[i] += io.plant.drag[i] * w[i];
                    }
                }
                d
            };
        }
        let dist_l = Disturbance {
            force: [0, 1, 2].map(|i| L::from_lanes(|l| dist[l].force[i])),
            torque: [0, 1, 2].map(|i| L::from_lanes(|l| dist[l].torque[i])),
        };
        let u_l: Input<L> = pack(|l| produced[l]);
        x = sim.advance(&x, &u_l, &plant_params, &dist_l);
        if runaway_any(&x, &cfg.divergence) {
            check(lanes, |l| match runaway(&lane_of(&x, l), &cfg.divergence) {
                Some(kind) => Err(Divergence::at(t + ts, kind)),
                None => Ok(()),
            })?;
        }
    }
    Ok(())
}
