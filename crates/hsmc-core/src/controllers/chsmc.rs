//! Combining hierarchical SMC (CHSMC, paper §5 "combining").

use super::gains::{check, GainError, Rule, Validate};
use super::{Hsmc, PositionLaw, Surfaces};
use crate::math::sat;
use crate::model::AffineTerms;
use crate::real::Real;
use crate::reference::RefSample;

/// Which surface the switching term acts on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum ChsmcSwitching {
    /// The paper's equations: `K S_c + η sat(S_c)`.
    #[default]
    Sc,
    /// The published model: `K s + η sat(s)` on the combined error `s`.
    S,
}

#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields, default))]
pub struct ChsmcGains {
    pub c1: f64,
    pub c2: f64,
    pub c3: f64,
    pub alpha: f64,
    /// K_c of the reaching law.
    pub k: f64,
    pub eta: f64,
    pub switching: ChsmcSwitching,
}

impl Default for ChsmcGains {
    fn default() -> Self {
        Self {
            c1: 0.05,
            c2: 0.05,
            c3: 1.0,
            alpha: 1.5,
            k: 0.5,
            eta: 0.25,
            switching: ChsmcSwitching::Sc,
        }
    }
}

/// Combining surfaces (paper eqs. "cs", "csdot", "Sc"):
/// `s = c1 e1 + c2 e3 + c3 e5`, `ṡ = c1 e2 + c2 e4 + c3 e6`, `S_c = α s + ṡ`.
/// Returns `[s, ṡ, S_c]`.
pub fn chsmc_surfaces<T: Real>(g: &ChsmcGains, e: &[T; 6]) -> [T; 3] {
    let s = T::lit(g.c1) * e[0] + T::lit(g.c2) * e[2] + T::lit(g.c3) * e[4];
    let sd = T::lit(g.c1) * e[1] + T::lit(g.c2) * e[3] + T::lit(g.c3) * e[5];
    [s, sd, T::lit(g.alpha) * s + sd]
}

fn chsmc_denominator<T: Real>(g: &ChsmcGains, a: &AffineTerms<T>) -> T {
    T::lit(g.c1) * a.b[0] + T::lit(g.c2) * a.b[1] + T::lit(g.c3) * a.b[2]
}

/// Equivalent control (paper eq. "cueq"), the `u` with `Ṡ_c = 0`:
/// `u_eq = -[α ṡ + c1 (f_x - xdd_r) + c2 (f_y - ydd_r) + c3 (f_z - zdd_r)]
///         / (c1 b_x + c2 b_y + c3 b_z)`.
pub fn chsmc_equivalent<T: Real>(
    g: &ChsmcGains,
    e: &[T; 6],
    a: &AffineTerms<T>,
    r: &RefSample<T>,
) -> T {
    let sd = chsmc_surfaces(g, e)[1];
    -(T::lit(g.alpha) * sd
        + T::lit(g.c1) * (a.f[0] - r.acc[0])
        + T::lit(g.c2) * (a.f[1] - r.acc[1])
        + T::lit(g.c3) * (a.f[2] - r.acc[2]))
        / chsmc_denominator(g, a)
}

/// Switching control (paper eq. "cusw"): `u_sw = -(K σ + η sat(σ)) / den`
/// with σ = S_c (paper) or s (published model), see [`ChsmcSwitching`].
pub fn chsmc_switching<T: Real>(g: &ChsmcGains, surfaces: &[T; 3], a: &AffineTerms<T>) -> T {
    let sigma = match g.switching {
        ChsmcSwitching::Sc => surfaces[2],
        ChsmcSwitching::S => surfaces[0],
    };
    -(T::lit(g.k) * sigma + T::lit(g.eta) * sat(sigma)) / chsmc_denominator(g, a)
}

