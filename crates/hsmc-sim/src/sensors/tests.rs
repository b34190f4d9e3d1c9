use super::*;

fn still(t: f64) -> Truth {
    Truth {
        t,
        gyro: Vector3::zeros(),
        accel: Vector3::new(0.0, 0.0, 9.81),
        p: Vector3::zeros(),
        v: Vector3::zeros(),
        q: [1.0, 0.0, 0.0, 0.0],
    }
}

/// The Allan deviation at τ (s) of `y` sampled at `rate` (non-overlapping
/// clusters).
fn allan(y: &[f64], rate: f64, tau: f64) -> f64 {
    let m = (rate * tau).round() as usize;
    let means: Vec<f64> = y
        .chunks_exact(m)
        .map(|c| c.iter().sum::<f64>() / m as f64)
        .collect();
    let sum: f64 = means.windows(2).map(|w| (w[1] - w[0]).powi(2)).sum();
    (0.5 * sum / (means.len() - 1) as f64).sqrt()
}

/// White noise given as a density reads, at τ = 1 s, its density (the
/// Allan deviation of white noise N at τ is N/√τ), on every axis of both
/// sensors; a σ used per sample without the √rate would miss by √500.
#[test]
fn allan_deviation_at_one_second_equals_the_density() {
    let cfg = ImuConfig {
        gyro_bias_walk: 0.0,
        accel_bias_walk: 0.0,
        gyro_turn_on: 0.0,
        accel_turn_on: 0.0,
        ..ImuConfig::default()
    };
    let mut imu = Imu::new(&cfg, 4);
    let n = (cfg.rate * 1000.0) as usize;
    let mut axes: Vec<Vec<f64>> = (0..6).map(|_| Vec::with_capacity(n)).collect();
    for k in 0..n {
        let s = imu.sample(&still(k as f64 / cfg.rate));
        for i in 0..3 {
            axes[i].push(s.gyro[i]);
            axes[3 + i].push(s.accel[i]);
        }
    }
    for (i, y) in axes.iter().enumerate() {
        let density = if i < 3 {
            cfg.gyro_noise
        } else {
            cfg.accel_noise
        };
        let adev = allan(y, cfg.rate, 1.0);
        assert!(
            (adev / density - 1.0).abs() < 0.1,
            "axis {i}: Allan deviation {adev:.3e} at 1 s against the density {density:.3e}"
        );
    }
}

/// The bias walks as its density says: after T seconds its spread over
/// flights is density·√T.
#[test]
fn bias_random_walk_spreads_with_the_square_root_of_time() {
    let cfg = ImuConfig {
        gyro_noise: 0.0,
        accel_noise: 0.0,
        gyro_turn_on: 0.0,
        accel_turn_on: 0.0,
        ..ImuConfig::default()
    };
    let seconds = 4.0;
    let mut sq = (0.0, 0.0);
    let flights = 400;
    for seed in 0..flights {
        let mut imu = Imu::new(&cfg, seed);
        for k in 0..(cfg.rate * seconds) as usize {
            imu.sample(&still(k as f64 / cfg.rate));
        }
        sq.0 += imu.bias.0.norm_squared() / 3.0;
        sq.1 += imu.bias.1.norm_squared() / 3.0;
    }
    let g = (sq.0 / flights as f64).sqrt() / (cfg.gyro_bias_walk * seconds.sqrt());
    let a = (sq.1 / flights as f64).sqrt() / (cfg.accel_bias_walk * seconds.sqrt());
    assert!((g - 1.0).abs() < 0.1 && (a - 1.0).abs() < 0.1, "{g} {a}");
}

/// An IMU without noise or biases.
fn noise_free() -> ImuConfig {
    ImuConfig {
        gyro_noise: 0.0,
        accel_noise: 0.0,
        gyro_bias_walk: 0.0,
        accel_bias_walk: 0.0,
        gyro_turn_on: 0.0,
        accel_turn_on: 0.0,
        ..ImuConfig::default()
    }
}

/// Range and quantisation act on the reading.
#[test]
fn saturation_and_quantisation() {
    let cfg = ImuConfig {
        accel_range: 20.0,
        gyro_lsb: 0.01,
        ..noise_free()
    };
    let mut imu = Imu::new(&cfg, 1);
    let mut x = still(0.002);
    x.accel = Vector3::new(0.0, -35.0, 9.81);
    x.gyro = Vector3::new(0.123, -0.456, 0.0);
    let s = imu.sample(&x);
    assert_eq!(s.accel, [0.0, -20.0, 9.81]);
    assert_eq!(s.clipped, [false, true, false]);
    assert_eq!(s.gyro, [0.12, -0.46, 0.0]);
}

