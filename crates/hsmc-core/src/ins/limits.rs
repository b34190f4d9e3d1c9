//! What no sensor gives, refused before the estimator takes it: the IMU's
//! limits (full scale, sample period) and the plausibility of an aiding
//! measurement ([`Ins::push_imu`], [`Ins::push_aiding`]).

use super::{Aid, ImuSample, Ins, Refusal};
use crate::real::ScalarReal;
use nalgebra::Vector3;

/// The limits of the IMU that feeds the estimator, against which each
/// sample is checked ([`Ins::push_imu`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImuLimits {
    /// Full scale per axis (rad/s, m/s²): a component beyond it (by more
    /// than a part in 10⁶) is refused; 0 checks nothing.
    pub gyro_range: f64,
    pub accel_range: f64,
    /// The sample period (s): a sample less than half a period after the
    /// previous one, or more than [`MAX_GAP_PERIODS`] periods after it,
    /// is refused; 0 checks nothing. After a refused late sample, the next
    /// one that follows it by a period is taken and the estimate goes on
    /// from there (a real gap costs one sample; a single sample stamped far
    /// in the future costs only itself).
    pub period: f64,
}

impl ImuLimits {
    /// No limits (a log replayed from an unknown IMU).
    pub const NONE: ImuLimits = ImuLimits {
        gyro_range: 0.0,
        accel_range: 0.0,
        period: 0.0,
    };
}

/// Periods after the previous IMU sample beyond which a sample is late.
pub const MAX_GAP_PERIODS: f64 = 4.0;

/// The weakest magnetometer reading taken for a heading (the unit's: the
/// Earth's field is 0.25-0.65 G, 25-65 µT).
pub const MIN_FIELD: f64 = 1e-6;

/// The smallest share of a magnetometer reading that must lie in the
/// horizontal plane (sin 3°): a field closer to vertical gives no heading.
pub const MIN_HORIZONTAL: f64 = 0.052;

/// How far an attitude quaternion's norm may be from 1 (a normalised
/// quaternion sent in single precision is within 1e-7).
pub const QUATERNION_NORM_TOLERANCE: f64 = 0.01;

impl<const B: usize, const M: usize, T: ScalarReal> Ins<B, M, T> {
    /// Whether `s` is a sample the IMU can give after the previous one;
    /// a late sample's successor moves the sample clock on (a resync).
    pub(super) fn check_imu(&mut self, s: &ImuSample<T>) -> Result<(), Refusal> {
        if !s.is_finite() {
            return Err(Refusal::NotFinite);
        }
        let lim = self.cfg.imu;
        let beyond = |v: &[T; 3], range: f64| {
            range > 0.0
                && v.iter()
                    .any(|c| libm::fabs(c.to_f64()) > range * (1.0 + 1e-6))
        };
        if beyond(&s.gyro, lim.gyro_range) || beyond(&s.accel, lim.accel_range) {
            self.stats.imu_out_of_range += 1;
            return Err(Refusal::OutOfRange);
        }
        if s.t <= self.t_imu {
            return Err(Refusal::OutOfOrder);
        }
        if lim.period <= 0.0 {
            return Ok(());
        }
        let in_step = |dt: f64| dt >= 0.5 * lim.period && dt <= MAX_GAP_PERIODS * lim.period;
        let dt = s.t - self.t_imu;
        if in_step(dt) {
            self.gap_from = None;
            return Ok(());
        }
        if dt > 0.0 && dt < 0.5 * lim.period {
            self.stats.imu_timing += 1;
            return Err(Refusal::BadTiming);
        }
        match self.gap_from {
            Some(tl) if s.t > tl && in_step(s.t - tl) => {
                // A real gap: go on from the refused sample's time, so the
                // estimate does not integrate over the gap.
                self.t_imu = tl;
                self.gap_from = None;
                self.stats.imu_resyncs += 1;
                Ok(())
            }
            _ => {
                self.gap_from = Some(s.t);
                self.stats.imu_timing += 1;
                Err(Refusal::BadTiming)
            }
        }
    }

    /// Whether `a` is a measurement a sensor can give: positive σ, a unit
    /// quaternion, a magnetometer reading strong enough and far enough
    /// from vertical (at the current attitude) for a heading.
    pub(super) fn plausible(&self, a: &Aid<T>) -> bool {
        let positive = |s: &[T]| s.iter().all(|v| *v > T::zero());
        match a {
            Aid::Position { sigma, .. } | Aid::Velocity { sigma, .. } => positive(sigma),
            Aid::Attitude { q, sigma } => {
                let n = q.iter().fold(T::zero(), |a, v| a + *v * *v).sqrt();
                *sigma > T::zero()
                    && libm::fabs((n - T::one()).to_f64()) <= QUATERNION_NORM_TOLERANCE
            }
            Aid::Height { sigma, .. } | Aid::Horizontal { sigma, .. } => *sigma > T::zero(),
            Aid::Magnetometer { m, sigma } => {
                let w = self.out.rotation() * Vector3::from(*m);
                let n = w.norm().to_f64();
                *sigma > T::zero()
                    && n > MIN_FIELD
                    && libm::hypot(w.x.to_f64(), w.y.to_f64()) >= MIN_HORIZONTAL * n
            }
        }
    }
}
