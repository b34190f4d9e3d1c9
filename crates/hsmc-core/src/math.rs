//! Scalar helpers. Trigonometry goes through `libm` so the crate stays
//! `no_std` and results are bit-identical across platforms.

#[inline]
pub fn sin(x: f64) -> f64 {
    libm::sin(x)
}
#[inline]
pub fn cos(x: f64) -> f64 {
    libm::cos(x)
}
/// `(sin x, cos x)` with one argument reduction.
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    libm::sincos(x)
}
#[inline]
pub fn sqrt(x: f64) -> f64 {
    libm::sqrt(x)
}

/// Boundary-layer saturation of the paper: `sat(s) = clamp(s, -1, 1)`.
#[inline]
pub fn sat(s: f64) -> f64 {
    s.clamp(-1.0, 1.0)
}

/// Signum with `sign(0) = 0` (as MATLAB's `sign`, used by the SO-SMC baseline).
#[inline]
pub fn sign(s: f64) -> f64 {
    if s > 0.0 {
        1.0
    } else if s < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// Wraps an angle difference into `[-pi, pi)`.
#[inline]
pub fn wrap_angle(a: f64) -> f64 {
    use core::f64::consts::PI;
    if (-PI..PI).contains(&a) {
        return a;
    }
    let w = libm::fmod(a + PI, 2.0 * PI);
    if w < 0.0 {
        w + PI
    } else {
        w - PI
    }
}

/// Whether every value is finite, without a branch per value: `x * 0` is 0
/// for a finite x and NaN for NaN or ±inf, and a NaN survives the sum
/// (four independent sums, so the loop vectorizes).
#[inline(always)]
pub fn all_finite(v: &[f64]) -> bool {
    let mut acc = [0.0f64; 4];
    let chunks = v.chunks_exact(4);
    let rest = chunks.remainder();
    for c in chunks {
        for i in 0..4 {
            acc[i] += c[i] * 0.0;
        }
    }
    let mut s = (acc[0] + acc[1]) + (acc[2] + acc[3]);
    for &x in rest {
        s += x * 0.0;
    }
    s == 0.0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn all_finite_spots_every_kind_of_non_finite_value() {
        assert!(all_finite(&[0.0, -1e308, 1e308, 1e308, 5.0]));
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            for i in 0..4 {
                let mut v = [1.0, 1e308, -2.0, 3.0];
                v[i] = bad;
                assert!(!all_finite(&v), "{bad} at {i}");
            }
        }
    }

    #[test]
    fn wrap_angle_maps_into_half_open_interval() {
        use core::f64::consts::PI;
        for &(a, want) in &[
            (0.0, 0.0),
            (3.0 * PI, -PI),
            (-0.5, -0.5),
            (2.0 * PI + 0.1, 0.1),
        ] {
            assert!((wrap_angle(a) - want).abs() < 1e-12, "wrap({a})");
        }
    }

    /// Just past ±pi (a yaw error after a turn): wrapped by one period.
    #[test]
    fn wrap_angle_just_past_pi() {
        use core::f64::consts::PI;
        for &(a, want) in &[(3.5, 3.5 - 2.0 * PI), (-3.5, 2.0 * PI - 3.5), (PI, -PI)] {
            assert!(
                (wrap_angle(a) - want).abs() < 1e-12,
                "wrap({a}) = {}",
                wrap_angle(a)
            );
        }
    }

    #[test]
    fn sat_and_sign() {
        assert_eq!(sat(3.0), 1.0);
        assert_eq!(sat(-0.25), -0.25);
        assert_eq!(sign(-2.0), -1.0);
        assert_eq!(sign(0.0), 0.0);
    }
}
