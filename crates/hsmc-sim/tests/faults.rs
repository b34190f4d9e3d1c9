//! The EKF under sensor faults: dropout recovery, outliers with and without
//! the innovation gate, and the other faults acting where they should.

use hsmc_core::controllers::ControllerKind;
use hsmc_core::ekf::MeasurementModel;
use hsmc_core::reference::Scenario;
use hsmc_sim::faults::{Fault, FaultConfig};
use hsmc_sim::runner::{run, RunResult};
use hsmc_sim::sim::UpdateStatus;
use hsmc_sim::user_reference::ReferenceSource;
use hsmc_sim::Config;

fn fly(cfg: &Config, scenario: Scenario, kind: ControllerKind, seed: u64) -> RunResult {
    cfg.validate().unwrap();
    let r = run(cfg, &ReferenceSource::Scenario(scenario), kind, seed).unwrap();
    assert!(r.divergence.is_none(), "{:?}", r.divergence);
    r
}

/// Estimation error |x̂ - x| of the states `states` (position 0..3,
/// velocity 6..9) per step.
fn est_error(r: &RunResult, states: std::ops::Range<usize>) -> Vec<(f64, f64)> {
    r.rows
        .iter()
        .map(|row| {
            let e: f64 = states
                .clone()
                .map(|i| (row.x_hat[i] - row.x[i]).powi(2))
                .sum();
            (row.t, e.sqrt())
        })
        .collect()
}

fn rms(v: &[(f64, f64)], from: f64, to: f64) -> f64 {
    let s: Vec<f64> = v
        .iter()
        .filter(|(t, _)| *t >= from && *t < to)
        .map(|(_, e)| e * e)
        .collect();
    (s.iter().sum::<f64>() / s.len() as f64).sqrt()
}

/// 1 s without measurements from t = 20 s on the square scenario: the EKF
/// predicts only (the status column says so), its error grows, and within
/// 2 s after the measurements return it is back at its steady level: the
/// RMS over each 0.2 s window for the next 4 s is within 1.5× the RMS of
/// the 10 s before the dropout, in position and in velocity.
#[test]
fn ekf_recovers_from_a_one_second_dropout_within_two_seconds() {
    for (kind, meas) in [
        (ControllerKind::Ahsmc, MeasurementModel::Full),
        (ControllerKind::Pid, MeasurementModel::Full),
        (ControllerKind::Ahsmc, MeasurementModel::Pose),
        (ControllerKind::Sosmc, MeasurementModel::Pose),
    ] {
        let mut cfg = Config::default();
        cfg.ekf.measurement = meas;
        cfg.faults.push(FaultConfig::new(
            Fault::Dropout { channels: None },
            20.0,
            1.0,
        ));
        let r = fly(&cfg, Scenario::Square, kind, 3);
        let predicted: Vec<f64> = r
            .rows
            .iter()
            .filter(|row| row.ekf_status == UpdateStatus::Predicted)
            .map(|row| row.t)
            .collect();
        assert_eq!(
            predicted.len(),
            100,
            "{kind:?}: one second of prediction only"
        );
        assert!((predicted[0] - 20.0).abs() < 1e-9 && (predicted[99] - 20.99).abs() < 1e-9);
        for (what, states) in [("position", 0..3), ("velocity", 6..9)] {
            let e = est_error(&r, states);
            let steady = rms(&e, 10.0, 20.0);
            let during = rms(&e, 20.5, 21.0);
            // The prediction model is the plant's, so the error grows slowly
            // (measured: 2.2-3.9× in position); 1.5× shows the dropout acted.
            assert!(
                during > 1.5 * steady,
                "{kind:?} {meas:?} {what}: dropout has no effect ({during} vs {steady})"
            );
            let back = (0..100)
                .map(|i| 21.0 + 0.1 * i as f64)
                .find(|&t| {
                    (0..20).all(|j| {
                        rms(&e, t + 0.2 * j as f64, t + 0.2 * (j + 1) as f64) < 1.5 * steady
                    })
                })
                .unwrap_or(f64::INFINITY);
            println!(
                "{kind:?} {meas:?} {what}: steady {steady:.2e}, during dropout {during:.2e}, back within 1.5x steady {:.1} s after the measurements return",
                back - 21.0
            );
            assert!(
                back - 21.0 <= 2.0 + 1e-9,
                "{kind:?} {meas:?} {what}: not back within 2 s"
            );
        }
    }
}

