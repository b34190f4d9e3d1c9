//! Golden-results regression: the metrics and sampled trajectories of all
//! 15 scenario × controller runs under both presets, of one run per row of
//! the standard fault suite (every fault kind, the gate on and off, a
//! perturbed plant, matched torques), and of a batch of perturbed runs with
//! gated outliers at every SIMD lane width this CPU has, against the
//! recorded values in `tests/golden/runs.json`.
//!
//! A refactor must leave these unchanged. When a change of behaviour is
//! intended, regenerate the file and review its diff:
//!
//! ```sh
//! HSMC_BLESS=1 cargo test --release -p hsmc-sim --test golden
//! ```

use hsmc_core::controllers::ControllerKind;
use hsmc_core::reference::Scenario;
use hsmc_sim::faults::suite::standard_suite;
use hsmc_sim::montecarlo::Perturbation;
use hsmc_sim::runner::{run, run_spec, spec_for, RunResult};
use hsmc_sim::sim::lanes::{simulate_batch_width, widths};
use hsmc_sim::sim::LogRow;
use hsmc_sim::user_reference::ReferenceSource;
use hsmc_sim::Config;
use serde_json::{json, Value};

const FILE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/golden/runs.json");
/// Every this many control steps a row of the trajectory is kept.
const SAMPLE_EVERY: usize = 100;
/// The same for the fault-suite runs (60 s each).
const FAULT_SAMPLE_EVERY: usize = 500;
/// Seeds of the lane batch: one group of four and a padded one of three
/// in AVX2 lanes, one padded group of eight in AVX-512.
const LANE_SEEDS: std::ops::Range<u64> = 20..27;
/// The runs are bit-identical today (checked with checksums of the CSVs);
/// the tolerance only absorbs the last bits of a decimal round trip and is
/// far below any behavioural change (the smallest seen in mutation tests
/// moved a metric by 1e-6).
const REL_TOL: f64 = 1e-11;
const ABS_TOL: f64 = 1e-13;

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
            for k in ControllerKind::ALL {
                let r = run(&cfg, &ReferenceSource::Scenario(s), k, 1).unwrap();
                runs.insert(
                    format!("{preset}/{}/{}", s.name(), k.name()),
                    entry(&r, SAMPLE_EVERY),
                );
            }
        }
    }
    // One run per row of the fault suite on the square, the controllers in
    // turn, with the row's plant (airframe drag, perturbation).
    let src = ReferenceSource::Scenario(Scenario::Square);
    for (i, e) in standard_suite().iter().enumerate() {
        let kind = ControllerKind::ALL[i % ControllerKind::ALL.len()];
        let (faulty, _) = e.configs(&Config::default());
        let resolved = faulty.resolve(kind, src.name()).unwrap();
        let seed = 1;
        let spec = spec_for(&resolved, &src, kind)
            .seed(seed)
            .plant(e.plant(&resolved, seed, true));
        runs.insert(
            format!("fault/{}/{}", e.name, kind.name()),
            entry(&run_spec(&spec), FAULT_SAMPLE_EVERY),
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
                .filter(|r| r.ekf_status == hsmc_sim::sim::EkfStatus::Rejected)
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

/// Every difference between `got` and `want` beyond the tolerance, by path.
fn diff(path: &str, got: &Value, want: &Value, out: &mut Vec<String>) {
    match (got, want) {
        (Value::Number(a), Value::Number(b)) => {
            let (a, b) = (a.as_f64().unwrap(), b.as_f64().unwrap());
            if (a - b).abs() > ABS_TOL + REL_TOL * b.abs() {
                out.push(format!("{path}: {a:e} != golden {b:e}"));
            }
        }
        (Value::Array(a), Value::Array(b)) if a.len() == b.len() => {
            for (i, (x, y)) in a.iter().zip(b).enumerate() {
                diff(&format!("{path}[{i}]"), x, y, out);
            }
        }
        (Value::Object(a), Value::Object(b))
            if a.keys().collect::<Vec<_>>() == b.keys().collect::<Vec<_>>() =>
        {
            for (k, x) in a {
                diff(&format!("{path}.{k}"), x, &b[k], out);
            }
        }
        _ if got == want => {}
        _ => out.push(format!("{path}: {got} != golden {want}")),
    }
}

#[test]
fn all_runs_match_the_golden_results() {
    let got = snapshot();
    if std::env::var_os("HSMC_BLESS").is_some() {
        // One run per line, so a diff names the runs that changed.
        let lines: Vec<String> = got
            .as_object()
            .unwrap()
            .iter()
            .map(|(k, v)| format!("{}: {v}", Value::from(k.as_str())))
            .collect();
        std::fs::write(FILE, format!("{{\n{}\n}}\n", lines.join(",\n"))).unwrap();
        eprintln!("wrote {FILE}");
        return;
    }
    let want: Value = serde_json::from_str(
        &std::fs::read_to_string(FILE).expect("golden file missing: run with HSMC_BLESS=1"),
    )
    .unwrap();
    let mut out = Vec::new();
    diff("", &got, &want, &mut out);
    assert!(
        out.is_empty(),
        "{} values differ from the golden results (first 20):\n{}\n\
         If the change is intended: HSMC_BLESS=1 cargo test --release -p hsmc-sim --test golden",
        out.len(),
        out.iter().take(20).cloned().collect::<Vec<_>>().join("\n")
    );
    // The gated-outlier runs do reject (the gate is exercised, not idle).
    let obj = want.as_object().unwrap();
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
            diff(&format!("{k} (in {w} lanes)"), &v, &obj[&k], &mut out);
        }
        assert!(out.is_empty(), "{}", out.join("\n"));
    }
}
