//! The IMU EKF and the controller in f32 (a flight computer's
//! single-precision FPU) against the same in f64, each flying the f64
//! rigid body through the square scenario on the same sensor draws: how
//! far the true flight and the estimate move when the onboard arithmetic
//! is rounded to f32, as `hsmc-cli/tests/flight.rs` measures it for the
//! paper EKF.

use super::onboard::{ins_config, Onboard};
use super::onboard_tests::config;
use super::rigid::RigidPlant;
use hsmc_core::controllers::ControllerKind;
use hsmc_core::flight_imu::ImuFlightController;
use hsmc_core::ins::Nav;
use hsmc_core::model::Disturbance;
use hsmc_core::nalgebra::Vector3;
use hsmc_core::quat::{quat_conj, quat_log, quat_mul};
use hsmc_core::real::ScalarReal;
use hsmc_core::reference::{Reference, Scenario, SQUARE_POINTS, SQUARE_STEP};
use hsmc_core::{Input, State};

/// Per control period: the true position and the estimator's output.
struct Trace {
    truth: Vec<Vector3<f64>>,
    estimate: Vec<Nav<f64>>,
}

/// The square scenario flown by AHSMC on the IMU EKF in `T` over the
/// Hummingbird with `suite`'s sensors (seed 3).
fn square<T: ScalarReal>(suite: &str) -> Trace {
    let cfg = config(suite, "");
    let fc_cfg = cfg.flight_config(ControllerKind::Ahsmc).unwrap();
    let ts = cfg.simulation.ts;
    let x0 = State::zeros();
    let mut fc =
        ImuFlightController::<T>::new(&fc_cfg, ins_config(&cfg), Nav::from_euler(&x0).cast(), 0.0)
            .unwrap();
    let airframe = cfg.plant_airframe();
    let n = (cfg.sensors.imu.rate * ts).round() as usize;
    let mut plant = RigidPlant::<f64>::new(&cfg, |_| airframe, &x0).with_imu(n, [0.0; 3]);
    let mut sensors = Onboard::new(&cfg, 3, &x0);
    let mut trace = Trace {
        truth: Vec::new(),
        estimate: Vec::new(),
    };
    let steps = (Scenario::Square.duration() / ts).round() as usize;
    for k in 0..steps {
        let r = Scenario::Square.sample(k as f64 * ts).cast::<T>();
        let u = fc.control(&r);
        let x = plant.advance(
            &Input::new(
                u.fz.to_f64(),
                u.torque[0].to_f64(),
                u.torque[1].to_f64(),
                u.torque[2].to_f64(),
            ),
            &Vector3::zeros(),
            &Disturbance::default(),
            ts,
        );
        for t in plant.imu_truth(0) {
            fc.push_imu(&sensors.imu.sample(t).cast()).unwrap();
            sensors.aiding.observe(t, 1.0 / cfg.sensors.imu.rate);
            let mut aids = Vec::new();
            while let Some(a) = sensors.aiding.arrived(t.t) {
                aids.push(a.cast::<T>());
            }
            fc.push_aidings(&aids);
        }
        trace.truth.push(x.fixed_rows::<3>(0).into_owned());
        trace.estimate.push(fc.ins().output().cast());
    }
    trace
}

/// The largest f32 − f64 differences over the flight: true position (m),
/// estimated position (m), estimated attitude (rad).
fn differences(suite: &str) -> [f64; 3] {
    let a = square::<f64>(suite);
    let b = square::<f32>(suite);
    assert_eq!(a.truth.len(), b.truth.len());
    // The f64 flight flies the square (a crashed pair of runs could agree
    // as well): at the end of the second to the fifth step it holds that
    // step's corner (measured: within 0.06 m on motion capture, 0.53 m on
    // GPS, whose fixes wander by decimetres).
    let ts = config(suite, "").simulation.ts;
    let reach = if suite == "gps" { 1.0 } else { 0.1 };
    for step in 2..=5 {
        let k = (step as f64 * SQUARE_STEP / ts).round() as usize - 1;
        let c = SQUARE_POINTS[step - 1];
        let miss = (a.truth[k] - Vector3::new(c[0], c[1], c[2])).norm();
        assert!(miss < reach, "{suite}: corner {step} missed by {miss} m");
    }
    let mut worst = [0.0f64; 3];
    for k in 0..a.truth.len() {
        let (ea, eb) = (&a.estimate[k], &b.estimate[k]);
        let d = [
            (a.truth[k] - b.truth[k]).norm(),
            (ea.p - eb.p).norm(),
            quat_log(&quat_mul(&quat_conj(&ea.q), &eb.q)).norm(),
        ];
        for (w, d) in worst.iter_mut().zip(d) {
            *w = w.max(d);
        }
    }
    worst
}

#[test]
fn the_imu_ekf_and_controller_in_f32_fly_the_square_as_f64_does() {
    for suite in ["mocap", "gps"] {
        let [truth, position, attitude] = differences(suite);
        eprintln!(
            "{suite}: f32 − f64 at most {:.2} µm true, {:.2} µm estimated, {:.2} µrad attitude",
            truth * 1e6,
            position * 1e6,
            attitude * 1e6
        );
        // Measured: 4.0 µm, 4.4 µm and 1 µrad on motion capture, 43 µm,
        // 38 µm and 2 µrad on GPS; the bounds are ten times those.
        let (p, a) = if suite == "gps" {
            (4e-4, 2e-5)
        } else {
            (4e-5, 1e-5)
        };
        assert!(truth > 0.0, "{suite}: the f32 run must differ (is it f32?)");
        assert!(truth < p, "{suite}: true position {truth} m");
        assert!(position < p, "{suite}: estimate {position} m");
        assert!(attitude < a, "{suite}: attitude {attitude} rad");
    }
}
