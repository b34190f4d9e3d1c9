//! The barometer: height, with a slow random-walk drift.

use super::aiding::{check_schedule_and_noises, AidingSensor, Draws};
use super::{ImuFaultState, Truth};
use crate::error::{non_negative, ConfigError};
use hsmc_core::ins::Aid;
use serde::{Deserialize, Serialize};

/// `[sensors.baro]`: height, with a slow random-walk drift.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct BaroConfig {
    pub rate: f64,
    pub delay: f64,
    /// σ (m).
    pub noise: f64,
    /// Drift density (m/√s).
    pub drift: f64,
}

impl Default for BaroConfig {
    fn default() -> Self {
        Self {
            rate: 50.0,
            delay: 0.0,
            noise: 0.5,
            drift: 0.005,
        }
    }
}

impl AidingSensor for BaroConfig {
    fn schedule(&self) -> (f64, f64) {
        (self.rate, self.delay)
    }

    fn validate(&self, s: &str, flown: bool) -> Result<(), ConfigError> {
        check_schedule_and_noises(s, self.schedule(), &[("noise", self.noise)], flown)?;
        non_negative(&format!("{s}.drift"), self.drift)
    }

    fn measure(&self, x: &Truth, d: &mut Draws, _: &ImuFaultState, out: &mut dyn FnMut(Aid)) {
        let z = x.p.z + d.baro_drift + d.normal() * self.noise;
        out(Aid::Height {
            z,
            sigma: self.noise,
        });
    }
}
