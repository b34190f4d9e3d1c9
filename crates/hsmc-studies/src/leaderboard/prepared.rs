//! One leaderboard batch from its options, as `hsmc leaderboard` and the
//! Python module ask for it: the configurations it flies, the cells, and
//! what its tables and document are written with (the [`Context`] a shard
//! carries, so that merged shards write what one run writes).

use super::report::{document, ConditionLabel};
use super::{conditions_for, Cell, Condition, LeaderboardRequest, CSV_HEADER};
use crate::error::StudyError;
use crate::floor::{configured_floor, papers_setpoint_floor, SetpointFloor};
use hsmc_core::controllers::ControllerKind;
use hsmc_core::params::AirframeName;
use hsmc_core::reference::Scenario;
use hsmc_sim::arguments::PlantChoice;
use hsmc_sim::config::{Config, PlantModel, SensorSuite};
use hsmc_sim::montecarlo::config_digest;
use hsmc_sim::user_reference::ReferenceSource;
use serde::{Deserialize, Serialize};

/// The leaderboard's name in shard files.
pub const STUDY: &str = "leaderboard";

/// The controllers of `list`: names, comma-separated, or `paper-vehicle`
/// (those the paper vehicle's default lists fly), each once, in the
/// table's order.
fn pick_controllers(list: &str, flag: &str) -> Result<Vec<ControllerKind>, StudyError> {
    if list.trim() == "paper-vehicle" {
        return Ok(ControllerKind::defaults(false).collect());
    }
    let mut picked = Vec::new();
    for name in list.split(',').map(str::trim) {
        let k = ControllerKind::from_name(name).ok_or_else(|| {
            StudyError::Options(format!(
                "{flag}controllers: unknown '{name}' ({}, or paper-vehicle)",
                ControllerKind::NAMES.join(", ")
            ))
        })?;
        if picked.contains(&k) {
            return Err(StudyError::Options(format!(
                "{flag}controllers: '{name}' is given twice"
            )));
        }
        picked.push(k);
    }
    Ok(ControllerKind::ALL
        .into_iter()
        .filter(|k| picked.contains(k))
        .collect())
}

/// The scenarios a leaderboard flies when none are named: the paper's
/// three on the paper's vehicle, the real-vehicle ones (the 1 m step and
/// the figure eight) on a real airframe.
pub fn default_scenarios(airframe: Option<AirframeName>) -> &'static [Scenario] {
    match airframe {
        Some(a) if !a.is_paper() => &Scenario::REAL_VEHICLE,
        _ => &Scenario::ALL,
    }
}

/// What a leaderboard is asked for. Errors name the option with `flag`
/// before it (`"--"` for the command line, `""` for Python).
pub struct Options<'a> {
    pub runs: usize,
    pub seed: u64,
    /// The scenarios ([`default_scenarios`] when a front end is given none).
    pub scenarios: &'a [Scenario],
    /// Condition names, comma-separated, or `all`; None: every condition
    /// on the paper's vehicle, the nominal one on a real airframe (the
    /// fault rows are the paper vehicle's, in its units).
    pub conditions: Option<&'a str>,
    /// Controller names, comma-separated, or `paper-vehicle` (the paper
    /// vehicle's default list); None: the paper's five on the paper's
    /// vehicle, every entry on a real airframe.
    pub controllers: Option<&'a str>,
    pub airframe: Option<AirframeName>,
    pub plant: Option<PlantModel>,
    pub sensors: Option<SensorSuite>,
    /// A tuned-gains TOML and its name (a path); None: the built-in one.
    pub tuned: Option<(&'a str, &'a str)>,
    pub flag: &'a str,
}

/// A leaderboard ready to fly.
pub struct Prepared {
    pub paper: Config,
    pub tuned: Config,
    pub published: Option<Config>,
    pub kinds: Vec<ControllerKind>,
    pub conditions: Vec<Condition>,
    pub scenarios: Vec<Scenario>,
    pub context: Context,
}

/// What the leaderboard's tables, document and figure are written with,
/// and what tells its batch from another.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Context {
    pub runs: usize,
    pub seed: u64,
    pub scenarios: Vec<String>,
    pub conditions: Vec<ConditionLabel>,
    pub controllers: Vec<String>,
    /// The tuned gains' name, as the document cites them.
    pub tuned: String,
    /// The set point's physical floor as the ranked entries fly it.
    pub floor: SetpointFloor,
    /// The vehicle flags and note of a vehicle other than the paper's on
    /// its plant (None: the paper's).
    pub vehicle: Option<(String, String)>,
    /// The figure's title.
    pub title: String,
    /// [`config_digest`] of the paper-gains, tuned-gains and published
    /// configurations: shards flown with other settings are another batch.
    pub digests: Vec<String>,
}

