//! Gain tuning with CMA-ES (`hsmc tune`): a derivative-free search over a
//! controller's gains, each candidate flown on every chosen scenario and
//! seed, with one objective and one budget for every controller.
//!
//! The search runs in a normalised space: gain `g = g0 · 10^u` with the
//! paper's value `g0` and `u ∈ [-1, 1]` (a decade either way, log-uniform),
//! so every gain keeps the sign the stability proofs ask for (all the tuned
//! gains are positive) and the bounds are the same for all. A candidate
//! outside the box is clamped onto it and penalised by its squared distance.

use hsmc_core::controllers::ControllerKind;
use hsmc_core::reference::Scenario;
use hsmc_sim::batch::{run_all, Batch, RunFold};
use hsmc_sim::config::{Config, ConfigError};
use hsmc_sim::runner::spec_for;
use hsmc_sim::sim::LogRow;
use hsmc_sim::user_reference::ReferenceSource;
use serde::Serialize;

mod batched;
mod checks;
mod space;
use checks::check_objective;
pub use checks::{check_training, MAX_SEEDS};
pub mod text;
pub use batched::{tune_batched, EvaluateBatch};
pub use space::{patch, search_space, Gain};

/// Half-width of the search box in decades.
pub const DECADES: f64 = 1.0;
/// Cost per squared decade a candidate lies outside the search box.
pub const OUTSIDE_PENALTY: f64 = 100.0;
/// Cost of a diverged run: this plus the same times the share of the run it
/// did not fly.
pub const DIVERGED_COST: f64 = 100.0;
/// Share of steps with the thrust at a limit allowed without penalty.
pub const LIMIT_SHARE_FREE: f64 = 0.02;
/// Penalty per unit of limit share beyond [`LIMIT_SHARE_FREE`].
pub const LIMIT_PENALTY: f64 = 10.0;
/// Variation of the applied thrust, Σ|ΔFz| / T (N/s), allowed without
/// penalty: far above the smooth laws (0.4-10 N/s with the paper's or tuned
/// gains), below SO-SMC-EKF's switching (590-680 N/s with the paper's gains).
pub const CHATTER_FREE: f64 = 100.0;
/// Penalty per N/s of thrust variation beyond [`CHATTER_FREE`]: 1 for
/// 100 N/s more, about the objective's value at its optimum (with 1e-3 the
/// search bought 0.02 of RMSE objective with SO-SMC-EKF switching 50 % more
/// than with the paper's gains).
pub const CHATTER_PENALTY: f64 = 1e-2;

/// The target objective aims this far inside the target, so that seeds
/// other than the training ones meet it too.
pub const TARGET_MARGIN: f64 = 0.95;
/// Penalty of the target objective per unit of relative excess.
pub const TARGET_PENALTY: f64 = 10.0;

/// The target objective of one run with per-axis `rmse` (NaN for a
/// controller without published targets, which [`tune`] refuses first).
pub fn target_objective(rmse: &[f64; 4], scenario: Scenario, kind: ControllerKind) -> f64 {
    let scale = crate::published::median_published(scenario);
    let target = crate::published::target_rmse(scenario, kind).unwrap_or([f64::NAN; 4]);
    (0..4)
        .map(|a| {
            rmse[a] / scale[a] / 4.0
                + TARGET_PENALTY * (rmse[a] / (TARGET_MARGIN * target[a]) - 1.0).max(0.0)
        })
        .sum()
}

/// What a candidate is judged on (per run; the mean over runs is minimised).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[serde(rename_all = "kebab-case")]
pub enum Objective {
    /// Each axis's RMSE relative to the median of the five published
    /// methods' on that scenario (one scale for every controller), averaged
    /// over x, y, z, psi, plus [`TARGET_PENALTY`] per unit by which an axis
    /// exceeds [`TARGET_MARGIN`] × the method's target (20 % below its
    /// published RMSE on x and y, no worse on z and psi; `published`).
    Target,
    /// RMSE x + y + z (m) + psi (rad).
    Rmse,
    /// Σ over x, y, z, psi of ∫ t |e| dt / T² (time-weighted: late errors
    /// cost more), in m (rad for psi).
    Itae,
    /// RMSE objective + 0.1 × RMS((Fz - m g) / m g) + 10 × RMS |torque|
    /// (N·m): does not reward chattering or hard thrust.
    EffortWeighted,
}

