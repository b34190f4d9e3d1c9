//! EKF2's output on a replay (`test/change_indication/*.csv` of PX4-ECL,
//! written by `test/sensor_simulator/ekf_logger.cpp`: the time of its
//! delayed horizon, its 24 states there and their variances) against the
//! replay's estimate at the same times.

use super::stream::StreamError;
use super::Estimate;
use crate::metrics::median;
use hsmc_core::nalgebra::Quaternion;
use hsmc_core::quat::wrap_pi;

/// One row of EKF2's output in PX4's frames, and its earth field.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ekf2Row {
    pub est: Estimate,
    /// The earth field's north, east and down (gauss).
    pub field: [f64; 3],
    /// Every state is zero and the quaternion the identity: the filter
    /// has not started.
    pub blank: bool,
}

/// Reads EKF2's output: a header naming `Timestamp` and `state[0]` to
/// `state[18]` at least, then one row per logged step. Refused, naming the
/// line: a missing column, a value that is not a finite number, a time that
/// goes back, a quaternion whose norm is far from 1 once the filter runs;
/// and a file without rows.
pub fn parse_ekf2(text: &str) -> Result<Vec<Ekf2Row>, StreamError> {
    let err = |line: usize, why: String| StreamError { line, why };
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty());
    let Some((_, header)) = lines.next() else {
        return Err(err(0, "empty: no header and no rows".into()));
    };
    let names: Vec<&str> = header.split(',').map(str::trim).collect();
    let col = |name: &str| {
        names.iter().position(|n| *n == name).ok_or_else(|| {
            err(
                1,
                format!("no column {name:?} (EKF2's change-indication header)"),
            )
        })
    };
    let t_col = col("Timestamp")?;
    let mut state = [0usize; 19];
    for (i, c) in state.iter_mut().enumerate() {
        *c = col(&format!("state[{i}]"))?;
    }
    let mut rows = Vec::new();
    let mut last = f64::NEG_INFINITY;
    for (i, l) in lines {
        let line = i + 1;
        let cells: Vec<&str> = l.split(',').map(str::trim).collect();
        let get = |c: usize| {
            cells
                .get(c)
                .and_then(|s| s.parse::<f64>().ok())
                .filter(|v| v.is_finite())
                .ok_or_else(|| {
                    err(
                        line,
                        format!(
                            "{} is {:?}, not a finite number",
                            names[c],
                            cells.get(c).copied().unwrap_or("")
                        ),
                    )
                })
        };
        let t = get(t_col)? / 1e6;
        if t < last {
            return Err(err(
                line,
                format!("Timestamp {t} s is before the previous row's {last} s"),
            ));
        }
        last = t;
        let mut x = [0.0; 19];
        for (k, c) in state.iter().enumerate() {
            x[k] = get(*c)?;
        }
        let blank = x[0] == 1.0 && x[1..].iter().all(|v| *v == 0.0);
        let q = Quaternion::new(x[0], x[1], x[2], x[3]);
        if !blank && (q.norm() - 1.0).abs() > 1e-3 {
            return Err(err(
                line,
                format!("the quaternion's norm is {}, not 1", q.norm()),
            ));
        }
        let u = q.normalize();
        rows.push(Ekf2Row {
            est: Estimate {
                t,
                euler: crate::replay::euler(&[u.w, u.i, u.j, u.k]),
                v: [x[4], x[5], x[6]],
                p: [x[7], x[8], x[9]],
            },
            field: [x[16], x[17], x[18]],
            blank,
        });
    }
    if rows.is_empty() {
        return Err(err(
            0,
            "a header and no rows: nothing to compare with".into(),
        ));
    }
    Ok(rows)
}

/// When EKF2's estimate starts: its first row that is not blank.
pub fn start(rows: &[Ekf2Row]) -> Option<f64> {
    rows.iter().find(|r| !r.blank).map(|r| r.est.t)
}

/// EKF2's declination (degrees east): the azimuth of its earth field,
/// the median over its running rows.
pub fn declination_deg(rows: &[Ekf2Row]) -> Option<f64> {
    let d: Vec<f64> = rows
        .iter()
        .filter(|r| !r.blank && r.field[0].hypot(r.field[1]) > 1e-3)
        .map(|r| r.field[1].atan2(r.field[0]).to_degrees())
        .collect();
    median(d)
}

/// A jump in EKF2's position or velocity between two rows that its
/// motion does not explain: one of its state resets (to the barometer, the
/// GPS), in metres or m/s beyond what the row's velocity and acceleration
/// carry.
pub const RESET_JUMP: f64 = 1.0;

