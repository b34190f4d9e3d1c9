//! Discrete-time Extended Kalman Filter of paper-model.md §3, written as a
//! correct EKF (see docs/deviations.md for what differs from the paper's
//! printed equations):
//! - prediction with the nonlinear model F(X, U) (one RK4 step over Ts),
//! - covariance propagation with the transition `Phi = I + A Ts`,
//! - Joseph-form update, which keeps P symmetric positive definite.
//!
//! This file holds the filter's state and the dispatch; `structured.rs` is
//! the fast covariance propagation and sequential update used by default,
//! `dense.rs` the textbook dense forms (a reference the structured ones are
//! tested against, selectable with `ekf.implementation = "dense"`), and
//! `published.rs` the as-published filter of the paper preset.

mod dense;
mod published;
mod structured;

use crate::math::wrap_angle;
use crate::model::{rk4_step, Disturbance};
use crate::params::VehicleParams;
use crate::real::Real;
use crate::{idx, Input, Mat12, State};
use nalgebra::SVector;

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
    /// Innovation gate: reject an update whose NIS exceeds the chi-square
    /// quantile of this probability (e.g. 0.9999); 0 turns the gate off.
    pub gate_probability: f64,
    /// After this many consecutive rejections the next update is accepted
    /// whatever its NIS: a filter whose estimate has left the truth (e.g. an
    /// outlier fused while P was still large, or a plant with a lag the
    /// model lacks) would otherwise reject every later measurement and never
    /// recover. 3 (30 ms at 100 Hz): with 10, PID-EKF flips under a 50 ms
    /// motor lag (docs/robustness.md); four 5 % outliers in a row happen
    /// once in 160 000 steps.
    pub gate_max_rejections: u32,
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
            gate_probability: 0.9999,
            gate_max_rejections: 3,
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
pub struct UpdateInfo<T: Real = f64> {
    /// Normalized innovation squared, νᵀ S⁻¹ ν (chi-square with `dim` dof).
    pub nis: T,
}

/// Which of the measured components arrived this step: bit `i` for state
/// component `i` (only the first `dim()` bits are read).
pub type ChannelMask = u16;

/// Every component measured.
pub const ALL_CHANNELS: ChannelMask = 0x0fff;

/// Outcome of [`Ekf::update_gated`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GatedUpdate<T: Real = f64> {
    /// NIS of the innovation of the channels that arrived (0 if none).
    pub nis: T,
    /// Number of channels fused (the NIS's degrees of freedom).
    pub dof: usize,
    /// False if the innovation gate rejected the update (state unchanged);
    /// per lane for a SIMD lane type.
    pub accepted: T::SimdBool,
}

/// The filter: estimate, covariance and the model it predicts with.
#[derive(Clone, Debug)]
pub struct Ekf<T: Real = f64> {
    pub x: State<T>,
    pub p: Mat12<T>,
    q: Mat12<T>,
    r: [T; 12],
    measurement: MeasurementModel,
    variant: EkfVariant,
    implementation: EkfImplementation,
    gain_factor: T,
    params: VehicleParams<T>,
    /// Innovation-gate thresholds by degrees of freedom (index 1..=12), if
    /// the gate is on.
    gate: Option<[T; 13]>,
    max_rejections: u32,
    /// Consecutive rejections, per lane (a small integer, exact in `T`).
    rejections: T,
}

