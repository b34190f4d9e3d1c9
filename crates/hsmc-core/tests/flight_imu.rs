//! The flight loop on an IMU (`flight_imu`): its own checks of the
//! estimator settings, what it hands to the estimator, its counters value
//! by value, the reference and command fallbacks, and the estimate it
//! flies on.

use hsmc_core::flight::{Counters, FlightConfig, FlightError};
use hsmc_core::flight_imu::ImuFlightController;
use hsmc_core::ins::filter::ProcessNoise;
use hsmc_core::ins::{Aid, Aiding, Gates, ImuLimits, ImuSample, InsConfig, Nav, Refusal};
use hsmc_core::reference::RefSample;
use nalgebra::Vector3;

fn ins() -> InsConfig {
    InsConfig {
        noise: ProcessNoise {
            gyro: 1.5e-3,
            accel: 3.5e-2,
            gyro_bias: 1e-4,
            accel_bias: 3e-4,
        },
        initial_sigma: [0.1, 0.1, 0.05, 0.01, 0.05],
        gravity: 9.81,
        horizon: 0.02,
        predict_period: 0.01,
        gates: Gates::all(5.0),
        no_aid_sigma: 10.0,
        no_aid_timeout: 1.0,
        declination: 0.0,
        mag_heading_only: false,
        imu: ImuLimits {
            gyro_range: 34.9,
            accel_range: 156.9,
            period: 0.002,
        },
    }
}

fn nav() -> Nav {
    Nav {
        p: Vector3::new(1.0, -2.0, 3.0),
        ..Nav::default()
    }
}

fn fc() -> ImuFlightController {
    ImuFlightController::new(&FlightConfig::default(), ins(), nav(), 0.0).unwrap()
}

fn level(t: f64) -> ImuSample {
    ImuSample {
        t,
        gyro: [0.0; 3],
        accel: [0.0, 0.0, 9.81],
        ..Default::default()
    }
}

/// Each estimator setting the loop checks is refused by its own name, and
/// a setting at the edge of its range is taken.
#[test]
fn each_bad_estimator_setting_is_refused_by_name() {
    type Edit = fn(&mut InsConfig, &mut Nav, &mut f64);
    let bad: [(&str, Edit); 13] = [
        ("ins.gravity", |c, _, _| c.gravity = 0.0),
        ("ins.gravity", |c, _, _| c.gravity = f64::NAN),
        ("ins.horizon", |c, _, _| c.horizon = -1e-9),
        ("ins.horizon", |c, _, _| c.horizon = f64::INFINITY),
        ("ins.predict_period", |c, _, _| c.predict_period = -1e-9),
        ("ins.predict_period", |c, _, _| c.predict_period = f64::NAN),
        ("ins.initial_sigma", |c, _, _| c.initial_sigma[4] = 0.0),
        ("ins.initial_sigma", |c, _, _| c.initial_sigma[0] = f64::NAN),
        ("ins.initial_sigma", |c, _, _| {
            c.initial_sigma[2] = f64::INFINITY
        }),
        ("ins.gates", |c, _, _| c.gates.fake_position = 0.0),
        ("ins.gates", |c, _, _| c.gates.position = f64::NAN),
        ("t0", |_, _, t| *t = f64::NAN),
        ("nav", |_, n, _| n.v.y = f64::INFINITY),
    ];
    for (name, edit) in bad {
        let (mut c, mut n, mut t0) = (ins(), nav(), 0.0);
        edit(&mut c, &mut n, &mut t0);
        let got = ImuFlightController::new(&FlightConfig::default(), c, n, t0).err();
        assert_eq!(got, Some(FlightError::Parameter(name)), "{name}");
    }
    // The edges: no horizon and no prediction period are allowed (fuse at
    // once, predict every sample), a gate of any positive size.
    let mut c = ins();
    c.horizon = 0.0;
    c.predict_period = 0.0;
    c.gates = Gates::all(f64::MIN_POSITIVE);
    assert!(ImuFlightController::new(&FlightConfig::default(), c, nav(), -5.0).is_ok());
    // The controller's own checks come first (the paper loop's).
    let cfg = FlightConfig {
        ts: 0.0,
        ..FlightConfig::default()
    };
    assert_eq!(
        ImuFlightController::new(&cfg, ins(), nav(), 0.0).err(),
        Some(FlightError::Period(0.0))
    );
}

