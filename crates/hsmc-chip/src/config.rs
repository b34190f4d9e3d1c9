//! The flight loops' settings: the default configuration's, which the
//! chip's flights, the Crazyflie app and the C interface for firmware all
//! build on (the tests check them against the simulator's).

use hsmc_core::controllers::ControllerKind;
use hsmc_core::flight::FlightConfig;
use hsmc_core::params::AirframeName;
use hsmc_core::rigid_body::airframes;

/// The paper EKF's innovation gate by degrees of freedom: the χ²
/// quantiles of `[ekf] gate_probability = 0.9999` that the simulator
/// computes (`hsmc_sim::sim::gate_thresholds`, with `statrs`, which needs
/// `std`), written out as the workspace's build of `hsmc` computes them;
/// the tests check them against it.
pub const GATE: [f64; 13] = [
    f64::INFINITY,
    15.136705226099377,
    18.420680743953596,
    21.107513465386106,
    23.51274244442174,
    25.744831959055865,
    27.856341236015112,
    29.877503908373797,
    31.827628001261665,
    33.7199484389636,
    35.56401394195168,
    37.36698643799599,
    39.13440388112733,
];

/// The default configuration's flight loop for `kind` on the airframe
/// `airframe`'s nominal vehicle and rotors: the paper EKF, gated at
/// `[ekf] gate_probability`'s default ([`GATE`]), and the paper's gains,
/// at 100 Hz: `hsmc run --airframe A --gains paper --controller K`'s.
pub fn default_flight_config(kind: ControllerKind, airframe: AirframeName) -> FlightConfig {
    let (vehicle, rotors) = airframes::nominal(airframe);
    FlightConfig {
        controller: kind,
        vehicle,
        rotors,
        gate: Some(GATE),
        ..FlightConfig::default()
    }
}
