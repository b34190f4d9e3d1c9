//! `hsmc report --from DIR`: the page over the outputs a batch command left
//! in a folder: `compare` (or `run`) logs, `montecarlo` CSVs, `faults`
//! tables and a `leaderboard`.

use super::flights::{view, RunTable};
use super::tables::{input_error, read_fault_suite, read_montecarlo, Floor, MONTECARLO_HEAD};
use super::{esc, Controller, Tab};
use crate::ReportError;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The extension of the convergence file `hsmc tune --out F.toml` writes
/// beside it (`F.convergence.csv`).
pub const CONVERGENCE_EXT: &str = "convergence.csv";

/// The floor file `hsmc leaderboard` writes beside leaderboard.json.
pub const FLOOR_FILE: &str = "leaderboard_floor.json";

fn read_json(path: &Path) -> Result<serde_json::Value, ReportError> {
    let bytes = hsmc_sim::files::read_capped(path).map_err(|e| input_error(path, e))?;
    serde_json::from_slice(&bytes).map_err(|e| input_error(path, e))
}

fn first_line(path: &Path) -> String {
    use std::io::BufRead as _;
    std::fs::File::open(path)
        .ok()
        .and_then(|f| std::io::BufReader::new(f).lines().next()?.ok())
        .unwrap_or_default()
}

/// A run's JSON summary (`{scenario}_{controller}.json` of `hsmc compare`).
struct RunSummary {
    scenario: String,
    controller: String,
    json: serde_json::Value,
}

fn run_summary(path: &Path) -> Option<RunSummary> {
    let v = read_json(path).ok()?;
    let s = v.get("scenario")?.as_str()?.to_string();
    let c = v.get("controller")?.as_str()?.to_string();
    v.get("metrics")?;
    Some(RunSummary {
        scenario: s,
        controller: c,
        json: v,
    })
}

/// The metric table of a view read back from the runs' JSON summaries.
fn summary_table<'a>(runs: impl Iterator<Item = &'a RunSummary>) -> String {
    let mut s = String::from("<table class=\"metrics\"><tr><th>controller</th><th>RMSE x (m)</th><th>RMSE y (m)</th><th>RMSE z (m)</th><th>RMSE ψ (rad)</th><th>final error x, y, z (m)</th><th>∫Fz² dt (N²·s)</th><th>status</th></tr>\n");
    for r in runs {
        let m = &r.json["metrics"];
        let num = |v: &serde_json::Value, d: usize| {
            v.as_f64().map_or("–".to_string(), |x| format!("{x:.d$}"))
        };
        let status = r.json["diverged"].as_str().map_or("ok".to_string(), esc);
        let _ = writeln!(
            s,
            "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}, {}, {}</td><td>{}</td><td>{status}</td></tr>",
            esc(&Controller::named(&r.controller).label),
            num(&m["x"]["rmse"], 4),
            num(&m["y"]["rmse"], 4),
            num(&m["z"]["rmse"], 4),
            num(&m["psi"]["rmse"], 4),
            num(&m["x"]["final_error"], 3),
            num(&m["y"]["final_error"], 3),
            num(&m["z"]["final_error"], 3),
            num(&m["control_effort"]["fz"], 0),
        );
    }
    s.push_str("</table>\n");
    s
}

/// Appends `tab` to `tabs`, or its content to the tab of the same kind.
pub fn merge_tab(tabs: &mut Vec<Tab>, tab: Tab) {
    let Some(old) = tabs.iter_mut().find(|t| t.id() == tab.id()) else {
        tabs.push(tab);
        return;
    };
    match (old, tab) {
        (Tab::Flights { views, .. }, Tab::Flights { views: v, .. }) => {
            // Two folders may fly the same scenario: each view keeps an id
            // of its own (the page shows a view by its id).
            for mut view in v {
                let base = view.id.clone();
                let mut n = 1;
                while views.iter().any(|w| w.id == view.id) {
                    n += 1;
                    view.id = format!("{base}-{n}");
                }
                views.push(view);
            }
        }
        (Tab::Faults { suites, .. }, Tab::Faults { suites: s, .. }) => suites.extend(s),
        (Tab::Histograms { groups, .. }, Tab::Histograms { groups: g, .. }) => groups.extend(g),
        (Tab::Tuning { runs, .. }, Tab::Tuning { runs: r, .. }) => runs.extend(r),
        (Tab::Html { html, .. }, Tab::Html { html: h, .. }) => html.push_str(&h),
        (old, tab) => *old = tab,
    }
}

