//! `hsmc leaderboard`: paper vs tuned gains on held-out seeds.

use super::*;
use crate::args::*;
use hsmc_report::leaderboard::write_leaderboard_figure;
use hsmc_sim::floor::{configured_floor, papers_setpoint_floor, SetpointFloor};
use hsmc_sim::leaderboard::report::{
    condition_table, conditions_matrix, hsmc_vs_baselines, shape_table, target_table,
};
use hsmc_sim::leaderboard::stats::BOOTSTRAP_RESAMPLES;
use hsmc_sim::leaderboard::{
    run_leaderboard, standard_conditions, Cell, Condition, LeaderboardRequest, TUNED_TOML,
};

/// Most seeds per cell (the scores of one cell are held in memory).
const MAX_LEADERBOARD_RUNS: usize = 1_000_000;
/// The seeds `hsmc tune` trains on by default.
const TRAINING_SEEDS: std::ops::RangeInclusive<u64> = 0..=9;

fn pick_conditions(list: &str) -> Result<Vec<Condition>> {
    let all = standard_conditions();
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

/// The whole leaderboard as markdown.
fn document(
    a: &LeaderboardArgs,
    cells: &[Cell],
    conditions: &[Condition],
    tuned: &str,
    floor: &SetpointFloor,
) -> String {
    let scenarios = &a.scenarios.0;
    let names: Vec<&str> = conditions.iter().map(|c| c.name).collect();
    let last = a.seed + a.runs as u64 - 1;
    let scen: Vec<&str> = scenarios.iter().map(|s| s.name()).collect();
    let mut d = format!(
        "# Leaderboard\n\n`hsmc leaderboard --runs {} --seed {} --scenarios {} --conditions {}` (tuned gains: {tuned}).\n\nEvery controller with the paper's gains (default preset) and with its tuned gains, seeds {}..{} (the tuning trained on 0..9). Per cell: the mean over the runs that finished with a 95 % percentile-bootstrap interval ({BOOTSTRAP_RESAMPLES} resamples), the runs that diverged or lost track, and a rank among the ten entries of the scenario and condition: 1 + the number of entries that beat it, where A beats B if A's divergence share is lower with disjoint 95 % Wilson intervals or, the divergence intervals overlapping, A's position-RMSE interval lies wholly below B's (overlapping intervals tie).\n",
        a.runs,
        a.seed,
        scen.join(","),
        names.join(","),
        a.seed,
        last
    );
    if scenarios.contains(&Scenario::Setpoint) || scenarios.len() > 1 {
        d += "\n## Tuned against published RMSE\n\nTarget per method: RMSE x and y at most 0.8 × the published value, z and psi at most 1.0 ×, the upper end of the 95 % interval counted; no run diverged; Fz within its 50 N limit. Published: scenario 1 from the published curves, 2 and 3 from the paper preset's re-simulation (seeds 100..199). ✗ marks an axis whose interval reaches past the target.\n\n";
        d += &target_table(cells, scenarios, floor);
        d += "\n";
    }
    for &s in scenarios {
        for cond in ["nominal", "pose_only", "mismatch"] {
            if let Some(c) = conditions.iter().find(|c| c.name == cond) {
                d += &format!("\n## {} — {} ({})\n\n", s.name(), c.name, c.severity);
                let f = (s == Scenario::Setpoint).then_some(floor);
                d += &condition_table(cells, s, cond, f);
                d += "\n";
            }
        }
    }
    d += "\n## Best HSMC against the best baseline, per condition\n\n";
    d += &hsmc_vs_baselines(cells, scenarios, &names);
    d += "\n";
    if names.contains(&"nominal") {
        for &s in scenarios {
            d += &format!("\n## Shape of the response, {} (nominal)\n\n", s.name());
            d += &shape_table(cells, s);
            d += "\n";
        }
    }
    for &s in scenarios {
        d += &format!(
            "\n## Every condition, {}: rank · mean position RMSE (m) (share diverged)\n\n",
            s.name()
        );
        d += &conditions_matrix(cells, s, &names);
        d += "\n";
    }
    d += "\n## Conditions\n\n| condition | severity |\n|---|---|";
    for c in conditions {
        d += &format!("\n| {} | {} |", c.name, c.severity);
    }
    d + "\n"
}

pub(crate) fn cmd_leaderboard(a: &LeaderboardArgs) -> Result<u8> {
    check_runs_jobs(a.runs, a.jobs)?;
    if a.runs > MAX_LEADERBOARD_RUNS {
        return Err(usage(format!(
            "--runs must be in 1..={MAX_LEADERBOARD_RUNS} (got {})",
            a.runs
        )));
    }
    let last = a.seed.checked_add(a.runs as u64 - 1).ok_or_else(|| {
        usage(format!(
            "--seed {} + --runs {} passes the largest seed",
            a.seed, a.runs
        ))
    })?;
    if a.seed <= *TRAINING_SEEDS.end() && last >= *TRAINING_SEEDS.start() {
        eprintln!(
            "warning: seeds {}..{last} overlap the training seeds 0..9 of the tuned gains",
            a.seed
        );
    }
    let conditions = pick_conditions(&a.conditions)?;
    let paper = Config::default();
    let published = Config::paper();
    let (tuned, tuned_name) = match &a.tuned {
        Some(p) => (
            paper.overlay_file(p).map_err(usage)?,
            p.display().to_string(),
        ),
        None => (
            paper
                .overlay_toml(TUNED_TOML, "configs/tuned.toml")
                .map_err(usage)?,
            "configs/tuned.toml (built in)".to_string(),
        ),
    };
    let files = a
        .out_dir
        .as_ref()
        .map(|d| ["md", "csv", "json", "png"].map(|e| d.join(format!("leaderboard.{e}"))));
    if let (Some(d), Some(f)) = (&a.out_dir, &files) {
        let mut inputs = Vec::new();
        if let Some(t) = &a.tuned {
            inputs.push(("--tuned", t.as_path()));
        }
        let outs: Vec<(&str, &Path)> = f.iter().map(|p| ("--out-dir", p.as_path())).collect();
        check_distinct(&inputs, &outs)?;
        std::fs::create_dir_all(d)
            .with_context(|| format!("cannot create --out-dir {}", d.display()))?;
        hsmc_sim::output::check_writable(&f[0])
            .with_context(|| format!("cannot write --out-dir {}", d.display()))?;
    }
    let total = (a.scenarios.0.len() * conditions.len() * 10 * a.runs) as u64;
    let (bar, pool) = progress_and_pool(total, a.jobs)?;
    let req = LeaderboardRequest {
        paper: &paper,
        tuned: &tuned,
        published: Some(&published),
        scenarios: &a.scenarios.0,
        conditions: &conditions,
        runs: a.runs,
        base_seed: a.seed,
    };
    let cells = pool
        .install(|| run_leaderboard(&req, &|| bar.inc(1)))
        .map_err(usage)?;
    bar.finish_and_clear();
    // The set point as the ranked entries fly it (default preset).
    let floor = configured_floor(&paper, &ReferenceSource::Scenario(Scenario::Setpoint))
        .unwrap_or_else(|| papers_setpoint_floor(&paper.vehicle));
    let doc = document(a, &cells, &conditions, &tuned_name, &floor);
    out!("{doc}");
    if let Some([md, csv_path, json_path, png]) = &files {
        write_atomic(md, "--out-dir", |w| w.write_all(doc.as_bytes()))?;
        write_atomic(csv_path, "--out-dir", |w| {
            let mut wr = csv::WriterBuilder::new().has_headers(false).from_writer(w);
            wr.write_record(hsmc_sim::leaderboard::CSV_HEADER)
                .map_err(std::io::Error::other)?;
            for c in &cells {
                wr.write_record(c.csv_record())
                    .map_err(std::io::Error::other)?;
            }
            wr.flush()
        })?;
        write_json_pretty(json_path, "--out-dir", &cells)?;
        let title = format!(
            "Position RMSE, nominal, seeds {}..{last} (95 % bootstrap intervals)",
            a.seed
        );
        write_leaderboard_figure(png, &title, &cells, Some(floor.position))
            .map_err(|e| anyhow::anyhow!("{e}"))?;
    }
    Ok(0)
}
