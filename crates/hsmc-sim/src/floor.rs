//! The physical floor of the set-point RMSE: no controller can track a
//! step better than the thrust limit allows.
//!
//! Starting at rest a distance D from the target, with the acceleration
//! along the axis bounded by `a`, the distance left at time t is at least
//! `max(0, D - a t² / 2)` (full acceleration towards the target, without
//! even braking, is the fastest any trajectory can close it). So for every
//! feasible trajectory `∫₀ᵀ e² dt ≥ ∫₀^{T₀} (D - a t²/2)² dt = (8/15) D² T₀`
//! with `T₀ = √(2D/a)` (for `T₀ ≤ T`), and `RMSE ≥ √((8/15) D² T₀ / T)`.
//! The bound on `a` per axis alone (each axis may have all the thrust):
//! up `Fz_max/m - g`, down `g - Fz_min/m`, horizontal `√((Fz_max/m)² - g²)`
//! (the thrust tilted just enough to hold the altitude). It ignores the
//! attitude dynamics (the tilt takes time), the sharing of the thrust
//! between axes and the sampling, so the true floor is higher.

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

/// Per-axis RMSE floors [x, y, z] (m) of a step `step` (m) from rest.
pub fn setpoint_floor(v: &VehicleParams, step: [f64; 3], duration: f64) -> [f64; 3] {
    let top = v.fz_max / v.mass;
    let g = v.gravity;
    let horizontal = (top * top - g * g).max(0.0).sqrt();
    let vertical = if step[2] >= 0.0 {
        top - g
    } else {
        g - v.fz_min / v.mass
    };
    [
        step_rmse_floor(step[0], horizontal, duration),
        step_rmse_floor(step[1], horizontal, duration),
        step_rmse_floor(step[2], vertical, duration),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn floor_of_the_papers_set_point() {
        let v = VehicleParams::default();
        let f = setpoint_floor(&v, [12.0, 12.0, 12.0], 15.0);
        // z: a = 50/1.96 - 9.81 = 15.70 m/s², T0 = 1.236 s,
        // sqrt(8/15 · 144 · 1.236 / 15) = 2.516 m.
        let az: f64 = 50.0 / 1.96 - 9.81;
        let want = (8.0 / 15.0 * 144.0 * (24.0 / az).sqrt() / 15.0).sqrt();
        assert!(
            (f[2] - want).abs() < 1e-12 && (f[2] - 2.516).abs() < 1e-3,
            "{}",
            f[2]
        );
        assert!(f[0] == f[1] && f[0] < f[2], "{f:?}");
        // The integral closes continuously when the target is just reached.
        let t0 = (2.0 * 12.0 / az).sqrt();
        let a = step_rmse_floor(12.0, az, t0);
        let b = step_rmse_floor(12.0, az, t0 * (1.0 - 1e-9));
        assert!((a - b).abs() < 1e-6);
    }

    /// Every controller, with the paper's and the tuned gains, stays above
    /// the floor on the set point (a floor a controller beat would be wrong).
    #[test]
    fn no_run_beats_the_floor() {
        use crate::runner::run;
        use crate::user_reference::ReferenceSource;
        use hsmc_core::controllers::ControllerKind;
        use hsmc_core::reference::Scenario;
        let tuned = include_str!("../../../configs/tuned.toml");
        for cfg in [
            crate::Config::default(),
            crate::Config::default()
                .overlay_toml(tuned, "tuned.toml")
                .unwrap(),
        ] {
            let f = setpoint_floor(&cfg.vehicle, [12.0, 12.0, 12.0], 15.0);
            for kind in ControllerKind::ALL {
                let r = run(
                    &cfg,
                    &ReferenceSource::Scenario(Scenario::Setpoint),
                    kind,
                    100,
                )
                .unwrap();
                let m = r.metrics.unwrap();
                for (a, rmse) in [m.x.rmse, m.y.rmse, m.z.rmse].into_iter().enumerate() {
                    assert!(
                        rmse > f[a],
                        "{kind:?} axis {a}: {rmse} below the floor {}",
                        f[a]
                    );
                }
            }
        }
    }
}
