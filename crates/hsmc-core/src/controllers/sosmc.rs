//! SO-SMC-EKF baseline (paper §6, after Zheng, Xiong and Luo 2014): sliding
//! mode with the exponential reaching law `ṡ = -ε sign(s) - η s` on four
//! surfaces, the x/theta and y/phi subsystems coupled in one surface each.
//! It uses sign(), not sat(): it chatters by design.

use super::attitude::{PdReferenceGenerator, PositionPdGains};
use super::gains::{check, check_each, GainError, Rule, Validate};
use super::{ControlOutput, Controller, SharedGains, Surfaces, TableEntry};
use crate::math::{cos, sign, sin, wrap_angle};
use crate::model::affine_terms;
use crate::params::VehicleParams;
use crate::real::Real;
use crate::reference::RefSample;
use crate::{idx, Input, State};

/// Paper table. `c[0..4]` weight the x/theta surface (x velocity, x, theta
/// rate, theta), `c[4..8]` the y/phi surface; `eps` (switching gain) and
/// `eta` (linear gain) are per surface [z, x/theta, y/phi, psi]. ε as the
/// switching gain is the exponential reaching law's usual notation, and it
/// is what the published model does: its first commands match the table's
/// values only this way round (docs/deviations.md).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields, default))]
pub struct SosmcGains {
    pub c: [f64; 8],
    pub c_z: f64,
    pub c_psi: f64,
    pub eta: [f64; 4],
    pub eps: [f64; 4],
    /// Published model's y/phi surface: `+c6 (y_r - y)` (and `+c5` on the
    /// velocity error) instead of the error along phi's thrust direction.
    pub published_y_sign: bool,
    /// Where xdd, ydd in the surfaces' rates come from.
    pub acceleration_source: AccelerationSource,
    /// Cancel the gyroscopic terms f_phi, f_theta, f_psi (d2..d4) in the
    /// [roll, pitch, yaw] laws; the published model leaves f_psi out.
    pub gyroscopic_terms: [bool; 3],
}

/// Source of the translational acceleration in the SO-SMC surfaces' rates.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum AccelerationSource {
    /// The model, `f + b Fz` at the estimate.
    #[default]
    Model,
    /// Backward difference of the estimated velocities (published model).
    VelocityDifference,
}

impl Default for SosmcGains {
    fn default() -> Self {
        Self {
            c: [0.02, 0.01, 0.2, 0.3, 0.05, 0.01, 0.2, 0.3],
            c_z: 2.5,
            c_psi: 0.25,
            eta: [2.0, 5.0, 5.0, 2.0],
            eps: [1.7, 1.5, 1.5, 1.2],
            published_y_sign: false,
            acceleration_source: AccelerationSource::Model,
            gyroscopic_terms: [true; 3],
        }
    }
}

/// Fully actuated surface `s = c e + ė` with `e = ref - actual` (paper "s1", "s4").
#[inline]
pub fn sosmc_surface<T: Real>(c: T, e: T, ed: T) -> T {
    c * e + ed
}

/// Coupled surface of an underactuated pair (paper "s2", "s3"):
/// `s = c_a ė_p + c_b e_p + c_c ė_a + c_d e_a`, position error `e_p` along
/// the direction the angle accelerates the vehicle in, angle error `e_a`.
#[inline]
pub fn sosmc_coupled_surface<T: Real>(c: &[T], ep: T, epd: T, ea: T, ead: T) -> T {
    c[0] * epd + c[1] * ep + c[2] * ead + c[3] * ea
}

/// The published model's lateral acceleration: the backward difference of
/// the estimated velocity `vel` from `prev` (zero on the first step).
#[inline]
pub fn published_acceleration<T: Real>(vel: [T; 2], prev: Option<[T; 2]>, ts: T) -> [T; 2] {
    prev.map_or([T::zero(); 2], |q| {
        [(vel[0] - q[0]) / ts, (vel[1] - q[1]) / ts]
    })
}

/// Reaching term `ε sign(s) + η s` of `ṡ = -ε sign(s) - η s` (paper eqs.
/// (90)–(93)), in the units of ṡ.
#[inline]
pub fn sosmc_reaching<T: Real>(eps: T, eta: T, s: T) -> T {
    eps * sign(s) + eta * s
}

#[derive(Clone, Debug)]
pub struct Sosmc<T: Real = f64> {
    pub gains: SosmcGains,
    pd: PdReferenceGenerator<T>,
    vehicle: VehicleParams<T>,
    ts: T,
    prev_vel: Option<[T; 2]>,
    last_c3: T,
}

