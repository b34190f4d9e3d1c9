//! Airframes for the rigid-body plant, each value with its source.
//!
//! RotorPy's are copied from `rotorpy/vehicles/crazyflie_params.py` and
//! `rotorpy/vehicles/hummingbird_params.py` (commit 9b760b8): an X layout,
//! rotor i at d·(±0.70710678118, ±0.70710678118, 0) in the order (+, +),
//! (+, −), (−, −), (−, +), spin directions (1, −1, 1, −1).

use super::Airframe;
use crate::params::{
    airframe_table, AirframeName, Desaturation, RotorLayout, RotorParams, VehicleParams,
    X_DIAG as DIAG,
};
use nalgebra::{Matrix3, Vector3};

/// Rotor positions of RotorPy's X layout at arm length `d` (m).
fn x_layout(d: f64) -> [Vector3<f64>; 4] {
    [
        Vector3::new(d * DIAG, d * DIAG, 0.0),
        Vector3::new(d * DIAG, -d * DIAG, 0.0),
        Vector3::new(-d * DIAG, -d * DIAG, 0.0),
        Vector3::new(-d * DIAG, d * DIAG, 0.0),
    ]
}

/// Rotor positions and spin directions of `layout` at arm length `l`: the
/// rigid-body counterpart of the mixer ([`crate::mixer`]).
pub fn layout(layout: RotorLayout, l: f64) -> ([Vector3<f64>; 4], [f64; 4]) {
    match layout {
        RotorLayout::Plus => (
            [
                Vector3::new(l, 0.0, 0.0),
                Vector3::new(0.0, -l, 0.0),
                Vector3::new(-l, 0.0, 0.0),
                Vector3::new(0.0, l, 0.0),
            ],
            [-1.0, 1.0, -1.0, 1.0],
        ),
        RotorLayout::X => (x_layout(l), [1.0, -1.0, 1.0, -1.0]),
    }
}

/// A diagonal inertia tensor and its inverse.
fn diagonal(i: [f64; 3]) -> (Matrix3<f64>, Matrix3<f64>) {
    (
        Matrix3::from_diagonal(&Vector3::from(i)),
        Matrix3::from_diagonal(&Vector3::from(i.map(|v| 1.0 / v))),
    )
}

/// Arm lengths d (m) of RotorPy's airframes (`arm_length`).
const CRAZYFLIE_ARM: f64 = 0.043;
const HUMMINGBIRD_ARM: f64 = 0.17;

#[cfg(feature = "example-airframe")]
mod example;

/// A real airframe: its RotorPy parameters, its arm length d (m), which
/// the X layout's rotor positions are built from, and the airframe whose
/// tuned gains it flies (`hsmc-sim/configs/<name>/`; itself for RotorPy's).
struct RealAirframe {
    build: fn() -> Airframe,
    arm: f64,
    tuned_as: AirframeName,
}