fn outliers(gate: f64) -> Config {
    let mut cfg = Config::default();
    cfg.ekf.gate_probability = gate;
    let f = Fault::Outliers {
        fraction: 0.05,
        sigma: 100.0,
        channels: None,
    };
    cfg.faults.push(FaultConfig::new(f, 0.0, 0.0));
    cfg
}

fn position_estimation_rmse(r: &RunResult) -> f64 {
    let m = r.metrics.as_ref().unwrap();
    let e = &m.estimation_rmse;
    (e["x"].powi(2) + e["y"].powi(2) + e["z"].powi(2)).sqrt()
}

/// 5 % outliers of 100 σ: with the gate (the default) the position
/// estimation RMSE stays within 2× the fault-free one; without it, it is
/// several times larger.
#[test]
fn the_gate_keeps_outliers_out_of_the_estimate() {
    for scenario in [Scenario::Trajectory, Scenario::Square] {
        for seed in [1, 2] {
            let kind = ControllerKind::Chsmc;
            let free = position_estimation_rmse(&fly(&Config::default(), scenario, kind, seed));
            let gated_run = fly(&outliers(0.9999), scenario, kind, seed);
            let gated = position_estimation_rmse(&gated_run);
            let rejected = gated_run
                .rows
                .iter()
                .filter(|r| r.ekf_status == UpdateStatus::Rejected)
                .count();
            let ungated = position_estimation_rmse(&fly(&outliers(0.0), scenario, kind, seed));
            println!(
                "{scenario:?} seed {seed}: fault-free {free:.3e}, gated {gated:.3e} ({rejected} rejected of {}), ungated {ungated:.3e} m",
                gated_run.rows.len()
            );
            assert!(gated < 2.0 * free, "gated {gated} vs fault-free {free}");
            assert!(
                ungated > 5.0 * free,
                "ungated {ungated} vs fault-free {free}"
            );
            // About 5 % of the steps carry an outlier; all are rejected.
            let n = gated_run.rows.len() as f64;
            assert!(
                (rejected as f64 / n - 0.05).abs() < 0.015,
                "{rejected} rejected of {n}"
            );
        }
    }
}

/// x, y, z measured at 20 Hz (of the 100 Hz loop) for the whole run.
fn position_at_20_hz() -> FaultConfig {
    let f = Fault::Rate {
        rate_hz: 20.0,
        channels: Some(vec!["x".into(), "y".into(), "z".into()]),
    };
    FaultConfig::new(f, 0.0, 0.0)
}

/// A measurement at 20 Hz on x, y, z: the EKF fuses those channels one
/// step in five and the others every step, and tracking still works.
#[test]
fn a_slow_position_sensor_is_fused_at_its_rate() {
    let mut cfg = Config::default();
    cfg.faults.push(position_at_20_hz());
    let slow = fly(&cfg, Scenario::Square, ControllerKind::Ahsmc, 1);
    let fast = fly(
        &Config::default(),
        Scenario::Square,
        ControllerKind::Ahsmc,
        1,
    );
    let (es, ef) = (
        position_estimation_rmse(&slow),
        position_estimation_rmse(&fast),
    );
    // Fewer position samples: a larger error, but of the same order.
    assert!(es > ef && es < 3.0 * ef, "20 Hz {es:e} vs 100 Hz {ef:e}");
}

