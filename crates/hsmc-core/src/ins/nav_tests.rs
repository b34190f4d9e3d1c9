//! The strapdown's arithmetic against closed forms: the quaternion
//! helpers and the down-sampler's combined sample.

use super::downsample::Downsampler;
use super::value_tests::sample;
use super::*;
use crate::quat::quat_exp;
use crate::quat::rotation;
use approx::assert_relative_eq;

/// Samples of a constant rate and specific force combined over 10 ms: out
/// after the fifth 2 ms sample (not before), the rate unchanged, and the
/// mean specific force the one whose rotation by the mid-period attitude
/// gives the velocity change ∫ R(t) f dt, integrated here finely.
#[test]
fn the_down_sampler_combines_a_constant_turn_exactly() {
    let w = Vector3::new(0.3, -0.2, 0.5);
    let f = Vector3::new(0.1, 0.2, 9.8);
    let mut d = Downsampler::new(0.01);
    for k in 1..=4 {
        assert!(d
            .add(&sample(k as f64 * 0.002, w.into(), f.into()), 0.002)
            .is_none());
        assert_eq!(d.pending().len(), k);
    }
    let (s, dt) = d.add(&sample(0.01, w.into(), f.into()), 0.002).unwrap();
    assert_relative_eq!(dt, 0.01, epsilon = 1e-15);
    assert_eq!(s.t, 0.01);
    assert_relative_eq!(Vector3::from(s.gyro), w, epsilon = 1e-12);
    let n = 100_000;
    let h = 0.01 / n as f64;
    let dv: Vector3<f64> = (0..n)
        .map(|k| rotation(&quat_exp(&(w * ((k as f64 + 0.5) * h)))) * f * h)
        .sum();
    let mid = rotation(&quat_exp(&(w * 0.005)));
    let got = mid * Vector3::from(s.accel) * 0.01;
    // Each sample's force at its own mid attitude (the midpoint rule the
    // samples allow), to rounding; the exact integral to the midpoint
    // rule's error, T (ω dt)² |f| / 24 ≈ 6e-9 here.
    let midpoints: Vector3<f64> = (0..5)
        .map(|k| rotation(&quat_exp(&(w * ((k as f64 + 0.5) * 0.002)))) * f * 0.002)
        .sum();
    assert_relative_eq!(got, midpoints, epsilon = 1e-15);
    assert_relative_eq!(got, dv, epsilon = 6e-9);
    assert!(d.pending().is_empty());
    // A period of one sample gives it unchanged.
    let mut one = Downsampler::new(0.0);
    let x = sample(0.002, w.into(), f.into());
    assert_eq!(one.add(&x, 0.002), Some((x, 0.002)));
}

/// The quaternion helpers against their closed forms: Exp(r) =
/// (cos ½θ, sin ½θ r/θ) on both sides of the small-angle series' switch,
/// the conjugate inverting, and angles wrapped to (−π, π].
#[test]
fn quaternion_helpers_match_their_closed_forms() {
    use crate::quat::{quat_conj, quat_mul, wrap_pi};
    for r in [
        Vector3::<f64>::new(0.004, -0.003, 0.005),
        Vector3::new(0.006, 0.007, -0.002),
        Vector3::new(0.3, -1.2, 0.8),
    ] {
        let th: f64 = r.norm();
        let (s, c) = (0.5 * th).sin_cos();
        let want = [c, s * r.x / th, s * r.y / th, s * r.z / th];
        let got = quat_exp(&r);
        for i in 0..4 {
            assert_relative_eq!(got[i], want[i], epsilon = 1e-16);
        }
        assert_eq!(quat_conj(&got), [got[0], -got[1], -got[2], -got[3]]);
        let one = quat_mul(&got, &quat_conj(&got));
        assert_relative_eq!(one[0], 1.0, epsilon = 1e-15);
        assert!(one[1..].iter().all(|v| v.abs() < 1e-16), "{one:?}");
    }
    use core::f64::consts::PI;
    for (a, want) in [
        (0.5, 0.5),
        (1.5 * PI, -0.5 * PI),
        (-1.5 * PI, 0.5 * PI),
        (PI, PI),
        (-PI, PI),
        (7.0, 7.0 - 2.0 * PI),
        (-20.0, -20.0 + 6.0 * PI),
    ] {
        assert_relative_eq!(wrap_pi(a), want, epsilon = 1e-12);
    }
}
