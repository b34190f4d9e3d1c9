//! Rotor mixer of paper-model.md §2 in both directions, and the actuator
//! stage that applies the paper's Fz limit and optional rotor-speed limits.

use crate::math::sqrt;
use crate::params::{Desaturation, RotorLayout, RotorParams, VehicleParams, X_DIAG};
use crate::real::{clamp, select, Real};
use crate::Input;

/// Wrench `[Fz, C1, C2, C3] = M [w1², w2², w3², w4²]` of the rotors'
/// layout: the paper's "+" mixer (paper-model.md §2), or the X layout of
/// [`RotorLayout::X`] (`C = Σ r_i × T_i e_z + Σ d_i k_m ω_i² e_z`).
#[inline]
pub fn wrench_from_rotor_squares<T: Real>(r: &RotorParams<T>, w2: &[T; 4]) -> Input<T> {
    let sum = r.kt * (w2[0] + w2[1] + w2[2] + w2[3]);
    match r.layout {
        RotorLayout::Plus => {
            let lk = r.arm * r.kt;
            Input::new(
                sum,
                lk * (w2[3] - w2[1]),
                lk * (w2[2] - w2[0]),
                r.kd * (-w2[0] + w2[1] - w2[2] + w2[3]),
            )
        }
        RotorLayout::X => {
            let lk = r.arm * T::lit(X_DIAG) * r.kt;
            Input::new(
                sum,
                lk * (w2[0] - w2[1] - w2[2] + w2[3]),
                lk * (-w2[0] - w2[1] + w2[2] + w2[3]),
                r.kd * (w2[0] - w2[1] + w2[2] - w2[3]),
            )
        }
    }
}

/// Inverse mixer `[w1², .., w4²] = M⁻¹ [Fz, C1, C2, C3]`, solved in closed form.
/// Entries can be negative when the wrench is not producible.
#[inline]
pub fn rotor_squares_from_wrench<T: Real>(r: &RotorParams<T>, u: &Input<T>) -> [T; 4] {
    let sum = u[0] / r.kt; // w1²+w2²+w3²+w4²
    match r.layout {
        RotorLayout::Plus => {
            let lk = r.arm * r.kt;
            let diff = u[3] / r.kd; // (w2²+w4²) - (w1²+w3²)
            let half = T::lit(0.5);
            let even = half * (sum + diff); // w2² + w4²
            let odd = half * (sum - diff); // w1² + w3²
            [
                half * (odd - u[2] / lk),
                half * (even - u[1] / lk),
                half * (odd + u[2] / lk),
                half * (even + u[1] / lk),
            ]
        }
        RotorLayout::X => {
            // The X allocation's rows are orthogonal (a Hadamard matrix):
            // each w² is a quarter of a signed sum.
            let lk = r.arm * T::lit(X_DIAG) * r.kt;
            let roll = u[1] / lk; // w1² - w2² - w3² + w4²
            let pitch = -u[2] / lk; // w1² + w2² - w3² - w4²
            let yaw = u[3] / r.kd; // w1² - w2² + w3² - w4²
            let q = T::lit(0.25);
            [
                q * (sum + roll + pitch + yaw),
                q * (sum - roll + pitch - yaw),
                q * (sum - roll - pitch + yaw),
                q * (sum + roll - pitch - yaw),
            ]
        }
    }
}

/// The rotor speed squares of `u` with its yaw torque moved towards the
/// range where every square lies in `[lo, hi]` (to zero if there is none):
/// in both layouts the yaw torque enters each square as `±C3 / (4 k_m)`.
fn yaw_within_limits<T: Real>(r: &RotorParams<T>, u: &Input<T>, lo: T, hi: T) -> [T; 4] {
    let mut no_yaw = *u;
    no_yaw[3] = T::zero();
    let base = rotor_squares_from_wrench(r, &no_yaw);
    let signs: [f64; 4] = match r.layout {
        RotorLayout::Plus => [-1.0, 1.0, -1.0, 1.0],
        RotorLayout::X => [1.0, -1.0, 1.0, -1.0],
    };
    let (mut y_lo, mut y_hi) = (T::lit(f64::NEG_INFINITY), T::lit(f64::INFINITY));
    for i in 0..4 {
        let (a, b) = if signs[i] > 0.0 {
            (lo - base[i], hi - base[i])
        } else {
            (base[i] - hi, base[i] - lo)
        };
        y_lo = y_lo.max(a);
        y_hi = y_hi.min(b);
    }
    let y = u[3] / (T::lit(4.0) * r.kd);
    let feasible = y_lo.simd_le(y_hi);
    let y = select(feasible, || y.max(y_lo).min(y_hi), T::zero);
    core::array::from_fn(|i| base[i] + T::lit(signs[i]) * y)
}

