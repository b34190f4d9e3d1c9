//! The onboard estimator: an error-state EKF predicted with the IMU
//! (15 error states: position, velocity, attitude as a quaternion with a
//! 3-dimensional error, gyro bias, accelerometer bias) and corrected by
//! aiding measurements that arrive late and at their own rates.
//!
//! Late measurements are fused at the time they were taken by PX4 EKF2's
//! delayed horizon (`EKF/estimator_interface.cpp`): the filter runs
//! `horizon` seconds behind the newest IMU sample, consuming the buffered
//! samples and fusing each measurement when the horizon reaches its time;
//! the output is the delayed state carried forward through the buffered
//! samples. PX4 carries it with a complementary output predictor; here
//! the mean is re-propagated exactly after each fusion (a strapdown step
//! is a few hundred flops and fusions are at most a few hundred a second),
//! and between fusions the output advances with each new sample, which
//! equals that re-propagation. A rolled-back filter would re-propagate the
//! covariance too, at 15³ per buffered sample.
//!
//! No allocation, no panic: samples that are not finite, out of order or
//! older than the horizon are refused and counted ([`InsStats`]).

mod aid;
pub mod downsample;
pub mod filter;
pub mod imu;
mod limits;
pub mod nav;

use crate::quat::wrap_pi;
use crate::real::ScalarReal;
pub use aid::{Aid, AidKind, Aiding, Gates, AID_KINDS};
use filter::{block, scalar_update, Cov, Err15, ProcessNoise};
pub use limits::{
    ImuLimits, MAX_GAP_PERIODS, MIN_FIELD, MIN_HORIZONTAL, QUATERNION_NORM_TOLERANCE,
};
use nalgebra::Vector3;
pub use nav::{ImuSample, Nav};

/// The estimator's settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InsConfig {
    /// The IMU noise the filter assumes.
    pub noise: ProcessNoise,
    /// Initial σ of position (m), velocity (m/s), attitude (rad), gyro
    /// bias (rad/s) and accelerometer bias (m/s²).
    pub initial_sigma: [f64; 5],
    /// Gravity (m/s²).
    pub gravity: f64,
    /// How far behind the newest IMU sample the filter runs (s): at least
    /// the longest delay of the measurements it is to fuse in time.
    pub horizon: f64,
    /// The filter's prediction period (s): IMU samples are combined over it
    /// ([`downsample`]); 0 predicts with every sample.
    pub predict_period: f64,
    /// Innovation gate per [`AidKind`] (σ).
    pub gates: Gates,
    /// σ of the constant-position pseudo-measurement (m), fused at each
    /// delayed step while no position has been fused for `no_aid_timeout`
    /// seconds; 0 turns it off.
    pub no_aid_sigma: f64,
    pub no_aid_timeout: f64,
    /// Magnetic declination: the azimuth of the horizontal field from the
    /// world x axis, counter-clockwise about z (rad).
    pub declination: f64,
    /// The magnetometer corrects the yaw only (rotation about the world z
    /// axis), as PX4's heading fusion and its Q attitude estimator do, so
    /// that a disturbed field cannot tilt the estimate; otherwise the
    /// exact row, through which the inclined field also informs the tilt.
    pub mag_heading_only: bool,
    /// What no sample of the IMU can be: beyond its full scale, or off
    /// its sample period.
    pub imu: ImuLimits,
}

/// What the estimator has done since it started.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct InsStats {
    pub imu_samples: u64,
    /// IMU samples refused, for any reason (the next two name some).
    pub imu_refused: u64,
    /// IMU samples refused: a component beyond the full scale.
    pub imu_out_of_range: u64,
    /// IMU samples refused: too soon or too late after the previous one.
    pub imu_timing: u64,
    /// Times the estimate went on after a gap in the IMU samples.
    pub imu_resyncs: u64,
    /// Components fused and rejected by their gate, per [`AidKind`].
    pub fused: [u64; AID_KINDS],
    pub rejected: [u64; AID_KINDS],
    /// ν²/S summed over every component (fused or rejected), per kind.
    pub nis: [f64; AID_KINDS],
    /// Measurements refused: taken before the delayed horizon (too late).
    pub late: u64,
    /// Measurements refused: not finite, or the buffer full.
    pub refused: u64,
    /// Measurements refused as no sensor produces them, per [`AidKind`]:
    /// σ ≤ 0, a quaternion whose norm is not 1, a magnetometer reading
    /// too weak or too close to vertical for a heading.
    pub implausible: [u64; AID_KINDS],
}

