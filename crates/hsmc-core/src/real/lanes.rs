//! The lane types: `Real` for simba's `AutoF64x4` and `AutoF64x8`
//! (see [`super::F64x4`]).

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

/// Square roots of every lane by f64's [`Real::sqrt`]: with the `std`
/// feature one vector instruction (IEEE square root is correctly
/// rounded, so each lane has libm's result); libm's asm block cannot be
/// vectorized.
#[inline(always)]
fn sqrt_lanes<const N: usize>(mut a: [f64; N]) -> [f64; N] {
    for v in a.iter_mut() {
        *v = Real::sqrt(*v);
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
                let r = z * (c(0) + z * (c(1) + z * c(2))) + w * w * (c(3) + z * (c(4) + z * c(5)));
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
            fn atan2(self, x: Self) -> Self {
                self.zip(x, libm::atan2)
            }
            #[inline(always)]
            fn asin(self) -> Self {
                Self(self.0.map(libm::asin))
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

/// One lane: the scalar run of the loops written over [`Lanes`].
impl Lanes for f64 {
    const WIDTH: usize = 1;
    #[inline(always)]
    fn from_lanes(mut f: impl FnMut(usize) -> f64) -> Self {
        f(0)
    }
    #[inline(always)]
    fn lane(&self, _: usize) -> f64 {
        *self
    }
    #[inline(always)]
    fn set_lane(&mut self, _: usize, v: f64) {
        *self = v;
    }
    #[inline(always)]
    fn mask_lane(m: bool, _: usize) -> bool {
        m
    }
}
