//! IMU samples combined into the filter's prediction period, as PX4
//! EKF2's `imu_down_sampler` does (`EKF2_PREDICT_US`): the covariance is
//! predicted once per period while the output follows every sample. The
//! combined sample turns by the product of the samples' rotations, and its
//! velocity change is each sample's specific force rotated into the frame
//! at the period's start (the sculling of a turning body included).

use super::nav::ImuSample;
use crate::quat::rotation;
use crate::quat::{quat_exp, quat_log, quat_mul};
use crate::real::ScalarReal;
use nalgebra::Vector3;

/// Most samples one prediction period combines.
pub const MAX_COMBINED: usize = 32;

#[derive(Clone, Debug)]
pub struct Downsampler<T = f64> {
    period: f64,
    dt_sum: f64,
    /// Rotation from the period's start.
    dq: [T; 4],
    /// Velocity change in the frame at the period's start (m/s).
    dvel: Vector3<T>,
    /// The period's samples so far, with their intervals.
    raw: [(ImuSample<T>, f64); MAX_COMBINED],
    len: usize,
}

impl<T: ScalarReal> Downsampler<T> {
    /// Combines samples over `period` seconds (0: none, each sample alone).
    pub fn new(period: f64) -> Self {
        Self {
            period,
            dt_sum: 0.0,
            dq: [T::one(), T::zero(), T::zero(), T::zero()],
            dvel: Vector3::zeros(),
            raw: [(ImuSample::default(), 0.0); MAX_COMBINED],
            len: 0,
        }
    }

    /// Adds `s` (interval `dt`); the combined sample and its interval once
    /// the period is full. A period of one sample gives it unchanged.
    pub fn add(&mut self, s: &ImuSample<T>, dt: f64) -> Option<(ImuSample<T>, f64)> {
        let omega = Vector3::from(s.gyro);
        let e = quat_exp(&(omega * T::lit(0.5 * dt)));
        let mid = quat_mul(&self.dq, &e);
        self.dvel += rotation(&mid) * Vector3::from(s.accel) * T::lit(dt);
        self.dq = quat_mul(&mid, &e);
        self.dt_sum += dt;
        self.raw[self.len] = (*s, dt);
        self.len += 1;
        if self.dt_sum < self.period - 1e-9 && self.len < MAX_COMBINED {
            return None;
        }
        let out = if self.len == 1 {
            (*s, dt)
        } else {
            let t = T::lit(self.dt_sum);
            let rate = quat_log(&self.dq) / t;
            // The mean specific force that `Nav::propagate` rotates by the
            // mid-period attitude.
            let half = rotation(&quat_exp(&(rate * (T::lit(0.5) * t))));
            let accel = half.transpose() * self.dvel / t;
            let mut clipped = [false; 3];
            for (r, _) in &self.raw[..self.len] {
                for (c, &k) in clipped.iter_mut().zip(&r.clipped) {
                    *c |= k;
                }
            }
            let c = ImuSample {
                t: s.t,
                gyro: rate.into(),
                accel: accel.into(),
                clipped,
            };
            (c, self.dt_sum)
        };
        *self = Self::new(self.period);
        Some(out)
    }

    /// The samples of the period not yet combined.
    pub fn pending(&self) -> &[(ImuSample<T>, f64)] {
        &self.raw[..self.len]
    }
}