impl<T: Real> Sosmc<T> {
    pub fn new(gains: SosmcGains, pd: PositionPdGains, vehicle: VehicleParams<T>, ts: T) -> Self {
        Self {
            gains,
            pd: PdReferenceGenerator::new(pd, ts),
            vehicle,
            ts,
            prev_vel: None,
            last_c3: T::zero(),
        }
    }
}

impl<T: Real> TableEntry<T> for Sosmc<T> {
    type Gains = SosmcGains;
    fn build(gains: &SosmcGains, shared: &SharedGains, vehicle: &VehicleParams<T>, ts: T) -> Self {
        Sosmc::new(*gains, *shared.position_pd, *vehicle, ts)
    }
}

impl Validate for SosmcGains {
    /// `c[2]`, `c[6]` divide the coupled laws; `ε, η >= 0` make
    /// `s ṡ = -ε |s| - η s² <= 0` (the exponential reaching law's condition).
    fn validate(&self) -> Result<(), GainError> {
        check_each("c", &self.c, Rule::Finite, "")?;
        check(
            "c",
            self.c[2],
            Rule::NonZero,
            "c[2] and c[6] divide the law",
        )
        .map_err(|e| GainError {
            index: Some(2),
            ..e
        })?;
        check(
            "c",
            self.c[6],
            Rule::NonZero,
            "c[2] and c[6] divide the law",
        )
        .map_err(|e| GainError {
            index: Some(6),
            ..e
        })?;
        check("c_z", self.c_z, Rule::Finite, "")?;
        check("c_psi", self.c_psi, Rule::Finite, "")?;
        check_each("eta", &self.eta, Rule::NonNegative, "")?;
        check_each("eps", &self.eps, Rule::NonNegative, "")
    }
}

impl<T: Real> Controller<T> for Sosmc<T> {
    fn reset(&mut self) {
        self.last_c3 = T::zero();
        self.prev_vel = None;
        self.pd.reset();
    }
    #[inline(always)]
    fn update(&mut self, x: &State<T>, r: &RefSample<T>) -> ControlOutput<T> {
        let p = &self.vehicle;
        let g = &self.gains;
        let mut t = affine_terms(x, p, &p.inertia);
        for (i, on) in g.gyroscopic_terms.iter().enumerate() {
            if !on {
                t.f[3 + i] = T::zero();
            }
        }
        // Altitude: Fz = (c_z ėz + zdd_r - f_z + ε1 sign(s1) + η1 s1) / b_z,
        // which gives ṡ1 = -ε1 sign(s1) - η1 s1 (f_z includes -g - d1).
        let ez = r.pos[2] - x[idx::Z];
        let ezd = r.vel[2] - x[idx::ZD];
        let s1 = sosmc_surface(T::lit(g.c_z), ez, ezd);
        let fz_cmd = (T::lit(g.c_z) * ezd + r.acc[2] - t.f[2]
            + sosmc_reaching(T::lit(g.eps[0]), T::lit(g.eta[0]), s1))
            / t.b[2];
        // The PD references' derivatives use the thrust without its switching
        // part: the sign() term flips every period, and feeding that flip
        // into phid_r, thetad_r biases the lateral surfaces (docs/deviations.md).
        let fz = p.clamp_thrust(
            (T::lit(g.c_z) * ezd + r.acc[2] - t.f[2] + T::lit(g.eta[0]) * s1) / t.b[2],
        );
        let psi_acc = t.f[5] + t.b[5] * self.last_c3;
        let aref = self.pd.update(x, r, fz, psi_acc, p);
        // Position errors rotated into the yaw frame like the PD references:
        // theta accelerates along (c, s), phi along (s, -c).
        let psi = if self.pd.gains.yaw_frame {
            x[idx::PSI]
        } else {
            T::zero()
        };
        let (sp, cp) = (sin(psi), cos(psi));
        let vel = [x[idx::XD], x[idx::YD]];
        let acc = match g.acceleration_source {
            AccelerationSource::Model => [t.f[0] + t.b[0] * fz, t.f[1] + t.b[1] * fz],
            AccelerationSource::VelocityDifference => {
                published_acceleration(vel, self.prev_vel, self.ts)
            }
        };
        self.prev_vel = Some(vel);
        let e = [r.pos[0] - x[idx::X], r.pos[1] - x[idx::Y]];
        let ed = [r.vel[0] - x[idx::XD], r.vel[1] - x[idx::YD]];
        let edd = [r.acc[0] - acc[0], r.acc[1] - acc[1]];
        let y_dir = if g.published_y_sign {
            [-sp, cp]
        } else {
            [sp, -cp]
        };
        let dirs = [y_dir, [cp, sp]]; // [phi direction, theta direction]
        let mut tq = [T::zero(); 3];
        let mut s_pair = [T::zero(); 2];
        let c = g.c.map(T::lit);
        for (k, (dir, cs)) in [(dirs[1], &c[0..4]), (dirs[0], &c[4..8])]
            .into_iter()
            .enumerate()
        {
            // k = 0: x/theta surface driving C2; k = 1: y/phi surface driving C1.
            let axis = if k == 0 { 1 } else { 0 };
            let proj = |v: [T; 2]| dir[0] * v[0] + dir[1] * v[1];
            let ea = aref.angle[axis] - x[idx::PHI + axis];
            let ead = aref.rate[axis] - x[idx::PHID + axis];
            let s = sosmc_coupled_surface(cs, proj(e), proj(ed), ea, ead);
            // ṡ = c_a ë_p + c_b ė_p + c_c (add_r - f - b C) + c_d ė_a := -ε sign(s) - η s.
            let rest = cs[0] * proj(edd) + cs[1] * proj(ed) + cs[3] * ead;
            let reach = sosmc_reaching(T::lit(g.eps[1 + k]), T::lit(g.eta[1 + k]), s);
            tq[axis] = ((rest + reach) / cs[2] + aref.accel[axis] - t.f[3 + axis]) / t.b[3 + axis];
            s_pair[k] = s;
        }
        let epsi = wrap_angle(aref.angle[2] - x[idx::PSI]);
        let epsid = aref.rate[2] - x[idx::PSID];
        let s4 = sosmc_surface(T::lit(g.c_psi), epsi, epsid);
        tq[2] = (T::lit(g.c_psi) * epsid + aref.accel[2] - t.f[5]
            + sosmc_reaching(T::lit(g.eps[3]), T::lit(g.eta[3]), s4))
            / t.b[5];
        self.last_c3 = tq[2];
        ControlOutput {
            u: Input::<T>::new(fz_cmd, tq[0], tq[1], tq[2]),
            attitude_ref: aref.angle,
            surfaces: Surfaces::new(&[s1, s_pair[0], s_pair[1], s4]),
            top: None,
            lyapunov: None,
        }
    }
}

