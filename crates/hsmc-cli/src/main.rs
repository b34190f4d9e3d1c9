//! `hsmc`: run, compare and configure the paper's controllers.

use anyhow::{Context, Result};
use clap::{Args, Parser, Subcommand};
use hsmc_core::controllers::ControllerKind;
use hsmc_core::reference::Scenario;
use hsmc_report::plot::{write_scenario_figures, Format, Series};
use hsmc_report::{noise_recovery, reproduce};
use hsmc_sim::config::Preset;
use hsmc_sim::montecarlo::{self, Perturbation, RunSummary};
use hsmc_sim::output::{read_noise_csv, write_csv, write_json, write_noise_csv};
use hsmc_sim::runner::{run, run_spec, spec_for, RunResult};
use hsmc_sim::user_reference::ReferenceSource;
use hsmc_sim::Config;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// `println!` that ends the program quietly when stdout is closed (e.g.
/// piped into `head`) instead of panicking.
macro_rules! out {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        if writeln!(std::io::stdout(), $($t)*).is_err() {
            std::process::exit(0);
        }
    }};
}

/// Exit code for bad usage or bad input.
const EXIT_USAGE: u8 = 2;
/// Exit code for a run that diverged (its outputs are still written).
const EXIT_DIVERGED: u8 = 3;

#[derive(Parser)]
#[command(
    name = "hsmc",
    version,
    about = "Hierarchical sliding-mode control of a quadrotor with an EKF (Nguyen & La)"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run one controller on one scenario.
    Run(RunArgs),
    /// Run every controller on one scenario and print a metrics table.
    Compare(CompareArgs),
    /// Show the configuration.
    Config(ConfigArgs),
    /// Run every controller with the paper preset and compare them with the published curves.
    Reproduce(ReproduceArgs),
    /// Write the paper's 16 figures (and a 3D path) for one scenario.
    Plot(PlotArgs),
    /// Run every scenario with both presets and write an HTML report.
    Report(ReportArgs),
    /// N seeded runs in parallel; one CSV row per run and the distribution of each metric.
    Montecarlo(McArgs),
    /// The distribution table of Monte Carlo CSV files (e.g. merged shards).
    McSummary(McSummaryArgs),
    /// Measure this build's speed (about ten seconds).
    Bench(BenchArgs),
}

#[derive(Args)]
struct BenchArgs {
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
}

#[derive(Args)]
struct McArgs {
    #[command(flatten)]
    common: Common,
    #[arg(long, value_parser = parse_controller, help = controller_help())]
    controller: ControllerKind,
    /// Number of runs in the whole batch (all shards).
    #[arg(long)]
    runs: usize,
    /// Worker threads [default: all cores].
    #[arg(long)]
    jobs: Option<usize>,
    /// Run only slice I of K (1-based), e.g. 3/8 for a batch scheduler's array job.
    #[arg(long, value_parser = parse_shard)]
    shard: Option<(usize, usize)>,
    /// Write one CSV row per run here.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Perturb each run's plant uniformly within ± these fractions, e.g. mass=0.2,inertia=0.3,drag=0.5.
    #[arg(long, value_parser = parse_perturb)]
    perturb: Option<Perturbation>,
}

#[derive(Args)]
struct McSummaryArgs {
    /// CSV files written by `hsmc montecarlo --out`.
    #[arg(required = true)]
    files: Vec<PathBuf>,
}

fn parse_shard(s: &str) -> Result<(usize, usize), String> {
    let (i, k) = s.split_once('/').ok_or("expected I/K, e.g. 2/8")?;
    let (i, k): (usize, usize) = (
        i.parse().map_err(|_| "I is not a number")?,
        k.parse().map_err(|_| "K is not a number")?,
    );
    if k == 0 || i == 0 || i > k {
        return Err(format!("{i}/{k}: need 1 <= I <= K"));
    }
    Ok((i, k))
}

fn parse_perturb(s: &str) -> Result<Perturbation, String> {
    Perturbation::parse(s).map_err(|e| e.to_string())
}

