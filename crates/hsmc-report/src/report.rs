//! `hsmc report`: every scenario with both presets, the metric tables, the
//! figures, the deviations from the published curves, and one section per
//! correction showing what switching it back to the published model changes.
//! Writes one self-contained `report.html` (module page) and `ablation.md`.

use crate::noise_recovery;
use crate::page::flights::RunTable;
use crate::page::{esc, Controller, Page, Tab};
use crate::reproduce::{self, Deviation};
use crate::ReportError;
use hsmc_core::controllers::ControllerKind;
use hsmc_core::reference::Scenario;
use hsmc_sim::config::Preset;
use hsmc_sim::metrics::Metrics;
use hsmc_sim::runner::{run, RunResult};
use hsmc_sim::user_reference::ReferenceSource;
use hsmc_sim::Config;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

const HSMC: [ControllerKind; 3] = [
    ControllerKind::Ahsmc,
    ControllerKind::Ihsmc,
    ControllerKind::Chsmc,
];

fn metrics_table(runs: &[(ControllerKind, RunResult)]) -> String {
    let mut s = String::from("<table class=\"metrics\"><tr><th>controller</th><th>RMSE x (m)</th><th>RMSE y (m)</th><th>RMSE z (m)</th><th>RMSE ψ (rad)</th><th>final error x, y, z (m)</th><th>overshoot x, y, z (%)</th><th>settling x, y, z (s)</th><th>∫Fz² dt (N²·s)</th><th>status</th></tr>\n");
    for (k, r) in runs {
        let status = r
            .divergence
            .as_ref()
            .map_or("ok".to_string(), |d| d.to_string());
        match &r.metrics {
            None => {
                let _ = writeln!(
                    s,
                    "<tr><td>{}</td><td colspan=8>no data</td><td>{status}</td></tr>",
                    k.label()
                );
            }
            Some(m) => {
                let f3 = |f: &dyn Fn(&Metrics, usize) -> Option<f64>| {
                    (0..3)
                        .map(|a| f(m, a).map_or("–".to_string(), |v| format!("{v:.3}")))
                        .collect::<Vec<_>>()
                        .join(", ")
                };
                let _ = writeln!(
                    s,
                    "<tr><td>{}</td><td>{:.4}</td><td>{:.4}</td><td>{:.4}</td><td>{:.4}</td><td>{}</td><td>{}</td><td>{}</td><td>{:.0}</td><td>{status}</td></tr>",
                    k.label(),
                    m.x.rmse,
                    m.y.rmse,
                    m.z.rmse,
                    m.psi.rmse,
                    f3(&|m, a| Some(m.axis(a).final_error)),
                    f3(&|m, a| m.axis(a).overshoot),
                    f3(&|m, a| m.axis(a).settling_time),
                    m.control_effort.fz
                );
            }
        }
    }
    s.push_str("</table>\n");
    s
}

fn deviation_table(devs: &[Deviation]) -> String {
    let mut s = String::from("<table class=\"num\"><tr><th>controller</th><th>signal</th><th>unit</th><th>RMS deviation</th><th>max deviation</th><th>noise spread (RMS between seeds)</th><th>tolerance</th><th></th></tr>\n");
    for d in devs {
        let _ = writeln!(
            s,
            "<tr><td>{}</td><td>{}</td><td>{}</td><td>{:.4}</td><td>{:.4}</td><td>{:.4}</td><td>{:.4}</td><td>{}</td></tr>",
            Controller::named(&d.controller).label,
            d.signal,
            unit_of(&d.signal),
            d.rms,
            d.max,
            d.noise_spread,
            d.tolerance,
            if d.pass { d.status() } else { format!("<b>{}</b>", d.status()) }
        );
    }
    s.push_str("</table>\n");
    s
}

