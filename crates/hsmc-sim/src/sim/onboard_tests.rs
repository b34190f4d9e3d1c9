//! The onboard estimator against the rigid body it flies on: noise-free
//! agreement, strapdown, bias convergence, consistency (NEES, NIS) over
//! seeds, delayed fusion against fusing on arrival, and the gates'
//! false-alarm rate.

use super::onboard::{Onboard, OnboardReport};
use super::rigid::RigidPlant;
use crate::config::Config;
use crate::sensors::Truth;
use hsmc_core::ins::AidKind;
use hsmc_core::model::Disturbance;
use hsmc_core::nalgebra::{SVector, Vector3};
use hsmc_core::quat::{quat_conj, quat_log, quat_mul};
use hsmc_core::{Input, State};
use statrs::distribution::{ChiSquared, ContinuousCDF};

/// The Hummingbird on the rigid body with `suite`'s sensors and `extra`
/// TOML over them.
pub(super) fn config(suite: &str, extra: &str) -> Config {
    let text = format!(
        "[vehicle]\nairframe = \"hummingbird\"\n[plant]\nmodel = \"rigid-body\"\n\
         [sensors]\nsuite = \"{suite}\"\n[estimator]\nkind = \"imu\"\n"
    );
    let base = Config::default().overlay_toml(&text, "test").unwrap();
    base.overlay_toml(extra, "extra").unwrap()
}

/// Every IMU and aiding noise, bias and drift off.
const NOISE_FREE: &str = "[sensors.imu]\ngyro_noise = 0\naccel_noise = 0\ngyro_bias_walk = 0\n\
    accel_bias_walk = 0\ngyro_turn_on = 0\naccel_turn_on = 0\n\
    [sensors.mocap]\nposition_noise = 1e-6\nattitude_noise = 1e-6\n\
    [sensors.gps]\nposition_noise = [1e-6, 1e-6, 1e-6]\nvelocity_noise = 1e-6\n\
    [sensors.baro]\nnoise = 1e-6\ndrift = 0\n[sensors.mag]\nnoise = 1e-7\n\
    [estimator]\nimu_noise = [1.5e-3, 3.5e-2, 1e-4, 3e-4]\n";

/// What one flight recorded: every IMU interval's truth, and the IMU's
/// biases at the end of each control period.
pub(super) struct Flight {
    onboard: Onboard,
    truth: Vec<Truth>,
}

/// A wrench that rocks the vehicle about every axis around hover (zero
/// mean torques, so the attitude stays within about ±0.1 rad).
fn rocking(cfg: &Config, t: f64) -> Input {
    let a = cfg.plant_airframe();
    let j = *a.inertia();
    let w = 2.0;
    Input::new(
        a.mass * a.gravity * (1.0 + 0.05 * (1.3 * t).sin()),
        j[(0, 0)] * 0.2 * w * w * (w * t).sin(),
        j[(1, 1)] * 0.2 * w * w * (0.8 * w * t).cos() * 0.8,
        j[(2, 2)] * 0.1 * (0.5 * t).sin(),
    )
}

/// Flies `seconds` of the rocking wrench with flight `seed`'s sensors,
/// calling `each` after every period with the onboard estimator, the
/// truth so far and the period's report.
pub(super) fn fly(
    cfg: &Config,
    seed: u64,
    seconds: f64,
    mut each: impl FnMut(&Onboard, &[Truth], &OnboardReport),
) -> Flight {
    let ts = cfg.simulation.ts;
    let mut x0 = State::zeros();
    x0[2] = 1.0;
    let per_period = (cfg.sensors.imu.rate * ts).round() as usize;
    let airframe = cfg.plant_airframe();
    let mut plant = RigidPlant::<f64>::new(cfg, |_| airframe, &x0)
        .with_imu(per_period, cfg.sensors.imu.lever_arm);
    let mut onboard = Onboard::new(cfg, seed, &x0);
    let mut truth = Vec::new();
    let steps = (seconds / ts).round() as usize;
    for k in 0..steps {
        let u = rocking(cfg, k as f64 * ts);
        plant.advance(&u, &Vector3::zeros(), &Disturbance::default(), ts);
        let samples = plant.imu_truth(0);
        truth.extend_from_slice(samples);
        let report = onboard.period(samples);
        each(&onboard, &truth, &report);
    }
    Flight { onboard, truth }
}

