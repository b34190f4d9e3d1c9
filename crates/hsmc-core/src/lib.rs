//! Core math of hsmc: the quadrotor plant, its Jacobians, the EKF, the
//! references and every control law of the paper "A Class of Hierarchical
//! Sliding Mode Control based on Extended Kalman filter for Quadrotor UAVs".
//!
//! `#![no_std]`, no I/O and no allocation: every type is fixed-size, so the
//! same code runs on a flight computer and inside a Monte Carlo batch.
//!
//! One closed-loop control period, as the simulator (hsmc-sim) runs it:
//! measure, filter, control from the estimate, apply the actuator limits,
//! integrate the plant.
//!
//! ```
//! use hsmc_core::controllers::{AnyController, Controller, ControllerGains, ControllerKind};
//! use hsmc_core::ekf::{Ekf, EkfConfig};
//! use hsmc_core::mixer::apply_actuators;
//! use hsmc_core::model::{integrate, Disturbance};
//! use hsmc_core::params::{RotorParams, VehicleParams};
//! use hsmc_core::reference::{Reference, Scenario};
//! use hsmc_core::{idx, State};
//!
//! let (p, rotors, ts) = (VehicleParams::default(), RotorParams::default(), 0.01);
//! let gains = ControllerGains::default(); // the paper's table
//! let mut ekf = Ekf::new(p, &EkfConfig::default(), State::zeros());
//! let mut controller = AnyController::new(ControllerKind::Ahsmc, &gains, &p, ts);
//! let mut x = State::zeros();
//! let mut applied = None; // the input that acted over the last period
//! for k in 0..200 {
//!     let r = Scenario::Setpoint.sample(k as f64 * ts); // step to (12, 12, 12) m
//!     if let Some(u) = applied {
//!         ekf.predict(&u, ts);
//!     }
//!     ekf.update(&x).unwrap(); // a noiseless full-state sensor
//!     let out = controller.update(&ekf.x, &r); // the controller sees the estimate only
//!     let act = apply_actuators(&p, &rotors, &out.u);
//!     x = integrate(&x, &act.u, &p, &Disturbance::default(), ts, 10);
//!     applied = Some(act.u);
//! }
//! assert!(x[idx::Z] > 0.5 && x[idx::X] > 0.0, "climbing towards the set point");
//! ```
#![no_std]
#![forbid(unsafe_code)]

#[cfg(any(test, feature = "clap", feature = "std"))]
extern crate std;

pub mod controllers;
pub mod ekf;
pub mod estimator;
pub mod flight;
pub mod flight_imu;
pub mod ins;
pub mod jacobian;
pub mod math;
pub mod mixer;
pub mod model;
pub mod params;
pub mod period;
pub mod quat;
pub mod real;
pub mod reference;
pub mod rigid_body;

pub use nalgebra;
pub use real::Real;

/// 12-state vector in EKF ordering `[x, y, z, phi, theta, psi, xd, yd, zd, phid, thetad, psid]`.
pub type State<T = f64> = nalgebra::SVector<T, 12>;
/// Input vector `[Fz, C1, C2, C3]` (N, N·m, N·m, N·m).
pub type Input<T = f64> = nalgebra::SVector<T, 4>;
/// 12×12 matrix (covariances, state Jacobian).
pub type Mat12<T = f64> = nalgebra::SMatrix<T, 12, 12>;

/// Indices into [`State`], named as the CSV columns: positions, Euler angles,
/// their rates (`XD` = ẋ, ..., `PHID` = φ̇, the small-angle body rates). The
/// paper's controller section renumbers the state (x1 = x, x2 = xd, ...),
/// which this crate never uses.
pub mod idx {
    pub const X: usize = 0;
    pub const Y: usize = 1;
    pub const Z: usize = 2;
    pub const PHI: usize = 3;
    pub const THETA: usize = 4;
    pub const PSI: usize = 5;
    pub const XD: usize = 6;
    pub const YD: usize = 7;
    pub const ZD: usize = 8;
    pub const PHID: usize = 9;
    pub const THETAD: usize = 10;
    pub const PSID: usize = 11;
    /// Column names of the 12 states, in order.
    pub const NAMES: [&str; 12] = [
        "x", "y", "z", "phi", "theta", "psi", "xd", "yd", "zd", "phid", "thetad", "psid",
    ];
}
