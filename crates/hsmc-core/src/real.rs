//! The float type of the core: `f64` (the simulator, bit-identical to the
//! code before it was generic) or `f32` (single-precision flight computers).
//!
//! The trait sits on nalgebra's `SimdRealField`, not `RealField`, so that a
//! SIMD lane type (several Monte Carlo runs side by side) can implement it:
//! the step path never compares floats with `<` or branches on them with
//! `if`; it asks for a lane mask (`simd_lt`, ...) and merges with [`select`].
//! Trigonometry goes through `libm` for both widths, so results do not depend
//! on the platform's math library.

use nalgebra::{SimdBool, SimdRealField, SimdValue};

/// A float the core computes in.
pub trait Real:
    SimdRealField<SimdBool: core::fmt::Debug>
    + Copy
    + Default
    + core::fmt::Debug
    + Send
    + Sync
    + 'static
{
    /// A constant or configured value, rounded to this type.
    fn lit(x: f64) -> Self;
    /// The value as `f64` (for one lane: its first).
    fn to_f64(self) -> f64;
    fn sin(self) -> Self;
    fn cos(self) -> Self;
    /// `(sin x, cos x)` with one argument reduction.
    fn sin_cos(self) -> (Self, Self);
    fn sqrt(self) -> Self;
    /// Remainder of `self / m` with the sign of `self` (C's `fmod`).
    fn fmod(self, m: Self) -> Self;
    /// The angle of the point (x = `x`, y = `self`) in (-π, π] (libm's).
    fn atan2(self, x: Self) -> Self;
    /// The arc sine in [-π/2, π/2] (libm's; NaN outside [-1, 1]).
    fn asin(self) -> Self;
    fn abs(self) -> Self;
    /// IEEE maximum: a NaN operand yields the other one.
    fn max(self, other: Self) -> Self;
    /// IEEE minimum: a NaN operand yields the other one.
    fn min(self, other: Self) -> Self;
    /// Lanes that are neither NaN nor infinite.
    fn finite(self) -> Self::SimdBool;
    /// Every lane of `m` is set. simba's `SimdBool::all` on its array masks
    /// short-circuits lane by lane (a branch per lane); this reduces the
    /// whole mask at once.
    fn all_lanes(m: Self::SimdBool) -> bool;
    /// Some lane of `m` is set (as [`Real::all_lanes`]).
    fn any_lane(m: Self::SimdBool) -> bool;
    /// `S⁻¹ B` for a symmetric positive definite `S` (Cholesky), `None` if
    /// `S` is not; with [`Real::try_inverse`] only for the dense and the
    /// as-published filters (the simulator's reference paths), which a SIMD
    /// lane type may leave unsupported.
    fn cholesky_solve<const M: usize, const N: usize>(
        s: &nalgebra::SMatrix<Self, M, M>,
        b: &nalgebra::SMatrix<Self, M, N>,
    ) -> Option<nalgebra::SMatrix<Self, M, N>>;
    /// General inverse, `None` if singular.
    fn try_inverse<const M: usize>(
        s: &nalgebra::SMatrix<Self, M, M>,
    ) -> Option<nalgebra::SMatrix<Self, M, M>>;
}

/// A float of one lane (f64 or f32): what code that compares and branches
/// on its values needs (the IMU EKF's gates, series cut-offs and angle
/// wrapping), which a SIMD lane type cannot give.
pub trait ScalarReal: Real<SimdBool = bool> + PartialOrd {
    /// The largest integer not above `self` (libm's).
    fn floor(self) -> Self;
}

impl ScalarReal for f64 {
    #[inline(always)]
    fn floor(self) -> Self {
        libm::floor(self)
    }
}

impl ScalarReal for f32 {
    #[inline(always)]
    fn floor(self) -> Self {
        libm::floorf(self)
    }
}

/// `if m { a() } else { b() }` per lane, for a float or a vector or matrix
/// of them: the one place where the step path branches on float data. A
/// scalar evaluates only the branch it takes.
#[inline(always)]
pub fn select<M: SimdBool, R: SimdValue<SimdBool = M>>(
    m: M,
    a: impl FnOnce() -> R,
    b: impl FnOnce() -> R,
) -> R {
    m.if_else(a, b)
}

/// `if m { a } else { b }` per lane and element of two matrices.
#[inline(always)]
pub fn select_matrix<T: Real, const R: usize, const C: usize>(
    m: T::SimdBool,
    a: &nalgebra::SMatrix<T, R, C>,
    b: &nalgebra::SMatrix<T, R, C>,
) -> nalgebra::SMatrix<T, R, C> {
    a.zip_map(b, |a, b| a.select(m, b))
}

/// Clamps into `[lo, hi]`, a NaN staying NaN (as `f64::clamp`).
#[inline(always)]
pub fn clamp<T: Real>(x: T, lo: T, hi: T) -> T {
    select(x.simd_lt(lo), || lo, || select(x.simd_gt(hi), || hi, || x))
}

