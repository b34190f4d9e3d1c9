//! The command line: every subcommand's flags.

use clap::{Args, Parser, Subcommand};
use hsmc_core::controllers::ControllerKind;
use hsmc_core::params::AirframeName;
use hsmc_core::reference::Scenario;
use hsmc_report::plot::Format;
use hsmc_sim::arguments::ScenarioChoice;
use hsmc_sim::config::{PlantModel, Preset};
use hsmc_sim::montecarlo::Perturbation;
use std::path::PathBuf;

mod studies;
pub(crate) use studies::*;

#[derive(Parser)]
#[command(
    name = "hsmc",
    version,
    about = "Hierarchical sliding-mode control of a quadrotor with an EKF (Nguyen & La)"
)]
pub(crate) struct Cli {
    #[command(subcommand)]
    pub(crate) command: Command,
    /// Run batches (montecarlo, and where they batch runs) one run at a
    /// time instead of several side by side in SIMD lanes; the results are
    /// the same bit for bit.
    #[arg(long, global = true)]
    pub(crate) no_simd: bool,
}

#[derive(Subcommand)]
pub(crate) enum Command {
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
    /// Combine the shards of a batch (leaderboard, faults or montecarlo --shard) into the files one run writes.
    Merge(MergeArgs),
    /// Measure this build's speed (about ten seconds).
    Bench(BenchArgs),
    /// The standard fault suite: every fault alone, N seeds, held / degraded / lost per controller.
    Faults(FaultsArgs),
    /// Tune one controller's gains with CMA-ES on chosen scenarios and seeds.
    Tune(TuneArgs),
    /// Paper vs tuned gains of every controller on held-out seeds, nominal and under the fault suite, with 95 % intervals and ranks.
    Leaderboard(LeaderboardArgs),
    /// Replay a PX4 log's IMU and magnetometer (--ulog) or one of PX4-ECL's sensor streams (--replay) through the IMU EKF and compare it with PX4's own estimate.
    Estimate(EstimateArgs),
}

#[derive(Args)]
#[command(group(clap::ArgGroup::new("input").required(true).args(["ulog", "replay"])))]
pub(crate) struct EstimateArgs {
    /// The PX4 ULog file (topics sensor_combined and vehicle_attitude).
    #[arg(long)]
    pub(crate) ulog: Option<PathBuf>,
    /// A PX4-ECL replay stream (t_us,kind,values: imu, mag, baro, gps, landed), fused as EKF2 fuses it.
    #[arg(long)]
    pub(crate) replay: Option<PathBuf>,
    /// With --replay: EKF2's output on that stream (PX4-ECL's change_indication CSV), to compare with.
    #[arg(long, requires = "replay")]
    pub(crate) reference: Option<PathBuf>,
    /// With --replay: a TOML file with a [replay] table (noises, gates, delay, declination).
    #[arg(long, requires = "replay")]
    pub(crate) config: Option<PathBuf>,
    /// With --reference: seconds after EKF2's start before the comparison starts (its alignment).
    #[arg(long, requires = "reference", default_value_t = 5.0)]
    pub(crate) skip: f64,
    /// Write the estimate here. --ulog: t, roll, pitch, yaw, roll_px4, pitch_px4, yaw_px4 (s, degrees, PX4's frames). --replay: t, roll, pitch, yaw (deg), vn, ve, vd (m/s), pn, pe, pd (m, NED about the first fix), and with --reference EKF2's same names with the suffix _ekf2.
    #[arg(long)]
    pub(crate) out: Option<PathBuf>,
    /// The magnetometer's heading σ (rad).
    #[arg(long, default_value_t = 0.05, conflicts_with = "replay")]
    pub(crate) mag_noise: f64,
    /// Let the magnetometer correct the tilt too (the exact heading row); by default it corrects the yaw only, as PX4's heading fusion.
    #[arg(long, conflicts_with = "replay")]
    pub(crate) mag_tilt: bool,
    /// Leave the magnetometer out.
    #[arg(long, conflicts_with = "replay")]
    pub(crate) no_mag: bool,
    /// Initial σ of the accelerometer bias (m/s²; PX4 EKF2's EKF2_ABIAS_INIT is 0.2); the default takes the accelerometer as calibrated, as PX4's Q estimator does.
    #[arg(long, default_value_t = 0.02, conflicts_with = "replay")]
    pub(crate) accel_bias: f64,
}

/// Most worker threads `--jobs` accepts.
pub(crate) const MAX_JOBS: usize = 256;

