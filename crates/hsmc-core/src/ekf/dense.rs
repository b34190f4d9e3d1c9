//! The textbook dense EKF: `P⁻ = Φ P Φᵀ + Q` with the full 12×12 Jacobian and
//! the batch Joseph-form update with a Cholesky solve. The structured forms
//! are tested equal to these (`structured_equals_dense_over_a_run`).

use super::{Ekf, EkfError, UpdateInfo};
use crate::jacobian::state_jacobian;
use crate::math::wrap_angle;
use crate::real::Real;
use crate::{idx, Input, Mat12, State};
use nalgebra::{SMatrix, SVector};

impl<T: Real> Ekf<T> {
    /// `P ← Φ P Φᵀ + Q`, `Φ = I + A(X, U) Ts`, dense.
    // Inlined into predict as before the split (it was part of predict's body).
    #[inline(always)]
    pub(super) fn propagate_dense(&mut self, u: &Input<T>, ts: T) {
        let a = state_jacobian(&self.x, u, &self.params);
        let phi = Mat12::<T>::identity() + a * ts;
        self.p = phi * self.p * phi.transpose() + self.q;
        symmetrize(&mut self.p);
    }

    /// Dense update for a sensor that measures the first `M` states directly
    /// (`H = [I_M 0]`), Joseph form `P = (I-KH) P (I-KH)ᵀ + K R Kᵀ`.
    pub(super) fn update_prefix<const M: usize>(
        &mut self,
        y: &State<T>,
    ) -> Result<UpdateInfo<T>, EkfError> {
        let mut nu = SVector::<T, M>::zeros();
        for i in 0..M {
            nu[i] = y[i] - self.x[i];
            if (idx::PHI..=idx::PSI).contains(&i) {
                nu[i] = wrap_angle(nu[i]);
            }
        }
        let mut s: SMatrix<T, M, M> = self.p.fixed_view::<M, M>(0, 0).into_owned();
        for i in 0..M {
            s[(i, i)] += self.r[i];
        }
        let pht: SMatrix<T, 12, M> = self.p.fixed_view::<12, M>(0, 0).into_owned();
        let not_pd = EkfError::InnovationNotPositiveDefinite;
        // K = P Hᵀ S⁻¹, solved as S Kᵀ = H P.
        let k: SMatrix<T, 12, M> = T::cholesky_solve(&s, &pht.transpose())
            .ok_or(not_pd)?
            .transpose();
        let nis = nu.dot(&T::cholesky_solve(&s, &nu).ok_or(not_pd)?);
        let mut ikh = Mat12::<T>::identity();
        for j in 0..M {
            for i in 0..12 {
                ikh[(i, j)] -= k[(i, j)];
            }
        }
        let mut kr = k;
        for j in 0..M {
            for i in 0..12 {
                kr[(i, j)] *= self.r[j];
            }
        }
        self.p = ikh * self.p * ikh.transpose() + kr * k.transpose();
        symmetrize(&mut self.p);
        self.x += k * nu;
        Ok(UpdateInfo { nis })
    }
}

fn symmetrize<T: Real>(p: &mut Mat12<T>) {
    for i in 0..12 {
        for j in (i + 1)..12 {
            let v = T::lit(0.5) * (p[(i, j)] + p[(j, i)]);
            p[(i, j)] = v;
            p[(j, i)] = v;
        }
    }
}
