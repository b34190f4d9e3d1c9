//! Aggregated hierarchical SMC (AHSMC, paper §5 "aggregated").

use super::gains::{check, GainError, Rule, Validate};
use super::{Hsmc, PositionLaw, Surfaces};
use crate::math::sat;
use crate::model::AffineTerms;
use crate::real::Real;
use crate::reference::RefSample;

#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields, default))]
pub struct AhsmcGains {
    pub c1: f64,
    pub c2: f64,
    pub c3: f64,
    pub lambda1: f64,
    pub lambda2: f64,
    /// K_a of the reaching law.
    pub k: f64,
    pub eta: f64,
}

impl Default for AhsmcGains {
    fn default() -> Self {
        Self {
            c1: 0.05,
            c2: 0.05,
            c3: 1.0,
            lambda1: 0.05,
            lambda2: 0.05,
            k: 0.34,
            eta: 0.25,
        }
    }
}

/// Surfaces of the aggregated hierarchy (paper eqs. "s1-s3", "S1-S3"):
/// `s1 = c1 e1 + e2`, `s2 = c2 e3 + e4`, `s3 = c3 e5 + e6`,
/// `S1 = s1`, `S2 = λ1 S1 + s2`, `S3 = λ2 S2 + s3`.
/// Returns `[s1, s2, s3, S2, S3]`.
pub fn ahsmc_surfaces<T: Real>(g: &AhsmcGains, e: &[T; 6]) -> [T; 5] {
    let s1 = T::lit(g.c1) * e[0] + e[1];
    let s2 = T::lit(g.c2) * e[2] + e[3];
    let s3 = T::lit(g.c3) * e[4] + e[5];
    let big2 = T::lit(g.lambda1) * s1 + s2;
    let big3 = T::lit(g.lambda2) * big2 + s3;
    [s1, s2, s3, big2, big3]
}

/// Per-axis "numerators" `-c e_rate + dd_r - f` of the equivalent controls
/// `u_eq = numerator / b` (paper eq. "ueq").
fn equivalent_numerators<T: Real>(
    g: &AhsmcGains,
    e: &[T; 6],
    a: &AffineTerms<T>,
    r: &RefSample<T>,
) -> [T; 3] {
    [
        -T::lit(g.c1) * e[1] + r.acc[0] - a.f[0],
        -T::lit(g.c2) * e[3] + r.acc[1] - a.f[1],
        -T::lit(g.c3) * e[5] + r.acc[2] - a.f[2],
    ]
}

/// AHSMC thrust in singularity-free form (the paper's law with the
/// equivalent controls summed over the common denominator, no division by
/// b_x or b_y, which vanish at level hover):
///
/// `u = [λ1λ2 (-c1 e2 + xdd_r - f_x) + λ2 (-c2 e4 + ydd_r - f_y)
///       + (-c3 e6 + zdd_r - f_z) - K S3 - η sat(S3)] / (λ1λ2 b_x + λ2 b_y + b_z)`.
///
/// Paper eqs. (58)–(63) (`controlahsmc`). It enforces `Ṡ3 = -K S3 - η sat(S3)`.
/// Returns `(u, surfaces)`: the thrust command Fz (N) and `[s1, s2, s3, S2, S3]`
/// (m/s for the lower surfaces with e in m and ė in m/s).
pub fn ahsmc_thrust<T: Real>(
    g: &AhsmcGains,
    e: &[T; 6],
    a: &AffineTerms<T>,
    r: &RefSample<T>,
) -> (T, [T; 5]) {
    let s = ahsmc_surfaces(g, e);
    let n = equivalent_numerators(g, e, a, r);
    let l12 = T::lit(g.lambda1) * T::lit(g.lambda2);
    let den = l12 * a.b[0] + T::lit(g.lambda2) * a.b[1] + a.b[2];
    let num = l12 * n[0] + T::lit(g.lambda2) * n[1] + n[2]
        - T::lit(g.k) * s[4]
        - T::lit(g.eta) * sat(s[4]);
    (num / den, s)
}

/// The paper's printed form `u = u_eqx + u_eqy + u_eqz + u_sw` with
/// `u_eq_i = (-c_i e + dd_r - f_i)/b_i` and
/// `u_sw = -[λ1λ2 b_x (u_eqy + u_eqz) + λ2 b_y (u_eqx + u_eqz) + b_z (u_eqx + u_eqy)
///           + K S3 + η sat(S3)] / (λ1λ2 b_x + λ2 b_y + b_z)`.
/// Undefined where b_x or b_y is zero; kept to test [`ahsmc_thrust`] against.
pub fn ahsmc_thrust_paper_form<T: Real>(
    g: &AhsmcGains,
    e: &[T; 6],
    a: &AffineTerms<T>,
    r: &RefSample<T>,
) -> T {
    let s = ahsmc_surfaces(g, e);
    let n = equivalent_numerators(g, e, a, r);
    let (ux, uy, uz) = (n[0] / a.b[0], n[1] / a.b[1], n[2] / a.b[2]);
    let l12 = T::lit(g.lambda1) * T::lit(g.lambda2);
    let den = l12 * a.b[0] + T::lit(g.lambda2) * a.b[1] + a.b[2];
    let usw = -(l12 * a.b[0] * (uy + uz)
        + T::lit(g.lambda2) * a.b[1] * (ux + uz)
        + a.b[2] * (ux + uy)
        + T::lit(g.k) * s[4]
        + T::lit(g.eta) * sat(s[4]))
        / den;
    ux + uy + uz + usw
}

