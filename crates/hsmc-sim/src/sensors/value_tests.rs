//! Values the sensors' settings give, by moments over many readings and
//! pinned for a seed: each noise setting's spread and reported σ, faults
//! acting together, the barometer's drift, the first readings of seed 1.

use super::tests::{noise_free, still};
use super::*;
use hsmc_core::ins::Aid;
/// Mean and sample standard deviation.
fn moments(v: &[f64]) -> (f64, f64) {
    let n = v.len() as f64;
    let m = v.iter().sum::<f64>() / n;
    (
        m,
        (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0)).sqrt(),
    )
}

/// Each aiding sensor's noise setting is the spread of its readings about
/// a still truth and the σ it reports, axis by axis, each setting given a
/// value of its own (so a swapped field shows): over 5000 readings each,
/// the sample σ within 5 % (its relative standard error is 1 %), the mean
/// within 4 standard errors of the truth; the baro without drift.
#[test]
fn aiding_noise_settings_set_each_readings_spread_and_reported_sigma() {
    let mut cfg = SensorsConfig {
        suite: SensorSuite::Gps,
        ..SensorsConfig::default()
    };
    cfg.gps.rate = 50.0;
    cfg.gps.position_noise = [0.3, 0.5, 0.9];
    cfg.gps.velocity_noise = 0.2;
    cfg.baro.noise = 0.4;
    cfg.baro.drift = 0.0;
    cfg.mag.noise = 0.02;
    cfg.mag.field = [0.3, 0.1, -0.4];
    let mut aiding = AidingSensors::new(&cfg, true, 5);
    let (mut pos, mut vel, mut z, mut mag) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for k in 1..=50_000 {
        let t = k as f64 * 0.002;
        aiding.observe(&still(t), 0.002);
        while let Some(a) = aiding.arrived(t) {
            match a.aid {
                Aid::Position { p, sigma } => {
                    assert_eq!(sigma, [0.3, 0.5, 0.9]);
                    pos.push(p);
                }
                Aid::Velocity { v, sigma } => {
                    assert_eq!(sigma, [0.2; 3]);
                    vel.push(v);
                }
                Aid::Height { z: h, sigma } => {
                    assert_eq!(sigma, 0.4);
                    z.push(h);
                }
                Aid::Magnetometer { m, sigma } => {
                    assert_eq!(sigma, 0.02 / 0.1f64.hypot(0.3));
                    mag.push(m);
                }
                Aid::Attitude { .. } => panic!("GPS suite gives no attitude"),
                Aid::Horizontal { .. } => panic!("GPS suite gives its height"),
            }
        }
    }
    let check = |what: &str, v: Vec<f64>, truth: f64, sigma: f64| {
        assert!(v.len() >= 4900, "{what}: {} readings", v.len());
        let (m, s) = moments(&v);
        assert!((s / sigma - 1.0).abs() < 0.05, "{what}: σ {s}, set {sigma}");
        assert!(
            (m - truth).abs() < 4.0 * sigma / (v.len() as f64).sqrt(),
            "{what}: mean {m}, truth {truth}"
        );
    };
    for i in 0..3 {
        check(
            "gps position",
            pos.iter().map(|p| p[i]).collect(),
            0.0,
            cfg.gps.position_noise[i],
        );
        check("gps velocity", vel.iter().map(|v| v[i]).collect(), 0.0, 0.2);
        check(
            "magnetometer",
            mag.iter().map(|m| m[i]).collect(),
            cfg.mag.field[i],
            0.02,
        );
    }
    check("baro", z, 0.0, 0.4);

    // Motion capture: position σ per axis, and the attitude's rotation
    // vector σ per axis.
    let mut cfg = SensorsConfig {
        suite: SensorSuite::Mocap,
        ..SensorsConfig::default()
    };
    cfg.mocap.position_noise = 0.004;
    cfg.mocap.attitude_noise = 0.03;
    let mut aiding = AidingSensors::new(&cfg, true, 6);
    let (mut pos, mut att) = (Vec::new(), Vec::new());
    for k in 1..=25_000 {
        let t = k as f64 * 0.002;
        aiding.observe(&still(t), 0.002);
        while let Some(a) = aiding.arrived(t) {
            match a.aid {
                Aid::Position { p, sigma } => {
                    assert_eq!(sigma, [0.004; 3]);
                    pos.push(p);
                }
                Aid::Attitude { q, sigma } => {
                    assert_eq!(sigma, 0.03);
                    att.push(hsmc_core::quat::quat_log(&q));
                }
                _ => panic!("motion capture gives position and attitude only"),
            }
        }
    }
    for i in 0..3 {
        check(
            "mocap position",
            pos.iter().map(|p| p[i]).collect(),
            0.0,
            0.004,
        );
        check(
            "mocap attitude",
            att.iter().map(|a| a[i]).collect(),
            0.0,
            0.03,
        );
    }
}

