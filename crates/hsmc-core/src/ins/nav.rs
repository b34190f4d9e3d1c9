//! The onboard estimator's nominal state and its strapdown propagation:
//! position, velocity and attitude driven by the IMU, with the gyro and
//! accelerometer biases it estimates. Quaternions are (w, x, y, z), body
//! to world, as in [`crate::quat`]; the world z axis points up.

use crate::quat::{euler_state_of, from_euler_angles, normalized, quat_exp, quat_mul, rotation};
use crate::real::ScalarReal;
use crate::{idx, State};
use nalgebra::{Matrix3, Vector3};

/// One IMU sample: the body rate and the specific force averaged over the
/// interval that ends at `t` (what a real IMU's delta angle and delta
/// velocity divided by their interval give: PX4's `sensor_combined`).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct ImuSample<T = f64> {
    /// End of the interval (s). Times stay f64 in an f32 filter, as
    /// EKF2 keeps them in integer microseconds: an f32 second is coarser
    /// than a 1 kHz sample period after 2.3 hours.
    pub t: f64,
    /// Body rate (rad/s).
    pub gyro: [T; 3],
    /// Specific force R_bwᵀ(v̇ + g e_z) (m/s²).
    pub accel: [T; 3],
    /// The accelerometer axes at their full scale during the interval
    /// (the driver's clipping flags, PX4's `accelerometer_clipping`): the
    /// filter then trusts those axes little (see [`super::filter::propagate`]).
    pub clipped: [bool; 3],
}

impl<T: ScalarReal> ImuSample<T> {
    pub fn is_finite(&self) -> bool {
        self.t.is_finite()
            && self.gyro.iter().all(|v| v.finite())
            && self.accel.iter().all(|v| v.finite())
    }

    /// The sample rounded to `U` (an f32 filter's input).
    pub fn cast<U: ScalarReal>(&self) -> ImuSample<U> {
        ImuSample {
            t: self.t,
            gyro: self.gyro.map(|v| U::lit(v.to_f64())),
            accel: self.accel.map(|v| U::lit(v.to_f64())),
            clipped: self.clipped,
        }
    }
}

/// The nominal state: the navigation solution and the IMU biases.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Nav<T = f64> {
    /// World position (m).
    pub p: Vector3<T>,
    /// World velocity (m/s).
    pub v: Vector3<T>,
    /// Attitude, body to world (w, x, y, z).
    pub q: [T; 4],
    /// Gyro bias (rad/s).
    pub bg: Vector3<T>,
    /// Accelerometer bias (m/s²).
    pub ba: Vector3<T>,
}

impl<T: ScalarReal> Default for Nav<T> {
    fn default() -> Self {
        Self {
            p: Vector3::zeros(),
            v: Vector3::zeros(),
            q: [T::one(), T::zero(), T::zero(), T::zero()],
            bg: Vector3::zeros(),
            ba: Vector3::zeros(),
        }
    }
}

impl<T: ScalarReal> Nav<T> {
    /// The navigation solution of the 12 Euler quantities `e` (rates
    /// ignored), biases zero.
    pub fn from_euler(e: &State<T>) -> Self {
        Self {
            p: Vector3::new(e[idx::X], e[idx::Y], e[idx::Z]),
            v: Vector3::new(e[idx::XD], e[idx::YD], e[idx::ZD]),
            q: from_euler_angles(e[idx::PHI], e[idx::THETA], e[idx::PSI]),
            ..Self::default()
        }
    }

    /// The 12 Euler quantities the controllers take, with the body rate
    /// `omega` (the bias-corrected gyro).
    pub fn euler_state(&self, omega: &Vector3<T>) -> State<T> {
        euler_state_of(&self.p, &self.v, &self.q, omega)
    }

    pub fn rotation(&self) -> Matrix3<T> {
        rotation(&self.q)
    }

    /// One strapdown step over `dt` with the bias-corrected rate `omega`
    /// and specific force `f`, both the interval's means: the attitude by
    /// the exact rotation of `omega dt`, the velocity and position with the
    /// specific force rotated at the interval's mid attitude.
    pub fn propagate(&mut self, omega: &Vector3<T>, f: &Vector3<T>, dt: T, gravity: T) {
        let half_dt = T::lit(0.5) * dt;
        let e = quat_exp(&(omega * half_dt));
        let half = quat_mul(&self.q, &e);
        let mut acc = rotation(&half) * f;
        acc.z -= gravity;
        self.p += self.v * dt + acc * (half_dt * dt);
        self.v += acc * dt;
        // Exp(ω dt) = Exp(ω dt/2)²: the second half turn about the same axis.
        self.q = normalized(quat_mul(&half, &e));
    }

    /// The error state `dx` (position, velocity, attitude in the body
    /// frame, gyro bias, accelerometer bias) added to the nominal state.
    pub fn inject(&mut self, dx: &nalgebra::SVector<T, 15>) {
        self.p += dx.fixed_rows::<3>(0);
        self.v += dx.fixed_rows::<3>(3);
        let dth: Vector3<T> = dx.fixed_rows::<3>(6).into_owned();
        self.q = normalized(quat_mul(&self.q, &quat_exp(&dth)));
        self.bg += dx.fixed_rows::<3>(9);
        self.ba += dx.fixed_rows::<3>(12);
    }

    pub fn is_finite(&self) -> bool {
        self.p.iter().all(|v| v.finite())
            && self.v.iter().all(|v| v.finite())
            && self.q.iter().all(|v| v.finite())
            && self.bg.iter().all(|v| v.finite())
            && self.ba.iter().all(|v| v.finite())
    }

    /// The state rounded to `U`.
    pub fn cast<U: ScalarReal>(&self) -> Nav<U> {
        let v = |x: &Vector3<T>| x.map(|c| U::lit(c.to_f64()));
        Nav {
            p: v(&self.p),
            v: v(&self.v),
            q: self.q.map(|c| U::lit(c.to_f64())),
            bg: v(&self.bg),
            ba: v(&self.ba),
        }
    }
}
