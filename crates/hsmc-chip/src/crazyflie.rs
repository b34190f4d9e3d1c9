//! What the Crazyflie's out-of-tree controller (`firmware/crazyflie`)
//! flies: the paper's flight loop (the paper EKF, gated, and AHSMC with
//! the paper's gains) on the Crazyflie's nominal vehicle and rotors, fed
//! the firmware's own estimate as its full-state measurement, at 100 Hz.

use crate::config::default_flight_config;
use hsmc_core::controllers::ControllerKind;
use hsmc_core::flight::FlightConfig;
use hsmc_core::nalgebra::Vector3;
use hsmc_core::params::AirframeName;
use hsmc_core::quat::euler_rates;
use hsmc_core::State;

/// The control rate (Hz): the stabilizer's 1 kHz loop calls the flight
/// loop every tenth tick, the paper's 10 ms period.
pub const CRAZYFLIE_RATE_HZ: u32 = 100;

/// `hsmc run --airframe crazyflie --gains paper --controller ahsmc`'s
/// flight loop.
pub fn crazyflie_flight_config() -> FlightConfig {
    default_flight_config(ControllerKind::Ahsmc, AirframeName::Crazyflie)
}

/// The 12 Euler quantities of a position (m), velocity (m/s), ZYX Euler
/// angles (rad) and body rates (rad/s, the gyro's): world z up, body x
/// forward, y left, z up.
pub fn state_of(
    position: &[f32; 3],
    velocity: &[f32; 3],
    euler: &[f32; 3],
    body_rate: &[f32; 3],
) -> State<f32> {
    let rates = euler_rates(euler[0], euler[1], &Vector3::from(*body_rate));
    let mut x = State::zeros();
    for i in 0..3 {
        x[i] = position[i];
        x[3 + i] = euler[i];
        x[6 + i] = velocity[i];
        x[9 + i] = rates[i];
    }
    x
}
