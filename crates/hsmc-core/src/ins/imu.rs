//! The ideal IMU of the rigid body: what an accelerometer and a gyro
//! fixed to the body at `lever` from the centre of mass read, before
//! their noise.

use crate::quat::rotation;
use crate::real::Real;
use crate::rigid_body::RigidState;
use nalgebra::Vector3;

/// The body rate Ω and the specific force at `lever` (body frame, m) of
/// the state `s` with time derivative `d` (`rigid_body::derivative`, so
/// drag, rotor forces and wind are in it), in the body's float type:
/// f = R_bwᵀ(v̇ + g e_z) + Ω̇ × r + Ω × (Ω × r).
pub fn ideal_imu<T: Real>(
    s: &RigidState<T>,
    d: &RigidState<T>,
    gravity: T,
    lever: &Vector3<T>,
) -> (Vector3<T>, Vector3<T>) {
    let mut a = d.vel;
    a.z += gravity;
    let f = rotation(&s.q).transpose() * a
        + d.omega.cross(lever)
        + s.omega.cross(&s.omega.cross(lever));
    (s.omega, f)
}