/// The paper preset with the published runs' own noise (recovered from their
/// curves) against the published curves; `None` without those curves.
fn replayed_section(cfg: &Config, dir: &Path, s: Scenario) -> Result<Option<String>, ReportError> {
    let src = ReferenceSource::Scenario(s);
    let Some((noise, runs)) =
        noise_recovery::replayed_runs(dir, &src, cfg).map_err(ReportError::from)?
    else {
        return Ok(None);
    };
    let devs = reproduce::compare(dir, s.name(), &runs).map_err(ReportError::from)?;
    let mut t = format!(
        "<h3>paper preset with the published noise vs published curves</h3><p>The published runs' measurement noise, recovered from the HSMC models' position estimates (docs/deviations.md §3; their re-simulated estimation errors match the published ones to {:.1e} m RMS), replayed in all five runs: what is left is the model and the recovered noise's own ~1e-5 m error, not the noise realisation. The PID and SO-SMC curves were not used to recover it.</p>\n<table class=\"num\"><tr><th>controller</th><th>signal</th><th>unit</th><th>RMS deviation</th><th>max deviation</th></tr>\n",
        noise.residual
    );
    for d in &devs {
        let _ = writeln!(
            t,
            "<tr><td>{}</td><td>{}</td><td>{}</td><td>{:.2e}</td><td>{:.2e}</td></tr>",
            Controller::named(&d.controller).label,
            d.signal,
            unit_of(&d.signal),
            d.rms,
            d.max
        );
    }
    t.push_str("</table>\n");
    Ok(Some(t))
}

/// The runs of `kinds` on `s`, one per seed.
fn run_set(
    cfg: &Config,
    s: Scenario,
    seeds: &[u64],
    kinds: &[ControllerKind],
) -> Result<Vec<(ControllerKind, Vec<RunResult>)>, ReportError> {
    let src = ReferenceSource::Scenario(s);
    kinds
        .iter()
        .map(|&k| {
            let rs = seeds
                .iter()
                .map(|&sd| run(cfg, &src, k, sd).map_err(ReportError::from))
                .collect::<Result<Vec<_>, _>>()?;
            Ok((k, rs))
        })
        .collect()
}

/// The HSMCs' mean metrics on one scenario.
struct Summary {
    rmse: [f64; 4],
    /// Estimation RMSE of zd (the state the as-published prediction gets most wrong).
    est_zd: f64,
    effort: f64,
    /// First divergence message, if any run diverged.
    diverged: Option<String>,
}

fn hsmc_summary(cfg: &Config, s: Scenario, seed: u64) -> Result<Summary, ReportError> {
    let src = ReferenceSource::Scenario(s);
    let n = HSMC.len() as f64;
    let mut out = Summary {
        rmse: [0.0; 4],
        est_zd: 0.0,
        effort: 0.0,
        diverged: None,
    };
    for k in HSMC {
        let r = run(cfg, &src, k, seed).map_err(ReportError::from)?;
        if out.diverged.is_none() {
            out.diverged = r.divergence.as_ref().map(|d| format!("{} {d}", k.label()));
        }
        let Some(m) = r.metrics else { continue };
        for (a, v) in out.rmse.iter_mut().enumerate() {
            *v += m.axis(a).rmse / n;
        }
        out.est_zd += m.estimation_rmse["zd"] / n;
        out.effort += m.control_effort.fz / n;
    }
    Ok(out)
}

/// Markdown: for every correction and scenario, the HSMCs' mean metrics with
/// the default model and with that one setting switched back.
pub fn ablation_markdown(seed: u64) -> Result<String, ReportError> {
    let base = Config::default();
    let mut md = String::new();
    let _ = writeln!(md, "Mean over AHSMC, IHSMC and CHSMC, seed {seed}; `default → reverted` (generated by `hsmc report`).\n");
    for c in hsmc_sim::config::corrections()
        .iter()
        .filter(|c| c.ablation)
    {
        let reverted = base
            .overlay_toml(&c.revert, &c.id)
            .map_err(ReportError::from)?;
        let _ = writeln!(
            md,
            "### #{}: {}\n\nReverted with `{}`.\n",
            c.id,
            c.title,
            c.revert.trim().replace('\n', "; ")
        );
        md.push_str("| scenario | RMSE x (m) | RMSE y (m) | RMSE z (m) | RMSE ψ (rad) | estimation RMSE of zd (m/s) | ∫Fz² dt | reverted run |\n|---|---|---|---|---|---|---|---|\n");
        for s in Scenario::ALL {
            let a = hsmc_summary(&base, s, seed)?;
            let b = hsmc_summary(&reverted, s, seed)?;
            let cell = |x: f64, y: f64| format!("{x:.4} → {y:.4}");
            let _ = writeln!(
                md,
                "| {} | {} | {} | {} | {} | {:.2e} → {:.2e} | {:.0} → {:.0} | {} |",
                s.name(),
                cell(a.rmse[0], b.rmse[0]),
                cell(a.rmse[1], b.rmse[1]),
                cell(a.rmse[2], b.rmse[2]),
                cell(a.rmse[3], b.rmse[3]),
                a.est_zd,
                b.est_zd,
                a.effort,
                b.effort,
                b.diverged.as_deref().unwrap_or("ok")
            );
        }
        md.push('\n');
    }
    Ok(md)
}

