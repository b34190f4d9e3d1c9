//! The aiding measurements the estimator fuses: their kinds, values and
//! the time each was taken, and one file per measurement model (its
//! innovation and its row of the error state's Jacobian).

mod attitude;
mod heading;
mod height;
#[cfg(test)]
mod jacobian_tests;
pub(super) mod position;
mod velocity;

use super::filter::Err15;
use super::nav::Nav;
use crate::real::ScalarReal;

/// The aiding measurement kinds, each with its own gate and counters.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AidKind {
    Position = 0,
    Velocity = 1,
    Attitude = 2,
    Height = 3,
    Heading = 4,
    /// The constant-position pseudo-measurement (no position aid).
    FakePosition = 5,
}

/// How many [`AidKind`]s there are.
pub const AID_KINDS: usize = 6;

/// The innovation gate of each [`AidKind`] (σ): a component is fused when
/// ν²/(gate² S) ≤ 1.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Gates {
    pub position: f64,
    pub velocity: f64,
    pub attitude: f64,
    pub height: f64,
    pub heading: f64,
    /// The constant-position pseudo-measurement's.
    pub fake_position: f64,
}

impl Gates {
    /// Every kind's gate `g`.
    pub const fn all(g: f64) -> Self {
        Self {
            position: g,
            velocity: g,
            attitude: g,
            height: g,
            heading: g,
            fake_position: g,
        }
    }

    /// The gate of `kind`.
    pub fn of(&self, kind: AidKind) -> f64 {
        match kind {
            AidKind::Position => self.position,
            AidKind::Velocity => self.velocity,
            AidKind::Attitude => self.attitude,
            AidKind::Height => self.height,
            AidKind::Heading => self.heading,
            AidKind::FakePosition => self.fake_position,
        }
    }

    /// Every gate, in [`AidKind`] order.
    pub fn values(&self) -> [f64; AID_KINDS] {
        [
            self.position,
            self.velocity,
            self.attitude,
            self.height,
            self.heading,
            self.fake_position,
        ]
    }
}

/// One aiding measurement, at the time it was taken.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Aid<T = f64> {
    /// World position (m) with its per-axis σ (m).
    Position { p: [T; 3], sigma: [T; 3] },
    /// World horizontal position x, y (m) with its σ (m): a GPS fix whose
    /// height is not used, as PX4 EKF2 fuses GPS when the barometer is its
    /// height source (`EKF2_HGT_MODE` barometer). Counted as a position.
    Horizontal { p: [T; 2], sigma: T },
    /// World velocity (m/s) with its per-axis σ.
    Velocity { v: [T; 3], sigma: [T; 3] },
    /// Attitude (w, x, y, z), body to world, with its per-axis σ (rad).
    Attitude { q: [T; 4], sigma: T },
    /// Height (m) with its σ.
    Height { z: T, sigma: T },
    /// The magnetic field in the body frame (any unit), fused as a heading
    /// (PX4's `EKF2_MAG_TYPE` heading) with its σ (rad).
    Magnetometer { m: [T; 3], sigma: T },
}

impl<T: ScalarReal> Aid<T> {
    pub fn kind(&self) -> AidKind {
        match self {
            Aid::Position { .. } | Aid::Horizontal { .. } => AidKind::Position,
            Aid::Velocity { .. } => AidKind::Velocity,
            Aid::Attitude { .. } => AidKind::Attitude,
            Aid::Height { .. } => AidKind::Height,
            Aid::Magnetometer { .. } => AidKind::Heading,
        }
    }

    /// The rows the filter fuses of this measurement at the nominal state
    /// `nav`: for each scalar component, its row of ∂h/∂δx, its innovation
    /// z − h(x̂) and its σ. `declination` and `heading_only` are the
    /// magnetometer's settings.
    pub(super) fn rows(&self, nav: &Nav<T>, declination: T, heading_only: bool) -> Rows<T> {
        match self {
            Aid::Position { p, sigma } => position::rows(nav, p, sigma),
            Aid::Horizontal { p, sigma } => position::horizontal_rows(nav, p, *sigma),
            Aid::Velocity { v, sigma } => velocity::rows(nav, v, sigma),
            Aid::Attitude { q, sigma } => attitude::rows(nav, q, *sigma),
            Aid::Height { z, sigma } => height::rows(nav, *z, *sigma),
            Aid::Magnetometer { m, sigma } => {
                heading::rows(nav, m, *sigma, declination, heading_only)
            }
        }
    }

