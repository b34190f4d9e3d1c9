//! Discrete-time Extended Kalman Filter of paper-model.md §3, written as a
//! correct EKF (see docs/deviations.md for what differs from the paper's
//! printed equations):
//! - prediction with the nonlinear model F(X, U) (one RK4 step over Ts),
//! - covariance propagation with the transition `Phi = I + A Ts`,
//! - Joseph-form update, which keeps P symmetric positive definite.

use crate::jacobian::{
    appendix_state_jacobian, input_jacobian, state_jacobian, state_jacobian_blocks, JacobianBlocks,
};
use crate::math::wrap_angle;
use crate::model::{rk4_step, Disturbance};
use crate::params::VehicleParams;
use crate::{idx, Input, Mat12, State};
use nalgebra::{Cholesky, SMatrix, SVector};

/// Which components of the state the sensor measures.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum MeasurementModel {
    /// The paper's full-state measurement, C = I (12 outputs).
    #[default]
    Full,
    /// Position and attitude only (x, y, z, phi, theta, psi): the rates are
    /// estimated, as on a real vehicle with a motion-capture or VIO pose.
    Pose,
}

impl MeasurementModel {
    /// Number of measured components; they are always the first ones of [`State`].
    pub const fn dim(self) -> usize {
        match self {
            MeasurementModel::Full => 12,
            MeasurementModel::Pose => 6,
        }
    }
}

/// Which filter equations run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum EkfVariant {
    /// A correct discrete-time EKF (this module's header).
    #[default]
    Corrected,
    /// The paper's printed equations as the published model runs them
    /// (paper-model.md §3), for reproducing the figures only: linear
    /// prediction `X + (A X + B U) Ts` (no gravity), `P⁻ = A P Aᵀ + Q` with
    /// the continuous-time appendix Jacobian, `K = P⁻ (P⁻ + R)⁻¹`,
    /// `P = (I - f K) P⁻` with `f = published_gain_factor` (12 in the
    /// published model; 1 removes that slip). Full-state measurement only.
    Published,
}

/// How the corrected filter's matrix algebra is carried out; both give the
/// same filter (tested to 1e-9 relative).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum EkfImplementation {
    /// Exploits the structure: the Jacobian's ~23 non-zeros instead of
    /// dense 12×12 products, H = [I 0] as row/column selection, symmetric
    /// results computed on one triangle.
    #[default]
    Structured,
    /// Straightforward dense 12×12 algebra (the reference the structured
    /// path is tested against, and the benchmark's baseline).
    Dense,
}

/// Filter tuning: diagonal Q (per step), R and P0, in [`State`] order
/// (R uses its first `dim()` entries).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields, default))]
pub struct EkfConfig {
    pub variant: EkfVariant,
    pub implementation: EkfImplementation,
    /// The factor on K in the as-published covariance update.
    pub published_gain_factor: f64,
    pub measurement: MeasurementModel,
    /// Process-noise covariance diagonal per control period.
    pub q: [f64; 12],
    /// Process-noise covariance between state `i` and its rate `i + 6`
    /// (position–velocity, angle–rate), `i = 0..6`; zero in the paper.
    pub q_cross: [f64; 6],
    /// Measurement-noise covariance diagonal.
    pub r: [f64; 12],
    /// Initial covariance diagonal.
    pub p0: [f64; 12],
}

impl Default for EkfConfig {
    /// The paper's table: Q = 1e-5 I, R = 1e-6 I, P0 = I.
    fn default() -> Self {
        Self {
            variant: EkfVariant::Corrected,
            implementation: EkfImplementation::Structured,
            published_gain_factor: 12.0,
            measurement: MeasurementModel::Full,
            q: [1e-5; 12],
            q_cross: [0.0; 6],
            r: [1e-6; 12],
            p0: [1.0; 12],
        }
    }
}

/// Why an update was rejected; the filter state is left unchanged.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EkfError {
    /// The innovation covariance was not positive definite.
    InnovationNotPositiveDefinite,
    /// The measurement contained NaN or infinity.
    NonFiniteMeasurement,
}

