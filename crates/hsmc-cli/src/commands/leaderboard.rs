//! `hsmc leaderboard`: paper vs tuned gains on held-out seeds.

use super::*;
use crate::args::*;
use hsmc_report::leaderboard::{page_count, page_path, write_leaderboard_page};
use hsmc_studies::leaderboard::prepared::{
    csv_text, json_text, prepare, Context as Batch, Options,
};
use hsmc_studies::leaderboard::{default_scenarios, run_cells, run_leaderboard, Cell};
use hsmc_studies::shard::{self, in_shard};

/// Most seeds per cell (the scores of one cell are held in memory).
const MAX_LEADERBOARD_RUNS: usize = 1_000_000;
/// The seeds `hsmc tune` trains on by default.
const TRAINING_SEEDS: std::ops::RangeInclusive<u64> = 0..=9;
/// The stem of the output files (the study's name in shard files).
pub(crate) const STEM: &str = hsmc_studies::leaderboard::prepared::STUDY;

pub(crate) fn cmd_leaderboard(a: &LeaderboardArgs) -> Result<u8> {
    check_runs_jobs(a.runs, MAX_LEADERBOARD_RUNS, a.jobs)?;
    let last = last_seed(a.seed, a.runs)?;
    if a.seed <= *TRAINING_SEEDS.end() && last >= *TRAINING_SEEDS.start() {
        eprintln!(
            "warning: seeds {}..{last} overlap the training seeds 0..9 of the tuned gains",
            a.seed
        );
    }
    let tuned_text = match &a.tuned {
        Some(p) => {
            let bytes = hsmc_sim::files::read_capped(p)
                .map_err(|e| usage(format!("--tuned {}: {e}", p.display())))?;
            let text = String::from_utf8(bytes)
                .map_err(|_| usage(format!("--tuned {}: not UTF-8 text", p.display())))?;
            Some((text, p.display().to_string()))
        }
        None => None,
    };
    let prepared = prepare(&Options {
        runs: a.runs,
        seed: a.seed,
        scenarios: a
            .scenarios
            .as_ref()
            .map_or(default_scenarios(a.airframe), |l| &l.0[..]),
        conditions: a.conditions.as_deref(),
        controllers: a.controllers.as_deref(),
        airframe: a.airframe,
        plant: a.plant,
        sensors: a.sensors,
        tuned: tuned_text.as_ref().map(|(t, n)| (t.as_str(), n.as_str())),
        flag: "--",
    })
    .map_err(usage)?;
    let mut inputs = Vec::new();
    if let Some(t) = &a.tuned {
        inputs.push(("--tuned", t.as_path()));
    }
    let mut set = output_set(None, &prepared.tuned, &inputs);
    let req = prepared.request();
    let per_cell = (a.runs * prepared.cell_count()) as u64;
    if let (Some(part), Some(dir)) = (a.shard, &a.out_dir) {
        shard::check_part(part, prepared.cell_count()).map_err(|e| usage(format!("--{e}")))?;
        let path = dir.join(shard::file_name(STEM, part));
        own_out_dir(&mut set, dir)?;
        declare(&mut set, &[("--out-dir", &path)])?;
        let (bar, pool) = progress_and_pool(per_cell.div_ceil(part.1 as u64), a.jobs)?;
        let cells = pool
            .install(|| run_cells(&req, &|j| in_shard(j, part), &|| bar.inc(1)))
            .map_err(usage)?;
        bar.finish_and_clear();
        let s = prepared.shard(part, cells)?;
        stage_json_pretty(&mut set, &path, &s)?;
        set.commit().map_err(set_error)?;
        // Said once the file is in place, never for a failed write.
        out!(
            "leaderboard shard {}/{}: {} of {} cells, {}",
            part.0,
            part.1,
            s.rows.len(),
            s.cells,
            path.display()
        );
        return Ok(0);
    }
    if let Some(d) = &a.out_dir {
        own_out_dir(&mut set, d)?;
        declare_outputs(&mut set, d, &prepared.context)?;
    }
    let (bar, pool) = progress_and_pool(per_cell, a.jobs)?;
    let cells = pool
        .install(|| run_leaderboard(&req, &|| bar.inc(1)))
        .map_err(usage)?;
    bar.finish_and_clear();
    write_leaderboard(set, a.out_dir.as_deref(), &cells, &prepared.context)
}

/// Declares the files of [`output_files`] in `d`, and retires the figure's
/// pages an earlier leaderboard with more conditions left there.
pub(crate) fn declare_outputs(set: &mut OutputSet, d: &Path, ctx: &Batch) -> Result<()> {
    let files = output_files(d, ctx);
    for p in &files {
        declare(set, &[("--out-dir", p)])?;
    }
    let mut i = files.len() - 4;
    while page_path(d, STEM, i).exists() {
        set.retire("--out-dir", &page_path(d, STEM, i))
            .map_err(set_error)?;
        i += 1;
    }
    Ok(())
}

/// leaderboard.md, .csv, .json, the floor file and the figure's pages
/// (leaderboard.png, leaderboard-2.png, ...) in `d`.
pub(crate) fn output_files(d: &Path, ctx: &Batch) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = ["md", "csv", "json"]
        .map(|e| d.join(format!("{STEM}.{e}")))
        .into();
    files.push(d.join(hsmc_report::page::from_dir::FLOOR_FILE));
    let pages = page_count(ctx.scenarios.len(), ctx.conditions.len());
    files.extend((0..pages).map(|i| page_path(d, STEM, i)));
    files
}

/// Prints the summary of `cells` (ranked) and writes the document and the
/// files into `dir`: what one run and the merge of its shards both do.
pub(crate) fn write_leaderboard(
    mut set: OutputSet,
    dir: Option<&Path>,
    cells: &[Cell],
    ctx: &Batch,
) -> Result<u8> {
    let doc = ctx.document(cells).map_err(usage)?;
    out!("{}", ctx.summary(cells).map_err(usage)?.trim_end());
    let Some(d) = dir else {
        out!("\n(--out-dir writes the whole document: every condition, each axis, the floor, the figure)");
        return Ok(0);
    };
    let files = output_files(d, ctx);
    let [md, csv_path, json_path, floor_path] = [0, 1, 2, 3].map(|i| files[i].clone());
    set.write(&md, |w| w.write_all(doc.as_bytes()))
        .map_err(set_error)?;
    set.write(&csv_path, |w| w.write_all(csv_text(cells).as_bytes()))
        .map_err(set_error)?;
    set.write(&json_path, |w| w.write_all(json_text(&cells).as_bytes()))
        .map_err(set_error)?;
    // The set point's floor, for `hsmc report --from`.
    let floor = hsmc_report::page::tables::Floor::from(&ctx.floor);
    stage_json_pretty(&mut set, &floor_path, &floor)?;
    let pages = &files[4..];
    for (i, page) in pages.iter().enumerate() {
        set.write_path(page, |p| {
            write_leaderboard_page(p, &ctx.title, cells, Some(ctx.floor.position), i)
        })
        .map_err(set_error)?;
    }
    set.commit().map_err(set_error)?;
    out!(
        "\nThe whole document: {}; the figure: {}",
        md.display(),
        pages
            .iter()
            .map(|p| p.display().to_string())
            .collect::<Vec<_>>()
            .join(", ")
    );
    Ok(0)
}
