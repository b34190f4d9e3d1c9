//! The non-flight tabs' data: the leaderboard's floor, fault-suite tables
//! and Monte Carlo histograms, read from the files the batch commands write.

use crate::ReportError;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;

/// The set point's physical floor (hsmc_studies::floor): the leaderboard
/// draws it under the set point's intervals.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
pub struct Floor {
    /// Per axis x, y, z (m), each axis alone.
    pub axis: [f64; 3],
    /// Position RMSE, thrust shared (m).
    pub position: f64,
}

impl From<&hsmc_studies::floor::SetpointFloor> for Floor {
    fn from(f: &hsmc_studies::floor::SetpointFloor) -> Self {
        Self {
            axis: f.axis,
            position: f.position,
        }
    }
}

/// What the page shows of one row of `faults_{scenario}.csv` (a value
/// that is not finite as `null`).
#[derive(Serialize, Clone, Debug)]
pub struct FaultCell {
    pub fault: String,
    pub severity: String,
    pub controller: String,
    pub seeds: u32,
    pub held: f64,
    pub degraded: f64,
    pub lost: f64,
    pub diverged: f64,
    pub median_rmse: Option<f64>,
    pub median_rmse_fault_free: Option<f64>,
    pub not_applicable: Option<String>,
}

/// One scenario's fault suite.
#[derive(Serialize, Clone, Debug)]
pub struct FaultSuite {
    pub scenario: String,
    pub cells: Vec<FaultCell>,
}

/// An input file the page cannot use, naming it.
pub(super) fn input_error(path: &Path, msg: impl std::fmt::Display) -> ReportError {
    ReportError::Input {
        path: path.to_path_buf(),
        msg: msg.to_string(),
    }
}

fn read(path: &Path) -> Result<Vec<u8>, ReportError> {
    hsmc_sim::files::read_capped(path).map_err(|e| input_error(path, e))
}

/// Reads a `faults_{scenario}.csv` written by `hsmc faults`, with the
/// fault suite's own reader (`hsmc_studies::suite_batch::read_csv`).
pub fn read_fault_suite(path: &Path) -> Result<FaultSuite, ReportError> {
    let bytes = read(path)?;
    let cells = hsmc_studies::suite_batch::read_csv(&bytes).map_err(|e| input_error(path, e))?;
    let Some(last) = cells.last() else {
        return Err(input_error(path, "no rows"));
    };
    let finite = |v: f64| v.is_finite().then_some(v);
    Ok(FaultSuite {
        scenario: last.scenario.clone(),
        cells: cells
            .iter()
            .map(|c| FaultCell {
                fault: c.fault.clone(),
                severity: c.severity.clone(),
                controller: c.controller.clone(),
                seeds: c.seeds as u32,
                held: c.held,
                degraded: c.degraded,
                lost: c.lost,
                diverged: c.diverged,
                median_rmse: finite(c.median_rmse),
                median_rmse_fault_free: finite(c.median_rmse_fault_free),
                not_applicable: c.not_applicable.clone(),
            })
            .collect(),
    })
}

/// One metric's histogram, controllers overlaid on shared bins.
#[derive(Serialize, Clone, Debug)]
pub struct Histogram {
    pub metric: String,
    /// Bin edges (one more than the counts).
    pub edges: Vec<f64>,
    /// Runs per bin, by controller.
    pub counts: BTreeMap<String, Vec<u32>>,
}

/// One Monte Carlo CSV's histograms.
#[derive(Serialize, Clone, Debug)]
pub struct HistogramGroup {
    pub title: String,
    /// Runs and diverged runs, by controller.
    pub runs: BTreeMap<String, (usize, usize)>,
    pub histograms: Vec<Histogram>,
}

/// The first columns of a `hsmc montecarlo` CSV.
pub const MONTECARLO_HEAD: &str = "scenario,controller,preset,base_seed";

/// Bins for `n` values: the square-root rule, kept between 10 and 40.
fn bins_for(n: usize) -> usize {
    ((n as f64).sqrt().round() as usize).clamp(10, 40)
}

/// Equal bins over the finite values' range; a value on the top edge goes
/// in the last bin.
pub fn histogram(values: &BTreeMap<String, Vec<f64>>, metric: &str) -> Option<Histogram> {
    let finite = || values.values().flatten().copied().filter(|v| v.is_finite());
    let lo = finite().fold(f64::INFINITY, f64::min);
    let hi = finite().fold(f64::NEG_INFINITY, f64::max);
    if !lo.is_finite() || hi <= lo {
        return None;
    }
    let bins = bins_for(finite().count());
    let w = (hi - lo) / bins as f64;
    let edges = (0..=bins).map(|i| lo + w * i as f64).collect();
    let counts = values
        .iter()
        .map(|(c, vs)| {
            let mut n = vec![0u32; bins];
            for v in vs.iter().filter(|v| v.is_finite()) {
                n[(((v - lo) / w) as usize).min(bins - 1)] += 1;
            }
            (c.clone(), n)
        })
        .collect();
    Some(Histogram {
        metric: metric.into(),
        edges,
        counts,
    })
}