/// Faults of one kind acting together add (two gyro bias steps, two GPS
/// glitches), the tightest of two accelerometer cuts wins, and each acts
/// only inside its window.
#[test]
fn faults_acting_together_add_and_act_in_their_windows() {
    use crate::faults::{Fault, FaultConfig};
    let at = |fault, start, duration| FaultConfig {
        fault,
        start,
        duration,
    };
    let faults = [
        at(
            Fault::GyroBias {
                value: [0.1, 0.0, -0.05],
            },
            1.0,
            2.0,
        ),
        at(
            Fault::GyroBias {
                value: [0.0, 0.2, 0.01],
            },
            2.0,
            0.0,
        ),
        at(
            Fault::GpsGlitch {
                offset: [1.0, 0.0, 0.0],
            },
            0.0,
            0.0,
        ),
        at(
            Fault::GpsGlitch {
                offset: [0.5, -2.0, 0.0],
            },
            0.0,
            0.0,
        ),
        at(Fault::AccelSaturation { range: 30.0 }, 0.0, 0.0),
        at(Fault::AccelSaturation { range: 12.0 }, 0.0, 0.0),
    ];
    let s = ImuFaultState::at(&faults, 2.5);
    assert!(
        (s.gyro_bias - Vector3::new(0.1, 0.2, -0.04)).norm() < 1e-15,
        "{:?}",
        s.gyro_bias
    );
    assert_eq!(s.gps_offset, Vector3::new(1.5, -2.0, 0.0));
    assert_eq!(s.accel_range, Some(12.0));
    assert!(!s.mocap_out);
    assert_eq!(ImuFaultState::at(&faults, 0.5).gyro_bias, Vector3::zeros());
    assert_eq!(
        ImuFaultState::at(&faults, 3.5).gyro_bias,
        Vector3::new(0.0, 0.2, 0.01)
    );
}

/// An accelerometer without a full scale of its own (range 0) is cut by a
/// saturation fault all the same, and flags the axis.
#[test]
fn a_cut_applies_to_an_accelerometer_without_a_full_scale() {
    let mut cfg = noise_free();
    cfg.accel_range = 0.0;
    let mut imu = Imu::new(&cfg, 1);
    let cut = ImuFaultState {
        accel_range: Some(8.0),
        ..ImuFaultState::default()
    };
    let s = imu.sample_faulty(&still(0.002), &cut);
    assert_eq!(
        (s.accel, s.clipped),
        ([0.0, 0.0, 8.0], [false, false, true])
    );
    let s = imu.sample(&still(0.004));
    assert_eq!((s.accel, s.clipped), ([0.0, 0.0, 9.81], [false; 3]));
}

/// The barometer's drift walks as its density says: over 400 flights its
/// spread after 100 s is drift·√100 (within 12 %: the relative standard
/// error of a σ from 400 draws is 3.5 %), its mean 0.
#[test]
fn baro_drift_spreads_with_the_square_root_of_time() {
    let mut cfg = SensorsConfig {
        suite: SensorSuite::Gps,
        ..SensorsConfig::default()
    };
    cfg.baro.noise = 1e-9;
    cfg.baro.drift = 0.01;
    cfg.baro.rate = 1.0;
    let ends: Vec<f64> = (0..400)
        .map(|seed| {
            let mut aiding = AidingSensors::new(&cfg, true, seed);
            let mut last = f64::NAN;
            for k in 1..=10_000 {
                let t = k as f64 * 0.01;
                aiding.observe(&still(t), 0.01);
                while let Some(a) = aiding.arrived(t) {
                    if let Aid::Height { z, .. } = a.aid {
                        last = z;
                    }
                }
            }
            last
        })
        .collect();
    let (m, s) = moments(&ends);
    let want = 0.01 * 100f64.sqrt();
    assert!((s / want - 1.0).abs() < 0.12, "spread {s}, want {want}");
    assert!(m.abs() < 4.0 * want / 20.0, "mean {m}");
}