#[derive(Args)]
pub(crate) struct FaultsArgs {
    /// setpoint, trajectory, square (or 1, 2, 3), step, figure-eight, gust-hover.
    #[arg(long, value_enum)]
    pub(crate) scenario: Scenario,
    /// Only this controller [default: all].
    #[arg(long, value_parser = parse_controller)]
    pub(crate) controller: Option<ControllerKind>,
    /// Seeds per fault and controller.
    #[arg(long, default_value_t = 20)]
    pub(crate) runs: usize,
    /// First seed (seeds SEED..SEED+RUNS-1).
    #[arg(long, default_value_t = 1)]
    pub(crate) seed: u64,
    #[arg(long, value_enum, default_value_t = Preset::Default)]
    pub(crate) preset: Preset,
    /// TOML file overriding settings of the preset.
    #[arg(long)]
    pub(crate) config: Option<PathBuf>,
    /// The airframe (paper, crazyflie, hummingbird), as `run --airframe`.
    #[arg(long, value_parser = parse_airframe)]
    pub(crate) airframe: Option<AirframeName>,
    /// The gains (airframe, paper), as `run --gains`.
    #[arg(long, value_enum)]
    pub(crate) gains: Option<hsmc_sim::config::GainsSource>,
    /// The plant (paper, rigid-body), as `run --plant`.
    #[arg(long, value_enum)]
    pub(crate) plant: Option<PlantModel>,
    /// The sensors (paper, mocap, gps), as `run --sensors`: with the IMU EKF the suite flies its own sensor faults instead of the paper measurement's.
    #[arg(long, value_enum)]
    pub(crate) sensors: Option<hsmc_sim::config::SensorSuite>,
    /// Write faults_<scenario>.csv, .json and the heat map .png here (created if missing).
    #[arg(long)]
    pub(crate) out_dir: Option<PathBuf>,
    /// Worker threads [default: all cores].
    #[arg(long)]
    pub(crate) jobs: Option<usize>,
    /// Fly only shard I of K of the cells (1-based, round robin), e.g. 3/8 for one task of a batch scheduler's array job; writes faults_SCENARIO.shard-I-of-K.json into --out-dir for `hsmc merge`.
    #[arg(long, value_parser = parse_study_shard, requires = "out_dir")]
    pub(crate) shard: Option<(usize, usize)>,
}

#[derive(Args)]
pub(crate) struct BenchArgs {
    /// Print JSON instead of a table.
    #[arg(long)]
    pub(crate) json: bool,
}

#[derive(Args)]
pub(crate) struct McArgs {
    #[command(flatten)]
    pub(crate) common: Common,
    #[arg(long, value_parser = parse_controller, help = controller_help())]
    pub(crate) controller: ControllerKind,
    /// Number of runs in the whole batch (all shards).
    #[arg(long)]
    pub(crate) runs: usize,
    /// Worker threads [default: all cores].
    #[arg(long)]
    pub(crate) jobs: Option<usize>,
    /// Run only slice I of K (1-based), e.g. 3/8 for a batch scheduler's array job.
    #[arg(long, value_parser = parse_shard)]
    pub(crate) shard: Option<(usize, usize)>,
    /// Write one CSV row per run here (rows stream to OUT.partial as runs
    /// finish; OUT appears, sorted, when the batch is complete).
    #[arg(long)]
    pub(crate) out: Option<PathBuf>,
    /// Continue a killed batch from OUT.partial (same flags), skipping the runs it holds.
    #[arg(long, requires = "out")]
    pub(crate) resume: bool,
    /// Perturb each run's plant uniformly within ± these fractions, e.g. mass=0.2,inertia=0.3,drag=0.5.
    #[arg(long, value_parser = parse_perturb)]
    pub(crate) perturb: Option<Perturbation>,
}

#[derive(Args)]
pub(crate) struct MergeArgs {
    /// Write the merged files here (created if missing).
    #[arg(long)]
    pub(crate) out_dir: PathBuf,
    /// Shard files (*.shard-I-of-K.json, or the CSVs of montecarlo --shard --out), or folders holding them.
    #[arg(required = true)]
    pub(crate) shards: Vec<PathBuf>,
}

#[derive(Args)]
pub(crate) struct McSummaryArgs {
    /// CSV files written by `hsmc montecarlo --out`.
    #[arg(required = true)]
    pub(crate) files: Vec<PathBuf>,
}