/// The real airframe `name`, None for the paper's vehicle: the airframe
/// table's map (`crate::params::airframe_table`).
macro_rules! airframe_real {
    ($($(#[cfg($c:meta)])? $(#[doc = $d:literal])* $v:ident = $name:literal
        $(=> $build:path, $arm:ident, $tuned:ident)?;)*) => {
        fn real(name: AirframeName) -> Option<RealAirframe> {
            match name {
                $($(#[cfg($c)])? AirframeName::$v => airframe_real!(@entry $($build, $arm, $tuned)?),)*
            }
        }
    };
    (@entry) => {
        None
    };
    (@entry $build:path, $arm:ident, $tuned:ident) => {
        Some(RealAirframe {
            build: $build,
            arm: $arm,
            tuned_as: AirframeName::$tuned,
        })
    };
}

airframe_table!(airframe_real);

impl AirframeName {
    /// The airframe whose tuned gains this one flies (itself for a real
    /// airframe of its own), None for the paper's vehicle.
    pub fn tuned_as(self) -> Option<AirframeName> {
        real(self).map(|r| r.tuned_as)
    }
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
        rotor_pos: x_layout(CRAZYFLIE_ARM),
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
        rotor_pos: x_layout(HUMMINGBIRD_ARM),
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
/// body, in the "+" layout by default: rotor 1 at +x, 2 at −y, 3 at −x, 4
/// at +y, spin directions (−1, 1, −1, 1), so that the wrench is the
/// paper's mixer ([`crate::mixer::wrench_from_rotor_squares`]); its linear
/// drag, no aerodynamics, no motor lag, rotor speeds within the configured
/// limits.
pub fn paper_plus(vehicle: &VehicleParams, rotors: &RotorParams) -> Airframe {
    let base = Airframe {
        k_d: 0.0,
        k_z: 0.0,
        k_h: 0.0,
        k_flap: 0.0,
        c_d: Vector3::zeros(),
        tau_m: 0.0,
        motor_lag: false,
        aero: false,
        ..crazyflie()
    };
    with_params(base, vehicle, rotors)
}

/// `base` with the configured parameters in place of its own: mass,
/// gravity, diagonal inertia and linear drag of `vehicle`; k_η (`kt`), k_m
/// (`kd`), arm, layout and speed range of `rotors`. Its motor time constant
/// and aerodynamic coefficients stay.
pub fn with_params(base: Airframe, vehicle: &VehicleParams, rotors: &RotorParams) -> Airframe {
    let (inertia, inertia_inv) = diagonal(vehicle.inertia);
    let (rotor_pos, rotor_dir) = layout(rotors.layout, rotors.arm);
    Airframe {
        mass: vehicle.mass,
        gravity: vehicle.gravity,
        inertia,
        inertia_inv,
        rotor_pos,
        rotor_dir,
        k_eta: rotors.kt,
        k_m: rotors.kd,
        linear_drag: Vector3::from(vehicle.drag),
        omega_min: rotors.w_min,
        omega_max: rotors.w_max,
        ..base
    }
}

/// The airframe `name` flies with its own parameters.
pub fn of(name: AirframeName) -> Airframe {
    match real(name) {
        None => paper_plus(&VehicleParams::default(), &RotorParams::default()),
        Some(r) => (r.build)(),
    }
}

/// The airframe `name` with the configured parameters ([`with_params`]).
pub fn configured(name: AirframeName, vehicle: &VehicleParams, rotors: &RotorParams) -> Airframe {
    match real(name) {
        None => paper_plus(vehicle, rotors),
        Some(r) => with_params((r.build)(), vehicle, rotors),
    }
}

/// The nominal `[vehicle]` and `[rotors]` of `name`: what the controllers
/// and the EKF assume, and what [`configured`] turns back into the airframe.
/// A real airframe's thrust range is 0..4 k_η ω_max², its paper drag zero
/// (its drag is the aerodynamics'), its rotor limits on with the yaw given
/// up first.
pub fn nominal(name: AirframeName) -> (VehicleParams, RotorParams) {
    let Some(entry) = real(name) else {
        return (VehicleParams::default(), RotorParams::default());
    };
    let a = (entry.build)();
    let d = entry.arm;
    let vehicle = VehicleParams {
        mass: a.mass,
        gravity: a.gravity,
        inertia: [a.inertia[(0, 0)], a.inertia[(1, 1)], a.inertia[(2, 2)]],
        drag: [0.0; 3],
        fz_min: 4.0 * a.k_eta * a.omega_min * a.omega_min,
        fz_max: 4.0 * a.k_eta * a.omega_max * a.omega_max,
        airframe: name,
    };
    let rotors = RotorParams {
        kt: a.k_eta,
        kd: a.k_m,
        arm: d,
        limits: true,
        w_min: a.omega_min,
        w_max: a.omega_max,
        layout: RotorLayout::X,
        desaturation: Desaturation::YawFirst,
    };
    (vehicle, rotors)
}

/// The airframe names [`by_name`] knows, in [`AirframeName::ALL`]'s order.
pub const NAMES: [&str; AirframeName::ALL.len()] = {
    let mut names = [""; AirframeName::ALL.len()];
    let mut i = 0;
    while i < names.len() {
        names[i] = AirframeName::ALL[i].name();
        i += 1;
    }
    names
};

/// An airframe by name: `paper` ([`paper_plus`] of the paper's vehicle and
/// rotors), `crazyflie`, `hummingbird`.
pub fn by_name(name: &str) -> Option<Airframe> {
    AirframeName::from_name(name).map(of)
}