/// Reads `hsmc montecarlo` CSVs (one per controller, or shards): per
/// scenario, a histogram of every metric that varies between runs, the
/// controllers overlaid on shared bins.
pub fn read_montecarlo(paths: &[std::path::PathBuf]) -> Result<Vec<HistogramGroup>, ReportError> {
    use hsmc_sim::montecarlo::{read_csv, METRICS};
    // Per scenario: metric -> controller -> values, and the runs.
    type Values = BTreeMap<&'static str, BTreeMap<String, Vec<f64>>>;
    type Batch = (Values, BTreeMap<String, (usize, usize)>);
    let mut by_scenario: BTreeMap<String, Batch> = BTreeMap::new();
    let mut names = Vec::new();
    for path in paths {
        let rows = read_csv(path).map_err(|e| {
            let at = e.line.map_or(String::new(), |l| format!("line {l}: "));
            input_error(path, format!("{at}{}", e.msg))
        })?;
        for r in rows {
            let (values, runs) = by_scenario.entry(r.scenario.clone()).or_default();
            let e = runs.entry(r.controller.clone()).or_default();
            e.0 += 1;
            e.1 += usize::from(r.diverged);
            for (metric, _, get) in METRICS {
                values
                    .entry(metric)
                    .or_default()
                    .entry(r.controller.clone())
                    .or_default()
                    .push(get(&r).unwrap_or(f64::NAN));
            }
        }
        names.push(
            path.file_name()
                .map_or(String::new(), |f| f.to_string_lossy().into_owned()),
        );
    }
    Ok(by_scenario
        .into_iter()
        .map(|(scenario, (values, runs))| HistogramGroup {
            title: format!("{scenario} ({})", names.join(", ")),
            runs,
            histograms: METRICS
                .iter()
                .filter_map(|(m, unit, _)| {
                    let mut h = histogram(&values[m], m)?;
                    h.metric = format!("{m} ({unit})");
                    Some(h)
                })
                .collect(),
        })
        .collect())
}

/// One `hsmc tune` run: its convergence and the TOML it wrote.
#[derive(Serialize, Clone, Debug)]
pub struct TuningRun {
    pub title: String,
    /// Cost of every evaluation, in order (null where not finite).
    pub cost: Vec<Option<f64>>,
    /// The tuned gains' TOML (with its header: the command, before and
    /// after), if it lies beside the convergence file.
    pub toml: Option<String>,
}

/// Reads `{stem}.convergence.csv` (and `{stem}.toml` beside it).
pub fn read_tuning(path: &Path, toml: Option<&Path>) -> Result<TuningRun, ReportError> {
    let bytes = read(path)?;
    let mut rdr = csv::Reader::from_reader(bytes.as_slice());
    let mut cost = Vec::new();
    for (n, rec) in rdr.records().enumerate() {
        let rec = rec.map_err(|e| input_error(path, format!("line {}: {e}", n + 2)))?;
        let c: f64 = rec
            .get(1)
            .unwrap_or("")
            .trim()
            .parse()
            .map_err(|_| input_error(path, format!("line {}: cost is not a number", n + 2)))?;
        cost.push(c.is_finite().then_some(c));
    }
    let toml = match toml {
        Some(t) => Some(String::from_utf8(read(t)?).map_err(|e| input_error(t, e))?),
        None => None,
    };
    let name = path
        .file_name()
        .map_or(String::new(), |f| f.to_string_lossy().into_owned());
    Ok(TuningRun {
        title: name,
        cost,
        toml,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn histograms_share_bins_and_count_every_finite_run() {
        let mut v = BTreeMap::new();
        v.insert("a".to_string(), vec![0.0, 1.0, 1.0, f64::NAN]);
        v.insert("b".to_string(), vec![0.5; 97]);
        let h = histogram(&v, "rmse_x").unwrap();
        assert_eq!(h.edges.len(), 11);
        assert_eq!((h.edges[0], h.edges[10]), (0.0, 1.0));
        assert_eq!(h.counts["a"].iter().sum::<u32>(), 3);
        assert_eq!(h.counts["a"][9], 2, "the top edge is in the last bin");
        assert_eq!(h.counts["b"][5], 97);
        let mut flat = BTreeMap::new();
        flat.insert("a".to_string(), vec![2.0; 5]);
        assert!(histogram(&flat, "mass").is_none(), "nothing varies");
    }

    /// Bins by hand: 10 values 1..=10 (the square-root rule's 3 kept at its
    /// floor of 10) give ten bins of 0.9 from 1 to 10, one value each, the
    /// top one in the last bin; two controllers share them.
    #[test]
    fn histogram_bins_by_hand() {
        let mut v = BTreeMap::new();
        v.insert("a".to_string(), (1..=10).map(f64::from).collect::<Vec<_>>());
        v.insert("b".to_string(), vec![5.5, f64::NAN, 10.0]);
        let h = histogram(&v, "rmse_x").unwrap();
        assert_eq!(h.edges.len(), 11);
        assert!(
            (h.edges[1] - 1.9).abs() < 1e-12 && (h.edges[10] - 10.0).abs() < 1e-12,
            "{:?}",
            h.edges
        );
        let counts: BTreeMap<_, _> = h.counts.into_iter().collect();
        assert_eq!(counts["a"], vec![1; 10]);
        assert_eq!(counts["b"], vec![0, 0, 0, 0, 0, 1, 0, 0, 0, 1]);
        let flat = BTreeMap::from([("a".to_string(), vec![2.0, 2.0])]);
        assert!(histogram(&flat, "rmse_x").is_none());
    }
}
