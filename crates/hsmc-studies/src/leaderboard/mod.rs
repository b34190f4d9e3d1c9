//! The leaderboard (`hsmc leaderboard`): every controller with the paper's
//! gains and with its tuned gains, on held-out seeds, in the nominal case
//! and under every row of the fault suite (which holds the pose-only EKF and
//! the ±30 % plant perturbation); per cell the mean RMSE with a bootstrap
//! interval, the divergence share with a Wilson interval and a rank with
//! ties.

mod columns;
pub(crate) mod merge;
pub mod prepared;
pub mod report;
mod row;
pub mod stats;

pub use columns::{CellColumn, CELL_COLUMNS};
pub use prepared::default_scenarios;
pub use row::CSV_HEADER;

use crate::suite::{standard_suite, SuiteEntry};
use hsmc_core::controllers::ControllerKind;
use hsmc_core::idx;
use hsmc_core::reference::Scenario;
use hsmc_sim::batch::{self, fold_group, Batch, RunFold};
use hsmc_sim::config::{Config, ConfigError};
use hsmc_sim::fault_suite::suite_for;
use hsmc_sim::metrics::{MetricsAccumulator, ThrustVariation};
use hsmc_sim::runner::spec_for;
use hsmc_sim::sim::LogRow;
use hsmc_sim::user_reference::ReferenceSource;
use serde::Serialize;
use stats::{bootstrap_mean, ranks, wilson, Estimate, Standing};

pub use crate::tuned::TUNED_TOML;

/// Which gains an entry flies.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Gains {
    Paper,
    Tuned,
    /// The paper's gains on the published model (`paper` preset), nominal
    /// only and not ranked: what the paper's remarks were made on.
    PublishedModel,
}

impl Gains {
    pub fn name(self) -> &'static str {
        match self {
            Gains::Paper => "paper",
            Gains::Tuned => "tuned",
            Gains::PublishedModel => "published model",
        }
    }
}

/// A condition: the nominal case or one row of the fault suite.
#[derive(Clone, Debug)]
pub struct Condition {
    pub name: &'static str,
    pub severity: String,
    pub entry: Option<SuiteEntry>,
}

/// The nominal case, then the pose-only EKF and the ±30 % perturbation,
/// then the other rows of the fault suite in its order.
pub fn standard_conditions() -> Vec<Condition> {
    conditions_of(standard_suite(), PAPER_NOMINAL.to_string())
}

const PAPER_NOMINAL: &str = "no fault, the paper's plant and full-state measurement";

/// [`standard_conditions`] for the fault suite `cfg`'s sensors fly
/// ([`suite_for`]): on the IMU EKF, its own sensor faults replace the paper
/// measurement's.
pub fn conditions_for(cfg: &hsmc_sim::config::Config) -> Vec<Condition> {
    use hsmc_sim::config::SensorSuite;
    let suite = cfg.sensors.suite;
    let nominal = match (cfg.plant.model.is_paper(), suite) {
        (true, _) => PAPER_NOMINAL.to_string(),
        (false, SensorSuite::Paper) => {
            format!("no fault, the rigid body and {}", suite.described())
        }
        (false, _) => format!("no fault, the rigid body, {}", suite.described()),
    };
    conditions_of(suite_for(cfg), nominal)
}

fn conditions_of(mut suite: Vec<SuiteEntry>, nominal: String) -> Vec<Condition> {
    let mut v = vec![Condition {
        name: "nominal",
        severity: nominal,
        entry: None,
    }];
    for first in ["pose_only", "mismatch"] {
        if let Some(i) = suite.iter().position(|e| e.name == first) {
            let e = suite.remove(i);
            v.push(Condition {
                name: e.name,
                severity: e.severity.to_string(),
                entry: Some(e),
            });
        }
    }
    v.extend(suite.into_iter().map(|e| Condition {
        name: e.name,
        severity: e.severity.to_string(),
        entry: Some(e),
    }));
    v
}

/// One run's figures.
#[derive(Clone, Debug, Default)]
pub struct RunScore {
    pub diverged: bool,
    /// RMSE x, y, z (m), psi (rad).
    pub rmse: [f64; 4],
    /// Largest overshoot over x, y, z of the steps (%), step scenarios.
    pub overshoot: Option<f64>,
    /// Peak-to-peak of x and y over the run's second half divided by the
    /// reference's: below 1, the vehicle flies a smaller circle.
    pub amplitude: [f64; 2],
    /// Σ |ΔFz| / T (N/s) of the applied thrust: how much it moves
    /// (chattering).
    pub fz_variation: f64,
    /// Largest applied thrust (N).
    pub fz_max: f64,
    /// Share of steps with the thrust at a limit.
    pub limit_share: f64,
}

