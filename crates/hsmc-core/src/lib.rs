//! Core math of hsmc: the quadrotor plant, its Jacobians, the EKF, the
//! references and every control law of the paper "A Class of Hierarchical
//! Sliding Mode Control based on Extended Kalman filter for Quadrotor UAVs".
//!
//! `#![no_std]`, no I/O and no allocation: every type is fixed-size, so the
//! same code runs on a flight computer and inside a Monte Carlo batch.
#![no_std]
#![forbid(unsafe_code)]

#[cfg(test)]
extern crate std;

pub mod controllers;
pub mod ekf;
pub mod jacobian;
pub mod math;
pub mod mixer;
pub mod model;
pub mod params;
pub mod reference;

pub use nalgebra;

/// 12-state vector in EKF ordering `[x, y, z, phi, theta, psi, xd, yd, zd, phid, thetad, psid]`.
pub type State = nalgebra::SVector<f64, 12>;
/// Input vector `[Fz, C1, C2, C3]` (N, N·m, N·m, N·m).
pub type Input = nalgebra::SVector<f64, 4>;
/// 12×12 matrix (covariances, state Jacobian).
pub type Mat12 = nalgebra::SMatrix<f64, 12, 12>;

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
