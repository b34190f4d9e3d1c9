//! `hsmc reproduce`: the paper preset against the published curves.
//!
//! The noise realisation of the published runs cannot be matched, so a
//! deviation is judged against the spread the noise alone causes: the RMS
//! difference between our own runs with different seeds. A signal passes if
//! its RMS deviation from the published curve is at most
//! `NOISE_FACTOR × spread + floor` (floors below), i.e. if the published
//! curve is no further from ours than a few other noise draws would be.

use crate::published::{PublishedCurves, PublishedError};
use crate::signals::{by_key, REPRODUCED};
use hsmc_core::controllers::ControllerKind;
use hsmc_sim::runner::RunResult;
use hsmc_sim::LogRow;
use serde::Serialize;
use std::path::Path;

/// Seeds used for the noise spread (the first one is the compared run).
pub const SPREAD_SEEDS: [u64; 4] = [1, 2, 3, 4];
/// How many noise spreads a deviation may be.
pub const NOISE_FACTOR: f64 = 3.0;

/// Absolute floor of the tolerance per signal: the published CSVs carry six
/// significant digits, and a noise-free signal would otherwise get a zero
/// tolerance. 5 mm, 2 mrad, 0.05 N are below a pixel at the paper's scale.
pub fn floor_of(key: &str) -> f64 {
    match key {
        "psiuav" => 2e-3,
        "fzuav" => 0.05,
        _ => 5e-3,
    }
}

#[derive(Clone, Debug, Serialize)]
pub struct Deviation {
    pub controller: String,
    pub signal: String,
    /// RMS of (ours − published) over the common samples.
    pub rms: f64,
    /// max |ours − published|.
    pub max: f64,
    /// Largest RMS difference between our seeds (noise-only spread).
    pub noise_spread: f64,
    pub tolerance: f64,
    /// Samples compared and samples published (fewer compared: our run
    /// stopped early, which fails the check).
    pub samples: usize,
    pub published_samples: usize,
    pub pass: bool,
}

impl Deviation {
    /// `ok`, `exceeds`, or where our run stopped.
    pub fn status(&self) -> String {
        if self.pass {
            "ok".to_string()
        } else if self.samples < self.published_samples {
            format!(
                "stopped at sample {} of {}",
                self.samples, self.published_samples
            )
        } else {
            "exceeds".to_string()
        }
    }
}

fn rms_max(a: &[f64], b: &[f64]) -> (f64, f64) {
    let n = a.len().min(b.len());
    if n == 0 {
        return (f64::NAN, f64::NAN);
    }
    let (mut sq, mut mx) = (0.0, 0.0f64);
    for i in 0..n {
        let d = a[i] - b[i];
        sq += d * d;
        mx = mx.max(d.abs());
    }
    ((sq / n as f64).sqrt(), mx)
}

fn series(rows: &[LogRow], f: fn(&LogRow) -> f64) -> Vec<f64> {
    rows.iter().map(f).collect()
}

/// Compares `runs` (per controller: one run per [`SPREAD_SEEDS`] seed) with
/// the published curves in `dir`. Signals without a published file, or
/// controllers without a column, are skipped.
pub fn compare(
    dir: &Path,
    scenario: &str,
    runs: &[(ControllerKind, Vec<RunResult>)],
) -> Result<Vec<Deviation>, PublishedError> {
    let mut out = Vec::new();
    for key in REPRODUCED {
        let Some(published) = PublishedCurves::load(dir, scenario, key)? else {
            continue;
        };
        let sig = by_key(key).expect("reproduced signals are in SIGNALS");
        check_time_column(dir, scenario, key, &published, runs)?;
        for (kind, seeds) in runs {
            let Some(col) = published.methods.get(kind.label()) else {
                continue;
            };
            let ours = series(&seeds[0].rows, sig.value);
            let (rms, max) = rms_max(&ours, col);
            let spread = seeds[1..]
                .iter()
                .map(|r| rms_max(&series(&r.rows, sig.value), &ours).0)
                .fold(0.0, f64::max);
            let tolerance = NOISE_FACTOR * spread + floor_of(key);
            let samples = ours.len().min(col.len());
            let complete = samples == col.len() && seeds.iter().all(|r| r.divergence.is_none());
            out.push(Deviation {
                controller: kind.name().to_string(),
                signal: key.trim_end_matches("uav").to_string(),
                rms,
                max,
                noise_spread: spread,
                tolerance,
                samples,
                published_samples: col.len(),
                pass: complete && rms <= tolerance,
            });
        }
    }
    Ok(out)
}

/// The published time column must be the runs' own: the same step and
/// the whole scenario (`duration / ts + 1` samples).
fn check_time_column(
    dir: &Path,
    scenario: &str,
    key: &str,
    published: &PublishedCurves,
    runs: &[(ControllerKind, Vec<RunResult>)],
) -> Result<(), PublishedError> {
    let Some(run) = runs.first().and_then(|(_, r)| r.first()) else {
        return Ok(());
    };
    let err = |msg: String| PublishedError {
        file: crate::published::path_for(dir, scenario, key)
            .display()
            .to_string(),
        msg,
    };
    if run.rows.len() < 2 {
        return Ok(());
    }
    let ts = run.rows[1].t - run.rows[0].t;
    let want = (run.duration / ts).round() as usize + 1;
    let t = &published.t;
    let dt = if t.len() > 1 { t[1] - t[0] } else { f64::NAN };
    if dt.is_nan() || (dt - ts).abs() >= 1e-6 {
        return Err(err(format!(
            "time step {dt} s differs from the runs' simulation.ts = {ts} s"
        )));
    }
    if t.len() != want {
        return Err(err(format!(
            "{} samples, but the {scenario} scenario has {want} ({} s at {ts} s)",
            t.len(),
            run.duration
        )));
    }
    Ok(())
}

/// Markdown table of the deviations.
pub fn table(devs: &[Deviation]) -> String {
    markdown(devs, true)
}

/// Markdown table of deviations of runs with the replayed published noise
/// (one run per controller, so no spread; the tolerance is the floor).
pub fn replay_table(devs: &[Deviation]) -> String {
    markdown(devs, false)
}

fn markdown(devs: &[Deviation], with_spread: bool) -> String {
    let mut s = if with_spread {
        String::from("| controller | signal | RMS deviation | max deviation | noise spread (RMS) | tolerance | |\n|---|---|---|---|---|---|---|\n")
    } else {
        String::from("| controller | signal | RMS deviation | max deviation | floor | |\n|---|---|---|---|---|---|\n")
    };
    for d in devs {
        let spread = if with_spread {
            format!(" {:.4} |", d.noise_spread)
        } else {
            String::new()
        };
        let status = if d.pass {
            d.status()
        } else {
            format!("**{}**", d.status())
        };
        s.push_str(&format!(
            "| {} | {} | {:.4} | {:.4} |{spread} {:.4} | {status} |\n",
            d.controller, d.signal, d.rms, d.max, d.tolerance,
        ));
    }
    s
}
