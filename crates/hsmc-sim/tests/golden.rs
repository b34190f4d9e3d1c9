//! Golden-results regression: the metrics and sampled trajectories of all
//! 15 scenario × controller runs under both presets, against the recorded
//! values in `tests/golden/runs.json`.
//!
//! A refactor must leave these unchanged. When a change of behaviour is
//! intended, regenerate the file and review its diff:
//!
//! ```sh
//! HSMC_BLESS=1 cargo test --release -p hsmc-sim --test golden
//! ```

use hsmc_core::controllers::ControllerKind;
use hsmc_core::reference::Scenario;
use hsmc_sim::runner::run;
use hsmc_sim::user_reference::ReferenceSource;
use hsmc_sim::Config;
use serde_json::{json, Value};

const FILE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/golden/runs.json");
/// Every this many control steps a row of the trajectory is kept.
const SAMPLE_EVERY: usize = 100;
/// The runs are bit-identical today (checked with checksums of the CSVs);
/// the tolerance only absorbs the last bits of a decimal round trip and is
/// far below any behavioural change (the smallest seen in mutation tests
/// moved a metric by 1e-6).
const REL_TOL: f64 = 1e-11;
const ABS_TOL: f64 = 1e-13;

fn snapshot() -> Value {
    let mut runs = serde_json::Map::new();
    for (preset, cfg) in [("default", Config::default()), ("paper", Config::paper())] {
        for s in Scenario::ALL {
            for k in ControllerKind::ALL {
                let r = run(&cfg, &ReferenceSource::Scenario(s), k, 1).unwrap();
                let samples: Vec<Value> = r
                    .rows
                    .iter()
                    .step_by(SAMPLE_EVERY)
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
                    .collect();
                runs.insert(
                    format!("{preset}/{}/{}", s.name(), k.name()),
                    json!({
                        "diverged": r.divergence.as_ref().map(|d| d.to_string()),
                        "steps": r.rows.len(),
                        "metrics": r.metrics,
                        "samples": samples,
                    }),
                );
            }
        }
    }
    Value::Object(runs)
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
fn all_thirty_runs_match_the_golden_results() {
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
}
