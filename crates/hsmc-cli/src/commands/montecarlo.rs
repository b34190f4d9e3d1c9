//! `hsmc montecarlo` and `hsmc mc-summary`.

use super::*;
use crate::args::*;
use hsmc_sim::montecarlo;

pub(crate) fn cmd_montecarlo(a: &McArgs) -> Result<u8> {
    use std::io::IsTerminal;
    if a.runs == 0 {
        return Err(usage("--runs must be at least 1"));
    }
    if a.jobs == Some(0) {
        return Err(usage("--jobs must be at least 1"));
    }
    let cfg = load_config(a.common.preset, a.common.config.as_deref())?;
    let reference = reference_for(a.common.scenario, &cfg)?;
    let resolved = cfg.resolve(a.controller, reference.name()).map_err(usage)?;
    let (i, k) = a.shard.unwrap_or((1, 1));
    let range = montecarlo::shard_range(a.runs, i, k);
    let perturb = a.perturb.unwrap_or_default();
    let bar = if std::io::stderr().is_terminal() {
        indicatif::ProgressBar::new(range.len() as u64)
    } else {
        indicatif::ProgressBar::hidden()
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(a.jobs.unwrap_or(0))
        .build()
        .context("cannot start the worker threads")?;
    let start = std::time::Instant::now();
    let rows = pool.install(|| {
        montecarlo::run_batch(
            &resolved,
            &reference,
            a.controller,
            a.common.seed,
            range.clone(),
            &perturb,
            &|| bar.inc(1),
        )
    });
    bar.finish_and_clear();
    let secs = start.elapsed().as_secs_f64();
    if let Some(p) = &a.out {
        let f = std::fs::File::create(p)
            .with_context(|| format!("cannot write --out {}", p.display()))?;
        montecarlo::write_csv(std::io::BufWriter::new(f), &rows)
            .with_context(|| format!("cannot write --out {}", p.display()))?;
    }
    out!(
        "{} on {}: runs {}..{} of {} (shard {i}/{k}), base seed {}, {:.2} s ({:.0} runs/s)\n",
        a.controller.name(),
        reference.name(),
        range.start,
        range.end,
        a.runs,
        a.common.seed,
        secs,
        rows.len() as f64 / secs
    );
    print_distributions(&rows);
    Ok(0)
}

pub(crate) fn cmd_mc_summary(a: &McSummaryArgs) -> Result<u8> {
    let mut rows = Vec::new();
    for f in &a.files {
        rows.extend(montecarlo::read_csv(f).map_err(usage)?);
    }
    rows.sort_by_key(|r| r.index);
    let before = rows.len();
    rows.dedup_by_key(|r| r.index);
    if rows.len() != before {
        eprintln!(
            "warning: {} duplicate run indices dropped (overlapping shards?)",
            before - rows.len()
        );
    }
    print_distributions(&rows);
    Ok(0)
}
