//! Golden files shared by the tests that guard results: compare what a test
//! computed with the recorded file, or rewrite the file with `HSMC_BLESS=1`.
#![allow(dead_code)]

use serde_json::{Map, Value};

/// The runs are bit-identical today; the tolerance only absorbs the last
/// bits of a decimal round trip and is far below any behavioural change
/// (the smallest seen in mutation tests moved a metric by 1e-6).
pub const REL_TOL: f64 = 1e-11;
pub const ABS_TOL: f64 = 1e-13;

pub fn path(name: &str) -> String {
    format!("{}/tests/golden/{name}", env!("CARGO_MANIFEST_DIR"))
}

pub fn blessing() -> bool {
    std::env::var_os("HSMC_BLESS").is_some()
}

/// Every difference between `got` and `want` beyond the tolerance, by path.
pub fn diff(path: &str, got: &Value, want: &Value, out: &mut Vec<String>) {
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

/// Checks `got` against `tests/golden/NAME` (one entry per line, so that a
/// diff names the entries that changed) and returns the recorded file; with
/// `HSMC_BLESS=1` rewrites the file instead and returns `got`.
pub fn check_json(name: &str, got: &Map<String, Value>) -> Map<String, Value> {
    let file = path(name);
    if blessing() {
        let lines: Vec<String> = got
            .iter()
            .map(|(k, v)| format!("{}: {v}", Value::from(k.as_str())))
            .collect();
        std::fs::write(&file, format!("{{\n{}\n}}\n", lines.join(",\n"))).unwrap();
        eprintln!("wrote {file}");
        return got.clone();
    }
    let want: Value = serde_json::from_str(
        &std::fs::read_to_string(&file).expect("golden file missing: run with HSMC_BLESS=1"),
    )
    .unwrap();
    let mut out = Vec::new();
    diff("", &Value::Object(got.clone()), &want, &mut out);
    assert!(
        out.is_empty(),
        "{} values differ from {name} (first 20):\n{}\n\
         If the change is intended: HSMC_BLESS=1 cargo test --release -p hsmc-sim --test TEST",
        out.len(),
        out.iter().take(20).cloned().collect::<Vec<_>>().join("\n")
    );
    want.as_object().unwrap().clone()
}

/// Checks a text (a rendered table) against `tests/golden/NAME` exactly, or
/// rewrites it with `HSMC_BLESS=1`.
pub fn check_text(name: &str, got: &str) {
    let file = path(name);
    if blessing() {
        std::fs::write(&file, got).unwrap();
        eprintln!("wrote {file}");
        return;
    }
    let want = std::fs::read_to_string(&file).expect("golden file missing: run with HSMC_BLESS=1");
    if got != want {
        let first = got
            .lines()
            .zip(want.lines())
            .position(|(a, b)| a != b)
            .unwrap_or(got.lines().count().min(want.lines().count()));
        panic!(
            "{name} differs from the golden text at line {}:\n  got:    {}\n  golden: {}\n\
             If the change is intended: HSMC_BLESS=1 cargo test --release -p hsmc-sim --test TEST",
            first + 1,
            got.lines().nth(first).unwrap_or("<end>"),
            want.lines().nth(first).unwrap_or("<end>"),
        );
    }
}
