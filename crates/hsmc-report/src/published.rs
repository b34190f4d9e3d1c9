//! Published curves in the layout of ../shared/reference/scenario1/: one CSV
//! per figure, `t`, optionally `Reference`, then one column per method label.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

#[derive(Clone, Debug, PartialEq)]
pub struct PublishedCurves {
    pub t: Vec<f64>,
    pub reference: Option<Vec<f64>>,
    /// By method label (`AHSMC-EKF`, ...).
    pub methods: BTreeMap<String, Vec<f64>>,
}

#[derive(Debug, thiserror::Error)]
#[error("published curves {file}: {msg}")]
pub struct PublishedError {
    pub file: String,
    pub msg: String,
}

/// `{dir}/{scenario}_{key}.csv`.
pub fn path_for(dir: &Path, scenario: &str, key: &str) -> PathBuf {
    dir.join(format!("{scenario}_{key}.csv"))
}

/// Whether `dir` holds the published curves of any figure of `scenario`.
pub fn has_curves(dir: &Path, scenario: &str) -> bool {
    crate::signals::SIGNALS
        .iter()
        .any(|s| path_for(dir, scenario, s.key).exists())
}

impl PublishedCurves {
    /// Reads one figure's curves; `Ok(None)` if the file does not exist.
    pub fn load(dir: &Path, scenario: &str, key: &str) -> Result<Option<Self>, PublishedError> {
        let path = path_for(dir, scenario, key);
        if !path.exists() {
            return Ok(None);
        }
        let file = path.display().to_string();
        let err = |msg: String| PublishedError {
            file: file.clone(),
            msg,
        };
        let bytes = hsmc_sim::files::read_capped(&path).map_err(|e| err(e.to_string()))?;
        let mut rdr = csv::Reader::from_reader(bytes.as_slice());
        let headers: Vec<String> = rdr
            .headers()
            .map_err(|e| err(e.to_string()))?
            .iter()
            .map(str::to_string)
            .collect();
        if headers.first().map(String::as_str) != Some("t") {
            return Err(err("first column must be t".into()));
        }
        let mut cols: Vec<Vec<f64>> = vec![Vec::new(); headers.len()];
        for (n, rec) in rdr.records().enumerate() {
            let rec = rec.map_err(|e| err(format!("line {}: {e}", n + 2)))?;
            for (i, v) in rec.iter().enumerate().take(headers.len()) {
                let x: f64 = v.trim().parse().map_err(|_| {
                    err(format!(
                        "line {}: column {} is not a number",
                        n + 2,
                        headers[i]
                    ))
                })?;
                cols[i].push(x);
            }
        }
        let t = &cols[0];
        if t.is_empty() {
            return Err(err("no rows".into()));
        }
        if t[0].abs() > 1e-9 {
            return Err(err(format!("t must start at 0 (line 2 has t = {})", t[0])));
        }
        let dt = t.get(1).map_or(0.0, |t1| t1 - t[0]);
        for (k, &tk) in t.iter().enumerate() {
            if !tk.is_finite() || (tk - k as f64 * dt).abs() > 5e-5 {
                return Err(err(format!(
                    "line {}: t = {tk} breaks the uniform time column (step {dt} s from 0)",
                    k + 2
                )));
            }
        }
        let mut methods = BTreeMap::new();
        let mut reference = None;
        for (h, c) in headers.iter().zip(cols.iter()).skip(1) {
            if h == "Reference" {
                reference = Some(c.clone());
            } else {
                methods.insert(h.clone(), c.clone());
            }
        }
        Ok(Some(Self {
            t: cols.swap_remove(0),
            reference,
            methods,
        }))
    }
}