/// The truth at time `t` (a sample time) in `truth`.
fn truth_at(truth: &[Truth], t: f64) -> &Truth {
    let i = truth.partition_point(|x| x.t < t - 1e-9);
    &truth[i.min(truth.len() - 1)]
}

/// The 15 error components of the delayed estimate against the truth,
/// the biases against the IMU's.
fn error(o: &Onboard, truth: &[Truth]) -> SVector<f64, 15> {
    let (nav, _, t) = o.ins.delayed();
    let x = truth_at(truth, t);
    let mut e = SVector::<f64, 15>::zeros();
    e.fixed_rows_mut::<3>(0).copy_from(&(x.p - nav.p));
    e.fixed_rows_mut::<3>(3).copy_from(&(x.v - nav.v));
    e.fixed_rows_mut::<3>(6)
        .copy_from(&quat_log(&quat_mul(&quat_conj(&nav.q), &x.q)));
    e.fixed_rows_mut::<3>(9).copy_from(&(o.imu.bias.0 - nav.bg));
    e.fixed_rows_mut::<3>(12)
        .copy_from(&(o.imu.bias.1 - nav.ba));
    e
}

fn nees(o: &Onboard, truth: &[Truth]) -> f64 {
    let e = error(o, truth);
    let (_, p, _) = o.ins.delayed();
    let inv = p
        .cholesky()
        .expect("covariance positive definite")
        .inverse();
    (e.transpose() * inv * e)[(0, 0)]
}

/// The two-sided 95 % band of the mean of `n` draws of χ²(dof).
fn band(dof: f64, n: f64) -> (f64, f64) {
    let c = ChiSquared::new(dof * n).unwrap();
    (c.inverse_cdf(0.025) / n, c.inverse_cdf(0.975) / n)
}

/// Without noise the estimate stays on the truth: the strapdown of the
/// trapezoid IMU and the fixes agree with the rigid body's RK4.
#[test]
fn noise_free_estimate_equals_the_truth() {
    for suite in ["mocap", "gps"] {
        let cfg = config(suite, NOISE_FREE);
        let mut worst = (0.0f64, 0.0f64);
        fly(&cfg, 1, 10.0, |o, truth, _| {
            let x = truth.last().unwrap();
            let out = o.ins.output();
            worst.0 = worst.0.max((x.p - out.p).norm());
            worst.1 = worst
                .1
                .max(quat_log(&quat_mul(&quat_conj(&out.q), &x.q)).norm());
        });
        assert!(worst.0 < 1e-4, "{suite}: position off by {} m", worst.0);
        assert!(worst.1 < 1e-4, "{suite}: attitude off by {} rad", worst.1);
    }
}

/// Strapdown alone (no fix after the start) of a noise-free IMU follows
/// the rigid body's trajectory.
#[test]
fn strapdown_of_a_noise_free_imu_reproduces_the_trajectory() {
    let extra = NOISE_FREE
        .replace("[sensors.mocap]\n", "[sensors.mocap]\nrate = 1e-3\n")
        .replace("[estimator]\n", "[estimator]\nno_aid_noise = 0\n");
    let cfg = config("mocap", &extra);
    let f = fly(&cfg, 1, 10.0, |_, _, _| {});
    let x = f.truth.last().unwrap();
    let out = f.onboard.ins.output();
    // No fix (the first would be at 1000 s): 10 s of pure integration
    // from the true start.
    assert_eq!(f.onboard.ins.stats().fused[AidKind::Position as usize], 0);
    let travelled = (x.p - f.truth[0].p).norm();
    assert!(travelled > 0.1, "the vehicle moved {travelled} m");
    let dp = (x.p - out.p).norm();
    let dth = quat_log(&quat_mul(&quat_conj(&out.q), &x.q)).norm();
    assert!(dp < 2e-3, "position drifted {dp} m in 10 s");
    assert!(dth < 1e-5, "attitude drifted {dth} rad in 10 s");
}

