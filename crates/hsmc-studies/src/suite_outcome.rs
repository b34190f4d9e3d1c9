//! How a run of the fault suite fared against the fault-free run of the
//! same seed: held, degraded, lost or diverged, and the thresholds that
//! decide it.

use hsmc_sim::montecarlo::RunSummary;
use serde::Serialize;

/// Held: position RMSE at most this factor of the fault-free run's plus
/// [`HELD_SLACK`], and the final position error at most this factor of the
/// fault-free one plus [`HELD_FINAL_SLACK`]. The final error matters because
/// the set-point RMSE is dominated by the 12 m step: a 0.2 m steady offset
/// moves it by under 1 %.
pub const HELD_FACTOR: f64 = 1.2;
/// Absolute slack of the held RMSE test (m): below a centimetre the factor
/// would judge noise.
pub const HELD_SLACK: f64 = 0.01;
/// Absolute slack of the held final-error test (m).
pub const HELD_FINAL_SLACK: f64 = 0.05;
/// Degraded: position RMSE at most this factor plus [`LOST_SLACK`] and the
/// final error at most [`LOST_FINAL`]; beyond either the run is lost.
pub const LOST_FACTOR: f64 = 3.0;
pub const LOST_SLACK: f64 = 0.1;
/// Final position error (m) beyond which a run is lost.
pub const LOST_FINAL: f64 = 1.0;

/// How a run fared against its fault-free run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Outcome {
    Held,
    Degraded,
    Lost,
    Diverged,
}

/// Position RMSE (m) of a run: the norm over x, y, z.
pub fn position_rmse(r: &RunSummary) -> f64 {
    (r.rmse_x * r.rmse_x + r.rmse_y * r.rmse_y + r.rmse_z * r.rmse_z).sqrt()
}

/// Position error (m) at the last step.
pub fn final_error(r: &RunSummary) -> f64 {
    (r.final_x * r.final_x + r.final_y * r.final_y + r.final_z * r.final_z).sqrt()
}

pub fn classify(run: &RunSummary, baseline: &RunSummary) -> Outcome {
    if run.diverged {
        return Outcome::Diverged;
    }
    let (e, b) = (position_rmse(run), position_rmse(baseline));
    let (f, fb) = (final_error(run), final_error(baseline));
    if !e.is_finite() || !f.is_finite() {
        Outcome::Diverged
    } else if e <= HELD_FACTOR * b + HELD_SLACK && f <= HELD_FACTOR * fb + HELD_FINAL_SLACK {
        Outcome::Held
    } else if e <= LOST_FACTOR * b + LOST_SLACK && f <= LOST_FINAL {
        Outcome::Degraded
    } else {
        Outcome::Lost
    }
}