/// Why a sample or measurement was refused.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Refusal {
    NotFinite,
    OutOfOrder,
    TooLate,
    BufferFull,
    /// Beyond the IMU's full scale.
    OutOfRange,
    /// Too soon or too late after the previous IMU sample.
    BadTiming,
    /// A measurement no sensor produces (see [`InsStats::implausible`]).
    Implausible,
}

/// The running sums of the normalized innovations squared ν²/S.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct NisSum {
    pub sum: f64,
    pub count: u32,
}

/// The estimator with room for `B` buffered IMU samples and `M` pending
/// measurements, computing in `T` (f64, or a flight computer's f32). The
/// settings, the times and the statistics stay f64: the settings are
/// rounded to `T` where they enter the arithmetic, and a time's f64 is
/// what EKF2's integer microseconds are.
#[derive(Clone, Debug)]
pub struct Ins<const B: usize = 256, const M: usize = 32, T = f64> {
    cfg: InsConfig,
    /// The state and covariance at the delayed horizon `t_delayed`.
    nav: Nav<T>,
    p: Cov<T>,
    t_delayed: f64,
    /// IMU samples newer than the horizon, with their intervals.
    imu: [(ImuSample<T>, f64); B],
    imu_head: usize,
    imu_len: usize,
    t_imu: f64,
    /// Measurements not yet fused, sorted by time.
    aids: [Aiding<T>; M],
    aids_len: usize,
    /// The samples being combined into the next prediction.
    down: downsample::Downsampler<T>,
    /// The state at the newest IMU sample, and that sample's gyro.
    out: Nav<T>,
    last_gyro: Vector3<T>,
    /// When a position was last fused, and where the pseudo-measurement
    /// holds the vehicle.
    last_position: f64,
    hold: Vector3<T>,
    /// The time of the last sample refused as late, if the one after it
    /// has not come yet.
    gap_from: Option<f64>,
    stats: InsStats,
    nis: NisSum,
}

impl<const B: usize, const M: usize, T: ScalarReal> Ins<B, M, T> {
    /// The estimator at `nav` at time `t`, with the configured initial σ.
    pub fn new(cfg: InsConfig, nav: Nav<T>, t: f64) -> Self {
        const { assert!(B > 0 && M > 0) };
        let mut p = Cov::zeros();
        for (b, s) in cfg.initial_sigma.iter().enumerate() {
            for i in 0..3 {
                p[(3 * b + i, 3 * b + i)] = T::lit(s * s);
            }
        }
        Self {
            cfg,
            nav,
            p,
            t_delayed: t,
            imu: [(ImuSample::default(), 0.0); B],
            imu_head: 0,
            imu_len: 0,
            t_imu: t,
            aids: [Aiding {
                t: 0.0,
                aid: Aid::Height {
                    z: T::zero(),
                    sigma: T::one(),
                },
            }; M],
            aids_len: 0,
            down: downsample::Downsampler::new(cfg.predict_period),
            out: nav,
            last_gyro: nav.bg,
            last_position: t,
            hold: nav.p,
            gap_from: None,
            stats: InsStats::default(),
            nis: NisSum::default(),
        }
    }

    /// Levelled from a resting accelerometer reading `accel` (roll and
    /// pitch from gravity) and, if given, the body-frame magnetic field
    /// `mag` (yaw), at position `p`: the start of a replay.
    pub fn aligned(cfg: InsConfig, accel: &[f64; 3], mag: Option<&[f64; 3]>, t: f64) -> Self {
        let [ax, ay, az] = *accel;
        let roll = libm::atan2(ay, az);
        let pitch = libm::atan2(-ax, libm::sqrt(ay * ay + az * az));
        let mut e = crate::State::zeros();
        e[crate::idx::PHI] = roll;
        e[crate::idx::THETA] = pitch;
        let mut nav = Nav::<f64>::from_euler(&e);
        if let Some(m) = mag {
            let w = nav.rotation() * Vector3::from(*m);
            e[crate::idx::PSI] = wrap_pi(cfg.declination - libm::atan2(w.y, w.x));
            nav = Nav::from_euler(&e);
        }
        Self::new(cfg, nav.cast(), t)
    }

