//! `hsmc faults`: the standard fault suite.

use super::*;
use crate::args::*;
use hsmc_report::heatmap::write_fault_heatmap;
use hsmc_sim::faults::suite::{
    run_suite, standard_suite, SuiteCell, HELD_FACTOR, HELD_FINAL_SLACK, HELD_SLACK, LOST_FACTOR,
    LOST_FINAL, LOST_SLACK,
};

/// `H100 D0 L0 X0`: the percentages of seeds held, degraded, lost, diverged.
fn cell_text(c: &SuiteCell) -> String {
    if let Some(why) = &c.not_applicable {
        return format!("n/a ({why})");
    }
    let p = |v: f64| (100.0 * v).round() as i64;
    let mut s = format!(
        "H{} D{} L{} X{}",
        p(c.held),
        p(c.degraded),
        p(c.lost),
        p(c.diverged)
    );
    if let Some(t) = c.median_divergence_time {
        s += &format!(" (div. {t:.1} s)");
    }
    s
}

/// The markdown table of one scenario: faults × controllers.
pub(crate) fn suite_table(cells: &[SuiteCell], controllers: &[ControllerKind]) -> String {
    let mut out = String::from("| fault | severity |");
    for k in controllers {
        out += &format!(" {} |", k.label());
    }
    out += "\n|---|---|";
    out += &"---|".repeat(controllers.len());
    let mut faults: Vec<&str> = Vec::new();
    for c in cells {
        if !faults.contains(&c.fault.as_str()) {
            faults.push(&c.fault);
        }
    }
    for f in faults {
        let row: Vec<&SuiteCell> = cells.iter().filter(|c| c.fault == f).collect();
        out += &format!("\n| {f} | {} |", row[0].severity);
        for k in controllers {
            match row.iter().find(|c| c.controller == k.name()) {
                Some(c) => out += &format!(" {} |", cell_text(c)),
                None => out += " |",
            }
        }
    }
    out += "\n| fault-free position RMSE (median, m) | |";
    for k in controllers {
        let v = cells
            .iter()
            .find(|c| c.controller == k.name() && c.fault == "dropout")
            .map_or(f64::NAN, |c| c.median_rmse_fault_free);
        out += &format!(" {v:.3} |");
    }
    out
}

pub(crate) fn cmd_faults(a: &FaultsArgs) -> Result<u8> {
    check_runs_jobs(a.runs, a.jobs)?;
    let cfg = load_config(a.preset, a.config.as_deref())?;
    let controllers: Vec<ControllerKind> = match a.controller {
        Some(k) => vec![k],
        None => ControllerKind::ALL.to_vec(),
    };
    let out_files = a.out_dir.as_ref().map(|d| {
        let stem = format!("faults_{}", a.scenario.name());
        [
            d.join(format!("{stem}.csv")),
            d.join(format!("{stem}.json")),
            d.join(format!("{stem}.png")),
        ]
    });
    if let Some(d) = &a.out_dir {
        std::fs::create_dir_all(d)
            .with_context(|| format!("cannot create --out-dir {}", d.display()))?;
    }
    let suite = standard_suite();
    let reference = ReferenceSource::Scenario(a.scenario);
    let total = (suite.len() * controllers.len() * a.runs) as u64;
    let (bar, pool) = progress_and_pool(total, a.jobs)?;
    let cells = pool
        .install(|| {
            run_suite(
                &cfg,
                &reference,
                &controllers,
                &suite,
                a.runs,
                a.seed,
                &|| bar.inc(1),
            )
        })
        .map_err(usage)?;
    bar.finish_and_clear();
    out!(
        "Fault suite on {} ({} s, preset {}, seeds {}..{}), % of seeds: H held (position RMSE <= {HELD_FACTOR} x fault-free + {HELD_SLACK} m and final error <= {HELD_FACTOR} x fault-free + {HELD_FINAL_SLACK} m), D degraded (RMSE <= {LOST_FACTOR} x + {LOST_SLACK} m, final error <= {LOST_FINAL} m), L lost (worse), X diverged or lost track\n",
        a.scenario.name(),
        cfg.simulation.durations.of(a.scenario),
        a.preset,
        a.seed,
        a.seed + a.runs as u64 - 1,
    );
    out!("{}", suite_table(&cells, &controllers));
    if let Some(f) = hsmc_sim::floor::configured_floor(&cfg, &reference) {
        out!(
            "\nPhysical floor of the set point (docs/tuning.md): position RMSE >= {:.4} m (x, y >= {:.4} m, z >= {:.4} m each alone)",
            f.position,
            f.axis[0],
            f.axis[2]
        );
    }
    if let Some([csv_path, json_path, png]) = &out_files {
        write_atomic(csv_path, "--out-dir", |w| {
            let mut wr = csv::Writer::from_writer(w);
            for c in &cells {
                wr.serialize(c).map_err(std::io::Error::other)?;
            }
            wr.flush()
        })?;
        write_json_pretty(json_path, "--out-dir", &cells)?;
        let title = format!(
            "Fault suite, scenario {} ({} seeds)",
            a.scenario.name(),
            a.runs
        );
        write_fault_heatmap(png, &title, &cells).map_err(|e| anyhow::anyhow!("{e}"))?;
    }
    Ok(0)
}
