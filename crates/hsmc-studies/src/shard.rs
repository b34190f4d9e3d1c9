//! Shards of a study (the leaderboard, the fault suite): shard `i` of `k`
//! computes the cells whose index is `i - 1` modulo `k` (round robin, so
//! that the costly conditions spread over the shards), and the merge puts
//! the cells of every shard back in order after checking that they are the
//! shards of one batch. A cell travels as the row its table writes (every
//! number in Rust's shortest round-trip form), so the merged tables are
//! those one run writes, byte for byte.

use crate::error::StudyError;
use serde::{Deserialize, Serialize};

/// What a shard file holds.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Shard {
    /// `"leaderboard"` or `"faults"`.
    pub study: String,
    /// What makes shards parts of one batch: the request and what the
    /// tables are written with. Shards merge only if theirs are equal.
    pub batch: serde_json::Value,
    /// This shard's number, 1-based.
    pub shard: usize,
    /// Shards of the batch.
    pub of: usize,
    /// Cells in the whole batch.
    pub cells: usize,
    /// This shard's cells, in index order.
    pub rows: Vec<ShardRow>,
}

/// One cell: its index in the batch, its table row and what the row
/// leaves out (the reason a leaderboard cell could not run).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ShardRow {
    pub index: usize,
    pub record: Vec<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub note: Option<String>,
}

/// At most this many shards of one batch (the CLI's `--shard I/K` and
/// Python's `part` alike).
pub const MAX_SHARDS: usize = 100_000;

/// At most this many cells in one batch (more than any study has: the
/// leaderboard on every fault of a real airframe is a few hundred).
pub const MAX_CELLS: usize = 1_000_000;

/// `(i, k)` as a shard of a batch of `cells` cells: `1 <= i <= k`,
/// `k <= MAX_SHARDS` and no more shards than cells (a shard with no cell
/// would be a task with nothing to do).
pub fn check_part((i, k): (usize, usize), cells: usize) -> Result<(), StudyError> {
    if k == 0 || i == 0 || i > k {
        return refuse(format!("shard {i}/{k}: need 1 <= I <= K"));
    }
    if k > MAX_SHARDS {
        return refuse(format!("shard {i}/{k}: at most {MAX_SHARDS} shards"));
    }
    if k > cells {
        return refuse(format!(
            "shard {i}/{k}: more shards than the batch's {cells} cells"
        ));
    }
    Ok(())
}

/// The number of cells of shard `i` of `k` in a batch of `cells`.
pub fn cells_in(cells: usize, (i, k): (usize, usize)) -> usize {
    cells / k + usize::from(i - 1 < cells % k)
}

/// Whether cell `index` is in shard `i` (1-based) of `k`.
pub fn in_shard(index: usize, (i, k): (usize, usize)) -> bool {
    index % k == i - 1
}

/// The shard's file name: `{stem}.shard-{i}-of-{k}.json`.
pub fn file_name(stem: &str, (i, k): (usize, usize)) -> String {
    format!("{stem}.shard-{i}-of-{k}.json")
}