    /// Takes the IMU sample `s` (its interval ends at `s.t`, after the
    /// previous sample's) and moves the horizon on, fusing what it reaches.
    pub fn push_imu(&mut self, s: &ImuSample<T>) -> Result<(), Refusal> {
        if let Err(r) = self.check_imu(s) {
            self.stats.imu_refused += 1;
            return Err(r);
        }
        let dt = s.t - self.t_imu;
        self.t_imu = s.t;
        self.stats.imu_samples += 1;
        let (omega, f) = self.corrected(s, &self.out);
        self.out
            .propagate(&omega, &f, T::lit(dt), T::lit(self.cfg.gravity));
        self.last_gyro = Vector3::from(s.gyro);
        let mut fused = false;
        let Some(combined) = self.down.add(s, dt) else {
            return Ok(());
        };
        if self.imu_len == B {
            // The horizon is longer than the buffer holds: run it early.
            fused |= self.consume_oldest();
        }
        self.imu[(self.imu_head + self.imu_len) % B] = combined;
        self.imu_len += 1;
        while self.imu_len > 0
            && self.imu[self.imu_head].0.t <= self.t_imu - self.cfg.horizon + LATE_TOLERANCE
        {
            fused |= self.consume_oldest();
        }
        if fused {
            self.repropagate();
        }
        Ok(())
    }

    /// Takes a measurement: fused when the horizon reaches its time, at
    /// once if the horizon is there already; refused if it was taken
    /// before the horizon.
    pub fn push_aiding(&mut self, a: &Aiding<T>) -> Result<(), Refusal> {
        let r = self.take_aiding(a);
        if r == Ok(true) {
            self.repropagate();
        }
        r.map(|_| ())
    }

