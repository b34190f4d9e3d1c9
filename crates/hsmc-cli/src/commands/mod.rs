//! One file per subcommand; the helpers they share are here.

mod bench;
mod compare;
mod config;
mod faults;
mod leaderboard;
mod montecarlo;
mod plot;
mod report;
mod reproduce;
mod run;
mod tune;

pub(crate) use bench::cmd_bench;
pub(crate) use compare::cmd_compare;
pub(crate) use config::cmd_config;
pub(crate) use faults::cmd_faults;
pub(crate) use leaderboard::cmd_leaderboard;
pub(crate) use montecarlo::{cmd_mc_summary, cmd_montecarlo};
pub(crate) use plot::cmd_plot;
pub(crate) use report::cmd_report;
pub(crate) use reproduce::cmd_reproduce;
pub(crate) use run::cmd_run;
pub(crate) use tune::cmd_tune;

use crate::args::{ScenarioArg, MAX_JOBS, MAX_RUNS};
use crate::exit::{usage, EXIT_DIVERGED};
use anyhow::{Context, Result};
use hsmc_core::controllers::ControllerKind;
use hsmc_core::reference::Scenario;
use hsmc_report::plot::{write_scenario_figures, Format, Series};
use hsmc_sim::config::Preset;
use hsmc_sim::montecarlo::{self as mc, RunSummary};
use hsmc_sim::output::markdown::{table_row, TABLE_HEAD};
use hsmc_sim::output::{write_csv, write_json};
use hsmc_sim::runner::{run, RunResult};
use hsmc_sim::shared;
use hsmc_sim::user_reference::ReferenceSource;
use hsmc_sim::Config;
use std::path::{Path, PathBuf};

/// The published-curve folder: the flag, or the first default that exists.
pub(crate) fn reference_dir(flag: Option<&Path>) -> Result<Option<PathBuf>> {
    if let Some(d) = flag {
        if !d.is_dir() {
            return Err(usage(format!(
                "--reference-dir {}: not a directory",
                d.display()
            )));
        }
        return Ok(Some(d.to_path_buf()));
    }
    // The shared folder beside the working directory (a checkout's root),
    // then the one beside the checkout this binary was built in.
    Ok([
        Path::new("../shared").join(shared::PUBLISHED_CURVES),
        shared::shared_dir().join(shared::PUBLISHED_CURVES),
    ]
    .into_iter()
    .find(|p| p.is_dir()))
}

/// Said when no folder of published curves is found.
pub(crate) const NO_PUBLISHED_CURVES: &str = "no published curves (no --reference-dir, no \
    ../shared/reference/scenario1): they are the authors' MATLAB figures, converted by \
    scripts/fig_to_csv.py (docs/reproduce.md)";

pub(crate) fn load_config(preset: Preset, path: Option<&Path>) -> Result<Config> {
    let base = preset.config();
    match path {
        Some(p) => base.overlay_file(p).map_err(usage),
        None => Ok(base),
    }
}

pub(crate) fn reference_for(arg: ScenarioArg, cfg: &Config) -> Result<ReferenceSource> {
    match arg {
        ScenarioArg::Paper(s) => Ok(ReferenceSource::Scenario(s)),
        ScenarioArg::Custom => ReferenceSource::custom(&cfg.custom_reference)
            .map_err(|e| usage(format!("--scenario custom: {e}"))),
    }
}

/// A progress bar on stderr when it is a terminal (hidden otherwise) and
/// the worker pool of `--jobs` threads (all cores by default).
pub(crate) fn progress_and_pool(
    total: u64,
    jobs: Option<usize>,
) -> Result<(indicatif::ProgressBar, rayon::ThreadPool)> {
    use std::io::IsTerminal;
    let bar = if std::io::stderr().is_terminal() {
        indicatif::ProgressBar::new(total)
    } else {
        indicatif::ProgressBar::hidden()
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs.unwrap_or(0))
        .build()
        .context("cannot start the worker threads")?;
    Ok((bar, pool))
}

/// `--runs` and `--jobs` within their bounds.
pub(crate) fn check_runs_jobs(runs: usize, jobs: Option<usize>) -> Result<()> {
    if runs == 0 || runs > MAX_RUNS {
        return Err(usage(format!(
            "--runs must be in 1..={MAX_RUNS} (got {runs})"
        )));
    }
    if let Some(j) = jobs {
        if j == 0 || j > MAX_JOBS {
            return Err(usage(format!("--jobs must be in 1..={MAX_JOBS} (got {j})")));
        }
    }
    Ok(())
}

