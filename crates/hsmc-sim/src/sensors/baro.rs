//! The barometer: height, with a slow random-walk drift.

use super::aiding::{flown_noises, AidingSensor, Draws};
use super::{ImuFaultState, Truth};
use crate::error::{non_negative, positive, ConfigError};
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
    fn rate(&self) -> f64 {
        self.rate
    }

    fn delay(&self) -> f64 {
        self.delay
    }

    fn validate(&self, s: &str, flown: bool) -> Result<(), ConfigError> {
        let noise = [(format!("{s}.noise"), self.noise)];
        non_negative(&format!("{s}.delay"), self.delay)?;
        non_negative(&noise[0].0, self.noise)?;
        non_negative(&format!("{s}.drift"), self.drift)?;
        positive(&format!("{s}.rate"), self.rate)?;
        flown_noises(flown, &[(noise[0].0.as_str(), self.noise)])
    }

    fn measure(&self, x: &Truth, d: &mut Draws, _: &ImuFaultState, out: &mut dyn FnMut(Aid)) {
        let z = x.p.z + d.baro_drift + d.normal() * self.noise;
        out(Aid::Height {
            z,
            sigma: self.noise,
        });
    }
}
