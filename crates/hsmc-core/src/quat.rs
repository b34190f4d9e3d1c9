//! Attitude, written once: unit quaternions (w, x, y, z, body to world,
//! Hamilton product; world z up, body x forward, y left, z up), rotation
//! matrices and ZYX Euler angles, and the 12 Euler quantities of a pose.
//! The rigid body, the IMU EKF and SE3 all take them from here.

use crate::math::sin_cos;
use crate::real::{clamp, Real, ScalarReal};
use crate::{idx, State};
use nalgebra::{Matrix3, Vector3};

/// The body-to-world rotation matrix R(q) of a unit quaternion (w, x, y, z).
#[inline(always)]
pub fn rotation<T: Real>(q: &[T; 4]) -> Matrix3<T> {
    let [w, x, y, z] = *q;
    let two = T::lit(2.0);
    let one = T::lit(1.0);
    Matrix3::new(
        one - two * (y * y + z * z),
        two * (x * y - w * z),
        two * (x * z + w * y),
        two * (x * y + w * z),
        one - two * (x * x + z * z),
        two * (y * z - w * x),
        two * (x * z - w * y),
        two * (y * z + w * x),
        one - two * (x * x + y * y),
    )
}

/// q̇ = ½ q ⊗ (0, Ω) for body rates Ω.
#[inline(always)]
pub fn quaternion_rate<T: Real>(q: &[T; 4], omega: &Vector3<T>) -> [T; 4] {
    let [w, x, y, z] = *q;
    let (p, qr, r) = (omega[0], omega[1], omega[2]);
    let h = T::lit(0.5);
    [
        -h * (x * p + y * qr + z * r),
        h * (w * p + y * r - z * qr),
        h * (w * qr + z * p - x * r),
        h * (w * r + x * qr - y * p),
    ]
}

/// The unit quaternion (w, x, y, z) of ZYX Euler angles, `Rz(ψ) Ry(θ) Rx(φ)`.
#[inline(always)]
pub fn from_euler_angles<T: Real>(phi: T, theta: T, psi: T) -> [T; 4] {
    let h = T::lit(0.5);
    let (sf, cf) = (phi * h).sin_cos();
    let (st, ct) = (theta * h).sin_cos();
    let (ss, cs) = (psi * h).sin_cos();
    [
        cf * ct * cs + sf * st * ss,
        sf * ct * cs - cf * st * ss,
        cf * st * cs + sf * ct * ss,
        cf * ct * ss - sf * st * cs,
    ]
}

/// The 12 Euler quantities the controllers and the EKF see of a position,
/// velocity, attitude `q` and body rate `omega`: position, ZYX roll, pitch
/// and yaw of `q`, velocity, and the Euler angle rates of the body rates,
/// [φ̇, θ̇, ψ̇] = W(φ, θ) Ω.
#[inline(always)]
pub fn euler_state_of<T: Real>(
    pos: &Vector3<T>,
    vel: &Vector3<T>,
    q: &[T; 4],
    omega: &Vector3<T>,
) -> State<T> {
    let [w, x, y, z] = *q;
    let one = T::lit(1.0);
    let two = T::lit(2.0);
    let phi = (two * (w * x + y * z)).atan2(one - two * (x * x + y * y));
    let sin_theta = clamp(two * (w * y - z * x), -one, one);
    let theta = sin_theta.asin();
    let psi = (two * (w * z + x * y)).atan2(one - two * (y * y + z * z));
    let (sf, cf) = phi.sin_cos();
    let ct = theta.cos();
    let (p, q, r) = (omega[0], omega[1], omega[2]);
    let mut e = State::<T>::zeros();
    for i in 0..3 {
        e[idx::X + i] = pos[i];
        e[idx::XD + i] = vel[i];
    }
    e[idx::PHI] = phi;
    e[idx::THETA] = theta;
    e[idx::PSI] = psi;
    e[idx::PHID] = p + (sf * q + cf * r) * sin_theta / ct;
    e[idx::THETAD] = cf * q - sf * r;
    e[idx::PSID] = (sf * q + cf * r) / ct;
    e
}

/// The rotation body-to-world of ZYX Euler angles, `Rz(ψ) Ry(θ) Rx(φ)`.
pub fn rotation_zyx<T: Real>(phi: T, theta: T, psi: T) -> Matrix3<T> {
    let (sf, cf) = sin_cos(phi);
    let (st, ct) = sin_cos(theta);
    let (sp, cp) = sin_cos(psi);
    Matrix3::new(
        cp * ct,
        cp * st * sf - sp * cf,
        cp * st * cf + sp * sf,
        sp * ct,
        sp * st * sf + cp * cf,
        sp * st * cf - cp * sf,
        -st,
        ct * sf,
        ct * cf,
    )
}

/// Body rates Ω from ZYX Euler angles and their rates:
/// `p = φ̇ − ψ̇ sin θ`, `q = θ̇ cos φ + ψ̇ cos θ sin φ`,
/// `r = −θ̇ sin φ + ψ̇ cos θ cos φ`.
pub fn body_rates<T: Real>(phi: T, theta: T, rates: [T; 3]) -> Vector3<T> {
    let (sf, cf) = sin_cos(phi);
    let (st, ct) = sin_cos(theta);
    let [fd, td, pd] = rates;
    Vector3::new(
        fd - pd * st,
        td * cf + pd * ct * sf,
        -td * sf + pd * ct * cf,
    )
}

