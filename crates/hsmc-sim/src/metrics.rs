//! Run metrics. Definitions (also in docs/metrics.md): the tracking error of
//! an axis is `e = actual - reference` with the TRUE state (psi wrapped to
//! [-pi, pi)); sums run over every logged control step.

use crate::sim::{LogRow, UpdateStatus};
use hsmc_core::idx;
use hsmc_core::math::wrap_angle;
use serde::Serialize;

pub const AXES: [&str; 4] = ["x", "y", "z", "psi"];
const AXIS_STATE: [usize; 4] = [idx::X, idx::Y, idx::Z, idx::PSI];
/// Settling band as a fraction of the step size.
pub const SETTLING_BAND: f64 = 0.02;

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct AxisMetrics {
    /// sqrt(mean e²).
    pub rmse: f64,
    /// Σ |e| Ts (integral of absolute error).
    pub iae: f64,
    /// max |e|.
    pub max_abs_error: f64,
    /// e at the last step (signed).
    pub final_error: f64,
    /// Step references only: largest excursion past the new reference in the
    /// step's direction, in percent of the step size (max over steps).
    pub overshoot: Option<f64>,
    /// Step references only: time from a step until |e| last leaves the 2 %
    /// band of the step size (max over steps); null if some step never
    /// settles before the next one or the end.
    pub settling_time: Option<f64>,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ControlEffort {
    /// ∫ Fz² dt (N²·s), applied thrust.
    pub fz: f64,
    /// ∫ C1² dt (N²·m²·s).
    pub c1: f64,
    pub c2: f64,
    pub c3: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Metrics {
    pub x: AxisMetrics,
    pub y: AxisMetrics,
    pub z: AxisMetrics,
    pub psi: AxisMetrics,
    pub control_effort: ControlEffort,
    /// sqrt(mean (x̂ - x)²) per state, by state name.
    pub estimation_rmse: std::collections::BTreeMap<String, f64>,
    /// Fraction of steps whose Fz command was clamped to [fz_min, fz_max].
    pub thrust_clamped_fraction: f64,
    /// Fraction of steps with an implied rotor speed outside [w_min, w_max].
    pub rotor_saturated_fraction: f64,
    /// max |S| of the top sliding surface (HSMC only).
    pub max_abs_s_top: Option<f64>,
    pub steps: usize,
    /// Steps whose measurement the innovation gate rejected.
    pub ekf_rejected_updates: usize,
    /// Steps without any measurement (dropout, lower sensor rates).
    pub ekf_prediction_only: usize,
}

impl Metrics {
    pub fn axis(&self, i: usize) -> &AxisMetrics {
        [&self.x, &self.y, &self.z, &self.psi][i]
    }
}

/// Σ |ΔFz| of the applied thrust over a run (N), row by row: how much the
/// thrust moves (chattering). Used by the tuning penalty and the leaderboard.
#[derive(Clone, Debug, Default)]
pub struct ThrustVariation {
    last: Option<f64>,
    pub total: f64,
}

impl ThrustVariation {
    pub fn push(&mut self, fz: f64) {
        if let Some(prev) = self.last {
            self.total += (fz - prev).abs();
        }
        self.last = Some(fz);
    }
}

/// Running sums of a run's tracking errors: the one place the per-axis RMSE
/// and the final errors are accumulated (the full metrics, Monte Carlo and
/// tuning fold them).
#[derive(Clone, Debug, Default)]
pub struct TrackingSums {
    pub n: usize,
    /// Σ e² per axis (x, y, z, psi).
    pub sq: [f64; 4],
    /// The last row's errors (signed).
    pub last: [f64; 4],
}

impl TrackingSums {
    /// Adds a row; returns its errors.
    #[inline]
    pub fn push(&mut self, row: &LogRow) -> [f64; 4] {
        let errors = tracking_errors(row);
        for (a, e) in errors.into_iter().enumerate() {
            self.sq[a] += e * e;
            self.last[a] = e;
        }
        self.n += 1;
        errors
    }

    /// sqrt(mean e²) per axis (0 before any row).
    pub fn rmse(&self) -> [f64; 4] {
        let n = self.n.max(1) as f64;
        self.sq.map(|s| (s / n).sqrt())
    }
}

/// The tracking errors `actual - reference` of x, y, z and psi (wrapped).
#[inline]
pub fn tracking_errors(row: &LogRow) -> [f64; 4] {
    [0, 1, 2, 3].map(|a| axis_error(row, a))
}

fn axis_error(row: &LogRow, a: usize) -> f64 {
    let e = row.x[AXIS_STATE[a]] - row.reference.pos[a];
    if a == 3 {
        wrap_angle(e)
    } else {
        e
    }
}

/// One axis's metrics, accumulated row by row (memory independent of the
/// run's length). Steps of the reference are changes of its value between
/// consecutive rows; a reference that differs from the initial state at
/// t = 0 counts as a step from it. Each step opens a segment that lasts
/// until the next step.
#[derive(Clone, Debug)]
struct AxisAccumulator {
    a: usize,
    abs: f64,
    max: f64,
    /// Every row so far has zero reference rate and acceleration.
    stepwise: bool,
    prev_ref: Option<f64>,
    segment: Option<Segment>,
    any_step: bool,
    overshoot: f64,
    /// Settling time over the closed segments (None: one never settled).
    settling: Option<f64>,
}

#[derive(Clone, Copy, Debug)]
struct Segment {
    t0: f64,
    size: f64,
    dir: f64,
    band: f64,
    ever_out: bool,
    /// The latest row was outside the band.
    last_out: bool,
    /// Time of the row after the latest row outside the band.
    after_out: Option<f64>,
}

impl Segment {
    fn new(t0: f64, from: f64, to: f64) -> Self {
        let size = to - from;
        Self {
            t0,
            size,
            dir: size.signum(),
            band: SETTLING_BAND * size.abs(),
            ever_out: false,
            last_out: false,
            after_out: None,
        }
    }

    /// Time from the step until |e| last left the band; None if it was
    /// outside at the segment's last row.
    fn settling(&self) -> Option<f64> {
        match (self.ever_out, self.last_out, self.after_out) {
            (false, _, _) => Some(0.0),
            (true, true, _) | (true, false, None) => None,
            (true, false, Some(t)) => Some(t - self.t0),
        }
    }
}

impl AxisAccumulator {
    fn new(a: usize) -> Self {
        Self {
            a,
            abs: 0.0,
            max: 0.0,
            stepwise: true,
            prev_ref: None,
            segment: None,
            any_step: false,
            overshoot: 0.0,
            settling: Some(0.0),
        }
    }

    fn close_segment(&mut self) {
        if let Some(seg) = self.segment.take() {
            self.settling = match (self.settling, seg.settling()) {
                (Some(a), Some(b)) => Some(a.max(b)),
                _ => None,
            };
        }
    }

    /// Adds a row whose error on this axis is `e`.
    fn push(&mut self, row: &LogRow, e: f64) {
        let a = self.a;
        self.abs += e.abs();
        self.max = self.max.max(e.abs());
        self.stepwise &= row.reference.vel[a] == 0.0 && row.reference.acc[a] == 0.0;
        let q = row.reference.pos[a];
        let from = self.prev_ref.unwrap_or(row.x[AXIS_STATE[a]]);
        if (q - from).abs() > 1e-9 {
            self.close_segment();
            self.segment = Some(Segment::new(row.t, from, q));
            self.any_step = true;
        }
        self.prev_ref = Some(q);
        if let Some(seg) = &mut self.segment {
            self.overshoot = self.overshoot.max(100.0 * e * seg.dir / seg.size.abs());
            if e.abs() > seg.band {
                seg.ever_out = true;
                seg.last_out = true;
            } else if seg.last_out {
                seg.last_out = false;
                seg.after_out = Some(row.t);
            }
        }
    }

    /// The axis's metrics, given its RMSE and final error (from the run's
    /// [`TrackingSums`]).
    fn finish(mut self, rmse: f64, final_error: f64, ts: f64) -> AxisMetrics {
        self.close_segment();
        let (overshoot, settling_time) = if self.stepwise && self.any_step {
            (Some(self.overshoot), self.settling)
        } else {
            (None, None)
        };
        AxisMetrics {
            rmse,
            iae: self.abs * ts,
            max_abs_error: self.max,
            final_error,
            overshoot,
            settling_time,
        }
    }
}

/// All metrics of a run, accumulated row by row: [`compute`] for a logged
/// run, or fed from the simulation's sink so that a run of any length needs
/// no log in memory.
#[derive(Clone, Debug)]
pub struct MetricsAccumulator {
    ts: f64,
    tracking: TrackingSums,
    axes: [AxisAccumulator; 4],
    effort: [f64; 4],
    est: [f64; 12],
    clamped: usize,
    saturated: usize,
    max_s: Option<f64>,
    rejected: usize,
    predicted: usize,
}

impl MetricsAccumulator {
    pub fn new(ts: f64) -> Self {
        Self {
            ts,
            tracking: TrackingSums::default(),
            axes: [0, 1, 2, 3].map(AxisAccumulator::new),
            effort: [0.0; 4],
            est: [0.0; 12],
            clamped: 0,
            saturated: 0,
            max_s: None,
            rejected: 0,
            predicted: 0,
        }
    }

    pub fn push(&mut self, r: &LogRow) {
        let ts = self.ts;
        let errors = self.tracking.push(r);
        for (ax, e) in self.axes.iter_mut().zip(errors) {
            ax.push(r, e);
        }
        for i in 0..4 {
            self.effort[i] += r.u[i] * r.u[i] * ts;
        }
        for i in 0..12 {
            let mut e = r.x_hat[i] - r.x[i];
            if (idx::PHI..=idx::PSI).contains(&i) {
                e = wrap_angle(e);
            }
            self.est[i] += e * e;
        }
        self.clamped += usize::from(r.thrust_clamped);
        self.saturated += usize::from(r.rotor_saturated);
        self.rejected += usize::from(r.ekf_status == UpdateStatus::Rejected);
        self.predicted += usize::from(r.ekf_status == UpdateStatus::Predicted);
        if let Some(s) = r.s_top {
            self.max_s = Some(self.max_s.map_or(s.abs(), |m: f64| m.max(s.abs())));
        }
    }

    /// The metrics; `None` if no row was pushed.
    pub fn finish(self) -> Option<Metrics> {
        let steps = self.tracking.n;
        if steps == 0 {
            return None;
        }
        let n = steps as f64;
        let ts = self.ts;
        let (rmse, last) = (self.tracking.rmse(), self.tracking.last);
        let [ax, ay, az, apsi] = self.axes;
        let [x, y, z, psi] = [
            ax.finish(rmse[0], last[0], ts),
            ay.finish(rmse[1], last[1], ts),
            az.finish(rmse[2], last[2], ts),
            apsi.finish(rmse[3], last[3], ts),
        ];
        Some(Metrics {
            x,
            y,
            z,
            psi,
            control_effort: ControlEffort {
                fz: self.effort[0],
                c1: self.effort[1],
                c2: self.effort[2],
                c3: self.effort[3],
            },
            estimation_rmse: idx::NAMES
                .iter()
                .zip(self.est)
                .map(|(name, s)| (name.to_string(), (s / n).sqrt()))
                .collect(),
            thrust_clamped_fraction: self.clamped as f64 / n,
            rotor_saturated_fraction: self.saturated as f64 / n,
            max_abs_s_top: self.max_s,
            steps,
            ekf_rejected_updates: self.rejected,
            ekf_prediction_only: self.predicted,
        })
    }
}

/// The median of the finite values of `v`: the middle one, or the mean of
/// the two middle ones; `None` without a finite value.
pub fn median(mut v: Vec<f64>) -> Option<f64> {
    v.retain(|x| x.is_finite());
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    Some(if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    })
}

/// Metrics of a logged run; `None` for an empty log.
pub fn compute(rows: &[LogRow], ts: f64) -> Option<Metrics> {
    let mut acc = MetricsAccumulator::new(ts);
    for r in rows {
        acc.push(r);
    }
    acc.finish()
}

#[cfg(test)]
mod tests {
    /// The median of the finite values: the middle one, or the mean of the
    /// two middle ones.
    #[test]
    fn median_of_odd_even_and_non_finite_samples() {
        use super::median;
        assert_eq!(median(vec![3.0, 1.0, 2.0]), Some(2.0));
        assert_eq!(median(vec![5.0, 1.0, 4.0, 2.0, 3.0]), Some(3.0));
        assert_eq!(median(vec![4.0, 1.0, 3.0, 2.0]), Some(2.5));
        assert_eq!(median(vec![f64::NAN, 5.0, f64::INFINITY, 1.0]), Some(3.0));
        assert_eq!(median(vec![f64::NAN]), None);
        assert_eq!(median(vec![]), None);
    }

    use super::*;
    use hsmc_core::reference::RefSample;
    use hsmc_core::{Input, State};

    fn row(t: f64, x: f64, r: f64) -> LogRow {
        let mut s = State::zeros();
        s[idx::X] = x;
        LogRow::test_row(t, s, RefSample::hold([r, 0.0, 0.0, 0.0]))
    }

    /// Σ |ΔFz| over consecutive rows: 1 → 3 → 2 → 2.5 moves 2 + 1 + 0.5.
    #[test]
    fn thrust_variation_sums_the_absolute_changes() {
        let mut v = ThrustVariation::default();
        for fz in [1.0, 3.0, 2.0, 2.5] {
            v.push(fz);
        }
        assert_eq!(v.total, 3.5);
    }

    /// A hand-made step response: 0 → 1 at t = 0, peak 1.2, inside the
    /// 2 % band from t = 0.4 on.
    #[test]
    fn step_metrics_of_a_known_response() {
        let xs = [0.0, 0.5, 1.2, 1.05, 1.01, 1.0, 1.0];
        let rows: Vec<_> = xs
            .iter()
            .enumerate()
            .map(|(k, &x)| row(k as f64 * 0.1, x, 1.0))
            .collect();
        let m = compute(&rows, 0.1).unwrap();
        assert!((m.x.overshoot.unwrap() - 20.0).abs() < 1e-9);
        assert!((m.x.settling_time.unwrap() - 0.4).abs() < 1e-9);
        assert!((m.x.max_abs_error - 1.0).abs() < 1e-12);
        assert_eq!(m.x.final_error, 0.0);
        let sq: f64 = xs.iter().map(|x| (x - 1.0) * (x - 1.0)).sum();
        assert!((m.x.rmse - (sq / 7.0).sqrt()).abs() < 1e-12);
        // y never steps: no step metrics.
        assert_eq!(m.y.overshoot, None);
    }

    #[test]
    fn unsettled_step_reports_none() {
        let xs = [0.0, 0.5, 0.8, 0.9];
        let rows: Vec<_> = xs
            .iter()
            .enumerate()
            .map(|(k, &x)| row(k as f64 * 0.1, x, 1.0))
            .collect();
        assert_eq!(compute(&rows, 0.1).unwrap().x.settling_time, None);
    }

    fn response(start: f64, target: f64, xs: &[f64]) -> Vec<LogRow> {
        let mut rows: Vec<_> = xs
            .iter()
            .enumerate()
            .map(|(k, &x)| row(k as f64 * 0.1, x, target))
            .collect();
        rows[0].x[idx::X] = start;
        rows
    }

    /// A step from a non-zero start (2 -> 3): overshoot is in percent of
    /// the step size (1 m), not of the target; a sample at 3 % of the step
    /// (outside the 2 % band, inside a 5 % one) holds the settling time.
    #[test]
    fn step_from_a_non_zero_start_uses_the_step_size() {
        let xs = [2.0, 2.6, 3.25, 2.95, 3.03, 3.01, 3.0, 3.0];
        let m = compute(&response(2.0, 3.0, &xs), 0.1).unwrap();
        assert!(
            (m.x.overshoot.unwrap() - 25.0).abs() < 1e-9,
            "{:?}",
            m.x.overshoot
        );
        // Last outside the 2 % band at t = 0.4 (3.03), inside from t = 0.5.
        assert!(
            (m.x.settling_time.unwrap() - 0.5).abs() < 1e-9,
            "{:?}",
            m.x.settling_time
        );
        assert!((m.x.max_abs_error - 1.0).abs() < 1e-12);
        assert!((m.x.iae - xs.iter().map(|x| (x - 3.0f64).abs()).sum::<f64>() * 0.1).abs() < 1e-12);
    }

    /// A downward step: overshoot counts excursions below the new reference.
    #[test]
    fn downward_step_overshoot_is_measured_below_the_target() {
        let xs = [3.0, 2.0, 0.8, 1.1, 1.0, 1.0];
        let m = compute(&response(3.0, 1.0, &xs), 0.1).unwrap();
        assert!(
            (m.x.overshoot.unwrap() - 10.0).abs() < 1e-9,
            "{:?}",
            m.x.overshoot
        );
        assert!((m.x.settling_time.unwrap() - 0.4).abs() < 1e-9);
    }

    /// Two steps: the metrics are the worst over the steps, each measured
    /// against its own size.
    #[test]
    fn second_step_is_measured_from_its_own_start() {
        let mut rows = response(0.0, 1.0, &[0.0, 1.1, 1.0, 1.0, 1.0, 1.0]);
        for (k, x) in [1.0, 1.5, 1.9, 2.0, 2.0].into_iter().enumerate() {
            rows.push(row((6 + k) as f64 * 0.1, x, 2.0));
        }
        let m = compute(&rows, 0.1).unwrap();
        // Step 1: 10 % overshoot, settled at 0.2 s; step 2 (t = 0.6): no
        // overshoot, |e| = 0.1 > 0.02 until t = 0.8, settled 0.3 s after.
        assert!((m.x.overshoot.unwrap() - 10.0).abs() < 1e-9);
        assert!(
            (m.x.settling_time.unwrap() - 0.3).abs() < 1e-9,
            "{:?}",
            m.x.settling_time
        );
    }

    #[test]
    fn effort_estimation_and_flags_are_time_weighted() {
        let mut rows = response(0.0, 0.0, &[0.0, 0.0, 0.0, 0.0]);
        for (k, r) in rows.iter_mut().enumerate() {
            r.u = Input::new(10.0, 0.1 * k as f64, 0.0, -0.2);
            r.x_hat[idx::Z] = 0.01 * k as f64;
            r.thrust_clamped = k == 1;
            r.rotor_saturated = k >= 2;
            r.s_top = Some(-(k as f64));
        }
        let m = compute(&rows, 0.1).unwrap();
        assert!((m.control_effort.fz - 4.0 * 100.0 * 0.1).abs() < 1e-12);
        assert!((m.control_effort.c1 - (0.01 + 0.04 + 0.09) * 0.1).abs() < 1e-12);
        assert!((m.control_effort.c3 - 4.0 * 0.04 * 0.1).abs() < 1e-12);
        let want = ((1e-4 + 4e-4 + 9e-4) / 4.0f64).sqrt();
        assert!((m.estimation_rmse["z"] - want).abs() < 1e-12);
        assert_eq!(m.estimation_rmse["x"], 0.0);
        assert_eq!(m.thrust_clamped_fraction, 0.25);
        assert_eq!(m.rotor_saturated_fraction, 0.5);
        assert_eq!(m.max_abs_s_top, Some(3.0));
    }

    #[test]
    fn yaw_error_wraps_around_pi() {
        let mut rows = response(0.0, 0.0, &[0.0, 0.0]);
        for r in &mut rows {
            r.x[idx::PSI] = 3.1;
            r.reference.pos[3] = -3.1;
        }
        let m = compute(&rows, 0.1).unwrap();
        let e = 6.2 - 2.0 * core::f64::consts::PI;
        assert!((m.psi.rmse - e.abs()).abs() < 1e-12, "{}", m.psi.rmse);
    }
}
