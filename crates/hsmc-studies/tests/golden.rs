//! Golden-results regression: the metrics and sampled trajectories of all
//! 15 scenario × controller runs under both presets, of one run per row of
//! the standard fault suite (every fault kind, the gate on and off, a
//! perturbed plant, matched torques), the suite's cells over four seeds,
//! and of a batch of perturbed runs with
//! gated outliers at every SIMD lane width this CPU has, against the
//! recorded values in `tests/golden/runs.json`.
//!
//! A refactor must leave these unchanged. When a change of behaviour is
//! intended, regenerate the file and review its diff:
//!
//! ```sh
//! HSMC_BLESS=1 cargo test --release -p hsmc-sim --test golden
//! ```

mod common;

use hsmc_core::controllers::ControllerKind;
use hsmc_core::reference::Scenario;
use hsmc_sim::montecarlo::Perturbation;
use hsmc_sim::runner::{run, run_spec, spec_for, Log, RunResult};
use hsmc_sim::sim::lanes::{simulate_batch_width, widths};
use hsmc_sim::sim::LogRow;
use hsmc_sim::user_reference::ReferenceSource;
use hsmc_sim::Config;
use hsmc_studies::suite::{run_suite, standard_suite};
use serde_json::{json, Value};

/// Every this many control steps a row of the trajectory is kept.
const SAMPLE_EVERY: usize = 100;
/// The same for the fault-suite runs (60 s each).
const FAULT_SAMPLE_EVERY: usize = 500;
/// Seeds of the lane batch: one group of four and a padded one of three
/// in AVX2 lanes, one padded group of eight in AVX-512.
const LANE_SEEDS: std::ops::Range<u64> = 20..27;

fn sampled(rows: &[LogRow], every: usize) -> Vec<Value> {
    rows.iter()
        .step_by(every)
        .map(|row| {
            json!({
                "t": row.t,
                "x": row.x.as_slice(),
                "x_hat": row.x_hat.as_slice(),
                "u": row.u.as_slice(),
                "u_cmd": row.u_cmd.as_slice(),
                "s_top": row.s_top,
                "nis": row.nis,
            })
        })
        .collect()
}

fn entry(r: &RunResult, every: usize) -> Value {
    json!({
        "diverged": r.divergence.as_ref().map(|d| d.to_string()),
        "steps": r.rows.len(),
        "metrics": r.metrics,
        "samples": sampled(&r.rows, every),
    })
}

fn snapshot() -> Value {
    let mut runs = serde_json::Map::new();
    for (preset, cfg) in [("default", Config::default()), ("paper", Config::paper())] {
        for s in Scenario::ALL {
            for k in ControllerKind::defaults(false) {
                let r = run(&cfg, &ReferenceSource::Scenario(s), k, 1).unwrap();
                runs.insert(
                    format!("{preset}/{}/{}", s.name(), k.name()),
                    entry(&r, SAMPLE_EVERY),
                );
            }
        }
    }
    // One run per row of the fault suite on the square, the controllers in
    // turn (the paper's), with the row's plant (airframe drag, perturbation).
    let src = ReferenceSource::Scenario(Scenario::Square);
    let paper: Vec<ControllerKind> = ControllerKind::paper().collect();
    for (i, e) in standard_suite().iter().enumerate() {
        let kind = paper[i % paper.len()];
        let (faulty, _) = e.configs(&Config::default());
        let resolved = faulty.resolve(kind, src.name()).unwrap();
        let seed = 1;
        let spec = spec_for(&resolved, &src, kind)
            .seed(seed)
            .plant(e.plant(&resolved, seed, true));
        runs.insert(
            format!("fault/{}/{}", e.name, kind.name()),
            entry(&run_spec(&spec, Log::Keep), FAULT_SAMPLE_EVERY),
        );
    }
    // The suite's cells (outcome fractions, medians) of every row over four
    // seeds, for one controller.
    let cells = run_suite(
        &Config::default(),
        &src,
        &[ControllerKind::Ahsmc],
        &standard_suite(),
        4,
        1,
        &|| {},
    )
    .unwrap();
    for c in &cells {
        runs.insert(
            format!("suite/{}/{}", c.fault, c.controller),
            serde_json::to_value(c).unwrap(),
        );
    }
    runs.extend(lane_batch(1));
    Value::Object(runs)
}

/// The lane batch at lane width `width` (1: one run at a time): AHSMC on
/// the trajectory, plants perturbed by ±30 %, 5 % outliers of 100 σ with
/// the default gate (each lane's gate decides alone); each run's metrics.
fn lane_batch(width: usize) -> Vec<(String, Value)> {
    let mut cfg = Config::default();
    let (_, suite_outliers) = standard_suite()
        .into_iter()
        .map(|e| (e.name, e.faults))
        .find(|(n, _)| *n == "outliers_gated")
        .unwrap();
    cfg.faults = suite_outliers;
    let kind = ControllerKind::Ahsmc;
    let src = ReferenceSource::Scenario(Scenario::Trajectory);
    let resolved = cfg.resolve(kind, src.name()).unwrap();
    let perturb = Perturbation {
        mass: 0.3,
        inertia: 0.3,
        drag: 0.3,
    };
    let seeds: Vec<u64> = LANE_SEEDS.collect();
    let specs: Vec<_> = seeds
        .iter()
        .map(|&s| {
            spec_for(&resolved, &src, kind)
                .seed(s)
                .plant(Some(perturb.plant(&resolved.vehicle, s)))
        })
        .collect();
    let mut rows: Vec<Vec<LogRow>> = vec![Vec::new(); specs.len()];
    let res = simulate_batch_width(&specs, width, &mut |i, r| rows[i].push(*r));
    seeds
        .iter()
        .zip(rows.iter().zip(res))
        .map(|(seed, (rows, res))| {
            let rejected = rows
                .iter()
                .filter(|r| r.ekf_status == hsmc_sim::sim::UpdateStatus::Rejected)
                .count();
            (
                format!("lanes/trajectory/ahsmc/{seed}"),
                json!({
                    "diverged": res.err().map(|d| d.to_string()),
                    "steps": rows.len(),
                    "rejected": rejected,
                    "metrics": hsmc_sim::metrics::compute(rows, resolved.simulation.ts),
                    "last": sampled(&rows[rows.len() - 1..], 1),
                }),
            )
        })
        .collect()
}

#[test]
fn all_runs_match_the_golden_results() {
    let got = snapshot();
    let want = common::check_json("runs.json", got.as_object().unwrap());
    if common::blessing() {
        return;
    }
    // The gated-outlier runs do reject (the gate is exercised, not idle).
    let obj = &want;
    let gated = &obj["fault/outliers_gated/ahsmc"]["metrics"]["ekf_rejected_updates"];
    assert!(gated.as_u64().unwrap() > 100, "{gated}");
    for (k, v) in obj.iter().filter(|(k, _)| k.starts_with("lanes/")) {
        assert!(
            v["rejected"].as_u64().unwrap() > 100,
            "{k}: {}",
            v["rejected"]
        );
    }
    // Every lane width this CPU has gives the same batch as one at a time.
    for w in widths() {
        let mut out = Vec::new();
        for (k, v) in lane_batch(w) {
            common::diff(&format!("{k} (in {w} lanes)"), &v, &obj[&k], &mut out);
        }
        assert!(out.is_empty(), "{}", out.join("\n"));
    }
}