#[cfg(feature = "simd")]
impl<L: crate::real::Lanes> Ekf<L> {
    /// Lane `l` as a scalar filter (the configuration is the same in every
    /// lane): for the steps a lane must take alone.
    pub fn lane(&self, l: usize) -> Ekf {
        use crate::real::lane_of;
        let lane = |v: &L| v.lane(l);
        let p = &self.params;
        Ekf {
            x: lane_of(&self.x, l),
            p: lane_of(&self.p, l),
            q: lane_of(&self.q, l),
            r: self.r.each_ref().map(lane),
            measurement: self.measurement,
            variant: self.variant,
            implementation: self.implementation,
            gain_factor: self.gain_factor.lane(l),
            params: VehicleParams {
                mass: p.mass.lane(l),
                gravity: p.gravity.lane(l),
                inertia: p.inertia.each_ref().map(lane),
                drag: p.drag.each_ref().map(lane),
                fz_min: p.fz_min.lane(l),
                fz_max: p.fz_max.lane(l),
                airframe: p.airframe,
            },
            gate: self.gate.as_ref().map(|g| g.each_ref().map(lane)),
            max_rejections: self.max_rejections,
            rejections: self.rejections.lane(l),
        }
    }

    /// Writes back what [`Ekf::lane`]'s filter changed: estimate,
    /// covariance and rejection count.
    pub fn set_lane(&mut self, l: usize, f: &Ekf) {
        for (d, s) in self.x.iter_mut().zip(f.x.iter()) {
            d.set_lane(l, *s);
        }
        for (d, s) in self.p.iter_mut().zip(f.p.iter()) {
            d.set_lane(l, *s);
        }
        self.rejections.set_lane(l, f.rejections);
    }
}

impl<T: Real> Ekf<T> {
    /// A filter starting at `x0` with covariance `diag(cfg.p0)`.
    pub fn new(params: VehicleParams<T>, cfg: &EkfConfig, x0: State<T>) -> Self {
        let mut q = Mat12::<T>::from_diagonal(&SVector::from(cfg.q.map(T::lit)));
        for i in 0..6 {
            q[(i, i + 6)] = T::lit(cfg.q_cross[i]);
            q[(i + 6, i)] = T::lit(cfg.q_cross[i]);
        }
        Self {
            x: x0,
            p: Mat12::<T>::from_diagonal(&SVector::from(cfg.p0.map(T::lit))),
            q,
            r: cfg.r.map(T::lit),
            measurement: cfg.measurement,
            variant: cfg.variant,
            implementation: cfg.implementation,
            gain_factor: T::lit(cfg.published_gain_factor),
            params,
            gate: None,
            max_rejections: cfg.gate_max_rejections,
            rejections: T::zero(),
        }
    }

    /// Turns on the innovation gate: an update whose NIS over `dof` fused
    /// channels exceeds `thresholds[dof]` (the chi-square quantile with
    /// `dof` degrees of freedom, computed by the caller) is rejected.
    pub fn set_gate(&mut self, thresholds: Option<[T; 13]>) {
        self.gate = thresholds;
    }

    /// [`Ekf::update`] of the channels in `mask` only, through the innovation
    /// gate if one is set. A rejected update leaves the filter unchanged;
    /// after `gate_max_rejections` rejections in a row one is accepted.
    /// An empty mask is no update (prediction only). A partial mask needs
    /// the corrected structured filter (sequential fusion skips channels);
    /// other filters fuse all channels.
    #[inline(always)]
    pub fn update_gated(
        &mut self,
        y: &State<T>,
        mask: ChannelMask,
    ) -> Result<GatedUpdate<T>, EkfError> {
        let dim = self.measurement.dim();
        let full = ALL_CHANNELS >> (12 - dim);
        let mask = mask & full;
        if mask == 0 {
            return Ok(GatedUpdate {
                nis: T::zero(),
                dof: 0,
                accepted: T::zero().simd_le(T::zero()),
            });
        }
        let finite = if mask == full {
            crate::math::all_finite(&y.as_slice()[..dim])
        } else {
            (0..dim).all(|i| mask & (1 << i) == 0 || T::all_lanes(y[i].finite()))
        };
        if !finite {
            return Err(EkfError::NonFiniteMeasurement);
        }
        let sequential = self.variant == EkfVariant::Corrected
            && self.implementation == EkfImplementation::Structured;
        let dof = if sequential {
            mask.count_ones() as usize
        } else {
            dim
        };
        let inf = T::lit(f64::INFINITY);
        let threshold = match self.gate {
            Some(th) => {
                let open = self.rejections.simd_lt(T::lit(self.max_rejections as f64));
                crate::real::select(open, || th[dof], || inf)
            }
            None => inf,
        };
        // Every decision per lane: a SIMD lane type gates each run alone.
        let (nis, accepted) = if sequential {
            // The sequential update decides before it writes the result back:
            // no copy of the filter state.
            let info = match self.measurement {
                MeasurementModel::Full => self.update_sequential::<12>(y, mask, threshold)?,
                MeasurementModel::Pose => self.update_sequential::<6>(y, mask, threshold)?,
            };
            (info.nis, info.nis.simd_le(threshold))
        } else {
            let gated = T::any_lane(threshold.simd_lt(inf));
            let saved = gated.then_some((self.x, self.p));
            let nis = self.update(y)?.nis;
            let rejected = nis.simd_gt(threshold);
            if let Some((x, p)) = saved {
                if T::any_lane(rejected) {
                    self.x = crate::real::select_matrix(rejected, &x, &self.x);
                    self.p = crate::real::select_matrix(rejected, &p, &self.p);
                }
            }
            (nis, !rejected)
        };
        self.rejections = crate::real::select(accepted, T::zero, || self.rejections + T::one());
        Ok(GatedUpdate { nis, dof, accepted })
    }