#[derive(Args)]
struct ReproduceArgs {
    /// setpoint, trajectory, square (or 1, 2, 3).
    #[arg(long, value_parser = parse_paper_scenario)]
    scenario: Scenario,
    /// Folder of published curves named `<scenario>_<signal>uav.csv`
    /// [default: the checkout's reference/scenario1, else ../shared/reference/scenario1].
    #[arg(long)]
    reference_dir: Option<PathBuf>,
    /// Write each run's CSV and the deviations as JSON here.
    #[arg(long)]
    out_dir: Option<PathBuf>,
    /// TOML file overriding settings of the paper preset.
    #[arg(long)]
    config: Option<PathBuf>,
}

#[derive(Args)]
struct PlotArgs {
    #[arg(long, value_parser = parse_paper_scenario)]
    scenario: Scenario,
    #[arg(long, value_enum, default_value_t = Preset::Default)]
    preset: Preset,
    #[arg(long)]
    config: Option<PathBuf>,
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Folder for the figures (created if missing).
    #[arg(long, default_value = "figures")]
    out_dir: PathBuf,
    /// png or svg.
    #[arg(long, default_value = "png", value_parser = parse_format)]
    format: Format,
    /// Overlay the published curves of this folder, dashed.
    #[arg(long)]
    reference_dir: Option<PathBuf>,
}

#[derive(Args)]
struct ReportArgs {
    /// Folder for report.html and its data (created if missing).
    #[arg(long, default_value = "report")]
    out_dir: PathBuf,
    /// Published curves (default as for `reproduce`).
    #[arg(long)]
    reference_dir: Option<PathBuf>,
    #[arg(long, default_value_t = 1)]
    seed: u64,
}

fn parse_paper_scenario(s: &str) -> Result<Scenario, String> {
    Scenario::from_name(s)
        .ok_or_else(|| "expected setpoint, trajectory, square, 1, 2 or 3".to_string())
}

fn parse_format(s: &str) -> Result<Format, String> {
    match s {
        "png" => Ok(Format::Png),
        "svg" => Ok(Format::Svg),
        _ => Err("expected png or svg".into()),
    }
}

/// The published-curve folder: the flag, or the first default that exists.
fn reference_dir(flag: Option<&Path>) -> Result<Option<PathBuf>> {
    if let Some(d) = flag {
        if !d.is_dir() {
            return Err(usage(format!(
                "--reference-dir {}: not a directory",
                d.display()
            )));
        }
        return Ok(Some(d.to_path_buf()));
    }
    // The checkout's copy (from its root, or wherever this binary was built
    // from), then the shared folder next to the checkout.
    let built_from = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../reference/scenario1");
    Ok([
        PathBuf::from("reference/scenario1"),
        built_from,
        PathBuf::from("../shared/reference/scenario1"),
    ]
    .into_iter()
    .find(|p| p.is_dir()))
}

#[derive(Args)]
struct Common {
    /// setpoint, trajectory, square (or 1, 2, 3), or custom ([custom_reference] of --config).
    #[arg(long, value_parser = parse_scenario)]
    scenario: ScenarioArg,
    /// Seed of all randomness (measurement noise, disturbances).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// TOML file overriding any setting of the preset (see `hsmc config --print`).
    #[arg(long)]
    config: Option<PathBuf>,
    /// default (the corrected model) or paper (how the published figures were made).
    #[arg(long, value_enum, default_value_t = Preset::Default)]
    preset: Preset,
}

#[derive(Args)]
struct RunArgs {
    #[command(flatten)]
    common: Common,
    #[arg(long, value_parser = parse_controller, help = controller_help())]
    controller: ControllerKind,
    /// Write the per-step log as CSV.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Write the metrics as JSON.
    #[arg(long)]
    metrics: Option<PathBuf>,
    /// Perturb the plant as `hsmc montecarlo --perturb` does for this seed.
    #[arg(long, value_parser = parse_perturb)]
    perturb: Option<Perturbation>,
    /// Replay this measurement noise (CSV `t,n`, one sample per step added
    /// to every measured component, 0 past its end) instead of the seeded
    /// draws; `hsmc reproduce --out-dir` writes the published runs' noise.
    #[arg(long, conflicts_with = "perturb")]
    noise_file: Option<PathBuf>,
}

