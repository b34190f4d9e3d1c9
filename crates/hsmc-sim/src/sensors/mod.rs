//! The simulated sensors of the onboard estimator: an IMU with white
//! noise, bias random walk, turn-on bias, range and quantisation, and the
//! aiding sensors (motion capture, GPS, barometer, magnetometer), each at
//! its rate and delay. Each flight draws from streams of its own seed.

mod aiding;
mod baro;
mod config;
mod gps;
mod mag;
mod mocap;
#[cfg(feature = "example-sensor")]
mod range;
mod table;
pub use aiding::{AidingSensor, AidingSensors, Draws};
pub use baro::BaroConfig;
pub use config::*;
pub use gps::GpsConfig;
pub use mag::MagConfig;
pub use mocap::MocapConfig;
#[cfg(feature = "example-sensor")]
pub use range::RangeConfig;
pub use table::{AidingKind, SensorSuite, SensorsConfig};

use crate::noise::stream;
use hsmc_core::ins::ImuSample;
use hsmc_core::nalgebra::Vector3;
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;

const IMU_STREAM: u64 = 8;
const AIDING_STREAM: u64 = 9;

fn normal(rng: &mut ChaCha8Rng) -> f64 {
    rng.sample::<f64, _>(StandardNormal)
}

fn normal3(rng: &mut ChaCha8Rng) -> Vector3<f64> {
    Vector3::new(normal(rng), normal(rng), normal(rng))
}

/// The true motion at an IMU sample: its interval's mean body rate and
/// specific force at the IMU, and the pose and velocity at its end.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Truth {
    pub t: f64,
    pub gyro: Vector3<f64>,
    pub accel: Vector3<f64>,
    pub p: Vector3<f64>,
    pub v: Vector3<f64>,
    pub q: [f64; 4],
}

/// The faults acting on the IMU and the aiding sensors at one instant
/// (`[[faults]]` kinds gyro_bias, accel_saturation, gps_glitch,
/// mocap_dropout).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ImuFaultState {
    /// Added to the gyro (rad/s).
    pub gyro_bias: Vector3<f64>,
    /// The accelerometer's full scale while cut (m/s²).
    pub accel_range: Option<f64>,
    /// Added to the GPS position (m).
    pub gps_offset: Vector3<f64>,
    pub mocap_out: bool,
}

impl ImuFaultState {
    /// What `faults` (any kinds; the others are ignored) do at `t`.
    pub fn at(faults: &[crate::faults::FaultConfig], t: f64) -> Self {
        use crate::faults::Fault;
        let mut s = Self::default();
        for f in faults.iter().filter(|f| f.active(t)) {
            match &f.fault {
                Fault::GyroBias { value } => s.gyro_bias += Vector3::from(*value),
                Fault::AccelSaturation { range } => {
                    s.accel_range = Some(s.accel_range.map_or(*range, |r: f64| r.min(*range)))
                }
                Fault::GpsGlitch { offset } => s.gps_offset += Vector3::from(*offset),
                Fault::MocapDropout {} => s.mocap_out = true,
                _ => {}
            }
        }
        s
    }
}

/// The IMU's errors as they evolve.
pub struct Imu {
    sigma: (f64, f64),
    walk: (f64, f64),
    /// The biases now (rad/s, m/s²).
    pub bias: (Vector3<f64>, Vector3<f64>),
    range: (f64, f64),
    lsb: (f64, f64),
    rng: ChaCha8Rng,
}

/// Saturated to ±`range` and rounded to `lsb` (each 0: not).
fn finish(v: Vector3<f64>, range: f64, lsb: f64) -> [f64; 3] {
    v.map(|c| {
        let c = if range > 0.0 {
            c.clamp(-range, range)
        } else {
            c
        };
        if lsb > 0.0 {
            (c / lsb).round() * lsb
        } else {
            c
        }
    })
    .into()
}

impl Imu {
    pub fn new(cfg: &ImuConfig, seed: u64) -> Self {
        let dt = 1.0 / cfg.rate;
        let mut rng = stream(seed, IMU_STREAM);
        let bias = (
            normal3(&mut rng) * cfg.gyro_turn_on,
            normal3(&mut rng) * cfg.accel_turn_on,
        );
        Self {
            sigma: (
                cfg.gyro_noise * cfg.rate.sqrt(),
                cfg.accel_noise * cfg.rate.sqrt(),
            ),
            walk: (
                cfg.gyro_bias_walk * dt.sqrt(),
                cfg.accel_bias_walk * dt.sqrt(),
            ),
            bias,
            range: (cfg.gyro_range, cfg.accel_range),
            lsb: (cfg.gyro_lsb, cfg.accel_lsb),
            rng,
        }
    }

    /// What the IMU reads of the true motion `x`.
    pub fn sample(&mut self, x: &Truth) -> ImuSample {
        self.sample_faulty(x, &ImuFaultState::default())
    }

    /// [`Self::sample`] with the faults `f` acting.
    pub fn sample_faulty(&mut self, x: &Truth, f: &ImuFaultState) -> ImuSample {
        let r = &mut self.rng;
        self.bias.0 += normal3(r) * self.walk.0;
        self.bias.1 += normal3(r) * self.walk.1;
        let gyro = x.gyro + self.bias.0 + f.gyro_bias + normal3(r) * self.sigma.0;
        let accel = x.accel + self.bias.1 + normal3(r) * self.sigma.1;
        let accel_range = match (self.range.1 > 0.0, f.accel_range) {
            (_, None) => self.range.1,
            (false, Some(cut)) => cut,
            (true, Some(cut)) => self.range.1.min(cut),
        };
        // The driver flags an axis that reached its full scale.
        let clipped = core::array::from_fn(|i| accel_range > 0.0 && accel[i].abs() >= accel_range);
        ImuSample {
            t: x.t,
            gyro: finish(gyro, self.range.0, self.lsb.0),
            accel: finish(accel, accel_range, self.lsb.1),
            clipped,
        }
    }
}

#[cfg(test)]
mod tests;
#[cfg(test)]
mod value_tests;
