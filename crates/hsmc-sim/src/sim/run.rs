//! The step sequence, written once over a lane type `L`: `f64` is the
//! scalar run ([`super::simulate`]), a SIMD type runs several specs in
//! lockstep ([`super::lanes`]). The plant, the EKF and the controller
//! compute in `L`; noise, faults, wind, the divergence checks and the log
//! rows stay per lane in f64.

use super::divergence::{runaway, state_limits, Divergence, DivergenceKind};
use super::estimation::{Estimation, EstimationPeriod};
use super::plant::{PlantInput, SimPlant};
use super::stages::{estimate_finite, gate_thresholds, tracking, Sensor};
use super::{LogRow, ReferenceSeen, RunSpec};
use crate::config::DivergenceConfig;
use crate::faults::{ActuatorFaults, Fault, FaultConfig, SensorFaults, Wind};
use crate::fleet::FleetDraw;
use crate::noise::NoiseSources;
use hsmc_core::controllers::{AnyController, ControlOutput, Controller};
use hsmc_core::ekf::{ChannelMask, Ekf, EkfError};
use hsmc_core::estimator::{Estimator, FilterStep, UpdateStatus, MAX_ESTIMATE_DELAY};
use hsmc_core::math::all_finite;
use hsmc_core::mixer::ActuatorOutput;
use hsmc_core::model::Disturbance;
use hsmc_core::params::VehicleParams;
use hsmc_core::period::{period, Actuators, CommandGuard, ControlLaw};
use hsmc_core::real::{lane_of, pack, Lanes};
use hsmc_core::reference::{Gust, RefSample, Reference};
use hsmc_core::{Input, State};
use std::marker::PhantomData;

/// The widest lane type the loop runs in.
pub(super) const MAX_LANES: usize = 8;

/// The filter of the loop, with its delay line.
pub(super) type LoopEstimator<L> = Estimator<L, { MAX_ESTIMATE_DELAY + 1 }>;

/// The loop's heavy stages: inlined into the loop (the scalar runs), or
/// each a function of its own compiled for the lanes' instruction set
/// ([`super::lanes`]). Inlined, a lanes loop is one function that LLVM
/// takes minutes to optimize (its loop passes grow faster than the
/// function); in pieces it builds in seconds.
pub(super) trait Stages<L: Lanes> {
    fn before_control<F: FilterStep<L>>(
        est: &mut LoopEstimator<L>,
        step: &mut F,
    ) -> Result<State<L>, F::Error>;
    fn after_control<F: FilterStep<L>>(
        est: &mut LoopEstimator<L>,
        u: &Input<L>,
        step: &mut F,
    ) -> Result<(), F::Error>;
    fn control(c: &mut AnyController<L>, x: &State<L>, r: &RefSample<L>) -> ControlOutput<L>;
    fn advance(plant: &mut SimPlant<L>, a: &PlantInput<'_, L>) -> State<L>;
}

/// The stages inlined into the loop.
pub(super) struct Inlined;

impl<L: Lanes> Stages<L> for Inlined {
    #[inline(always)]
    fn before_control<F: FilterStep<L>>(
        est: &mut LoopEstimator<L>,
        step: &mut F,
    ) -> Result<State<L>, F::Error> {
        est.before_control(step)
    }
    #[inline(always)]
    fn after_control<F: FilterStep<L>>(
        est: &mut LoopEstimator<L>,
        u: &Input<L>,
        step: &mut F,
    ) -> Result<(), F::Error> {
        est.after_control(u, step)
    }
    #[inline(always)]
    fn control(c: &mut AnyController<L>, x: &State<L>, r: &RefSample<L>) -> ControlOutput<L> {
        c.update(x, r)
    }
    #[inline(always)]
    fn advance(plant: &mut SimPlant<L>, a: &PlantInput<'_, L>) -> State<L> {
        plant.advance_rigid_out_of_line(a)
    }
}

/// The controller of a lanes loop through its out-of-line stage.
struct LawOf<'a, L: Lanes, S>(&'a mut AnyController<L>, PhantomData<S>);