impl core::fmt::Display for EkfError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(match self {
            EkfError::InnovationNotPositiveDefinite => {
                "the innovation covariance is not positive definite"
            }
            EkfError::NonFiniteMeasurement => "the measurement is not finite",
        })
    }
}

/// Result of a measurement update.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UpdateInfo {
    /// Normalized innovation squared, νᵀ S⁻¹ ν (chi-square with `dim` dof).
    pub nis: f64,
}

/// The filter: estimate, covariance and the model it predicts with.
#[derive(Clone, Debug)]
pub struct Ekf {
    pub x: State,
    pub p: Mat12,
    q: Mat12,
    r: [f64; 12],
    measurement: MeasurementModel,
    variant: EkfVariant,
    implementation: EkfImplementation,
    gain_factor: f64,
    params: VehicleParams,
}

impl Ekf {
    /// A filter starting at `x0` with covariance `diag(cfg.p0)`.
    pub fn new(params: VehicleParams, cfg: &EkfConfig, x0: State) -> Self {
        let mut q = Mat12::from_diagonal(&SVector::from(cfg.q));
        for i in 0..6 {
            q[(i, i + 6)] = cfg.q_cross[i];
            q[(i + 6, i)] = cfg.q_cross[i];
        }
        Self {
            x: x0,
            p: Mat12::from_diagonal(&SVector::from(cfg.p0)),
            q,
            r: cfg.r,
            measurement: cfg.measurement,
            variant: cfg.variant,
            implementation: cfg.implementation,
            gain_factor: cfg.published_gain_factor,
            params,
        }
    }

    pub fn measurement_model(&self) -> MeasurementModel {
        self.measurement
    }

    /// A priori step (paper eq. "ekf1"-"ekf2", corrected): `X⁻ = X + ∫F(X,U)`
    /// by one RK4 step, `P⁻ = Phi P Phiᵀ + Q` with `Phi = I + A(X, U) Ts`.
    // Inlined so that hsmc-sim's AVX2 copy of the loop compiles it for AVX2.
    #[inline(always)]
    pub fn predict(&mut self, u: &Input, ts: f64) {
        if self.variant == EkfVariant::Published {
            return self.predict_published(u, ts);
        }
        match self.implementation {
            EkfImplementation::Dense => {
                let a = state_jacobian(&self.x, u, &self.params);
                let phi = Mat12::identity() + a * ts;
                self.p = phi * self.p * phi.transpose() + self.q;
                symmetrize(&mut self.p);
            }
            EkfImplementation::Structured => {
                let a = state_jacobian_blocks(&self.x, u, &self.params);
                propagate_structured(&mut self.p, &a, ts, &self.q);
            }
        }
        self.x = rk4_step(&self.x, u, &self.params, &Disturbance::default(), ts);
    }

    /// A posteriori step with measurement `y` (only its first `dim()`
    /// components are read).
    // Inlined so that hsmc-sim's AVX2 copy of the loop compiles it for AVX2.
    #[inline(always)]
    pub fn update(&mut self, y: &State) -> Result<UpdateInfo, EkfError> {
        if y.iter()
            .take(self.measurement.dim())
            .any(|v| !v.is_finite())
        {
            return Err(EkfError::NonFiniteMeasurement);
        }
        if self.variant == EkfVariant::Published {
            return self.update_published(y);
        }
        match (self.implementation, self.measurement) {
            (EkfImplementation::Structured, MeasurementModel::Full) => {
                self.update_sequential::<12>(y)
            }
            (EkfImplementation::Structured, MeasurementModel::Pose) => {
                self.update_sequential::<6>(y)
            }
            (EkfImplementation::Dense, MeasurementModel::Full) => self.update_prefix::<12>(y),
            (EkfImplementation::Dense, MeasurementModel::Pose) => self.update_prefix::<6>(y),
        }
    }

