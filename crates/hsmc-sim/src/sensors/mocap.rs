//! Motion capture: position and attitude, as a lab's camera system gives
//! them.

use super::aiding::{check_schedule_and_noises, AidingSensor, Draws};
use super::{ImuFaultState, Truth};
use crate::error::ConfigError;
use hsmc_core::ins::Aid;
use hsmc_core::quat::{quat_exp, quat_mul};
use serde::{Deserialize, Serialize};

/// `[sensors.mocap]`: position and attitude.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MocapConfig {
    pub rate: f64,
    /// From the time a pose is taken to when the estimator has it (s).
    pub delay: f64,
    /// σ per axis (m, rad).
    pub position_noise: f64,
    pub attitude_noise: f64,
}

impl Default for MocapConfig {
    fn default() -> Self {
        Self {
            rate: 100.0,
            delay: 0.02,
            position_noise: 1e-3,
            attitude_noise: 5e-3,
        }
    }
}

impl AidingSensor for MocapConfig {
    fn schedule(&self) -> (f64, f64) {
        (self.rate, self.delay)
    }

    fn validate(&self, s: &str, flown: bool) -> Result<(), ConfigError> {
        let noises = [
            ("position_noise", self.position_noise),
            ("attitude_noise", self.attitude_noise),
        ];
        check_schedule_and_noises(s, self.schedule(), &noises, flown)
    }

    fn measure(&self, x: &Truth, d: &mut Draws, f: &ImuFaultState, out: &mut dyn FnMut(Aid)) {
        let p = x.p + d.normal3() * self.position_noise;
        let q = quat_mul(&x.q, &quat_exp(&(d.normal3() * self.attitude_noise)));
        // A dropped fix still draws its noise, so that the later fixes are
        // those of the fault-free flight.
        if !f.mocap_out {
            out(Aid::Position {
                p: p.into(),
                sigma: [self.position_noise; 3],
            });
            out(Aid::Attitude {
                q,
                sigma: self.attitude_noise,
            });
        }
    }
}
