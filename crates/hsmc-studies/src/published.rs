//! The paper's published tracking RMSE per method, scenario and axis: the
//! targets the tuned configurations are judged against.
//!
//! Scenario 1 from the published curves (`../shared/reference/scenario1`,
//! the RMSE of each method's curve against the published reference);
//! scenarios 2 and 3, whose curves the shared folder does not hold (the
//! authors' repository has their figures: docs/reproduce.md), from the
//! `paper` preset's re-simulation of the published model (which matches the
//! scenario-1 curves within 0.2 % on x, y, z), averaged over the held-out
//! seeds 100..=199. [`resimulate`] and [`from_curves`] recompute them; a test
//! checks the table against both.

use hsmc_core::controllers::ControllerKind;
use hsmc_core::reference::Scenario;
use hsmc_sim::batch;
use hsmc_sim::config::{Config, ConfigError};
use hsmc_sim::montecarlo::{summary_batch, Member};
use hsmc_sim::user_reference::ReferenceSource;

/// Seeds of the re-simulated scenarios 2 and 3 (the leaderboard's held-out
/// seeds).
pub const RESIMULATION_SEEDS: std::ops::RangeInclusive<u64> = 100..=199;

/// The five methods the paper published, by controller name: the
/// columns of [`PUBLISHED`].
const PUBLISHED_METHODS: [&str; 5] = ["ahsmc", "ihsmc", "chsmc", "pid", "sosmc"];

fn scenario_row(scenario: Scenario) -> Option<usize> {
    match scenario {
        Scenario::Setpoint => Some(0),
        Scenario::Trajectory => Some(1),
        Scenario::Square => Some(2),
        Scenario::Step | Scenario::FigureEight | Scenario::GustHover => None,
    }
}

/// Published RMSE [x, y, z (m), psi (rad)] of `kind` on `scenario`; `None`
/// for a controller or a scenario the paper did not publish.
pub fn published_rmse(scenario: Scenario, kind: ControllerKind) -> Option<[f64; 4]> {
    let k = PUBLISHED_METHODS.iter().position(|&m| m == kind.name())?;
    Some(PUBLISHED[scenario_row(scenario)?][k])
}

/// Rows: scenario 1, 2, 3; columns: AHSMC, IHSMC, CHSMC, PID, SO-SMC.
const PUBLISHED: [[[f64; 4]; 5]; 3] = [
    [
        [4.2171, 4.2201, 4.6207, 0.1755],
        [4.3088, 4.3358, 2.9958, 0.1776],
        [4.2752, 4.2895, 4.0828, 0.1803],
        [4.8988, 4.5011, 2.6791, 0.0894],
        [4.0005, 4.2752, 2.6742, 0.1803],
    ],
    [
        [0.5702, 0.5759, 0.0435, 0.0813],
        [0.5701, 0.5694, 0.0527, 0.0850],
        [0.5697, 0.5705, 0.0550, 0.0850],
        [0.5753, 0.5881, 0.1060, 0.0445],
        [0.3390, 0.8616, 0.0018, 0.0902],
    ],
    [
        [0.5939, 0.6020, 0.7501, 0.0461],
        [0.6109, 0.6231, 0.5146, 0.0524],
        [0.6076, 0.6178, 0.6785, 0.0523],
        [0.5696, 0.5788, 0.3650, 0.0240],
        [0.5942, 0.6204, 0.3928, 0.0508],
    ],
];

/// The target for a tuned configuration: at least 20 % below the
/// published RMSE on x and y, no worse on z and psi; `None` without
/// published values.
pub fn target_rmse(scenario: Scenario, kind: ControllerKind) -> Option<[f64; 4]> {
    let p = published_rmse(scenario, kind)?;
    Some([0.8 * p[0], 0.8 * p[1], p[2], p[3]])
}

/// The best of the five published methods per axis on `scenario` (None
/// for a scenario the paper does not have).
pub fn best_published(scenario: Scenario) -> Option<[f64; 4]> {
    let mut best = [f64::INFINITY; 4];
    for p in PUBLISHED[scenario_row(scenario)?] {
        for a in 0..4 {
            best[a] = best[a].min(p[a]);
        }
    }
    Some(best)
}

/// The per-axis scale of the real-vehicle scenarios' objectives (m, m, m,
/// rad), which have no published values: a tenth of the 1 m step, and
/// the same for the figure eight; 0.05 rad of yaw.
const REAL_VEHICLE_SCALE: [f64; 4] = [0.1, 0.1, 0.1, 0.05];

/// The median of the five published methods per axis on `scenario`: one
/// scale for every controller (the best would let SO-SMC-EKF's 1.8 mm z on
/// the trajectory dominate any sum).
/// On a real-vehicle scenario, [`REAL_VEHICLE_SCALE`].
pub fn median_published(scenario: Scenario) -> [f64; 4] {
    let Some(row) = scenario_row(scenario) else {
        return REAL_VEHICLE_SCALE;
    };
    let mut m = [0.0; 4];
    for (a, v) in m.iter_mut().enumerate() {
        let mut col: Vec<f64> = PUBLISHED[row].iter().map(|p| p[a]).collect();
        col.sort_by(f64::total_cmp);
        *v = col[col.len() / 2];
    }
    m
}

