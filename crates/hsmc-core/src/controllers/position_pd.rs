//! The position PD of the attitude loop every position law shares
//! (paper eqs. (49), (50), paper-model.md §4): it turns the position error
//! into the roll and pitch references the PD-SMC law ([`super::pd_smc`])
//! tracks, with their first two derivatives.

use super::gains::{check_each, GainError, Rule, Validate};
use crate::math::{cos, sin};
use crate::model::{thrust_direction, thrust_direction_rate};
use crate::params::VehicleParams;
use crate::real::Real;
use crate::reference::RefSample;
use crate::{idx, State};

/// Gains of the position PD that produces phi_r, theta_r.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields, default))]
pub struct PositionPdGains {
    /// [kpx, kpy] (rad/m).
    pub kp: [f64; 2],
    /// [kdx, kdy] (rad·s/m).
    pub kd: [f64; 2],
    /// Rotate the position error into the yaw frame (the published model
    /// ignores psi, which couples x and y whenever psi ≠ 0).
    pub yaw_frame: bool,
    /// Damp the velocity error `xd_r - xd` instead of `-xd` (the published
    /// model's set-point form).
    pub reference_velocity: bool,
    /// Where the PD's velocity comes from.
    pub velocity_source: VelocitySource,
    /// How phid_r, thetad_r (and phidd_r, thetadd_r) are obtained.
    pub rate_references: RateReferences,
}

/// Velocity used by the position PD.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum VelocitySource {
    /// The EKF's velocity estimate.
    #[default]
    Estimate,
    /// Backward difference of the estimated position over one period (the
    /// published CHSMC and IHSMC models).
    PositionDifference,
}

/// How the attitude references' derivatives are computed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum RateReferences {
    /// Chain rule through the model ([`pd_attitude_reference`]).
    #[default]
    Analytic,
    /// Backward differences of phi_r, theta_r over one period (and of their
    /// differences for the second derivative), as the published model.
    BackwardDifference,
}

impl Default for PositionPdGains {
    fn default() -> Self {
        Self {
            kp: [0.1, 0.1],
            kd: [0.15, 0.15],
            yaw_frame: true,
            reference_velocity: true,
            velocity_source: VelocitySource::Estimate,
            rate_references: RateReferences::Analytic,
        }
    }
}

/// Attitude reference `[phi_r, theta_r, psi_r]` with its first two derivatives.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct AttitudeReference<T: Real = f64> {
    pub angle: [T; 3],
    pub rate: [T; 3],
    pub accel: [T; 3],
}