/// The rows of every cell of one batch, in index order, from all its
/// shards; refused (one line) if the shards are of different studies or
/// batches, if one is missing or given twice, or if a cell is missing.
pub fn merge(shards: &[Shard]) -> Result<(String, serde_json::Value, Vec<ShardRow>), StudyError> {
    let Some(first) = shards.first() else {
        return refuse("no shards given".into());
    };
    // The declared sizes are checked before anything is allocated by them.
    if first.cells == 0 || first.cells > MAX_CELLS {
        return refuse(format!(
            "shard {}/{}: {} cells (a batch has 1..={MAX_CELLS})",
            first.shard, first.of, first.cells
        ));
    }
    check_part((first.shard.max(1), first.of), first.cells)?;
    let mut seen = vec![false; first.of];
    for s in shards {
        if s.study != first.study {
            return refuse(format!(
                "shard {}/{} is of {}, shard {}/{} of {}: not one batch",
                s.shard, s.of, s.study, first.shard, first.of, first.study
            ));
        }
        if s.of != first.of || s.cells != first.cells {
            return refuse(format!(
                "shard {}/{} of {} cells and shard {}/{} of {} cells: not one batch",
                s.shard, s.of, s.cells, first.shard, first.of, first.cells
            ));
        }
        if s.batch != first.batch {
            return refuse(format!(
                "shard {}/{} and shard {}/{} are of different batches ({})",
                s.shard,
                s.of,
                first.shard,
                first.of,
                differences(&first.batch, &s.batch)
            ));
        }
        if s.shard == 0 || s.shard > s.of {
            return refuse(format!("shard {}/{}: not a shard number", s.shard, s.of));
        }
        if std::mem::replace(&mut seen[s.shard - 1], true) {
            return refuse(format!("shard {}/{} is given twice", s.shard, s.of));
        }
        let want = cells_in(s.cells, (s.shard, s.of));
        if s.rows.len() != want {
            return refuse(format!(
                "shard {}/{} holds {} cells, not its {want}",
                s.shard,
                s.of,
                s.rows.len()
            ));
        }
    }
    let missing: Vec<String> = (1..=first.of)
        .filter(|i| !seen[i - 1])
        .map(|i| i.to_string())
        .collect();
    if !missing.is_empty() {
        return refuse(format!(
            "shard {} of {} missing",
            missing.join(", "),
            first.of
        ));
    }
    let mut rows: Vec<Option<ShardRow>> = vec![None; first.cells];
    for s in shards {
        for r in &s.rows {
            if r.index >= first.cells || !in_shard(r.index, (s.shard, s.of)) {
                return refuse(format!(
                    "shard {}/{} holds cell {}, which is not one of its cells",
                    s.shard, s.of, r.index
                ));
            }
            if rows[r.index].replace(r.clone()).is_some() {
                return refuse(format!(
                    "shard {}/{} holds cell {} twice",
                    s.shard, s.of, r.index
                ));
            }
        }
    }
    let rows: Vec<ShardRow> = rows
        .into_iter()
        .enumerate()
        .map(|(i, r)| r.ok_or_else(|| StudyError::Shards(format!("cell {i} is in no shard"))))
        .collect::<Result<_, _>>()?;
    Ok((first.study.clone(), first.batch.clone(), rows))
}

fn refuse<T>(why: String) -> Result<T, StudyError> {
    Err(StudyError::Shards(why))
}

/// The top-level fields where two batches differ, as `name: a vs b`.
fn differences(a: &serde_json::Value, b: &serde_json::Value) -> String {
    use serde_json::Value;
    let (Value::Object(a), Value::Object(b)) = (a, b) else {
        return format!("{a} vs {b}");
    };
    let mut keys: Vec<&String> = a.keys().chain(b.keys()).collect();
    keys.sort();
    keys.dedup();
    let null = Value::Null;
    keys.into_iter()
        .filter(|k| a.get(*k) != b.get(*k))
        .map(|k| {
            let short = |v: &Value| {
                let t = v.to_string();
                if t.chars().count() > 60 {
                    format!("{}…", t.chars().take(60).collect::<String>())
                } else {
                    t
                }
            };
            format!(
                "{k}: {} vs {}",
                short(a.get(k).unwrap_or(&null)),
                short(b.get(k).unwrap_or(&null))
            )
        })
        .collect::<Vec<_>>()
        .join("; ")
}