/// With motion capture the turn-on biases are found: after 30 s each
/// estimate has taken out most of its bias.
#[test]
fn biases_converge() {
    let extra = "[sensors.imu]\ngyro_turn_on = 0.02\naccel_turn_on = 0.2\n";
    let cfg = config("mocap", extra);
    let f = fly(&cfg, 3, 30.0, |_, _, _| {});
    let (nav, p, _) = f.onboard.ins.delayed();
    let (bg, ba) = f.onboard.imu.bias;
    for i in 0..3 {
        let (eg, ea) = (bg[i] - nav.bg[i], ba[i] - nav.ba[i]);
        assert!(
            eg.abs() < 0.2 * bg[i].abs().max(0.005),
            "gyro {i}: {} vs {}",
            nav.bg[i],
            bg[i]
        );
        assert!(
            ea.abs() < 0.2 * ba[i].abs().max(0.05),
            "accel {i}: {} vs {}",
            nav.ba[i],
            ba[i]
        );
        assert!(p[(9 + i, 9 + i)].sqrt() < 0.2 * 0.02, "gyro bias σ shrank");
    }
}

/// NEES of the delayed estimate and NIS of the fused components, over
/// 100 seeds, inside their 95 % bands, with each suite.
#[test]
fn nees_and_nis_are_consistent_over_seeds() {
    for suite in ["mocap", "gps"] {
        let cfg = config(suite, "[estimator.gates]\nposition = 1e3\nvelocity = 1e3\nattitude = 1e3\nheight = 1e3\nheading = 1e3\n");
        let seeds = 100;
        let (mut nees_sum, mut n_nees) = (0.0, 0.0);
        let (mut nis_sum, mut n_nis) = (0.0, 0.0);
        let mut early_sum = 0.0;
        for seed in 0..seeds {
            // One NEES per flight, at its end (flights are independent;
            // the samples of one flight are not), and one early, at 0.5 s,
            // while the initial σ still shapes the covariance.
            let mut k = 0;
            let f = fly(&cfg, seed, 5.0, |o, truth, _| {
                k += 1;
                if k == 50 {
                    early_sum += nees(o, truth);
                }
            });
            nees_sum += nees(&f.onboard, &f.truth);
            n_nees += 1.0;
            let nis = f.onboard.nis_total;
            nis_sum += nis.sum;
            n_nis += nis.count as f64;
        }
        let (lo, hi) = band(15.0, n_nees);
        let m = nees_sum / n_nees;
        assert!(
            lo <= m && m <= hi,
            "{suite}: mean NEES {m:.2} outside [{lo:.2}, {hi:.2}]"
        );
        // Early, the flights start on the truth (no initial error is drawn
        // but the biases), so an initial σ set too small shows as an NEES
        // above the band. Motion capture has shrunk the covariance to the
        // error by 0.5 s (14.9 measured); GPS has not (8.8: pessimistic,
        // the start being exact), so only its upper bound applies.
        let m = early_sum / n_nees;
        assert!(
            m <= hi && (suite == "gps" || lo <= m),
            "{suite}: mean NEES at 0.5 s {m:.2} outside [{lo:.2}, {hi:.2}]"
        );
        let (lo, hi) = band(1.0, n_nis);
        let m = nis_sum / n_nis;
        assert!(
            lo <= m && m <= hi,
            "{suite}: mean NIS {m:.3} outside [{lo:.3}, {hi:.3}]"
        );
    }
}

/// RMS position (m) and velocity (m/s) error of the output over flights
/// `seeds`, after the first second.
fn output_rms(cfg: &Config, seeds: std::ops::Range<u64>) -> (f64, f64) {
    let (mut sp, mut sv, mut n) = (0.0, 0.0, 0.0);
    for seed in seeds {
        let mut k = 0;
        fly(cfg, seed, 6.0, |o, truth, _| {
            k += 1;
            if k > 100 {
                let x = truth.last().unwrap();
                let out = o.ins.output();
                sp += (x.p - out.p).norm_squared();
                sv += (x.v - out.v).norm_squared();
                n += 1.0;
            }
        });
    }
    ((sp / n).sqrt(), (sv / n).sqrt())
}

/// Fusing a late measurement at the time it was taken beats fusing it as
/// if it were current, with either suite (numbers in docs/sensors.md).
#[test]
fn delayed_fusion_beats_fusing_on_arrival() {
    for suite in ["mocap", "gps"] {
        let delayed = output_rms(&config(suite, ""), 0..20);
        let naive = output_rms(
            &config(suite, "[estimator]\ndelayed_fusion = false\n"),
            0..20,
        );
        eprintln!("{suite}: delayed fusion {delayed:?}, on arrival {naive:?} (RMS m, m/s)");
        // The position error at least halves; the velocity error falls too,
        // less with GPS, whose 0.3 m/s velocity noise dominates it.
        assert!(
            delayed.0 < 0.5 * naive.0,
            "{suite} position: {delayed:?} vs {naive:?}"
        );
        assert!(
            delayed.1 < 0.75 * naive.1,
            "{suite} velocity: {delayed:?} vs {naive:?}"
        );
    }
}