/// Every tab the outputs in `dir` make, and the controllers they show.
/// Published curves in `published` are overlaid on the runs of their
/// scenario.
pub fn tabs_from_dir(
    dir: &Path,
    published: Option<&Path>,
) -> Result<(Vec<Tab>, Vec<String>), ReportError> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(|e| input_error(dir, format!("cannot read --from: {e}")))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.is_file())
        .collect();
    files.sort();
    let mut tabs = Vec::new();
    let mut controllers = Vec::new();
    let by_ext = |ext: &'static str| {
        files
            .iter()
            .filter(move |p| p.extension().is_some_and(|e| e == ext))
            .cloned()
    };
    // compare / run: a JSON summary beside its CSV log.
    let mut scenarios: BTreeMap<String, Vec<(RunSummary, PathBuf)>> = BTreeMap::new();
    for j in by_ext("json") {
        let csv = j.with_extension("csv");
        if let (Some(s), true) = (run_summary(&j), csv.is_file()) {
            scenarios
                .entry(s.scenario.clone())
                .or_default()
                .push((s, csv));
        }
    }
    let base = dir.display().to_string();
    for (scenario, runs) in &scenarios {
        let mut tables = Vec::new();
        for (s, csv) in runs {
            tables.push(RunTable::from_csv(Controller::named(&s.controller), csv)?);
            controllers.push(s.controller.clone());
        }
        let curves = published
            .filter(|p| crate::published::has_curves(p, scenario))
            .map(|p| (p, scenario.as_str()));
        let v = view(
            scenario,
            &format!("{scenario} ({base})"),
            summary_table(runs.iter().map(|(s, _)| s)),
            &tables,
            curves,
        )?;
        merge_tab(
            &mut tabs,
            Tab::Flights {
                id: "flights".into(),
                title: "Flights".into(),
                views: vec![v],
            },
        );
    }
    let lb = dir.join("leaderboard.json");
    if lb.is_file() {
        let text =
            String::from_utf8(hsmc_sim::files::read_capped(&lb).map_err(|e| input_error(&lb, e))?)
                .map_err(|e| input_error(&lb, e))?;
        let cells = serde_json::value::RawValue::from_string(text.clone())
            .map_err(|e| input_error(&lb, e))?;
        let parsed: serde_json::Value =
            serde_json::from_str(&text).map_err(|e| input_error(&lb, e))?;
        let rows = parsed
            .as_array()
            .ok_or_else(|| input_error(&lb, "not a list of leaderboard cells"))?;
        for c in rows {
            if let Some(n) = c.get("controller").and_then(|n| n.as_str()) {
                controllers.push(n.to_string());
            }
        }
        let fp = dir.join(FLOOR_FILE);
        let floor: Option<Floor> = if fp.is_file() {
            Some(serde_json::from_value(read_json(&fp)?).map_err(|e| input_error(&fp, e))?)
        } else {
            None
        };
        merge_tab(
            &mut tabs,
            Tab::Leaderboard {
                id: "leaderboard".into(),
                title: "Leaderboard".into(),
                cells,
                columns: &hsmc_studies::leaderboard::CELL_COLUMNS,
                floor,
            },
        );
    }
    let mut batches = Vec::new();
    for f in by_ext("csv") {
        let name = f
            .file_name()
            .map_or(String::new(), |n| n.to_string_lossy().into_owned());
        if let Some(stem) = name.strip_suffix(&format!(".{CONVERGENCE_EXT}")) {
            let toml = dir.join(format!("{stem}.toml"));
            let run = super::tables::read_tuning(&f, toml.is_file().then_some(toml.as_path()))?;
            merge_tab(
                &mut tabs,
                Tab::Tuning {
                    id: "tuning".into(),
                    title: "Tuning".into(),
                    runs: vec![run],
                },
            );
        } else if name.starts_with("faults_") {
            let suite = read_fault_suite(&f)?;
            controllers.extend(suite.cells.iter().map(|c| c.controller.clone()));
            merge_tab(
                &mut tabs,
                Tab::Faults {
                    id: "faults".into(),
                    title: "Fault suite".into(),
                    suites: vec![suite],
                },
            );
        } else if first_line(&f).starts_with(MONTECARLO_HEAD) {
            batches.push(f);
        }
    }
    if !batches.is_empty() {
        let groups = read_montecarlo(&batches)?;
        for g in &groups {
            controllers.extend(g.runs.keys().cloned());
        }
        merge_tab(
            &mut tabs,
            Tab::Histograms {
                id: "montecarlo".into(),
                title: "Monte Carlo".into(),
                groups,
            },
        );
    }
    if tabs.is_empty() {
        return Err(input_error(
            dir,
            "--from holds no output of compare, montecarlo, faults, leaderboard or tune",
        ));
    }
    Ok((tabs, controllers))
}

/// Merges the tabs of every folder of `dirs` into `tabs`; the controllers
/// they show go to `controllers`.
pub fn add_dirs(
    tabs: &mut Vec<Tab>,
    controllers: &mut Vec<String>,
    dirs: &[PathBuf],
    published: Option<&Path>,
) -> Result<(), ReportError> {
    for dir in dirs {
        let (ts, cs) = tabs_from_dir(dir, published)?;
        controllers.extend(cs);
        for t in ts {
            merge_tab(tabs, t);
        }
    }
    Ok(())
}