fn md_to_html_tables(md: &str) -> String {
    // Only what ablation_markdown emits: headings, paragraphs, pipe tables.
    let mut html = String::new();
    let mut in_table = false;
    for line in md.lines() {
        if line.starts_with('|') {
            if line.starts_with("|---") {
                continue;
            }
            if !in_table {
                html.push_str("<table class=\"num\">\n");
                in_table = true;
            }
            let cells: Vec<&str> = line.trim_matches('|').split('|').map(str::trim).collect();
            let _ = writeln!(
                html,
                "<tr>{}</tr>",
                cells
                    .iter()
                    .map(|c| format!("<td>{}</td>", esc(c)))
                    .collect::<String>()
            );
            continue;
        }
        if in_table {
            html.push_str("</table>\n");
            in_table = false;
        }
        if let Some(h) = line.strip_prefix("### ") {
            let _ = writeln!(html, "<h3>{}</h3>", esc(h));
        } else if !line.trim().is_empty() {
            let _ = writeln!(html, "<p>{}</p>", esc(line).replace('`', ""));
        }
    }
    if in_table {
        html.push_str("</table>\n");
    }
    html
}

/// Where the report's HTML cites a deviation's unit: the signal's axis unit.
fn unit_of(signal: &str) -> &'static str {
    crate::signals::by_key(signal)
        .or_else(|| crate::signals::by_key(&format!("{signal}uav")))
        .and_then(|s| s.axis.split_once('(').map(|(_, u)| u.trim_end_matches(')')))
        .unwrap_or("")
}

/// The paper's controllers and their runs as the page's run tables.
fn run_tables(runs: &[(ControllerKind, Vec<RunResult>)]) -> Vec<RunTable> {
    runs.iter()
        .map(|(k, r)| RunTable::from_rows(Controller::of(*k), &r[0].rows))
        .collect()
}

