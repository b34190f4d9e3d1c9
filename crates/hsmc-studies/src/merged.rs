//! The shards of one study merged into its cells, every row checked
//! against the cell its index names: what `hsmc merge` and Python's
//! `hsmc.merge` both take, so that neither front end can skip a check.
//! Each study that shards merges its own rows ([`MERGING`]).

use crate::error::StudyError;
use crate::leaderboard::prepared::Context;
use crate::leaderboard::Cell;
use crate::shard::{self, Shard, ShardRow};
use crate::suite::SuiteCell;
use crate::suite_batch::{self, FaultsContext};

/// A merged study: its context and its cells in index order.
pub enum Merged {
    /// The leaderboard, ranked as one run ranks it.
    Leaderboard(Context, Vec<Cell>),
    Faults(FaultsContext, Vec<SuiteCell>),
}

/// How a study turns its batch (the shards' common context) and its
/// rows, in index order, into its cells.
pub type MergeRows = fn(serde_json::Value, Vec<ShardRow>) -> Result<Merged, StudyError>;

/// The studies that shard: the name a shard carries, and its merge (each
/// study's own, beside its batch).
pub const MERGING: [(&str, MergeRows); 2] = [
    (crate::leaderboard::prepared::STUDY, |batch, rows| {
        let (ctx, cells) = crate::leaderboard::merge::merge_rows(batch, rows)?;
        Ok(Merged::Leaderboard(ctx, cells))
    }),
    (suite_batch::STUDY, |batch, rows| {
        let (ctx, cells) = suite_batch::merge_rows(batch, rows)?;
        Ok(Merged::Faults(ctx, cells))
    }),
];

/// The cells of `shards`, refused (one line) if the shards are not one
/// whole batch ([`shard::merge`]) or a row is not the cell its index names.
pub fn merge(shards: &[Shard]) -> Result<Merged, StudyError> {
    let (study, batch, rows) = shard::merge(shards)?;
    match MERGING.iter().find(|(name, _)| *name == study) {
        Some((_, merge_rows)) => merge_rows(batch, rows),
        None => {
            let names: Vec<&str> = MERGING.iter().map(|(name, _)| *name).collect();
            Err(StudyError::Shards(format!(
                "shards of '{}': not a study that merges ({})",
                study.chars().take(40).collect::<String>(),
                names.join(", ")
            )))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn one_shard(study: &str) -> Shard {
        Shard {
            study: study.into(),
            batch: serde_json::json!({}),
            shard: 1,
            of: 1,
            cells: 1,
            rows: vec![ShardRow {
                index: 0,
                record: vec![],
                note: None,
            }],
        }
    }

    #[test]
    fn each_study_that_shards_merges_its_own_rows_and_others_are_refused() {
        // Each entry's merge reads its own context: an empty batch is
        // refused by the study's own reader, naming the study.
        for (study, what) in [
            (crate::leaderboard::prepared::STUDY, "leaderboard shard"),
            (suite_batch::STUDY, "fault-suite shard"),
        ] {
            let Err(e) = merge(&[one_shard(study)]) else {
                panic!("{study}: an empty context merged");
            };
            assert!(e.to_string().contains(what), "{study}: {e}");
        }
        let Err(e) = merge(&[one_shard("tuning")]) else {
            panic!("a study that does not shard merged");
        };
        assert!(
            e.to_string()
                .contains("shards of 'tuning': not a study that merges (leaderboard, faults)"),
            "{e}"
        );
    }
}