    /// Dense update for a sensor that measures the first `M` states directly
    /// (`H = [I_M 0]`), Joseph form `P = (I-KH) P (I-KH)ᵀ + K R Kᵀ`.
    fn update_prefix<const M: usize>(&mut self, y: &State) -> Result<UpdateInfo, EkfError> {
        let mut nu = SVector::<f64, M>::zeros();
        for i in 0..M {
            nu[i] = y[i] - self.x[i];
            if (idx::PHI..=idx::PSI).contains(&i) {
                nu[i] = wrap_angle(nu[i]);
            }
        }
        let mut s: SMatrix<f64, M, M> = self.p.fixed_view::<M, M>(0, 0).into_owned();
        for i in 0..M {
            s[(i, i)] += self.r[i];
        }
        let pht: SMatrix<f64, 12, M> = self.p.fixed_view::<12, M>(0, 0).into_owned();
        let chol = Cholesky::new(s).ok_or(EkfError::InnovationNotPositiveDefinite)?;
        // K = P Hᵀ S⁻¹, solved as S Kᵀ = H P.
        let k: SMatrix<f64, 12, M> = chol.solve(&pht.transpose()).transpose();
        let nis = nu.dot(&chol.solve(&nu));
        let mut ikh = Mat12::identity();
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

    /// The structured update: with R diagonal, the M components are fused one
    /// at a time (sequential scalar updates give exactly the batch posterior
    /// and the batch NIS: S = L D Lᵀ orthogonalizes the innovations). For a
    /// scalar update with `a = P e_i`, `s = a_i + r_i` and the optimal gain
    /// `k = a / s`, the Joseph form `P - k aᵀ - a kᵀ + s k kᵀ` equals
    /// `P - a aᵀ / s` (the terms `s k kᵀ` and `k aᵀ` cancel up to rounding),
    /// which is positive definite whenever P is: `P^½ (I - v vᵀ / s) P^½`
    /// with `|v|² = a_i < s` has eigenvalues scaled by 1 or `r_i / s > 0`.
    /// So one rank-1 update per component, no matrix inverse; the result is
    /// symmetrized at the end.
    #[inline(always)]
    fn update_sequential<const M: usize>(&mut self, y: &State) -> Result<UpdateInfo, EkfError> {
        let mut nis = 0.0;
        let mut x = [0.0f64; 12];
        x.copy_from_slice(self.x.as_slice());
        // P as fixed-size columns (symmetric, so also rows): bounds-free,
        // fully unrollable inner loops.
        let mut p = [[0.0f64; 12]; 12];
        for (c, col) in p.iter_mut().enumerate() {
            col.copy_from_slice(&self.p.as_slice()[12 * c..12 * c + 12]);
        }
        for i in 0..M {
            let mut nu = y[i] - x[i];
            if (idx::PHI..=idx::PSI).contains(&i) {
                nu = wrap_angle(nu);
            }
            let a = p[i];
            let s = a[i] + self.r[i];
            if s.is_nan() || s <= 0.0 || s.is_infinite() {
                return Err(EkfError::InnovationNotPositiveDefinite);
            }
            let inv = 1.0 / s;
            let k = a.map(|v| v * inv);
            // P ← P - a kᵀ (= P - a aᵀ / s), column by column.
            for c in 0..12 {
                let kc = k[c];
                let col = &mut p[c];
                for r in 0..12 {
                    col[r] -= kc * a[r];
                }
            }
            for j in 0..12 {
                x[j] += k[j] * nu;
            }
            nis += nu * nu * inv;
        }
        let dst = self.p.as_mut_slice();
        for c in 0..12 {
            for r in c..12 {
                let v = 0.5 * (p[c][r] + p[r][c]);
                dst[12 * c + r] = v;
                dst[12 * r + c] = v;
            }
        }
        self.x = State::from(x);
        Ok(UpdateInfo { nis })
    }

    /// The published model's prediction (see [`EkfVariant::Published`]).
    fn predict_published(&mut self, u: &Input, ts: f64) {
        let a = appendix_state_jacobian(&self.x, &self.params);
        let b = input_jacobian(&self.x, &self.params);
        self.x += (a * self.x + b * u) * ts;
        self.p = a * self.p * a.transpose() + self.q;
    }

    /// The published model's update with C = I (see [`EkfVariant::Published`]).
    fn update_published(&mut self, y: &State) -> Result<UpdateInfo, EkfError> {
        let mut s = self.p;
        for i in 0..12 {
            s[(i, i)] += self.r[i];
        }
        let s_inv = s
            .try_inverse()
            .ok_or(EkfError::InnovationNotPositiveDefinite)?;
        let k = self.p * s_inv;
        let nu = y - self.x;
        let nis = nu.dot(&(s_inv * nu));
        self.p = (Mat12::identity() - k * self.gain_factor) * self.p;
        self.x += k * nu;
        Ok(UpdateInfo { nis })
    }

    /// Normalized estimation error squared `eᵀ P⁻¹ e` with `e = x_true - x̂`
    /// (chi-square with 12 dof for a consistent filter); `None` if P is not
    /// positive definite.
    pub fn nees(&self, x_true: &State) -> Option<f64> {
        let mut e = x_true - self.x;
        for i in idx::PHI..=idx::PSI {
            e[i] = wrap_angle(e[i]);
        }
        let chol = Cholesky::new(self.p)?;
        Some(e.dot(&chol.solve(&e)))
    }
}

/// `P ← Φ P Φᵀ + Q` with `Φ = I + Ts A`, using A's fixed block pattern
/// ([`JacobianBlocks`]): `M = Φ P` row block by row block, then `M Φᵀ`
/// column block by column block, 2 × 12 × (6 + 8 + 3 + 6) = 552
/// multiply-adds instead of 2 × 12³ = 3456, with every index fixed.
#[inline(always)]
fn propagate_structured(p: &mut Mat12, a: &JacobianBlocks, ts: f64, q: &Mat12) {
    // P is symmetric: src[12 j + k] is both P[j][k] and P[k][j].
    let src = p.as_slice();
    let row = |j: usize| -> [f64; 12] {
        let mut r = [0.0; 12];
        r.copy_from_slice(&src[12 * j..12 * j + 12]);
        r
    };
    let mut m = [[0.0f64; 12]; 12];
    for k in 0..3 {
        let (pos, ang, vel, rate) = (row(k), row(3 + k), row(6 + k), row(9 + k));
        for c in 0..12 {
            m[k][c] = pos[c] + ts * vel[c];
            m[3 + k][c] = ang[c] + ts * rate[c];
        }
    }
    for k in 0..3 {
        let vel = row(6 + k);
        let (a0, a1, a2) = (row(3), row(4), row(5));
        let (r0, r1, r2) = (row(9), row(10), row(11));
        let t = a.t[k];
        let g = a.g[k];
        for c in 0..12 {
            m[6 + k][c] =
                vel[c] + ts * (t[0] * a0[c] + t[1] * a1[c] + t[2] * a2[c] + a.d[k] * vel[c]);
        }
        let rate = row(9 + k);
        for c in 0..12 {
            m[9 + k][c] = rate[c] + ts * (g[0] * r0[c] + g[1] * r1[c] + g[2] * r2[c]);
        }
    }
    // N = M Φᵀ, row by row of M.
    let dst = p.as_mut_slice();
    let qs = q.as_slice();
    let mut n = [[0.0f64; 12]; 12];
    for r in 0..12 {
        let mr = m[r];
        let nr = &mut n[r];
        for k in 0..3 {
            nr[k] = mr[k] + ts * mr[6 + k];
            nr[3 + k] = mr[3 + k] + ts * mr[9 + k];
            let (t, g) = (a.t[k], a.g[k]);
            nr[6 + k] =
                mr[6 + k] + ts * (t[0] * mr[3] + t[1] * mr[4] + t[2] * mr[5] + a.d[k] * mr[6 + k]);
            nr[9 + k] = mr[9 + k] + ts * (g[0] * mr[9] + g[1] * mr[10] + g[2] * mr[11]);
        }
    }
    for c in 0..12 {
        for r in c..12 {
            // Symmetrize while writing: average the two computed halves.
            let v = 0.5 * (n[c][r] + n[r][c]) + qs[12 * c + r];
            dst[12 * c + r] = v;
            dst[12 * r + c] = v;
        }
    }
}

fn symmetrize(p: &mut Mat12) {
    for i in 0..12 {
        for j in (i + 1)..12 {
            let v = 0.5 * (p[(i, j)] + p[(j, i)]);
            p[(i, j)] = v;
            p[(j, i)] = v;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn full_state_update_with_equal_covariances_halves_the_innovation() {
        let p = VehicleParams::default();
        let cfg = EkfConfig {
            p0: [1e-6; 12],
            ..EkfConfig::default()
        };
        let mut f = Ekf::new(p, &cfg, State::zeros());
        let y = State::from_element(2e-3);
        let info = f.update(&y).unwrap();
        for i in 0..12 {
            assert!((f.x[i] - 1e-3).abs() < 1e-12);
            assert!((f.p[(i, i)] - 0.5e-6).abs() < 1e-15);
        }
        // nu = 2e-3 per component, S = 2e-6: NIS = 12 * 4e-6 / 2e-6.
        assert!((info.nis - 24.0).abs() < 1e-9);
    }

    #[test]
    fn pose_update_moves_velocity_through_cross_covariance() {
        let p = VehicleParams::default();
        let cfg = EkfConfig {
            measurement: MeasurementModel::Pose,
            ..EkfConfig::default()
        };
        let mut f = Ekf::new(p, &cfg, State::zeros());
        let hover = Input::new(p.hover_thrust(), 0.0, 0.0, 0.0);
        for _ in 0..5 {
            f.predict(&hover, 0.01);
        }
        let mut y = State::zeros();
        y[idx::X] = 0.01;
        f.update(&y).unwrap();
        assert!(
            f.x[idx::XD] > 0.0,
            "velocity must follow a position innovation"
        );
        assert!(f.p.cholesky().is_some());
    }

    /// The structured algebra gives the same filter as the dense one.
    #[test]
    fn structured_equals_dense_over_a_run() {
        let p = VehicleParams::default();
        for meas in [MeasurementModel::Full, MeasurementModel::Pose] {
            let mut cfg = EkfConfig {
                measurement: meas,
                q_cross: [1e-7; 6],
                ..EkfConfig::default()
            };
            let mut dense = Ekf::new(
                p,
                &EkfConfig {
                    implementation: EkfImplementation::Dense,
                    ..cfg
                },
                State::zeros(),
            );
            cfg.implementation = EkfImplementation::Structured;
            let mut fast = Ekf::new(p, &cfg, State::zeros());
            for k in 0..400 {
                let t = k as f64 * 0.01;
                let u = Input::new(
                    20.0 + libm::sin(t),
                    1e-3 * libm::cos(3.0 * t),
                    -1e-3 * libm::sin(2.0 * t),
                    2e-4,
                );
                let y = State::from_fn(|i, _| 0.1 * libm::sin(t + i as f64));
                dense.update(&y).unwrap();
                fast.update(&y).unwrap();
                dense.predict(&u, 0.01);
                fast.predict(&u, 0.01);
                // Sequential and batch fusion are algebraically identical but
                // round differently; the first update shrinks P by 1e6 (P0 = I,
                // R = 1e-6), which lifts relative rounding to ~1e-11.
                let dp = (dense.p - fast.p).abs().max() / dense.p.abs().max();
                let dx = (dense.x - fast.x).abs().max() / dense.x.abs().max().max(1e-12);
                assert!(
                    dp < 1e-9 && dx < 1e-9,
                    "{meas:?} step {k}: dP {dp:e}, dx {dx:e}"
                );
            }
        }
    }

    #[test]
    fn rejects_non_finite_measurements_without_changing_state() {
        let p = VehicleParams::default();
        let mut f = Ekf::new(p, &EkfConfig::default(), State::zeros());
        let mut y = State::zeros();
        y[3] = f64::NAN;
        assert_eq!(f.update(&y), Err(EkfError::NonFiniteMeasurement));
        assert_eq!(f.x, State::zeros());
    }
}
