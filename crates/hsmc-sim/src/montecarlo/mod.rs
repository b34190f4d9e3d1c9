//! Monte Carlo batches: N seeded runs in parallel (rayon), each summarized
//! on the fly (no per-step log, so memory does not grow with run length).
//!
//! Run `i` of a batch with base seed `b` uses seed `b + i`, so any run can be
//! repeated alone with `hsmc run --seed <b + i>` (with the same `--perturb`).

pub mod partial;

use crate::batch::{stream, Batch, RunFold};
use crate::config::Config;
use crate::metrics::TrackingSums;
pub use crate::perturb::{PerturbError, Perturbation};
use crate::runner::spec_for;
use crate::sim::LogRow;
use crate::user_reference::ReferenceSource;
use hsmc_core::controllers::ControllerKind;
use hsmc_core::params::VehicleParams;
use serde::Serialize;

/// What identifies a batch: rows of different batches must not be merged.
#[derive(Clone, Debug, Default, Serialize, serde::Deserialize, PartialEq)]
pub struct BatchId {
    pub scenario: String,
    pub controller: String,
    pub preset: String,
    pub base_seed: u64,
    /// Runs in the whole batch (all shards).
    pub batch_runs: usize,
    /// The `--perturb` half-widths (empty: none).
    pub perturb: String,
    /// [`config_digest`] of the resolved configuration (empty in files
    /// written before it was recorded).
    pub config: String,
}

impl BatchId {
    /// The fields where `other` differs from this batch, as
    /// `name: this vs other` (empty if none).
    pub fn differences(&self, other: &BatchId) -> String {
        let pairs = [
            ("scenario", self.scenario.clone(), other.scenario.clone()),
            (
                "controller",
                self.controller.clone(),
                other.controller.clone(),
            ),
            ("preset", self.preset.clone(), other.preset.clone()),
            (
                "base_seed",
                self.base_seed.to_string(),
                other.base_seed.to_string(),
            ),
            (
                "batch_runs",
                self.batch_runs.to_string(),
                other.batch_runs.to_string(),
            ),
            ("perturb", self.perturb.clone(), other.perturb.clone()),
            ("config", self.config.clone(), other.config.clone()),
        ];
        pairs
            .iter()
            .filter(|(_, a, b)| a != b)
            .map(|(n, a, b)| format!("{n} '{a}' vs '{b}'"))
            .collect::<Vec<_>>()
            .join(", ")
    }
}

/// A digest of a resolved configuration (FNV-1a 64 of its TOML, in hex):
/// rows of batches flown with different configurations differ in it.
pub fn config_digest(cfg: &crate::Config) -> String {
    let text = toml::to_string(cfg).unwrap_or_default();
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in text.bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    format!("{h:016x}")
}

/// Summary of one run, accumulated step by step.
#[derive(Clone, Debug, Serialize, serde::Deserialize, PartialEq)]
pub struct RunSummary {
    pub scenario: String,
    pub controller: String,
    pub preset: String,
    pub base_seed: u64,
    pub batch_runs: usize,
    pub perturb: String,
    #[serde(default)]
    pub config: String,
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
    /// The plant this run flew (the perturbation drawn).
    pub mass: f64,
    pub ixx: f64,
    pub iyy: f64,
    pub izz: f64,
    pub drag_x: f64,
    pub drag_y: f64,
    pub drag_z: f64,
}

impl RunSummary {
    /// This row's batch.
    pub fn batch(&self) -> BatchId {
        BatchId {
            scenario: self.scenario.clone(),
            controller: self.controller.clone(),
            preset: self.preset.clone(),
            base_seed: self.base_seed,
            batch_runs: self.batch_runs,
            perturb: self.perturb.clone(),
            config: self.config.clone(),
        }
    }
}

/// A column of [`RunSummary`] that measures the run: its name, its unit
/// and its value (None: empty in the CSV).
pub type Metric = (&'static str, &'static str, fn(&RunSummary) -> Option<f64>);