    pub fn measurement_model(&self) -> MeasurementModel {
        self.measurement
    }

    /// A priori step (paper eq. "ekf1"-"ekf2", corrected): `X⁻ = X + ∫F(X,U)`
    /// by one RK4 step, `P⁻ = Phi P Phiᵀ + Q` with `Phi = I + A(X, U) Ts`.
    // Inlined so that hsmc-sim's AVX2 copy of the loop compiles it for AVX2.
    #[inline(always)]
    pub fn predict(&mut self, u: &Input<T>, ts: T) {
        if self.variant == EkfVariant::Published {
            return self.predict_published(u, ts);
        }
        match self.implementation {
            EkfImplementation::Dense => self.propagate_dense(u, ts),
            EkfImplementation::Structured => self.propagate_structured(u, ts),
        }
        self.x = rk4_step(&self.x, u, &self.params, &Disturbance::default(), ts);
    }

    /// A posteriori step with measurement `y` (only its first `dim()`
    /// components are read).
    // Inlined so that hsmc-sim's AVX2 copy of the loop compiles it for AVX2.
    #[inline(always)]
    pub fn update(&mut self, y: &State<T>) -> Result<UpdateInfo<T>, EkfError> {
        if !crate::math::all_finite(&y.as_slice()[..self.measurement.dim()]) {
            return Err(EkfError::NonFiniteMeasurement);
        }
        if self.variant == EkfVariant::Published {
            return self.update_published(y);
        }
        match (self.implementation, self.measurement) {
            (EkfImplementation::Structured, MeasurementModel::Full) => {
                self.update_sequential::<12>(y, ALL_CHANNELS, T::lit(f64::INFINITY))
            }
            (EkfImplementation::Structured, MeasurementModel::Pose) => {
                self.update_sequential::<6>(y, ALL_CHANNELS, T::lit(f64::INFINITY))
            }
            (EkfImplementation::Dense, MeasurementModel::Full) => self.update_prefix::<12>(y),
            (EkfImplementation::Dense, MeasurementModel::Pose) => self.update_prefix::<6>(y),
        }
    }