impl<L: Lanes, S: Stages<L>> ControlLaw<L> for LawOf<'_, L, S> {
    #[inline(always)]
    fn control(&mut self, x: &State<L>, r: &RefSample<L>) -> ControlOutput<L> {
        S::control(self.0, x, r)
    }
}

/// The simulator's guard: a command that is not finite stops the run,
/// naming the controller and the lanes it came out of.
struct StopOnNonFinite {
    controller: &'static str,
    t: f64,
}

impl<L: Lanes> CommandGuard<L> for StopOnNonFinite {
    type Error = Stop;

    #[inline(always)]
    fn check(
        &mut self,
        out: &ControlOutput<L>,
        act: ActuatorOutput<L>,
        _limits: &Actuators<L>,
    ) -> Result<ActuatorOutput<L>, Stop> {
        if !all_finite(out.u.as_slice()) {
            check(L::WIDTH, |l| {
                let u = lane_of(&out.u, l);
                if all_finite(u.as_slice()) {
                    return Ok(());
                }
                let kind = DivergenceKind::NonFiniteCommand {
                    controller: self.controller,
                    command: [u[0], u[1], u[2], u[3]],
                };
                Err(Divergence::at(self.t, kind))
            })?;
        }
        Ok(act)
    }
}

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

/// Why a run of the loop stopped early.
pub(super) enum Stop {
    /// These lanes diverged (index, divergence).
    Diverged(Vec<(usize, Divergence)>),
    /// A filter error at time `t` of all lanes' update together (which
    /// lane is not known unless there is one).
    Filter(f64, EkfError),
}

/// The per-lane checks of one stage over `lanes` lanes (all running: a
/// group stops at its first divergence): `Err` if any lane failed.
#[inline(always)]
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

/// What the filter reports per lane besides its estimate.
struct FilterReport<L> {
    nis: L,
    status: [UpdateStatus; MAX_LANES],
}

/// The simulator's filtering of one period over every lane: predict (with
/// `u`, if any) and fuse each lane's channels, stopping at a non-finite
/// estimate.
struct SimFilter<'a, L: Lanes> {
    y: &'a State<L>,
    masks: &'a [ChannelMask],
    ts: f64,
    t: f64,
    report: &'a mut FilterReport<L>,
}

impl<L: Lanes> FilterStep<L> for SimFilter<'_, L> {
    type Error = Stop;

    #[inline(always)]
    fn filter(&mut self, ekf: &mut Ekf<L>, u: Option<&Input<L>>) -> Result<(), Stop> {
        let (y, masks, t) = (self.y, self.masks, self.t);
        if let Some(u) = u {
            ekf.predict(u, L::lit(self.ts));
            if !all_finite(ekf.x.as_slice()) {
                check(L::WIDTH, |l| {
                    estimate_finite(&lane_of(&ekf.x, l), "prediction", t)
                })?;
            }
        }
        let report = &mut *self.report;
        if masks.iter().all(|&m| m == masks[0]) {
            let g = ekf
                .update_gated(y, masks[0])
                .map_err(|e| Stop::Filter(t, e))?;
            report.nis = g.nis;
            for l in 0..L::WIDTH {
                report.status[l] = UpdateStatus::of(g.dof, L::mask_lane(g.accepted, l));
            }
        } else {
            // Channels differ between lanes (dropouts): each lane alone.
            let mut nis = [0.0; MAX_LANES];
            for l in 0..L::WIDTH {
                let mut f = ekf.lane(l);
                let g = f
                    .update_gated(&lane_of(y, l), masks[l])
                    .map_err(|e| Stop::Filter(t, e))?;
                ekf.set_lane(l, &f);
                nis[l] = g.nis;
                report.status[l] = UpdateStatus::of(g.dof, g.accepted);
            }
            report.nis = L::from_lanes(|l| nis[l]);
        }
        if !all_finite(ekf.x.as_slice()) {
            check(L::WIDTH, |l| {
                estimate_finite(&lane_of(&ekf.x, l), "update", t)
            })?;
        }
        Ok(())
    }
}

