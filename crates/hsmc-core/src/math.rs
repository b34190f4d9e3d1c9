//! Scalar helpers over [`Real`]. Trigonometry goes through `libm` so the
//! crate stays `no_std` and results are bit-identical across platforms;
//! branches on values go through [`select`].

use crate::real::{clamp, select, Real};

#[inline]
pub fn sin<T: Real>(x: T) -> T {
    x.sin()
}
#[inline]
pub fn cos<T: Real>(x: T) -> T {
    x.cos()
}
/// `(sin x, cos x)` with one argument reduction.
#[inline]
pub fn sin_cos<T: Real>(x: T) -> (T, T) {
    x.sin_cos()
}
#[inline]
pub fn sqrt<T: Real>(x: T) -> T {
    x.sqrt()
}

/// Boundary-layer saturation of the paper: `sat(s) = clamp(s, -1, 1)`.
#[inline]
pub fn sat<T: Real>(s: T) -> T {
    clamp(s, -T::one(), T::one())
}

/// Signum with `sign(0) = 0` (as MATLAB's `sign`, used by the SO-SMC baseline).
#[inline]
pub fn sign<T: Real>(s: T) -> T {
    let zero = T::zero();
    select(s.simd_gt(zero), T::one, || {
        select(s.simd_lt(zero), || -T::one(), || zero)
    })
}

/// Wraps an angle difference into `[-pi, pi)`.
#[inline]
pub fn wrap_angle<T: Real>(a: T) -> T {
    wrap_half_period(a, core::f64::consts::PI)
}

/// `a` moved by whole periods `2 half` into `[-half, half)` (radians with
/// `half = π`, degrees with `half = 180`).
#[inline]
pub fn wrap_half_period<T: Real>(a: T, half: f64) -> T {
    let h = T::lit(half);
    let inside = a.simd_ge(-h) & a.simd_lt(h);
    // The usual case, without fmod in every lane of a lane type.
    if T::all_lanes(inside) {
        return a;
    }
    select(
        inside,
        || a,
        || {
            let w = (a + h).fmod(T::lit(2.0 * half));
            select(w.simd_lt(T::zero()), || w + h, || w - h)
        },
    )
}

/// acos as `atan2(√(1−x²), x)`: the core's float type has `asin` and
/// `atan2` but no `acos`.
#[inline]
pub fn acos<T: Real>(x: T) -> T {
    (T::one() - x * x).max(T::zero()).sqrt().atan2(x)
}

/// Whether every value is finite, without a branch per value: `x * 0` is 0
/// for a finite x and NaN for NaN or ±inf, and a NaN survives the sum
/// (four independent sums, so the loop vectorizes). For lanes: all lanes.
#[inline(always)]
pub fn all_finite<T: Real>(v: &[T]) -> bool {
    let zero = T::zero();
    let mut acc = [zero; 4];
    let chunks = v.chunks_exact(4);
    let rest = chunks.remainder();
    for c in chunks {
        for i in 0..4 {
            acc[i] += c[i] * zero;
        }
    }
    let mut s = (acc[0] + acc[1]) + (acc[2] + acc[3]);
    for &x in rest {
        s += x * zero;
    }
    T::all_lanes(s.simd_eq(zero))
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
