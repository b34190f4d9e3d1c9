//! GPS: position and velocity.

use super::aiding::{flown_noises, AidingSensor, Draws};
use super::{ImuFaultState, Truth};
use crate::error::{non_negative, positive, ConfigError};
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
    fn rate(&self) -> f64 {
        self.rate
    }

    fn delay(&self) -> f64 {
        self.delay
    }

    fn validate(&self, s: &str, flown: bool) -> Result<(), ConfigError> {
        let p = self.position_noise;
        let noises = [
            (format!("{s}.position_noise[0]"), p[0]),
            (format!("{s}.position_noise[1]"), p[1]),
            (format!("{s}.position_noise[2]"), p[2]),
            (format!("{s}.velocity_noise"), self.velocity_noise),
        ];
        non_negative(&format!("{s}.delay"), self.delay)?;
        for (name, v) in &noises {
            non_negative(name, *v)?;
        }
        positive(&format!("{s}.rate"), self.rate)?;
        flown_noises(flown, &noises.each_ref().map(|(n, v)| (n.as_str(), *v)))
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