/// The times of EKF2's resets: rows whose position moved more than
/// [`RESET_JUMP`] beyond the mean velocity over the step, or whose velocity
/// jumped by more than [`RESET_JUMP`] in one step.
pub fn resets(rows: &[Ekf2Row]) -> Vec<f64> {
    let mut out = Vec::new();
    for w in rows.windows(2) {
        let (a, b) = (&w[0].est, &w[1].est);
        if w[0].blank {
            continue;
        }
        let dt = b.t - a.t;
        let moved = (0..3).any(|i| {
            let carried = 0.5 * (a.v[i] + b.v[i]) * dt;
            (b.p[i] - a.p[i] - carried).abs() > RESET_JUMP
        });
        let jumped = (0..3).any(|i| (b.v[i] - a.v[i]).abs() > RESET_JUMP && dt < 0.5);
        if moved || jumped {
            out.push(b.t);
        }
    }
    out
}

/// How long after EKF2's start its alignment is taken to last (s): its
/// GPS is not fused before its checks have passed, 10 s after the first
/// fix, so a reset in that time ends its alignment rather than correcting
/// a flight.
pub const ALIGNMENT_WINDOW: f64 = 10.0;

/// The longest time from our estimate to the EKF2 row it is compared
/// with (s): two of the estimator's 10 ms steps. EKF2's rows past the end
/// of the stream, or in a gap of it, are not compared.
pub const MAX_PAIR_GAP: f64 = 0.02;

/// One compared time: ours and EKF2's.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pair {
    pub ours: Estimate,
    pub ekf2: Estimate,
}

/// The comparison: the pairs from `from` on, EKF2's height origin's
/// offset from ours, and the RMS differences.
#[derive(Clone, Debug, PartialEq)]
pub struct Comparison {
    pub pairs: Vec<Pair>,
    /// When the comparison starts (s).
    pub from: f64,
    /// EKF2's resets (s), those of its alignment included.
    pub resets: Vec<f64>,
    /// EKF2's down position minus ours, the median over the pairs (m):
    /// its height origin is the barometer reading it started on, ours the
    /// first fix; EKF2's heights are compared less it.
    pub height_offset: f64,
    /// RMS of roll, pitch, yaw (degrees).
    pub attitude: [f64; 3],
    /// RMS of each velocity axis, and of the vector (m/s).
    pub velocity: [f64; 4],
    /// RMS of the horizontal position (north, east, the vector) (m).
    pub horizontal: [f64; 3],
    /// RMS of the height less the offset (m).
    pub height: f64,
}

/// Compares `ours` (in time order) with EKF2's `rows`: each of EKF2's rows
/// from `skip` s after its start, or after the last reset of its alignment
/// if later, paired with our estimate at the latest time at or before its;
/// `None` without a pair.
pub fn compare(ours: &[Estimate], rows: &[Ekf2Row], skip: f64) -> Option<Comparison> {
    let t_start = start(rows)?;
    let resets = resets(rows);
    let aligned = resets
        .iter()
        .filter(|t| **t <= t_start + ALIGNMENT_WINDOW)
        .fold(f64::NEG_INFINITY, |a, t| a.max(*t));
    let from = (t_start + skip).max(aligned);
    let mut pairs = Vec::new();
    let mut k = 0;
    for r in rows.iter().filter(|r| r.est.t >= from) {
        while k + 1 < ours.len() && ours[k + 1].t <= r.est.t + 1e-9 {
            k += 1;
        }
        let Some(o) = ours
            .get(k)
            .filter(|o| o.t <= r.est.t + 1e-9 && r.est.t - o.t <= MAX_PAIR_GAP)
        else {
            continue;
        };
        pairs.push(Pair {
            ours: *o,
            ekf2: r.est,
        });
    }
    if pairs.is_empty() {
        return None;
    }
    let dz: Vec<f64> = pairs.iter().map(|p| p.ekf2.p[2] - p.ours.p[2]).collect();
    let height_offset = median(dz)?;
    let n = pairs.len() as f64;
    let rms =
        |f: &dyn Fn(&Pair) -> f64| (pairs.iter().map(|p| f(p).powi(2)).sum::<f64>() / n).sqrt();
    let attitude =
        [0, 1, 2].map(|i| rms(&|p| wrap_pi(p.ours.euler[i] - p.ekf2.euler[i])).to_degrees());
    let dv = |p: &Pair, i: usize| p.ours.v[i] - p.ekf2.v[i];
    let dp = |p: &Pair, i: usize| p.ours.p[i] - p.ekf2.p[i];
    let velocity = [
        rms(&|p| dv(p, 0)),
        rms(&|p| dv(p, 1)),
        rms(&|p| dv(p, 2)),
        rms(&|p| (dv(p, 0).powi(2) + dv(p, 1).powi(2) + dv(p, 2).powi(2)).sqrt()),
    ];
    let horizontal = [
        rms(&|p| dp(p, 0)),
        rms(&|p| dp(p, 1)),
        rms(&|p| dp(p, 0).hypot(dp(p, 1))),
    ];
    let height = rms(&|p| dp(p, 2) + height_offset);
    Some(Comparison {
        pairs,
        from,
        resets,
        height_offset,
        attitude,
        velocity,
        horizontal,
        height,
    })
}