/// Per-lane state of the stages that stay scalar.
struct LaneIo<'a> {
    noise: NoiseSources<'a>,
    sensor: Sensor,
    actuator_faults: ActuatorFaults,
    wind: Wind,
    plant: VehicleParams,
}

impl LaneIo<'_> {
    /// The disturbance over the period starting at `t` (the measured noise
    /// draw) and, for a plant that takes the wind through its airspeed, the
    /// wind velocity; the paper's plant takes the wind as the drag force on
    /// the air-relative velocity instead.
    #[inline(always)]
    fn disturbance(&mut self, t: f64, ts: f64, airspeed: bool) -> (Disturbance, [f64; 3]) {
        let mut d = self.noise.disturbance();
        let mut wind = [0.0; 3];
        if !self.wind.is_empty() {
            // Sampled at the period's start computed as its end minus ts
            // (the rounding every stored result was made with).
            let w = self.wind.velocity((t + ts) - ts);
            if airspeed {
                wind = w;
            } else {
                // Drag on the air-relative velocity: -K (v - w) = -K v + K w.
                for i in 0..3 {
                    d.force[i] += self.plant.drag[i] * w[i];
                }
            }
        }
        (d, wind)
    }
}

/// The wind faults of a run with its scenario's gusts (the gust hover's)
/// added: part of the scenario, so its fault-free flights fly them too.
fn with_gusts(gusts: &[Gust], mut faults: Vec<FaultConfig>) -> Vec<FaultConfig> {
    faults.extend(
        gusts
            .iter()
            .map(|g| FaultConfig::new(Fault::Gust { velocity: g.peak }, g.start, g.length)),
    );
    faults
}