/// The first samples of a flight's IMU are pinned for seed 1 (the default
/// IMU: white noise, bias walk and turn-on bias drawn from the seed's
/// stream): a change of stream, order or sign of any draw changes every
/// published onboard-sensor run (re-pin only on purpose).
#[test]
fn the_imu_readings_of_a_seed_are_pinned() {
    let mut imu = Imu::new(&ImuConfig::default(), 1);
    let s: Vec<ImuSample> = (1..=2)
        .map(|k| imu.sample(&still(k as f64 * 0.002)))
        .collect();
    let want = [
        (
            [
                0.007948964911527134,
                0.02240272619474938,
                -0.01456194454083863,
            ],
            [0.21974438215519326, -0.7810928014476823, 8.578314070652153],
        ),
        (
            [
                -0.04560033717006419,
                -0.03193271977813816,
                0.0024771406644131166,
            ],
            [1.0840653906375142, -0.8502838435864418, 11.210985314401626],
        ),
    ];
    for (got, (gyro, accel)) in s.iter().zip(want) {
        assert_eq!((got.gyro, got.accel), (gyro, accel));
    }
}

/// The first reading of each aiding sensor of seed 1, pinned (GPS
/// position and velocity, baro, magnetometer; then motion capture), over
/// a truth away from zero: the noise drawn, its sign and the truth it is
/// added to (re-pin only on purpose).
#[test]
fn the_aiding_readings_of_a_seed_are_pinned() {
    let moving = |t: f64| Truth {
        p: Vector3::new(1.0, 2.0, 3.0),
        v: Vector3::new(0.1, 0.2, 0.3),
        ..still(t)
    };
    let mut got = Vec::new();
    for suite in [SensorSuite::Gps, SensorSuite::Mocap] {
        let cfg = SensorsConfig {
            suite,
            ..SensorsConfig::default()
        };
        let mut aiding = AidingSensors::new(&cfg, true, 1);
        let mut seen = std::collections::BTreeSet::new();
        for k in 1..=200 {
            let t = k as f64 * 0.002;
            aiding.observe(&moving(t), 0.002);
            while let Some(a) = aiding.arrived(t) {
                let (kind, v): (&str, Vec<f64>) = match a.aid {
                    Aid::Position { p, .. } => ("position", p.to_vec()),
                    Aid::Velocity { v, .. } => ("velocity", v.to_vec()),
                    Aid::Height { z, .. } => ("height", vec![z]),
                    Aid::Magnetometer { m, .. } => ("magnetometer", m.to_vec()),
                    Aid::Attitude { q, .. } => ("attitude", q.to_vec()),
                    Aid::Horizontal { p, .. } => ("horizontal", p.to_vec()),
                };
                if seen.insert(kind) {
                    got.push((kind, v));
                }
            }
        }
    }
    let want: [(&str, &[f64]); 6] = [
        ("height", &[2.8662856298516393]),
        (
            "magnetometer",
            &[
                0.20464604277505868,
                -0.002093981697063043,
                -0.429451582238526,
            ],
        ),
        (
            "position",
            &[0.5893755772256857, 1.886204611207199, 4.296483464969575],
        ),
        (
            "velocity",
            &[0.27082365649042023, 0.10683166849922415, 0.6233813041316706],
        ),
        (
            "position",
            &[1.0002954432604976, 2.000071883659068, 2.999923391275778],
        ),
        (
            "attitude",
            &[
                0.9999937214104317,
                0.003462024528378444,
                -0.0003586896124831093,
                -0.0006654830144674322,
            ],
        ),
    ];
    assert_eq!(got.len(), want.len());
    for ((kind, v), (k, w)) in got.iter().zip(want) {
        assert_eq!((*kind, v.as_slice()), (k, w));
    }
}
