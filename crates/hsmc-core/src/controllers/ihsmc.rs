//! Incremental hierarchical SMC (IHSMC, paper §5 "incremental").

use super::gains::{check, GainError, Rule, Validate};
use super::{Hsmc, PositionLaw, Surfaces};
use crate::math::sat;
use crate::model::AffineTerms;
use crate::real::Real;
use crate::reference::RefSample;

#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields, default))]
pub struct IhsmcGains {
    pub c1: f64,
    pub c2: f64,
    pub c3: f64,
    /// The paper's table gives 10.05; the published model fits 10.5.
    pub c4: f64,
    pub c5: f64,
    /// K_i of the reaching law.
    pub k: f64,
    pub eta: f64,
}

impl Default for IhsmcGains {
    fn default() -> Self {
        Self {
            c1: 0.05,
            c2: 0.05,
            c3: 0.05,
            c4: 10.05,
            c5: 3.25,
            k: 0.75,
            eta: 0.25,
        }
    }
}

/// Incremental surfaces (paper eqs. "is1-is5"): `s1 = c1 e2 + e1`,
/// `s2 = c2 e3 + s1`, `s3 = c3 e4 + s2`, `s4 = c4 e5 + s3`, `s5 = c5 e6 + s4`.
pub fn ihsmc_surfaces<T: Real>(g: &IhsmcGains, e: &[T; 6]) -> [T; 5] {
    let s1 = T::lit(g.c1) * e[1] + e[0];
    let s2 = T::lit(g.c2) * e[2] + s1;
    let s3 = T::lit(g.c3) * e[3] + s2;
    let s4 = T::lit(g.c4) * e[4] + s3;
    let s5 = T::lit(g.c5) * e[5] + s4;
    [s1, s2, s3, s4, s5]
}

/// Equivalent control of the incremental law (paper eq. "iueq"): the `u`
/// that makes `ṡ5 = 0`,
/// `u_eq = -[c5 (f_z - zdd_r) + c4 e6 + c3 (f_y - ydd_r) + c2 e4 + c1 (f_x - xdd_r) + e2]
///         / (c5 b_z + c3 b_y + c1 b_x)`.
pub fn ihsmc_equivalent<T: Real>(
    g: &IhsmcGains,
    e: &[T; 6],
    a: &AffineTerms<T>,
    r: &RefSample<T>,
) -> T {
    let den = ihsmc_denominator(g, a);
    -(T::lit(g.c5) * (a.f[2] - r.acc[2])
        + T::lit(g.c4) * e[5]
        + T::lit(g.c3) * (a.f[1] - r.acc[1])
        + T::lit(g.c2) * e[3]
        + T::lit(g.c1) * (a.f[0] - r.acc[0])
        + e[1])
        / den
}

/// Switching control (paper eq. "iusw"): `u_sw = -(K s5 + η sat(s5)) / den`.
pub fn ihsmc_switching<T: Real>(g: &IhsmcGains, s5: T, a: &AffineTerms<T>) -> T {
    -(T::lit(g.k) * s5 + T::lit(g.eta) * sat(s5)) / ihsmc_denominator(g, a)
}

/// `c5 b_z + c3 b_y + c1 b_x`: no division by b_x or b_y alone, so the law
/// is singularity-free as written.
fn ihsmc_denominator<T: Real>(g: &IhsmcGains, a: &AffineTerms<T>) -> T {
    T::lit(g.c5) * a.b[2] + T::lit(g.c3) * a.b[1] + T::lit(g.c1) * a.b[0]
}

/// IHSMC thrust `u = u_eq + u_sw` (paper eqs. (72)–(76), `controlihsmc`),
/// enforcing `ṡ5 = -K s5 - η sat(s5)`. Returns the thrust command Fz (N)
/// and `[s1..s5]`.
pub fn ihsmc_thrust<T: Real>(
    g: &IhsmcGains,
    e: &[T; 6],
    a: &AffineTerms<T>,
    r: &RefSample<T>,
) -> (T, [T; 5]) {
    let s = ihsmc_surfaces(g, e);
    (
        ihsmc_equivalent(g, e, a, r) + ihsmc_switching(g, s[4], a),
        s,
    )
}

/// IHSMC position law with the shared PD-SMC attitude loop.
pub type Ihsmc<T = f64> = Hsmc<IhsmcGains, T>;

impl PositionLaw for IhsmcGains {
    #[inline(always)]
    fn thrust<T: Real>(
        &self,
        e: &[T; 6],
        a: &AffineTerms<T>,
        r: &RefSample<T>,
    ) -> (T, Surfaces<T>) {
        let (u, s) = ihsmc_thrust(self, e, a, r);
        (u, Surfaces::new(&s))
    }
    fn top_surface<T: Real>(&self, e: &[T; 6]) -> T {
        ihsmc_surfaces(self, e)[4]
    }
}

impl Validate for IhsmcGains {
    /// `c5 != 0` keeps the law's denominator `c5 b_z + c3 b_y + c1 b_x`
    /// away from zero at level hover; `K, η >= 0` give `V̇ <= 0`.
    fn validate(&self) -> Result<(), GainError> {
        check("c1", self.c1, Rule::Finite, "")?;
        check("c2", self.c2, Rule::Finite, "")?;
        check("c3", self.c3, Rule::Finite, "")?;
        check("c4", self.c4, Rule::Finite, "")?;
        check(
            "c5",
            self.c5,
            Rule::NonZero,
            "it divides the law at level hover",
        )?;
        check("k", self.k, Rule::NonNegative, "")?;
        check("eta", self.eta, Rule::NonNegative, "")
    }
}

impl super::gains::Tunable for IhsmcGains {
    const TUNABLE: &'static [super::gains::TunableGain] = {
        use super::gains::TunableGain;
        &[
            TunableGain::scalar("c1"),
            TunableGain::scalar("c2"),
            TunableGain::scalar("c3"),
            TunableGain::scalar("c4"),
            TunableGain::scalar("c5"),
            TunableGain::scalar("k"),
            TunableGain::scalar("eta"),
        ]
    };
}

#[cfg(test)]
mod tests {
    use super::super::position_errors;
    use super::super::test_support::*;
    use super::*;

    #[test]
    fn law_enforces_the_reaching_law_on_s5() {
        let g = IhsmcGains::default();
        let (x, r) = (tilted_state(), reference());
        let e = position_errors(&x, &r);
        let (u, s) = ihsmc_thrust(&g, &e, &terms(&x), &r);
        let s_dot = ihsmc_surfaces(&g, &error_rates(&x, &r, u))[4];
        let want = -g.k * s[4] - g.eta * sat(s[4]);
        assert!((s_dot - want).abs() < 1e-9, "{s_dot} vs {want}");
    }

    #[test]
    fn reaching_law_inside_and_outside_the_boundary_layer() {
        let g = IhsmcGains::default();
        assert_reaching_law(&g, g.k, g.eta);
    }

    #[test]
    fn equivalent_control_zeroes_the_surface_rate() {
        let g = IhsmcGains::default();
        let (x, r) = (tilted_state(), reference());
        let e = position_errors(&x, &r);
        let u = ihsmc_equivalent(&g, &e, &terms(&x), &r);
        let s_dot = ihsmc_surfaces(&g, &error_rates(&x, &r, u))[4];
        assert!(s_dot.abs() < 1e-9);
    }
}
