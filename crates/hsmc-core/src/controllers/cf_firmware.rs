//! The Crazyflie firmware's units, for the controllers that follow its
//! sources (`mellinger`, `cf-pid`): what one count of its legacy
//! `control_t` (thrust, roll, pitch, yaw) is in newtons and newton-metres,
//! and the vehicle its default gains were made for.
//!
//! Values from bitcraze/crazyflie-firmware at commit 2a18fc29:
//! - `src/platform/interface/platform_defaults_cf2.h`: `CF_MASS` 0.029 kg,
//!   `ARM_LENGTH` 0.046 m, and for the default build (battery-compensated
//!   thrust, 2.1+ propellers) `THRUST_MAX` 0.12 N per motor and
//!   `THRUST2TORQUE` 0.0069928948992470565 m;
//! - `src/drivers/src/motors.c` (`motorsCompensateBatteryVoltage`): a
//!   motor command of `c` counts gives `c / 65535 · THRUST_MAX` newtons;
//! - `src/modules/src/power_distribution_quadrotor.c`
//!   (`powerDistributionLegacy`): motor m1..m4 = thrust ∓ roll/2 ± pitch/2
//!   ± yaw, the motors in the X layout of `powerDistributionForceTorque`.
//!
//! Summing the four motors of the legacy mixer gives, with `n` newtons per
//! count and `a = ARM_LENGTH/√2` the arm of each motor about the roll and
//! pitch axes: `F = 4 n thrust`, `τx = 2 a n roll`, `τy = −2 a n pitch`
//! (the legacy pitch sign: a positive pitch command raises the nose) and
//! `τz = −4 c n yaw` with `c = THRUST2TORQUE`.

use crate::params::VehicleParams;
use crate::real::Real;

/// `CF_MASS`: the mass (kg) the firmware's controllers assume.
pub const MASS: f64 = 0.029;
/// `ARM_LENGTH` (m): from the centre to each motor.
pub const ARM_LENGTH: f64 = 0.046;
/// `THRUST_MAX` (N per motor) of the default build.
pub const THRUST_MAX: f64 = 0.12;
/// `THRUST2TORQUE` (m): yaw moment per newton of rotor thrust.
pub const THRUST2TORQUE: f64 = 0.0069928948992470565;
/// Newtons of one motor per count of its command.
pub const NEWTON_PER_COUNT: f64 = THRUST_MAX / 65535.0;
/// The inertia the firmware's moment gains are taken to act on
/// (kg·m²): hsmc's Crazyflie airframe, RotorPy's `crazyflie_params.py`
/// (the firmware's controllers do not use an inertia).
pub const INERTIA: [f64; 3] = [1.43e-5, 1.43e-5, 2.89e-5];
/// The largest roll, pitch and yaw command the firmware's controllers give
/// (`clamp(M, -32000, 32000)` and the int16 output).
pub const MOMENT_LIMIT: f64 = 32000.0;

/// Collective thrust (N) of a legacy thrust command of `counts`.
pub fn thrust_of_counts(counts: f64) -> f64 {
    4.0 * NEWTON_PER_COUNT * counts
}

/// Body moments (N·m, FLU) per count of the legacy roll, pitch and yaw
/// commands, each in the body's own sense (x forward, y left, z up): the
/// firmware's `roll`, `−pitch` and `−yaw` times these are `τx, τy, τz`.
pub fn torque_per_count() -> [f64; 3] {
    let arm = ARM_LENGTH * core::f64::consts::FRAC_1_SQRT_2;
    [
        2.0 * arm * NEWTON_PER_COUNT,
        2.0 * arm * NEWTON_PER_COUNT,
        4.0 * THRUST2TORQUE * NEWTON_PER_COUNT,
    ]
}

/// What the firmware's gains become on the vehicle `v`: its mass over the
/// firmware's (for gains in newtons per unit of error) and, per axis, the
/// moment per count scaled by its inertia over the Crazyflie's (for gains
/// in counts per unit of error). On the Crazyflie with the firmware's mass
/// both are the firmware's own; on another vehicle the same gains give the
/// same accelerations per error.
#[derive(Clone, Copy, Debug)]
pub struct Scale<T> {
    pub mass: T,
    pub torque: [T; 3],
}

impl<T: Real> Scale<T> {
    pub fn for_vehicle(v: &VehicleParams<T>) -> Self {
        let per = torque_per_count();
        Self {
            mass: v.mass / T::lit(MASS),
            torque: core::array::from_fn(|i| v.inertia[i] * T::lit(per[i] / INERTIA[i])),
        }
    }
}

/// The Crazyflie as the firmware's controllers assume it (its 29 g, the
/// inertia its moment gains are taken to act on), for the tests of the
/// controllers that follow the firmware.
#[cfg(test)]
pub(crate) fn vehicle() -> VehicleParams {
    VehicleParams {
        mass: MASS,
        inertia: INERTIA,
        ..VehicleParams::default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Four motors at full command are four times THRUST_MAX; the legacy
    /// mixer's roll of 2 counts puts one count more on the left pair and
    /// one less on the right pair, each at ARM_LENGTH/√2 from the x axis.
    #[test]
    fn counts_are_the_mixers_newtons() {
        assert!((thrust_of_counts(65535.0) - 0.48).abs() < 1e-15);
        let t = torque_per_count();
        let one = 0.12 / 65535.0;
        let arm = 0.046 / 2f64.sqrt();
        assert!((2.0 * t[0] - 4.0 * one * arm).abs() < 1e-20);
        assert_eq!(t[0], t[1]);
        // A yaw count adds one count to two motors, removes it from two.
        assert!((t[2] - 4.0 * one * 0.0069928948992470565).abs() < 1e-20);
        let s = Scale::for_vehicle(&vehicle());
        assert_eq!(s.mass, 1.0);
        for i in 0..3 {
            assert!((s.torque[i] / t[i] - 1.0).abs() < 1e-15, "{i}");
        }
    }
}
