//! The attitude sliding-mode law of the PD-SMC-AC (paper eqs. (37)–(48),
//! paper-model.md §4): one surface and torque per angle.

use super::gains::{check_each, GainError, Rule, Validate};
use super::position_pd::AttitudeReference;
use crate::math::{sat, wrap_angle};
use crate::model::affine_terms;
use crate::params::VehicleParams;
use crate::real::Real;
use crate::{idx, State};

/// Gains of the attitude sliding-mode law.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields, default))]
pub struct PdSmcGains {
    /// Surface slopes [c_phi, c_theta, c_psi].
    pub c: [f64; 3],
    /// Switching gains [K_phi, K_theta, K_psi].
    pub k: [f64; 3],
    /// Include the reference acceleration `add_r` (the published HSMC models
    /// drop it for phi and theta).
    pub reference_acceleration: bool,
    /// Compute the law with the plant's inertias (default) or with `inertia`.
    pub use_plant_inertia: bool,
    /// Controller inertias used when `use_plant_inertia` is false (defaults
    /// to the published model's mismatched values).
    pub inertia: [f64; 3],
}

impl Default for PdSmcGains {
    fn default() -> Self {
        Self {
            c: [3.5, 3.5, 0.5],
            k: [0.4, 0.4, 0.2],
            reference_acceleration: true,
            use_plant_inertia: true,
            inertia: VehicleParams::PUBLISHED_CONTROLLER_INERTIA,
        }
    }
}

impl Validate for PdSmcGains {
    /// `K >= 0` gives `V̇ = -s² - K s sat(s) <= 0` (paper §4).
    fn validate(&self) -> Result<(), GainError> {
        check_each("c", &self.c, Rule::Finite, "")?;
        check_each("k", &self.k, Rule::NonNegative, "")?;
        check_each("inertia", &self.inertia, Rule::Positive, "")
    }
}

impl PdSmcGains {
    /// The inertias the law is computed with.
    pub fn law_inertia<T: Real>(&self, p: &VehicleParams<T>) -> [T; 3] {
        if self.use_plant_inertia {
            p.inertia
        } else {
            self.inertia.map(T::lit)
        }
    }
}

/// Attitude sliding surface `s_a = c_a e + ed` (paper eq. "sa", §4).
#[inline]
pub fn attitude_surface<T: Real>(c: T, e: T, ed: T) -> T {
    c * e + ed
}

/// Attitude SMC torque for one angle (paper eq. "ua", §4):
/// `u = (-c e - (c + 1) ed - f - K sat(s) + add_r) / b`, which gives
/// `sdot = -s - K sat(s)` and `Vdot = -s² - K s sat(s)` (paper eqs. (40),
/// (47), (48)). Angles in rad, rates in rad/s, `b` in 1/(kg·m²); returns
/// the torque in N·m.
#[inline]
pub fn attitude_torque<T: Real>(c: T, k: T, e: T, ed: T, f: T, b: T, add_r: T) -> T {
    let s = attitude_surface(c, e, ed);
    (-c * e - (c + T::one()) * ed - f - k * sat(s) + add_r) / b
}

/// Torques [C1, C2, C3] (N·m) and surfaces [s_phi, s_theta, s_psi] (rad/s)
/// of the PD-SMC (paper eqs. (37)–(48)).
#[inline(always)]
pub fn pd_smc_attitude<T: Real>(
    g: &PdSmcGains,
    x: &State<T>,
    aref: &AttitudeReference<T>,
    p: &VehicleParams<T>,
) -> ([T; 3], [T; 3]) {
    let inertia = g.law_inertia(p);
    let terms = affine_terms(x, p, &inertia);
    let mut torques = [T::zero(); 3];
    let mut surfaces = [T::zero(); 3];
    for i in 0..3 {
        let mut e = x[idx::PHI + i] - aref.angle[i];
        if i == 2 {
            e = wrap_angle(e);
        }
        let ed = x[idx::PHID + i] - aref.rate[i];
        let add_r = if g.reference_acceleration || i == 2 {
            aref.accel[i]
        } else {
            T::zero()
        };
        surfaces[i] = attitude_surface(T::lit(g.c[i]), e, ed);
        torques[i] = attitude_torque(
            T::lit(g.c[i]),
            T::lit(g.k[i]),
            e,
            ed,
            terms.f[3 + i],
            terms.b[3 + i],
            add_r,
        );
    }
    (torques, surfaces)
}

