//! The ideal IMU of the rigid body: what an accelerometer and a gyro
//! fixed to the body at `lever` from the centre of mass read, before
//! their noise.

use crate::quat::rotation;
use crate::rigid_body::RigidState;
use nalgebra::Vector3;

/// The body rate Ω and the specific force at `lever` (body frame, m) of
/// the state `s` with time derivative `d` (`rigid_body::derivative_with`,
/// so drag, rotor forces and wind are in it):
/// f = R_bwᵀ(v̇ + g e_z) + Ω̇ × r + Ω × (Ω × r).
pub fn ideal_imu(
    s: &RigidState,
    d: &RigidState,
    gravity: f64,
    lever: &Vector3<f64>,
) -> (Vector3<f64>, Vector3<f64>) {
    let mut a = d.vel;
    a.z += gravity;
    let f = rotation(&s.q).transpose() * a
        + d.omega.cross(lever)
        + s.omega.cross(&s.omega.cross(lever));
    (s.omega, f)
}