    pub(super) fn is_finite(&self) -> bool {
        let ok = |v: &[T]| v.iter().all(|c| c.finite());
        match self {
            Aid::Position { p, sigma } => ok(p) && ok(sigma),
            Aid::Horizontal { p, sigma } => ok(p) && sigma.finite(),
            Aid::Velocity { v, sigma } => ok(v) && ok(sigma),
            Aid::Attitude { q, sigma } => ok(q) && sigma.finite(),
            Aid::Height { z, sigma } => z.finite() && sigma.finite(),
            Aid::Magnetometer { m, sigma } => ok(m) && sigma.finite(),
        }
    }

    /// The measurement rounded to `U` (an f32 filter's input).
    pub fn cast<U: ScalarReal>(&self) -> Aid<U> {
        let c = |v: &T| U::lit(v.to_f64());
        match self {
            Aid::Position { p, sigma } => Aid::Position {
                p: p.each_ref().map(c),
                sigma: sigma.each_ref().map(c),
            },
            Aid::Horizontal { p, sigma } => Aid::Horizontal {
                p: p.each_ref().map(c),
                sigma: c(sigma),
            },
            Aid::Velocity { v, sigma } => Aid::Velocity {
                v: v.each_ref().map(c),
                sigma: sigma.each_ref().map(c),
            },
            Aid::Attitude { q, sigma } => Aid::Attitude {
                q: q.each_ref().map(c),
                sigma: c(sigma),
            },
            Aid::Height { z, sigma } => Aid::Height {
                z: c(z),
                sigma: c(sigma),
            },
            Aid::Magnetometer { m, sigma } => Aid::Magnetometer {
                m: m.each_ref().map(c),
                sigma: c(sigma),
            },
        }
    }
}

/// A measurement with the time it was taken (its time of validity).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aiding<T = f64> {
    pub t: f64,
    pub aid: Aid<T>,
}

impl<T: ScalarReal> Aiding<T> {
    /// The measurement rounded to `U`, its time kept.
    pub fn cast<U: ScalarReal>(&self) -> Aiding<U> {
        Aiding {
            t: self.t,
            aid: self.aid.cast(),
        }
    }
}

/// The scalar components of one measurement, fused one after another:
/// (row of ∂h/∂δx, innovation, σ); the first `len` are used.
#[derive(Clone, Copy, Debug)]
pub(super) struct Rows<T> {
    pub(super) rows: [(Err15<T>, T, T); 3],
    pub(super) len: usize,
}

impl<T: ScalarReal> Rows<T> {
    pub(super) fn as_slice(&self) -> &[(Err15<T>, T, T)] {
        &self.rows[..self.len]
    }

    /// No component (a measurement that says nothing here).
    fn none() -> Self {
        Self {
            rows: [(Err15::zeros(), T::zero(), T::zero()); 3],
            len: 0,
        }
    }

    /// One component.
    fn one(h: Err15<T>, nu: T, sigma: T) -> Self {
        let mut r = Self::none();
        r.rows[0] = (h, nu, sigma);
        r.len = 1;
        r
    }

    /// The first `n` (at most 3) components along the error state's axes
    /// `offset..offset + n`.
    fn first_axes(offset: usize, nu: &nalgebra::Vector3<T>, sigma: &[T; 3], n: usize) -> Self {
        let mut r = Self::axes(offset, nu, sigma);
        r.len = n.min(3);
        r
    }

    /// Three components along the error state's axes `offset..offset + 3`.
    fn axes(offset: usize, nu: &nalgebra::Vector3<T>, sigma: &[T; 3]) -> Self {
        Self {
            rows: [0, 1, 2].map(|i| (super::filter::unit(offset + i), nu[i], sigma[i])),
            len: 3,
        }
    }
}
