//! The leaderboard: reproducible with any thread count, ranks consistent
//! with the intervals, its cells and tables equal to the golden ones, and
//! the shipped tuned configurations meeting the target against the
//! published RMSE on held-out seeds.

mod common;

use hsmc_core::controllers::ControllerKind;
use hsmc_core::reference::Scenario;
use hsmc_sim::user_reference::ReferenceSource;
use hsmc_sim::Config;
use hsmc_studies::floor::papers_setpoint_floor;
use hsmc_studies::leaderboard::report::{
    condition_table, conditions_matrix, hsmc_vs_baselines, shape_table, target_table,
};
use hsmc_studies::leaderboard::{
    run_leaderboard, score_run, standard_conditions, Cell, Gains, LeaderboardRequest, CSV_HEADER,
    TUNED_TOML,
};
use hsmc_studies::published::target_rmse;

fn board(threads: usize, conditions: &[&str]) -> Vec<Cell> {
    let paper = Config::default();
    let tuned = paper.overlay_toml(TUNED_TOML, "tuned.toml").unwrap();
    let published = Config::paper();
    let conds: Vec<_> = standard_conditions()
        .into_iter()
        .filter(|c| conditions.contains(&c.name))
        .collect();
    let req = LeaderboardRequest {
        paper: &paper,
        tuned: &tuned,
        published: Some(&published),
        scenarios: &[Scenario::Setpoint],
        conditions: &conds,
        kinds: &ControllerKind::paper().collect::<Vec<_>>(),
        runs: 4,
        base_seed: 100,
    };
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
        .install(|| run_leaderboard(&req, &|| {}).unwrap())
}

#[test]
fn leaderboard_is_reproducible_and_ranks_follow_the_intervals() {
    let conditions = ["nominal", "rotor_loss_10"];
    let a = board(1, &conditions);
    let b = board(2, &conditions);
    let json = |c: &[Cell]| serde_json::to_string(c).unwrap();
    assert_eq!(json(&a), json(&b));
    // 10 ranked entries per condition, 5 more (the published model) unranked
    // in the nominal case.
    assert_eq!(a.len(), 15 + 10);
    for cond in conditions {
        let g: Vec<&Cell> = a.iter().filter(|c| c.condition == cond).collect();
        let ranked: Vec<&&Cell> = g.iter().filter(|c| c.rank > 0).collect();
        assert_eq!(ranked.len(), 10, "{cond}");
        assert!(ranked.iter().any(|c| c.rank == 1), "{cond}: no rank 1");
        for x in &ranked {
            let sx = x.standing();
            let beaten_by = ranked.iter().filter(|y| y.standing().beats(&sx)).count();
            assert_eq!(x.rank, 1 + beaten_by, "{cond} {}", x.controller);
            // The interval holds the mean, the divergence count matches.
            if x.diverged < x.runs {
                let e = x.position_rmse;
                assert!(e.lo <= e.mean && e.mean <= e.hi, "{e:?}");
            }
            assert!((x.divergence.mean - x.diverged as f64 / x.runs as f64).abs() < 1e-12);
        }
    }
    // A 10 % rotor loss diverges the HSMCs with the paper's gains (the
    // fault suite's finding): they rank below PID-EKF.
    let cell = |k: &str, g: Gains| {
        a.iter()
            .find(|c| c.condition == "rotor_loss_10" && c.controller == k && c.gains == g)
            .unwrap()
    };
    assert_eq!(cell("ahsmc", Gains::Paper).diverged, 4);
    assert!(cell("pid", Gains::Paper).rank < cell("ahsmc", Gains::Paper).rank);
    golden_cells_and_tables(&a, &conditions);
}

/// Every field of every cell, and every table the CLI prints from them,
/// against the recorded ones (`HSMC_BLESS=1` rewrites them).
fn golden_cells_and_tables(cells: &[Cell], conditions: &[&str]) {
    let got: serde_json::Map<_, _> = cells
        .iter()
        .map(|c| {
            let key = format!(
                "{}/{}/{}/{}",
                c.scenario,
                c.condition,
                c.controller,
                c.gains.name()
            );
            (key, serde_json::to_value(c).unwrap())
        })
        .collect();
    common::check_json("leaderboard.json", &got);
    let floor = papers_setpoint_floor(&Config::default().vehicle);
    let s = Scenario::Setpoint;
    let mut text = String::new();
    for cond in conditions {
        text += &condition_table(cells, s, cond, (*cond == "nominal").then_some(&floor));
        text += "\n\n";
    }
    for t in [
        target_table(cells, &[s], &floor),
        hsmc_vs_baselines(cells, &[s], conditions),
        shape_table(cells, s),
        conditions_matrix(cells, s, conditions),
    ] {
        text += &t;
        text += "\n\n";
    }
    // The CSV rows the CLI writes.
    text += &CSV_HEADER.join(",");
    for c in cells {
        text += "\n";
        text += &c.csv_record().join(",");
    }
    text += "\n";
    common::check_text("leaderboard.md", &text);
}