#[derive(Args)]
struct CompareArgs {
    #[command(flatten)]
    common: Common,
    /// Directory for each run's CSV and JSON (created if missing).
    #[arg(long)]
    out_dir: Option<PathBuf>,
}

#[derive(Args)]
struct ConfigArgs {
    /// Print the full configuration (the preset merged with --config) as TOML.
    #[arg(long)]
    print: bool,
    #[arg(long)]
    config: Option<PathBuf>,
    #[arg(long, value_enum, default_value_t = Preset::Default)]
    preset: Preset,
}

#[derive(Clone, Copy, Debug)]
enum ScenarioArg {
    Paper(Scenario),
    Custom,
}

fn parse_scenario(s: &str) -> Result<ScenarioArg, String> {
    if s == "custom" {
        return Ok(ScenarioArg::Custom);
    }
    Scenario::from_name(s)
        .map(ScenarioArg::Paper)
        .ok_or_else(|| "expected setpoint, trajectory, square, 1, 2, 3 or custom".to_string())
}

fn parse_controller(s: &str) -> Result<ControllerKind, String> {
    ControllerKind::from_name(s)
        .ok_or_else(|| format!("expected one of {}", ControllerKind::NAMES.join(", ")))
}

/// `--controller`'s help: the controller table's names.
fn controller_help() -> String {
    format!("One of {}.", ControllerKind::NAMES.join(", "))
}

/// An input error: reported on one line with exit code 2.
#[derive(Debug)]
struct UsageError(String);
impl std::fmt::Display for UsageError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}
impl std::error::Error for UsageError {}

fn usage(msg: impl std::fmt::Display) -> anyhow::Error {
    UsageError(msg.to_string()).into()
}

fn load_config(preset: Preset, path: Option<&Path>) -> Result<Config> {
    let base = preset.config();
    match path {
        Some(p) => base.overlay_file(p).map_err(usage),
        None => Ok(base),
    }
}

fn reference_for(arg: ScenarioArg, cfg: &Config) -> Result<ReferenceSource> {
    match arg {
        ScenarioArg::Paper(s) => Ok(ReferenceSource::Scenario(s)),
        ScenarioArg::Custom => ReferenceSource::custom(&cfg.custom_reference)
            .map_err(|e| usage(format!("--scenario custom: {e}"))),
    }
}

fn write_outputs(r: &RunResult, csv: Option<&Path>, json: Option<&Path>) -> Result<()> {
    if let Some(p) = csv {
        write_csv(p, &r.rows).with_context(|| format!("cannot write --out {}", p.display()))?;
    }
    if let Some(p) = json {
        write_json(p, &r.report())
            .with_context(|| format!("cannot write --metrics {}", p.display()))?;
    }
    Ok(())
}

fn fmt_opt(v: Option<f64>, digits: usize) -> String {
    v.map_or("-".into(), |v| format!("{v:.digits$}"))
}

const TABLE_HEAD: &str = "| controller | RMSE x (m) | RMSE y (m) | RMSE z (m) | RMSE psi (rad) | max final error (m) | overshoot z (%) | settling z (s) | ∫Fz² (N²s) | status |\n|---|---|---|---|---|---|---|---|---|---|";

fn table_row(r: &RunResult) -> String {
    let status = if r.divergence.is_some() {
        "diverged"
    } else {
        "ok"
    };
    match &r.metrics {
        None => format!(
            "| {} | - | - | - | - | - | - | - | - | {status} |",
            r.controller.label()
        ),
        Some(m) => {
            let fin =
                m.x.final_error
                    .abs()
                    .max(m.y.final_error.abs())
                    .max(m.z.final_error.abs());
            format!(
                "| {} | {:.4} | {:.4} | {:.4} | {:.4} | {:.4} | {} | {} | {:.0} | {status} |",
                r.controller.label(),
                m.x.rmse,
                m.y.rmse,
                m.z.rmse,
                m.psi.rmse,
                fin,
                fmt_opt(m.z.overshoot, 2),
                fmt_opt(m.z.settling_time, 2),
                m.control_effort.fz
            )
        }
    }
}

