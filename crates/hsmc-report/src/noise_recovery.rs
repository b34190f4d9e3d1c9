//! Recovers the measurement noise of the published runs from the published
//! curves, so that our runs can be compared with them sample by sample.
//!
//! The published model adds one noise sample per step to all twelve
//! measured components, the same sequence in every controller's model
//! (../shared/docs/paper-model.md §8). With the HSMC models' filter tuning the position
//! gain is ≈ 1, so the estimate the controller sees at step k + 1 is the
//! measurement of step k up to ~1 % of the prediction error:
//! `n_k ≈ p̂(k+1) − p(k)`. The first guess averages that over x, y, z of
//! the three HSMC models. It is then refined by re-simulating those models
//! with the recovered noise and adding the mean remaining difference
//! between their estimation errors and the published ones (a fixed-point
//! iteration: an estimation error moves 1:1 with the noise; errors rather
//! than estimates, so a difference in the trajectory is not taken for
//! noise). What limits it is the CSVs' six significant digits: 1e-5 m
//! below 10 m, 1e-4 m above (scenario 1 passes 10 m at t ≈ 3.7 s).
//! The PID and SO-SMC curves are not used, so they test the result.

use crate::published::{PublishedCurves, PublishedError};
use hsmc_core::controllers::ControllerKind;
use hsmc_core::idx;
use hsmc_sim::config::{Config, ConfigError};
use hsmc_sim::runner::{run_spec, spec_for, Log, RunResult};
use hsmc_sim::user_reference::ReferenceSource;
use std::path::Path;

/// The models whose curves the noise is recovered from.
pub const SOURCES: [ControllerKind; 3] = [
    ControllerKind::Ahsmc,
    ControllerKind::Chsmc,
    ControllerKind::Ihsmc,
];
/// Refinement passes after the first guess.
pub const ITERATIONS: usize = 4;
/// (true, estimated) curves the noise is read from, and their state index.
const KEYS: [(&str, &str); 3] = [("xuav", "xhuav"), ("yuav", "yhuav"), ("zuav", "zhuav")];
const STATE: [usize; 3] = [idx::X, idx::Y, idx::Z];

#[derive(Clone, Debug, PartialEq)]
pub struct RecoveredNoise {
    /// Noise of steps 0 .. N-2 (the last published sample has no successor).
    pub samples: Vec<f64>,
    /// RMS difference between the published and the re-simulated estimation
    /// errors of [`SOURCES`] (mean over their positions) after the last pass.
    pub residual: f64,
}

#[derive(Debug, thiserror::Error)]
pub enum RecoveryError {
    #[error(transparent)]
    Published(#[from] PublishedError),
    #[error(transparent)]
    Config(#[from] ConfigError),
}

/// `Ok(None)` when `dir` lacks the true and estimated position curves of
/// the source models. `paper` is the (unresolved) paper-preset configuration.
pub fn recover(
    dir: &Path,
    scenario: &ReferenceSource,
    paper: &Config,
) -> Result<Option<RecoveredNoise>, RecoveryError> {
    // Each figure's file once: (true, estimated) curves per position.
    let mut files = Vec::new();
    for (truth, estimate) in KEYS {
        let (Some(t), Some(e)) = (
            PublishedCurves::load(dir, scenario.name(), truth)?,
            PublishedCurves::load(dir, scenario.name(), estimate)?,
        ) else {
            return Ok(None);
        };
        files.push((t, e));
    }
    // errors[s][j][k]: published estimation error of source s, position j,
    // step k (the estimate appears one sample later in the published logs).
    let mut errors = Vec::new();
    for kind in SOURCES {
        let mut per_axis = Vec::new();
        for (t, e) in &files {
            let (Some(t), Some(e)) = (t.methods.get(kind.label()), e.methods.get(kind.label()))
            else {
                return Ok(None);
            };
            let n = t.len().min(e.len());
            per_axis.push(
                (0..n.saturating_sub(1))
                    .map(|k| e[k + 1] - t[k])
                    .collect::<Vec<_>>(),
            );
        }
        errors.push(per_axis);
    }
    let n = errors.iter().flatten().map(Vec::len).min().unwrap_or(0);
    if n == 0 {
        return Ok(None);
    }
    let count = (SOURCES.len() * KEYS.len()) as f64;
    let mut samples: Vec<f64> = (0..n)
        .map(|k| errors.iter().flatten().map(|e| e[k]).sum::<f64>() / count)
        .collect();
    let configs = SOURCES
        .iter()
        .map(|&k| paper.resolve(k, scenario.name()))
        .collect::<Result<Vec<_>, _>>()?;
    let mut residual = f64::NAN;
    for pass in 0..=ITERATIONS {
        let mut r = vec![0.0; n];
        for (s, (kind, cfg)) in SOURCES.iter().zip(&configs).enumerate() {
            let run = run_spec(
                &spec_for(cfg, scenario, *kind)
                    .seed(0)
                    .noise_replay(Some(&samples)),
                Log::Keep,
            );
            for (k, row) in run.rows.iter().enumerate().take(n) {
                for (j, &i) in STATE.iter().enumerate() {
                    r[k] += (errors[s][j][k] - (row.x_hat[i] - row.x[i])) / count;
                }
            }
        }
        residual = (r.iter().map(|v| v * v).sum::<f64>() / n as f64).sqrt();
        if pass < ITERATIONS {
            for (v, d) in samples.iter_mut().zip(&r) {
                *v += d;
            }
        }
    }
    Ok(Some(RecoveredNoise { samples, residual }))
}

/// Runs of all five controllers with the published noise recovered from
/// `dir` (one run each, in the form [`crate::reproduce::compare`] takes);
/// `Ok(None)` when `dir` lacks the curves the noise is recovered from.
#[allow(clippy::type_complexity)]
pub fn replayed_runs(
    dir: &Path,
    scenario: &ReferenceSource,
    paper: &Config,
) -> Result<Option<(RecoveredNoise, Vec<(ControllerKind, Vec<RunResult>)>)>, RecoveryError> {
    let Some(noise) = recover(dir, scenario, paper)? else {
        return Ok(None);
    };
    let mut runs = Vec::new();
    for k in ControllerKind::defaults(false) {
        let c = paper.resolve(k, scenario.name())?;
        let spec = spec_for(&c, scenario, k)
            .seed(0)
            .noise_replay(Some(&noise.samples));
        runs.push((k, vec![run_spec(&spec, Log::Keep)]));
    }
    Ok(Some((noise, runs)))
}