/// The interactive report over every scenario with both presets, plus the
/// tabs the output folders in `include` make (leaderboard, faults, Monte
/// Carlo, more flights): the page and the ablation's Markdown.
pub fn build_report(
    published: Option<&Path>,
    seed: u64,
    include: &[PathBuf],
) -> Result<(Page, String), ReportError> {
    let mut views = Vec::new();
    let mut deviations = String::new();
    for s in Scenario::ALL {
        for p in Preset::ALL {
            let (preset, cfg) = (p.name(), p.config());
            let seeds: Vec<u64> = if preset == "paper" {
                reproduce::SPREAD_SEEDS
                    .iter()
                    .map(|x| x + seed - 1)
                    .collect()
            } else {
                vec![seed]
            };
            let runs = run_set(&cfg, s, &seeds, &p.controllers(cfg.vehicle.airframe))?;
            let first: Vec<(ControllerKind, RunResult)> =
                runs.iter().map(|(k, r)| (*k, clone_run(&r[0]))).collect();
            let mut html = format!(
                "<p>Preset {preset}, seed {}; {}.</p>\n{}",
                seeds[0],
                crate::page::esc(&cfg.world().to_string()),
                metrics_table(&first)
            );
            let reference = ReferenceSource::Scenario(s);
            if let Some(f) = hsmc_studies::floor::configured_floor(&cfg, &reference) {
                let _ = writeln!(
                    html,
                    "<p>Physical floor of the set point (no controller can go below it; docs/tuning.md): RMSE x, y ≥ {:.4} m, z ≥ {:.4} m, position RMSE ≥ {:.4} m.</p>",
                    f.axis[0], f.axis[2], f.position
                );
            }
            let overlay = if preset == "paper" { published } else { None };
            if let Some(dir) = overlay {
                let devs = reproduce::compare(dir, s.name(), &runs).map_err(ReportError::from)?;
                if !devs.is_empty() {
                    let _ = writeln!(
                        deviations,
                        "<h2>Scenario {}: paper preset vs published curves</h2><p>RMS and max deviation from the published curve; the noise spread is the largest RMS difference between our runs with seeds {:?}: the part of a deviation the noise alone explains. Tolerance = {} × spread + floor.</p>\n{}",
                        s.name(),
                        seeds,
                        reproduce::NOISE_FACTOR,
                        deviation_table(&devs)
                    );
                }
                if let Some(t) = replayed_section(&cfg, dir, s)? {
                    deviations.push_str(&t);
                }
            }
            let curves = overlay
                .filter(|d| crate::published::has_curves(d, s.name()))
                .map(|d| (d, s.name()));
            if curves.is_some() {
                html.push_str("<p>The published curves are dashed, in a darker shade of their controller's colour.</p>\n");
            }
            let title = format!("{} · {preset}", s.name());
            views.push(crate::page::flights::view(
                &format!("{}-{preset}", s.name()),
                &title,
                html,
                &run_tables(&runs),
                curves,
            )?);
        }
    }
    let md = ablation_markdown(seed)?;
    let mut tabs = vec![Tab::Flights {
        id: "flights".into(),
        title: "Scenarios".into(),
        views,
    }];
    // The paper vehicle's controllers flew the tabs above; a leaderboard
    // directory adds the others it ranks.
    let mut controllers: Vec<String> = ControllerKind::defaults(false)
        .map(|k| k.name().into())
        .collect();
    crate::page::from_dir::add_dirs(&mut tabs, &mut controllers, include, published)?;
    if deviations.is_empty() {
        deviations =
            "<p>No published curves were given (--reference-dir): nothing to compare.</p>".into();
    }
    tabs.push(Tab::Html {
        id: "deviations".into(),
        title: "Deviations".into(),
        html: deviations,
    });
    tabs.push(Tab::Html {
        id: "ablation".into(),
        title: "Ablation".into(),
        html: format!(
            "<h2>What each correction changes</h2>\n{}",
            md_to_html_tables(&md)
        ),
    });
    let mut page = Page {
        title: "hsmc: HSMC-EKF reproduction and corrections".into(),
        intro: format!(
            "<p>Seed {seed}. <b>default</b> = the corrected model, <b>paper</b> = the published Simulink model's settings (docs/deviations.md §3).</p>"
        ),
        controllers: Vec::new(),
        tabs,
    };
    page.add_controllers(controllers);
    Ok((page, md))
}

/// Writes `report.html` and `ablation.md` into `out` through `set` (its
/// files replace the old ones when the caller commits it); returns the
/// HTML's path.
pub fn write_report(
    set: &mut hsmc_sim::output::OutputSet,
    out: &Path,
    published: Option<&Path>,
    seed: u64,
    include: &[PathBuf],
) -> Result<PathBuf, ReportError> {
    let (page, md) = build_report(published, seed, include)?;
    let ablation = out.join("ablation.md");
    set.write(&ablation, |w| w.write_all(md.as_bytes()))?;
    let path = out.join("report.html");
    let html = page.render();
    set.write(&path, |w| w.write_all(html.as_bytes()))?;
    Ok(path)
}

/// `hsmc report --from DIR...`: the page over batch outputs only.
pub fn page_from_dirs(dirs: &[PathBuf], published: Option<&Path>) -> Result<Page, ReportError> {
    let mut tabs = Vec::new();
    let mut controllers = Vec::new();
    crate::page::from_dir::add_dirs(&mut tabs, &mut controllers, dirs, published)?;
    let list = dirs
        .iter()
        .map(|d| {
            format!(
                "<code>{}</code>",
                crate::page::esc(&d.display().to_string())
            )
        })
        .collect::<Vec<_>>()
        .join(", ");
    let mut page = Page {
        title: "hsmc report".into(),
        intro: format!("<p>From {list}.</p>"),
        controllers: Vec::new(),
        tabs,
    };
    page.add_controllers(controllers);
    Ok(page)
}

fn clone_run(r: &RunResult) -> RunResult {
    RunResult {
        controller: r.controller,
        reference: r.reference.clone(),
        seed: r.seed,
        duration: r.duration,
        rows: Vec::new(),
        divergence: r.divergence.clone(),
        metrics: r.metrics.clone(),
        world: r.world.clone(),
    }
}