fn cmd_run(a: &RunArgs) -> Result<u8> {
    let cfg = load_config(a.common.preset, a.common.config.as_deref())?;
    let reference = reference_for(a.common.scenario, &cfg)?;
    let noise = match &a.noise_file {
        Some(f) => Some(
            read_noise_csv(f).map_err(|e| usage(format!("--noise-file {}: {e}", f.display())))?,
        ),
        None => None,
    };
    let r = match (&a.perturb, &noise) {
        (None, Some(n)) => {
            let resolved = cfg.resolve(a.controller, reference.name()).map_err(usage)?;
            run_spec(
                &spec_for(&resolved, &reference, a.controller)
                    .seed(0)
                    .noise_replay(Some(n)),
            )
        }
        (None, None) => run(&cfg, &reference, a.controller, a.common.seed).map_err(usage)?,
        (Some(p), _) => {
            let resolved = cfg.resolve(a.controller, reference.name()).map_err(usage)?;
            let plant = p.plant(&resolved.vehicle, a.common.seed);
            run_spec(
                &spec_for(&resolved, &reference, a.controller)
                    .seed(a.common.seed)
                    .plant(Some(plant)),
            )
        }
    };
    write_outputs(&r, a.out.as_deref(), a.metrics.as_deref())?;
    out!("{TABLE_HEAD}\n{}", table_row(&r));
    Ok(report_divergence(&r))
}

fn report_divergence(r: &RunResult) -> u8 {
    match &r.divergence {
        Some(d) => {
            eprintln!(
                "error: {} on {}: {d} (outputs up to that point were written)",
                r.controller.name(),
                r.reference
            );
            EXIT_DIVERGED
        }
        None => 0,
    }
}

fn cmd_compare(a: &CompareArgs) -> Result<u8> {
    let cfg = load_config(a.common.preset, a.common.config.as_deref())?;
    let reference = reference_for(a.common.scenario, &cfg)?;
    if let Some(d) = &a.out_dir {
        std::fs::create_dir_all(d)
            .with_context(|| format!("cannot create --out-dir {}", d.display()))?;
    }
    out!(
        "Scenario {} ({} s, seed {}, preset {}), all controllers:\n",
        reference.name(),
        hsmc_sim::runner::duration_of(&cfg, &reference),
        a.common.seed,
        a.common.preset
    );
    out!("{TABLE_HEAD}");
    let mut code = 0;
    for kind in ControllerKind::ALL {
        let r = run(&cfg, &reference, kind, a.common.seed).map_err(usage)?;
        if let Some(d) = &a.out_dir {
            let stem = format!("{}_{}", reference.name(), kind.name());
            write_outputs(
                &r,
                Some(&d.join(format!("{stem}.csv"))),
                Some(&d.join(format!("{stem}.json"))),
            )?;
        }
        out!("{}", table_row(&r));
        code = code.max(report_divergence(&r));
    }
    Ok(code)
}

fn cmd_config(a: &ConfigArgs) -> Result<u8> {
    let cfg = load_config(a.preset, a.config.as_deref())?;
    if a.print {
        out!("{}", cfg.to_toml().trim_end());
    } else {
        out!("configuration is valid; use --print to show it");
    }
    Ok(0)
}

/// Exit code when a reproduced curve deviates beyond its tolerance.
const EXIT_DEVIATES: u8 = 4;

