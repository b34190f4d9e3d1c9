//! The error-state covariance of the onboard estimator: its propagation
//! with the IMU and the scalar updates the aiding measurements make.
//!
//! Error state (15): δp, δv (world), δθ (body: R = R̂ Exp(δθ)), δb_g,
//! δb_a. Continuous error dynamics (Solà, "Quaternion kinematics for the
//! error-state Kalman filter", 2017, eq. 237 with the local attitude
//! error):
//!
//! δṗ = δv, δv̇ = −R̂[f]× δθ − R̂ δb_a − R̂ n_a, δθ̇ = −[ω]× δθ − δb_g − n_g,
//! δḃ_g = n_bg, δḃ_a = n_ba.

use crate::quat::quat_exp;
use crate::quat::rotation;
use crate::real::ScalarReal;
use nalgebra::{Matrix3, SMatrix, SVector, Vector3};

/// The 15 × 15 error covariance.
pub type Cov<T = f64> = SMatrix<T, 15, 15>;
/// An error-state vector, or one measurement's row of H.
pub type Err15<T = f64> = SVector<T, 15>;

/// Offsets of the error-state blocks.
pub mod block {
    pub const P: usize = 0;
    pub const V: usize = 3;
    pub const TH: usize = 6;
    pub const BG: usize = 9;
    pub const BA: usize = 12;
}

/// The cross-product matrix [a]×.
pub fn skew<T: ScalarReal>(a: &Vector3<T>) -> Matrix3<T> {
    let o = T::zero();
    Matrix3::new(o, -a.z, a.y, a.z, o, -a.x, -a.y, a.x, o)
}

/// The process noise of one IMU interval: white-noise densities of the
/// gyro (rad/s/√Hz) and the accelerometer (m/s²/√Hz), and the densities of
/// their bias random walks (rad/s/√s, m/s²/√s).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ProcessNoise {
    pub gyro: f64,
    pub accel: f64,
    pub gyro_bias: f64,
    pub accel_bias: f64,
}

/// The standard deviation (m/s²) the filter gives a clipped
/// accelerometer axis over its interval: PX4 EKF2's `BADACC_BIAS_PNOISE`
/// (src/modules/ekf2/EKF/covariance.cpp, `predictCovariance`).
pub const CLIPPED_ACCEL_SIGMA: f64 = 4.9;

/// P ← Φ P Φᵀ + Q_d for one interval `dt` with the attitude `q` at its
/// start, bias-corrected rate `omega` and specific force `f`: Φ = I + F dt
/// but for the attitude block, the exact Exp(−ω dt); Q_d = density² dt on
/// each driven block (velocity, attitude, biases). An accelerometer axis
/// flagged in `clipped` contributes a velocity-change variance of
/// (CLIPPED_ACCEL_SIGMA dt)² instead, in the body frame, as EKF2 does.
/// Φ's blocks are applied one by one (it has 7 non-identity 3 × 3 blocks
/// of 25), a tenth of the work of the dense product.
pub fn propagate<T: ScalarReal>(
    p: &mut Cov<T>,
    q: &[T; 4],
    omega: &Vector3<T>,
    f: &Vector3<T>,
    dt: T,
    n: &ProcessNoise,
    clipped: &[bool; 3],
) {
    use block::*;
    let r = rotation(q);
    let m_vth = -(r * skew(f)) * dt;
    let m_vba = -r * dt;
    let phi_th = rotation(&quat_exp(&(omega * dt))).transpose();
    // A = Φ P, row blocks (the bias rows are unchanged).
    let rows = |p: &Cov<T>, i: usize| p.fixed_rows::<3>(i).into_owned();
    let (pp, pv, pth, pbg, pba) = (
        rows(p, P),
        rows(p, V),
        rows(p, TH),
        rows(p, BG),
        rows(p, BA),
    );
    p.fixed_rows_mut::<3>(P).copy_from(&(pp + pv * dt));
    p.fixed_rows_mut::<3>(V)
        .copy_from(&(pv + m_vth * pth + m_vba * pba));
    p.fixed_rows_mut::<3>(TH)
        .copy_from(&(phi_th * pth - pbg * dt));
    // P' = A Φᵀ, column blocks.
    let cols = |p: &Cov<T>, i: usize| p.fixed_columns::<3>(i).into_owned();
    let (cp, cv, cth, cbg, cba) = (
        cols(p, P),
        cols(p, V),
        cols(p, TH),
        cols(p, BG),
        cols(p, BA),
    );
    p.fixed_columns_mut::<3>(P).copy_from(&(cp + cv * dt));
    p.fixed_columns_mut::<3>(V)
        .copy_from(&(cv + cth * m_vth.transpose() + cba * m_vba.transpose()));
    p.fixed_columns_mut::<3>(TH)
        .copy_from(&(cth * phi_th.transpose() - cbg * dt));
    for (offset, density) in [
        (V, n.accel),
        (TH, n.gyro),
        (BG, n.gyro_bias),
        (BA, n.accel_bias),
    ] {
        let density = T::lit(density);
        if offset == V && clipped.iter().any(|&c| c) {
            let body = Matrix3::from_diagonal(&Vector3::from_fn(|i, _| {
                if clipped[i] {
                    let s = T::lit(CLIPPED_ACCEL_SIGMA) * dt;
                    s * s
                } else {
                    density * density * dt
                }
            }));
            let q_v = r * body * r.transpose();
            let mut block = p.fixed_view_mut::<3, 3>(V, V);
            block += q_v;
            continue;
        }
        let var = density * density * dt;
        for i in 0..3 {
            p[(offset + i, offset + i)] += var;
        }
    }
}