/// AHSMC position law with the shared PD-SMC attitude loop.
pub type Ahsmc<T = f64> = Hsmc<AhsmcGains, T>;

impl PositionLaw for AhsmcGains {
    #[inline(always)]
    fn thrust<T: Real>(
        &self,
        e: &[T; 6],
        a: &AffineTerms<T>,
        r: &RefSample<T>,
    ) -> (T, Surfaces<T>) {
        let (u, s) = ahsmc_thrust(self, e, a, r);
        (u, Surfaces::new(&s))
    }
    fn top_surface<T: Real>(&self, e: &[T; 6]) -> T {
        ahsmc_surfaces(self, e)[4]
    }
}

impl Validate for AhsmcGains {
    /// `c_i > 0` makes each `s_i = c_i e + ė` Hurwitz; `K, η >= 0` give
    /// `V̇ = -K S3² - η S3 sat(S3) <= 0` (paper's Lyapunov argument).
    fn validate(&self) -> Result<(), GainError> {
        const HURWITZ: &str = "the surface s = c e + ė converges only for c > 0";
        check("c1", self.c1, Rule::Positive, HURWITZ)?;
        check("c2", self.c2, Rule::Positive, HURWITZ)?;
        check("c3", self.c3, Rule::Positive, HURWITZ)?;
        check("lambda1", self.lambda1, Rule::Finite, "")?;
        check("lambda2", self.lambda2, Rule::Finite, "")?;
        check("k", self.k, Rule::NonNegative, "")?;
        check("eta", self.eta, Rule::NonNegative, "")
    }
}

impl super::gains::Tunable for AhsmcGains {
    const TUNABLE: &'static [super::gains::TunableGain] = {
        use super::gains::TunableGain;
        &[
            TunableGain::scalar("c1"),
            TunableGain::scalar("c2"),
            TunableGain::scalar("c3"),
            TunableGain::scalar("lambda1"),
            TunableGain::scalar("lambda2"),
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
    use crate::State;

    #[test]
    fn singularity_free_form_equals_the_papers_form() {
        let g = AhsmcGains::default();
        let (x, r) = (tilted_state(), reference());
        let a = terms(&x);
        assert!(a.b[0].abs() > 1e-2 && a.b[1].abs() > 1e-2);
        let e = position_errors(&x, &r);
        let (u, _) = ahsmc_thrust(&g, &e, &a, &r);
        let u_paper = ahsmc_thrust_paper_form(&g, &e, &a, &r);
        assert!(
            (u - u_paper).abs() < 1e-9 * u.abs().max(1.0),
            "{u} vs {u_paper}"
        );
    }

    #[test]
    fn law_enforces_the_reaching_law_on_s3() {
        let g = AhsmcGains::default();
        let (x, r) = (tilted_state(), reference());
        let e = position_errors(&x, &r);
        let (u, s) = ahsmc_thrust(&g, &e, &terms(&x), &r);
        let ed = error_rates(&x, &r, u);
        let s_dot = ahsmc_surfaces(&g, &ed); // linear in e: rates of the surfaces
        let big3_dot = g.lambda2 * (g.lambda1 * (g.c1 * ed[0] + ed[1]) + g.c2 * ed[2] + ed[3])
            + g.c3 * ed[4]
            + ed[5];
        assert!((s_dot[4] - big3_dot).abs() < 1e-12);
        let want = -g.k * s[4] - g.eta * sat(s[4]);
        assert!((big3_dot - want).abs() < 1e-9, "{big3_dot} vs {want}");
    }

    #[test]
    fn reaching_law_inside_and_outside_the_boundary_layer() {
        let g = AhsmcGains::default();
        assert_reaching_law(&g, g.k, g.eta);
    }

    #[test]
    fn level_hover_is_not_singular() {
        let g = AhsmcGains::default();
        let x = State::zeros();
        let r = RefSample::hold([1.0, 1.0, 1.0, 0.0]);
        let (u, _) = ahsmc_thrust(&g, &position_errors(&x, &r), &terms(&x), &r);
        assert!(u.is_finite() && u > 0.0);
    }
}
