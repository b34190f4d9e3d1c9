//! Monte Carlo batches: N seeded runs in parallel (rayon), each summarized
//! on the fly (no per-step log, so memory does not grow with run length).
//!
//! Run `i` of a batch with base seed `b` uses seed `b + i`, so any run can be
//! repeated alone with `hsmc run --seed <b + i>` (with the same `--perturb`).

use crate::config::Config;
use crate::noise::stream;
use crate::runner::spec_for;
use crate::sim::{simulate, LogRow};
use crate::user_reference::ReferenceSource;
use hsmc_core::controllers::ControllerKind;
use hsmc_core::idx;
use hsmc_core::math::wrap_angle;
use hsmc_core::params::VehicleParams;
use rand::Rng;
use rayon::prelude::*;
use serde::Serialize;

const PERTURB_STREAM: u64 = 4;

/// A `--perturb` value that does not parse.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum PerturbError {
    #[error("'{0}' is not name=fraction")]
    NotNameValue(String),
    #[error("'{0}' is not a number")]
    NotANumber(String),
    #[error("{0}={1}: the fraction must be in [0, 1)")]
    OutOfRange(String, f64),
    #[error("unknown parameter '{0}' (mass, inertia, drag)")]
    UnknownParameter(String),
}

/// Relative half-widths of the uniform plant-parameter perturbation.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Perturbation {
    pub mass: f64,
    pub inertia: f64,
    pub drag: f64,
}

impl Perturbation {
    /// Parses `mass=0.2,inertia=0.3,drag=0.5` (any subset).
    pub fn parse(s: &str) -> Result<Self, PerturbError> {
        let mut p = Perturbation::default();
        for part in s.split(',').filter(|x| !x.trim().is_empty()) {
            let (k, v) = part
                .split_once('=')
                .ok_or_else(|| PerturbError::NotNameValue(part.to_string()))?;
            let v: f64 = v
                .trim()
                .parse()
                .map_err(|_| PerturbError::NotANumber(v.to_string()))?;
            if !(0.0..1.0).contains(&v) {
                return Err(PerturbError::OutOfRange(k.to_string(), v));
            }
            match k.trim() {
                "mass" => p.mass = v,
                "inertia" => p.inertia = v,
                "drag" => p.drag = v,
                other => return Err(PerturbError::UnknownParameter(other.to_string())),
            }
        }
        Ok(p)
    }

    pub fn is_none(&self) -> bool {
        *self == Perturbation::default()
    }

    /// The plant of the run with `seed`: each parameter scaled by an
    /// independent U(1 - f, 1 + f) drawn from the seed's own stream.
    pub fn plant(&self, nominal: &VehicleParams, seed: u64) -> VehicleParams {
        let mut rng = stream(seed, PERTURB_STREAM);
        let mut u = |f: f64| {
            if f > 0.0 {
                1.0 + rng.random_range(-f..f)
            } else {
                1.0
            }
        };
        let mut p = *nominal;
        p.mass *= u(self.mass);
        for i in 0..3 {
            p.inertia[i] *= u(self.inertia);
        }
        for i in 0..3 {
            p.drag[i] *= u(self.drag);
        }
        p
    }
}

/// Summary of one run, accumulated step by step.
#[derive(Clone, Debug, Serialize, serde::Deserialize, PartialEq)]
pub struct RunSummary {
    pub index: usize,
    pub seed: u64,
    pub rmse_x: f64,
    pub rmse_y: f64,
    pub rmse_z: f64,
    pub rmse_psi: f64,
    pub final_x: f64,
    pub final_y: f64,
    pub final_z: f64,
    pub final_psi: f64,
    /// max |S| of the top surface (empty for the baselines).
    pub max_abs_s: Option<f64>,
    pub diverged: bool,
    /// Time of the divergence (empty if none).
    pub diverged_at: Option<f64>,
    pub mass: f64,
}

/// Streaming accumulator of the tracking errors.
#[derive(Default)]
struct Running {
    n: usize,
    sq: [f64; 4],
    last: [f64; 4],
    /// max |S| of the top surface (None: the controller reports none).
    max_s: Option<f64>,
}

impl Running {
    fn push(&mut self, r: &LogRow) {
        let st = [idx::X, idx::Y, idx::Z, idx::PSI];
        for a in 0..4 {
            let mut e = r.x[st[a]] - r.reference.pos[a];
            if a == 3 {
                e = wrap_angle(e);
            }
            self.sq[a] += e * e;
            self.last[a] = e;
        }
        if let Some(s) = r.s_top {
            self.max_s = Some(self.max_s.map_or(s.abs(), |m| m.max(s.abs())));
        }
        self.n += 1;
    }
}