/// Writes `path` atomically ([`hsmc_sim::output::write_atomic`]); errors
/// name the flag.
pub(crate) fn write_atomic(
    path: &Path,
    flag: &str,
    f: impl FnOnce(&mut dyn std::io::Write) -> std::io::Result<()>,
) -> Result<()> {
    hsmc_sim::output::write_atomic(path, f)
        .with_context(|| format!("cannot write {flag} {}", path.display()))
}

/// Writes `value` as pretty JSON (with a final newline) atomically.
pub(crate) fn write_json_pretty(
    path: &Path,
    flag: &str,
    value: &impl serde::Serialize,
) -> Result<()> {
    write_atomic(path, flag, |w| {
        serde_json::to_writer_pretty(&mut *w, value).map_err(std::io::Error::other)?;
        writeln!(w)
    })
}

/// The path a file would have once created: the canonical parent joined
/// with the file name (so `./a.csv` and `a.csv` compare equal).
fn identity(p: &Path) -> PathBuf {
    if let Ok(c) = p.canonicalize() {
        return c;
    }
    let parent = match p.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    match (parent.canonicalize(), p.file_name()) {
        (Ok(d), Some(n)) => d.join(n),
        _ => p.to_path_buf(),
    }
}

/// No output replaces an input or another output of the same command.
pub(crate) fn check_distinct(inputs: &[(&str, &Path)], outputs: &[(&str, &Path)]) -> Result<()> {
    for (i, (flag, out)) in outputs.iter().enumerate() {
        let id = identity(out);
        for (in_flag, input) in inputs {
            if identity(input) == id {
                return Err(usage(format!(
                    "{flag} {} is the input {in_flag}: it would be overwritten",
                    out.display()
                )));
            }
        }
        for (other_flag, other) in &outputs[..i] {
            if identity(other) == id {
                return Err(usage(format!(
                    "{flag} {} is also {other_flag}: one output would replace the other",
                    out.display()
                )));
            }
        }
    }
    Ok(())
}

pub(crate) fn write_outputs(r: &RunResult, csv: Option<&Path>, json: Option<&Path>) -> Result<()> {
    if let Some(p) = csv {
        write_csv(p, &r.rows).with_context(|| format!("cannot write --out {}", p.display()))?;
    }
    if let Some(p) = json {
        write_json(p, &hsmc_sim::output::RunReport::of(r))
            .with_context(|| format!("cannot write --metrics {}", p.display()))?;
    }
    Ok(())
}

pub(crate) fn report_divergence(r: &RunResult) -> u8 {
    match &r.divergence {
        Some(d) => {
            err!(
                "error: {} on {}: {d} (outputs up to that point were written)",
                r.controller.name(),
                r.reference
            );
            EXIT_DIVERGED
        }
        None => 0,
    }
}

/// Runs every controller on `scenario` with `seeds`, failing on bad config.
pub(crate) fn run_all(
    cfg: &Config,
    scenario: Scenario,
    seeds: &[u64],
) -> Result<Vec<(ControllerKind, Vec<RunResult>)>> {
    let src = ReferenceSource::Scenario(scenario);
    ControllerKind::ALL
        .iter()
        .map(|&k| {
            let runs = seeds
                .iter()
                .map(|&s| run(cfg, &src, k, s).map_err(usage))
                .collect::<Result<Vec<_>>>()?;
            Ok((k, runs))
        })
        .collect()
}

/// The 16 figures and the 3D path of one scenario; returns how many.
pub(crate) fn write_figures(
    out: &Path,
    scenario: Scenario,
    preset: &str,
    runs: &[(ControllerKind, Vec<RunResult>)],
    published: Option<&Path>,
    format: Format,
) -> Result<usize> {
    let series = Series::first_of(runs);
    let figs = write_scenario_figures(out, "", scenario.name(), preset, &series, published, format)
        .map_err(usage)?;
    Ok(figs.len())
}

pub(crate) fn print_distributions(rows: &[RunSummary]) {
    let diverged = rows.iter().filter(|r| r.diverged).count();
    out!("{} runs, {} diverged\n", rows.len(), diverged);
    out!("| metric | mean | std | p5 | p50 | p95 | worst | worst seed |\n|---|---|---|---|---|---|---|---|");
    for d in mc::distributions(rows) {
        out!(
            "| {} | {:.4} | {:.4} | {:.4} | {:.4} | {:.4} | {:.4} | {} |",
            d.metric,
            d.mean,
            d.std,
            d.p5,
            d.p50,
            d.p95,
            d.worst,
            d.worst_seed
        );
    }
}