impl RunScore {
    /// RMSE of the position error's norm (m).
    pub fn position_rmse(&self) -> f64 {
        (self.rmse[0].powi(2) + self.rmse[1].powi(2) + self.rmse[2].powi(2)).sqrt()
    }
}

/// Peak-to-peak of x, y (flown and reference) over the second half.
struct Extent {
    half: f64,
    lo: [f64; 4],
    hi: [f64; 4],
}

impl Extent {
    fn push(&mut self, r: &LogRow) {
        if r.t < self.half {
            return;
        }
        let v = [
            r.x[idx::X],
            r.x[idx::Y],
            r.reference.pos[0],
            r.reference.pos[1],
        ];
        for i in 0..4 {
            self.lo[i] = self.lo[i].min(v[i]);
            self.hi[i] = self.hi[i].max(v[i]);
        }
    }

    fn ratio(&self, i: usize) -> f64 {
        let reference = self.hi[i + 2] - self.lo[i + 2];
        if reference > 1e-9 {
            (self.hi[i] - self.lo[i]) / reference
        } else {
            f64::NAN
        }
    }
}

/// Flies one run of `cfg` (resolved) and scores it.
pub fn score_run(
    cfg: &Config,
    src: &ReferenceSource,
    kind: ControllerKind,
    seed: u64,
    plant: Option<hsmc_core::params::VehicleParams>,
) -> RunScore {
    score_runs(cfg, src, kind, &[(seed, plant)]).remove(0)
}

/// What a run's score is accumulated from, row by row.
struct ScoreFold {
    metrics: MetricsAccumulator,
    extent: Extent,
    variation: ThrustVariation,
    fz_max: f64,
    duration: f64,
}

impl ScoreFold {
    fn new(ts: f64, duration: f64) -> Self {
        ScoreFold {
            metrics: MetricsAccumulator::new(ts),
            extent: Extent {
                half: duration / 2.0,
                lo: [f64::INFINITY; 4],
                hi: [f64::NEG_INFINITY; 4],
            },
            variation: ThrustVariation::default(),
            fz_max: f64::NEG_INFINITY,
            duration,
        }
    }
}

impl RunFold for ScoreFold {
    type Out = RunScore;
    fn push(&mut self, r: &LogRow) {
        self.metrics.push(r);
        self.extent.push(r);
        self.variation.push(r.u[0]);
        self.fz_max = self.fz_max.max(r.u[0]);
    }
    fn finish(self, res: Result<(), hsmc_sim::sim::Divergence>) -> RunScore {
        let m = self.metrics.finish();
        let mut s = RunScore {
            diverged: res.is_err() || m.is_none(),
            fz_variation: self.variation.total / self.duration,
            fz_max: self.fz_max,
            amplitude: [self.extent.ratio(0), self.extent.ratio(1)],
            ..Default::default()
        };
        if let Some(m) = m {
            s.rmse = [0, 1, 2, 3].map(|a| m.axis(a).rmse);
            s.overshoot = [&m.x, &m.y, &m.z]
                .iter()
                .filter_map(|a| a.overshoot)
                .reduce(f64::max);
            s.limit_share = m.thrust_clamped_fraction;
            s.diverged |= !s.rmse.iter().all(|v| v.is_finite());
        }
        s
    }
}

/// Flies runs `(seed, plant)` of `cfg` (resolved), side by side in SIMD
/// lanes where the CPU has them, and scores each as [`score_run`] would.
pub fn score_runs(
    cfg: &Config,
    src: &ReferenceSource,
    kind: ControllerKind,
    runs: &[(u64, Option<hsmc_core::params::VehicleParams>)],
) -> Vec<RunScore> {
    let specs: Vec<_> = runs
        .iter()
        .map(|&(seed, plant)| spec_for(cfg, src, kind).seed(seed).plant(plant))
        .collect();
    let duration = specs.first().map_or(0.0, |s| s.duration);
    let folds = runs
        .iter()
        .map(|_| ScoreFold::new(cfg.simulation.ts, duration))
        .collect();
    fold_group(&specs, folds)
}

