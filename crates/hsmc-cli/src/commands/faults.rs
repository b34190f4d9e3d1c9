//! `hsmc faults`: the standard fault suite.

use super::*;
use crate::args::*;
use hsmc_report::heatmap::write_fault_heatmap;
use hsmc_sim::fault_suite::suite_for;
use hsmc_studies::suite::run_suite;
use hsmc_studies::suite_table::{legend, markdown_table};

pub(crate) fn cmd_faults(a: &FaultsArgs) -> Result<u8> {
    check_runs_jobs(a.runs, hsmc_studies::suite::MAX_RUNS, a.jobs)?;
    let last = last_seed(a.seed, a.runs)?;
    let cfg = load_plant(
        a.preset,
        a.airframe,
        a.plant,
        a.sensors,
        a.config.as_deref(),
    )?;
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
    let mut set = output_set(a.config.as_deref(), &cfg, &[]);
    if let (Some(d), Some(files)) = (&a.out_dir, &out_files) {
        std::fs::create_dir_all(d)
            .with_context(|| format!("cannot create --out-dir {}", d.display()))?;
        for f in files {
            declare(&mut set, &[("--out-dir", f)])?;
        }
    }
    let suite = suite_for(&cfg);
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
        "Fault suite on {} ({} s, preset {}, seeds {}..{}), % of seeds: {}\n",
        a.scenario.name(),
        cfg.simulation.durations.of(a.scenario),
        a.preset,
        a.seed,
        last,
        legend(),
    );
    out!("{}", markdown_table(&cells, &controllers));
    if let Some(f) = hsmc_studies::floor::configured_floor(&cfg, &reference) {
        out!(
            "\nPhysical floor of the set point (docs/tuning.md): position RMSE >= {:.4} m (x, y >= {:.4} m, z >= {:.4} m each alone)",
            f.position,
            f.axis[0],
            f.axis[2]
        );
    }
    if let Some([csv_path, json_path, png]) = &out_files {
        set.write(csv_path, |w| {
            let mut wr = csv::Writer::from_writer(w);
            for c in &cells {
                wr.serialize(c).map_err(std::io::Error::other)?;
            }
            wr.flush()
        })
        .map_err(set_error)?;
        stage_json_pretty(&mut set, json_path, &cells)?;
        let title = format!(
            "Fault suite, scenario {} ({} seeds)",
            a.scenario.name(),
            a.runs
        );
        set.write_path(png, |p| write_fault_heatmap(p, &title, &cells))
            .map_err(set_error)?;
        set.commit().map_err(set_error)?;
    }
    Ok(0)
}