    /// [`Self::push_aiding`] for several measurements, the output carried
    /// forward once after all of them; the refusals (in the statistics too).
    pub fn push_aidings<'a>(&mut self, aids: impl IntoIterator<Item = &'a Aiding<T>>) -> usize {
        let (mut fused, mut refused) = (false, 0);
        for a in aids {
            match self.take_aiding(a) {
                Ok(now) => fused |= now,
                Err(_) => refused += 1,
            }
        }
        if fused {
            self.repropagate();
        }
        refused
    }

    /// Fuses `a` at once (true) or buffers it (false), or refuses it.
    fn take_aiding(&mut self, a: &Aiding<T>) -> Result<bool, Refusal> {
        if !a.t.is_finite() || !a.aid.is_finite() {
            self.stats.refused += 1;
            return Err(Refusal::NotFinite);
        }
        // A measurement more than a second after the newest IMU sample
        // is from no clock the IMU shares.
        if !self.plausible(&a.aid) || a.t > self.t_imu + 1.0 {
            self.stats.implausible[a.aid.kind() as usize] += 1;
            return Err(Refusal::Implausible);
        }
        if a.t < self.t_delayed - LATE_TOLERANCE {
            self.stats.late += 1;
            return Err(Refusal::TooLate);
        }
        if a.t <= self.t_delayed {
            self.fuse(&a.aid);
            return Ok(true);
        }
        if self.aids_len == M {
            self.stats.refused += 1;
            return Err(Refusal::BufferFull);
        }
        // Sorted insertion; equal times keep their arrival order.
        let mut i = self.aids_len;
        while i > 0 && self.aids[i - 1].t > a.t {
            self.aids[i] = self.aids[i - 1];
            i -= 1;
        }
        self.aids[i] = *a;
        self.aids_len += 1;
        Ok(false)
    }

    /// The 12 Euler quantities the controllers take, at the newest sample.
    pub fn estimate(&self) -> crate::State<T> {
        self.out.euler_state(&(self.last_gyro - self.out.bg))
    }

    /// The state at the newest IMU sample.
    pub fn output(&self) -> &Nav<T> {
        &self.out
    }

    /// The state and covariance at the delayed horizon, and its time.
    pub fn delayed(&self) -> (&Nav<T>, &Cov<T>, f64) {
        (&self.nav, &self.p, self.t_delayed)
    }

    /// The σ of the constant-position pseudo-measurement from now on (m;
    /// 0 turns it off): PX4 EKF2 holds the vehicle tighter on the ground
    /// than in the air.
    pub fn set_no_aid_sigma(&mut self, sigma: f64) {
        self.cfg.no_aid_sigma = sigma;
    }

    pub fn stats(&self) -> &InsStats {
        &self.stats
    }

    /// The sums of ν²/S since the last call, cleared.
    pub fn take_nis(&mut self) -> NisSum {
        core::mem::take(&mut self.nis)
    }

    /// The sample's rate and specific force without the estimated biases.
    fn corrected(&self, s: &ImuSample<T>, nav: &Nav<T>) -> (Vector3<T>, Vector3<T>) {
        (
            Vector3::from(s.gyro) - nav.bg,
            Vector3::from(s.accel) - nav.ba,
        )
    }

    /// Predicts the delayed state with the oldest buffered sample and
    /// fuses what the horizon reaches; whether anything was fused.
    fn consume_oldest(&mut self) -> bool {
        let (s, dt) = self.imu[self.imu_head];
        self.imu_head = (self.imu_head + 1) % B;
        self.imu_len -= 1;
        let (omega, f) = self.corrected(&s, &self.nav);
        filter::propagate(
            &mut self.p,
            &self.nav.q,
            &omega,
            &f,
            T::lit(dt),
            &self.cfg.noise,
            &s.clipped,
        );
        self.nav
            .propagate(&omega, &f, T::lit(dt), T::lit(self.cfg.gravity));
        self.t_delayed = s.t;
        let mut fused = false;
        let mut n = 0;
        while n < self.aids_len && self.aids[n].t <= self.t_delayed {
            n += 1;
        }
        for i in 0..n {
            let aid = self.aids[i].aid;
            self.fuse(&aid);
            fused = true;
        }
        self.aids.copy_within(n..self.aids_len, 0);
        self.aids_len -= n;
        let timeout = self.cfg.no_aid_timeout;
        if self.cfg.no_aid_sigma > 0.0 && self.t_delayed - self.last_position >= timeout {
            let s = T::lit(self.cfg.no_aid_sigma);
            let rows = aid::position::rows(&self.nav, &self.hold.into(), &[s; 3]);
            self.fuse_rows(rows.as_slice(), AidKind::FakePosition);
            fused = true;
        }
        fused
    }

    /// The output: the delayed state carried through the buffered samples.
    fn repropagate(&mut self) {
        let mut out = self.nav;
        let buffered = (0..self.imu_len).map(|k| self.imu[(self.imu_head + k) % B]);
        for (s, dt) in buffered.chain(self.down.pending().iter().copied()) {
            let (w, f) = self.corrected(&s, &out);
            out.propagate(&w, &f, T::lit(dt), T::lit(self.cfg.gravity));
        }
        self.out = out;
    }

    fn fuse(&mut self, aid: &Aid<T>) {
        let declination = T::lit(self.cfg.declination);
        let rows = aid.rows(&self.nav, declination, self.cfg.mag_heading_only);
        if rows.len > 0 {
            self.fuse_rows(rows.as_slice(), aid.kind());
        }
        if let Aid::Position { .. } | Aid::Horizontal { .. } = aid {
            self.last_position = self.t_delayed;
            self.hold = self.nav.p;
        }
    }

    /// Fuses the components (row, innovation at the nominal state, σ) of
    /// one measurement one after another, each through its gate, then
    /// injects the error estimate into the nominal state.
    fn fuse_rows(&mut self, rows: &[(Err15<T>, T, T)], kind: AidKind) {
        let gate = T::lit(self.cfg.gates.of(kind));
        let mut dx = Err15::zeros();
        for (h, nu, sigma) in rows {
            let s = scalar_update(&mut self.p, &mut dx, h, *nu, *sigma * *sigma, gate);
            let nis = (s.innovation * s.innovation / s.variance).to_f64();
            self.stats.nis[kind as usize] += nis;
            self.nis.sum += nis;
            self.nis.count += 1;
            if s.fused {
                self.stats.fused[kind as usize] += 1;
            } else {
                self.stats.rejected[kind as usize] += 1;
            }
        }
        let before = self.nav;
        self.nav.inject(&dx);
        filter::reset(&mut self.p, &dx.fixed_rows::<3>(block::TH).into_owned());
        if !self.nav.is_finite() {
            self.nav = before;
        }
    }
}

/// How far before the horizon a measurement may have been taken and still
/// be fused (s): rounding in the callers' clocks, not real lateness.
pub const LATE_TOLERANCE: f64 = 1e-9;

/// The IMU EKF's stage of a [`crate::period::period`]: the samples and
/// measurements were fused as they arrived, the estimate is the newest
/// sample's; the applied input is not an input of a strapdown filter.
impl<const B: usize, const M: usize, T: ScalarReal> crate::period::EstimatorStage<T>
    for Ins<B, M, T>
{
    type Error = core::convert::Infallible;

    #[inline(always)]
    fn estimate(&mut self) -> Result<crate::State<T>, Self::Error> {
        Ok(Ins::estimate(self))
    }

    #[inline(always)]
    fn applied(&mut self, _u: &crate::Input<T>) -> Result<(), Self::Error> {
        Ok(())
    }
}

#[cfg(test)]
mod nav_tests;
#[cfg(test)]
mod tests;
#[cfg(test)]
mod value_tests;