/// What one scalar update did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Scalar<T = f64> {
    /// Innovation ν (after the components already fused of the same
    /// measurement) and its variance S = H P Hᵀ + R.
    pub innovation: T,
    pub variance: T,
    /// PX4's test ratio ν²/(gate² S); fused if at most 1.
    pub test_ratio: T,
    pub fused: bool,
}

/// One scalar measurement with row `h`, innovation `nu` (measured minus
/// predicted at the nominal state), variance `r` and gate `gate` (σ):
/// the error estimate `dx` (of this measurement's earlier components)
/// enters the innovation as ν − h·dx, and if the gate passes, `dx` and `p`
/// are updated (P ← P − K (P h)ᵀ, then symmetrised). A variance S that is
/// not positive fuses nothing.
pub fn scalar_update<T: ScalarReal>(
    p: &mut Cov<T>,
    dx: &mut Err15<T>,
    h: &Err15<T>,
    nu: T,
    r: T,
    gate: T,
) -> Scalar<T> {
    // P h: a column of P for the unit rows most measurements have.
    let unit = (h.iter().filter(|&&v| v != T::zero()).count() == 1)
        .then(|| h.iter().position(|&v| v == T::one()))
        .flatten();
    let ph = match unit {
        Some(i) => p.column(i).into_owned(),
        None => *p * h,
    };
    let s = h.dot(&ph) + r;
    let innovation = nu - h.dot(dx);
    let test_ratio = innovation * innovation / (gate * gate * s);
    let fused = s > T::zero() && s.finite() && test_ratio <= T::one();
    if fused {
        let inv = T::one() / s;
        *dx += ph * (innovation * inv);
        // P − (P h)(P h)ᵀ/S on the lower triangle, mirrored: the result
        // stays exactly symmetric.
        p.syger(-inv, &ph, &ph, T::one());
        p.fill_upper_triangle_with_lower_triangle();
    }
    Scalar {
        innovation,
        variance: s,
        test_ratio,
        fused,
    }
}

/// The unit row of the error state's component `i`.
pub fn unit<T: ScalarReal>(i: usize) -> Err15<T> {
    let mut h = Err15::zeros();
    h[i] = T::one();
    h
}

/// The covariance after the attitude error `dth` was moved into the
/// nominal attitude: the error is now about the new attitude,
/// δθ⁺ = G δθ with G = I − [½ dth]× (Solà 2017, eq. 287), so the
/// attitude rows and columns become G P Gᵀ.
pub fn reset<T: ScalarReal>(p: &mut Cov<T>, dth: &Vector3<T>) {
    let g = Matrix3::identity() - skew(&(dth * T::lit(0.5)));
    let rows = g * p.fixed_rows::<3>(block::TH);
    p.fixed_rows_mut::<3>(block::TH).copy_from(&rows);
    let cols = p.fixed_columns::<3>(block::TH) * g.transpose();
    p.fixed_columns_mut::<3>(block::TH).copy_from(&cols);
}