    /// Normalized estimation error squared `eᵀ P⁻¹ e` with `e = x_true - x̂`
    /// (chi-square with 12 dof for a consistent filter); `None` if P is not
    /// positive definite.
    pub fn nees(&self, x_true: &State<T>) -> Option<T> {
        let mut e = x_true - self.x;
        for i in idx::PHI..=idx::PSI {
            e[i] = wrap_angle(e[i]);
        }
        Some(e.dot(&T::cholesky_solve(&self.p, &e)?))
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

    fn gate() -> [f64; 13] {
        // Chi-square 0.9999 quantiles for 1..=12 dof (from statrs, as
        // hsmc-sim computes them), rounded up.
        [
            f64::INFINITY,
            15.14,
            18.43,
            21.11,
            23.52,
            25.75,
            27.86,
            29.88,
            31.83,
            33.73,
            35.57,
            37.37,
            39.14,
        ]
    }

    #[test]
    fn gate_rejects_an_outlier_and_leaves_the_filter_unchanged() {
        let p = VehicleParams::default();
        for implementation in [EkfImplementation::Structured, EkfImplementation::Dense] {
            let cfg = EkfConfig {
                p0: [1e-6; 12],
                implementation,
                gate_max_rejections: 3,
                ..EkfConfig::default()
            };
            let mut f = Ekf::new(p, &cfg, State::zeros());
            f.set_gate(Some(gate()));
            let before = (f.x, f.p);
            // 100 σ on one channel: NIS = 1e4 / 2.
            let mut y = State::zeros();
            y[2] = 0.1;
            for _ in 0..3 {
                let g = f.update_gated(&y, ALL_CHANNELS).unwrap();
                assert!(
                    !g.accepted && g.nis > 4000.0 && g.dof == 12,
                    "{implementation:?}"
                );
                assert_eq!((f.x, f.p), before);
            }
            // The fourth in a row is accepted (re-acquisition).
            assert!(f.update_gated(&y, ALL_CHANNELS).unwrap().accepted);
            assert!(f.x[2] > 0.04);
            // At the threshold: S = 2e-6 per channel, one channel off by ν
            // gives NIS = ν² / 2e-6 against 39.14 (12 dof).
            for (nu, accepted) in [(8.7e-3, true), (9.0e-3, false)] {
                let mut g2 = Ekf::new(p, &cfg, State::zeros());
                g2.set_gate(Some(gate()));
                let mut y = State::zeros();
                y[0] = nu;
                let g = g2.update_gated(&y, ALL_CHANNELS).unwrap();
                assert!((g.nis - nu * nu / 2e-6).abs() < 1e-6, "{}", g.nis);
                assert_eq!(g.accepted, accepted, "ν = {nu}, NIS {}", g.nis);
                // The state moved exactly when the update was accepted.
                assert_eq!(g2.x[0] != 0.0, accepted, "ν = {nu}: x = {}", g2.x[0]);
            }
        }
    }

    #[test]
    fn masked_update_fuses_only_the_channels_that_arrived() {
        let p = VehicleParams::default();
        let mut f = Ekf::new(p, &EkfConfig::default(), State::zeros());
        let y = State::from_element(0.5);
        // No channel: nothing happens.
        let g = f.update_gated(&y, 0).unwrap();
        assert_eq!((g.dof, g.accepted), (0, true));
        assert_eq!(f.x, State::zeros());
        // x and psi only (P0 diagonal: no cross-talk to the others).
        let g = f.update_gated(&y, 1 << idx::X | 1 << idx::PSI).unwrap();
        assert_eq!(g.dof, 2);
        for i in 0..12 {
            let moved = f.x[i] != 0.0;
            assert_eq!(moved, i == idx::X || i == idx::PSI, "state {i}");
        }
        // The full mask equals the plain update.
        let mut a = Ekf::new(p, &EkfConfig::default(), State::zeros());
        let mut b = a.clone();
        a.update(&y).unwrap();
        b.update_gated(&y, ALL_CHANNELS).unwrap();
        assert_eq!((a.x, a.p), (b.x, b.p));
        // A non-finite value on a channel that did not arrive is ignored.
        let mut y2 = y;
        y2[idx::Z] = f64::NAN;
        assert!(f.update_gated(&y2, 1 << idx::X).is_ok());
        assert_eq!(
            f.update_gated(&y2, 1 << idx::Z),
            Err(EkfError::NonFiniteMeasurement)
        );
    }
}
