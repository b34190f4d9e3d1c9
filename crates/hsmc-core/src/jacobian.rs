//! Analytic Jacobians of the plant (paper appendix, completed).
//!
//! The appendix gives A = [[0, I], [0, A1]] with only the drag and
//! gyroscopic terms in A1; it linearizes with U held as a coefficient and so
//! omits dF/d(angles) of the thrust terms. The full Jacobian is used here
//! (see docs/deviations.md).

use crate::math::sin_cos;
use crate::model::thrust_direction;
use crate::params::VehicleParams;
use crate::real::Real;
use crate::{idx, Input, Mat12, State};
use nalgebra::SMatrix;

/// State Jacobian `A = dF/dX` at `(x, u)` (paper appendix, matrix A, plus the
/// angle columns of the thrust terms).
pub fn state_jacobian<T: Real>(x: &State<T>, u: &Input<T>, p: &VehicleParams<T>) -> Mat12<T> {
    state_jacobian_blocks(x, u, p).to_dense()
}

/// The state Jacobian by its blocks. In 3×3 blocks over (position, angle,
/// velocity, rate) it is always
/// `A = [[0, 0, I, 0], [0, 0, 0, I], [0, T, D, 0], [0, 0, 0, G]]`:
/// T the thrust rows' angle partials, D the linear drag, G the gyroscopic
/// coupling. Only T, D, G are stored (15 numbers instead of 144).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JacobianBlocks<T: Real = f64> {
    /// d(xdd, ydd, zdd)/d(phi, theta, psi).
    pub t: [[T; 3]; 3],
    /// d(xdd, ydd, zdd)/d(xd, yd, zd) (diagonal).
    pub d: [T; 3],
    /// d(phidd, thetadd, psidd)/d(phid, thetad, psid) (zero diagonal).
    pub g: [[T; 3]; 3],
}

impl<T: Real> JacobianBlocks<T> {
    /// The full 12×12 matrix.
    pub fn to_dense(&self) -> Mat12<T> {
        let mut a = Mat12::<T>::zeros();
        for i in 0..6 {
            a[(i, i + 6)] = T::one();
        }
        for r in 0..3 {
            a[(idx::XD + r, idx::XD + r)] = self.d[r];
            for c in 0..3 {
                a[(idx::XD + r, idx::PHI + c)] = self.t[r][c];
                a[(idx::PHID + r, idx::PHID + c)] = self.g[r][c];
            }
        }
        a
    }
}

/// The analytic state Jacobian by blocks (the thrust rows' angle partials,
/// drag, gyroscopic terms), for [`state_jacobian`] and the structured
/// covariance propagation.
#[inline(always)]
pub fn state_jacobian_blocks<T: Real>(
    x: &State<T>,
    u: &Input<T>,
    p: &VehicleParams<T>,
) -> JacobianBlocks<T> {
    let m = p.mass;
    let [ixx, iyy, izz] = p.inertia;
    let k = u[0] / m;
    let (sf, cf) = sin_cos(x[idx::PHI]);
    let (st, ct) = sin_cos(x[idx::THETA]);
    let (ss, cs) = sin_cos(x[idx::PSI]);
    let (pr, qr, rr) = (x[idx::PHID], x[idx::THETAD], x[idx::PSID]);
    let (g1, g2, g3) = ((iyy - izz) / ixx, (izz - ixx) / iyy, (ixx - iyy) / izz);
    JacobianBlocks {
        t: [
            [
                (ss * cf - cs * st * sf) * k,
                cs * ct * cf * k,
                (cs * sf - ss * st * cf) * k,
            ],
            [
                (-ss * st * sf - cs * cf) * k,
                ss * ct * cf * k,
                (cs * st * cf + ss * sf) * k,
            ],
            [-ct * sf * k, -st * cf * k, T::zero()],
        ],
        d: [-p.drag[0] / m, -p.drag[1] / m, -p.drag[2] / m],
        g: [
            [T::zero(), rr * g1, qr * g1],
            [rr * g2, T::zero(), pr * g2],
            [qr * g3, pr * g3, T::zero()],
        ],
    }
}

/// The appendix's A as printed: `[[0, I], [0, A1]]`, `A1 = blockdiag(-diag(Kd)/m, A22)`,
/// i.e. [`state_jacobian`] without the thrust terms' angle columns. Used only
/// by the as-published filter ([`crate::ekf::EkfVariant::Published`]).
pub fn appendix_state_jacobian<T: Real>(x: &State<T>, p: &VehicleParams<T>) -> Mat12<T> {
    let mut a = state_jacobian(x, &Input::<T>::zeros(), p);
    for i in idx::XD..=idx::ZD {
        for j in idx::PHI..=idx::PSI {
            a[(i, j)] = T::zero();
        }
    }
    a
}

/// Input Jacobian `B = dF/dU` (paper appendix, matrix B: B11 = (b_x, b_y, b_z)
/// and diag(1/Ixx, 1/Iyy, 1/Izz)).
pub fn input_jacobian<T: Real>(x: &State<T>, p: &VehicleParams<T>) -> SMatrix<T, 12, 4> {
    let mut b = SMatrix::<T, 12, 4>::zeros();
    let d = thrust_direction(x[idx::PHI], x[idx::THETA], x[idx::PSI]);
    for i in 0..3 {
        b[(6 + i, 0)] = d[i] / p.mass;
        b[(9 + i, 1 + i)] = T::one() / p.inertia[i];
    }
    b
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{dynamics, Disturbance};
    use proptest::prelude::*;

    fn state_from(v: &[f64]) -> State {
        State::from_column_slice(v)
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]
        /// A and B against central finite differences at random states.
        #[test]
        fn jacobians_match_finite_differences(
            v in proptest::collection::vec(-1.2..1.2f64, 12),
            fz in 0.0..50.0f64,
            c in proptest::collection::vec(-0.05..0.05f64, 3),
        ) {
            let p = VehicleParams::default();
            let x = state_from(&v);
            let u = Input::new(fz, c[0], c[1], c[2]);
            let d = Disturbance::default();
            let a = state_jacobian(&x, &u, &p);
            let b = input_jacobian(&x, &p);
            let h = 1e-6;
            for j in 0..12 {
                let mut xp = x; xp[j] += h;
                let mut xm = x; xm[j] -= h;
                let col = (dynamics(&xp, &u, &p, &d) - dynamics(&xm, &u, &p, &d)) / (2.0 * h);
                for i in 0..12 {
                    let tol = 1e-6 * (1.0 + col[i].abs());
                    prop_assert!((a[(i, j)] - col[i]).abs() < tol, "A[{},{}] = {} vs fd {}", i, j, a[(i, j)], col[i]);
                }
            }
            for j in 0..4 {
                let hj = if j == 0 { 1e-4 } else { 1e-7 };
                let mut up = u; up[j] += hj;
                let mut um = u; um[j] -= hj;
                let col = (dynamics(&x, &up, &p, &d) - dynamics(&x, &um, &p, &d)) / (2.0 * hj);
                for i in 0..12 {
                    let tol = 1e-6 * (1.0 + col[i].abs());
                    prop_assert!((b[(i, j)] - col[i]).abs() < tol, "B[{},{}]", i, j);
                }
            }
        }
    }
}