/// One cell: an entry (controller, gains) in a condition on a scenario.
#[derive(Clone, Debug, Serialize)]
pub struct Cell {
    pub scenario: String,
    pub condition: String,
    pub controller: String,
    pub gains: Gains,
    pub runs: usize,
    pub diverged: usize,
    pub divergence: Estimate,
    /// Position RMSE (norm over x, y, z) of the runs that finished (m).
    pub position_rmse: Estimate,
    /// Per-axis RMSE x, y, z (m), psi (rad) of the runs that finished.
    pub rmse: [Estimate; 4],
    /// Mean of the largest overshoot of x, y, z (%), step scenarios.
    pub overshoot: Option<f64>,
    /// Mean peak-to-peak ratio of x and y over the second half.
    pub amplitude: [f64; 2],
    pub fz_variation: f64,
    pub fz_max: f64,
    pub limit_share: f64,
    /// Among the entries (two per controller) of this scenario and
    /// condition (ties share).
    pub rank: usize,
    /// Why the condition could not run with this entry (else None).
    pub not_applicable: Option<String>,
}

/// What `hsmc leaderboard` asks for.
pub struct LeaderboardRequest<'a> {
    /// Preset with the paper's gains.
    pub paper: &'a Config,
    /// The same with the tuned gains.
    pub tuned: &'a Config,
    /// The published model (`paper` preset), flown in the nominal case.
    pub published: Option<&'a Config>,
    pub scenarios: &'a [Scenario],
    pub conditions: &'a [Condition],
    /// The controllers ranked (the paper's five on the paper's vehicle:
    /// the tuned gains and the targets are theirs).
    pub kinds: &'a [ControllerKind],
    pub runs: usize,
    /// Seeds `base_seed..base_seed + runs` (held out: the tuning used 0..9).
    pub base_seed: u64,
}

fn mean(v: impl Iterator<Item = f64>) -> f64 {
    let (mut s, mut n) = (0.0, 0usize);
    for x in v.filter(|x| x.is_finite()) {
        s += x;
        n += 1;
    }
    if n == 0 {
        f64::NAN
    } else {
        s / n as f64
    }
}

/// The cell of `scores` (one per seed).
fn cell(
    scenario: Scenario,
    condition: &Condition,
    kind: ControllerKind,
    gains: Gains,
    scores: &[RunScore],
    seed: u64,
) -> Cell {
    let ok: Vec<&RunScore> = scores.iter().filter(|s| !s.diverged).collect();
    let boot = |f: &dyn Fn(&RunScore) -> f64, salt: u64| {
        let v: Vec<f64> = ok.iter().map(|s| f(s)).collect();
        bootstrap_mean(&v, seed.wrapping_mul(31).wrapping_add(salt))
    };
    let diverged = scores.len() - ok.len();
    Cell {
        scenario: scenario.name().into(),
        condition: condition.name.into(),
        controller: kind.name().into(),
        gains,
        runs: scores.len(),
        diverged,
        divergence: wilson(diverged, scores.len()),
        position_rmse: boot(&|s| s.position_rmse(), 0),
        rmse: [0, 1, 2, 3].map(|a| boot(&|s| s.rmse[a], 1 + a as u64)),
        overshoot: ok
            .iter()
            .any(|s| s.overshoot.is_some())
            .then(|| mean(ok.iter().filter_map(|s| s.overshoot))),
        amplitude: [0, 1].map(|i| mean(ok.iter().map(|s| s.amplitude[i]))),
        fz_variation: mean(ok.iter().map(|s| s.fz_variation)),
        fz_max: scores.iter().map(|s| s.fz_max).fold(f64::NAN, f64::max),
        limit_share: mean(ok.iter().map(|s| s.limit_share)),
        rank: 0,
        not_applicable: None,
    }
}

/// Ranks the cells of one scenario and condition; a cell that could not
/// run, and the published model, get rank 0 and are left out.
fn rank_group(group: &mut [Cell]) {
    let ran: Vec<usize> = (0..group.len())
        .filter(|&i| group[i].not_applicable.is_none() && group[i].gains != Gains::PublishedModel)
        .collect();
    let standings: Vec<Standing> = ran.iter().map(|&i| group[i].standing()).collect();
    for (&i, r) in ran.iter().zip(ranks(&standings)) {
        group[i].rank = r;
    }
}

/// Runs every scenario × condition × controller × gains over the seeds, in
/// parallel (each run on its own seed, so the result does not depend on
/// the number of threads), and ranks them; `tick` is called after each run.
pub fn run_leaderboard(
    req: &LeaderboardRequest,
    tick: &(dyn Fn() + Sync),
) -> Result<Vec<Cell>, ConfigError> {
    let mut cells: Vec<Cell> = run_cells(req, &|_| true, tick)?
        .into_iter()
        .map(|(_, c)| c)
        .collect();
    rank_cells(&mut cells);
    Ok(cells)
}

