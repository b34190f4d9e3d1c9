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
    ($t:ty, $sin:ident, $cos:ident, $sincos:ident, $sqrt:ident, $fmod:ident) => {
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
                // Not libm's on x86_64: its asm block has the SSE encoding
                // (`sqrtsd`), which inside the AVX2 loop took a fifth of a
                // scalar step (the mixer's four roots), and which a lane
                // type cannot vectorize.
                $sqrt(self)
            }
            #[inline(always)]
            fn fmod(self, m: Self) -> Self {
                libm::$fmod(self, m)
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

impl_real!(f64, sin, cos, sincos, sqrt_f64, fmod);
impl_real!(f32, sinf, cosf, sincosf, sqrt_f32, fmodf);

/// IEEE square root of an f64, correctly rounded, so libm's bits. With the
/// `std` feature, the compiler's instruction (`vsqrtsd`/`vsqrtpd` in AVX
/// code, vectorized across lanes); without it, libm.
#[inline(always)]
fn sqrt_f64(x: f64) -> f64 {
    #[cfg(feature = "std")]
    {
        <f64>::sqrt(x)
    }
    #[cfg(not(feature = "std"))]
    {
        libm::sqrt(x)
    }
}

/// [`sqrt_f64`] for f32.
#[inline(always)]
fn sqrt_f32(x: f32) -> f32 {
    #[cfg(feature = "std")]
    {
        <f32>::sqrt(x)
    }
    #[cfg(not(feature = "std"))]
    {
        libm::sqrtf(x)
    }
}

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
mod lanes {
    use super::Real;
    use simba::simd::{AutoBoolx4, AutoBoolx8, AutoF64x4, AutoF64x8};

    /// libm's `sin`/`cos`/`sincos` test the high word of |x|: up to
    /// `KERNEL_MAX` (|x| ~< pi/4) the kernel polynomial alone, below a tiny
    /// bound the result is `x` (sine) or 1 (cosine), beyond (and NaN,
    /// infinity) an argument reduction.
    const KERNEL_MAX: u32 = 0x3fe9_21fb;

    /// Each lane's high word of |x|, and whether any lane needs libm's
    /// argument reduction; written branch-free so it vectorizes.
    #[inline(always)]
    fn high_words<const N: usize>(x: [f64; N]) -> ([u32; N], bool) {
        let mut ix = [0u32; N];
        let mut reduce = false;
        for l in 0..N {
            ix[l] = (x[l].to_bits() >> 32) as u32 & 0x7fff_ffff;
            reduce |= ix[l] > KERNEL_MAX;
        }
        (ix, reduce)
    }
    /// `sin`'s tiny bound (2^-26); `cos` and `sincos` use 2^-27 sqrt 2.
    const SIN_TINY: u32 = 0x3e50_0000;
    const COS_TINY: u32 = 0x3e46_a09e;

    // libm's (FreeBSD's) `__sin` S1..S6 and `__cos` C1..C6 coefficients,
    // by their bits as its source gives them.
    const S: [f64; 6] = [
        f64::from_bits(0xBFC5_5555_5555_5549),
        f64::from_bits(0x3F81_1111_1110_F8A6),
        f64::from_bits(0xBF2A_01A0_19C1_61D5),
        f64::from_bits(0x3EC7_1DE3_57B1_FE7D),
        f64::from_bits(0xBE5A_E5E6_8A2B_9CEB),
        f64::from_bits(0x3DE5_D93A_5ACF_D57C),
    ];
    const C: [f64; 6] = [
        f64::from_bits(0x3FA5_5555_5555_554C),
        f64::from_bits(0xBF56_C16C_16C1_5177),
        f64::from_bits(0x3EFA_01A0_19CB_1590),
        f64::from_bits(0xBE92_7E4F_809C_52AD),
        f64::from_bits(0x3E21_EE9E_BDB4_B1C4),
        f64::from_bits(0xBDA8_FAE9_BE88_38D4),
    ];

    /// The lane-wise helpers of [`Real`] for a lane type.
    trait Kernels: Sized {
        fn zip(self, o: Self, f: impl Fn(f64, f64) -> f64) -> Self;
        fn k_sin(self) -> Self;
        fn k_cos(self) -> Self;
    }

    /// Square roots of every lane by [`super::sqrt_f64`]: with the `std`
    /// feature one vector instruction (IEEE square root is correctly
    /// rounded, so each lane has libm's result); libm's asm block cannot be
    /// vectorized.
    #[inline(always)]
    fn sqrt_lanes<const N: usize>(mut a: [f64; N]) -> [f64; N] {
        for v in a.iter_mut() {
            *v = super::sqrt_f64(*v);
        }
        a
    }

    /// A lane type: `WIDTH` f64 runs side by side.
    pub trait Lanes: Real {
        const WIDTH: usize;
        /// Lane `l` is `f(l)`.
        fn from_lanes(f: impl FnMut(usize) -> f64) -> Self;
        /// Lane `l`, read where the value is stored: taken by value, a
        /// vector is stored to a temporary and one lane loaded back at a
        /// variable offset, which stalls store forwarding (a fifth of the
        /// eight-lane loop went into reading the states out for the log).
        fn lane(&self, l: usize) -> f64;
        fn set_lane(&mut self, l: usize, v: f64);
        /// Lane `l` of a mask.
        fn mask_lane(m: Self::SimdBool, l: usize) -> bool;
    }

    /// Lane `l` of a matrix of lanes.
    #[inline(always)]
    pub fn lane_of<T: Lanes, const R: usize, const C: usize>(
        m: &nalgebra::SMatrix<T, R, C>,
        l: usize,
    ) -> nalgebra::SMatrix<f64, R, C> {
        let mut out = nalgebra::SMatrix::<f64, R, C>::zeros();
        for (o, v) in out.iter_mut().zip(m.iter()) {
            *o = v.lane(l);
        }
        out
    }

    /// The matrix of lanes whose lane `l` is `f(l)`.
    #[inline(always)]
    pub fn pack<T: Lanes, const R: usize, const C: usize>(
        f: impl Fn(usize) -> nalgebra::SMatrix<f64, R, C>,
    ) -> nalgebra::SMatrix<T, R, C> {
        let mut out = nalgebra::SMatrix::<T, R, C>::from_element(T::default());
        for l in 0..<T as Lanes>::WIDTH {
            for (o, v) in out.iter_mut().zip(f(l).iter()) {
                o.set_lane(l, *v);
            }
        }
        out
    }

    /// Runs a scalar matrix function on each lane's matrix: `None` if it
    /// fails in any lane (the filters then fail as a scalar one would).
    fn per_lane<T: Lanes, const M: usize, const N: usize>(
        s: &nalgebra::SMatrix<T, M, M>,
        f: impl Fn(usize, nalgebra::SMatrix<f64, M, M>) -> Option<nalgebra::SMatrix<f64, M, N>>,
    ) -> Option<nalgebra::SMatrix<T, M, N>> {
        let mut out = nalgebra::SMatrix::<T, M, N>::from_element(T::default());
        for l in 0..<T as Lanes>::WIDTH {
            let r = f(l, lane_of(s, l))?;
            for (o, v) in out.iter_mut().zip(r.iter()) {
                o.set_lane(l, *v);
            }
        }
        Some(out)
    }

    macro_rules! lane_real {
        ($t:ident, $b:ident, $n:literal) => {
            impl Kernels for $t {
                #[inline(always)]
                fn zip(self, o: Self, f: impl Fn(f64, f64) -> f64) -> Self {
                    let mut r = self.0;
                    for (r, o) in r.iter_mut().zip(o.0) {
                        *r = f(*r, o);
                    }
                    Self(r)
                }
                /// libm's `k_sin(x, 0, 0)`: the same operations in the same
                /// order, so each lane rounds as the scalar kernel does.
                #[inline(always)]
                fn k_sin(self) -> Self {
                    let c = |i: usize| Self([S[i]; $n]);
                    let x = self;
                    let z = x * x;
                    let w = z * z;
                    let r = c(1) + z * (c(2) + z * c(3)) + z * w * (c(4) + z * c(5));
                    let v = z * x;
                    x + v * (c(0) + z * r)
                }
                /// libm's `k_cos(x, 0)`, likewise.
                #[inline(always)]
                fn k_cos(self) -> Self {
                    let c = |i: usize| Self([C[i]; $n]);
                    let k = |v: f64| Self([v; $n]);
                    let x = self;
                    let z = x * x;
                    let w = z * z;
                    let r =
                        z * (c(0) + z * (c(1) + z * c(2))) + w * w * (c(3) + z * (c(4) + z * c(5)));
                    let hz = k(0.5) * z;
                    let w = k(1.0) - hz;
                    // `z * r - x * y` with y = 0.
                    w + (((k(1.0) - w) - hz) + (z * r - x * k(0.0)))
                }
            }

            impl Real for $t {
                #[inline(always)]
                fn lit(x: f64) -> Self {
                    Self([x; $n])
                }
                #[inline(always)]
                fn to_f64(self) -> f64 {
                    self.0[0]
                }
                #[inline(always)]
                fn sin(self) -> Self {
                    let (ix, reduce) = high_words(self.0);
                    let k = self.k_sin().0;
                    let mut r = [0.0; $n];
                    for l in 0..$n {
                        r[l] = if ix[l] < SIN_TINY { self.0[l] } else { k[l] };
                    }
                    if reduce {
                        for l in 0..$n {
                            if ix[l] > KERNEL_MAX {
                                r[l] = libm::sin(self.0[l]);
                            }
                        }
                    }
                    Self(r)
                }
                #[inline(always)]
                fn cos(self) -> Self {
                    let (ix, reduce) = high_words(self.0);
                    let k = self.k_cos().0;
                    let mut r = [0.0; $n];
                    for l in 0..$n {
                        r[l] = if ix[l] < COS_TINY { 1.0 } else { k[l] };
                    }
                    if reduce {
                        for l in 0..$n {
                            if ix[l] > KERNEL_MAX {
                                r[l] = libm::cos(self.0[l]);
                            }
                        }
                    }
                    Self(r)
                }
                #[inline(always)]
                fn sin_cos(self) -> (Self, Self) {
                    let (ix, reduce) = high_words(self.0);
                    let (ks, kc) = (self.k_sin().0, self.k_cos().0);
                    let (mut s, mut c) = ([0.0; $n], [0.0; $n]);
                    for l in 0..$n {
                        let tiny = ix[l] < COS_TINY;
                        s[l] = if tiny { self.0[l] } else { ks[l] };
                        c[l] = if tiny { 1.0 } else { kc[l] };
                    }
                    if reduce {
                        for l in 0..$n {
                            if ix[l] > KERNEL_MAX {
                                (s[l], c[l]) = libm::sincos(self.0[l]);
                            }
                        }
                    }
                    (Self(s), Self(c))
                }
                #[inline(always)]
                fn sqrt(self) -> Self {
                    Self(sqrt_lanes(self.0))
                }
                #[inline(always)]
                fn fmod(self, m: Self) -> Self {
                    self.zip(m, libm::fmod)
                }
                #[inline(always)]
                fn abs(self) -> Self {
                    Self(self.0.map(f64::abs))
                }
                #[inline(always)]
                fn max(self, other: Self) -> Self {
                    self.zip(other, f64::max)
                }
                #[inline(always)]
                fn min(self, other: Self) -> Self {
                    self.zip(other, f64::min)
                }
                #[inline(always)]
                fn finite(self) -> $b {
                    // |x| < inf: one compare per lane (NaN compares false).
                    $b::from(self.0.map(|v| v.abs() < f64::INFINITY))
                }
                #[inline(always)]
                fn all_lanes(m: $b) -> bool {
                    m.0.iter().fold(true, |a, &b| a & b)
                }
                #[inline(always)]
                fn any_lane(m: $b) -> bool {
                    m.0.iter().fold(false, |a, &b| a | b)
                }
                fn cholesky_solve<const M: usize, const N: usize>(
                    s: &nalgebra::SMatrix<Self, M, M>,
                    b: &nalgebra::SMatrix<Self, M, N>,
                ) -> Option<nalgebra::SMatrix<Self, M, N>> {
                    per_lane(s, |l, si| f64::cholesky_solve(&si, &lane_of(b, l)))
                }
                fn try_inverse<const M: usize>(
                    s: &nalgebra::SMatrix<Self, M, M>,
                ) -> Option<nalgebra::SMatrix<Self, M, M>> {
                    per_lane(s, |_, si| f64::try_inverse(&si))
                }
            }

            impl Lanes for $t {
                const WIDTH: usize = $n;
                #[inline(always)]
                fn from_lanes(mut f: impl FnMut(usize) -> f64) -> Self {
                    let mut a = [0.0; $n];
                    for (l, v) in a.iter_mut().enumerate() {
                        *v = f(l);
                    }
                    Self(a)
                }
                #[inline(always)]
                fn lane(&self, l: usize) -> f64 {
                    self.0[l]
                }
                #[inline(always)]
                fn set_lane(&mut self, l: usize, v: f64) {
                    self.0[l] = v;
                }
                #[inline(always)]
                fn mask_lane(m: $b, l: usize) -> bool {
                    m.0[l]
                }
            }
        };
    }

    lane_real!(AutoF64x4, AutoBoolx4, 4);
    lane_real!(AutoF64x8, AutoBoolx8, 8);
}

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
