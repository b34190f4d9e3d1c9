//! The physical floor of the set-point RMSE: no controller can track a
//! step better than the thrust limit allows.
//!
//! The vehicle's acceleration is `f/m - g e3` with the thrust vector `f`
//! of magnitude at most `Fz_max` in any direction (the tilt turns it; the
//! attitude dynamics that take time to tilt are ignored, which keeps the
//! bounds below every real manoeuvre). Starting at rest at offset `D` from
//! the target, every position reachable at time t lies in the ball of
//! centre `-(t²/2) g e3` and radius `(t²/2) Fz_max/m` (the set of
//! `∫(t-s) a(s) ds` with `a` in a convex set `U` is `(t²/2) U`). So:
//!
//! - per axis, the error left at time t is at least `max(0, D_i - a_i t²/2)`
//!   with `a_i` the ball's reach along the axis (horizontal `Fz_max/m`, all
//!   the thrust tilted sideways; up `Fz_max/m - g`), which integrates to
//!   `RMSE_i ≥ √((8/15) D_i² √(2 D_i / a_i) / T)` ([`step_rmse_floor`]);
//! - jointly, the position error is at least `d(t) = max(0, |D + (t²/2) g
//!   e3| - (t²/2) Fz_max/m)`, the distance of the target from the reachable
//!   ball, so the position RMSE (norm over x, y, z) is at least
//!   `√(∫ d² dt / T)`: the thrust is shared between the axes that move at
//!   once, which the per-axis bounds let each axis have alone;
//! - no manoeuvre reaches the target before `d(t)` first vanishes.
//!
//! Next to the bounds, [`SetpointFloor::manoeuvre`] is a feasible
//! minimum-time manoeuvre (for the point-mass with instant tilt): along the
//! straight line, full acceleration then full braking with the largest
//! acceleration whose reverse the thrust also allows, rest to rest; its
//! RMSE is what an ideal controller flying it would score, above the bound.

use hsmc_core::params::VehicleParams;

/// Lower bound on the RMSE (m) over `duration` of a step of `distance`
/// (m) with the acceleration towards the target bounded by `accel`.
pub fn step_rmse_floor(distance: f64, accel: f64, duration: f64) -> f64 {
    let d = distance.abs();
    if d == 0.0 {
        return 0.0;
    }
    if accel <= 0.0 {
        return d;
    }
    let t0 = (2.0 * d / accel).sqrt();
    let integral = if t0 <= duration {
        8.0 / 15.0 * d * d * t0
    } else {
        // The target is not reached within the run: integrate up to T.
        let (a, t) = (accel, duration);
        d * d * t - d * a * t.powi(3) / 3.0 + a * a * t.powi(5) / 20.0
    };
    (integral / duration).sqrt()
}

/// The floors of a set-point step and a minimum-time manoeuvre that flies it.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SetpointFloor {
    /// Lower bound on the RMSE per axis [x, y, z] (m), each axis alone.
    pub axis: [f64; 3],
    /// Lower bound on the position RMSE (norm over x, y, z) with the thrust
    /// shared (m).
    pub position: f64,
    /// No manoeuvre reaches the target earlier (s).
    pub reach_time: f64,
    /// Duration of the straight-line minimum-time manoeuvre, rest to rest (s).
    pub manoeuvre_time: f64,
    /// RMSE per axis of that manoeuvre (m).
    pub manoeuvre_axis: [f64; 3],
    /// Its position RMSE (m).
    pub manoeuvre_position: f64,
}

/// Simpson's rule of `f` over `[0, end]`.
fn integrate(f: impl Fn(f64) -> f64, end: f64) -> f64 {
    const N: usize = 20_000;
    if end <= 0.0 {
        return 0.0;
    }
    let h = end / N as f64;
    let mut sum = f(0.0) + f(end);
    for i in 1..N {
        sum += f(i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 };
    }
    sum * h / 3.0
}

