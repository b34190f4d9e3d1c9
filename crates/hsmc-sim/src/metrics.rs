//! Run metrics. Definitions (also in docs/metrics.md): the tracking error of
//! an axis is `e = actual - reference` with the TRUE state (psi wrapped to
//! [-pi, pi)); sums run over every logged control step.

use crate::sim::LogRow;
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
}

impl Metrics {
    pub fn axis(&self, i: usize) -> &AxisMetrics {
        [&self.x, &self.y, &self.z, &self.psi][i]
    }
}

fn axis_error(row: &LogRow, a: usize) -> f64 {
    let e = row.x[AXIS_STATE[a]] - row.reference.pos[a];
    if a == 3 {
        wrap_angle(e)
    } else {
        e
    }
}

/// Steps of axis `a`: (row index, value before, value after). A reference
/// that differs from the initial state at t = 0 counts as a step from it.
fn steps_of(rows: &[LogRow], a: usize) -> Vec<(usize, f64, f64)> {
    let mut out = Vec::new();
    let first = &rows[0];
    let start = first.x[AXIS_STATE[a]];
    if (first.reference.pos[a] - start).abs() > 1e-9 {
        out.push((0, start, first.reference.pos[a]));
    }
    for k in 1..rows.len() {
        let (p, q) = (rows[k - 1].reference.pos[a], rows[k].reference.pos[a]);
        if (q - p).abs() > 1e-9 {
            out.push((k, p, q));
        }
    }
    out
}

fn step_metrics(rows: &[LogRow], a: usize) -> (Option<f64>, Option<f64>) {
    let stepwise = rows
        .iter()
        .all(|r| r.reference.vel[a] == 0.0 && r.reference.acc[a] == 0.0);
    let steps = steps_of(rows, a);
    if !stepwise || steps.is_empty() {
        return (None, None);
    }
    let mut overshoot: f64 = 0.0;
    let mut settling: Option<f64> = Some(0.0);
    for (n, &(k0, from, to)) in steps.iter().enumerate() {
        let end = steps.get(n + 1).map_or(rows.len(), |s| s.0);
        let size = to - from;
        let dir = size.signum();
        let band = SETTLING_BAND * size.abs();
        let mut last_out = None;
        for (k, row) in rows.iter().enumerate().take(end).skip(k0) {
            let e = axis_error(row, a);
            overshoot = overshoot.max(100.0 * e * dir / size.abs());
            if e.abs() > band {
                last_out = Some(k);
            }
        }
        let this = match last_out {
            None => Some(0.0),
            Some(k) if k + 1 < end => Some(rows[k + 1].t - rows[k0].t),
            Some(_) => None,
        };
        settling = match (settling, this) {
            (Some(a), Some(b)) => Some(a.max(b)),
            _ => None,
        };
    }
    (Some(overshoot), settling)
}

fn axis_metrics(rows: &[LogRow], a: usize, ts: f64) -> AxisMetrics {
    let n = rows.len() as f64;
    let (mut sq, mut abs, mut max) = (0.0, 0.0, 0.0f64);
    for r in rows {
        let e = axis_error(r, a);
        sq += e * e;
        abs += e.abs();
        max = max.max(e.abs());
    }
    let (overshoot, settling_time) = step_metrics(rows, a);
    AxisMetrics {
        rmse: (sq / n).sqrt(),
        iae: abs * ts,
        max_abs_error: max,
        final_error: axis_error(&rows[rows.len() - 1], a),
        overshoot,
        settling_time,
    }
}

/// Metrics of a logged run; `None` for an empty log.
pub fn compute(rows: &[LogRow], ts: f64) -> Option<Metrics> {
    if rows.is_empty() {
        return None;
    }
    let n = rows.len() as f64;
    let mut effort = [0.0; 4];
    let mut est = [0.0; 12];
    let (mut clamped, mut saturated) = (0usize, 0usize);
    let mut max_s: Option<f64> = None;
    for r in rows {
        for i in 0..4 {
            effort[i] += r.u[i] * r.u[i] * ts;
        }
        for i in 0..12 {
            let mut e = r.x_hat[i] - r.x[i];
            if (idx::PHI..=idx::PSI).contains(&i) {
                e = wrap_angle(e);
            }
            est[i] += e * e;
        }
        clamped += usize::from(r.thrust_clamped);
        saturated += usize::from(r.rotor_saturated);
        if let Some(s) = r.s_top {
            max_s = Some(max_s.map_or(s.abs(), |m: f64| m.max(s.abs())));
        }
    }
    Some(Metrics {
        x: axis_metrics(rows, 0, ts),
        y: axis_metrics(rows, 1, ts),
        z: axis_metrics(rows, 2, ts),
        psi: axis_metrics(rows, 3, ts),
        control_effort: ControlEffort {
            fz: effort[0],
            c1: effort[1],
            c2: effort[2],
            c3: effort[3],
        },
        estimation_rmse: idx::NAMES
            .iter()
            .zip(est)
            .map(|(name, s)| (name.to_string(), (s / n).sqrt()))
            .collect(),
        thrust_clamped_fraction: clamped as f64 / n,
        rotor_saturated_fraction: saturated as f64 / n,
        max_abs_s_top: max_s,
        steps: rows.len(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use hsmc_core::reference::RefSample;
    use hsmc_core::{Input, State};

    fn row(t: f64, x: f64, r: f64) -> LogRow {
        let mut s = State::zeros();
        s[idx::X] = x;
        LogRow {
            t,
            x: s,
            x_hat: s,
            y: s,
            reference: RefSample::hold([r, 0.0, 0.0, 0.0]),
            attitude_ref: [0.0; 3],
            u_cmd: Input::zeros(),
            u: Input::zeros(),
            w: [0.0; 4],
            thrust_clamped: false,
            rotor_saturated: false,
            surfaces: [0.0; 5],
            n_surfaces: 0,
            s_top: None,
            lyapunov: None,
            nis: 0.0,
            nees: None,
            ekf_status: Default::default(),
        }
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