/// Samples and measurements reach the estimator: refusals are returned
/// and counted there, `push_aidings` returns how many it refused.
#[test]
fn samples_and_measurements_reach_the_estimator() {
    let mut f = fc();
    assert_eq!(f.push_imu(&level(0.002)), Ok(()));
    let mut nan = level(0.004);
    nan.gyro[1] = f64::NAN;
    assert_eq!(f.push_imu(&nan), Err(Refusal::NotFinite));
    assert_eq!(f.push_imu(&level(0.004)), Ok(()));
    assert_eq!(f.push_imu(&level(0.003)), Err(Refusal::OutOfOrder));
    let s = f.stats();
    assert_eq!((s.imu_samples, s.imu_refused), (2, 2));
    let fix = |t: f64, x: f64| Aiding {
        t,
        aid: Aid::Position {
            p: [x, -2.0, 3.0],
            sigma: [1e-2; 3],
        },
    };
    assert_eq!(f.push_aiding(&fix(0.004, 1.0)), Ok(()));
    assert_eq!(
        f.push_aiding(&fix(0.004, f64::NAN)),
        Err(Refusal::NotFinite)
    );
    let three = [
        fix(0.004, 1.0),
        fix(0.004, f64::NAN),
        fix(0.004, f64::INFINITY),
    ];
    assert_eq!(f.push_aidings(&three), 2);
    assert_eq!(f.push_aidings(&three[..1]), 0);
    // Fused once the estimator's horizon has passed them.
    for k in 3..=20 {
        f.push_imu(&level(0.002 * k as f64)).unwrap();
    }
    let s = f.stats();
    // Three position fixes of three components each were fused.
    assert_eq!(s.fused[0], 9);
    assert_eq!(s.refused, 3);
    assert_eq!(f.stats(), f.ins().stats());
}

/// The estimate the controller flies on is the estimator's, from the
/// starting navigation solution.
#[test]
fn the_loop_flies_on_the_estimators_estimate() {
    let f = fc();
    let x = f.estimate();
    assert_eq!(x, f.ins().estimate());
    assert_eq!((x[0], x[1], x[2]), (1.0, -2.0, 3.0));
}

/// Every period is counted once; a reference with a non-finite entry in
/// any of its four parts is replaced by the last finite one (the same
/// command follows) and counted; a command that comes out non-finite is
/// replaced by the last applied one (hover thrust before any) and counted.
#[test]
fn counters_and_fallbacks_value_by_value() {
    let hold = RefSample::hold([1.0, -2.0, 3.5, 0.0]);
    let mut f = fc();
    let first = f.control(&hold);
    assert!(first.fz > 0.0 && first.fz.is_finite());
    let mut want = Counters {
        steps: 1,
        ..Counters::default()
    };
    assert_eq!(*f.counters(), want);
    type Spoil = fn(&mut RefSample);
    let spoil: [Spoil; 4] = [
        |r| r.pos[2] = f64::NAN,
        |r| r.vel[0] = f64::INFINITY,
        |r| r.acc[3] = f64::NAN,
        |r| r.jerk[1] = f64::NEG_INFINITY,
    ];
    for (k, s) in spoil.iter().enumerate() {
        let mut bad = hold;
        s(&mut bad);
        let mut twin = f.clone();
        let got = f.control(&bad);
        assert_eq!(got, twin.control(&hold), "part {k} of the reference");
        want.steps += 1;
        want.invalid_reference += 1;
        assert_eq!(*f.counters(), want, "part {k} of the reference");
    }
    // A finite yaw reference far enough away that the yaw torque stays
    // finite but the rotor speeds it needs do not.
    let far = RefSample {
        pos: [0.0, 0.0, 1.0, 1e308],
        vel: [0.0, 0.0, 0.0, -1e308],
        ..Default::default()
    };
    let mut fresh = fc();
    let hover = fresh.control(&far);
    assert_eq!(
        *fresh.counters(),
        Counters {
            steps: 1,
            invalid_commands: 1,
            ..Counters::default()
        }
    );
    let m = FlightConfig::default().vehicle.hover_thrust();
    assert!(
        (hover.fz - m).abs() < 1e-12,
        "hover thrust {m}, got {}",
        hover.fz
    );
    assert_eq!(hover.torque, [0.0; 3]);
    // After a finite command, the fallback is that command.
    let last = f.control(&hold);
    let again = f.control(&far);
    want.steps += 2;
    want.invalid_commands += 1;
    assert_eq!(*f.counters(), want);
    assert_eq!(again, last);
    assert_ne!(last.fz, hover.fz);
}
