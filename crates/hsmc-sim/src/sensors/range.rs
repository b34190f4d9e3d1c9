//! The example aiding sensor (feature `example-sensor`): a downward range
//! finder over flat ground at z = 0, fused as a height. Its defaults are
//! those of a Garmin LIDAR-Lite v3 (datasheet: 40 m range, ±2.5 cm above
//! 1 m); PX4 fuses such a sensor as a height aid (EKF2's `EKF2_RNG_*`).

use super::aiding::{check_schedule_and_noises, AidingSensor, Draws};
use super::{ImuFaultState, Truth};
use crate::error::{invalid, non_negative, positive, ConfigError};
use hsmc_core::ins::Aid;
use hsmc_core::quat::rotation;
use serde::{Deserialize, Serialize};

/// `[sensors.range]`: the distance along the body's −z axis to the ground.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RangeConfig {
    pub rate: f64,
    pub delay: f64,
    /// σ of the range (m).
    pub noise: f64,
    /// Ranges it reads (m); outside them it gives nothing.
    pub min_range: f64,
    pub max_range: f64,
    /// The largest tilt (rad) at which its beam still returns.
    pub max_tilt: f64,
}

impl Default for RangeConfig {
    fn default() -> Self {
        Self {
            rate: 50.0,
            delay: 0.02,
            noise: 0.025,
            min_range: 0.05,
            max_range: 40.0,
            max_tilt: 0.5,
        }
    }
}

impl AidingSensor for RangeConfig {
    fn schedule(&self) -> (f64, f64) {
        (self.rate, self.delay)
    }

    fn validate(&self, s: &str, flown: bool) -> Result<(), ConfigError> {
        check_schedule_and_noises(s, self.schedule(), &[("noise", self.noise)], flown)?;
        non_negative(&format!("{s}.min_range"), self.min_range)?;
        positive(&format!("{s}.max_range"), self.max_range)?;
        if !(self.max_tilt > 0.0 && self.max_tilt < core::f64::consts::FRAC_PI_2) {
            return Err(invalid(
                &format!("{s}.max_tilt"),
                format!("must be in (0, π/2) rad (got {})", self.max_tilt),
            ));
        }
        if self.min_range >= self.max_range {
            return Err(invalid(
                &format!("{s}.min_range"),
                format!("must be below max_range = {} m", self.max_range),
            ));
        }
        Ok(())
    }

    /// The range r = z / cos(tilt) with its noise, turned into a height
    /// with the true tilt (a driver tilt-corrects with the estimate's,
    /// which is within milliradians of it here); nothing beyond the
    /// ranges or the tilt. The noise is drawn for every reading, so that
    /// the later draws do not depend on the flight.
    fn measure(&self, x: &Truth, d: &mut Draws, _: &ImuFaultState, out: &mut dyn FnMut(Aid)) {
        let n = d.normal() * self.noise;
        let c = rotation(&x.q)[(2, 2)];
        if c < self.max_tilt.cos() {
            return;
        }
        let r = x.p.z / c + n;
        if r < self.min_range || r > self.max_range {
            return;
        }
        out(Aid::Height {
            z: r * c,
            sigma: self.noise * c,
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use hsmc_core::nalgebra::Vector3;
    use hsmc_core::quat::from_euler_angles;

    fn truth(z: f64, roll: f64) -> Truth {
        Truth {
            t: 0.0,
            gyro: Vector3::zeros(),
            accel: Vector3::zeros(),
            p: Vector3::new(1.0, 2.0, z),
            v: Vector3::zeros(),
            q: from_euler_angles(roll, 0.0, 0.0),
        }
    }

    fn read(cfg: &RangeConfig, x: &Truth) -> Vec<Aid> {
        let mut d = Draws::seeded(5);
        let mut got = Vec::new();
        cfg.measure(x, &mut d, &ImuFaultState::default(), &mut |a| got.push(a));
        got
    }

    /// Tilted by 0.3 rad at 2 m, a noise-free range finder gives the
    /// height 2 m with σ = noise·cos 0.3; beyond its tilt, its ranges or
    /// on the ground it gives nothing.
    #[test]
    fn the_range_is_the_tilt_corrected_height_within_its_limits() {
        let exact = RangeConfig {
            noise: 0.0,
            ..RangeConfig::default()
        };
        let got = read(&exact, &truth(2.0, 0.3));
        let [Aid::Height { z, sigma }] = got[..] else {
            panic!("one height, got {got:?}");
        };
        assert!((z - 2.0).abs() < 1e-12, "{z}");
        assert_eq!(sigma, 0.0);
        let noisy = RangeConfig::default();
        let [Aid::Height { sigma, .. }] = read(&noisy, &truth(2.0, 0.3))[..] else {
            panic!("one height");
        };
        assert!((sigma - 0.025 * 0.3f64.cos()).abs() < 1e-15, "{sigma}");
        assert!(read(&exact, &truth(2.0, 0.6)).is_empty(), "beyond max_tilt");
        assert!(
            read(&exact, &truth(41.0, 0.0)).is_empty(),
            "beyond max_range"
        );
        assert!(read(&exact, &truth(0.0, 0.0)).is_empty(), "on the ground");
    }
}
