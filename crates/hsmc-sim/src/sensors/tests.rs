use super::*;
use hsmc_core::ins::{Aid, Aiding};

pub(super) fn still(t: f64) -> Truth {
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
pub(super) fn noise_free() -> ImuConfig {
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
