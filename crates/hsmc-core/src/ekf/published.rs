//! The as-published filter of the paper preset ([`super::EkfVariant::Published`]),
//! whole functions of their own: linear prediction without gravity, the
//! appendix Jacobian, and the update `P = (I - f K) P⁻` with the published
//! model's factor f = 12 (docs/deviations.md rows 2-5).

use super::{Ekf, EkfError, UpdateInfo};
use crate::jacobian::{appendix_state_jacobian, input_jacobian};
use crate::real::Real;
use crate::{Input, Mat12, State};

impl<T: Real> Ekf<T> {
    /// The published model's prediction (see [`EkfVariant::Published`]).
    pub(super) fn predict_published(&mut self, u: &Input<T>, ts: T) {
        let a = appendix_state_jacobian(&self.x, &self.params);
        let b = input_jacobian(&self.x, &self.params);
        self.x += (a * self.x + b * u) * ts;
        self.p = a * self.p * a.transpose() + self.q;
    }

    /// The published model's update with C = I (see [`EkfVariant::Published`]).
    pub(super) fn update_published(&mut self, y: &State<T>) -> Result<UpdateInfo<T>, EkfError> {
        let mut s = self.p;
        for i in 0..12 {
            s[(i, i)] += self.r[i];
        }
        let s_inv = T::try_inverse(&s).ok_or(EkfError::InnovationNotPositiveDefinite)?;
        let k = self.p * s_inv;
        let nu = y - self.x;
        let nis = nu.dot(&(s_inv * nu));
        self.p = (Mat12::<T>::identity() - k * self.gain_factor) * self.p;
        self.x += k * nu;
        Ok(UpdateInfo { nis })
    }
}