fn pick_conditions(list: &str, cfg: &Config, flag: &str) -> Result<Vec<Condition>, StudyError> {
    let all = conditions_for(cfg);
    if list.trim() == "all" {
        return Ok(all);
    }
    let mut out: Vec<Condition> = Vec::new();
    for name in list.split(',').map(str::trim) {
        let c = all.iter().find(|c| c.name == name).ok_or_else(|| {
            let names: Vec<&str> = all.iter().map(|c| c.name).collect();
            StudyError::Options(format!(
                "{flag}conditions: '{name}' is not a condition ({} or all)",
                names.join(", ")
            ))
        })?;
        if out.iter().any(|o| o.name == name) {
            return Err(StudyError::Options(format!(
                "{flag}conditions: '{name}' is given twice"
            )));
        }
        out.push(c.clone());
    }
    Ok(out)
}

/// The configurations, conditions and context of the leaderboard `o`.
pub fn prepare(o: &Options) -> Result<Prepared, StudyError> {
    let flag = o.flag;
    let airframe = o.airframe.unwrap_or_default();
    // A real airframe flies its own plant unless told otherwise; the
    // paper's keeps the configuration's.
    let model = o
        .plant
        .or((!airframe.is_paper()).then(|| PlantModel::for_airframe(airframe)));
    let choice = PlantChoice {
        model,
        airframe: o.airframe,
        sensors: o.sensors,
        estimator: None,
    };
    // The "paper" entries fly the published gains on every airframe.
    let published_gains = Config {
        gains: hsmc_sim::config::GainsSource::Paper,
        ..Config::default()
    };
    let paper = hsmc_sim::arguments::setup(&published_gains, choice, &[], None, None, None)
        .map_err(|e| StudyError::Options(format!("{flag}airframe/{flag}plant: {e}")))?
        .cfg;
    let list = o.conditions.unwrap_or(if airframe.is_paper() {
        "all"
    } else {
        "nominal"
    });
    let conditions = pick_conditions(list, &paper, flag)?;
    // The paper's vehicle on its own plant ranks the paper's five against
    // their published model; anything else ranks every controller alone.
    let on_paper = airframe.is_paper() && paper.plant.model.is_paper();
    let published = on_paper.then(Config::paper);
    let kinds: Vec<ControllerKind> = match o.controllers {
        Some(list) => pick_controllers(list, flag)?,
        None if airframe.is_paper() => ControllerKind::paper().collect(),
        None => ControllerKind::ALL.to_vec(),
    };
    let (tuned, tuned_name) = match o.tuned {
        Some((text, name)) => {
            let patch: toml::Table = text.parse().map_err(|e: toml::de::Error| {
                StudyError::Options(format!("{flag}tuned {name}: {}", e.message().trim()))
            })?;
            crate::tuned::gains_only(&patch, &format!("{flag}tuned {name}"))?;
            (paper.overlay_toml(text, name)?, name.to_string())
        }
        None => {
            let (text, name) = crate::tuned::tuned_toml(airframe);
            (
                paper.overlay_toml(text, name)?,
                format!("{name} (built in)"),
            )
        }
    };
    let vehicle = (!on_paper).then(|| {
        let plant = paper.plant.model.name();
        let note = if airframe.is_paper() {
            "The paper's five with the paper vehicle's tuned gains."
        } else {
            "Every controller of the table is ranked (SE3 with RotorPy's gains as its \"paper\" ones); each seed also draws its flight ([fleet]: initial pose, parameters, turbulence)."
        };
        let sensors = match paper.sensors.suite {
            SensorSuite::Paper => String::new(),
            s => format!(" --sensors {}", s.name()),
        };
        (
            format!(" --airframe {} --plant {plant}{sensors}", airframe.name()),
            note.to_string(),
        )
    });
    let floor = configured_floor(&paper, &ReferenceSource::Scenario(Scenario::Setpoint))
        .unwrap_or_else(|| papers_setpoint_floor(&paper.vehicle));
    // The world both entries fly (each with its own gains).
    let on = format!(" ({})", paper.world().vehicle());
    let what = match conditions.as_slice() {
        [only] => format!(", {}", only.name),
        _ => String::new(),
    };
    let last = o.seed.wrapping_add(o.runs as u64).wrapping_sub(1);
    let title = format!(
        "Position RMSE{what}{on}, seeds {}..{last} (95 % bootstrap intervals)",
        o.seed
    );
    let mut digests = vec![config_digest(&paper), config_digest(&tuned)];
    digests.extend(published.as_ref().map(config_digest));
    let context = Context {
        runs: o.runs,
        seed: o.seed,
        scenarios: o.scenarios.iter().map(|s| s.name().to_string()).collect(),
        conditions: conditions.iter().map(ConditionLabel::of).collect(),
        controllers: kinds.iter().map(|k| k.name().to_string()).collect(),
        tuned: tuned_name,
        floor,
        vehicle,
        title,
        digests,
    };
    Ok(Prepared {
        paper,
        tuned,
        published,
        kinds,
        conditions,
        scenarios: o.scenarios.to_vec(),
        context,
    })
}