/// Wind acts through the drag on the air-relative velocity: a constant
/// wind w on a hovering vehicle is the force K w.
#[test]
fn wind_is_the_drag_force_on_the_air_relative_velocity() {
    let mut cfg = Config::default();
    let f = Fault::Wind {
        velocity: [10.0, 0.0, 0.0],
    };
    cfg.faults.push(FaultConfig::new(f, 0.0, 0.0));
    let mut with_force = Config::default();
    with_force.noise.force_bias = [cfg.vehicle.drag[0] * 10.0, 0.0, 0.0];
    let a = fly(&cfg, Scenario::Setpoint, ControllerKind::Pid, 1);
    let b = fly(&with_force, Scenario::Setpoint, ControllerKind::Pid, 1);
    assert_eq!(a.rows.last().unwrap().x, b.rows.last().unwrap().x);
}

/// A rotor that loses thrust: the applied wrench differs from the command
/// the EKF is told about, from the fault's start on.
#[test]
fn rotor_loss_changes_the_applied_wrench_only_after_its_start() {
    let mut cfg = Config::default();
    let f = Fault::RotorLoss {
        rotor: 2,
        loss: 0.01,
    };
    cfg.faults.push(FaultConfig::new(f, 2.0, 0.0));
    let r = run(
        &cfg,
        &ReferenceSource::Scenario(Scenario::Setpoint),
        ControllerKind::Pid,
        1,
    )
    .unwrap();
    for row in &r.rows {
        let same = (row.u[0] - row.u_cmd[0].clamp(0.0, 50.0)).abs() < 1e-9;
        if row.t < 2.0 - 1e-9 {
            assert!(same, "t = {}: {} vs {}", row.t, row.u[0], row.u_cmd[0]);
        } else {
            assert!(
                !same && row.u[0] < row.u_cmd[0].clamp(0.0, 50.0),
                "t = {}",
                row.t
            );
        }
    }
}

/// The gate's thresholds are the chi-square quantiles (tables: 0.9999 with
/// 1 dof 15.137, 2 dof 18.421, 6 dof 27.856, 12 dof 39.134).
#[test]
fn gate_thresholds_are_chi_square_quantiles() {
    let th = hsmc_sim::sim::gate_thresholds(0.9999).unwrap();
    for (dof, want) in [(1, 15.137), (2, 18.421), (6, 27.856), (12, 39.134)] {
        assert!((th[dof] - want).abs() < 2e-3, "{dof} dof: {}", th[dof]);
    }
    assert!(hsmc_sim::sim::gate_thresholds(0.0).is_none());
}

/// `hsmc run` keeps no log: its streamed metrics equal those computed from
/// the kept log, for step and smooth references, every controller, and a
/// run that stops early.
#[test]
fn streamed_metrics_equal_the_logged_ones() {
    use hsmc_sim::runner::{run_spec, spec_for, Log};
    let mut stopping = Config::default();
    let f = Fault::RotorLoss {
        rotor: 1,
        loss: 0.5,
    };
    stopping.faults.push(FaultConfig::new(f, 3.0, 0.0));
    for cfg in [Config::default(), Config::paper(), stopping] {
        for scenario in [Scenario::Setpoint, Scenario::Trajectory, Scenario::Square] {
            for kind in ControllerKind::ALL {
                let src = ReferenceSource::Scenario(scenario);
                let resolved = cfg.resolve(kind, scenario.name()).unwrap();
                let spec = spec_for(&resolved, &src, kind).seed(4);
                let logged = run_spec(&spec, Log::Keep);
                let mut n = 0;
                let streamed = run_spec(&spec, Log::Stream(&mut |_| n += 1));
                assert_eq!(n, logged.rows.len());
                // Debug text: a divergence on a NaN is the same NaN.
                let text =
                    |r: &hsmc_sim::runner::RunResult| format!("{:?} {:?}", r.metrics, r.divergence);
                assert_eq!(text(&streamed), text(&logged), "{kind:?} {scenario:?}");
            }
        }
    }
}