/// The measures of a run, in the CSV's column order: its errors, its
/// divergence time and the plant it flew. What a report draws the
/// distribution of; the other columns name the batch and the run.
pub const METRICS: [Metric; 17] = [
    ("rmse_x", "m", |r| Some(r.rmse_x)),
    ("rmse_y", "m", |r| Some(r.rmse_y)),
    ("rmse_z", "m", |r| Some(r.rmse_z)),
    ("rmse_psi", "rad", |r| Some(r.rmse_psi)),
    ("final_x", "m", |r| Some(r.final_x)),
    ("final_y", "m", |r| Some(r.final_y)),
    ("final_z", "m", |r| Some(r.final_z)),
    ("final_psi", "rad", |r| Some(r.final_psi)),
    ("max_abs_s", "m/s", |r| r.max_abs_s),
    ("diverged_at", "s", |r| r.diverged_at),
    ("mass", "kg", |r| Some(r.mass)),
    ("ixx", "kg·m²", |r| Some(r.ixx)),
    ("iyy", "kg·m²", |r| Some(r.iyy)),
    ("izz", "kg·m²", |r| Some(r.izz)),
    ("drag_x", "N·s/m", |r| Some(r.drag_x)),
    ("drag_y", "N·s/m", |r| Some(r.drag_y)),
    ("drag_z", "N·s/m", |r| Some(r.drag_z)),
];

/// One run of a batch: its index, seed and plant (None: the nominal
/// vehicle).
#[derive(Clone, Copy, Debug)]
pub struct Member {
    pub index: usize,
    pub seed: u64,
    pub plant: Option<VehicleParams>,
}

/// The batch of `runs` runs of `kind` whose run `i` is `member(i)`, each
/// folded into its summary: Monte Carlo, the fault suite and the
/// re-simulation of the published model.
pub fn summary_batch<'a>(
    cfg: &'a Config,
    reference: &'a ReferenceSource,
    kind: ControllerKind,
    runs: usize,
    member: impl Fn(usize) -> Member + Sync + Copy + 'a,
) -> Batch<
    impl Fn(usize) -> crate::sim::RunSpec<'a, ReferenceSource> + Sync,
    impl Fn(usize) -> SummaryFold<'a> + Sync,
> {
    Batch {
        runs,
        spec: move |i: usize| {
            let m = member(i);
            spec_for(cfg, reference, kind).seed(m.seed).plant(m.plant)
        },
        fold: move |i: usize| SummaryFold::new(cfg, reference, kind, member(i)),
    }
}

/// A run's summary, folded row by row.
pub struct SummaryFold<'a> {
    cfg: &'a Config,
    reference: &'a ReferenceSource,
    kind: ControllerKind,
    member: Member,
    tracking: TrackingSums,
    /// max |S| of the top surface (None: the controller reports none).
    max_s: Option<f64>,
}

impl<'a> SummaryFold<'a> {
    pub fn new(
        cfg: &'a Config,
        reference: &'a ReferenceSource,
        kind: ControllerKind,
        member: Member,
    ) -> Self {
        Self {
            cfg,
            reference,
            kind,
            member,
            tracking: TrackingSums::default(),
            max_s: None,
        }
    }
}

impl RunFold for SummaryFold<'_> {
    type Out = RunSummary;
    fn push(&mut self, r: &LogRow) {
        self.tracking.push(r);
        if let Some(s) = r.s_top {
            self.max_s = Some(self.max_s.map_or(s.abs(), |m| m.max(s.abs())));
        }
    }
    fn finish(self, res: Result<(), crate::sim::Divergence>) -> RunSummary {
        let (m, rm, last) = (&self.member, self.tracking.rmse(), self.tracking.last);
        let p = m.plant.unwrap_or_else(|| self.cfg.plant_vehicle());
        RunSummary {
            scenario: self.reference.name().to_string(),
            controller: self.kind.name().to_string(),
            preset: String::new(),
            base_seed: m.seed.wrapping_sub(m.index as u64),
            batch_runs: 0,
            perturb: String::new(),
            config: String::new(),
            index: m.index,
            seed: m.seed,
            rmse_x: rm[0],
            rmse_y: rm[1],
            rmse_z: rm[2],
            rmse_psi: rm[3],
            final_x: last[0],
            final_y: last[1],
            final_z: last[2],
            final_psi: last[3],
            max_abs_s: self.max_s,
            diverged: res.is_err(),
            diverged_at: res.as_ref().err().map(|d| d.t),
            mass: p.mass,
            ixx: p.inertia[0],
            iyy: p.inertia[1],
            izz: p.inertia[2],
            drag_x: p.drag[0],
            drag_y: p.drag[1],
            drag_z: p.drag[2],
        }
    }
}