/// Parses a table field written with Rust's `Display` (NaN, inf included).
pub fn parse_f64(s: &str, field: &str) -> Result<f64, StudyError> {
    s.parse()
        .map_err(|_| StudyError::Row(format!("{field}: '{s}' is not a number")))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn shard(i: usize, k: usize, cells: usize, batch: &str) -> Shard {
        Shard {
            study: "faults".into(),
            batch: serde_json::json!({ "runs": batch }),
            shard: i,
            of: k,
            cells,
            rows: (0..cells)
                .filter(|&j| in_shard(j, (i, k)))
                .map(|j| ShardRow {
                    index: j,
                    record: vec![j.to_string()],
                    note: None,
                })
                .collect(),
        }
    }

    #[test]
    fn the_shards_of_a_batch_cover_every_cell_once_and_merge_in_order() {
        for k in 1..=7 {
            for j in 0..20 {
                assert_eq!((1..=k).filter(|&i| in_shard(j, (i, k))).count(), 1);
            }
        }
        let shards = [
            shard(3, 3, 10, "a"),
            shard(1, 3, 10, "a"),
            shard(2, 3, 10, "a"),
        ];
        let (_, _, rows) = merge(&shards).unwrap();
        let got: Vec<String> = rows.iter().map(|r| r.record[0].clone()).collect();
        let want: Vec<String> = (0..10).map(|j| j.to_string()).collect();
        assert_eq!(got, want);
    }

    #[test]
    fn shards_of_other_batches_missing_or_twice_are_refused() {
        let e = merge(&[shard(1, 2, 10, "a"), shard(2, 2, 10, "b")])
            .unwrap_err()
            .to_string();
        assert!(e.contains("different batches") && e.contains("runs"), "{e}");
        let e = merge(&[shard(1, 3, 10, "a"), shard(3, 3, 10, "a")])
            .unwrap_err()
            .to_string();
        assert_eq!(e, "shard 2 of 3 missing");
        let e = merge(&[shard(1, 2, 10, "a"), shard(1, 2, 10, "a")])
            .unwrap_err()
            .to_string();
        assert_eq!(e, "shard 1/2 is given twice");
        let e = merge(&[shard(1, 2, 10, "a"), shard(2, 3, 10, "a")])
            .unwrap_err()
            .to_string();
        assert!(e.contains("not one batch"), "{e}");
        let mut short = shard(2, 2, 10, "a");
        short.rows.pop();
        let e = merge(&[shard(1, 2, 10, "a"), short])
            .unwrap_err()
            .to_string();
        assert_eq!(e, "shard 2/2 holds 4 cells, not its 5");
        let mut twice = shard(2, 2, 10, "a");
        twice.rows[1].index = twice.rows[0].index;
        let e = merge(&[shard(1, 2, 10, "a"), twice])
            .unwrap_err()
            .to_string();
        assert_eq!(e, "shard 2/2 holds cell 1 twice");
        let mut stray = shard(2, 2, 10, "a");
        stray.rows[0].index = 0;
        let e = merge(&[shard(1, 2, 10, "a"), stray])
            .unwrap_err()
            .to_string();
        assert!(e.contains("not one of its cells"), "{e}");
    }

    /// Every set of shards short of the whole batch (any shard missing:
    /// the first, a middle one, the last) and every set beyond it (a shard
    /// twice, a shard of another split) is refused; only the whole merges.
    #[test]
    fn only_the_whole_set_of_shards_merges() {
        for k in 1..=4 {
            for mask in 1u32..(1 << k) {
                let set: Vec<Shard> = (1..=k)
                    .filter(|i| mask & (1 << (i - 1)) != 0)
                    .map(|i| shard(i, k, 10, "a"))
                    .collect();
                let whole = mask == (1 << k) - 1;
                let got = merge(&set);
                assert_eq!(got.is_ok(), whole, "k = {k}, shards {mask:b}");
                if !whole {
                    let e = got.unwrap_err().to_string();
                    let first_missing = (1..=k).find(|i| mask & (1 << (i - 1)) == 0).unwrap();
                    assert!(
                        e.starts_with(&format!("shard {first_missing}"))
                            && e.ends_with(&format!("of {k} missing")),
                        "{e}"
                    );
                    continue;
                }
                let (_, _, rows) = got.unwrap();
                assert_eq!(rows.len(), 10);
                let mut again = set.clone();
                again.push(shard(k, k, 10, "a"));
                assert!(merge(&again)
                    .unwrap_err()
                    .to_string()
                    .contains("given twice"));
                let mut other = set.clone();
                other.push(shard(1, k + 1, 10, "a"));
                assert!(merge(&other)
                    .unwrap_err()
                    .to_string()
                    .contains("not one batch"));
            }
        }
    }

    /// Sizes a file declares are checked before they size anything: a
    /// shard count or a cell count past the caps, more shards than cells
    /// (a shard of no cells).
    #[test]
    fn declared_sizes_are_bounded_before_allocation() {
        let mut huge = shard(1, 2, 10, "a");
        huge.of = usize::MAX;
        let e = merge(&[huge]).unwrap_err().to_string();
        assert!(e.contains("at most 100000 shards"), "{e}");
        let mut many = shard(1, 2, 10, "a");
        many.cells = 1_000_000_000_000;
        let e = merge(&[many]).unwrap_err().to_string();
        assert!(e.contains("cells (a batch has"), "{e}");
        let e = merge(&[shard(1, 3, 2, "a")]).unwrap_err().to_string();
        assert!(e.contains("more shards than the batch's 2 cells"), "{e}");
        assert_eq!(cells_in(10, (1, 3)), 4);
        assert_eq!(cells_in(10, (3, 3)), 3);
        assert!(check_part((1, MAX_SHARDS + 1), usize::MAX).is_err());
        assert!(check_part((2, 2), 2).is_ok());
    }
}
