//! `hsmc leaderboard`: paper vs tuned gains on held-out seeds.

use super::*;
use crate::args::*;
use hsmc_report::leaderboard::write_leaderboard_figure;
use hsmc_studies::floor::{configured_floor, papers_setpoint_floor};
use hsmc_studies::leaderboard::report::document;
use hsmc_studies::leaderboard::{conditions_for, run_leaderboard, Condition, LeaderboardRequest};

/// Most seeds per cell (the scores of one cell are held in memory).
const MAX_LEADERBOARD_RUNS: usize = 1_000_000;
/// The seeds `hsmc tune` trains on by default.
const TRAINING_SEEDS: std::ops::RangeInclusive<u64> = 0..=9;

fn pick_conditions(list: &str, cfg: &Config) -> Result<Vec<Condition>> {
    let all = conditions_for(cfg);
    if list.trim() == "all" {
        return Ok(all);
    }
    let mut out: Vec<Condition> = Vec::new();
    for name in list.split(',').map(str::trim) {
        let c = all.iter().find(|c| c.name == name).ok_or_else(|| {
            let names: Vec<&str> = all.iter().map(|c| c.name).collect();
            usage(format!(
                "--conditions: '{name}' is not a condition ({} or all)",
                names.join(", ")
            ))
        })?;
        if out.iter().any(|o| o.name == name) {
            return Err(usage(format!("--conditions: '{name}' is given twice")));
        }
        out.push(c.clone());
    }
    Ok(out)
}

