//! The flags of the studies that rank and tune (`leaderboard`, `tune`) and
//! the scenario and seed lists they take.

use super::{controller_help, parse_airframe, parse_controller, parse_study_shard};
use clap::Args;
use hsmc_core::controllers::ControllerKind;
use hsmc_core::params::AirframeName;
use hsmc_core::reference::Scenario;
use hsmc_sim::config::{PlantModel, Preset};
use std::path::PathBuf;

#[derive(Args)]
pub(crate) struct LeaderboardArgs {
    /// Seeds per cell (seeds SEED..SEED+RUNS-1).
    #[arg(long, default_value_t = 100)]
    pub(crate) runs: usize,
    /// First seed; the tuning trained on 0..9, so the default holds them out.
    #[arg(long, default_value_t = 100)]
    pub(crate) seed: u64,
    /// Comma-separated scenarios [default: setpoint,trajectory,square on the paper's vehicle, step,figure-eight,gust-hover on a real airframe].
    #[arg(long, value_parser = parse_scenarios)]
    pub(crate) scenarios: Option<ScenarioList>,
    /// Comma-separated conditions (nominal and the rows of `hsmc faults`), or all [default: all on the paper's vehicle, nominal on a real airframe, whose faults the paper vehicle's rows do not fit].
    #[arg(long)]
    pub(crate) conditions: Option<String>,
    /// TOML file of the tuned gains [default: the built-in configs/tuned.toml, or configs/<airframe>/tuned.toml].
    #[arg(long)]
    pub(crate) tuned: Option<PathBuf>,
    /// Comma-separated controllers to rank, or paper-vehicle (the paper vehicle's six) [default: the paper's five on the paper's vehicle, all ten on a real airframe].
    #[arg(long)]
    pub(crate) controllers: Option<String>,
    /// Rank on this airframe (paper, crazyflie, hummingbird), as `run --airframe`; a real airframe ranks all ten controllers with its own tuned gains.
    #[arg(long, value_parser = parse_airframe)]
    pub(crate) airframe: Option<AirframeName>,
    /// Rank on this plant (paper, rigid-body), as `run --plant` [default: paper; rigid-body on a real airframe].
    #[arg(long, value_enum)]
    pub(crate) plant: Option<PlantModel>,
    /// Rank with these sensors (paper, mocap, gps), as `run --sensors`.
    #[arg(long, value_enum)]
    pub(crate) sensors: Option<hsmc_sim::config::SensorSuite>,
    /// Write leaderboard.md, .csv, .json and the figure leaderboard.png here (created if missing).
    #[arg(long)]
    pub(crate) out_dir: Option<PathBuf>,
    /// Worker threads [default: all cores].
    #[arg(long)]
    pub(crate) jobs: Option<usize>,
    /// Fly only shard I of K of the cells (1-based, round robin), e.g. 3/8 for one task of a batch scheduler's array job; writes leaderboard.shard-I-of-K.json into --out-dir for `hsmc merge`.
    #[arg(long, value_parser = parse_study_shard, requires = "out_dir")]
    pub(crate) shard: Option<(usize, usize)>,
}

#[derive(Args)]
pub(crate) struct TuneArgs {
    #[arg(long, value_parser = parse_controller, help = controller_help())]
    pub(crate) controller: ControllerKind,
    /// Comma-separated scenarios each candidate flies.
    #[arg(long, default_value = "setpoint,trajectory,square", value_parser = parse_scenarios)]
    pub(crate) scenarios: ScenarioList,
    #[arg(long, value_enum, default_value_t = hsmc_studies::tune::Objective::Target)]
    pub(crate) objective: hsmc_studies::tune::Objective,
    /// CMA-ES candidate evaluations, each flying every scenario and seed (the start and the best point found are scored besides: --budget 10 flies 12).
    #[arg(long, default_value_t = 240)]
    pub(crate) budget: usize,
    /// Training seeds A..B (inclusive).
    #[arg(long, default_value = "0..9", value_parser = parse_seed_range)]
    pub(crate) seeds: SeedRange,
    /// Worker threads [default: all cores].
    #[arg(long)]
    pub(crate) jobs: Option<usize>,
    /// Seed of the search itself (same seed, same file).
    #[arg(long, default_value_t = 1)]
    pub(crate) seed: u64,
    #[arg(long, value_enum, default_value_t = Preset::Default)]
    pub(crate) preset: Preset,
    /// TOML file over the preset (the vehicle, the plant, starting gains).
    #[arg(long)]
    pub(crate) config: Option<PathBuf>,
    /// The airframe to tune for (paper, crazyflie, hummingbird), as `run --airframe`.
    #[arg(long, value_parser = parse_airframe)]
    pub(crate) airframe: Option<AirframeName>,
    /// The gains to start from, as `run --gains` (configs/regenerate-airframes.sh starts from the paper's).
    #[arg(long, value_enum)]
    pub(crate) gains: Option<hsmc_sim::config::GainsSource>,
    /// The plant to tune on (paper, rigid-body), as `run --plant`.
    #[arg(long, value_enum)]
    pub(crate) plant: Option<PlantModel>,
    /// Write the best gains here as a TOML file loadable with --config (and the convergence figure next to it, .png).
    #[arg(long)]
    pub(crate) out: Option<PathBuf>,
}

/// Scenarios of `--scenarios`.
#[derive(Clone, Debug)]
pub(crate) struct ScenarioList(pub(crate) Vec<Scenario>);

/// Seeds of `--seeds A..B`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct SeedRange(pub(crate) u64, pub(crate) u64);

pub(crate) fn parse_scenarios(s: &str) -> Result<ScenarioList, String> {
    let mut v = Vec::new();
    for part in s.split(',').map(str::trim) {
        let sc = Scenario::from_name(part)
            .ok_or_else(|| format!("'{part}' is not a scenario ({})", Scenario::NAMES))?;
        if v.contains(&sc) {
            return Err(format!("'{part}' is given twice"));
        }
        v.push(sc);
    }
    Ok(ScenarioList(v))
}

pub(crate) fn parse_seed_range(s: &str) -> Result<SeedRange, String> {
    let (a, b) = s.split_once("..").ok_or("expected A..B, e.g. 0..9")?;
    let (a, b): (u64, u64) = (
        a.trim().parse().map_err(|_| "A is not a number")?,
        b.trim().parse().map_err(|_| "B is not a number")?,
    );
    if b < a || b - a >= 10_000 {
        return Err(format!("{a}..{b}: need A <= B and at most 10000 seeds"));
    }
    Ok(SeedRange(a, b))
}
