//! `hsmc montecarlo` and `hsmc mc-summary`.

use super::*;
use crate::args::*;
use hsmc_sim::montecarlo::{self, BatchId};
use std::sync::Mutex;

/// `OUT.partial`: the rows of a batch in progress.
fn partial_path(out: &Path) -> PathBuf {
    let mut s = out.as_os_str().to_owned();
    s.push(".partial");
    PathBuf::from(s)
}

pub(crate) fn cmd_montecarlo(a: &McArgs) -> Result<u8> {
    check_runs_jobs(a.runs, a.jobs)?;
    let cfg = load_config(a.common.preset, a.common.config.as_deref())?;
    let reference = reference_for(a.common.scenario, &cfg)?;
    let resolved = cfg.resolve(a.controller, reference.name()).map_err(usage)?;
    hsmc_sim::config::check_steps(
        &hsmc_sim::runner::duration_field(&reference),
        hsmc_sim::runner::duration_of(&resolved, &reference),
        resolved.simulation.ts,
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
    let perturb = a.perturb.unwrap_or_default();
    let id = BatchId {
        scenario: reference.name().to_string(),
        controller: a.controller.name().to_string(),
        preset: a.common.preset.to_string(),
        base_seed: a.common.seed,
        batch_runs: a.runs,
        perturb: perturb.spec(),
    };
    // The output is checked (and its partial file opened) before any run.
    let mut done: Vec<montecarlo::RunSummary> = Vec::new();
    let partial = match &a.out {
        Some(out) => {
            if let Some(c) = &a.common.config {
                check_distinct(&[("--config", c)], &[("--out", out)])?;
            }
            let p = partial_path(out);
            if a.resume && p.exists() {
                drop_torn_line(&p)?;
                done = montecarlo::read_csv_rows(&p, true)
                    .map_err(|e| usage(format!("--resume: {e}")))?;
                if let Some(r) = done
                    .iter()
                    .find(|r| r.batch() != id || !range.contains(&r.index))
                {
                    return Err(usage(format!(
                        "--resume: {} holds run {} of another batch or shard ({:?}); these flags give {:?}, runs {}..{}",
                        p.display(),
                        r.index,
                        r.batch(),
                        id,
                        range.start,
                        range.end
                    )));
                }
            }
            let f = std::fs::OpenOptions::new()
                .create(true)
                .append(true)
                .open(&p)
                .with_context(|| {
                    format!(
                        "cannot write --out {} (its partial file {})",
                        out.display(),
                        p.display()
                    )
                })?;
            if !a.resume {
                f.set_len(0)
                    .with_context(|| format!("cannot write --out {}", out.display()))?;
            }
            let fresh = f.metadata().map(|m| m.len() == 0).unwrap_or(true);
            let w = csv::WriterBuilder::new().has_headers(fresh).from_writer(f);
            Some((p, Mutex::new(w)))
        }
        None => None,
    };
    let have: std::collections::BTreeSet<usize> = done.iter().map(|r| r.index).collect();
    let todo: Vec<usize> = range.clone().filter(|i| !have.contains(i)).collect();
    let (bar, pool) = progress_and_pool(todo.len() as u64, a.jobs)?;
    let start = std::time::Instant::now();
    let rows = Mutex::new(Vec::with_capacity(todo.len()));
    let write_error: Mutex<Option<String>> = Mutex::new(None);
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
                if let Some((_, w)) = &partial {
                    let mut w = w.lock().unwrap_or_else(|e| e.into_inner());
                    if let Err(e) = w.serialize(&r).and_then(|_| w.flush().map_err(Into::into)) {
                        write_error
                            .lock()
                            .unwrap_or_else(|e| e.into_inner())
                            .get_or_insert(e.to_string());
                    }
                }
                rows.lock().unwrap_or_else(|e| e.into_inner()).push(r);
                bar.inc(1);
            },
        )
    });
    bar.finish_and_clear();
    let secs = start.elapsed().as_secs_f64();
    let mut rows = rows.into_inner().unwrap_or_else(|e| e.into_inner());
    let new = rows.len();
    if let Some(e) = write_error.into_inner().unwrap_or_else(|e| e.into_inner()) {
        return Err(anyhow::anyhow!(
            "cannot write --out {}: {e}",
            a.out.as_deref().unwrap_or(Path::new("")).display()
        ));
    }
    let mut all = match &partial {
        // What was written is what is kept: the final file is the partial
        // one (resumed rows and new ones), sorted.
        Some((p, _)) => montecarlo::read_csv_rows(p, true).map_err(|e| anyhow::anyhow!("{e}"))?,
        None => std::mem::take(&mut rows),
    };
    all.sort_by_key(|r| r.index);
    if let (Some(out), Some((p, _))) = (&a.out, &partial) {
        write_atomic(out, "--out", |w| {
            montecarlo::write_csv(w, &all).map_err(std::io::Error::other)
        })?;
        std::fs::remove_file(p).with_context(|| format!("cannot remove {}", p.display()))?;
    }
    out!(
        "{} on {}: runs {}..{} of {} (shard {i}/{k}), base seed {}, {:.2} s ({:.0} runs/s){}\n",
        a.controller.name(),
        reference.name(),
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

/// A batch killed while writing can leave a torn last line: cut it, so
/// the run it held is simply run again.
fn drop_torn_line(p: &Path) -> Result<()> {
    let bytes = std::fs::read(p).with_context(|| format!("cannot read {}", p.display()))?;
    if bytes.last().is_some_and(|&b| b != b'\n') {
        let keep = bytes.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
        std::fs::OpenOptions::new()
            .write(true)
            .open(p)
            .and_then(|f| f.set_len(keep as u64))
            .with_context(|| format!("cannot repair {}", p.display()))?;
    }
    Ok(())
}

pub(crate) fn cmd_mc_summary(a: &McSummaryArgs) -> Result<u8> {
    let mut rows: Vec<montecarlo::RunSummary> = Vec::new();
    for f in &a.files {
        let more = montecarlo::read_csv(f).map_err(usage)?;
        if let (Some(first), Some(other)) = (rows.first(), more.first()) {
            if first.batch() != other.batch() {
                return Err(usage(format!(
                    "{} is another batch ({:?}) than {} ({:?})",
                    f.display(),
                    other.batch(),
                    a.files[0].display(),
                    first.batch()
                )));
            }
        }
        rows.extend(more);
    }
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
