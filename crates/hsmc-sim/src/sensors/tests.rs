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

/// Range and quantisation act on the reading.
#[test]
fn saturation_and_quantisation() {
    let cfg = ImuConfig {
        gyro_noise: 0.0,
        accel_noise: 0.0,
        gyro_bias_walk: 0.0,
        accel_bias_walk: 0.0,
        gyro_turn_on: 0.0,
        accel_turn_on: 0.0,
        accel_range: 20.0,
        gyro_lsb: 0.01,
        ..ImuConfig::default()
    };
    let mut imu = Imu::new(&cfg, 1);
    let mut x = still(0.002);
    x.accel = Vector3::new(0.0, -35.0, 9.81);
    x.gyro = Vector3::new(0.123, -0.456, 0.0);
    let s = imu.sample(&x);
    assert_eq!(s.accel, [0.0, -20.0, 9.81]);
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
