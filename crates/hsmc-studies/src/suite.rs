//! The standard fault suite of `hsmc faults`: each fault alone at a stated
//! severity, every controller, N seeds; each run is classified against the
//! fault-free run of the same seed on the same airframe.

use hsmc_core::controllers::ControllerKind;
use hsmc_sim::batch::run_all;
use hsmc_sim::config::{Config, ConfigError};
use hsmc_sim::metrics::median;
use hsmc_sim::montecarlo::{summary_batch, Member, RunSummary};
use hsmc_sim::user_reference::ReferenceSource;
use serde::{Deserialize, Serialize};

pub use hsmc_sim::fault_suite::{row_names, standard_suite, with_rows, SuiteEntry, AIRFRAME_DRAG};

pub use crate::suite_outcome::{
    classify, final_error, position_rmse, Outcome, HELD_FACTOR, HELD_FINAL_SLACK, HELD_SLACK,
    LOST_FACTOR, LOST_FINAL, LOST_SLACK,
};

/// Most seeds per cell: every run's summary is held until its cell is
/// classified (the memory model in docs/robustness.md).
pub const MAX_RUNS: usize = 100_000;

/// One cell of the table: a controller under one fault over N seeds.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct SuiteCell {
    pub scenario: String,
    pub fault: String,
    pub severity: String,
    pub controller: String,
    pub seeds: usize,
    pub held: f64,
    pub degraded: f64,
    pub lost: f64,
    pub diverged: f64,
    /// Median time of divergence over the diverged seeds (s).
    pub median_divergence_time: Option<f64>,
    /// Median position RMSE under the fault and without it (m).
    pub median_rmse: f64,
    pub median_rmse_fault_free: f64,
    /// Median final position error under the fault and without it (m).
    pub median_final_error: f64,
    pub median_final_error_fault_free: f64,
    /// Why the row could not run with this configuration (else None).
    pub not_applicable: Option<String>,
}

/// The suite's run `i` under `cfg`: seed `base_seed + i`, the entry's plant
/// (perturbed where the fault is, and `faulty`).
fn member<'a>(
    e: &'a SuiteEntry,
    cfg: &'a Config,
    base_seed: u64,
    faulty: bool,
) -> impl Fn(usize) -> Member + Sync + Copy + 'a {
    move |i| {
        let seed = base_seed.wrapping_add(i as u64);
        Member {
            index: i,
            seed,
            plant: e.plant(cfg, seed, faulty),
        }
    }
}

/// Runs `entries` for `controllers` with seeds `base_seed..base_seed + runs`
/// in parallel; `tick` is called after each run.
pub fn run_suite(
    base: &Config,
    reference: &ReferenceSource,
    controllers: &[ControllerKind],
    entries: &[SuiteEntry],
    runs: usize,
    base_seed: u64,
    tick: &(dyn Fn() + Sync),
) -> Result<Vec<SuiteCell>, ConfigError> {
    Ok(suite_cells(
        base,
        reference,
        controllers,
        entries,
        (runs, base_seed),
        &|_| true,
        tick,
    )?
    .into_iter()
    .map(|(_, c)| c)
    .collect())
}