impl Objective {
    pub fn name(self) -> &'static str {
        match self {
            Objective::Target => "target",
            Objective::Rmse => "rmse",
            Objective::Itae => "itae",
            Objective::EffortWeighted => "effort-weighted",
        }
    }
}

/// How one candidate did, averaged over its runs.
#[derive(Clone, Debug, Default, Serialize, PartialEq)]
pub struct Evaluation {
    /// The minimised value (objective plus penalties).
    pub cost: f64,
    /// The objective alone, over the runs that finished.
    pub objective: f64,
    pub rmse: [f64; 4],
    /// ∫ Fz² dt / T (N²), mean over runs.
    pub effort: f64,
    /// Share of steps with Fz at a limit.
    pub limit_share: f64,
    /// Σ|ΔFz| / T of the applied thrust (N/s), mean over runs.
    pub fz_variation: f64,
    pub diverged: usize,
    pub runs: usize,
}

/// Per-run accumulator of what the objectives need.
#[derive(Default)]
struct RunCost {
    tracking: hsmc_sim::metrics::TrackingSums,
    itae: [f64; 4],
    thrust_dev: f64,
    torque: f64,
    effort: f64,
    clamped: usize,
    fz_variation: hsmc_sim::metrics::ThrustVariation,
}

impl RunCost {
    fn push(&mut self, r: &LogRow, hover: f64, ts: f64) {
        let errors = self.tracking.push(r);
        for (a, e) in errors.into_iter().enumerate() {
            self.itae[a] += r.t * e.abs() * ts;
        }
        let d = (r.u[0] - hover) / hover;
        self.thrust_dev += d * d;
        self.torque += r.u[1] * r.u[1] + r.u[2] * r.u[2] + r.u[3] * r.u[3];
        self.effort += r.u[0] * r.u[0] * ts;
        self.clamped += usize::from(r.thrust_clamped);
        self.fz_variation.push(r.u[0]);
    }
}

/// One run's cost, folded row by row.
struct CostFold {
    acc: RunCost,
    hover: f64,
    ts: f64,
    scenario: Scenario,
    kind: ControllerKind,
    duration: f64,
    objective: Objective,
}

impl RunFold for CostFold {
    type Out = Evaluation;
    fn push(&mut self, r: &LogRow) {
        self.acc.push(r, self.hover, self.ts);
    }
    fn finish(self, res: Result<(), hsmc_sim::sim::Divergence>) -> Evaluation {
        let CostFold {
            acc,
            scenario,
            kind,
            duration,
            objective,
            ..
        } = self;
        run_evaluation(&acc, &res, scenario, kind, duration, objective)
    }
}

/// The cost and figures of one run from its accumulated costs.
fn run_evaluation(
    acc: &RunCost,
    res: &Result<(), hsmc_sim::sim::Divergence>,
    s: Scenario,
    kind: ControllerKind,
    duration: f64,
    objective: Objective,
) -> Evaluation {
    let n = acc.tracking.n.max(1) as f64;
    let rmse = acc.tracking.rmse();
    let obj = match objective {
        Objective::Target => target_objective(&rmse, s, kind),
        Objective::Rmse => rmse.iter().sum(),
        Objective::Itae => acc.itae.iter().sum::<f64>() / (duration * duration),
        Objective::EffortWeighted => {
            rmse.iter().sum::<f64>()
                + 0.1 * (acc.thrust_dev / n).sqrt()
                + 10.0 * (acc.torque / n).sqrt()
        }
    };
    let share = acc.clamped as f64 / n;
    let chatter = acc.fz_variation.total / duration;
    let mut cost = obj
        + LIMIT_PENALTY * (share - LIMIT_SHARE_FREE).max(0.0)
        + CHATTER_PENALTY * (chatter - CHATTER_FREE).max(0.0);
    let diverged = match res {
        Ok(()) => false,
        Err(d) => {
            cost = DIVERGED_COST * (2.0 - d.t / duration);
            true
        }
    };
    if !cost.is_finite() {
        cost = 2.0 * DIVERGED_COST;
    }
    Evaluation {
        cost,
        objective: obj,
        rmse,
        effort: acc.effort / duration,
        limit_share: share,
        fz_variation: chatter,
        diverged: usize::from(diverged),
        runs: 1,
    }
}