/// Roll/pitch references (rad) from the position PD (paper eqs. (49), (50),
/// sign-corrected as in the published model, see docs/deviations.md):
///
/// `a = kp (p_r - p) + kd (v_r - v)` per axis, then, inverting the
/// small-angle thrust map `[xdd, ydd] ∝ [[c, s], [s, -c]] [theta, phi]`,
/// `theta_r = c a_x + s a_y`, `phi_r = s a_x - c a_y` with `c, s` of psi
/// (psi = 0 reproduces `theta_r = kpx ex - kdx xd`, `phi_r = -kpy ey + kdy yd`).
///
/// The derivatives are analytic: the chain rule with the model's
/// acceleration and jerk at thrust `fz` held, `psi_acc` the current yaw
/// acceleration estimate; no numerical differentiation.
#[inline(always)]
pub fn pd_attitude_reference<T: Real>(
    g: &PositionPdGains,
    x: &State<T>,
    r: &RefSample<T>,
    fz: T,
    psi_acc: T,
    p: &VehicleParams<T>,
) -> AttitudeReference<T> {
    let angles = [x[idx::PHI], x[idx::THETA], x[idx::PSI]];
    let rates = [x[idx::PHID], x[idx::THETAD], x[idx::PSID]];
    let vel = [x[idx::XD], x[idx::YD]];
    let d = thrust_direction(angles[0], angles[1], angles[2]);
    let dd = thrust_direction_rate(angles, rates);
    let vr = if g.reference_velocity {
        T::one()
    } else {
        T::zero()
    };
    let mut a = [T::zero(); 2];
    let mut ad = [T::zero(); 2];
    let mut add = [T::zero(); 2];
    for i in 0..2 {
        let k_drag = p.drag[i] / p.mass;
        let acc = -k_drag * vel[i] + d[i] * fz / p.mass;
        let jerk = -k_drag * acc + dd[i] * fz / p.mass;
        a[i] = T::lit(g.kp[i]) * (r.pos[i] - x[i]) + T::lit(g.kd[i]) * (vr * r.vel[i] - vel[i]);
        ad[i] = T::lit(g.kp[i]) * (r.vel[i] - vel[i]) + T::lit(g.kd[i]) * (vr * r.acc[i] - acc);
        add[i] = T::lit(g.kp[i]) * (r.acc[i] - acc) + T::lit(g.kd[i]) * (vr * r.jerk[i] - jerk);
    }
    let (psi, w, wd) = if g.yaw_frame {
        (angles[2], rates[2], psi_acc)
    } else {
        (T::zero(), T::zero(), T::zero())
    };
    let (s, c) = (sin(psi), cos(psi));
    let theta_r = c * a[0] + s * a[1];
    let phi_r = s * a[0] - c * a[1];
    let theta_rd = c * ad[0] + s * ad[1] - w * phi_r;
    let phi_rd = s * ad[0] - c * ad[1] + w * theta_r;
    let theta_rdd = c * add[0] + s * add[1]
        - T::lit(2.0) * w * (s * ad[0] - c * ad[1])
        - wd * phi_r
        - w * w * theta_r;
    let phi_rdd =
        s * add[0] - c * add[1] + T::lit(2.0) * w * (c * ad[0] + s * ad[1]) + wd * theta_r
            - w * w * phi_r;
    AttitudeReference {
        angle: [phi_r, theta_r, r.pos[3]],
        rate: [phi_rd, theta_rd, r.vel[3]],
        accel: [phi_rdd, theta_rdd, r.acc[3]],
    }
}

/// The position PD with the memory its published variants need (previous
/// position and attitude references for backward differences).
#[derive(Clone, Debug)]
pub struct PdReferenceGenerator<T: Real = f64> {
    pub gains: PositionPdGains,
    ts: T,
    prev_pos: Option<[T; 2]>,
    prev_angle: Option<[T; 2]>,
    prev_rate: Option<[T; 2]>,
}

impl<T: Real> PdReferenceGenerator<T> {
    pub fn new(gains: PositionPdGains, ts: T) -> Self {
        Self {
            gains,
            ts,
            prev_pos: None,
            prev_angle: None,
            prev_rate: None,
        }
    }

    pub fn reset(&mut self) {
        self.prev_pos = None;
        self.prev_angle = None;
        self.prev_rate = None;
    }

    /// Attitude reference for this step (see [`pd_attitude_reference`]);
    /// backward differences are zero on the first step.
    #[inline(always)]
    pub fn update(
        &mut self,
        x: &State<T>,
        r: &RefSample<T>,
        fz: T,
        psi_acc: T,
        p: &VehicleParams<T>,
    ) -> AttitudeReference<T> {
        let xv = match self.gains.velocity_source {
            VelocitySource::Estimate => *x,
            VelocitySource::PositionDifference => self.published_velocity(x),
        };
        let a = pd_attitude_reference(&self.gains, &xv, r, fz, psi_acc, p);
        match self.gains.rate_references {
            RateReferences::Analytic => a,
            RateReferences::BackwardDifference => self.published_rate_references(a),
        }
    }

    /// The published CHSMC and IHSMC models' PD velocity: `x` with ẋ, ẏ
    /// replaced by backward differences of the estimated position (zero on
    /// the first step).
    fn published_velocity(&mut self, x: &State<T>) -> State<T> {
        let mut xv = *x;
        let pos = [x[idx::X], x[idx::Y]];
        let v = self.prev_pos.map_or([T::zero(); 2], |q| {
            [(pos[0] - q[0]) / self.ts, (pos[1] - q[1]) / self.ts]
        });
        xv[idx::XD] = v[0];
        xv[idx::YD] = v[1];
        self.prev_pos = Some(pos);
        xv
    }