/// CHSMC thrust `u = u_eq + u_sw` (paper eqs. (80)–(84), `controlchsmc`);
/// with the paper's switching it enforces `Ṡ_c = -K S_c - η sat(S_c)`.
/// Returns the thrust command Fz (N) and `[s, ṡ, S_c]`.
pub fn chsmc_thrust<T: Real>(
    g: &ChsmcGains,
    e: &[T; 6],
    a: &AffineTerms<T>,
    r: &RefSample<T>,
) -> (T, [T; 3]) {
    let s = chsmc_surfaces(g, e);
    (chsmc_equivalent(g, e, a, r) + chsmc_switching(g, &s, a), s)
}

/// CHSMC position law with the shared PD-SMC attitude loop.
pub type Chsmc<T = f64> = Hsmc<ChsmcGains, T>;

impl PositionLaw for ChsmcGains {
    #[inline(always)]
    fn thrust<T: Real>(
        &self,
        e: &[T; 6],
        a: &AffineTerms<T>,
        r: &RefSample<T>,
    ) -> (T, Surfaces<T>) {
        let (u, s) = chsmc_thrust(self, e, a, r);
        (u, Surfaces::new(&s))
    }
    fn top_surface<T: Real>(&self, e: &[T; 6]) -> T {
        chsmc_surfaces(self, e)[2]
    }
}

impl Validate for ChsmcGains {
    /// `α > 0` makes `S_c = α s + ṡ` drive s to zero; `c3 != 0` keeps the
    /// denominator `c1 b_x + c2 b_y + c3 b_z` away from zero at level hover;
    /// `K, η >= 0` give `V̇ <= 0`.
    fn validate(&self) -> Result<(), GainError> {
        check("c1", self.c1, Rule::Finite, "")?;
        check("c2", self.c2, Rule::Finite, "")?;
        check(
            "c3",
            self.c3,
            Rule::NonZero,
            "it divides the law at level hover",
        )?;
        check(
            "alpha",
            self.alpha,
            Rule::Positive,
            "S_c = alpha s + ṡ drives s to 0 only for alpha > 0",
        )?;
        check("k", self.k, Rule::NonNegative, "")?;
        check("eta", self.eta, Rule::NonNegative, "")
    }
}

impl super::gains::Tunable for ChsmcGains {
    const TUNABLE: &'static [super::gains::TunableGain] = {
        use super::gains::TunableGain;
        &[
            TunableGain::scalar("c1"),
            TunableGain::scalar("c2"),
            TunableGain::scalar("c3"),
            TunableGain::scalar("alpha"),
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
    fn law_enforces_the_reaching_law_on_sc() {
        let g = ChsmcGains::default();
        let (x, r) = (tilted_state(), reference());
        let e = position_errors(&x, &r);
        let (u, s) = chsmc_thrust(&g, &e, &terms(&x), &r);
        let ed = error_rates(&x, &r, u);
        // Ṡ_c = α ṡ + s̈ with s̈ = c1 ė2 + c2 ė4 + c3 ė6.
        let sc_dot =
            g.alpha * chsmc_surfaces(&g, &e)[1] + g.c1 * ed[1] + g.c2 * ed[3] + g.c3 * ed[5];
        let want = -g.k * s[2] - g.eta * sat(s[2]);
        assert!((sc_dot - want).abs() < 1e-9, "{sc_dot} vs {want}");
    }

    #[test]
    fn reaching_law_inside_and_outside_the_boundary_layer() {
        let g = ChsmcGains::default();
        assert_reaching_law(&g, g.k, g.eta);
    }

    #[test]
    fn published_switching_acts_on_s() {
        let (x, r) = (tilted_state(), reference());
        let a = terms(&x);
        let e = position_errors(&x, &r);
        let g = ChsmcGains {
            switching: ChsmcSwitching::S,
            ..ChsmcGains::default()
        };
        let s = chsmc_surfaces(&g, &e);
        let den = g.c1 * a.b[0] + g.c2 * a.b[1] + g.c3 * a.b[2];
        let want = -(g.k * s[0] + g.eta * sat(s[0])) / den;
        assert!((chsmc_switching(&g, &s, &a) - want).abs() < 1e-12);
    }
}
