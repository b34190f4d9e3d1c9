//! One file per subcommand; the helpers they share are here.

mod bench;
mod compare;
mod config;
mod estimate;
mod estimate_replay;
mod faults;
mod leaderboard;
mod merge;
mod montecarlo;
mod plot;
mod report;
mod reproduce;
mod run;
mod tune;

pub(crate) use bench::cmd_bench;
pub(crate) use compare::cmd_compare;
pub(crate) use config::cmd_config;
pub(crate) use estimate::cmd_estimate;
pub(crate) use faults::cmd_faults;
pub(crate) use leaderboard::cmd_leaderboard;
pub(crate) use merge::cmd_merge;
pub(crate) use montecarlo::{cmd_mc_summary, cmd_montecarlo};
pub(crate) use plot::cmd_plot;
pub(crate) use report::cmd_report;
pub(crate) use reproduce::cmd_reproduce;
pub(crate) use run::cmd_run;
pub(crate) use tune::cmd_tune;

use crate::args::{Common, MAX_JOBS};
use crate::exit::{usage, EXIT_DIVERGED};
use anyhow::{Context, Result};
use hsmc_core::controllers::ControllerKind;
use hsmc_report::plot::{write_scenario_figures, Format, Series};
use hsmc_sim::config::Preset;
use hsmc_sim::montecarlo::Perturbation;
use hsmc_sim::montecarlo::{self as mc, RunSummary};
use hsmc_sim::output::markdown::{table_row, TABLE_HEAD};
use hsmc_sim::output::{OutputSet, SetError};
use hsmc_sim::runner::{run, RunResult};
use hsmc_sim::shared;
use hsmc_sim::user_reference::ReferenceSource;
use hsmc_sim::Config;
use std::path::{Path, PathBuf};

/// Declares `--out-dir` in `set`: created at the first file written into
/// it (never by a refused command), and no other command's meanwhile.
pub(crate) fn own_out_dir(set: &mut OutputSet, d: &Path) -> Result<()> {
    set.out_dir("--out-dir", d).map_err(set_error)
}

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
    load_config_on(preset, None, None, path)
}

/// [`load_config`] with `--airframe` and `--gains` laid under the file.
pub(crate) fn load_config_on(
    preset: Preset,
    airframe: Option<hsmc_core::params::AirframeName>,
    gains: Option<hsmc_sim::config::GainsSource>,
    path: Option<&Path>,
) -> Result<Config> {
    let base = hsmc_sim::arguments::with_airframe(preset.config(), airframe, gains)
        .map_err(|e| usage(format!("--airframe/--gains: {e}")))?;
    match path {
        Some(p) => base
            .overlay_file_as(p, airframe.map(|a| a.name()))
            .map_err(usage),
        None => Ok(base),
    }
}

/// [`load_config_on`] flying the plant of `--plant` (if given): what the
/// commands without a scenario of their own take.
pub(crate) fn load_plant(
    preset: Preset,
    airframe: Option<hsmc_core::params::AirframeName>,
    gains: Option<hsmc_sim::config::GainsSource>,
    plant: Option<hsmc_sim::config::PlantModel>,
    sensors: Option<hsmc_sim::config::SensorSuite>,
    path: Option<&Path>,
) -> Result<Config> {
    let choice = hsmc_sim::arguments::PlantChoice {
        sensors,
        ..hsmc_sim::arguments::PlantChoice::model_opt(plant)
    };
    let cfg = load_config_on(preset, airframe, gains, path)?;
    hsmc_sim::arguments::setup(&cfg, choice, &[], None, None, None)
        .map(|s| s.cfg)
        .map_err(|e| {
            let flag = match e.argument() {
                hsmc_sim::arguments::Argument::Sensors => "--sensors",
                _ => "--plant",
            };
            usage(format!("{flag}: {e}"))
        })
}

