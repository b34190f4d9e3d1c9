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
pub enum Aid {
    /// World position (m) with its per-axis σ (m).
    Position { p: [f64; 3], sigma: [f64; 3] },
    /// World velocity (m/s) with its per-axis σ.
    Velocity { v: [f64; 3], sigma: [f64; 3] },
    /// Attitude (w, x, y, z), body to world, with its per-axis σ (rad).
    Attitude { q: [f64; 4], sigma: f64 },
    /// Height (m) with its σ.
    Height { z: f64, sigma: f64 },
    /// The magnetic field in the body frame (any unit), fused as a heading
    /// (PX4's `EKF2_MAG_TYPE` heading) with its σ (rad).
    Magnetometer { m: [f64; 3], sigma: f64 },
}

impl Aid {
    pub fn kind(&self) -> AidKind {
        match self {
            Aid::Position { .. } => AidKind::Position,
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
    pub(super) fn rows(&self, nav: &Nav, declination: f64, heading_only: bool) -> Rows {
        match self {
            Aid::Position { p, sigma } => position::rows(nav, p, sigma),
            Aid::Velocity { v, sigma } => velocity::rows(nav, v, sigma),
            Aid::Attitude { q, sigma } => attitude::rows(nav, q, *sigma),
            Aid::Height { z, sigma } => height::rows(nav, *z, *sigma),
            Aid::Magnetometer { m, sigma } => {
                heading::rows(nav, m, *sigma, declination, heading_only)
            }
        }
    }

    pub(super) fn is_finite(&self) -> bool {
        let ok = |v: &[f64]| v.iter().all(|c| c.is_finite());
        match self {
            Aid::Position { p, sigma } => ok(p) && ok(sigma),
            Aid::Velocity { v, sigma } => ok(v) && ok(sigma),
            Aid::Attitude { q, sigma } => ok(q) && sigma.is_finite(),
            Aid::Height { z, sigma } => z.is_finite() && sigma.is_finite(),
            Aid::Magnetometer { m, sigma } => ok(m) && sigma.is_finite(),
        }
    }
}

/// A measurement with the time it was taken (its time of validity).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aiding {
    pub t: f64,
    pub aid: Aid,
}

/// The scalar components of one measurement, fused one after another:
/// (row of ∂h/∂δx, innovation, σ); the first `len` are used.
#[derive(Clone, Copy, Debug)]
pub(super) struct Rows {
    pub(super) rows: [(Err15, f64, f64); 3],
    pub(super) len: usize,
}

impl Rows {
    pub(super) fn as_slice(&self) -> &[(Err15, f64, f64)] {
        &self.rows[..self.len]
    }

    /// No component (a measurement that says nothing here).
    fn none() -> Self {
        Self {
            rows: [(Err15::zeros(), 0.0, 0.0); 3],
            len: 0,
        }
    }

    /// One component.
    fn one(h: Err15, nu: f64, sigma: f64) -> Self {
        let mut r = Self::none();
        r.rows[0] = (h, nu, sigma);
        r.len = 1;
        r
    }

    /// Three components along the error state's axes `offset..offset + 3`.
    fn axes(offset: usize, nu: &nalgebra::Vector3<f64>, sigma: &[f64; 3]) -> Self {
        Self {
            rows: [0, 1, 2].map(|i| (super::filter::unit(offset + i), nu[i], sigma[i])),
            len: 3,
        }
    }
}
