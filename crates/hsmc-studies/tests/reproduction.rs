//! The reproduction of the paper: the default configuration against the
//! published scenario-1 curves, and the paper preset, which re-simulates
//! the published model, against them and on the scenarios the paper does
//! not publish as data.

use hsmc_core::controllers::ControllerKind;
use hsmc_core::reference::Scenario;
use hsmc_sim::runner::{run, RunResult};
use hsmc_sim::user_reference::ReferenceSource;
use hsmc_sim::Config;
use hsmc_studies::published::published_rmse;

fn run_default(s: Scenario, k: ControllerKind) -> RunResult {
    run(&Config::default(), &ReferenceSource::Scenario(s), k, 1).unwrap()
}

/// Scenario-1 RMSE of the published curves per HSMC and axis x, y, z, psi
/// (`hsmc_studies::published`, whose test checks them against the published curves).
fn published_s1() -> impl Iterator<Item = (ControllerKind, [f64; 4])> {
    ControllerKind::ALL
        .into_iter()
        .filter(|k| k.is_hsmc())
        .filter_map(|k| published_rmse(Scenario::Setpoint, k).map(|p| (k, p)))
}

#[test]
fn hsmc_rmse_stays_within_125_percent_of_the_published_scenario_1() {
    for (k, published) in published_s1() {
        let m = run_default(Scenario::Setpoint, k).metrics.unwrap();
        for a in 0..4 {
            let ratio = m.axis(a).rmse / published[a];
            assert!(
                ratio <= 1.25,
                "{} axis {a}: RMSE ratio {ratio:.3} > 1.25",
                k.name()
            );
        }
    }
}

/// The paper preset re-simulates the published model: on scenario 1 its
/// per-axis RMSE equals the published curves' to within 2 % for x, y, z
/// (measured: within 0.2 %), which is what lets it stand in for the
/// unpublished scenario-2 and -3 curves below. psi gets 3 %: the CHSMC and
/// IHSMC models end about 0.01 rad further from psi_r than published
/// (measured 2.6 % higher RMSE on seeds 1-5, against a 0.7 % spread between
/// seeds), an open difference recorded in docs/deviations.md.
#[test]
fn paper_preset_reproduces_the_published_scenario_1_rmse() {
    let cfg = Config::paper();
    for (k, published) in published_s1() {
        let m = run(&cfg, &ReferenceSource::Scenario(Scenario::Setpoint), k, 1)
            .unwrap()
            .metrics
            .unwrap();
        for a in 0..4 {
            let rel = (m.axis(a).rmse / published[a] - 1.0).abs();
            let tol = if a == 3 { 0.03 } else { 0.02 };
            assert!(
                rel < tol,
                "{} axis {a}: paper preset RMSE {} vs published {}",
                k.name(),
                m.axis(a).rmse,
                published[a]
            );
        }
    }
}

/// On scenarios 2 and 3, whose curves the paper does not publish as data,
/// each HSMC's RMSE per axis stays within 1.25× of the paper preset's
/// re-simulation of the published model (ratios in docs/deviations.md).
#[test]
fn hsmc_rmse_within_125_percent_of_the_paper_preset_on_scenarios_2_and_3() {
    let (def, paper) = (Config::default(), Config::paper());
    for s in [Scenario::Trajectory, Scenario::Square] {
        for k in ControllerKind::ALL.into_iter().filter(|k| k.is_hsmc()) {
            let src = ReferenceSource::Scenario(s);
            let ours = run(&def, &src, k, 1).unwrap().metrics.unwrap();
            let theirs = run(&paper, &src, k, 1).unwrap().metrics.unwrap();
            for a in 0..4 {
                let ratio = ours.axis(a).rmse / theirs.axis(a).rmse;
                assert!(
                    ratio <= 1.25,
                    "{} on {} axis {a}: ratio {ratio:.3}",
                    k.name(),
                    s.name()
                );
            }
        }
    }
}
