//! File formats: the per-step CSV log and the metrics JSON.

use crate::metrics::Metrics;
use crate::sim::LogRow;
use hsmc_core::idx;
use serde::Serialize;
use std::io::Write;
use std::path::Path;

/// CSV column names, in order.
pub fn csv_header() -> Vec<String> {
    let mut h = vec!["t".to_string()];
    h.extend(idx::NAMES.iter().map(|s| s.to_string()));
    h.extend(idx::NAMES.iter().map(|s| format!("{s}_hat")));
    for s in ["x_ref", "y_ref", "z_ref", "psi_ref", "phi_ref", "theta_ref"] {
        h.push(s.into());
    }
    for s in [
        "fz_cmd", "c1_cmd", "c2_cmd", "c3_cmd", "fz", "c1", "c2", "c3", "w1", "w2", "w3", "w4",
    ] {
        h.push(s.into());
    }
    for s in [
        "thrust_clamped",
        "rotor_saturated",
        "s_top",
        "lyapunov",
        "s1",
        "s2",
        "s3",
        "s4",
        "s5",
        "nis",
    ] {
        h.push(s.into());
    }
    h
}

fn push_f(line: &mut String, v: f64) {
    use std::fmt::Write as _;
    line.push(',');
    let _ = write!(line, "{v}");
}

fn push_opt(line: &mut String, v: Option<f64>) {
    match v {
        Some(v) => push_f(line, v),
        None => line.push(','),
    }
}

/// One CSV line (without newline) for `row`.
pub fn csv_line(row: &LogRow, line: &mut String) {
    use std::fmt::Write as _;
    line.clear();
    let _ = write!(line, "{}", row.t);
    for v in row.x.iter().chain(row.x_hat.iter()) {
        push_f(line, *v);
    }
    for v in row.reference.pos {
        push_f(line, v);
    }
    push_f(line, row.attitude_ref[0]);
    push_f(line, row.attitude_ref[1]);
    for v in row.u_cmd.iter().chain(row.u.iter()) {
        push_f(line, *v);
    }
    for v in row.w {
        push_f(line, v);
    }
    line.push_str(if row.thrust_clamped { ",1" } else { ",0" });
    line.push_str(if row.rotor_saturated { ",1" } else { ",0" });
    push_opt(line, row.s_top);
    push_opt(line, row.lyapunov);
    for i in 0..5 {
        push_opt(line, (i < row.n_surfaces).then(|| row.surfaces[i]));
    }
    push_f(line, row.nis);
}

/// Writes the whole log as CSV.
pub fn write_csv(path: &Path, rows: &[LogRow]) -> std::io::Result<()> {
    let mut f = std::io::BufWriter::new(std::fs::File::create(path)?);
    writeln!(f, "{}", csv_header().join(","))?;
    let mut line = String::with_capacity(1024);
    for r in rows {
        csv_line(r, &mut line);
        writeln!(f, "{line}")?;
    }
    f.flush()
}

/// What the metrics JSON holds: the run's identity and its metrics.
#[derive(Clone, Debug, Serialize)]
pub struct RunReport {
    pub scenario: String,
    pub controller: String,
    pub label: String,
    pub seed: u64,
    pub duration: f64,
    /// Divergence message, or null when the run finished.
    pub diverged: Option<String>,
    pub metrics: Option<Metrics>,
}

pub fn write_json<T: Serialize>(path: &Path, value: &T) -> std::io::Result<()> {
    let text = serde_json::to_string_pretty(value).map_err(std::io::Error::other)?;
    std::fs::write(path, text + "\n")
}

/// Writes a measurement-noise sequence as CSV `t,n` (one common sample per
/// step, the format [`read_noise_csv`] and `hsmc run --noise-file` read).
pub fn write_noise_csv(path: &Path, ts: f64, samples: &[f64]) -> std::io::Result<()> {
    let mut w = std::io::BufWriter::new(std::fs::File::create(path)?);
    writeln!(w, "t,n")?;
    for (k, n) in samples.iter().enumerate() {
        writeln!(w, "{:.4},{n:e}", k as f64 * ts)?;
    }
    w.flush()
}

/// A problem reading one of our CSV inputs, naming the line when there is one.
#[derive(Debug, thiserror::Error)]
pub enum ReadError {
    #[error("{0}")]
    Csv(#[from] csv::Error),
    #[error("line {line}: {msg}")]
    Line { line: usize, msg: String },
    #[error("{0}")]
    Content(&'static str),
}

/// Reads a `t,n` noise CSV; the error names the line.
pub fn read_noise_csv(path: &Path) -> Result<Vec<f64>, ReadError> {
    let mut rdr = csv::Reader::from_path(path)?;
    let headers = rdr.headers()?.clone();
    if headers.len() != 2 || &headers[1] != "n" {
        return Err(ReadError::Content("expected the two columns t,n"));
    }
    let line_err = |line: usize, msg: String| ReadError::Line { line, msg };
    let mut out = Vec::new();
    for (i, rec) in rdr.records().enumerate() {
        let rec = rec.map_err(|e| line_err(i + 2, e.to_string()))?;
        let v: f64 = rec[1]
            .trim()
            .parse()
            .map_err(|_| line_err(i + 2, "n is not a number".into()))?;
        if !v.is_finite() {
            return Err(line_err(i + 2, "n is not finite".into()));
        }
        out.push(v);
    }
    if out.is_empty() {
        return Err(ReadError::Content("no samples"));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn header_has_the_columns_other_tools_rely_on() {
        let h = csv_header();
        for c in [
            "t", "x", "y", "z", "phi", "theta", "psi", "xd", "yd", "zd", "phid", "thetad", "psid",
            "x_hat", "psid_hat", "x_ref", "y_ref", "z_ref", "psi_ref", "fz", "c1", "c2", "c3",
            "s_top",
        ] {
            assert!(h.iter().any(|s| s == c), "missing column {c}");
        }
        let unique: std::collections::BTreeSet<_> = h.iter().collect();
        assert_eq!(unique.len(), h.len());
    }
}