impl super::gains::Tunable for SosmcGains {
    const TUNABLE: &'static [super::gains::TunableGain] = {
        use super::gains::TunableGain;
        &[
            TunableGain::elements("c", &[0, 4]),
            TunableGain::elements("c", &[1, 5]),
            TunableGain::elements("c", &[2, 6]),
            TunableGain::elements("c", &[3, 7]),
            TunableGain::scalar("c_z"),
            TunableGain::scalar("c_psi"),
            TunableGain::elements("eta", &[0, 1, 2, 3]),
            TunableGain::elements("eps", &[0, 1, 2, 3]),
        ]
    };
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{dynamics, Disturbance};

    /// Each surface obeys ṡ = -ε sign(s) - η s under the commanded inputs
    /// (checked for the fully actuated z and psi surfaces, whose rates the
    /// model gives directly).
    #[test]
    fn altitude_and_yaw_follow_the_exponential_reaching_law() {
        let p = VehicleParams::default();
        let g = SosmcGains::default();
        let mut c = Sosmc::new(g, PositionPdGains::default(), p, 0.01);
        let mut x = State::zeros();
        x[idx::Z] = 0.5;
        x[idx::ZD] = 0.2;
        x[idx::PHI] = 0.05;
        x[idx::PSI] = 0.1;
        x[idx::PSID] = 0.3;
        let r = RefSample::hold([0.0, 0.0, 1.0, 0.4]);
        let out = c.update(&x, &r);
        let xd = dynamics(&x, &out.u, &p, &Disturbance::default());
        let s = out.surfaces.as_slice();
        let s1_dot = g.c_z * (-xd[idx::Z]) - xd[idx::ZD];
        assert!((s1_dot + g.eps[0] * sign(s[0]) + g.eta[0] * s[0]).abs() < 1e-9);
        let s4_dot = g.c_psi * (-xd[idx::PSI]) - xd[idx::PSID];
        assert!((s4_dot + g.eps[3] * sign(s[3]) + g.eta[3] * s[3]).abs() < 1e-9);
    }
}