/// Most runs one process flies (a batch, or one shard of it). Every run's
/// summary is held in memory for the distributions and the sorted CSV
/// (the memory model in docs/robustness.md), so this many fit in a few GB.
pub const MAX_RUNS: usize = 10_000_000;

/// Most runs in a whole batch, all shards together.
pub const MAX_BATCH_RUNS: usize = 1_000_000_000;

/// The last seed of a batch of `runs` from `seed`: `None` past the largest
/// seed (seeds never wrap around to 0).
pub fn last_seed(seed: u64, runs: usize) -> Option<u64> {
    seed.checked_add(runs.saturating_sub(1) as u64)
}

/// The index range of shard `i` (1-based) of `k` over `n` runs.
pub fn shard_range(n: usize, i: usize, k: usize) -> std::ops::Range<usize> {
    // In u128: (i - 1) * n overflows usize for very large batches.
    let at = |j: usize| (j as u128 * n as u128 / k.max(1) as u128) as usize;
    at(i.saturating_sub(1))..at(i)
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
    let rows = std::sync::Mutex::new(Vec::new());
    let indices: Vec<usize> = range.collect();
    run_indices(cfg, reference, kind, base_seed, &indices, perturb, &|r| {
        rows.lock().unwrap_or_else(|e| e.into_inner()).push(r);
        tick();
    });
    let mut rows = rows.into_inner().unwrap_or_else(|e| e.into_inner());
    rows.sort_by_key(|r| r.index);
    rows
}

