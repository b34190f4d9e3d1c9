//! Measurement-noise sequences as CSV `t,n` (`hsmc run --noise-file`,
//! `hsmc reproduce --out-dir`).

use std::io::Write;
use std::path::Path;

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