/// The configuration of `--preset`, `--config`, `--airframe`, `--plant`, `--fault` and `--duration`,
/// the reference of `--scenario`, and the one plant perturbation of
/// `perturb` (`--perturb`) or of the fault rows (the mismatch row).
pub(crate) fn load_common(
    c: &Common,
    perturb: Option<Perturbation>,
) -> Result<(Config, ReferenceSource, Option<Perturbation>)> {
    use hsmc_sim::arguments::{setup, Argument, PlantChoice};
    let cfg = load_config_on(c.preset, c.airframe, c.gains, c.config.as_deref())?;
    let names: Vec<&str> = c.fault.iter().map(String::as_str).collect();
    let plant = PlantChoice {
        model: c.plant,
        airframe: None,
        sensors: c.sensors,
        estimator: c.estimator,
    };
    let s = setup(&cfg, plant, &names, Some(c.scenario), c.duration, perturb).map_err(|e| {
        let flag = match e.argument() {
            Argument::Plant => "--plant",
            Argument::Airframe => "--airframe",
            Argument::Sensors => "--sensors/--estimator",
            Argument::Faults => "--fault",
            Argument::CustomScenario => "--scenario custom",
            Argument::Duration => "--duration",
            Argument::Perturb => "--perturb",
        };
        usage(format!("{flag}: {e}"))
    })?;
    let reference = s.reference.expect("a scenario was named");
    Ok((s.cfg, reference, s.perturb))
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

/// The last seed of `runs` seeds from `seed`, refused past the largest
/// (seeds never wrap around to 0).
pub(crate) fn last_seed(seed: u64, runs: usize) -> Result<u64> {
    hsmc_sim::montecarlo::last_seed(seed, runs).ok_or_else(|| {
        usage(format!(
            "--seed {seed} + --runs {runs} passes the largest seed {}",
            u64::MAX
        ))
    })
}

/// `--runs` (at most `max`, the command's memory cap) and `--jobs` within
/// their bounds.
pub(crate) fn check_runs_jobs(runs: usize, max: usize, jobs: Option<usize>) -> Result<()> {
    if runs == 0 || runs > max {
        return Err(usage(format!("--runs must be in 1..={max} (got {runs})")));
    }
    if let Some(j) = jobs {
        if j == 0 || j > MAX_JOBS {
            return Err(usage(format!("--jobs must be in 1..={MAX_JOBS} (got {j})")));
        }
    }
    Ok(())
}

/// The outputs of a command, its inputs recorded: `--config`, the custom
/// reference file it names and `extra` (see [`OutputSet`]).
pub(crate) fn output_set(
    config: Option<&Path>,
    cfg: &Config,
    extra: &[(&str, &Path)],
) -> OutputSet {
    let mut set = OutputSet::new();
    if let Some(c) = config {
        set.input("--config", c);
    }
    if !cfg.custom_reference.file.is_empty() {
        set.input(
            "custom_reference.file",
            Path::new(&cfg.custom_reference.file),
        );
    }
    for (flag, p) in extra {
        set.input(flag, p);
    }
    set
}

/// A refused output is a usage error (exit 2); a refusing file system is not.
pub(crate) fn set_error(e: SetError) -> anyhow::Error {
    if e.is_usage() {
        usage(e.to_string())
    } else {
        anyhow::anyhow!("{e}")
    }
}

/// Declares `outputs` (flag, path) in `set`, before any work.
pub(crate) fn declare(set: &mut OutputSet, outputs: &[(&str, &Path)]) -> Result<()> {
    for (flag, p) in outputs {
        set.output(flag, p).map_err(set_error)?;
    }
    Ok(())
}

/// Writes a run's log (CSV) and metrics (JSON) into `set`.
pub(crate) fn stage_run(
    set: &mut OutputSet,
    r: &RunResult,
    csv: Option<&Path>,
    json: Option<&Path>,
) -> Result<()> {
    if let Some(p) = csv {
        set.write(p, |w| {
            hsmc_sim::output::csv::write_csv_to(w, &r.rows).map_err(std::io::Error::other)
        })
        .map_err(set_error)?;
    }
    if let Some(p) = json {
        let text = hsmc_sim::output::json::to_json(&hsmc_sim::output::RunReport::of(r))
            .map_err(|e| anyhow::anyhow!("{e}"))?;
        set.write(p, |w| w.write_all((text + "\n").as_bytes()))
            .map_err(set_error)?;
    }
    Ok(())
}

/// Writes `value` as pretty JSON (with a final newline) into `set`.
pub(crate) fn stage_json_pretty(
    set: &mut OutputSet,
    path: &Path,
    value: &impl serde::Serialize,
) -> Result<()> {
    set.write(path, |w| {
        serde_json::to_writer_pretty(&mut *w, value).map_err(std::io::Error::other)?;
        writeln!(w)
    })
    .map_err(set_error)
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

/// Runs the controllers `kinds` on `scenario` with `seeds`, failing on bad config.
pub(crate) fn run_all(
    cfg: &Config,
    kinds: impl Iterator<Item = ControllerKind>,
    src: &ReferenceSource,
    seeds: &[u64],
) -> Result<Vec<(ControllerKind, Vec<RunResult>)>> {
    kinds
        .map(|k| {
            let runs = seeds
                .iter()
                .map(|&s| run(cfg, src, k, s).map_err(usage))
                .collect::<Result<Vec<_>>>()?;
            Ok((k, runs))
        })
        .collect()
}

/// The 16 figures and the 3D path of one scenario, into `set`; returns
/// how many.
pub(crate) fn write_figures(
    set: &mut OutputSet,
    out: &Path,
    scenario: &str,
    preset: &str,
    runs: &[(ControllerKind, Vec<RunResult>)],
    published: Option<&Path>,
    format: Format,
) -> Result<usize> {
    let series = Series::first_of(runs);
    let figs = write_scenario_figures(set, out, "", scenario, preset, &series, published, format)
        .map_err(|e| match e {
        hsmc_report::ReportError::Output(e) => set_error(e),
        e => usage(e),
    })?;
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