impl Prepared {
    pub fn request(&self) -> LeaderboardRequest<'_> {
        LeaderboardRequest {
            paper: &self.paper,
            tuned: &self.tuned,
            published: self.published.as_ref(),
            scenarios: &self.scenarios,
            conditions: &self.conditions,
            kinds: &self.kinds,
            runs: self.context.runs,
            base_seed: self.context.seed,
        }
    }

    /// Shard `part` of this leaderboard, of its flown `cells` (from
    /// [`run_cells`](super::run_cells)).
    pub fn shard(
        &self,
        part: (usize, usize),
        cells: Vec<(usize, Cell)>,
    ) -> Result<crate::shard::Shard, serde_json::Error> {
        Ok(crate::shard::Shard {
            study: STUDY.into(),
            batch: serde_json::to_value(&self.context)?,
            shard: part.0,
            of: part.1,
            cells: self.cell_count(),
            rows: cells
                .into_iter()
                .map(|(index, c)| crate::shard::ShardRow {
                    index,
                    record: c.csv_record(),
                    note: c.not_applicable,
                })
                .collect(),
        })
    }

    /// Cells in the whole batch.
    pub fn cell_count(&self) -> usize {
        let sets = self
            .conditions
            .iter()
            .map(|c| 2 + usize::from(c.entry.is_none() && self.published.is_some()))
            .sum::<usize>();
        self.scenarios.len() * sets * self.kinds.len()
    }
}

impl Context {
    /// The scenarios, by name.
    pub fn scenarios(&self) -> Result<Vec<Scenario>, StudyError> {
        self.scenarios
            .iter()
            .map(|n| {
                Scenario::from_name(n)
                    .ok_or_else(|| StudyError::Row(format!("scenario '{n}' is not a scenario")))
            })
            .collect()
    }

    /// The terminal's summary of `cells` (ranked): one table per scenario.
    pub fn summary(&self, cells: &[Cell]) -> Result<String, StudyError> {
        Ok(super::report::summary(
            cells,
            &self.conditions,
            &self.scenarios()?,
            &self.title,
        ))
    }

    /// The markdown document of `cells` (ranked).
    pub fn document(&self, cells: &[Cell]) -> Result<String, StudyError> {
        let d = document(
            cells,
            &self.conditions,
            &self.scenarios()?,
            (self.runs, self.seed),
            &self.tuned,
            &self.floor,
            self.vehicle.as_ref().map(|(v, n)| (v.as_str(), n.as_str())),
        );
        // The title names the world the entries flew in.
        let heading = "# Leaderboard\n\n";
        Ok(d.replacen(heading, &format!("{heading}{}.\n\n", self.title), 1))
    }
}

/// The leaderboard CSV of `cells`, as `hsmc leaderboard` writes it.
pub fn csv_text(cells: &[Cell]) -> String {
    let mut wr = csv::WriterBuilder::new()
        .has_headers(false)
        .from_writer(Vec::new());
    let write = |wr: &mut csv::Writer<Vec<u8>>| -> csv::Result<()> {
        wr.write_record(CSV_HEADER)?;
        for c in cells {
            wr.write_record(c.csv_record())?;
        }
        wr.flush()?;
        Ok(())
    };
    write(&mut wr).expect("a CSV in memory cannot fail");
    String::from_utf8(wr.into_inner().expect("flushed")).expect("the fields are UTF-8")
}

/// `value` as pretty JSON with a final newline, as the tables are written.
pub fn json_text(value: &impl Serialize) -> String {
    let mut s = serde_json::to_string_pretty(value).expect("the tables serialise");
    s.push('\n');
    s
}
