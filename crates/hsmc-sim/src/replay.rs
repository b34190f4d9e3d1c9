//! A recorded flight replayed through the IMU EKF: IMU and magnetometer
//! samples in, the attitude at each IMU sample out. The front end reads
//! the log (`hsmc estimate --ulog`) and converts it to the project's
//! frames first: world x, y, z up; body x forward, y left, z up.

use hsmc_core::ins::filter::ProcessNoise;
use hsmc_core::ins::{Aid, Aiding, Gates, ImuSample, Ins, InsConfig, InsStats, Nav};

/// The settings of a replay without position aiding. Sources: the IMU
/// noise is PX4 EKF2's (`EKF2_GYR_NOISE` 0.015 rad/s, `EKF2_ACC_NOISE`
/// 0.35 m/s², `EKF2_GYR_B_NOISE` 0.001 rad/s², `EKF2_ACC_B_NOISE`
/// 0.003 m/s³, each per step of its 10 ms prediction, so densities
/// σ·√0.01 s), the initial bias σ `EKF2_GBIAS_INIT` 0.1 rad/s and
/// `EKF2_ABIAS_INIT` 0.2 m/s², the magnetometer gate `EKF2_MAG_GATE` 3σ;
/// the constant-position σ is ours (docs/sensors.md).
pub fn replay_config(declination: f64, heading_only: bool) -> InsConfig {
    let gates = Gates {
        heading: 3.0,
        ..Gates::all(5.0)
    };
    InsConfig {
        noise: ProcessNoise {
            gyro: 1.5e-3,
            accel: 3.5e-2,
            gyro_bias: 1e-4,
            accel_bias: 3e-4,
        },
        initial_sigma: [0.5, 0.5, 0.1, 0.1, 0.2],
        gravity: 9.80665,
        horizon: 0.0,
        predict_period: 0.01,
        gates,
        no_aid_sigma: 0.5,
        no_aid_timeout: 0.0,
        declination,
        mag_heading_only: heading_only,
        // A log's IMU: its range and period are not in the log.
        imu: hsmc_core::ins::ImuLimits::NONE,
    }
}

/// The mean of the vectors `v`; `None` without any.
pub fn mean3(v: impl IntoIterator<Item = [f64; 3]>) -> Option<[f64; 3]> {
    let (mut s, mut n) = ([0.0; 3], 0.0);
    for x in v {
        for i in 0..3 {
            s[i] += x[i];
        }
        n += 1.0;
    }
    (n > 0.0).then(|| s.map(|c| c / n))
}

/// Roll, pitch and yaw (rad, ZYX) of a quaternion (w, x, y, z).
pub fn euler(q: &[f64; 4]) -> [f64; 3] {
    let zero = hsmc_core::nalgebra::Vector3::zeros();
    let e = hsmc_core::quat::euler_state_of(&zero, &zero, q, &zero);
    [e[3], e[4], e[5]]
}

/// The roll, pitch and yaw in PX4's frames (body forward-right-down to
/// north-east-down) of the project's attitude `q` (body forward-left-up
/// to x north, y west, z up): both frames rotated by π about x, so the
/// roll is kept and the pitch and yaw negated.
pub fn px4_euler(q: &[f64; 4]) -> [f64; 3] {
    let e = euler(q);
    [e[0], -e[1], -e[2]]
}

/// One magnetometer sample: time (s) and the field in the body frame
/// (gauss).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MagSample {
    pub t: f64,
    pub m: [f64; 3],
}

/// What a replay gives: the attitude (w, x, y, z) after each IMU sample,
/// and the estimator's counts.
pub struct Replay {
    pub attitude: Vec<(f64, [f64; 4])>,
    pub stats: InsStats,
    /// The state after the last sample (its biases).
    pub last: Nav,
}

/// Replays `imu` (in time order) and `mag` through the estimator `cfg`,
/// levelled on the mean of the first `align` seconds of accelerometer and
/// magnetometer; each magnetometer sample is fused with heading σ
/// `mag_sigma` (rad) at the first IMU sample at or after it.
pub fn replay(
    imu: &[ImuSample],
    mag: &[MagSample],
    cfg: InsConfig,
    mag_sigma: f64,
    align: f64,
) -> Replay {
    let Some(first) = imu.first() else {
        return Replay {
            attitude: Vec::new(),
            stats: InsStats::default(),
            last: Nav::default(),
        };
    };
    let t_end = first.t + align;
    let accel =
        mean3(imu.iter().take_while(|s| s.t <= t_end).map(|s| s.accel)).unwrap_or(first.accel);
    let field = mean3(mag.iter().take_while(|s| s.t <= t_end).map(|s| s.m));
    let mut ins: Ins = Ins::aligned(cfg, &accel, field.as_ref(), first.t);
    let mut next_mag = mag.iter().peekable();
    let mut attitude = Vec::with_capacity(imu.len());
    for s in &imu[1..] {
        // Refusals (a repeated time stamp) are counted in the statistics.
        let _ = ins.push_imu(s);
        while let Some(m) = next_mag.next_if(|m| m.t <= s.t) {
            let aid = Aid::Magnetometer {
                m: m.m,
                sigma: mag_sigma,
            };
            let _ = ins.push_aiding(&Aiding { t: s.t, aid });
        }
        attitude.push((s.t, ins.output().q));
    }
    Replay {
        attitude,
        stats: *ins.stats(),
        last: *ins.output(),
    }
}
