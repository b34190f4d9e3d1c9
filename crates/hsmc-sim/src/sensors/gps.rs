//! GPS: position and velocity.

use super::aiding::{check_schedule_and_noises, AidingSensor, Draws};
use super::{ImuFaultState, Truth};
use crate::error::ConfigError;
use hsmc_core::ins::Aid;
use hsmc_core::nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// `[sensors.gps]`: position and velocity.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GpsConfig {
    pub rate: f64,
    pub delay: f64,
    /// σ of x, y, z (m) and of each velocity axis (m/s).
    pub position_noise: [f64; 3],
    pub velocity_noise: f64,
}

impl Default for GpsConfig {
    fn default() -> Self {
        Self {
            rate: 10.0,
            delay: 0.11,
            position_noise: [0.5, 0.5, 0.75],
            velocity_noise: 0.3,
        }
    }
}

impl AidingSensor for GpsConfig {
    fn schedule(&self) -> (f64, f64) {
        (self.rate, self.delay)
    }

    fn validate(&self, s: &str, flown: bool) -> Result<(), ConfigError> {
        let p = self.position_noise;
        let noises = [
            ("position_noise[0]", p[0]),
            ("position_noise[1]", p[1]),
            ("position_noise[2]", p[2]),
            ("velocity_noise", self.velocity_noise),
        ];
        check_schedule_and_noises(s, self.schedule(), &noises, flown)
    }

    fn measure(&self, x: &Truth, d: &mut Draws, f: &ImuFaultState, out: &mut dyn FnMut(Aid)) {
        let n = d.normal3();
        let p = x.p + f.gps_offset + Vector3::from_fn(|i, _| n[i] * self.position_noise[i]);
        out(Aid::Position {
            p: p.into(),
            sigma: self.position_noise,
        });
        let v = x.v + d.normal3() * self.velocity_noise;
        out(Aid::Velocity {
            v: v.into(),
            sigma: [self.velocity_noise; 3],
        });
    }
}