/// The cells of [`run_suite`] (entry by entry, controller by controller)
/// with their index, only those `pick` takes (the others are not flown).
pub fn suite_cells(
    base: &Config,
    reference: &ReferenceSource,
    controllers: &[ControllerKind],
    entries: &[SuiteEntry],
    (runs, base_seed): (usize, u64),
    pick: &dyn Fn(usize) -> bool,
    tick: &(dyn Fn() + Sync),
) -> Result<Vec<(usize, SuiteCell)>, ConfigError> {
    let mut cells = Vec::new();
    let mut index = 0usize;
    for e in entries {
        let (faulty, nominal) = e.configs(base);
        for &kind in controllers {
            index += 1;
            if !pick(index - 1) {
                continue;
            }
            let resolved = (
                faulty.resolve(kind, reference.name()),
                nominal.resolve(kind, reference.name())?,
            );
            let blank = |why: String| SuiteCell {
                scenario: reference.name().to_string(),
                fault: e.name.to_string(),
                severity: e.severity.to_string(),
                controller: kind.name().to_string(),
                seeds: 0,
                held: 0.0,
                degraded: 0.0,
                lost: 0.0,
                diverged: 0.0,
                median_divergence_time: None,
                median_rmse: f64::NAN,
                median_rmse_fault_free: f64::NAN,
                median_final_error: f64::NAN,
                median_final_error_fault_free: f64::NAN,
                not_applicable: Some(why),
            };
            let (f_cfg, n_cfg) = match resolved {
                (Ok(f), n) => (f, n),
                (Err(err), _) => {
                    cells.push((index - 1, blank(err.to_string())));
                    continue;
                }
            };
            // The faulty and the fault-free runs of every seed, one batch
            // each; a seed's pair is one step of the progress.
            let calls = std::sync::atomic::AtomicUsize::new(0);
            let per_pair = || {
                if calls.fetch_add(1, std::sync::atomic::Ordering::Relaxed) % 2 == 1 {
                    tick();
                }
            };
            let batches = [
                summary_batch(
                    &f_cfg,
                    reference,
                    kind,
                    runs,
                    member(e, &f_cfg, base_seed, true),
                ),
                summary_batch(
                    &n_cfg,
                    reference,
                    kind,
                    runs,
                    member(e, &n_cfg, base_seed, false),
                ),
            ];
            let mut both = run_all(&batches, &per_pair);
            let free = both.pop().unwrap_or_default();
            let run = both.pop().unwrap_or_default();
            let pairs: Vec<(RunSummary, RunSummary)> = run.into_iter().zip(free).collect();
            let outcomes: Vec<Outcome> = pairs.iter().map(|(r, b)| classify(r, b)).collect();
            let frac =
                |o: Outcome| outcomes.iter().filter(|&&x| x == o).count() as f64 / runs as f64;
            cells.push((
                index - 1,
                SuiteCell {
                    seeds: runs,
                    held: frac(Outcome::Held),
                    degraded: frac(Outcome::Degraded),
                    lost: frac(Outcome::Lost),
                    diverged: frac(Outcome::Diverged),
                    median_divergence_time: median(
                        pairs.iter().filter_map(|(r, _)| r.diverged_at).collect(),
                    ),
                    median_rmse: median(
                        pairs
                            .iter()
                            .filter(|(r, _)| !r.diverged)
                            .map(|(r, _)| position_rmse(r))
                            .collect(),
                    )
                    .unwrap_or(f64::NAN),
                    median_rmse_fault_free: median(
                        pairs.iter().map(|(_, b)| position_rmse(b)).collect(),
                    )
                    .unwrap_or(f64::NAN),
                    median_final_error: median(
                        pairs
                            .iter()
                            .filter(|(r, _)| !r.diverged)
                            .map(|(r, _)| final_error(r))
                            .collect(),
                    )
                    .unwrap_or(f64::NAN),
                    median_final_error_fault_free: median(
                        pairs.iter().map(|(_, b)| final_error(b)).collect(),
                    )
                    .unwrap_or(f64::NAN),
                    not_applicable: None,
                    ..blank(String::new())
                },
            ));
        }
    }
    Ok(cells)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn summary(rmse: f64, final_error: f64, diverged: bool) -> RunSummary {
        RunSummary {
            scenario: String::new(),
            controller: String::new(),
            preset: String::new(),
            base_seed: 0,
            batch_runs: 0,
            perturb: String::new(),
            config: String::new(),
            index: 0,
            seed: 0,
            rmse_x: rmse,
            rmse_y: 0.0,
            rmse_z: 0.0,
            rmse_psi: 0.0,
            final_x: final_error,
            final_y: 0.0,
            final_z: 0.0,
            final_psi: 0.0,
            max_abs_s: None,
            diverged,
            diverged_at: diverged.then_some(1.0),
            mass: 1.0,
            ixx: 1.0,
            iyy: 1.0,
            izz: 1.0,
            drag_x: 0.0,
            drag_y: 0.0,
            drag_z: 0.0,
        }
    }

    /// Both norms over x, y and z (3-4-12 → 13), psi left out.
    #[test]
    fn position_errors_are_norms_over_three_axes() {
        let mut r = summary(3.0, 3.0, false);
        (r.rmse_y, r.rmse_z, r.rmse_psi) = (4.0, 12.0, 100.0);
        (r.final_y, r.final_z, r.final_psi) = (-4.0, -12.0, 100.0);
        assert_eq!(position_rmse(&r), 13.0);
        assert_eq!(final_error(&r), 13.0);
    }

    #[test]
    fn classification_follows_the_stated_bounds() {
        let base = summary(1.0, 0.01, false);
        // RMSE at 1.2 × + 1 cm and final error at 1.2 × + 5 cm: held.
        assert_eq!(classify(&summary(1.21, 0.062, false), &base), Outcome::Held);
        // Just past either bound: degraded.
        assert_eq!(
            classify(&summary(1.22, 0.01, false), &base),
            Outcome::Degraded
        );
        assert_eq!(
            classify(&summary(1.0, 0.063, false), &base),
            Outcome::Degraded
        );
        // RMSE past 3 × + 0.1 m, or final error past 1 m: lost.
        assert_eq!(classify(&summary(3.11, 0.01, false), &base), Outcome::Lost);
        assert_eq!(classify(&summary(1.0, 1.01, false), &base), Outcome::Lost);
        assert_eq!(
            classify(&summary(3.09, 0.99, false), &base),
            Outcome::Degraded
        );
        // The bounds scale with the fault-free RMSE (here 2 m: degraded up
        // to 6.1 m).
        let base2 = summary(2.0, 0.01, false);
        assert_eq!(classify(&summary(2.4, 0.01, false), &base2), Outcome::Held);
        assert_eq!(
            classify(&summary(6.0, 0.5, false), &base2),
            Outcome::Degraded
        );
        assert_eq!(classify(&summary(6.2, 0.5, false), &base2), Outcome::Lost);
        // Stopped runs, and non-finite metrics.
        assert_eq!(classify(&summary(0.5, 0.0, true), &base), Outcome::Diverged);
        assert_eq!(
            classify(&summary(f64::NAN, 0.0, false), &base),
            Outcome::Diverged
        );
    }

    /// Every row of the suite is a valid configuration of the default
    /// preset, and its baseline has no faults.
    #[test]
    fn every_suite_row_is_a_valid_configuration() {
        let base = Config::default();
        let suite = standard_suite();
        assert_eq!(suite.len(), 16);
        for e in &suite {
            let (faulty, nominal) = e.configs(&base);
            faulty
                .validate()
                .unwrap_or_else(|err| panic!("{}: {err}", e.name));
            nominal.validate().unwrap();
            assert!(nominal.faults.is_empty());
            // Written and read back as `hsmc config --print --fault` and
            // `hsmc run --config` do, the row is the same configuration.
            let back = Config::from_toml_str(&faulty.to_toml(), e.name).unwrap();
            assert_eq!(back, faulty, "{}", e.name);
            let (rows, perturb) = with_rows(&base, &[e.name]).unwrap();
            assert_eq!(rows, faulty, "{}", e.name);
            assert_eq!(perturb, e.perturb, "{}", e.name);
            if e.airframe_drag.is_some() {
                assert_eq!(faulty.plant_vehicle().drag, [AIRFRAME_DRAG; 3]);
                assert_eq!(
                    faulty.vehicle.drag, base.vehicle.drag,
                    "the model keeps its drag"
                );
            }
            assert_ne!(
                (faulty.clone(), e.plant(&faulty, 1, true)),
                (nominal.clone(), e.plant(&nominal, 1, false)),
                "{}: the row changes nothing",
                e.name
            );
        }
        let e = with_rows(&base, &["wind", "storm"])
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("unknown fault 'storm' (one of wind, gust"),
            "{e}"
        );
        let (both, _) = with_rows(&base, &["wind", "dropout"]).unwrap();
        assert_eq!(both.faults.len(), 2);
    }
}