/// A gate of g σ rejects a consistent filter's components at the rate
/// 2(1 − Φ(g)) of a normal innovation: 4.55 % at 2σ, 1.24 % at 2.5σ.
#[test]
fn gates_reject_at_their_false_alarm_rate() {
    use statrs::distribution::Normal;
    let normal = Normal::new(0.0, 1.0).unwrap();
    // At the default 1 mm the motion capture's position is rejected at
    // 5-8 % by a 2σ gate, varying with the seeds far beyond the binomial
    // spread: its innovations are not white there (docs/sensors.md); at
    // 1 cm they are.
    let cm = "[sensors.mocap]\nposition_noise = 0.01\n";
    for (suite, extra, kind, key, gate) in [
        ("mocap", cm, AidKind::Position, "position", 2.0),
        ("mocap", "", AidKind::Attitude, "attitude", 2.5),
        ("gps", "", AidKind::Position, "position", 2.0),
        ("gps", "", AidKind::Velocity, "velocity", 2.0),
        // At 2.5σ the heading rejects 1.45 % (of 19 520) against 1.24 %:
        // its tail is heavier than a normal's (the heading is an atan2 of
        // the field levelled by an estimated tilt); at 2σ it is on rate.
        ("gps", "", AidKind::Heading, "heading", 2.0),
    ] {
        let cfg = config(
            suite,
            &format!("{extra}[estimator.gates]\n{key} = {gate}\n"),
        );
        let (mut fused, mut rejected) = (0u64, 0u64);
        for seed in 0..80 {
            let f = fly(&cfg, seed, 5.0, |_, _, _| {});
            let st = f.onboard.ins.stats();
            fused += st.fused[kind as usize];
            rejected += st.rejected[kind as usize];
        }
        let rate = rejected as f64 / (fused + rejected) as f64;
        let want = 2.0 * (1.0 - normal.cdf(gate));
        eprintln!("{suite} {key} at {gate}σ: {rate:.4} (expected {want:.4})");
        assert!(
            (rate / want - 1.0).abs() < 0.15,
            "{suite} {key} at {gate}σ: rejected {rate:.4} of {} components, expected {want:.4}",
            fused + rejected
        );
    }
}

/// The flight-loop API on an IMU holds the simulator's estimate bit for
/// bit when fed the same samples and measurements, and its controller
/// flies the rigid body to the set point on it.
#[test]
fn imu_flight_controller_flies_on_the_simulators_estimate() {
    use hsmc_core::flight_imu::ImuFlightController;
    use hsmc_core::ins::Nav;
    use hsmc_core::reference::RefSample;
    let cfg = config("mocap", "");
    let kind = hsmc_core::controllers::ControllerKind::Se3;
    let fc_cfg = cfg.flight_config(kind).unwrap();
    let ts = cfg.simulation.ts;
    let mut x0 = State::zeros();
    x0[2] = 1.0;
    let mut fc = ImuFlightController::new(
        &fc_cfg,
        super::onboard::ins_config(&cfg),
        Nav::from_euler(&x0),
        0.0,
    )
    .unwrap();
    let airframe = cfg.plant_airframe();
    let n = (cfg.sensors.imu.rate * ts).round() as usize;
    let mut plant = RigidPlant::<f64>::new(&cfg, |_| airframe, &x0).with_imu(n, [0.0; 3]);
    let mut sim = Onboard::new(&cfg, 5, &x0);
    // The same sensor draws for the flight controller.
    let mut sensors = Onboard::new(&cfg, 5, &x0);
    let target = RefSample::hold([1.0, -0.5, 2.0, 0.3]);
    let mut x = x0;
    for _ in 0..(8.0 / ts) as usize {
        let u = fc.control(&target);
        x = plant.advance(
            &Input::new(u.fz, u.torque[0], u.torque[1], u.torque[2]),
            &Vector3::zeros(),
            &Disturbance::default(),
            ts,
        );
        let truth = plant.imu_truth(0);
        let want = sim.period(truth).estimate;
        for t in truth {
            let m = sensors.imu.sample(t);
            fc.push_imu(&m).unwrap();
            sensors.aiding.observe(t, 1.0 / cfg.sensors.imu.rate);
            let mut aids = Vec::new();
            while let Some(a) = sensors.aiding.arrived(t.t) {
                aids.push(a);
            }
            fc.push_aidings(&aids);
        }
        assert_eq!(fc.estimate(), want);
    }
    for (i, r) in [1.0, -0.5, 2.0].iter().enumerate() {
        assert!((x[i] - r).abs() < 0.05, "axis {i} at {} for {r}", x[i]);
    }
}