pub(crate) fn parse_shard(s: &str) -> Result<(usize, usize), String> {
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

/// A study's `--shard I/K` (the leaderboard, the fault suite): at most
/// `MAX_SHARDS`, as their merge takes (a Monte Carlo batch's ranges of runs
/// take any K).
pub(crate) fn parse_study_shard(s: &str) -> Result<(usize, usize), String> {
    let (i, k) = parse_shard(s)?;
    let max = hsmc_studies::shard::MAX_SHARDS;
    if k > max {
        return Err(format!("{i}/{k}: at most {max} shards"));
    }
    Ok((i, k))
}

pub(crate) fn parse_perturb(s: &str) -> Result<Perturbation, String> {
    Perturbation::parse(s).map_err(|e| e.to_string())
}

#[derive(Args)]
pub(crate) struct ReproduceArgs {
    /// setpoint, trajectory, square (or 1, 2, 3).
    #[arg(long, value_enum)]
    pub(crate) scenario: Scenario,
    /// Folder of published curves named `<scenario>_<signal>uav.csv`
    /// [default: ../shared/reference/scenario1 beside the working directory, else beside
    /// the checkout hsmc was built in].
    #[arg(long)]
    pub(crate) reference_dir: Option<PathBuf>,
    /// Write each run's CSV and the deviations as JSON here.
    #[arg(long)]
    pub(crate) out_dir: Option<PathBuf>,
    /// TOML file overriding settings of the paper preset.
    #[arg(long)]
    pub(crate) config: Option<PathBuf>,
}

#[derive(Args)]
pub(crate) struct PlotArgs {
    /// setpoint, trajectory, square (or 1, 2, 3), or custom ([custom_reference] of --config)
    #[arg(long, value_parser = parse_scenario)]
    pub(crate) scenario: ScenarioChoice,
    #[arg(long, value_enum, default_value_t = Preset::Default)]
    pub(crate) preset: Preset,
    #[arg(long)]
    pub(crate) config: Option<PathBuf>,
    #[arg(long, default_value_t = 1)]
    pub(crate) seed: u64,
    /// Folder for the figures (created if missing).
    #[arg(long, default_value = "figures")]
    pub(crate) out_dir: PathBuf,
    /// png or svg.
    #[arg(long, default_value = "png", value_parser = parse_format)]
    pub(crate) format: Format,
    /// Overlay the published curves of this folder, dashed (default as for `reproduce`).
    #[arg(long)]
    pub(crate) reference_dir: Option<PathBuf>,
}

#[derive(Args)]
pub(crate) struct ReportArgs {
    /// Folder for report.html (one self-contained page) and ablation.md (created if missing).
    #[arg(long, default_value = "report")]
    pub(crate) out_dir: PathBuf,
    /// Published curves (default as for `reproduce`).
    #[arg(long)]
    pub(crate) reference_dir: Option<PathBuf>,
    #[arg(long, default_value_t = 1)]
    pub(crate) seed: u64,
    /// Make the page from this output folder of compare, run, montecarlo, faults or leaderboard instead of flying the scenarios (repeat for several)
    #[arg(long, value_name = "DIR")]
    pub(crate) from: Vec<PathBuf>,
    /// Add the tabs of this output folder (a leaderboard, a fault suite, Monte Carlo batches) to the full report (repeat for several)
    #[arg(long, value_name = "DIR", conflicts_with = "from")]
    pub(crate) include: Vec<PathBuf>,
}

pub(crate) fn parse_format(s: &str) -> Result<Format, String> {
    match s {
        "png" => Ok(Format::Png),
        "svg" => Ok(Format::Svg),
        _ => Err("expected png or svg".into()),
    }
}

#[derive(Args)]
pub(crate) struct Common {
    /// setpoint, trajectory, square (or 1, 2, 3), or custom ([custom_reference] of --config).
    #[arg(long, value_parser = parse_scenario)]
    pub(crate) scenario: ScenarioChoice,
    /// Seed of all randomness (measurement noise, disturbances).
    #[arg(long, default_value_t = 1)]
    pub(crate) seed: u64,
    /// TOML file overriding any setting of the preset (see `hsmc config --print`).
    #[arg(long)]
    pub(crate) config: Option<PathBuf>,
    /// default (the corrected model) or paper (how the published figures were made).
    #[arg(long, value_enum, default_value_t = Preset::Default)]
    pub(crate) preset: Preset,
    /// The plant to fly: paper (the paper's 12-state model, the default of
    /// [plant] model) or rigid-body (a quaternion rigid body with rotor
    /// speeds, motor lag and the airframe's rotor aerodynamics).
    #[arg(long, value_enum)]
    pub(crate) plant: Option<PlantModel>,
    /// The airframe: paper (the default of [vehicle] airframe), crazyflie
    /// or hummingbird (RotorPy's); its nominal [vehicle] and [rotors]
    /// values replace the configuration's.
    #[arg(long, value_parser = parse_airframe)]
    pub(crate) airframe: Option<AirframeName>,
    /// The gains: airframe (a real airframe's tuned ones,
    /// configs/<airframe>/tuned-<controller>.toml; the paper vehicle's are
    /// the paper's) or paper (the published ones, RotorPy's for SE3).
    #[arg(long, value_enum)]
    pub(crate) gains: Option<hsmc_sim::config::GainsSource>,
    /// The sensors: paper (the whole state measured, C = I; the default of
    /// [sensors] suite), mocap (IMU and motion capture) or gps (IMU, GPS,
    /// barometer, magnetometer); mocap and gps fly the IMU EKF and need
    /// --plant rigid-body.
    #[arg(long, value_enum)]
    pub(crate) sensors: Option<hsmc_sim::config::SensorSuite>,
    /// The estimator: paper (the 12-state EKF) or imu (the error-state EKF
    /// predicted with the IMU); [estimator] kind.
    #[arg(long, value_enum)]
    pub(crate) estimator: Option<hsmc_sim::config::EstimatorKind>,
    /// Rows of the fault suite to fly (comma-separated: wind, gust, ...,
    /// mismatch; `hsmc faults` runs them all): their faults, sensor, gate,
    /// torque and [plant] settings over the configuration.
    #[arg(long, value_delimiter = ',')]
    pub(crate) fault: Vec<String>,
    /// Simulated time (s) instead of the scenario's
    /// (simulation.durations.<scenario>, or custom_reference.duration).
    #[arg(long, allow_hyphen_values = true)]
    pub(crate) duration: Option<f64>,
}

#[derive(Args)]
pub(crate) struct RunArgs {
    #[command(flatten)]
    pub(crate) common: Common,
    #[arg(long, value_parser = parse_controller, help = controller_help())]
    pub(crate) controller: ControllerKind,
    /// Write the per-step log as CSV.
    #[arg(long)]
    pub(crate) out: Option<PathBuf>,
    /// Write the metrics as JSON.
    #[arg(long)]
    pub(crate) metrics: Option<PathBuf>,
    /// Perturb the plant as `hsmc montecarlo --perturb` does for this seed.
    #[arg(long, value_parser = parse_perturb)]
    pub(crate) perturb: Option<Perturbation>,
    /// Replay this measurement noise (CSV `t,n`, one sample per step added
    /// to every measured component, 0 past its end) instead of the seeded
    /// draws; `hsmc reproduce --out-dir` writes the published runs' noise.
    #[arg(long, conflicts_with = "perturb")]
    pub(crate) noise_file: Option<PathBuf>,
}

#[derive(Args)]
pub(crate) struct CompareArgs {
    #[command(flatten)]
    pub(crate) common: Common,
    /// Directory for each run's CSV and JSON (created if missing).
    #[arg(long)]
    pub(crate) out_dir: Option<PathBuf>,
}

#[derive(Args)]
pub(crate) struct ConfigArgs {
    /// Print the full configuration (the preset merged with --config) as TOML.
    #[arg(long)]
    pub(crate) print: bool,
    #[arg(long)]
    pub(crate) config: Option<PathBuf>,
    #[arg(long, value_enum, default_value_t = Preset::Default)]
    pub(crate) preset: Preset,
    /// With the settings of these fault-suite rows (as `hsmc run --fault`):
    /// the printed file flies the row with `hsmc run --config`.
    #[arg(long, value_delimiter = ',')]
    pub(crate) fault: Vec<String>,
}

pub(crate) fn parse_scenario(s: &str) -> Result<ScenarioChoice, String> {
    ScenarioChoice::from_name(s)
        .ok_or_else(|| "expected setpoint, trajectory, square, 1, 2, 3 or custom".to_string())
}

pub(crate) fn parse_airframe(s: &str) -> Result<AirframeName, String> {
    AirframeName::from_name(s).ok_or_else(|| {
        let names: Vec<_> = AirframeName::ALL.iter().map(|a| a.name()).collect();
        format!("expected one of {}", names.join(", "))
    })
}

pub(crate) fn parse_controller(s: &str) -> Result<ControllerKind, String> {
    ControllerKind::from_name(s)
        .ok_or_else(|| format!("expected one of {}", ControllerKind::NAMES.join(", ")))
}

/// `--controller`'s help: the controller table's names.
pub(crate) fn controller_help() -> String {
    format!("One of {}.", ControllerKind::NAMES.join(", "))
}