/// Runs the batch members `indices` in parallel, handing each summary to
/// `sink` as it finishes (in completion order, from the worker threads).
pub fn run_indices(
    cfg: &Config,
    reference: &ReferenceSource,
    kind: ControllerKind,
    base_seed: u64,
    indices: &[usize],
    perturb: &Perturbation,
    sink: &(dyn Fn(RunSummary) + Sync),
) {
    let member = |j: usize| {
        let index = indices[j];
        let seed = base_seed.wrapping_add(index as u64);
        let plant = (!perturb.is_none()).then(|| perturb.plant(&cfg.plant_vehicle(), seed));
        Member { index, seed, plant }
    };
    let batch = summary_batch(cfg, reference, kind, indices.len(), member);
    stream(batch, &|_, r| sink(r));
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

/// Per-metric statistics of the summaries that finished (a diverged run's
/// metrics cover only its steps before the divergence, so they are left
/// out); final errors by absolute value.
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
                .filter(|r| !r.diverged)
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
#[error("{file}{}: {msg}", line.map_or(String::new(), |l| format!(" line {l}")))]
pub struct SummaryReadError {
    pub file: String,
    pub line: Option<usize>,
    pub msg: String,
}

/// Reads summaries written by [`write_csv`] (for merging shards and for
/// `--resume`): every row of one batch, the metrics of finished runs finite.
/// An empty or header-only file is an error unless `allow_empty`.
pub fn read_csv(path: &std::path::Path) -> Result<Vec<RunSummary>, SummaryReadError> {
    read_csv_rows(path, false)
}

pub fn read_csv_rows(
    path: &std::path::Path,
    allow_empty: bool,
) -> Result<Vec<RunSummary>, SummaryReadError> {
    let err = |line, msg: String| SummaryReadError {
        file: path.display().to_string(),
        line,
        msg,
    };
    // Streamed: a file of 10⁷ rows is about 2 GB, beyond the whole-file
    // input cap; the rows are capped instead.
    let input = crate::files::open_lines(path).map_err(|e| err(None, e.to_string()))?;
    let mut rdr = csv::Reader::from_reader(input);
    // A read error in the header would otherwise end the rows quietly.
    rdr.byte_headers()
        .map_err(|e| err(Some(1), e.to_string()))?;
    let mut rows: Vec<RunSummary> = Vec::new();
    for (n, r) in rdr.deserialize::<RunSummary>().enumerate() {
        let line = Some(n + 2);
        if n >= MAX_RUNS {
            return Err(err(
                line,
                format!("more than {MAX_RUNS} rows, the cap of runs one process holds"),
            ));
        }
        let r = r.map_err(|e| err(line, e.to_string()))?;
        if let Some(first) = rows.first() {
            if r.batch() != first.batch() {
                return Err(err(
                    line,
                    format!(
                        "a row of another batch than the first row's ({})",
                        first.batch().differences(&r.batch())
                    ),
                ));
            }
        }
        let metrics = [
            r.rmse_x,
            r.rmse_y,
            r.rmse_z,
            r.rmse_psi,
            r.final_x,
            r.final_y,
            r.final_z,
            r.final_psi,
        ];
        if !r.diverged && metrics.iter().any(|v| !v.is_finite()) {
            return Err(err(line, "a finished run with a non-finite metric".into()));
        }
        if r.batch_runs > 0 && r.index >= r.batch_runs {
            return Err(err(
                line,
                format!(
                    "index {} outside the batch of {} runs",
                    r.index, r.batch_runs
                ),
            ));
        }
        rows.push(r);
    }
    if rows.is_empty() && !allow_empty {
        return Err(err(None, "no runs (empty or header only)".into()));
    }
    Ok(rows)
}

#[cfg(test)]
mod metric_tests {
    use super::*;

    /// Each metric is the CSV column of its name, in the CSV's order, with
    /// its unit: a row of distinct values written and read back gives each
    /// metric its own column's value.
    #[test]
    fn each_metric_is_its_column_with_its_unit() {
        let r = RunSummary {
            scenario: "square".into(),
            controller: "pid".into(),
            preset: "default".into(),
            base_seed: 1,
            batch_runs: 1,
            perturb: String::new(),
            config: String::new(),
            index: 0,
            seed: 1,
            rmse_x: 1.0,
            rmse_y: 2.0,
            rmse_z: 3.0,
            rmse_psi: 4.0,
            final_x: 5.0,
            final_y: 6.0,
            final_z: 7.0,
            final_psi: 8.0,
            max_abs_s: Some(9.0),
            diverged: true,
            diverged_at: Some(10.0),
            mass: 11.0,
            ixx: 12.0,
            iyy: 13.0,
            izz: 14.0,
            drag_x: 15.0,
            drag_y: 16.0,
            drag_z: 17.0,
        };
        let mut csv = Vec::new();
        write_csv(&mut csv, std::slice::from_ref(&r)).unwrap();
        let text = String::from_utf8(csv).unwrap();
        let mut lines = text.lines();
        let header: Vec<&str> = lines.next().unwrap().split(',').collect();
        let values: Vec<&str> = lines.next().unwrap().split(',').collect();
        let mut last = 0;
        for (k, (name, _, get)) in METRICS.iter().enumerate() {
            let col = header.iter().position(|h| h == name).unwrap();
            assert!(col > last || k == 0, "{name} out of the CSV's order");
            last = col;
            assert_eq!(get(&r), Some(values[col].parse().unwrap()), "{name}");
            assert_eq!(get(&r), Some((k + 1) as f64), "{name}");
        }
        let units: Vec<&str> = METRICS.iter().map(|m| m.1).collect();
        assert_eq!(
            units,
            [
                "m", "m", "m", "rad", "m", "m", "m", "rad", "m/s", "s", "kg", "kg·m²", "kg·m²",
                "kg·m²", "N·s/m", "N·s/m", "N·s/m"
            ]
        );
    }
}
