//! The aiding sensors of a suite ([`super::table`]), each at its rate and
//! delay, with the measurements on their way to the estimator.

use super::{normal, normal3, ImuFaultState, SensorsConfig, Truth, AIDING_STREAM};
use crate::error::{non_negative, positive, ConfigError};
use crate::noise::stream;
use hsmc_core::ins::{Aid, Aiding};
use hsmc_core::nalgebra::Vector3;
use rand_chacha::ChaCha8Rng;
use std::collections::VecDeque;

/// One aiding sensor: its settings (a section of `[sensors]`) and how it
/// measures. Each entry of the sensor table implements it.
pub trait AidingSensor {
    /// Measurements per second, and the time from taking a measurement to
    /// when the estimator has it (s).
    fn schedule(&self) -> (f64, f64);
    /// Checks the settings, named under `section` (`sensors.<name>`);
    /// `flown`: the suite flies the sensor, so that each of its noises must
    /// be above 0 (the estimator refuses a measurement of σ = 0).
    fn validate(&self, section: &str, flown: bool) -> Result<(), ConfigError>;
    /// One measurement of the true motion `x` with the faults `f`, its
    /// noise drawn from `d`; each of its values goes to `out`.
    fn measure(&self, x: &Truth, d: &mut Draws, f: &ImuFaultState, out: &mut dyn FnMut(Aid));
}

/// The aiding sensors' noise: one stream for all of them, and the
/// barometer's drift, which walks with every IMU sample.
pub struct Draws {
    rng: ChaCha8Rng,
    /// The barometer's drift now (m).
    pub baro_drift: f64,
}

impl Draws {
    /// The draws of flight `seed`'s aiding sensors.
    pub fn seeded(seed: u64) -> Self {
        Self {
            rng: stream(seed, AIDING_STREAM),
            baro_drift: 0.0,
        }
    }

    pub fn normal(&mut self) -> f64 {
        normal(&mut self.rng)
    }

    pub fn normal3(&mut self) -> Vector3<f64> {
        normal3(&mut self.rng)
    }
}

/// The checks every aiding sensor's settings have, named under `section`:
/// its delay and each of its `noises` (name, σ) at least 0, its rate
/// above 0, and, if it flies, each noise above 0.
pub(crate) fn check_schedule_and_noises(
    section: &str,
    (rate, delay): (f64, f64),
    noises: &[(&str, f64)],
    flown: bool,
) -> Result<(), ConfigError> {
    non_negative(&format!("{section}.delay"), delay)?;
    for (name, v) in noises {
        non_negative(&format!("{section}.{name}"), *v)?;
    }
    positive(&format!("{section}.rate"), rate)?;
    match noises.iter().find(|(_, v)| flown && *v <= 0.0) {
        Some((name, _)) => Err(crate::error::invalid(
            &format!("{section}.{name}"),
            "must be > 0 for the sensors flown: the estimator refuses a measurement of σ = 0 (give a small σ, e.g. 1e-6)".into(),
        )),
        None => Ok(()),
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
    schedules: Vec<(Schedule, super::AidingKind)>,
    draws: Draws,
    /// Measurements taken and not yet arrived: (arrival, measurement).
    in_flight: VecDeque<(f64, Aiding)>,
    /// Stamp each measurement with its arrival instead of its time.
    stamp_arrival: bool,
}

impl AidingSensors {
    pub fn new(cfg: &SensorsConfig, delayed_fusion: bool, seed: u64) -> Self {
        let schedules = cfg
            .suite
            .sensors()
            .iter()
            .map(|&k| {
                let (rate, delay) = cfg.sensor(k).schedule();
                (Schedule::new(rate, delay), k)
            })
            .collect();
        Self {
            cfg: cfg.clone(),
            schedules,
            draws: Draws::seeded(seed),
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
            cfg,
            schedules,
            draws,
            in_flight,
            stamp_arrival,
        } = self;
        // The drift walks (and draws) whether or not a barometer flies, so
        // that a suite's draws do not depend on which sensors it has.
        draws.baro_drift += cfg.baro.drift * dt.sqrt() * draws.normal();
        for (sched, kind) in schedules.iter_mut() {
            if !sched.due(x.t) {
                continue;
            }
            let arrival = x.t + sched.delay;
            let t = if *stamp_arrival { arrival } else { x.t };
            cfg.sensor(*kind).measure(x, draws, f, &mut |aid| {
                in_flight.push_back((arrival, Aiding { t, aid }))
            });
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