/// Flies `cfg` (the preset with the candidate's patch) for `kind` on every
/// scenario and seed, in parallel.
pub fn evaluate(
    cfg: &Config,
    kind: ControllerKind,
    scenarios: &[Scenario],
    seeds: &[u64],
    objective: Objective,
) -> Result<Evaluation, ConfigError> {
    check_training(scenarios, seeds)?;
    let resolved: Vec<(Scenario, Config, ReferenceSource)> = scenarios
        .iter()
        .map(|&s| {
            Ok((
                s,
                cfg.resolve(kind, s.name())?,
                ReferenceSource::Scenario(s),
            ))
        })
        .collect::<Result<_, ConfigError>>()?;
    // One batch per scenario (its seeds side by side in SIMD lanes where
    // the CPU has them); one Evaluation per run (runs = 1), averaged below
    // in a fixed order.
    let batches: Vec<_> = resolved
        .iter()
        .map(|(s, resolved, src)| {
            let duration = hsmc_sim::runner::duration_of(resolved, src);
            Batch {
                runs: seeds.len(),
                spec: move |i: usize| spec_for(resolved, src, kind).seed(seeds[i]),
                fold: move |_| CostFold {
                    acc: RunCost::default(),
                    hover: resolved.vehicle.hover_thrust(),
                    ts: resolved.simulation.ts,
                    scenario: *s,
                    kind,
                    duration,
                    objective,
                },
            }
        })
        .collect();
    let results: Vec<Evaluation> = run_all(&batches, &|| {}).into_iter().flatten().collect();
    let runs = results.len();
    let m = runs.max(1) as f64;
    let finished: Vec<_> = results.iter().filter(|r| r.diverged == 0).collect();
    let f = finished.len().max(1) as f64;
    let mut e = Evaluation {
        runs,
        diverged: runs - finished.len(),
        ..Default::default()
    };
    for r in &results {
        e.cost += r.cost / m;
    }
    for r in &finished {
        e.objective += r.objective / f;
        for a in 0..4 {
            e.rmse[a] += r.rmse[a] / f;
        }
        e.effort += r.effort / f;
        e.limit_share += r.limit_share / f;
        e.fz_variation += r.fz_variation / f;
    }
    if finished.is_empty() {
        // No run finished: nothing measured (0 would read as perfect).
        e.objective = f64::NAN;
        e.rmse = [f64::NAN; 4];
        e.effort = f64::NAN;
        e.limit_share = f64::NAN;
        e.fz_variation = f64::NAN;
    }
    Ok(e)
}

/// How the candidate `gains` (one per gain of [`search_space`], in its
/// order) does for `kind` over `base`: what [`tune`] scores a candidate
/// with.
pub fn evaluate_gains(
    base: &Config,
    kind: ControllerKind,
    gains: &[f64],
    scenarios: &[Scenario],
    seeds: &[u64],
    objective: Objective,
) -> Result<Evaluation, ConfigError> {
    let space = search_space(base, kind);
    if gains.len() != space.len() {
        let names: Vec<String> = space.iter().map(|g| g.label()).collect();
        return Err(hsmc_sim::config::invalid(
            "gains",
            format!(
                "{} takes {} gains ({}), not {}",
                kind.name(),
                space.len(),
                names.join(", "),
                gains.len()
            ),
        ));
    }
    let cfg = base.overlay_table(&patch(base, kind, &space, gains), "tune")?;
    evaluate(&cfg, kind, scenarios, seeds, objective)
}

/// What `hsmc tune` asks for.
pub struct TuneRequest<'a> {
    pub base: &'a Config,
    pub kind: ControllerKind,
    pub scenarios: &'a [Scenario],
    pub seeds: &'a [u64],
    pub objective: Objective,
    /// Candidate evaluations (each flies every scenario and seed).
    pub budget: usize,
    /// Seed of the search itself.
    pub seed: u64,
}