/// The shipped tuned HSMC configurations meet the target against
/// the same method's published RMSE (x, y at most 0.8 ×, z and psi at most
/// 1.0 ×) on held-out seeds 100..104, every scenario, with no divergence and
/// the thrust within its limit. (The leaderboard checks 100 seeds with the
/// interval's upper end; five seeds keep this test fast, and the seed-to-
/// seed spread of these means is below 1 % of the margins that matter.)
#[test]
fn tuned_hsmcs_beat_the_published_rmse_on_held_out_seeds() {
    let cfg = Config::default()
        .overlay_toml(TUNED_TOML, "tuned.toml")
        .unwrap();
    for s in Scenario::ALL {
        let src = ReferenceSource::Scenario(s);
        for kind in ControllerKind::ALL.into_iter().filter(|k| k.is_hsmc()) {
            let Some(t) = target_rmse(s, kind) else {
                continue; // not one of the paper's methods
            };
            let resolved = cfg.resolve(kind, s.name()).unwrap();
            let mut mean = [0.0; 4];
            for seed in 100..105 {
                let r = score_run(&resolved, &src, kind, seed, None);
                assert!(!r.diverged, "{kind:?} {s:?} seed {seed} diverged");
                assert!(r.fz_max <= resolved.vehicle.fz_max);
                for a in 0..4 {
                    mean[a] += r.rmse[a] / 5.0;
                }
            }
            for a in 0..4 {
                assert!(
                    mean[a] <= t[a],
                    "{kind:?} on {s:?}, axis {a}: RMSE {} above the target {}",
                    mean[a],
                    t[a]
                );
            }
        }
    }
}

/// The paper's remarks as the leaderboard measures them, on the published
/// model (`paper` preset, seed 100): PID-EKF overshoots the set point far
/// more than the HSMCs, SO-SMC-EKF flies a smaller circle than the
/// reference on the trajectory while the HSMCs' is not smaller, and
/// SO-SMC-EKF's thrust switches (Σ|ΔFz|/T) 50 × more than any HSMC's.
/// docs/leaderboard.md quotes these numbers over 100 seeds.
#[test]
fn the_papers_remarks_hold_on_the_published_model() {
    let cfg = Config::paper();
    let score = |s: Scenario, k: ControllerKind| {
        let resolved = cfg.resolve(k, s.name()).unwrap();
        score_run(&resolved, &ReferenceSource::Scenario(s), k, 100, None)
    };
    let pid = score(Scenario::Setpoint, ControllerKind::Pid);
    assert!(pid.overshoot.unwrap() > 15.0, "{:?}", pid.overshoot);
    let so = score(Scenario::Trajectory, ControllerKind::Sosmc);
    assert!(
        so.amplitude[0] < 0.96 && so.amplitude[1] < 0.96,
        "{:?}",
        so.amplitude
    );
    // Above the tuning's free 100 N/s (235 N/s over 100 seeds).
    assert!(so.fz_variation > 150.0, "{}", so.fz_variation);
    for k in ControllerKind::ALL.into_iter().filter(|k| k.is_hsmc()) {
        let h = score(Scenario::Setpoint, k);
        assert!(h.overshoot.unwrap() < 3.0, "{k:?} {:?}", h.overshoot);
        let t = score(Scenario::Trajectory, k);
        // Not smaller than the reference. The peak-to-peak of one run moves
        // by a few per cent between seeds (IHSMC: 1.021 over 100 seeds,
        // 1.048 on seed 100), hence the upper bound of 1.06.
        for a in t.amplitude {
            assert!((0.98..1.06).contains(&a), "{k:?} amplitude {a}");
        }
        assert!(so.fz_variation > 50.0 * t.fz_variation, "{k:?}");
    }
}
