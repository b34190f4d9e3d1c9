//! The metrics JSON of a run.

use crate::metrics::Metrics;
use serde::Serialize;
use std::path::Path;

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
    super::write_atomic(path, |w| w.write_all((text + "\n").as_bytes()))
}