macro_rules! impl_real {
    ($t:ty, $sin:ident, $cos:ident, $sincos:ident, $sqrt:ident, $fmod:ident, $atan2:ident, $asin:ident) => {
        impl Real for $t {
            #[inline(always)]
            fn lit(x: f64) -> Self {
                x as $t
            }
            #[inline(always)]
            fn to_f64(self) -> f64 {
                self as f64
            }
            #[inline(always)]
            fn sin(self) -> Self {
                libm::$sin(self)
            }
            #[inline(always)]
            fn cos(self) -> Self {
                libm::$cos(self)
            }
            #[inline(always)]
            fn sin_cos(self) -> (Self, Self) {
                libm::$sincos(self)
            }
            #[inline(always)]
            fn sqrt(self) -> Self {
                // With `std` the compiler's instruction, not libm's: on
                // x86_64 libm's is an asm block with the SSE encoding
                // (`sqrtsd`), which inside the AVX2 loop took a fifth of a
                // scalar step (the mixer's four roots), and which a lane
                // type cannot vectorize. Correctly rounded: the same bits.
                #[cfg(feature = "std")]
                {
                    <$t>::sqrt(self)
                }
                #[cfg(not(feature = "std"))]
                {
                    libm::$sqrt(self)
                }
            }
            #[inline(always)]
            fn fmod(self, m: Self) -> Self {
                libm::$fmod(self, m)
            }
            #[inline(always)]
            fn atan2(self, x: Self) -> Self {
                libm::$atan2(self, x)
            }
            #[inline(always)]
            fn asin(self) -> Self {
                libm::$asin(self)
            }
            #[inline(always)]
            fn abs(self) -> Self {
                <$t>::abs(self)
            }
            #[inline(always)]
            fn max(self, other: Self) -> Self {
                <$t>::max(self, other)
            }
            #[inline(always)]
            fn min(self, other: Self) -> Self {
                <$t>::min(self, other)
            }
            #[inline(always)]
            fn finite(self) -> bool {
                self.is_finite()
            }
            #[inline(always)]
            fn all_lanes(m: bool) -> bool {
                m
            }
            #[inline(always)]
            fn any_lane(m: bool) -> bool {
                m
            }
            #[inline]
            fn cholesky_solve<const M: usize, const N: usize>(
                s: &nalgebra::SMatrix<Self, M, M>,
                b: &nalgebra::SMatrix<Self, M, N>,
            ) -> Option<nalgebra::SMatrix<Self, M, N>> {
                nalgebra::Cholesky::new(*s).map(|c| c.solve(b))
            }
            #[inline]
            fn try_inverse<const M: usize>(
                s: &nalgebra::SMatrix<Self, M, M>,
            ) -> Option<nalgebra::SMatrix<Self, M, M>> {
                s.try_inverse()
            }
        }
    };
}

impl_real!(f64, sin, cos, sincos, sqrt, fmod, atan2, asin);
impl_real!(f32, sinf, cosf, sincosf, sqrtf, fmodf, atan2f, asinf);

/// Several f64 runs in lockstep, one per lane: arithmetic lane-wise IEEE
/// without fused multiply-add, every libm call and every min/max/abs per
/// lane with the scalar function (or, for sine and cosine near zero, libm's
/// own kernel polynomial in lane arithmetic), so each lane computes what the
/// scalar f64 core computes. The types are simba's `AutoF64x4` and
/// `AutoF64x8`: plain array loops, which the compiler turns into the widest
/// vectors of the function they are inlined into (AVX2 or AVX-512 in the
/// simulator's lane loops, chosen at run time).
#[cfg(feature = "simd")]
pub use lanes::{lane_of, pack, Lanes};
/// Four f64 lanes (AVX2).
#[cfg(feature = "simd")]
pub type F64x4 = simba::simd::AutoF64x4;
/// Eight f64 lanes (AVX-512).
#[cfg(feature = "simd")]
pub type F64x8 = simba::simd::AutoF64x8;

#[cfg(feature = "simd")]
mod lanes;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clamp_keeps_nan_and_orders_like_std() {
        assert!(clamp(f64::NAN, -1.0, 1.0).is_nan());
        for x in [-3.0, -1.0, -0.25, 0.0, 1.0, 7.0f64] {
            assert_eq!(clamp(x, -1.0, 1.0), x.clamp(-1.0, 1.0));
            assert_eq!(clamp(x as f32, -1.0, 1.0), (x as f32).clamp(-1.0, 1.0));
        }
    }

    #[test]
    fn select_evaluates_only_the_branch_taken() {
        let v: f64 = select(true, || 1.0, || unreachable!("not evaluated"));
        assert_eq!(v, 1.0);
    }
}
