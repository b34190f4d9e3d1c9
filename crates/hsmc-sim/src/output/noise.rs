//! Measurement-noise sequences as CSV `t,n` (`hsmc run --noise-file`,
//! `hsmc reproduce --out-dir`).

use std::path::Path;

/// Writes a measurement-noise sequence as CSV `t,n` (one common sample per
/// step, the format [`read_noise_csv`] and `hsmc run --noise-file` read).
pub fn write_noise_csv(path: &Path, ts: f64, samples: &[f64]) -> std::io::Result<()> {
    super::write_atomic(path, |w| write_noise_csv_to(w, ts, samples))
}

/// [`write_noise_csv`]'s content, to `w`.
pub fn write_noise_csv_to(
    w: &mut dyn std::io::Write,
    ts: f64,
    samples: &[f64],
) -> std::io::Result<()> {
    writeln!(w, "t,n")?;
    for (k, n) in samples.iter().enumerate() {
        writeln!(w, "{:.4},{n:e}", k as f64 * ts)?;
    }
    Ok(())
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
    #[error("{0}")]
    Io(String),
}

/// Reads a `t,n` noise CSV whose sample k is at `t = k ts` (to the 4
/// decimals [`write_noise_csv`] writes); the error names the line.
pub fn read_noise_csv(path: &Path, ts: f64) -> Result<Vec<f64>, ReadError> {
    let bytes = crate::files::read_capped(path).map_err(|e| ReadError::Io(e.to_string()))?;
    let mut rdr = csv::Reader::from_reader(bytes.as_slice());
    let headers = rdr.headers()?.clone();
    if headers.len() != 2 || &headers[0] != "t" || &headers[1] != "n" {
        return Err(ReadError::Content("expected the two columns t,n"));
    }
    let line_err = |line: usize, msg: String| ReadError::Line { line, msg };
    let mut out = Vec::new();
    for (i, rec) in rdr.records().enumerate() {
        let rec = rec.map_err(|e| line_err(i + 2, e.to_string()))?;
        let t: f64 = rec[0]
            .trim()
            .parse()
            .map_err(|_| line_err(i + 2, "t is not a number".into()))?;
        let want = i as f64 * ts;
        if (t - want).abs().is_nan() || (t - want).abs() > 0.6e-4 + 1e-9 * want {
            return Err(line_err(
                i + 2,
                format!("t = {t} but sample {i} is at {want:.4} s (simulation.ts = {ts}): one sample per control step from 0"),
            ));
        }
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
