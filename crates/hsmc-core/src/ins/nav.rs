//! The onboard estimator's nominal state and its strapdown propagation:
//! position, velocity and attitude driven by the IMU, with the gyro and
//! accelerometer biases it estimates. Quaternions are (w, x, y, z), body
//! to world, as in [`crate::rigid_body`]; the world z axis points up.

use crate::rigid_body::{euler_state, rotation, RigidState};
use crate::State;
use nalgebra::{Matrix3, Vector3};

/// One IMU sample: the body rate and the specific force averaged over the
/// interval that ends at `t` (what a real IMU's delta angle and delta
/// velocity divided by their interval give: PX4's `sensor_combined`).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct ImuSample {
    /// End of the interval (s).
    pub t: f64,
    /// Body rate (rad/s).
    pub gyro: [f64; 3],
    /// Specific force R_bwᵀ(v̇ + g e_z) (m/s²).
    pub accel: [f64; 3],
    /// The accelerometer axes at their full scale during the interval
    /// (the driver's clipping flags, PX4's `accelerometer_clipping`): the
    /// filter then trusts those axes little (see [`super::filter::propagate`]).
    pub clipped: [bool; 3],
}

impl ImuSample {
    pub fn is_finite(&self) -> bool {
        self.t.is_finite()
            && self.gyro.iter().all(|v| v.is_finite())
            && self.accel.iter().all(|v| v.is_finite())
    }
}

/// The nominal state: the navigation solution and the IMU biases.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Nav {
    /// World position (m).
    pub p: Vector3<f64>,
    /// World velocity (m/s).
    pub v: Vector3<f64>,
    /// Attitude, body to world (w, x, y, z).
    pub q: [f64; 4],
    /// Gyro bias (rad/s).
    pub bg: Vector3<f64>,
    /// Accelerometer bias (m/s²).
    pub ba: Vector3<f64>,
}

impl Default for Nav {
    fn default() -> Self {
        Self {
            p: Vector3::zeros(),
            v: Vector3::zeros(),
            q: [1.0, 0.0, 0.0, 0.0],
            bg: Vector3::zeros(),
            ba: Vector3::zeros(),
        }
    }
}

impl Nav {
    /// The navigation solution of the 12 Euler quantities `e` (rates
    /// ignored), biases zero.
    pub fn from_euler(e: &State) -> Self {
        let s: RigidState = crate::rigid_body::from_euler(e, 0.0);
        Self {
            p: s.pos,
            v: s.vel,
            q: s.q,
            ..Self::default()
        }
    }

    /// The 12 Euler quantities the controllers take, with the body rate
    /// `omega` (the bias-corrected gyro).
    pub fn euler_state(&self, omega: &Vector3<f64>) -> State {
        euler_state(&RigidState {
            pos: self.p,
            vel: self.v,
            q: self.q,
            omega: *omega,
            rotors: [0.0; 4],
        })
    }

    pub fn rotation(&self) -> Matrix3<f64> {
        rotation(&self.q)
    }

    /// One strapdown step over `dt` with the bias-corrected rate `omega`
    /// and specific force `f`, both the interval's means: the attitude by
    /// the exact rotation of `omega dt`, the velocity and position with the
    /// specific force rotated at the interval's mid attitude.
    pub fn propagate(&mut self, omega: &Vector3<f64>, f: &Vector3<f64>, dt: f64, gravity: f64) {
        let e = quat_exp(&(omega * (0.5 * dt)));
        let half = quat_mul(&self.q, &e);
        let mut acc = rotation(&half) * f;
        acc.z -= gravity;
        self.p += self.v * dt + acc * (0.5 * dt * dt);
        self.v += acc * dt;
        // Exp(ω dt) = Exp(ω dt/2)²: the second half turn about the same axis.
        self.q = normalized(quat_mul(&half, &e));
    }

    /// The error state `dx` (position, velocity, attitude in the body
    /// frame, gyro bias, accelerometer bias) added to the nominal state.
    pub fn inject(&mut self, dx: &nalgebra::SVector<f64, 15>) {
        self.p += dx.fixed_rows::<3>(0);
        self.v += dx.fixed_rows::<3>(3);
        let dth: Vector3<f64> = dx.fixed_rows::<3>(6).into_owned();
        self.q = normalized(quat_mul(&self.q, &quat_exp(&dth)));
        self.bg += dx.fixed_rows::<3>(9);
        self.ba += dx.fixed_rows::<3>(12);
    }

    pub fn is_finite(&self) -> bool {
        self.p.iter().all(|v| v.is_finite())
            && self.v.iter().all(|v| v.is_finite())
            && self.q.iter().all(|v| v.is_finite())
            && self.bg.iter().all(|v| v.is_finite())
            && self.ba.iter().all(|v| v.is_finite())
    }
}

/// The Hamilton product a ⊗ b.
pub fn quat_mul(a: &[f64; 4], b: &[f64; 4]) -> [f64; 4] {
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
pub fn quat_conj(q: &[f64; 4]) -> [f64; 4] {
    [q[0], -q[1], -q[2], -q[3]]
}

/// The unit quaternion of the rotation vector `r` (axis × angle).
pub fn quat_exp(r: &Vector3<f64>) -> [f64; 4] {
    let a2 = r.norm_squared();
    if a2 < 1e-4 {
        // Below 0.01 rad (an IMU interval's turn) the series to the
        // fourth order is exact to rounding: the next terms are under 1e-17.
        let x = 0.25 * a2;
        let c = 1.0 - x * (0.5 - x / 24.0);
        let k = 0.5 * (1.0 - x * (1.0 / 6.0 - x / 120.0));
        return [c, k * r.x, k * r.y, k * r.z];
    }
    let angle = libm::sqrt(a2);
    let (s, c) = libm::sincos(0.5 * angle);
    let k = s / angle;
    [c, k * r.x, k * r.y, k * r.z]
}

/// The rotation vector of a unit quaternion, the shorter way round.
pub fn quat_log(q: &[f64; 4]) -> Vector3<f64> {
    let q = if q[0] < 0.0 { q.map(|c| -c) } else { *q };
    let v = Vector3::new(q[1], q[2], q[3]);
    let s = v.norm();
    if s < 1e-12 {
        return v * 2.0;
    }
    let angle = 2.0 * libm::atan2(s, q[0]);
    v * (angle / s)
}

/// `q` scaled to unit norm.
pub fn normalized(q: [f64; 4]) -> [f64; 4] {
    let n = libm::sqrt(q.iter().map(|c| c * c).sum::<f64>());
    q.map(|c| c / n)
}

/// The ZYX yaw of the rotation `r` (rad).
pub fn yaw_of(r: &Matrix3<f64>) -> f64 {
    libm::atan2(r[(1, 0)], r[(0, 0)])
}

/// The angle `a` wrapped to (−π, π].
pub fn wrap_pi(a: f64) -> f64 {
    let two_pi = 2.0 * core::f64::consts::PI;
    let w = a - two_pi * libm::floor((a + core::f64::consts::PI) / two_pi);
    if w <= -core::f64::consts::PI {
        w + two_pi
    } else {
        w
    }
}
