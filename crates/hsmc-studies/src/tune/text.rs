//! What `hsmc tune` prints and writes of a [`TuneResult`], shared with the
//! Python module so that both write the same tuned-gains TOML.

use super::{patch, Evaluation, TuneResult, DECADES};
use hsmc_core::controllers::ControllerKind;
use hsmc_sim::config::Config;

/// One line of an evaluation's figures, labelled.
pub fn summary(label: &str, e: &Evaluation) -> String {
    format!(
        "{label}: objective {:.4} (cost {:.4}), RMSE x {:.4} y {:.4} z {:.4} psi {:.4}, effort {:.1} N², thrust at a limit {:.2} % of steps, thrust variation {:.1} N/s, {} of {} runs diverged",
        e.objective,
        e.cost,
        e.rmse[0],
        e.rmse[1],
        e.rmse[2],
        e.rmse[3],
        e.effort,
        100.0 * e.limit_share,
        e.fz_variation,
        e.diverged,
        e.runs
    )
}

/// The tuned-gains TOML: a header naming `command` and the evaluations,
/// then the gains as a configuration patch over `base`.
pub fn tuned_toml(
    base: &Config,
    kind: ControllerKind,
    preset: &str,
    command: &str,
    r: &TuneResult,
) -> Result<String, toml::ser::Error> {
    let body = toml::to_string(&patch(base, kind, &r.space, &r.best))?;
    Ok(format!(
        "# Tuned gains of {}, loadable with `--config` on the {} preset (with the same --airframe and --plant).\n# {command}\n# {}\n# {}\n# Search: CMA-ES, each gain log-uniform within {DECADES} decade of the paper's value.\n{body}",
        kind.label(),
        preset,
        summary("before", &r.before),
        summary("after", &r.after)
    ))
}

/// Every evaluation's cost and the best so far, as CSV.
pub fn convergence_csv(history: &[f64]) -> String {
    let mut s = String::from("evaluation,cost,best\n");
    let mut best = f64::INFINITY;
    for (i, c) in history.iter().enumerate() {
        best = best.min(*c);
        s += &format!("{},{c},{best}\n", i + 1);
    }
    s
}

/// The `hsmc tune` command line of a search, as the TOML's header names
/// it; `vehicle` holds the flags after `--preset` (`--airframe`, `--plant`,
/// `--config`), each with its leading space.
#[allow(clippy::too_many_arguments)]
pub fn tune_command(
    kind: ControllerKind,
    scenarios: &[hsmc_core::reference::Scenario],
    objective: super::Objective,
    budget: usize,
    seeds: (u64, u64),
    seed: u64,
    preset: &str,
    vehicle: &str,
) -> String {
    let names: Vec<&str> = scenarios.iter().map(|s| s.name()).collect();
    format!(
        "hsmc tune --controller {} --scenarios {} --objective {} --budget {budget} --seeds {}..{} --seed {seed} --preset {preset}{vehicle}",
        kind.name(),
        names.join(","),
        objective.name(),
        seeds.0,
        seeds.1,
    )
}