/// A 50 ms motor lag: the applied thrust is that of rotor speeds following
/// the commanded ones through w_k = w_{k-1} + (1 - e^{-Ts/τ}) (w_cmd - w_{k-1}).
#[test]
fn motor_lag_is_a_first_order_lag_of_the_rotor_speeds() {
    let mut cfg = Config::default();
    let f = Fault::MotorLag { tau: 0.05 };
    cfg.faults.push(FaultConfig::new(f, 0.0, 0.0));
    let r = fly(&cfg, Scenario::Square, ControllerKind::Pid, 1);
    let alpha = 1.0 - (-0.01f64 / 0.05).exp();
    let kt = cfg.rotors.kt;
    let mut w = r.rows[0].w;
    let mut lagged_somewhere = false;
    for (k, row) in r.rows.iter().enumerate() {
        if k > 0 {
            for i in 0..4 {
                w[i] += alpha * (row.w[i] - w[i]);
            }
        }
        let fz: f64 = kt * w.iter().map(|v| v * v.abs()).sum::<f64>();
        assert!(
            (fz - row.u[0]).abs() < 1e-9 * fz.abs().max(1.0),
            "step {k}: {fz} vs {}",
            row.u[0]
        );
        let commanded: f64 = kt * row.w.iter().map(|v| v * v.abs()).sum::<f64>();
        lagged_somewhere |= (commanded - row.u[0]).abs() > 1e-3;
    }
    assert!(lagged_somewhere, "the lag never showed");
}

/// The simulator's gate tests each update against the chi-square quantile
/// of that update's own degrees of freedom (tables at 0.6: 8 dof 8.3505,
/// 9 dof 9.4136, 10 dof 10.4732, 11 dof 11.5298, 12 dof 12.5838, 13 dof
/// 13.6356). With x, y, z at 20 Hz the fused channels alternate between 12
/// and 9: a step is rejected iff its NIS exceeds its threshold, except the
/// one after three rejections in a row (the gate reopens). Steps whose NIS
/// lies between a neighbouring dof's threshold and its own are counted, so
/// that a threshold one dof off would be seen.
#[test]
fn the_gate_tests_each_update_against_its_own_degrees_of_freedom() {
    let mut cfg = Config::default();
    cfg.ekf.gate_probability = 0.6;
    // Q near zero (the plant has no process noise here): the NIS is then
    // chi-square with its dof. The default Q = 1e-5 overstates the process
    // noise and keeps every NIS near 1, far below the thresholds.
    cfg.ekf.q = [1e-10; 12];
    cfg.faults.push(position_at_20_hz());
    let r = fly(&cfg, Scenario::Square, ControllerKind::Ahsmc, 2);
    let (mut in_a_row, mut reopened, mut telling) = (0, 0, 0);
    let mut rejected = [0usize; 2];
    for (k, row) in r.rows.iter().enumerate() {
        let full = k % 5 == 0;
        let (below, th, above) = if full {
            (11.5298, 12.5838, 13.6356)
        } else {
            (8.3505, 9.4136, 10.4732)
        };
        telling += usize::from(row.nis > below && row.nis <= above);
        match row.ekf_status {
            UpdateStatus::Rejected => {
                assert!(
                    row.nis > th - 1e-4,
                    "step {k}: rejected with NIS {} <= {th}",
                    row.nis
                );
                rejected[usize::from(full)] += 1;
                in_a_row += 1;
            }
            UpdateStatus::Updated => {
                if row.nis > th + 1e-4 {
                    assert!(in_a_row >= 3, "step {k}: NIS {} > {th} accepted", row.nis);
                    reopened += 1;
                }
                in_a_row = 0;
            }
            UpdateStatus::Predicted => panic!("step {k}: no channel fused"),
        }
    }
    println!(
        "rejected {rejected:?} (9, 12 dof), reopened {reopened}, near a threshold {telling} of {}",
        r.rows.len()
    );
    assert!(rejected[0] > 100 && rejected[1] > 20, "{rejected:?}");
    assert!(telling > 50, "only {telling} steps near a threshold");
}