/// Each sensor of a suite reports at its rate, and its measurements
/// arrive its delay late, stamped with the time they were taken (or with
/// the arrival, without delayed fusion).
#[test]
fn aiding_sensors_keep_their_rates_and_delays() {
    let cfg = SensorsConfig {
        suite: SensorSuite::Gps,
        ..SensorsConfig::default()
    };
    for delayed in [true, false] {
        let mut aiding = AidingSensors::new(&cfg, delayed, 1);
        let mut got = Vec::new();
        for k in 1..=1000 {
            let t = k as f64 * 0.002;
            aiding.observe(&still(t), 0.002);
            while let Some(a) = aiding.arrived(t) {
                got.push((t, a));
            }
        }
        let count = |f: fn(&Aid) -> bool| got.iter().filter(|(_, a)| f(&a.aid)).count();
        // 2 s: GPS at 10 Hz (0.1 to 1.8 s; the last 0.11 s still in
        // flight), the baro and the magnetometer at 50 Hz (0.02 to 2 s).
        assert_eq!(count(|a| matches!(a, Aid::Position { .. })), 18);
        assert_eq!(count(|a| matches!(a, Aid::Velocity { .. })), 18);
        assert_eq!(count(|a| matches!(a, Aid::Height { .. })), 100);
        assert_eq!(count(|a| matches!(a, Aid::Magnetometer { .. })), 100);
        for (arrived, a) in &got {
            if let Aid::Position { .. } = a.aid {
                let late = arrived - a.t;
                let want = if delayed { cfg.gps.delay } else { 0.0 };
                assert!(
                    (late - want).abs() < 1e-6,
                    "arrived {late} s after its stamp"
                );
            }
        }
    }
}

/// A cut full scale clips the accelerometer while it acts; a gyro bias
/// step adds to the reading.
#[test]
fn accel_saturation_and_gyro_bias_faults() {
    let mut imu = Imu::new(&noise_free(), 1);
    let f = ImuFaultState {
        gyro_bias: Vector3::new(0.0, 0.0, 0.2),
        accel_range: Some(8.0),
        ..ImuFaultState::default()
    };
    let s = imu.sample_faulty(&still(0.002), &f);
    assert_eq!(s.accel, [0.0, 0.0, 8.0]);
    assert_eq!(
        s.clipped,
        [false, false, true],
        "the driver flags the clipped axis"
    );
    assert_eq!(s.gyro, [0.0, 0.0, 0.2]);
    let s = imu.sample(&still(0.004));
    assert_eq!(s.accel, [0.0, 0.0, 9.81]);
    assert_eq!(s.clipped, [false; 3]);
}

/// A motion-capture dropout sends no fix while it acts, and the fixes
/// after it are those of the fault-free flight of the same seed; a GPS
/// glitch moves the position by its offset and leaves the velocity.
#[test]
fn mocap_dropout_and_gps_glitch_faults() {
    let fly = |suite, f: &dyn Fn(f64) -> ImuFaultState| {
        let cfg = SensorsConfig {
            suite,
            ..SensorsConfig::default()
        };
        let mut aiding = AidingSensors::new(&cfg, true, 3);
        let mut got = Vec::new();
        for k in 1..=500 {
            let t = k as f64 * 0.002;
            aiding.observe_faulty(&still(t), 0.002, &f(t));
            while let Some(a) = aiding.arrived(t) {
                got.push(a);
            }
        }
        got
    };
    let clean = fly(SensorSuite::Mocap, &|_| ImuFaultState::default());
    let out = fly(SensorSuite::Mocap, &|t| ImuFaultState {
        mocap_out: (0.3..0.6).contains(&t),
        ..ImuFaultState::default()
    });
    let taken = |a: &Aiding| a.t;
    assert!(out.iter().all(|a| !(0.3..0.6).contains(&taken(a))));
    let after: Vec<_> = clean.iter().filter(|a| a.t >= 0.6).collect();
    assert!(after.len() > 40);
    assert_eq!(after, out.iter().filter(|a| a.t >= 0.6).collect::<Vec<_>>());
    assert_eq!(
        out.len() + 2 * 30,
        clean.len(),
        "30 fixes of position and attitude dropped"
    );

    let clean = fly(SensorSuite::Gps, &|_| ImuFaultState::default());
    let glitch = fly(SensorSuite::Gps, &|_| ImuFaultState {
        gps_offset: Vector3::new(10.0, 0.0, 0.0),
        ..ImuFaultState::default()
    });
    assert_eq!(clean.len(), glitch.len());
    let mut positions = 0;
    for (c, g) in clean.iter().zip(&glitch) {
        match (&c.aid, &g.aid) {
            (Aid::Position { p: a, .. }, Aid::Position { p: b, .. }) => {
                positions += 1;
                assert!((b[0] - a[0] - 10.0).abs() < 1e-9 && b[1] == a[1] && b[2] == a[2]);
            }
            _ => assert_eq!(c, g),
        }
    }
    // Taken at 0.1..0.8 s and arrived 0.11 s later within the 1 s.
    assert_eq!(positions, 8);
}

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
                    att.push(hsmc_core::ins::nav::quat_log(&q));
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
