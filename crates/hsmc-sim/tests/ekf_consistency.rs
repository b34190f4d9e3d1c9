//! EKF behaviour in closed loop: pose-only velocity estimation and NEES/NIS
//! consistency over seeded Monte Carlo runs.

use hsmc_core::controllers::ControllerKind;
use hsmc_core::ekf::MeasurementModel;
use hsmc_core::idx;
use hsmc_core::reference::Scenario;
use hsmc_sim::noise::matched_process_noise;
use hsmc_sim::runner::run;
use hsmc_sim::runner::{run_spec, Log};
use hsmc_sim::sim::RunSpec;
use hsmc_sim::user_reference::ReferenceSource;
use hsmc_sim::Config;

fn pose_config() -> Config {
    let mut cfg = Config::default();
    cfg.ekf.measurement = MeasurementModel::Pose;
    cfg
}

/// With pose-only measurements the EKF's velocity RMSE is at least 5× below
/// that of backward differences of the noisy measured positions.
#[test]
fn pose_only_velocity_estimate_beats_finite_differences_fivefold() {
    let cfg = pose_config();
    for s in Scenario::ALL {
        for k in ControllerKind::defaults(false) {
            let r = run(&cfg, &ReferenceSource::Scenario(s), k, 3).unwrap();
            assert!(r.divergence.is_none(), "{} on {}", k.name(), s.name());
            let rows = &r.rows;
            for axis in 0..3 {
                let (mut ekf_sq, mut fd_sq) = (0.0, 0.0);
                for i in 1..rows.len() {
                    let v = rows[i].x[idx::XD + axis];
                    ekf_sq += (rows[i].x_hat[idx::XD + axis] - v).powi(2);
                    let fd = (rows[i].y[axis] - rows[i - 1].y[axis]) / cfg.simulation.ts;
                    fd_sq += (fd - v).powi(2);
                }
                let ratio = (fd_sq / ekf_sq).sqrt();
                assert!(
                    ratio >= 5.0,
                    "{} on {} axis {axis}: finite differences only {ratio:.2}x worse",
                    k.name(),
                    s.name()
                );
            }
        }
    }
}

/// Chi-square quantile by the Wilson–Hilferty approximation (relative error
/// below 1e-3 for k >= 100, which is all it is used for here).
fn chi2_quantile(k: f64, z: f64) -> f64 {
    let a = 2.0 / (9.0 * k);
    k * (1.0 - a + z * a.sqrt()).powi(3)
}

/// Two-sided 95 % band of the mean of `runs` chi-square(dof) values.
fn anees_band(dof: f64, runs: f64) -> (f64, f64) {
    let z = 1.959_963_985;
    (
        chi2_quantile(dof * runs, -z) / runs,
        chi2_quantile(dof * runs, z) / runs,
    )
}

/// A filter whose Q matches the true process noise (white forces and torques
/// held per period), whose R matches the sensor and whose initial error is
/// drawn from P0, must be consistent: the NEES averaged over 50 seeded runs
/// lies inside the 95 % chi-square band (12 dof, 50 runs: [10.68, 13.40])
/// at (nearly) every step, and likewise the NIS (6 dof: [5.08, 7.00]).
#[test]
fn nees_and_nis_over_fifty_runs_lie_in_the_95_percent_band() {
    let runs = 50usize;
    let mut cfg = pose_config();
    cfg.noise.force_std = [0.2, 0.2, 0.2];
    cfg.noise.torque_std = [2e-4, 2e-4, 4e-4];
    (cfg.ekf.q, cfg.ekf.q_cross) = matched_process_noise(
        &cfg.noise,
        cfg.vehicle.mass,
        &cfg.vehicle.inertia,
        cfg.simulation.ts,
    );
    cfg.ekf.r = cfg.noise.measurement_std.map(|s| s * s);
    cfg.ekf.p0 = [
        1e-4, 1e-4, 1e-4, 1e-5, 1e-5, 1e-5, 1e-3, 1e-3, 1e-3, 1e-4, 1e-4, 1e-4,
    ];
    cfg.initial.sample_estimate_error = true;
    let duration = 20.0;
    let reference = ReferenceSource::Scenario(Scenario::Square);
    let steps = (duration / cfg.simulation.ts) as usize + 1;
    let mut nees_sum = vec![0.0; steps];
    let mut nis_sum = vec![0.0; steps];
    for seed in 0..runs as u64 {
        let spec = RunSpec::new(&cfg, ControllerKind::Ahsmc, &reference, duration)
            .seed(seed)
            .nees(true);
        let r = run_spec(&spec, Log::Keep);
        assert!(r.divergence.is_none(), "seed {seed}: {:?}", r.divergence);
        let rows = r.rows;
        for (i, r) in rows.iter().enumerate() {
            nees_sum[i] += r.nees.unwrap();
            nis_sum[i] += r.nis;
        }
    }
    let (lo, hi) = anees_band(12.0, runs as f64);
    assert!(
        (lo - 10.68).abs() < 0.01 && (hi - 13.40).abs() < 0.01,
        "band [{lo}, {hi}]"
    );
    let anees: Vec<f64> = nees_sum.iter().map(|s| s / runs as f64).collect();
    let inside = anees.iter().filter(|&&a| a >= lo && a <= hi).count() as f64 / steps as f64;
    let mean = anees.iter().sum::<f64>() / steps as f64;
    eprintln!(
        "ANEES: mean {mean:.3}, {:.1} % of steps in [{lo:.2}, {hi:.2}]",
        100.0 * inside
    );
    // 95 % of steps are expected inside; 90 % leaves room for the
    // step-to-step correlation of the averages.
    assert!(
        inside >= 0.90,
        "only {:.1} % of steps inside [{lo:.2}, {hi:.2}], mean ANEES {mean:.2}",
        100.0 * inside
    );
    assert!(
        mean > lo && mean < hi,
        "mean ANEES {mean:.2} outside [{lo:.2}, {hi:.2}]"
    );
    let (nlo, nhi) = anees_band(6.0, runs as f64);
    let anis: Vec<f64> = nis_sum.iter().map(|s| s / runs as f64).collect();
    let nis_inside = anis.iter().filter(|&&a| a >= nlo && a <= nhi).count() as f64 / steps as f64;
    eprintln!(
        "ANIS: {:.1} % of steps in [{nlo:.2}, {nhi:.2}]",
        100.0 * nis_inside
    );
    assert!(
        nis_inside >= 0.90,
        "only {:.1} % of NIS averages inside [{nlo:.2}, {nhi:.2}]",
        100.0 * nis_inside
    );
}

/// The paper's tuning (Q = 1e-5 I, ten times R) is pessimistic for a plant
/// without process noise when velocities are not measured: the NEES falls
/// far below its 12-dof mean. This shows the band check above can fail.
#[test]
fn paper_tuning_is_pessimistic_without_process_noise() {
    let cfg = pose_config();
    let reference = ReferenceSource::Scenario(Scenario::Square);
    let spec = RunSpec::new(&cfg, ControllerKind::Ahsmc, &reference, 10.0).nees(true);
    let rows = run_spec(&spec, Log::Keep).rows;
    let mean = rows[100..].iter().map(|r| r.nees.unwrap()).sum::<f64>() / (rows.len() - 100) as f64;
    assert!(mean < 6.0, "mean NEES {mean}");
}