    /// The published models' roll and pitch reference rates: backward
    /// differences of phi_r, theta_r, and of those for the accelerations
    /// (zero on the first step), in place of the analytic ones of `a`.
    fn published_rate_references(&mut self, mut a: AttitudeReference<T>) -> AttitudeReference<T> {
        let ang = [a.angle[0], a.angle[1]];
        let rate = self.prev_angle.map_or([T::zero(); 2], |q| {
            [(ang[0] - q[0]) / self.ts, (ang[1] - q[1]) / self.ts]
        });
        let acc = self.prev_rate.map_or([T::zero(); 2], |q| {
            [(rate[0] - q[0]) / self.ts, (rate[1] - q[1]) / self.ts]
        });
        self.prev_angle = Some(ang);
        self.prev_rate = Some(rate);
        a.rate[..2].copy_from_slice(&rate);
        a.accel[..2].copy_from_slice(&acc);
        a
    }
}

impl Validate for PositionPdGains {
    fn validate(&self) -> Result<(), GainError> {
        check_each("kp", &self.kp, Rule::Finite, "")?;
        check_each("kd", &self.kd, Rule::Finite, "")
    }
}

impl super::gains::Tunable for PositionPdGains {
    const TUNABLE: &'static [super::gains::TunableGain] = {
        use super::gains::TunableGain;
        &[
            TunableGain::elements("kp", &[0, 1]),
            TunableGain::elements("kd", &[0, 1]),
        ]
    };
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{dynamics, Disturbance};
    use crate::reference::{Reference, Scenario};
    use crate::Input;

    /// The analytic derivatives of the PD references against central finite
    /// differences along the model's flow (thrust and torques held).
    #[test]
    fn attitude_reference_derivatives_follow_the_chain_rule() {
        let p = VehicleParams::default();
        let g = PositionPdGains::default();
        let sc = Scenario::Trajectory;
        let mut x = State::zeros();
        let vals = [
            0.3, -0.2, 1.0, 0.05, -0.04, 0.7, 0.5, -0.3, 0.2, 0.3, -0.2, 0.4,
        ];
        for i in 0..12 {
            x[i] = vals[i];
        }
        let u = Input::new(21.0, 0.0, 0.0, 1e-3);
        let flow = |x: &State| dynamics(x, &u, &p, &Disturbance::default());
        let psi_acc_of = |x: &State| flow(x)[idx::PSID];
        let t = 3.3;
        let h = 1e-5;
        let at = |x: &State, t: f64| {
            pd_attitude_reference(&g, x, &sc.sample(t), u[0], psi_acc_of(x), &p)
        };
        // Second-order accurate flow step both ways.
        let step = |x: &State, h: f64| {
            let k1 = flow(x);
            let k2 = flow(&(x + k1 * h));
            x + (k1 + k2) * (0.5 * h)
        };
        let (xm, x0, xp) = (step(&x, -h), x, step(&x, h));
        let (rm, r0, rp) = (at(&xm, t - h), at(&x0, t), at(&xp, t + h));
        for i in 0..2 {
            let rate_fd = (rp.angle[i] - rm.angle[i]) / (2.0 * h);
            let acc_fd = (rp.rate[i] - rm.rate[i]) / (2.0 * h);
            assert!(
                (rate_fd - r0.rate[i]).abs() < 1e-6,
                "rate {i}: {rate_fd} vs {}",
                r0.rate[i]
            );
            assert!(
                (acc_fd - r0.accel[i]).abs() < 1e-5,
                "accel {i}: {acc_fd} vs {}",
                r0.accel[i]
            );
        }
    }

    #[test]
    fn zero_yaw_reproduces_the_published_sign_convention() {
        let p = VehicleParams::default();
        let g = PositionPdGains {
            reference_velocity: false,
            ..PositionPdGains::default()
        };
        let mut x = State::zeros();
        x[idx::X] = 1.0;
        x[idx::Y] = 2.0;
        x[idx::XD] = 0.3;
        x[idx::YD] = -0.4;
        let r = RefSample::hold([3.0, 5.0, 0.0, 0.0]);
        let a = pd_attitude_reference(&g, &x, &r, p.hover_thrust(), 0.0, &p);
        assert!((a.angle[1] - (0.1 * 2.0 - 0.15 * 0.3)).abs() < 1e-12);
        assert!((a.angle[0] - (-0.1 * 3.0 + 0.15 * -0.4)).abs() < 1e-12);
    }
}