/// The cells of the leaderboard in the order [`run_leaderboard`] lists
/// them, each with its index, but only those `pick` takes (the others are
/// not flown), unranked. A cell's runs and its bootstrap stream depend on
/// its index only, so any split of the cells gives the same cells.
pub fn run_cells(
    req: &LeaderboardRequest,
    pick: &dyn Fn(usize) -> bool,
    tick: &(dyn Fn() + Sync),
) -> Result<Vec<(usize, Cell)>, ConfigError> {
    let mut cells = Vec::new();
    let mut stream = 0u64;
    for &scenario in req.scenarios {
        let src = ReferenceSource::Scenario(scenario);
        for condition in req.conditions {
            let mut sets = vec![(Gains::Paper, req.paper), (Gains::Tuned, req.tuned)];
            if let (None, Some(p)) = (&condition.entry, req.published) {
                sets.push((Gains::PublishedModel, p));
            }
            for (gains, base) in sets {
                let cfg = match &condition.entry {
                    Some(e) => e.configs(base).0,
                    None => base.clone(),
                };
                for &kind in req.kinds {
                    let index = stream as usize;
                    stream += 1;
                    if !pick(index) {
                        continue;
                    }
                    let resolved = match cfg.resolve(kind, scenario.name()) {
                        Ok(r) => r,
                        Err(err) => {
                            let mut c = cell(scenario, condition, kind, gains, &[], stream);
                            c.not_applicable = Some(err.to_string());
                            cells.push((index, c));
                            continue;
                        }
                    };
                    let duration = hsmc_sim::runner::duration_of(&resolved, &src);
                    let scores: Vec<RunScore> = batch::run(
                        Batch {
                            runs: req.runs,
                            spec: |i: usize| {
                                let seed = req.base_seed.wrapping_add(i as u64);
                                let plant = condition
                                    .entry
                                    .as_ref()
                                    .and_then(|e| e.plant(&resolved, seed, true));
                                spec_for(&resolved, &src, kind).seed(seed).plant(plant)
                            },
                            fold: |_| ScoreFold::new(resolved.simulation.ts, duration),
                        },
                        tick,
                    );
                    cells.push((
                        index,
                        cell(scenario, condition, kind, gains, &scores, stream),
                    ));
                }
            }
        }
    }
    Ok(cells)
}

/// Ranks every cell within its scenario and condition (the cells of one
/// are consecutive, in the order [`run_cells`] lists them).
pub fn rank_cells(cells: &mut [Cell]) {
    let mut first = 0;
    while first < cells.len() {
        let key = (&cells[first].scenario, &cells[first].condition);
        let end = first
            + cells[first..]
                .iter()
                .take_while(|c| (&c.scenario, &c.condition) == key)
                .count();
        rank_group(&mut cells[first..end]);
        first = end;
    }
}

impl Cell {
    /// What its rank compares: the divergence share, then the position RMSE.
    pub fn standing(&self) -> Standing {
        Standing {
            divergence: self.divergence,
            rmse: self.position_rmse,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use hsmc_core::reference::RefSample;
    use hsmc_core::State;

    /// Peak-to-peak over the second half only: an excursion before it does
    /// not count; the ratio is the flown extent over the reference's.
    #[test]
    fn extent_is_the_second_half_peak_to_peak_ratio() {
        let mut e = Extent {
            half: 5.0,
            lo: [f64::INFINITY; 4],
            hi: [f64::NEG_INFINITY; 4],
        };
        let at = |t: f64, x: f64, y: f64, rx: f64, ry: f64| {
            let mut s = State::zeros();
            s[idx::X] = x;
            s[idx::Y] = y;
            LogRow::test_row(t, s, RefSample::hold([rx, ry, 0.0, 0.0]))
        };
        e.push(&at(1.0, 100.0, -100.0, 50.0, 50.0));
        e.push(&at(5.0, 1.0, 0.5, 2.0, 1.0));
        e.push(&at(6.0, -1.0, -0.5, -2.0, -1.0));
        e.push(&at(7.0, 0.0, 0.0, 0.0, 0.0));
        assert_eq!(e.ratio(0), 0.5);
        assert_eq!(e.ratio(1), 0.5);
    }
}
