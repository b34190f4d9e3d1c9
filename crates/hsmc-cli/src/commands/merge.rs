//! `hsmc merge`: the shards of a batch into the files one run writes.

use super::*;
use crate::args::*;
use hsmc_sim::montecarlo::{self, RunSummary};
use hsmc_studies::merged::{self, Merged};
use hsmc_studies::shard::Shard;

/// The merged Monte Carlo file's name.
const MONTECARLO_FILE: &str = "montecarlo.csv";

fn is_shard_file(p: &Path) -> bool {
    p.file_name()
        .and_then(|n| n.to_str())
        .is_some_and(|n| n.contains(".shard-") && n.ends_with(".json"))
}

fn is_csv(p: &Path) -> bool {
    p.extension().is_some_and(|e| e == "csv")
}

/// The files named, a folder standing for its shard files and CSVs.
fn inputs(named: &[PathBuf]) -> Result<Vec<PathBuf>> {
    let mut out = Vec::new();
    for p in named {
        if p.is_dir() {
            let mut found: Vec<PathBuf> = std::fs::read_dir(p)
                .with_context(|| format!("cannot read {}", p.display()))?
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|f| is_shard_file(f) || is_csv(f))
                .collect();
            if found.is_empty() {
                return Err(usage(format!(
                    "{}: a folder with no shard files (*.shard-I-of-K.json) or CSVs",
                    p.display()
                )));
            }
            found.sort();
            out.extend(found);
        } else if is_shard_file(p) || is_csv(p) {
            out.push(p.clone());
        } else {
            return Err(usage(format!(
                "{}: not a shard file (*.shard-I-of-K.json) or a montecarlo CSV",
                p.display()
            )));
        }
    }
    Ok(out)
}

pub(crate) fn cmd_merge(a: &MergeArgs) -> Result<u8> {
    let files = inputs(&a.shards)?;
    let (csvs, jsons): (Vec<PathBuf>, Vec<PathBuf>) = files.into_iter().partition(|f| is_csv(f));
    if !csvs.is_empty() && !jsons.is_empty() {
        return Err(usage(format!(
            "{} and {}: shards of a study and Monte Carlo CSVs are not one batch",
            jsons[0].display(),
            csvs[0].display()
        )));
    }
    // Every input, and every folder named, is refused as an output.
    let mut set = OutputSet::new();
    for p in a.shards.iter().chain(&csvs).chain(&jsons) {
        set.input("(a shard)", p);
    }
    own_out_dir(&mut set, &a.out_dir)?;
    if !csvs.is_empty() {
        return merge_montecarlo(set, &csvs, &a.out_dir);
    }
    let mut shards = Vec::new();
    for f in &jsons {
        let bytes =
            hsmc_sim::files::read_capped(f).map_err(|e| usage(format!("{}: {e}", f.display())))?;
        let s: Shard = serde_json::from_slice(&bytes)
            .map_err(|e| usage(format!("{}: not a shard file ({e})", f.display())))?;
        shards.push(s);
    }
    match merged::merge(&shards).map_err(usage)? {
        Merged::Leaderboard(ctx, cells) => {
            super::leaderboard::declare_outputs(&mut set, &a.out_dir, &ctx)?;
            super::leaderboard::write_leaderboard(set, Some(&a.out_dir), &cells, &ctx)
        }
        Merged::Faults(ctx, cells) => {
            super::faults::write_faults_declared(set, &a.out_dir, &cells, &ctx)
        }
    }
}

/// The runs of every CSV, checked to be one whole batch, in index order.
fn merge_montecarlo(mut set: OutputSet, files: &[PathBuf], dir: &Path) -> Result<u8> {
    let mut rows: Vec<RunSummary> = super::montecarlo::read_one_batch(files)?;
    rows.sort_by_key(|r| r.index);
    if let Some(w) = rows.windows(2).find(|w| w[0].index == w[1].index) {
        return Err(usage(format!(
            "run {} is in two of the files (overlapping shards?)",
            w[0].index
        )));
    }
    let batch = rows.first().map_or(0, |r| r.batch_runs);
    if let Some((i, _)) = rows.iter().enumerate().find(|(i, r)| r.index != *i) {
        return Err(usage(format!(
            "run {i} of the batch of {batch} runs is in none of the files (a shard missing?)"
        )));
    }
    if rows.len() != batch {
        return Err(usage(format!(
            "runs {}..{batch} of the batch are in none of the files (a shard missing?)",
            rows.len()
        )));
    }
    let path = dir.join(MONTECARLO_FILE);
    declare(&mut set, &[("--out-dir", &path)])?;
    set.write(&path, |w| {
        montecarlo::write_csv(w, &rows).map_err(std::io::Error::other)
    })
    .map_err(set_error)?;
    set.commit().map_err(set_error)?;
    out!(
        "{} runs of {} on {} from {} files: {}",
        rows.len(),
        rows[0].controller,
        rows[0].scenario,
        files.len(),
        path.display()
    );
    Ok(0)
}