/// ZYX Euler angle rates [φ̇, θ̇, ψ̇] = W(φ, θ) Ω of the body rates Ω, the
/// inverse of [`body_rates`]: `φ̇ = p + (q sin φ + r cos φ) tan θ`,
/// `θ̇ = q cos φ − r sin φ`, `ψ̇ = (q sin φ + r cos φ) / cos θ`. For a body
/// rate given in its own right (a gyro's); [`euler_state_of`] codes the
/// same map on the sine of θ it already has.
pub fn euler_rates<T: Real>(phi: T, theta: T, omega: &Vector3<T>) -> [T; 3] {
    let (sf, cf) = sin_cos(phi);
    let (st, ct) = sin_cos(theta);
    let (p, q, r) = (omega[0], omega[1], omega[2]);
    let across = sf * q + cf * r;
    [p + across * st / ct, cf * q - sf * r, across / ct]
}

/// ZYX Euler angles (φ, θ, ψ) of a rotation.
pub fn euler_of<T: Real>(r: &Matrix3<T>) -> [T; 3] {
    let one = T::one();
    [
        r[(2, 1)].atan2(r[(2, 2)]),
        (-clamp(r[(2, 0)], -one, one)).asin(),
        r[(1, 0)].atan2(r[(0, 0)]),
    ]
}

/// The Hamilton product a ⊗ b.
#[inline]
pub fn quat_mul<T: Real>(a: &[T; 4], b: &[T; 4]) -> [T; 4] {
    let [aw, ax, ay, az] = *a;
    let [bw, bx, by, bz] = *b;
    [
        aw * bw - ax * bx - ay * by - az * bz,
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
    ]
}

/// The conjugate (the inverse of a unit quaternion).
#[inline]
pub fn quat_conj<T: Real>(q: &[T; 4]) -> [T; 4] {
    [q[0], -q[1], -q[2], -q[3]]
}

/// The unit quaternion of the rotation vector `r` (axis × angle).
pub fn quat_exp<T: ScalarReal>(r: &Vector3<T>) -> [T; 4] {
    let lit = T::lit;
    let a2 = r.norm_squared();
    if a2 < lit(1e-4) {
        // Below 0.01 rad (an IMU interval's turn) the series to the
        // fourth order is exact to rounding: the next terms are under 1e-17.
        let x = lit(0.25) * a2;
        let c = lit(1.0) - x * (lit(0.5) - x / lit(24.0));
        let k = lit(0.5) * (lit(1.0) - x * (lit(1.0) / lit(6.0) - x / lit(120.0)));
        return [c, k * r.x, k * r.y, k * r.z];
    }
    let angle = a2.sqrt();
    let (s, c) = (lit(0.5) * angle).sin_cos();
    let k = s / angle;
    [c, k * r.x, k * r.y, k * r.z]
}

/// The rotation vector of a unit quaternion, the shorter way round.
pub fn quat_log<T: ScalarReal>(q: &[T; 4]) -> Vector3<T> {
    let q = if q[0] < T::zero() { q.map(|c| -c) } else { *q };
    let v = Vector3::new(q[1], q[2], q[3]);
    let s = v.norm();
    if s < T::lit(1e-12) {
        return v * T::lit(2.0);
    }
    let angle = T::lit(2.0) * s.atan2(q[0]);
    v * (angle / s)
}

/// `q` scaled to unit norm.
pub fn normalized<T: Real>(q: [T; 4]) -> [T; 4] {
    let n = q.iter().fold(T::zero(), |a, c| a + *c * *c).sqrt();
    q.map(|c| c / n)
}

/// The ZYX yaw of the rotation `r` (rad).
pub fn yaw_of<T: Real>(r: &Matrix3<T>) -> T {
    r[(1, 0)].atan2(r[(0, 0)])
}

/// The angle `a` wrapped to (−π, π].
pub fn wrap_pi<T: ScalarReal>(a: T) -> T {
    let pi = T::lit(core::f64::consts::PI);
    let two_pi = T::lit(2.0 * core::f64::consts::PI);
    let w = a - two_pi * ((a + pi) / two_pi).floor();
    if w <= -pi {
        w + two_pi
    } else {
        w
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn euler_rates_invert_body_rates_and_agree_with_the_pose_map() {
        for (phi, theta, psi) in [(0.3, -0.7, 2.0), (-1.2, 0.4, -0.5), (0.0, 1.3, 0.1)] {
            let rates = [0.4, -1.1, 0.25];
            let omega = body_rates(phi, theta, rates);
            let back = euler_rates(phi, theta, &omega);
            for i in 0..3 {
                assert!((back[i] - rates[i]).abs() < 1e-12, "{i}: {back:?}");
            }
            let q = from_euler_angles(phi, theta, psi);
            let e = euler_state_of(&Vector3::zeros(), &Vector3::zeros(), &q, &omega);
            for i in 0..3 {
                assert!((e[9 + i] - rates[i]).abs() < 1e-12, "{i}: {e:?}");
            }
        }
    }
}
