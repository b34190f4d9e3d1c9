//! `hsmc montecarlo` and `hsmc mc-summary`.

use super::*;
use crate::args::*;
use hsmc_sim::montecarlo::partial::{PartialBatch, PartialError};
use hsmc_sim::montecarlo::{self, BatchId};
use std::sync::Mutex;

pub(crate) fn cmd_montecarlo(a: &McArgs) -> Result<u8> {
    check_runs_jobs(a.runs, montecarlo::MAX_BATCH_RUNS, a.jobs)?;
    last_seed(a.common.seed, a.runs)?;
    let (cfg, reference, perturb) = load_common(&a.common, a.perturb)?;
    let resolved = cfg.resolve(a.controller, reference.name()).map_err(usage)?;
    hsmc_sim::config::check_steps(
        &hsmc_sim::runner::duration_field(&reference),
        hsmc_sim::runner::duration_of(&resolved, &reference),
        &resolved,
    )
    .map_err(usage)?;
    let (i, k) = a.shard.unwrap_or((1, 1));
    let range = montecarlo::shard_range(a.runs, i, k);
    if range.is_empty() {
        return Err(usage(format!(
            "--shard {i}/{k} of --runs {}: this shard has no runs (use at most {} shards)",
            a.runs, a.runs
        )));
    }
    if range.len() > montecarlo::MAX_RUNS {
        return Err(usage(format!(
            "--runs {}: {} runs in one process, more than the cap of {} (each run's summary is kept in memory): split the batch with --shard",
            a.runs,
            range.len(),
            montecarlo::MAX_RUNS
        )));
    }
    let perturb = perturb.unwrap_or_default();
    let id = BatchId {
        scenario: reference.name().to_string(),
        controller: a.controller.name().to_string(),
        preset: a.common.preset.to_string(),
        base_seed: a.common.seed,
        batch_runs: a.runs,
        perturb: perturb.spec(),
        config: montecarlo::config_digest(&resolved),
    };
    // The output is checked (and its partial file opened) before any run.
    let (partial, done) = match &a.out {
        Some(out) => {
            let mut set = output_set(a.common.config.as_deref(), &cfg, &[]);
            set.output_with("--out", out, &[".partial", ".lock"])
                .map_err(set_error)?;
            let (p, done) =
                PartialBatch::open(out, a.resume, &id, &range).map_err(partial_error)?;
            (Some(p), done)
        }
        None => (None, Vec::new()),
    };
    let have: std::collections::BTreeSet<usize> = done.iter().map(|r| r.index).collect();
    let todo: Vec<usize> = range.clone().filter(|i| !have.contains(i)).collect();
    let (bar, pool) = progress_and_pool(todo.len() as u64, a.jobs)?;
    let start = std::time::Instant::now();
    // With --out the rows live in the partial file only.
    let rows = Mutex::new(Vec::new());
    let new = std::sync::atomic::AtomicUsize::new(0);
    pool.install(|| {
        montecarlo::run_indices(
            &resolved,
            &reference,
            a.controller,
            a.common.seed,
            &todo,
            &perturb,
            &|mut r| {
                r.preset = id.preset.clone();
                r.batch_runs = id.batch_runs;
                r.perturb = id.perturb.clone();
                r.config = id.config.clone();
                match &partial {
                    Some(p) => p.append(&r),
                    None => rows.lock().unwrap_or_else(|e| e.into_inner()).push(r),
                }
                new.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                bar.inc(1);
            },
        )
    });
    bar.finish_and_clear();
    let secs = start.elapsed().as_secs_f64();
    let mut rows = rows.into_inner().unwrap_or_else(|e| e.into_inner());
    let new = new.into_inner();
    let all = match partial {
        Some(p) => p.finish().map_err(partial_error)?,
        None => {
            rows.sort_by_key(|r| r.index);
            rows
        }
    };
    out!(
        "{} on {} ({}, preset {}): runs {}..{} of {} (shard {i}/{k}), base seed {}, {:.2} s ({:.0} runs/s){}\n",
        a.controller.name(),
        reference.name(),
        cfg.world(),
        a.common.preset,
        range.start,
        range.end,
        a.runs,
        a.common.seed,
        secs,
        new as f64 / secs,
        if all.len() > new {
            format!(", {} resumed from the partial file", all.len() - new)
        } else {
            String::new()
        }
    );
    print_distributions(&all);
    if let Some(row) = hsmc_studies::floor::floor_row(&cfg, &reference) {
        out!("\nPhysical floor of this set point (nominal vehicle), same columns as `hsmc compare`:\n{row}");
    }
    Ok(0)
}

/// A refused `--resume` is a usage error; a refusing file system is not.
fn partial_error(e: PartialError) -> anyhow::Error {
    match e {
        PartialError::Resume(_) => usage(e.to_string()),
        PartialError::Io(_) | PartialError::Busy(_) => anyhow::anyhow!("{e}"),
    }
}

/// The rows of Monte Carlo CSVs, refused if they are of different batches
/// or a row is not one a batch writes (its index past the batch, its seed
/// not the base seed plus its index): what `mc-summary` and `merge` read.
pub(crate) fn read_one_batch(files: &[PathBuf]) -> Result<Vec<montecarlo::RunSummary>> {
    let mut rows: Vec<montecarlo::RunSummary> = Vec::new();
    for f in files {
        let more = montecarlo::read_csv(f).map_err(usage)?;
        if let (Some(first), Some(other)) = (rows.first(), more.first()) {
            if first.batch() != other.batch() {
                return Err(usage(format!(
                    "{} is another batch than {} ({})",
                    f.display(),
                    files[0].display(),
                    first.batch().differences(&other.batch())
                )));
            }
        }
        rows.extend(more);
    }
    if let Some(r) = rows
        .iter()
        .find(|r| r.batch_runs == 0 || r.index >= r.batch_runs)
    {
        return Err(usage(format!(
            "run {} of a batch of {} runs: not a row hsmc montecarlo writes (index past the batch)",
            r.index, r.batch_runs
        )));
    }
    if let Some(r) = rows
        .iter()
        .find(|r| r.base_seed.checked_add(r.index as u64) != Some(r.seed))
    {
        return Err(usage(format!(
            "run {} has seed {}, not base_seed {} + its index: not a row hsmc montecarlo writes",
            r.index, r.seed, r.base_seed
        )));
    }
    Ok(rows)
}

pub(crate) fn cmd_mc_summary(a: &McSummaryArgs) -> Result<u8> {
    let mut rows = read_one_batch(&a.files)?;
    rows.sort_by_key(|r| r.index);
    let before = rows.len();
    rows.dedup_by_key(|r| r.index);
    if rows.len() != before {
        err!(
            "warning: {} duplicate run indices dropped (overlapping shards?)",
            before - rows.len()
        );
    }
    let batch = rows[0].batch_runs;
    if batch > rows.len() {
        err!(
            "warning: {} of the batch's {batch} runs are missing (shards not given?)",
            batch - rows.len()
        );
    }
    print_distributions(&rows);
    Ok(0)
}