/// The search's result.
#[derive(Clone, Debug, Serialize)]
pub struct TuneResult {
    pub space: Vec<Gain>,
    pub best: Vec<f64>,
    pub before: Evaluation,
    pub after: Evaluation,
    /// Cost of every evaluation, in order.
    pub history: Vec<f64>,
}

/// The minimised cost of the normalised point `u` whose clamped gains
/// scored `cost`: a point outside the box costs [`OUTSIDE_PENALTY`] per
/// squared decade it lay outside.
fn penalised(cost: f64, outside: f64) -> f64 {
    cost + OUTSIDE_PENALTY * outside
}

/// The search's result (gains, evaluation), or its start if the result
/// costs more: a tuning is never reported worse than where it started.
fn no_worse(
    start: (Vec<f64>, Evaluation),
    found: (Vec<f64>, Evaluation),
) -> (Vec<f64>, Evaluation) {
    if found.1.cost > start.1.cost {
        start
    } else {
        found
    }
}

/// Gains of the normalised point `u` (clamped to the box) and the
/// squared distance it lay outside.
fn gains_of(space: &[Gain], u: &[f64]) -> (Vec<f64>, f64) {
    let mut out = 0.0;
    let g = space
        .iter()
        .zip(u)
        .map(|(g, &x)| {
            let c = x.clamp(-DECADES, DECADES);
            out += (x - c) * (x - c);
            g.initial * 10f64.powf(c)
        })
        .collect();
    (g, out)
}

/// Runs CMA-ES over the gains of `req.kind`; `tick` is called after each
/// evaluation. Deterministic for a given request (the search is sequential,
/// each evaluation's runs parallel and order-independent).
pub fn tune(
    req: &TuneRequest,
    tick: &(dyn Fn(usize, f64) + Sync),
) -> Result<TuneResult, ConfigError> {
    check_objective(req)?;
    check_training(req.scenarios, req.seeds)?;
    space::check_start(req.base, req.kind)?;
    let space = search_space(req.base, req.kind);
    let score = |gains: &[f64]| -> Result<Evaluation, ConfigError> {
        evaluate_gains(
            req.base,
            req.kind,
            gains,
            req.scenarios,
            req.seeds,
            req.objective,
        )
    };
    let initial: Vec<f64> = space.iter().map(|g| g.initial).collect();
    let before = score(&initial)?;
    let history = std::sync::Mutex::new(Vec::new());
    let failure = std::sync::Mutex::new(None);
    let dim = space.len();
    let objective = |u: &cmaes::DVector<f64>| -> f64 {
        let (gains, outside) = gains_of(&space, u.as_slice());
        let scored = match score(&gains) {
            Ok(e) => e.cost,
            Err(err) => {
                // A candidate the validation refuses (cannot happen inside
                // the box, but never silently): worst cost, and reported.
                failure
                    .lock()
                    .unwrap_or_else(|p| p.into_inner())
                    .get_or_insert(err);
                4.0 * DIVERGED_COST
            }
        };
        let cost = penalised(scored, outside);
        let mut h = history.lock().unwrap_or_else(|p| p.into_inner());
        h.push(cost);
        tick(h.len(), cost);
        cost
    };
    let mut state = search(req, dim, objective)
        .map_err(|e| hsmc_sim::config::invalid("tune", format!("cannot start CMA-ES: {e:?}")))?;
    // Generation by generation (as `run` does), so that a binding's
    // Ctrl-C (`hsmc_sim::batch::cancel`) ends the search too.
    let results = loop {
        if let Some(done) = state.next() {
            break done;
        }
        if hsmc_sim::batch::cancelled() {
            return Err(hsmc_sim::config::invalid("tune", "cancelled".into()));
        }
    };
    if let Some(err) = failure.into_inner().unwrap_or_else(|p| p.into_inner()) {
        return Err(err);
    }
    finish(
        space,
        (initial, before),
        &best_point(results, dim),
        score,
        history.into_inner().unwrap_or_else(|p| p.into_inner()),
    )
}