/// Runs the loop over `specs` (one per lane; they share the
/// configuration, the controller, the reference and the duration) and
/// hands each lane's rows to `deliver`.
#[inline(always)]
pub(super) fn run<R: Reference, L: Lanes, S: Stages<L>>(
    specs: &[&RunSpec<'_, R>],
    deliver: &mut dyn FnMut(usize, &LogRow),
) -> Result<(), Stop> {
    let first = specs[0];
    let cfg = first.config;
    let sim = &cfg.simulation;
    let ts = sim.ts;
    let lanes = L::WIDTH;
    // Capped for safety; the configuration's validation rejects longer runs.
    let steps = (first.duration / ts).round().min(crate::config::MAX_STEPS) as usize;
    let vehicle = cfg.vehicle;
    let plant_vehicle = cfg.plant_vehicle();
    let dim = cfg.ekf.measurement.dim();
    let fleet: Vec<FleetDraw> = specs.iter().map(|s| cfg.fleet.draw(s.seed)).collect();
    let faults = with_gusts(
        first.reference.gusts(),
        cfg.fleet.with_turbulence(&cfg.faults),
    );
    // One generator per run; each of its sources (measurement, disturbance,
    // initial error, fleet) draws from its own stream of the seed.
    let mut io: Vec<LaneIo> = specs
        .iter()
        .zip(&fleet)
        .map(|(s, f)| LaneIo {
            noise: NoiseSources::with_replay(&cfg.noise, s.seed, s.noise_replay),
            sensor: Sensor {
                dim,
                faults: SensorFaults::new(&cfg.faults, &cfg.noise.measurement_std, dim, ts, s.seed),
            },
            actuator_faults: ActuatorFaults::new(&cfg.faults, ts),
            wind: Wind::new(&faults, ts, s.seed),
            plant: f.vehicle(&s.plant.unwrap_or(plant_vehicle)),
        })
        .collect();
    let mut x0_hat = [State::zeros(); MAX_LANES];
    for ((x, io), f) in x0_hat.iter_mut().zip(io.iter_mut()).zip(&fleet) {
        // The estimate starts where the flight starts (the first fix).
        *x = State::from(f.offset(&cfg.initial.estimate));
        if cfg.initial.sample_estimate_error {
            *x += io.noise.initial_error(&cfg.ekf.p0);
        }
    }
    let mut ekf = Ekf::new(vehicle.cast::<L>(), &cfg.ekf, pack(|l| x0_hat[l]));
    ekf.set_gate(gate_thresholds(cfg.ekf.gate_probability).map(|th| th.map(L::lit)));
    let seed = |l: usize| specs[l.min(specs.len() - 1)].seed;
    let mut estimation = Estimation::new(cfg, ekf, lanes, seed, &x0_hat);
    let mut report = FilterReport {
        nis: L::zero(),
        status: [UpdateStatus::Updated; MAX_LANES],
    };
    let mut controller = AnyController::<L>::new(
        first.controller,
        &cfg.controllers,
        &vehicle.cast::<L>(),
        L::lit(ts),
    );
    let plant_params = VehicleParams::<L>::from_lanes(|l| io[l].plant);
    let limits = Actuators {
        vehicle: plant_params,
        rotors: cfg.rotors.cast::<L>(),
    };
    let mut x: State<L> = pack(|l| State::from(fleet[l.min(lanes - 1)].offset(&cfg.initial.state)));
    let mut plant = {
        let l = |l: usize| l.min(lanes - 1);
        let airframe = |i: usize| fleet[l(i)].airframe(cfg.airframe_for(&io[l(i)].plant));
        SimPlant::<L>::new(cfg, airframe, &x)
    };
    let mut references = ReferenceSeen::new(first.reference, sim.reference_derivatives, ts);
    let mut y = [State::zeros(); MAX_LANES];
    let mut masks = [0 as ChannelMask; MAX_LANES];
    let masks = &mut masks[..lanes];
    let mut produced = [Input::zeros(); MAX_LANES];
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
        let mut step = SimFilter {
            y: &y_l,
            masks,
            ts,
            t,
            report: &mut report,
        };
        let mut stage = EstimationPeriod::<L, _, S> {
            estimation: &mut estimation,
            step: &mut step,
            plant: &plant,
            x0: &x0_hat,
            t,
            stages: PhantomData,
        };
        let mut guard = StopOnNonFinite {
            controller: first.controller.name(),
            t,
        };
        let law = &mut LawOf::<L, S>(&mut controller, PhantomData);
        let p = period(&mut stage, law, &mut guard, &limits, &r.cast::<L>())?;
        let (out, act) = (&p.control, &p.actuators);
        for (l, produced) in produced[..lanes].iter_mut().enumerate() {
            *produced = if io[l].actuator_faults.is_empty() {
                lane_of(&act.u, l)
            } else {
                let w = act.w.each_ref().map(|v| v.lane(l));
                io[l].actuator_faults.apply(t, &w, &cfg.rotors)
            };
        }
        for l in 0..lanes {
            let lane = |v: &L| v.lane(l);
            let x_l = lane_of(&x, l);
            let paper = (report.nis.lane(l), report.status[l]);
            let e = estimation.log(l, paper, &x_l, first.nees, &x0_hat[l]);
            deliver(
                l,
                &LogRow {
                    t,
                    x: x_l,
                    x_hat: e.x_hat,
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
                    nis: e.nis,
                    nees: e.nees,
                    ekf_status: e.status,
                    plant: plant.log(l),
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
        let mut wind = [[0.0; 3]; MAX_LANES];
        for ((d, w), io) in dist.iter_mut().zip(wind.iter_mut()).zip(io.iter_mut()) {
            (*d, *w) = io.disturbance(t, ts, plant.takes_airspeed());
        }
        let dist_l = Disturbance {
            force: [0, 1, 2].map(|i| L::from_lanes(|l| dist[l].force[i])),
            torque: [0, 1, 2].map(|i| L::from_lanes(|l| dist[l].torque[i])),
        };
        let u_l: Input<L> = pack(|l| produced[l]);
        let input = PlantInput {
            x: &x,
            u: &u_l,
            params: &plant_params,
            dist: &dist_l,
            wind: &wind,
            ts: L::lit(ts),
        };
        x = S::advance(&mut plant, &input);
        if runaway_any(&x, &cfg.divergence) {
            check(lanes, |l| match runaway(&lane_of(&x, l), &cfg.divergence) {
                Some(kind) => Err(Divergence::at(t + ts, kind)),
                None => Ok(()),
            })?;
        }
    }
    Ok(())
}