/// The IMU EKF's sensor faults: a gyro bias step is learnt as bias, a GPS
/// glitch is rejected by the position gate (and moves an ungated filter
/// metres), a motion-capture dropout is bridged by the IMU and recovered.
#[test]
fn onboard_sensor_faults_act_and_are_handled() {
    // A 0.05 rad/s step on the gyro's z at 2 s: the bias estimate follows.
    let step = "[[faults]]\nkind = \"gyro_bias\"\nvalue = [0.0, 0.0, 0.05]\nstart = 2.0\n";
    let f = fly(&config("mocap", step), 2, 12.0, |_, _, _| {});
    let (nav, _, _) = f.onboard.ins.delayed();
    let want = f.onboard.imu.bias.0.z + 0.05;
    assert!(
        (nav.bg.z - want).abs() < 0.2 * 0.05,
        "bias {} for {want}",
        nav.bg.z
    );
    // A 20 m GPS jump for 1 s at 2 s.
    let glitch = "[[faults]]\nkind = \"gps_glitch\"\noffset = [20.0, 0.0, 0.0]\nstart = 2.0\nduration = 1.0\n";
    let worst = |cfg: &Config| {
        let mut w = 0.0f64;
        let f = fly(cfg, 2, 5.0, |o, truth, _| {
            w = w.max((truth.last().unwrap().p - o.ins.output().p).norm());
        });
        (
            w,
            f.onboard.ins.stats().rejected[AidKind::Position as usize],
        )
    };
    let (gated, rejected) = worst(&config("gps", glitch));
    let ungated = format!("{glitch}[estimator.gates]\nposition = 1e3\n");
    let (open, _) = worst(&config("gps", &ungated));
    assert!(
        rejected >= 10 && gated < 1.5,
        "gated: {gated} m off, {rejected} rejected"
    );
    assert!(
        open > 5.0,
        "ungated, the glitch moves the estimate {open} m"
    );
    // Motion capture out from 1 to 3 s.
    let out = "[[faults]]\nkind = \"mocap_dropout\"\nstart = 1.0\nduration = 2.0\n";
    let mut fused_during = None;
    let mut k = 0;
    let f = fly(&config("mocap", out), 2, 5.0, |o, _, _| {
        k += 1;
        let n = o.ins.stats().fused[AidKind::Position as usize];
        if k == 120 {
            fused_during = Some(n);
        }
        if k == 290 {
            assert_eq!(Some(n), fused_during, "no fix fused during the dropout");
        }
    });
    let x = f.truth.last().unwrap();
    assert!(
        (x.p - f.onboard.ins.output().p).norm() < 5e-3,
        "recovered after the dropout"
    );
}

/// A fault is refused where its sensor does not fly.
#[test]
fn faults_need_their_sensors() {
    let base = Config::default()
        .overlay_toml(
            "[vehicle]\nairframe = \"hummingbird\"\n[plant]\nmodel = \"rigid-body\"\n",
            "t",
        )
        .unwrap();
    let cases = [
        ("[[faults]]\nkind = \"gyro_bias\"\nvalue = [0.0, 0.0, 0.1]\n", "needs the IMU EKF"),
        (
            "[sensors]\nsuite = \"mocap\"\n[estimator]\nkind = \"imu\"\n[[faults]]\nkind = \"dropout\"\n",
            "acts on the paper's measurement",
        ),
        (
            "[sensors]\nsuite = \"mocap\"\n[estimator]\nkind = \"imu\"\n[[faults]]\nkind = \"gps_glitch\"\noffset = [1.0, 0.0, 0.0]\n",
            "needs sensors.suite = \"gps\"",
        ),
    ];
    for (text, needle) in cases {
        let e = base.overlay_toml(text, "f").unwrap_err().to_string();
        assert!(e.contains("faults[0]") && e.contains(needle), "{e}");
    }
}