impl super::gains::Tunable for PdSmcGains {
    const TUNABLE: &'static [super::gains::TunableGain] = {
        use super::gains::TunableGain;
        &[
            TunableGain::elements("c", &[0, 1]),
            TunableGain::elements("c", &[2]),
            TunableGain::elements("k", &[0, 1]),
            TunableGain::elements("k", &[2]),
        ]
    };
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::controllers::test_support::reaching_rate;
    use crate::model::{dynamics, Disturbance};
    use crate::Input;

    /// The law's torques at `x` applied to the model: the surfaces `s` and
    /// their rates `ṡ = c ė + ë` along the closed loop.
    fn closed_loop_surface_rates(x: &State, aref: &AttitudeReference) -> ([f64; 3], [f64; 3]) {
        let (p, g) = (VehicleParams::default(), PdSmcGains::default());
        let (tq, s) = pd_smc_attitude(&g, x, aref, &p);
        let xdot = dynamics(
            x,
            &Input::new(19.0, tq[0], tq[1], tq[2]),
            &p,
            &Disturbance::default(),
        );
        let sdot = core::array::from_fn(|i| {
            g.c[i] * (xdot[idx::PHI + i] - aref.rate[i]) + (xdot[idx::PHID + i] - aref.accel[i])
        });
        (s, sdot)
    }

    /// With the law's own inertias, the closed-loop surface obeys
    /// sdot = -s - K sat(s) exactly (the design equation of §4).
    #[test]
    fn attitude_law_enforces_its_reaching_law() {
        let g = PdSmcGains::default();
        let mut x = State::zeros();
        x[idx::PHI] = 0.2;
        x[idx::THETA] = -0.1;
        x[idx::PSI] = 0.3;
        x[idx::PHID] = 0.5;
        x[idx::THETAD] = -0.7;
        x[idx::PSID] = 0.2;
        let aref = AttitudeReference {
            angle: [0.05, 0.02, 0.5],
            rate: [0.1, -0.1, 0.0],
            accel: [0.3, 0.2, 0.0],
        };
        let (s, sdot) = closed_loop_surface_rates(&x, &aref);
        for i in 0..3 {
            let want = -s[i] - g.k[i] * sat(s[i]);
            assert!(
                (sdot[i] - want).abs() < 1e-9,
                "axis {i}: {} vs {want}",
                sdot[i]
            );
        }
    }

    /// The attitude reaching law `ṡ = -s - K sat(s)` written out by region
    /// (`reaching_rate` with unit linear gain), near the surface (|s| < 1)
    /// and far from it (|s| > 1).
    #[test]
    fn attitude_reaching_law_inside_and_outside_the_boundary_layer() {
        let g = PdSmcGains::default();
        for (rate, inside) in [(0.05, true), (4.0, false)] {
            let mut x = State::zeros();
            x[idx::PHI] = 0.1;
            x[idx::THETA] = -0.05;
            x[idx::PSI] = 0.3;
            x[idx::PHID] = rate;
            x[idx::THETAD] = -rate;
            x[idx::PSID] = rate;
            let aref = AttitudeReference {
                angle: [0.05, 0.02, 0.25],
                rate: [0.0; 3],
                accel: [0.0; 3],
            };
            let (s, sdot) = closed_loop_surface_rates(&x, &aref);
            for i in 0..3 {
                assert_eq!(s[i].abs() < 1.0, inside, "axis {i}: s = {}", s[i]);
                let want = reaching_rate(1.0, g.k[i], s[i]);
                assert!(
                    (sdot[i] - want).abs() < 1e-9,
                    "axis {i}: {} vs {want}",
                    sdot[i]
                );
            }
        }
    }
}
