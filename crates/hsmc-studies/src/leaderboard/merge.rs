//! The leaderboard's shards merged ([`crate::merged`]): its context, each
//! row checked against the cell its index names, and the cells ranked as
//! one run ranks them.

use super::prepared::Context;
use super::{rank_cells, Cell, Gains};
use crate::error::StudyError;
use crate::shard::ShardRow;

/// The leaderboard's merge ([`crate::merged::MERGING`]): its context and
/// its cells, ranked.
pub(crate) fn merge_rows(
    batch: serde_json::Value,
    rows: Vec<ShardRow>,
) -> Result<(Context, Vec<Cell>), StudyError> {
    let ctx: Context = serde_json::from_value(batch)
        .map_err(|e| StudyError::Row(format!("leaderboard shard: {e}")))?;
    let mut cells = Vec::with_capacity(rows.len());
    for r in rows {
        let c = Cell::from_record(&r.record, r.note)
            .map_err(|e| StudyError::cell(r.index, e.to_string()))?;
        check_cell(&ctx, r.index, &c, &cells)?;
        cells.push(c);
    }
    rank_cells(&mut cells);
    Ok((ctx, cells))
}

fn check_cell(ctx: &Context, i: usize, c: &Cell, before: &[Cell]) -> Result<(), StudyError> {
    let known = ctx.scenarios.contains(&c.scenario)
        && ctx.conditions.iter().any(|k| k.name == c.condition)
        && ctx.controllers.contains(&c.controller);
    if !known {
        return Err(StudyError::cell(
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
            return Err(StudyError::cell(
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
        return Err(StudyError::cell(
            i,
            format!("{} runs, where the batch flies {}", c.runs, ctx.runs),
        ));
    }
    if c.diverged > c.runs {
        return Err(StudyError::cell(
            i,
            format!("{} of {} runs diverged", c.diverged, c.runs),
        ));
    }
    if c.diverged < c.runs && !c.position_rmse.mean.is_finite() {
        return Err(StudyError::cell(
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