/// What the actuators actually apply for one control period.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ActuatorOutput<T: Real = f64> {
    /// Applied wrench [Fz, C1, C2, C3].
    pub u: Input<T>,
    /// Rotor speeds (rad/s) implied by the applied wrench; a negative value
    /// means a negative w² was required (not physically producible).
    pub w: [T; 4],
    /// The Fz command was outside `[fz_min, fz_max]` and was clamped.
    pub thrust_clamped: T::SimdBool,
    /// Some implied rotor speed lies outside `[w_min, w_max]` (clamped when
    /// rotor limits are on, only flagged otherwise).
    pub rotor_saturated: T::SimdBool,
}

/// Applies the actuator limits to a command: Fz is clamped to the vehicle's
/// range; with `rotors.limits` the rotor speeds are clamped (the yaw torque
/// reduced first with `rotors.desaturation = "yaw-first"`) and the wrench
/// recomputed from them.
///
/// ```
/// use hsmc_core::mixer::apply_actuators;
/// use hsmc_core::params::{RotorParams, VehicleParams};
/// use hsmc_core::Input;
/// let (v, r) = (VehicleParams::default(), RotorParams::default());
/// let out = apply_actuators(&v, &r, &Input::new(80.0, 0.0, 0.0, 0.0));
/// assert!(out.thrust_clamped && out.u[0] == v.fz_max); // Fz <= 50 N
/// ```
#[inline(always)]
pub fn apply_actuators<T: Real>(
    v: &VehicleParams<T>,
    r: &RotorParams<T>,
    cmd: &Input<T>,
) -> ActuatorOutput<T> {
    let mut u = *cmd;
    let fz = v.clamp_thrust(u[0]);
    let thrust_clamped = fz.simd_ne(u[0]);
    u[0] = fz;
    let mut w2 = rotor_squares_from_wrench(r, &u);
    let (lo, hi) = (r.w_min * r.w_min, r.w_max * r.w_max);
    let outside = |s: T| s.simd_lt(lo) | s.simd_gt(hi);
    let rotor_saturated = outside(w2[0]) | outside(w2[1]) | outside(w2[2]) | outside(w2[3]);
    if r.limits && T::any_lane(rotor_saturated) {
        if r.desaturation == Desaturation::YawFirst {
            let given_up = yaw_within_limits(r, &u, lo, hi);
            w2 = core::array::from_fn(|i| select(rotor_saturated, || given_up[i], || w2[i]));
        }
        // Inside the limits the clamp changes nothing; the wrench is
        // recomputed only where a rotor saturated (lane by lane).
        w2 = w2.map(|s| clamp(s, lo, hi));
        let clamped = wrench_from_rotor_squares(r, &w2);
        for i in 0..4 {
            u[i] = select(rotor_saturated, || clamped[i], || u[i]);
        }
    }
    // sqrt(s) or -sqrt(-s): one square root per lane, of a non-negative
    // argument (a lane type evaluates both branches of a select).
    let w = w2.map(|s| {
        let pos = s.simd_ge(T::zero());
        let root = sqrt(select(pos, || s, || -s));
        select(pos, || root, || -root)
    });
    ActuatorOutput {
        u,
        w,
        thrust_clamped,
        rotor_saturated,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use proptest::prelude::*;

    proptest! {
        #[test]
        fn mixer_round_trip(fz in 0.0..50.0f64, c1 in -0.05..0.05f64, c2 in -0.05..0.05f64, c3 in -0.01..0.01f64) {
            let r = RotorParams::default();
            let u = Input::new(fz, c1, c2, c3);
            let back = wrench_from_rotor_squares(&r, &rotor_squares_from_wrench(&r, &u));
            for i in 0..4 {
                prop_assert!((back[i] - u[i]).abs() <= 1e-9 * (1.0 + u[i].abs()));
            }
        }
    }

    /// The forward "+" mixer against hand-computed wrenches: rotors 2 and 4
    /// roll (C1 = l kt (w4² - w2²)), 1 and 3 pitch (C2 = l kt (w3² - w1²)),
    /// 2 and 4 spin against 1 and 3 (C3 = kd (-w1² + w2² - w3² + w4²)).
    #[test]
    fn forward_mixer_matches_hand_computed_wrenches() {
        let r = RotorParams::default();
        let (kt, kd, lk) = (8.54858e-6, 0.016 * 8.54858e-6, 0.246 * 8.54858e-6);
        let cases: [([f64; 4], [f64; 4]); 3] = [
            (
                [1e5, 2e5, 3e5, 4e5],
                [kt * 1e6, lk * 2e5, lk * 2e5, kd * 2e5],
            ),
            ([0.0, 0.0, 0.0, 5e5], [kt * 5e5, lk * 5e5, 0.0, kd * 5e5]),
            (
                [4e5, 1e5, 0.0, 0.0],
                [kt * 5e5, -lk * 1e5, -lk * 4e5, -kd * 3e5],
            ),
        ];
        for (w2, want) in cases {
            let u = wrench_from_rotor_squares(&r, &w2);
            for i in 0..4 {
                assert_relative_eq!(u[i], want[i], max_relative = 1e-12);
            }
            let back = rotor_squares_from_wrench(&r, &u);
            for i in 0..4 {
                assert!((back[i] - w2[i]).abs() < 1e-6, "{w2:?} -> {back:?}");
            }
        }
    }

    #[test]
    fn hover_needs_equal_rotor_speeds() {
        let (v, r) = (VehicleParams::default(), RotorParams::default());
        let out = apply_actuators(&v, &r, &Input::new(v.hover_thrust(), 0.0, 0.0, 0.0));
        let w_hover = (v.hover_thrust() / (4.0 * r.kt)).sqrt();
        for w in out.w {
            assert_relative_eq!(w, w_hover, epsilon = 1e-9);
        }
        assert!(!out.rotor_saturated && !out.thrust_clamped);
    }

    #[test]
    fn limits_clamp_and_are_visible() {
        let v = VehicleParams::default();
        let mut r = RotorParams::default();
        // 45 N needs ~1147 rad/s per rotor: above w_max = 1000.
        let cmd = Input::new(45.0, 0.0, 0.0, 0.0);
        let free = apply_actuators(&v, &r, &cmd);
        assert!(free.rotor_saturated);
        assert_relative_eq!(free.u[0], 45.0);
        r.limits = true;
        let lim = apply_actuators(&v, &r, &cmd);
        assert!(lim.rotor_saturated);
        assert_relative_eq!(lim.u[0], 4.0 * r.kt * r.w_max * r.w_max, epsilon = 1e-9);
        assert!(lim.w.iter().all(|&w| w <= r.w_max + 1e-9));
        let clamped = apply_actuators(&v, &r, &Input::new(80.0, 0.0, 0.0, 0.0));
        assert!(clamped.thrust_clamped);
    }

    /// Yaw-first desaturation against a brute-force oracle: for commands
    /// in both layouts that saturate, with a lower speed limit that binds,
    /// the applied yaw term is the commanded one moved into the interval
    /// where every square lies in [w_min², w_max²] (found by scanning), or
    /// zero where that interval is empty; roll, pitch and thrust are kept
    /// before the clamp.
    #[test]
    fn yaw_first_keeps_the_feasible_yaw_closest_to_the_command() {
        for layout in [RotorLayout::Plus, RotorLayout::X] {
            let r = RotorParams {
                limits: true,
                w_min: 300.0,
                desaturation: Desaturation::YawFirst,
                layout,
                ..RotorParams::default()
            };
            let (lo, hi) = (r.w_min * r.w_min, r.w_max * r.w_max);
            let mut checked = 0;
            for (fz, c1, c2, c3) in [
                (10.0, 0.0, 0.0, 0.2),
                (10.0, 0.0, 0.0, -0.2),
                (4.0, 0.3, 0.0, 0.15),
                (30.0, -0.2, 0.4, -0.3),
                (25.0, 0.1, -0.1, 0.5),
                (5.0, 0.05, 0.05, -0.4),
                (33.0, 0.0, 0.0, 0.3),
            ] {
                let u = Input::new(fz, c1, c2, c3);
                let got = yaw_within_limits(&r, &u, lo, hi);
                let mut no_yaw = u;
                no_yaw[3] = 0.0;
                let base = rotor_squares_from_wrench(&r, &no_yaw);
                let with = |y: f64| -> [f64; 4] {
                    let mut v = u;
                    v[3] = y;
                    rotor_squares_from_wrench(&r, &v)
                };
                let inside = |y: f64| with(y).iter().all(|s| *s >= lo - 1e-6 && *s <= hi + 1e-6);
                // The feasible yaw torques, by a scan of 200001 points.
                let span = 2.0;
                let (first, last) = (0..=200_000)
                    .map(|k| -span + 2.0 * span * k as f64 / 200_000.0)
                    .filter(|y| inside(*y))
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), y| {
                        (a.min(y), b.max(y))
                    });
                let any = first <= last;
                let want = if any { c3.clamp(first, last) } else { 0.0 };
                let y_got = wrench_from_rotor_squares(&r, &got)[3];
                assert!(
                    (y_got - want).abs() <= 2.0 * 2.0 * span / 200_000.0,
                    "{layout:?} {u:?}: yaw {y_got}, oracle {want}"
                );
                let kept = wrench_from_rotor_squares(&r, &got);
                let b = wrench_from_rotor_squares(&r, &base);
                for i in 0..3 {
                    assert!((kept[i] - b[i]).abs() <= 1e-9 * (1.0 + b[i].abs()));
                }
                checked += usize::from(any && want != c3);
            }
            // Some commands moved to an end of a non-empty interval.
            assert!(
                checked >= 3,
                "{layout:?}: only {checked} commands desaturated"
            );
        }
    }

    /// The saturation flag is set whichever rotors leave their range, one,
    /// two or all four; a command that needs a negative square reports a
    /// negative speed of that magnitude (limits off).
    #[test]
    fn saturation_is_flagged_for_any_number_of_rotors() {
        let v = VehicleParams::default();
        let r = RotorParams::default();
        let hi = r.w_max * r.w_max;
        let hover = v.hover_thrust();
        // Pitch: rotors 1 and 3 of the "+" differ by C2/(2 l kt).
        let lk = r.arm * r.kt;
        for (u, outside) in [
            (Input::new(hover, 0.0, 0.0, 0.0), 0),
            (Input::new(hover, 0.0, 2.0 * lk * (hi + 1e4), 0.0), 2),
            (Input::new(45.0, 0.0, 0.0, 0.0), 4),
        ] {
            let w2 = rotor_squares_from_wrench(&r, &u);
            let n = w2
                .iter()
                .filter(|s| **s > hi || **s < r.w_min * r.w_min)
                .count();
            assert_eq!(n, outside, "{u:?}: {w2:?}");
            assert_eq!(
                apply_actuators(&v, &r, &u).rotor_saturated,
                outside > 0,
                "{u:?}"
            );
        }
        // One rotor alone past the top, and every pair of two.
        for i in 0..4 {
            for j in i..4 {
                let mut w2 = [1e5; 4];
                w2[i] = hi + 1e3;
                w2[j] = hi + 1e3;
                let u = wrench_from_rotor_squares(&r, &w2);
                assert!(
                    apply_actuators(&v, &r, &u).rotor_saturated,
                    "rotors {i} and {j}"
                );
            }
        }
        // A negative square: its speed is -sqrt(-s).
        let out = apply_actuators(&v, &r, &Input::new(5.0, 0.0, 1.0, 0.0));
        let w2 = rotor_squares_from_wrench(&r, &Input::new(5.0, 0.0, 1.0, 0.0));
        let neg = (0..4).find(|i| w2[*i] < 0.0).expect("a negative square");
        assert_relative_eq!(out.w[neg], -(-w2[neg]).sqrt(), max_relative = 1e-12);
        assert!(out.rotor_saturated);
    }
}