pub(crate) fn cmd_leaderboard(a: &LeaderboardArgs) -> Result<u8> {
    check_runs_jobs(a.runs, MAX_LEADERBOARD_RUNS, a.jobs)?;
    let last = last_seed(a.seed, a.runs)?;
    if a.seed <= *TRAINING_SEEDS.end() && last >= *TRAINING_SEEDS.start() {
        eprintln!(
            "warning: seeds {}..{last} overlap the training seeds 0..9 of the tuned gains",
            a.seed
        );
    }
    let airframe = a.airframe.unwrap_or_default();
    let choice = hsmc_sim::arguments::PlantChoice {
        model: a.plant,
        airframe: a.airframe,
        sensors: a.sensors,
        estimator: None,
    };
    let paper = hsmc_sim::arguments::setup(&Config::default(), choice, &[], None, None, None)
        .map_err(|e| usage(format!("--airframe/--plant: {e}")))?
        .cfg;
    let conditions = pick_conditions(&a.conditions, &paper)?;
    // The paper's vehicle on its own plant ranks the paper's five against
    // their published model; anything else ranks every controller alone.
    let on_paper = airframe.is_paper() && paper.plant.model.is_paper();
    let published = on_paper.then(Config::paper);
    let kinds: Vec<ControllerKind> = if airframe.is_paper() {
        ControllerKind::paper().collect()
    } else {
        ControllerKind::ALL.to_vec()
    };
    let (tuned, tuned_name) = match &a.tuned {
        Some(p) => {
            let bytes = hsmc_sim::files::read_capped(p)
                .map_err(|e| usage(format!("--tuned {}: {e}", p.display())))?;
            let text = String::from_utf8(bytes)
                .map_err(|_| usage(format!("--tuned {}: not UTF-8 text", p.display())))?;
            let name = p.display().to_string();
            let patch: toml::Table = text.parse().map_err(|e: toml::de::Error| {
                usage(format!("--tuned {name}: {}", e.message().trim()))
            })?;
            hsmc_studies::tuned::gains_only(&patch, &format!("--tuned {name}")).map_err(usage)?;
            (paper.overlay_toml(&text, &name).map_err(usage)?, name)
        }
        None => {
            let (text, name) = hsmc_studies::tuned::tuned_toml(airframe);
            (
                paper.overlay_toml(text, name).map_err(usage)?,
                format!("{name} (built in)"),
            )
        }
    };
    let files = a
        .out_dir
        .as_ref()
        .map(|d| ["md", "csv", "json", "png"].map(|e| d.join(format!("leaderboard.{e}"))));
    let mut inputs = Vec::new();
    if let Some(t) = &a.tuned {
        inputs.push(("--tuned", t.as_path()));
    }
    let mut set = output_set(None, &tuned, &inputs);
    if let (Some(d), Some(f)) = (&a.out_dir, &files) {
        std::fs::create_dir_all(d)
            .with_context(|| format!("cannot create --out-dir {}", d.display()))?;
        for p in f
            .iter()
            .chain([&d.join(hsmc_report::page::from_dir::FLOOR_FILE)])
        {
            declare(&mut set, &[("--out-dir", p)])?;
        }
    }
    let total = (a.scenarios.0.len() * conditions.len() * 10 * a.runs) as u64;
    let (bar, pool) = progress_and_pool(total, a.jobs)?;
    let req = LeaderboardRequest {
        paper: &paper,
        tuned: &tuned,
        published: published.as_ref(),
        kinds: &kinds,
        scenarios: &a.scenarios.0,
        conditions: &conditions,
        runs: a.runs,
        base_seed: a.seed,
    };
    let cells = pool
        .install(|| run_leaderboard(&req, &|| bar.inc(1)))
        .map_err(usage)?;
    bar.finish_and_clear();
    let vehicle = (!on_paper).then(|| {
        let plant = if paper.plant.model.is_paper() {
            "paper"
        } else {
            "rigid-body"
        };
        format!(" --airframe {} --plant {plant}", airframe.name())
    });
    let note = if airframe.is_paper() {
        "The paper's five with the paper vehicle's tuned gains."
    } else {
        "Every controller of the table is ranked (SE3 with RotorPy's gains as its \"paper\" ones); each seed also draws its flight ([fleet]: initial pose, parameters, turbulence)."
    };
    // The set point as the ranked entries fly it (default preset).
    let floor = configured_floor(&paper, &ReferenceSource::Scenario(Scenario::Setpoint))
        .unwrap_or_else(|| papers_setpoint_floor(&paper.vehicle));
    let doc = document(
        &cells,
        &conditions,
        &a.scenarios.0,
        (a.runs, a.seed),
        &tuned_name,
        &floor,
        vehicle.as_deref().map(|v| (v, note)),
    );
    out!("{doc}");
    if let Some([md, csv_path, json_path, png]) = &files {
        set.write(md, |w| w.write_all(doc.as_bytes()))
            .map_err(set_error)?;
        set.write(csv_path, |w| {
            let mut wr = csv::WriterBuilder::new().has_headers(false).from_writer(w);
            wr.write_record(hsmc_studies::leaderboard::CSV_HEADER)
                .map_err(std::io::Error::other)?;
            for c in &cells {
                wr.write_record(c.csv_record())
                    .map_err(std::io::Error::other)?;
            }
            wr.flush()
        })
        .map_err(set_error)?;
        stage_json_pretty(&mut set, json_path, &cells)?;
        // The set point's floor, for `hsmc report --from`.
        if let Some(d) = &a.out_dir {
            let floor = hsmc_report::page::tables::Floor::from(&floor);
            stage_json_pretty(
                &mut set,
                &d.join(hsmc_report::page::from_dir::FLOOR_FILE),
                &floor,
            )?;
        }
        let on = match &vehicle {
            Some(v) => format!(" ({})", v.trim().replace("--", "").replace("  ", " ")),
            None => String::new(),
        };
        let what = match conditions.as_slice() {
            [only] => format!(", {}", only.name),
            _ => String::new(),
        };
        let title = format!(
            "Position RMSE{what}{on}, seeds {}..{last} (95 % bootstrap intervals)",
            a.seed
        );
        set.write_path(png, |p| {
            write_leaderboard_figure(p, &title, &cells, Some(floor.position))
        })
        .map_err(set_error)?;
        set.commit().map_err(set_error)?;
    }
    Ok(0)
}