/// Why the published curves could not be read.
#[derive(Debug, thiserror::Error)]
pub enum CurvesError {
    #[error("cannot read {path}: {source}")]
    Read {
        path: std::path::PathBuf,
        source: std::io::Error,
    },
    #[error("{path}: no column {label}")]
    NoColumn {
        path: std::path::PathBuf,
        label: &'static str,
    },
}

/// RMSE [x, y, z, psi] of each method's published scenario-1 curves in
/// `dir` (`setpoint_<signal>uav.csv`, columns `t, Reference, <method>...`).
pub fn from_curves(dir: &std::path::Path, kind: ControllerKind) -> Result<[f64; 4], CurvesError> {
    let mut out = [0.0; 4];
    for (a, sig) in ["x", "y", "z", "psi"].iter().enumerate() {
        let path = dir.join(format!("setpoint_{sig}uav.csv"));
        let text = match std::fs::read_to_string(&path) {
            Ok(t) => t,
            Err(source) => return Err(CurvesError::Read { path, source }),
        };
        let mut lines = text.lines();
        let header: Vec<&str> = lines.next().unwrap_or_default().split(',').collect();
        let col = header
            .iter()
            .position(|h| *h == kind.label())
            .ok_or_else(|| CurvesError::NoColumn {
                path: path.clone(),
                label: kind.label(),
            })?;
        let (mut sq, mut n) = (0.0, 0usize);
        for l in lines {
            let v: Vec<f64> = l.split(',').filter_map(|s| s.parse().ok()).collect();
            if v.len() > col {
                sq += (v[col] - v[1]).powi(2);
                n += 1;
            }
        }
        out[a] = (sq / n.max(1) as f64).sqrt();
    }
    Ok(out)
}

/// Mean RMSE [x, y, z, psi] of the `paper` preset's re-simulation of `kind`
/// on `scenario` over `seeds` (in parallel).
pub fn resimulate(
    scenario: Scenario,
    kind: ControllerKind,
    seeds: &[u64],
) -> Result<[f64; 4], ConfigError> {
    let cfg = Config::paper().resolve(kind, scenario.name())?;
    let src = ReferenceSource::Scenario(scenario);
    let member = |i: usize| Member {
        index: i,
        seed: seeds[i],
        plant: None,
    };
    let batch = summary_batch(&cfg, &src, kind, seeds.len(), member);
    let runs: Vec<[f64; 4]> = batch::run(batch, &|| {})
        .into_iter()
        .map(|r| [r.rmse_x, r.rmse_y, r.rmse_z, r.rmse_psi])
        .collect();
    let mut mean = [0.0; 4];
    for r in &runs {
        for a in 0..4 {
            mean[a] += r[a] / runs.len().max(1) as f64;
        }
    }
    Ok(mean)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The table is what its sources give: the checkout's published curves
    /// for scenario 1 and the paper preset's re-simulation over seeds
    /// 100..=199 for scenarios 2 and 3 (to the table's 4 decimals).
    #[test]
    fn table_matches_its_sources() {
        let Some(dir) = hsmc_sim::shared::published_curves_or_skip("table_matches_its_sources")
        else {
            return;
        };
        let seeds: Vec<u64> = RESIMULATION_SEEDS.collect();
        let methods =
            PUBLISHED_METHODS.map(|m| ControllerKind::from_name(m).expect("in the table"));
        for s in Scenario::ALL {
            for k in methods {
                let got = if s == Scenario::Setpoint {
                    from_curves(&dir, k).unwrap()
                } else {
                    resimulate(s, k, &seeds).unwrap()
                };
                let table = published_rmse(s, k).expect("a published method");
                let tol = |v: f64| {
                    if s == Scenario::Setpoint {
                        0.5e-4 + 1e-12
                    } else {
                        0.01 * v
                    }
                };
                for a in 0..4 {
                    assert!(
                        (got[a] - table[a]).abs() <= tol(table[a]),
                        "{k:?} on {s:?} axis {a}: {} vs the table's {}",
                        got[a],
                        table[a]
                    );
                }
            }
        }
        // The target is 0.8 × on x, y and 1 × on z, psi.
        let (p, t) = (
            published_rmse(Scenario::Square, ControllerKind::Ahsmc).unwrap(),
            target_rmse(Scenario::Square, ControllerKind::Ahsmc).unwrap(),
        );
        assert_eq!(t, [0.8 * p[0], 0.8 * p[1], p[2], p[3]]);
        assert_eq!(best_published(Scenario::Trajectory).unwrap()[2], 0.0018);
    }
}