/// Runs every controller on `scenario` with `seeds`, failing on bad config.
fn run_all(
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

fn cmd_reproduce(a: &ReproduceArgs) -> Result<u8> {
    let cfg = load_config(Preset::Paper, a.config.as_deref())?;
    let dir = reference_dir(a.reference_dir.as_deref())?;
    let runs = run_all(&cfg, a.scenario, &reproduce::SPREAD_SEEDS)?;
    let mut code = 0;
    for (_, rs) in &runs {
        code = code.max(report_divergence(&rs[0]));
    }
    if let Some(d) = &a.out_dir {
        std::fs::create_dir_all(d)
            .with_context(|| format!("cannot create --out-dir {}", d.display()))?;
        for (k, rs) in &runs {
            write_outputs(
                &rs[0],
                Some(&d.join(format!("{}_{}.csv", a.scenario.name(), k.name()))),
                None,
            )?;
        }
    }
    let Some(dir) = dir else {
        out!("no published curves: no --reference-dir and no default folder found; runs done, nothing compared");
        return Ok(code);
    };
    let devs = reproduce::compare(&dir, a.scenario.name(), &runs).map_err(usage)?;
    if devs.is_empty() {
        out!(
            "no published curves for scenario {} in {}",
            a.scenario.name(),
            dir.display()
        );
        return Ok(code);
    }
    out!(
        "Paper preset vs published curves ({}), scenario {}; tolerance = {} x noise spread (seeds {:?}) + floor:\n",
        dir.display(),
        a.scenario.name(),
        reproduce::NOISE_FACTOR,
        reproduce::SPREAD_SEEDS
    );
    out!("{}", reproduce::table(&devs).trim_end());
    if let Some(d) = &a.out_dir {
        write_json(
            &d.join(format!("{}_deviations.json", a.scenario.name())),
            &devs,
        )?;
    }
    replayed_comparison(&cfg, &dir, a)?;
    let bad = devs.iter().filter(|d| !d.pass).count();
    if bad > 0 {
        eprintln!(
            "error: {bad} of {} curves deviate from the published ones beyond their tolerance",
            devs.len()
        );
        code = code.max(EXIT_DEVIATES);
    }
    Ok(code)
}

/// The same comparison with the published runs' own noise, recovered from
/// their HSMC curves: what is left is the model, not the noise.
fn replayed_comparison(cfg: &Config, dir: &Path, a: &ReproduceArgs) -> Result<()> {
    let src = ReferenceSource::Scenario(a.scenario);
    let Some((noise, runs)) = noise_recovery::replayed_runs(dir, &src, cfg).map_err(usage)? else {
        out!("\n(no HSMC position and estimated-position curves: the published noise cannot be recovered)");
        return Ok(());
    };
    let devs = reproduce::compare(dir, a.scenario.name(), &runs).map_err(usage)?;
    out!(
        "\nWith the published noise recovered from the {} curves ({} samples; its re-simulated position estimation errors within {:.1e} m RMS of the published ones); not part of the exit code:\n",
        noise_recovery::SOURCES
            .iter()
            .map(|k| k.label())
            .collect::<Vec<_>>()
            .join(", "),
        noise.samples.len(),
        noise.residual
    );
    out!("{}", reproduce::replay_table(&devs).trim_end());
    if let Some(d) = &a.out_dir {
        write_json(
            &d.join(format!("{}_deviations_replayed.json", a.scenario.name())),
            &devs,
        )?;
        write_noise_csv(
            &d.join(format!("{}_published_noise.csv", a.scenario.name())),
            cfg.simulation.ts,
            &noise.samples,
        )?;
    }
    Ok(())
}

fn cmd_plot(a: &PlotArgs) -> Result<u8> {
    let cfg = load_config(a.preset, a.config.as_deref())?;
    let runs = run_all(&cfg, a.scenario, &[a.seed])?;
    std::fs::create_dir_all(&a.out_dir)
        .with_context(|| format!("cannot create --out-dir {}", a.out_dir.display()))?;
    let dir = match &a.reference_dir {
        Some(d) => reference_dir(Some(d))?,
        None => None,
    };
    let n = write_figures(
        &a.out_dir,
        a.scenario,
        a.preset.name(),
        &runs,
        dir.as_deref(),
        a.format,
    )?;
    out!("wrote {n} figures to {}", a.out_dir.display());
    Ok(runs
        .iter()
        .map(|(_, r)| report_divergence(&r[0]))
        .max()
        .unwrap_or(0))
}

/// The 16 figures and the 3D path of one scenario; returns how many.
fn write_figures(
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

fn cmd_report(a: &ReportArgs) -> Result<u8> {
    let dir = reference_dir(a.reference_dir.as_deref())?;
    std::fs::create_dir_all(&a.out_dir)
        .with_context(|| format!("cannot create --out-dir {}", a.out_dir.display()))?;
    let path = hsmc_report::report::write_report(&a.out_dir, dir.as_deref(), a.seed)
        .map_err(|e| anyhow::anyhow!(e))?;
    out!("wrote {}", path.display());
    Ok(0)
}

fn print_distributions(rows: &[RunSummary]) {
    let diverged = rows.iter().filter(|r| r.diverged).count();
    out!("{} runs, {} diverged\n", rows.len(), diverged);
    out!("| metric | mean | std | p5 | p50 | p95 | worst | worst seed |\n|---|---|---|---|---|---|---|---|");
    for d in montecarlo::distributions(rows) {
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

fn cmd_montecarlo(a: &McArgs) -> Result<u8> {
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

fn cmd_mc_summary(a: &McSummaryArgs) -> Result<u8> {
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

fn cmd_bench(a: &BenchArgs) -> Result<u8> {
    let r = hsmc_sim::bench::run_all();
    if a.json {
        out!("{}", serde_json::to_string_pretty(&r)?);
        return Ok(0);
    }
    out!("| measurement | value |\n|---|---|");
    for (k, v) in &r.ns_per_control_step {
        out!("| control step {k} | {v:.0} ns |");
    }
    out!(
        "| plant period (RK4, sub-steps) | {:.0} ns |",
        r.ns_per_plant_period
    );
    for (k, v) in &r.ms_per_scenario {
        let base = r
            .ms_per_scenario_baseline
            .get(k)
            .copied()
            .unwrap_or(f64::NAN);
        out!("| scenario {k} (AHSMC, logged) | {v:.2} ms (baseline SSE2 loop {base:.2} ms) |");
    }
    out!(
        "| Monte Carlo scenario 3, {} threads | {:.0} runs/s |",
        r.threads,
        r.runs_per_second_montecarlo
    );
    Ok(0)
}

/// Clap's multi-line messages folded into one line.
fn one_line(e: &clap::Error) -> String {
    e.to_string()
        .lines()
        .map(str::trim)
        .filter(|l| {
            !l.is_empty() && !l.starts_with("Usage:") && !l.starts_with("For more information")
        })
        .collect::<Vec<_>>()
        .join(" ")
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            use clap::error::ErrorKind;
            if matches!(
                e.kind(),
                ErrorKind::DisplayHelp
                    | ErrorKind::DisplayVersion
                    | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand
            ) {
                let _ = e.print();
                return ExitCode::from(
                    if e.kind() == ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand {
                        EXIT_USAGE
                    } else {
                        0
                    },
                );
            }
            eprintln!("{}", one_line(&e));
            return ExitCode::from(EXIT_USAGE);
        }
    };
    let res = match &cli.command {
        Command::Run(a) => cmd_run(a),
        Command::Compare(a) => cmd_compare(a),
        Command::Config(a) => cmd_config(a),
        Command::Reproduce(a) => cmd_reproduce(a),
        Command::Plot(a) => cmd_plot(a),
        Command::Report(a) => cmd_report(a),
        Command::Montecarlo(a) => cmd_montecarlo(a),
        Command::McSummary(a) => cmd_mc_summary(a),
        Command::Bench(a) => cmd_bench(a),
    };
    match res {
        Ok(code) => ExitCode::from(code),
        Err(e) => {
            let code = if e.is::<UsageError>() { EXIT_USAGE } else { 1 };
            eprintln!("error: {}", format!("{e:#}").replace('\n', " "));
            ExitCode::from(code)
        }
    }
}
