//! The simulated sensors of the onboard estimator: an IMU with white
//! noise, bias random walk, turn-on bias, range and quantisation, and the
//! aiding sensors (motion capture, GPS, barometer, magnetometer), each at
//! its rate and delay. Each flight draws from streams of its own seed.

mod config;
pub use config::*;

use crate::noise::stream;
use hsmc_core::ins::{Aid, Aiding, ImuSample};
use hsmc_core::nalgebra::Vector3;
use hsmc_core::quat::rotation;
use hsmc_core::quat::{quat_exp, quat_mul};
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use std::collections::VecDeque;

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

/// One aiding sensor's schedule: its next sample time and period.
#[derive(Clone, Copy, Debug)]
struct Schedule {
    next: f64,
    period: f64,
    delay: f64,
}

impl Schedule {
    /// The first sample one period after the start: the samples then fall
    /// on the estimator's prediction ticks wherever the rates divide.
    fn new(rate: f64, delay: f64) -> Self {
        Self {
            next: 1.0 / rate,
            period: 1.0 / rate,
            delay,
        }
    }

    /// Whether a sample is due at `t` (and the next scheduled).
    fn due(&mut self, t: f64) -> bool {
        if t + 1e-9 < self.next {
            return false;
        }
        while self.next <= t + 1e-9 {
            self.next += self.period;
        }
        true
    }
}

/// The aiding sensors of a suite, with the measurements on their way.
pub struct AidingSensors {
    cfg: SensorsConfig,
    schedules: Vec<(Schedule, Kind)>,
    rng: ChaCha8Rng,
    baro_drift: f64,
    /// Measurements taken and not yet arrived: (arrival, measurement).
    in_flight: VecDeque<(f64, Aiding)>,
    /// Stamp each measurement with its arrival instead of its time.
    stamp_arrival: bool,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Kind {
    Mocap,
    Gps,
    Baro,
    Mag,
}

impl AidingSensors {
    pub fn new(cfg: &SensorsConfig, delayed_fusion: bool, seed: u64) -> Self {
        let s = |rate, delay, k| (Schedule::new(rate, delay), k);
        let schedules = match cfg.suite {
            SensorSuite::Paper => vec![],
            SensorSuite::Mocap => vec![s(cfg.mocap.rate, cfg.mocap.delay, Kind::Mocap)],
            SensorSuite::Gps => vec![
                s(cfg.gps.rate, cfg.gps.delay, Kind::Gps),
                s(cfg.baro.rate, cfg.baro.delay, Kind::Baro),
                s(cfg.mag.rate, cfg.mag.delay, Kind::Mag),
            ],
        };
        Self {
            cfg: cfg.clone(),
            schedules,
            rng: stream(seed, AIDING_STREAM),
            baro_drift: 0.0,
            in_flight: VecDeque::new(),
            stamp_arrival: !delayed_fusion,
        }
    }

    /// Takes the measurements due at `x.t` of the true motion `x`.
    pub fn observe(&mut self, x: &Truth, dt: f64) {
        self.observe_faulty(x, dt, &ImuFaultState::default())
    }

    /// [`Self::observe`] with the faults `f` acting.
    pub fn observe_faulty(&mut self, x: &Truth, dt: f64, f: &ImuFaultState) {
        let Self {
            cfg: c,
            schedules,
            rng: r,
            baro_drift,
            in_flight,
            stamp_arrival,
        } = self;
        *baro_drift += c.baro.drift * dt.sqrt() * normal(r);
        for (sched, kind) in schedules.iter_mut() {
            if !sched.due(x.t) {
                continue;
            }
            let mut out = |aid: Aid| {
                let arrival = x.t + sched.delay;
                let t = if *stamp_arrival { arrival } else { x.t };
                in_flight.push_back((arrival, Aiding { t, aid }));
            };
            match kind {
                Kind::Mocap => {
                    let m = &c.mocap;
                    let p = x.p + normal3(r) * m.position_noise;
                    let q = quat_mul(&x.q, &quat_exp(&(normal3(r) * m.attitude_noise)));
                    // A dropped fix still draws its noise, so that the
                    // later fixes are those of the fault-free flight.
                    if !f.mocap_out {
                        out(Aid::Position {
                            p: p.into(),
                            sigma: [m.position_noise; 3],
                        });
                        out(Aid::Attitude {
                            q,
                            sigma: m.attitude_noise,
                        });
                    }
                }
                Kind::Gps => {
                    let g = &c.gps;
                    let n = normal3(r);
                    let p =
                        x.p + f.gps_offset + Vector3::from_fn(|i, _| n[i] * g.position_noise[i]);
                    out(Aid::Position {
                        p: p.into(),
                        sigma: g.position_noise,
                    });
                    let v = x.v + normal3(r) * g.velocity_noise;
                    out(Aid::Velocity {
                        v: v.into(),
                        sigma: [g.velocity_noise; 3],
                    });
                }
                Kind::Baro => {
                    let z = x.p.z + *baro_drift + normal(r) * c.baro.noise;
                    out(Aid::Height {
                        z,
                        sigma: c.baro.noise,
                    });
                }
                Kind::Mag => {
                    let field = Vector3::from(c.mag.field);
                    let m = rotation(&x.q).transpose() * field + normal3(r) * c.mag.noise;
                    out(Aid::Magnetometer {
                        m: m.into(),
                        sigma: c.mag.heading_sigma(),
                    });
                }
            }
        }
        // Delays differ between sensors: keep the queue in arrival order.
        in_flight
            .make_contiguous()
            .sort_by(|a, b| a.0.total_cmp(&b.0));
    }

    /// The next measurement that has arrived by `t`.
    pub fn arrived(&mut self, t: f64) -> Option<Aiding> {
        match self.in_flight.front() {
            Some((arrival, _)) if *arrival <= t + 1e-9 => {
                self.in_flight.pop_front().map(|(_, a)| a)
            }
            _ => None,
        }
    }
}

impl MagConfig {
    /// The heading σ a field measurement gives (rad): the noise over the
    /// horizontal field.
    pub fn heading_sigma(&self) -> f64 {
        let h = self.field[0].hypot(self.field[1]);
        if h > 0.0 {
            self.noise / h
        } else {
            f64::INFINITY
        }
    }

    /// The field's azimuth from the world x axis (rad).
    pub fn declination(&self) -> f64 {
        self.field[1].atan2(self.field[0])
    }
}

#[cfg(test)]
mod tests;
#[cfg(test)]
mod value_tests;
