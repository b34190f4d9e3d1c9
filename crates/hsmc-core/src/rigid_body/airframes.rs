//! Airframes for the rigid-body plant, each value with its source.
//!
//! RotorPy's are copied from `rotorpy/vehicles/crazyflie_params.py` and
//! `rotorpy/vehicles/hummingbird_params.py` (commit 9b760b8): an X layout,
//! rotor i at d·(±0.70710678118, ±0.70710678118, 0) in the order (+, +),
//! (+, −), (−, −), (−, +), spin directions (1, −1, 1, −1).

use super::Airframe;
use crate::params::{RotorParams, VehicleParams};
use nalgebra::{Matrix3, Vector3};

// RotorPy's literal (11 digits), not 1/√2: the rotor positions equal
// RotorPy's to the bit.
#[allow(clippy::approx_constant)]
const DIAG: f64 = 0.70710678118;

/// Rotor positions of RotorPy's X layout at arm length `d` (m).
fn x_layout(d: f64) -> [Vector3<f64>; 4] {
    [
        Vector3::new(d * DIAG, d * DIAG, 0.0),
        Vector3::new(d * DIAG, -d * DIAG, 0.0),
        Vector3::new(-d * DIAG, -d * DIAG, 0.0),
        Vector3::new(-d * DIAG, d * DIAG, 0.0),
    ]
}

/// A diagonal inertia tensor and its inverse.
fn diagonal(i: [f64; 3]) -> (Matrix3<f64>, Matrix3<f64>) {
    (
        Matrix3::from_diagonal(&Vector3::from(i)),
        Matrix3::from_diagonal(&Vector3::from(i.map(|v| 1.0 / v))),
    )
}

/// Bitcraze Crazyflie 2.x as RotorPy gives it (`crazyflie_params.py`).
/// RotorPy's own notes: k_η is "inferred from 14.5 g thrust at 2500 rad/s"
/// and the rotor drag is "mostly made up"; the rotor coefficients cite
/// Förster, "System Identification of the Crazyflie 2.0 Nano Quadrocopter"
/// (2015), which a user may prefer as a second set.
pub fn crazyflie() -> Airframe {
    let (inertia, inertia_inv) = diagonal([1.43e-5, 1.43e-5, 2.89e-5]);
    Airframe {
        mass: 0.03,
        gravity: 9.81,
        inertia,
        inertia_inv,
        rotor_pos: x_layout(0.043),
        rotor_dir: [1.0, -1.0, 1.0, -1.0],
        k_eta: 2.3e-8,
        k_m: 7.8e-10,
        k_d: 10.2506e-7,
        k_z: 7.553e-7,
        k_h: 0.0,
        k_flap: 0.0,
        c_d: Vector3::zeros(),
        linear_drag: Vector3::zeros(),
        tau_m: 0.072,
        motor_lag: true,
        omega_min: 0.0,
        omega_max: 2500.0,
        aero: true,
    }
}

/// AscTec Hummingbird as RotorPy gives it (`hummingbird_params.py`; its
/// note: k_d and k_z were set an order of magnitude below 1e-3).
pub fn hummingbird() -> Airframe {
    let (inertia, inertia_inv) = diagonal([3.65e-3, 3.68e-3, 7.03e-3]);
    Airframe {
        mass: 0.5,
        gravity: 9.81,
        inertia,
        inertia_inv,
        rotor_pos: x_layout(0.17),
        rotor_dir: [1.0, -1.0, 1.0, -1.0],
        k_eta: 5.57e-6,
        k_m: 1.36e-7,
        k_d: 1.19e-4,
        k_z: 2.32e-4,
        k_h: 3.39e-3,
        k_flap: 0.0,
        c_d: Vector3::new(0.5e-2, 0.5e-2, 1e-2),
        linear_drag: Vector3::zeros(),
        tau_m: 0.005,
        motor_lag: true,
        omega_min: 0.0,
        omega_max: 1500.0,
        aero: true,
    }
}

/// The paper's vehicle (`vehicle`, `rotors`: paper-model.md §2) as a rigid
/// body in its "+" layout: rotor 1 at +x, 2 at −y, 3 at −x, 4 at +y, spin
/// directions (−1, 1, −1, 1), so that the wrench is the paper's mixer
/// ([`crate::mixer::wrench_from_rotor_squares`]); its linear drag, no
/// aerodynamics, no motor lag, rotor speeds within the configured limits.
pub fn paper_plus(vehicle: &VehicleParams, rotors: &RotorParams) -> Airframe {
    let (inertia, inertia_inv) = diagonal(vehicle.inertia);
    let l = rotors.arm;
    Airframe {
        mass: vehicle.mass,
        gravity: vehicle.gravity,
        inertia,
        inertia_inv,
        rotor_pos: [
            Vector3::new(l, 0.0, 0.0),
            Vector3::new(0.0, -l, 0.0),
            Vector3::new(-l, 0.0, 0.0),
            Vector3::new(0.0, l, 0.0),
        ],
        rotor_dir: [-1.0, 1.0, -1.0, 1.0],
        k_eta: rotors.kt,
        k_m: rotors.kd,
        k_d: 0.0,
        k_z: 0.0,
        k_h: 0.0,
        k_flap: 0.0,
        c_d: Vector3::zeros(),
        linear_drag: Vector3::from(vehicle.drag),
        tau_m: 0.0,
        motor_lag: false,
        omega_min: rotors.w_min,
        omega_max: rotors.w_max,
        aero: false,
    }
}

/// The airframe names [`by_name`] knows.
pub const NAMES: [&str; 3] = ["paper", "crazyflie", "hummingbird"];

/// An airframe by name: `paper` ([`paper_plus`] of the paper's vehicle and
/// rotors), `crazyflie`, `hummingbird`.
pub fn by_name(name: &str) -> Option<Airframe> {
    match name {
        "paper" => Some(paper_plus(
            &VehicleParams::default(),
            &RotorParams::default(),
        )),
        "crazyflie" => Some(crazyflie()),
        "hummingbird" => Some(hummingbird()),
        _ => None,
    }
}
