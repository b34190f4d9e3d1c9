//! The magnetometer: the earth's field in the body frame, fused as a
//! heading.

use super::aiding::{check_schedule_and_noises, AidingSensor, Draws};
use super::{ImuFaultState, Truth};
use crate::error::{finite, invalid, ConfigError};
use hsmc_core::ins::Aid;
use hsmc_core::nalgebra::Vector3;
use hsmc_core::quat::rotation;
use serde::{Deserialize, Serialize};

/// `[sensors.mag]`: the earth's field in the body frame.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MagConfig {
    pub rate: f64,
    pub delay: f64,
    /// σ per axis (gauss).
    pub noise: f64,
    /// The field in the world frame (gauss): its azimuth is the estimator's
    /// declination.
    pub field: [f64; 3],
}

impl Default for MagConfig {
    fn default() -> Self {
        Self {
            rate: 50.0,
            delay: 0.0,
            noise: 0.01,
            field: [0.21, 0.0, -0.43],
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

impl AidingSensor for MagConfig {
    fn schedule(&self) -> (f64, f64) {
        (self.rate, self.delay)
    }

    fn validate(&self, s: &str, flown: bool) -> Result<(), ConfigError> {
        check_schedule_and_noises(s, self.schedule(), &[("noise", self.noise)], flown)?;
        for (k, v) in self.field.iter().enumerate() {
            finite(&format!("{s}.field[{k}]"), *v)?;
        }
        if flown && self.field[0].hypot(self.field[1]) <= 0.0 {
            return Err(invalid(
                &format!("{s}.field"),
                "needs a horizontal component: a vertical field gives no heading".into(),
            ));
        }
        Ok(())
    }

    fn measure(&self, x: &Truth, d: &mut Draws, _: &ImuFaultState, out: &mut dyn FnMut(Aid)) {
        let field = Vector3::from(self.field);
        let m = rotation(&x.q).transpose() * field + d.normal3() * self.noise;
        out(Aid::Magnetometer {
            m: m.into(),
            sigma: self.heading_sigma(),
        });
    }
}
