//! The shards of one study merged into its cells, every row checked
//! against the cell its index names: what `hsmc merge` and Python's
//! `hsmc.merge` both take, so that neither front end can skip a check.

use crate::error::StudyError;
use crate::leaderboard::prepared::Context;
use crate::leaderboard::{rank_cells, Cell, Gains};
use crate::shard::{self, Shard};
use crate::suite::SuiteCell;
use crate::suite_batch::{self, FaultsContext};

/// A merged study: its context and its cells in index order.
pub enum Merged {
    /// The leaderboard, ranked as one run ranks it.
    Leaderboard(Context, Vec<Cell>),
    Faults(FaultsContext, Vec<SuiteCell>),
}

fn row_error(index: usize, why: String) -> StudyError {
    StudyError::Row(format!("cell {index}: {why}"))
}

/// The cells of `shards`, refused (one line) if the shards are not one
/// whole batch ([`shard::merge`]) or a row is not the cell its index names.
pub fn merge(shards: &[Shard]) -> Result<Merged, StudyError> {
    let (study, batch, rows) = shard::merge(shards)?;
    match study.as_str() {
        crate::leaderboard::prepared::STUDY => {
            let ctx: Context = serde_json::from_value(batch)
                .map_err(|e| StudyError::Row(format!("leaderboard shard: {e}")))?;
            let mut cells = Vec::with_capacity(rows.len());
            for r in rows {
                let c = Cell::from_record(&r.record, r.note)
                    .map_err(|e| row_error(r.index, e.to_string()))?;
                check_leaderboard_cell(&ctx, r.index, &c, &cells)?;
                cells.push(c);
            }
            rank_cells(&mut cells);
            Ok(Merged::Leaderboard(ctx, cells))
        }
        suite_batch::STUDY => {
            let ctx: FaultsContext = serde_json::from_value(batch)
                .map_err(|e| StudyError::Row(format!("fault-suite shard: {e}")))?;
            let want = ctx.rows.len() * ctx.controllers.len();
            if rows.len() != want {
                return Err(StudyError::Shards(format!(
                    "{} cells, but the suite of {} rows and {} controllers has {want}",
                    rows.len(),
                    ctx.rows.len(),
                    ctx.controllers.len()
                )));
            }
            let mut cells = Vec::with_capacity(rows.len());
            for r in rows {
                let c = suite_batch::from_record(&r.record)
                    .map_err(|e| row_error(r.index, e.to_string()))?;
                check_suite_cell(&ctx, r.index, &c)?;
                cells.push(c);
            }
            Ok(Merged::Faults(ctx, cells))
        }
        other => Err(StudyError::Shards(format!(
            "shards of '{}': not a study that merges (leaderboard, faults)",
            other.chars().take(40).collect::<String>()
        ))),
    }
}

fn check_suite_cell(ctx: &FaultsContext, i: usize, c: &SuiteCell) -> Result<(), StudyError> {
    let n = ctx.controllers.len();
    let (fault, controller) = (&ctx.rows[i / n], &ctx.controllers[i % n]);
    if c.scenario != ctx.scenario || &c.fault != fault || &c.controller != controller {
        return Err(row_error(
            i,
            format!(
                "the row of {} / {} / {}, where the batch has {} / {fault} / {controller}",
                c.scenario, c.fault, c.controller, ctx.scenario
            ),
        ));
    }
    if c.not_applicable.is_some() {
        return Ok(());
    }
    if c.seeds != ctx.runs {
        return Err(row_error(
            i,
            format!("{} seeds, where the batch flies {}", c.seeds, ctx.runs),
        ));
    }
    let shares = [c.held, c.degraded, c.lost, c.diverged];
    if shares.iter().any(|s| !(0.0..=1.0).contains(s))
        || (shares.iter().sum::<f64>() - 1.0).abs() > 1e-9
    {
        return Err(row_error(
            i,
            format!("shares held, degraded, lost, diverged {shares:?}: not fractions summing to 1"),
        ));
    }
    if c.median_divergence_time.is_some_and(|t| !t.is_finite()) {
        return Err(row_error(
            i,
            "a median divergence time that is not finite".into(),
        ));
    }
    Ok(())
}

fn check_leaderboard_cell(
    ctx: &Context,
    i: usize,
    c: &Cell,
    before: &[Cell],
) -> Result<(), StudyError> {
    let known = ctx.scenarios.contains(&c.scenario)
        && ctx.conditions.iter().any(|k| k.name == c.condition)
        && ctx.controllers.contains(&c.controller);
    if !known {
        return Err(row_error(
            i,
            format!(
                "{} / {} / {}: not a scenario, condition and controller of the batch",
                c.scenario, c.condition, c.controller
            ),
        ));
    }
    // Cells come in the order the batch flies them (scenario, condition,
    // gains set, controller): each after the one before, which also makes
    // a cell given twice, or out of place, a refusal.
    let gains_rank = |g: Gains| match g {
        Gains::Paper => 0,
        Gains::Tuned => 1,
        Gains::PublishedModel => 2,
    };
    let order = |o: &Cell| {
        (
            ctx.scenarios.iter().position(|s| *s == o.scenario),
            ctx.conditions.iter().position(|k| k.name == o.condition),
            gains_rank(o.gains),
            ctx.controllers.iter().position(|k| *k == o.controller),
        )
    };
    if let Some(p) = before.last() {
        if order(p) >= order(c) {
            let why = if order(p) == order(c) {
                "is given twice"
            } else {
                "is out of the batch's order"
            };
            return Err(row_error(
                i,
                format!(
                    "{} / {} / {} with the {} gains {why}",
                    c.scenario,
                    c.condition,
                    c.controller,
                    c.gains.name()
                ),
            ));
        }
    }
    if c.not_applicable.is_some() {
        return Ok(());
    }
    if c.gains != Gains::PublishedModel && c.runs != ctx.runs {
        return Err(row_error(
            i,
            format!("{} runs, where the batch flies {}", c.runs, ctx.runs),
        ));
    }
    if c.diverged > c.runs {
        return Err(row_error(
            i,
            format!("{} of {} runs diverged", c.diverged, c.runs),
        ));
    }
    if c.diverged < c.runs && !c.position_rmse.mean.is_finite() {
        return Err(row_error(
            i,
            format!(
                "position_rmse {} over {} runs that did not diverge: not a finite number",
                c.position_rmse.mean,
                c.runs - c.diverged
            ),
        ));
    }
    Ok(())
}