/// Runs one member of a batch.
pub fn run_one(
    cfg: &Config,
    reference: &ReferenceSource,
    kind: ControllerKind,
    index: usize,
    seed: u64,
    perturb: &Perturbation,
) -> RunSummary {
    let plant = (!perturb.is_none()).then(|| perturb.plant(&cfg.vehicle, seed));
    let spec = spec_for(cfg, reference, kind).seed(seed).plant(plant);
    let mut acc = Running::default();
    let res = simulate(&spec, &mut |r| acc.push(r));
    let n = acc.n.max(1) as f64;
    let rm = acc.sq.map(|s| (s / n).sqrt());
    RunSummary {
        index,
        seed,
        rmse_x: rm[0],
        rmse_y: rm[1],
        rmse_z: rm[2],
        rmse_psi: rm[3],
        final_x: acc.last[0],
        final_y: acc.last[1],
        final_z: acc.last[2],
        final_psi: acc.last[3],
        max_abs_s: acc.max_s,
        diverged: res.is_err(),
        diverged_at: res.err().map(|d| d.t),
        mass: plant.map_or(cfg.vehicle.mass, |p| p.mass),
    }
}

/// The index range of shard `i` (1-based) of `k` over `n` runs.
pub fn shard_range(n: usize, i: usize, k: usize) -> std::ops::Range<usize> {
    (i - 1) * n / k..i * n / k
}

/// Runs indices `range` of a batch in parallel; `tick` is called after each run.
#[allow(clippy::too_many_arguments)]
pub fn run_batch(
    cfg: &Config,
    reference: &ReferenceSource,
    kind: ControllerKind,
    base_seed: u64,
    range: std::ops::Range<usize>,
    perturb: &Perturbation,
    tick: &(dyn Fn() + Sync),
) -> Vec<RunSummary> {
    range
        .into_par_iter()
        .map(|i| {
            let r = run_one(
                cfg,
                reference,
                kind,
                i,
                base_seed.wrapping_add(i as u64),
                perturb,
            );
            tick();
            r
        })
        .collect()
}

/// Distribution of one metric over a batch (non-finite values skipped).
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Distribution {
    pub metric: String,
    pub mean: f64,
    pub std: f64,
    pub p5: f64,
    pub p50: f64,
    pub p95: f64,
    /// Largest value, and the seed that produced it.
    pub worst: f64,
    pub worst_seed: u64,
}

fn percentile(sorted: &[f64], p: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let pos = p * (sorted.len() - 1) as f64;
    let (lo, hi) = (pos.floor() as usize, pos.ceil() as usize);
    sorted[lo] + (sorted[hi] - sorted[lo]) * (pos - lo as f64)
}

/// Per-metric statistics of the summaries; final errors by absolute value.
pub fn distributions(rows: &[RunSummary]) -> Vec<Distribution> {
    type Get = fn(&RunSummary) -> f64;
    let metrics: [(&str, Get); 9] = [
        ("rmse_x", |r| r.rmse_x),
        ("rmse_y", |r| r.rmse_y),
        ("rmse_z", |r| r.rmse_z),
        ("rmse_psi", |r| r.rmse_psi),
        ("|final_x|", |r| r.final_x.abs()),
        ("|final_y|", |r| r.final_y.abs()),
        ("|final_z|", |r| r.final_z.abs()),
        ("|final_psi|", |r| r.final_psi.abs()),
        ("max_abs_s", |r| r.max_abs_s.unwrap_or(f64::NAN)),
    ];
    metrics
        .iter()
        .filter_map(|(name, get)| {
            let mut vals: Vec<(f64, u64)> = rows
                .iter()
                .map(|r| (get(r), r.seed))
                .filter(|v| v.0.is_finite())
                .collect();
            if vals.is_empty() {
                return None;
            }
            vals.sort_by(|a, b| a.0.total_cmp(&b.0));
            let xs: Vec<f64> = vals.iter().map(|v| v.0).collect();
            let n = xs.len() as f64;
            let mean = xs.iter().sum::<f64>() / n;
            let var = xs.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / (n - 1.0).max(1.0);
            let (worst, worst_seed) = *vals.last().expect("non-empty");
            Some(Distribution {
                metric: name.to_string(),
                mean,
                std: var.sqrt(),
                p5: percentile(&xs, 0.05),
                p50: percentile(&xs, 0.5),
                p95: percentile(&xs, 0.95),
                worst,
                worst_seed,
            })
        })
        .collect()
}

/// Writes the summaries as CSV (header + one row per run).
pub fn write_csv<W: std::io::Write>(w: W, rows: &[RunSummary]) -> Result<(), csv::Error> {
    let mut wr = csv::Writer::from_writer(w);
    for r in rows {
        wr.serialize(r)?;
    }
    wr.flush()?;
    Ok(())
}

/// A Monte Carlo CSV that cannot be read, naming the file (and line).
#[derive(Debug, thiserror::Error)]
#[error("{file}{}: {source}", line.map_or(String::new(), |l| format!(" line {l}")))]
pub struct SummaryReadError {
    pub file: String,
    pub line: Option<usize>,
    pub source: csv::Error,
}

/// Reads summaries written by [`write_csv`] (for merging shards).
pub fn read_csv(path: &std::path::Path) -> Result<Vec<RunSummary>, SummaryReadError> {
    let err = |line, source| SummaryReadError {
        file: path.display().to_string(),
        line,
        source,
    };
    let mut rdr = csv::Reader::from_path(path).map_err(|e| err(None, e))?;
    rdr.deserialize::<RunSummary>()
        .enumerate()
        .map(|(n, r)| r.map_err(|e| err(Some(n + 2), e)))
        .collect()
}