/// The CMA-ES search of `req` over `dim` normalised gains: one place for
/// its options, so that [`tune`] and [`tune_batched`] search alike.
fn search<F: cmaes::ObjectiveFunction>(
    req: &TuneRequest,
    dim: usize,
    objective: F,
) -> Result<cmaes::CMAES<F>, cmaes::options::InvalidOptionsError> {
    cmaes::CMAESOptions::new(vec![0.0; dim], 0.3)
        .seed(req.seed)
        .max_function_evals(req.budget)
        .build(objective)
}

/// The best point the search found (the start if none).
fn best_point(done: cmaes::TerminationData, dim: usize) -> Vec<f64> {
    done.overall_best
        .map(|b| b.point.iter().copied().collect())
        .unwrap_or_else(|| vec![0.0; dim])
}

/// The result of a search that ended at `best_u`: its gains scored by
/// `score`, or the start if they cost more.
fn finish<E>(
    space: Vec<Gain>,
    (initial, before): (Vec<f64>, Evaluation),
    best_u: &[f64],
    mut score: impl FnMut(&[f64]) -> Result<Evaluation, E>,
    history: Vec<f64>,
) -> Result<TuneResult, E> {
    let (found, _) = gains_of(&space, best_u);
    let found_score = score(&found)?;
    let (best, after) = no_worse((initial, before.clone()), (found, found_score));
    Ok(TuneResult {
        space,
        best,
        before,
        after,
        history,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn gain(initial: f64) -> Gain {
        Gain {
            section: "s",
            field: "k",
            elements: &[],
            initial,
        }
    }

    /// A run that finished with a non-finite objective costs twice a
    /// diverged run's base cost.
    #[test]
    fn a_non_finite_objective_costs_twice_the_divergence_cost() {
        let acc = RunCost {
            tracking: hsmc_sim::metrics::TrackingSums {
                n: 10,
                sq: [f64::NAN; 4],
                last: [0.0; 4],
            },
            ..Default::default()
        };
        let e = run_evaluation(
            &acc,
            &Ok(()),
            Scenario::Square,
            ControllerKind::Ahsmc,
            60.0,
            Objective::Rmse,
        );
        assert_eq!(e.cost, 2.0 * DIVERGED_COST);
        assert_eq!(e.diverged, 0);
    }

    #[test]
    fn a_result_that_costs_more_than_the_start_is_replaced_by_the_start() {
        let at = |cost: f64| Evaluation {
            cost,
            ..Default::default()
        };
        let start = (vec![1.0], at(2.0));
        assert_eq!(no_worse(start.clone(), (vec![3.0], at(2.5))), start);
        assert_eq!(
            no_worse(start.clone(), (vec![3.0], at(1.5))),
            (vec![3.0], at(1.5))
        );
        // A tie keeps what the search found.
        assert_eq!(no_worse(start, (vec![3.0], at(2.0))).0, vec![3.0]);
    }

    /// Inside the box a point maps to `g0 · 10^u` at no cost; outside, it
    /// is clamped to the box and costs more the farther out it lies, by
    /// [`OUTSIDE_PENALTY`] per squared decade.
    #[test]
    fn a_point_outside_the_box_is_clamped_and_costs_more_with_distance() {
        let space = [gain(2.0), gain(0.5)];
        let (g, out) = gains_of(&space, &[0.5, -1.0]);
        assert_eq!(out, 0.0);
        assert!((g[0] - 2.0 * 10f64.sqrt()).abs() < 1e-12 && (g[1] - 0.05).abs() < 1e-15);
        let mut last = penalised(1.0, out);
        assert_eq!(last, 1.0);
        for d in [0.1, 0.5, 1.0, 3.0] {
            let (g, out) = gains_of(&space, &[1.0 + d, -1.0 - d]);
            assert_eq!(g, vec![20.0, 0.05], "clamped onto the box");
            assert!((out - 2.0 * d * d).abs() < 1e-12, "{out}");
            let cost = penalised(1.0, out);
            assert!((cost - (1.0 + OUTSIDE_PENALTY * 2.0 * d * d)).abs() < 1e-9);
            assert!(cost > last, "{d} decades out: {cost} not above {last}");
            last = cost;
        }
    }
}