/// The floors of a step `step` (m, from rest) over `duration` (s).
pub fn setpoint_floor(v: &VehicleParams, step: [f64; 3], duration: f64) -> SetpointFloor {
    let top = v.fz_max / v.mass;
    let g = v.gravity;
    // Down, a flipped vehicle could add its thrust to gravity.
    let vertical = if step[2] >= 0.0 { top - g } else { top + g };
    let axis = [
        step_rmse_floor(step[0], top, duration),
        step_rmse_floor(step[1], top, duration),
        step_rmse_floor(step[2], vertical, duration),
    ];
    let norm = (step[0] * step[0] + step[1] * step[1] + step[2] * step[2]).sqrt();
    let gap = |t: f64| {
        let h = t * t / 2.0;
        let c = [step[0], step[1], step[2] + h * g];
        ((c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt() - h * top).max(0.0)
    };
    // d(t) = 0 where h² (A² - g²) - 2 g D_z h - |D|² = 0, h = t²/2.
    let k = top * top - g * g;
    let h = (g * step[2] + (g * g * step[2] * step[2] + k * norm * norm).sqrt()) / k;
    let reach_time = (2.0 * h).sqrt();
    let position = (integrate(|t| gap(t).powi(2), reach_time.min(duration)) / duration).sqrt();
    // Straight line: the largest s with s u and -s u both reachable, i.e.
    // |s u ± g e3| <= A: s² + 2 g s |u_z| + g² <= A².
    let uz = if norm > 0.0 {
        (step[2] / norm).abs()
    } else {
        0.0
    };
    let s = -g * uz + (g * g * uz * uz + k).sqrt();
    let manoeuvre_time = 2.0 * (norm / s).sqrt();
    let half = manoeuvre_time / 2.0;
    let left = |t: f64| {
        if t < half {
            norm - s * t * t / 2.0
        } else if t < manoeuvre_time {
            s * (manoeuvre_time - t).powi(2) / 2.0
        } else {
            0.0
        }
    };
    let manoeuvre_position =
        (integrate(|t| left(t).powi(2), manoeuvre_time.min(duration)) / duration).sqrt();
    let share = |i: usize| {
        if norm > 0.0 {
            step[i].abs() / norm
        } else {
            0.0
        }
    };
    SetpointFloor {
        axis,
        position,
        reach_time,
        manoeuvre_time,
        manoeuvre_axis: [0, 1, 2].map(|i| share(i) * manoeuvre_position),
        manoeuvre_position,
    }
}

/// The floors of the set point as `cfg` flies it (from its initial state,
/// over its duration, with its vehicle); None for other references.
pub fn configured_floor(
    cfg: &hsmc_sim::Config,
    reference: &hsmc_sim::user_reference::ReferenceSource,
) -> Option<SetpointFloor> {
    use hsmc_core::idx;
    use hsmc_core::reference::Scenario;
    if !matches!(
        reference,
        hsmc_sim::user_reference::ReferenceSource::Scenario(Scenario::Setpoint)
    ) {
        return None;
    }
    let x0 = &cfg.initial.state;
    let step = [12.0 - x0[idx::X], 12.0 - x0[idx::Y], 12.0 - x0[idx::Z]];
    let duration = hsmc_sim::runner::duration_of(cfg, reference);
    Some(setpoint_floor(&cfg.vehicle, step, duration))
}

/// The floors of the paper's set point ([12, 12, 12] m from the origin,
/// 15 s) for `v`.
pub fn papers_setpoint_floor(v: &VehicleParams) -> SetpointFloor {
    setpoint_floor(v, [12.0, 12.0, 12.0], 15.0)
}

/// The physical floor of the set point as a row under the comparison
/// table's columns (`hsmc_sim::output::markdown`): per-axis lower bounds of
/// the RMSE and, in the last column, the bound on the position RMSE. None
/// for other references.
pub fn floor_row(
    cfg: &hsmc_sim::Config,
    reference: &hsmc_sim::user_reference::ReferenceSource,
) -> Option<String> {
    let f = configured_floor(cfg, reference)?;
    Some(format!(
        "| physical floor (no controller can go below; docs/tuning.md) | {:.4} | {:.4} | {:.4} | - | - | - | - | - | position RMSE >= {:.4} m |",
        f.axis[0], f.axis[1], f.axis[2], f.position
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn floor_of_the_papers_set_point() {
        let v = VehicleParams::default();
        let f = papers_setpoint_floor(&v);
        // z: a = 50/1.96 - 9.81 = 15.70 m/s², T0 = 1.236 s,
        // sqrt(8/15 · 144 · 1.236 / 15) = 2.516 m.
        let az: f64 = 50.0 / 1.96 - 9.81;
        let want = (8.0 / 15.0 * 144.0 * (24.0 / az).sqrt() / 15.0).sqrt();
        assert!(
            (f.axis[2] - want).abs() < 1e-12 && (f.axis[2] - 2.516).abs() < 1e-3,
            "{:?}",
            f.axis
        );
        assert!(f.axis[0] == f.axis[1] && f.axis[0] < f.axis[2], "{f:?}");
        // The joint bound is at least the per-axis ones together (each
        // coordinate of the reachable ball obeys its axis's bound) and the
        // manoeuvre lies above it.
        let hypot = f.axis.iter().map(|x| x * x).sum::<f64>().sqrt();
        assert!(f.position >= hypot - 1e-9, "{} < {hypot}", f.position);
        assert!(f.manoeuvre_position > f.position && f.manoeuvre_time > f.reach_time);
        // The integral closes continuously when the target is just reached.
        let t0 = (2.0 * 12.0 / az).sqrt();
        let a = step_rmse_floor(12.0, az, t0);
        let b = step_rmse_floor(12.0, az, t0 * (1.0 - 1e-9));
        assert!((a - b).abs() < 1e-6);
    }

    /// Without gravity a step along one axis has the joint bound equal to
    /// that axis's closed form, the reach time √(2D/A) and the rest-to-rest
    /// bang-bang time 2√(D/A) with RMSE from its closed form.
    #[test]
    fn joint_floor_reduces_to_the_closed_forms() {
        let v = VehicleParams {
            gravity: 0.0,
            ..VehicleParams::default()
        };
        let (d, a, t) = (12.0, 50.0 / 1.96, 15.0);
        let f = setpoint_floor(&v, [d, 0.0, 0.0], t);
        assert!((f.position - f.axis[0]).abs() < 1e-9, "{f:?}");
        assert!((f.reach_time - (2.0 * d / a).sqrt()).abs() < 1e-12);
        assert!((f.manoeuvre_time - 2.0 * (d / a).sqrt()).abs() < 1e-12);
        // ∫ over each half: (D - a t²/2)² and (a t²/2)² from 0 to τ = √(D/a).
        let tau = (d / a).sqrt();
        let i = d * d * tau - d * a * tau.powi(3) / 3.0 + a * a * tau.powi(5) / 10.0;
        assert!((f.manoeuvre_position - (i / t).sqrt()).abs() < 1e-9);
        assert!((f.manoeuvre_axis[0] - f.manoeuvre_position).abs() < 1e-12);
        // With gravity, a step straight up: the joint bound is the z bound
        // with a = Fz_max/m - g, reached at √(2D/a).
        let v = VehicleParams::default();
        let f = setpoint_floor(&v, [0.0, 0.0, d], t);
        let az = v.fz_max / v.mass - v.gravity;
        assert!((f.position - f.axis[2]).abs() < 1e-9, "{f:?}");
        assert!((f.reach_time - (2.0 * d / az).sqrt()).abs() < 1e-12);
        assert!((f.manoeuvre_time - 2.0 * (d / az).sqrt()).abs() < 1e-12);
    }

    /// A step straight down: gravity helps (a flipped vehicle could add its
    /// thrust to it), so the z bound uses a = Fz_max/m + g and the target is
    /// reachable at √(2D/a); braking upwards is limited to Fz_max/m - g, so
    /// the rest-to-rest manoeuvre takes 2√(D/(Fz_max/m - g)) either way.
    #[test]
    fn a_downward_step_is_helped_by_gravity() {
        let v = VehicleParams::default();
        let (d, t) = (6.0, 15.0);
        let f = setpoint_floor(&v, [0.0, 0.0, -d], t);
        let down = v.fz_max / v.mass + v.gravity;
        let up = v.fz_max / v.mass - v.gravity;
        let t0 = (2.0 * d / down).sqrt();
        let closed = (8.0 / 15.0 * d * d * t0 / t).sqrt();
        assert!((f.axis[2] - closed).abs() < 1e-12, "{f:?}");
        assert!((f.position - closed).abs() < 1e-9, "{f:?}");
        assert!((f.reach_time - t0).abs() < 1e-12);
        assert!((f.manoeuvre_time - 2.0 * (d / up).sqrt()).abs() < 1e-12);
        let rise = setpoint_floor(&v, [0.0, 0.0, d], t);
        assert!(rise.axis[2] > f.axis[2] && rise.manoeuvre_time == f.manoeuvre_time);
    }

    /// No step, no floor: every figure is zero (not NaN from a 0/0 share).
    #[test]
    fn a_zero_step_has_a_zero_floor() {
        let f = setpoint_floor(&VehicleParams::default(), [0.0; 3], 15.0);
        assert_eq!(f.axis, [0.0; 3]);
        assert_eq!((f.position, f.manoeuvre_position), (0.0, 0.0));
        assert_eq!(f.manoeuvre_axis, [0.0; 3]);
    }

    /// The configured set point is flown from the initial state: the step is
    /// [12, 12, 12] m minus it.
    #[test]
    fn the_configured_floor_steps_from_the_initial_state() {
        use hsmc_core::reference::Scenario;
        use hsmc_sim::user_reference::ReferenceSource;
        let mut cfg = hsmc_sim::Config::default();
        cfg.initial.state[0] = 2.0;
        cfg.initial.state[1] = -1.0;
        cfg.initial.state[2] = 0.5;
        let src = ReferenceSource::Scenario(Scenario::Setpoint);
        let want = setpoint_floor(
            &cfg.vehicle,
            [10.0, 13.0, 11.5],
            hsmc_sim::runner::duration_of(&cfg, &src),
        );
        assert_eq!(configured_floor(&cfg, &src), Some(want));
        let square = ReferenceSource::Scenario(Scenario::Square);
        assert_eq!(configured_floor(&cfg, &square), None);
    }

    /// Every controller, with the paper's and the tuned gains, stays above
    /// the floor on the set point (a floor a controller beat would be wrong).
    #[test]
    fn no_run_beats_the_floor() {
        use hsmc_core::controllers::ControllerKind;
        use hsmc_core::reference::Scenario;
        use hsmc_sim::runner::run;
        use hsmc_sim::user_reference::ReferenceSource;
        let tuned = crate::tuned::TUNED_TOML;
        for cfg in [
            hsmc_sim::Config::default(),
            hsmc_sim::Config::default()
                .overlay_toml(tuned, "tuned.toml")
                .unwrap(),
        ] {
            let f = papers_setpoint_floor(&cfg.vehicle);
            for kind in ControllerKind::defaults(false) {
                let r = run(
                    &cfg,
                    &ReferenceSource::Scenario(Scenario::Setpoint),
                    kind,
                    100,
                )
                .unwrap();
                let m = r.metrics.unwrap();
                let rmse = [m.x.rmse, m.y.rmse, m.z.rmse];
                for (a, r) in rmse.into_iter().enumerate() {
                    assert!(
                        r > f.axis[a],
                        "{kind:?} axis {a}: {r} below the floor {}",
                        f.axis[a]
                    );
                }
                let p = rmse.iter().map(|x| x * x).sum::<f64>().sqrt();
                assert!(p > f.position, "{kind:?}: {p} below {}", f.position);
            }
        }
    }
}
