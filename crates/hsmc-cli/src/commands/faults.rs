//! `hsmc faults`: the standard fault suite.

use super::*;
use crate::args::*;
use hsmc_report::heatmap::write_fault_heatmap;
use hsmc_sim::fault_suite::suite_for;
use hsmc_studies::shard::{self, in_shard};
use hsmc_studies::suite::{suite_cells, SuiteCell};
use hsmc_studies::suite_batch::{csv_text, faults_context, FaultsContext};

pub(crate) fn cmd_faults(a: &FaultsArgs) -> Result<u8> {
    check_runs_jobs(a.runs, hsmc_studies::suite::MAX_RUNS, a.jobs)?;
    last_seed(a.seed, a.runs)?;
    let cfg = load_plant(
        a.preset,
        a.airframe,
        a.gains,
        a.plant,
        a.sensors,
        a.config.as_deref(),
    )?;
    let controllers: Vec<ControllerKind> = match a.controller {
        Some(k) => vec![k],
        None => ControllerKind::defaults(!cfg.vehicle.airframe.is_paper()).collect(),
    };
    let suite = suite_for(&cfg);
    let names: Vec<&str> = suite.iter().map(|e| e.name).collect();
    let ctx = faults_context(
        &cfg,
        a.scenario,
        &a.preset.to_string(),
        &controllers,
        &names,
        (a.runs, a.seed),
    );
    let mut set = output_set(a.config.as_deref(), &cfg, &[]);
    let part = a.shard.unwrap_or((1, 1));
    let total = suite.len() * controllers.len();
    if a.shard.is_some() {
        shard::check_part(part, total).map_err(|e| usage(format!("--{e}")))?;
    }
    let shard_file = match (a.shard, &a.out_dir) {
        (Some(p), Some(d)) => Some(d.join(shard::file_name(&ctx.stem(), p))),
        _ => None,
    };
    let files = a.out_dir.as_ref().map(|d| output_files(d, &ctx));
    if let Some(d) = &a.out_dir {
        own_out_dir(&mut set, d)?;
        match &shard_file {
            Some(f) => declare(&mut set, &[("--out-dir", f)])?,
            None => {
                for f in files.iter().flatten() {
                    declare(&mut set, &[("--out-dir", f)])?;
                }
            }
        }
    }
    let reference = ReferenceSource::Scenario(a.scenario);
    let (bar, pool) = progress_and_pool((total.div_ceil(part.1) * a.runs) as u64, a.jobs)?;
    let cells = pool
        .install(|| {
            suite_cells(
                &cfg,
                &reference,
                &controllers,
                &suite,
                (a.runs, a.seed),
                &|j| in_shard(j, part),
                &|| bar.inc(1),
            )
        })
        .map_err(usage)?;
    bar.finish_and_clear();
    if let Some(path) = shard_file {
        let s = ctx.shard(part, total, &cells)?;
        stage_json_pretty(&mut set, &path, &s)?;
        set.commit().map_err(set_error)?;
        // Said once the file is in place, never for a failed write.
        out!(
            "fault-suite shard {}/{}: {} of {} cells, {}",
            part.0,
            part.1,
            s.rows.len(),
            total,
            path.display()
        );
        return Ok(0);
    }
    let cells: Vec<SuiteCell> = cells.into_iter().map(|(_, c)| c).collect();
    write_faults(set, a.out_dir.as_deref(), &cells, &ctx)
}

/// faults_{scenario}.csv, .json and .png in `d`.
fn output_files(d: &Path, ctx: &FaultsContext) -> [PathBuf; 3] {
    ["csv", "json", "png"].map(|e| d.join(format!("{}.{e}", ctx.stem())))
}

/// [`write_faults`] into `d`, its files declared first (the merge).
pub(crate) fn write_faults_declared(
    mut set: OutputSet,
    d: &Path,
    cells: &[SuiteCell],
    ctx: &FaultsContext,
) -> Result<u8> {
    for f in output_files(d, ctx) {
        declare(&mut set, &[("--out-dir", &f)])?;
    }
    write_faults(set, Some(d), cells, ctx)
}

/// Prints the table of `cells` and writes the files into `dir`: what one
/// run and the merge of its shards both do.
pub(crate) fn write_faults(
    mut set: OutputSet,
    dir: Option<&Path>,
    cells: &[SuiteCell],
    ctx: &FaultsContext,
) -> Result<u8> {
    out!("{}", ctx.printout(cells));
    let Some(d) = dir else {
        return Ok(0);
    };
    let [csv_path, json_path, png] = output_files(d, ctx);
    set.write(&csv_path, |w| w.write_all(csv_text(cells).as_bytes()))
        .map_err(set_error)?;
    stage_json_pretty(&mut set, &json_path, &cells)?;
    set.write_path(&png, |p| write_fault_heatmap(p, &ctx.title, cells))
        .map_err(set_error)?;
    set.commit().map_err(set_error)?;
    Ok(0)
}
