//! The metrics JSON of a run.

use crate::metrics::Metrics;
use crate::runner::RunResult;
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
    /// The airframe, plant, sensors, estimator and gains it flew.
    pub world: crate::config::World,
}

impl RunReport {
    /// The report of a finished (or stopped) run.
    pub fn of(r: &RunResult) -> Self {
        RunReport {
            scenario: r.reference.clone(),
            controller: r.controller.name().to_string(),
            label: r.controller.label().to_string(),
            seed: r.seed,
            duration: r.duration,
            diverged: r.divergence.as_ref().map(|d| d.to_string()),
            metrics: r.metrics.clone(),
            world: r.world.clone(),
        }
    }
}

/// `value` as pretty JSON (without a final newline).
pub fn to_json<T: Serialize>(value: &T) -> std::io::Result<String> {
    serde_json::to_string_pretty(value).map_err(std::io::Error::other)
}

pub fn write_json<T: Serialize>(path: &Path, value: &T) -> std::io::Result<()> {
    let text = to_json(value)?;
    super::write_atomic(path, |w| w.write_all((text + "\n").as_bytes()))
}
