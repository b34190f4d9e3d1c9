//! What a search or an evaluation refuses before it flies: an objective
//! the controller has no target for, no scenario, too many seeds.

use super::{Objective, TuneRequest};
use hsmc_core::reference::Scenario;
use hsmc_sim::config::ConfigError;

/// Most training seeds of one evaluation (`--seeds A..B`, Python's
/// `seeds=`).
pub const MAX_SEEDS: usize = 10_000;

/// At least one scenario, and 1..=[`MAX_SEEDS`] seeds: an evaluation of no
/// run would score 0, the best cost there is.
pub fn check_training(scenarios: &[Scenario], seeds: &[u64]) -> Result<(), ConfigError> {
    if scenarios.is_empty() {
        return Err(hsmc_sim::config::invalid(
            "scenarios",
            format!("none given ({})", Scenario::NAMES),
        ));
    }
    if seeds.is_empty() || seeds.len() > MAX_SEEDS {
        return Err(hsmc_sim::config::invalid(
            "seeds",
            format!("need 1..={MAX_SEEDS} seeds (got {})", seeds.len()),
        ));
    }
    Ok(())
}

/// Refuses the target objective for a controller without published RMSE.
pub(super) fn check_objective(req: &TuneRequest) -> Result<(), ConfigError> {
    if req.objective == Objective::Target
        && req
            .scenarios
            .iter()
            .any(|&s| crate::published::target_rmse(s, req.kind).is_none())
    {
        return Err(hsmc_sim::config::invalid(
            "objective",
            format!(
                "target needs the paper's published RMSE, which {} does not have (use rmse, itae or effort-weighted)",
                req.kind.name()
            ),
        ));
    }
    Ok(())
}
