//! PID-EKF baseline (paper §6): PID on altitude plus hover thrust, PID on the
//! attitude errors, the same PD position loop for the attitude references.

use super::attitude::{PdReferenceGenerator, PositionPdGains};
use super::gains::{check, check_each, GainError, Rule, Validate};
use super::{ControlOutput, Controller, SharedGains, Surfaces, TableEntry};
use crate::math::wrap_angle;
use crate::model::affine_terms;
use crate::params::VehicleParams;
use crate::real::{clamp, Real};
use crate::reference::RefSample;
use crate::{idx, Input, State};

/// Paper table: kpz = 10, kdz = 12, kp_phi = kp_theta = 0.6, kd = 0.4,
/// kp_psi = 0.4, kd_psi = 0.3, integral gains 0 — except kd_phi = kd_theta,
/// lowered from 0.4 to 0.25: at Ts = 0.01 s the rate loop's discrete pole is
/// `1 - kd Ts / I`, which is -1.68 for kd = 0.4, I = 0.00149 (unstable; any
/// kd above 2 I / Ts = 0.298 diverges). See docs/deviations.md.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields, default))]
pub struct PidGains {
    pub structure: PidStructure,
    pub kp_z: f64,
    pub ki_z: f64,
    pub kd_z: f64,
    /// [phi, theta, psi].
    pub kp_att: [f64; 3],
    pub ki_att: [f64; 3],
    pub kd_att: [f64; 3],
    /// Derivative filter bandwidths N (rad/s) for [z, phi, theta, psi], used
    /// by the published structure.
    pub derivative_filter: [f64; 4],
    /// Clamp phi_r, theta_r to ±`max_tilt_reference` (rad) and C1..C3 to
    /// ±`max_torque` (N·m, per axis) as the published model does. Off by default.
    pub limit_outputs: bool,
    pub max_tilt_reference: f64,
    pub max_torque: [f64; 3],
}

/// Which PID the baseline is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum PidStructure {
    /// The paper's equations: PD on the errors with the exact rates.
    #[default]
    Paper,
    /// The published model: parallel P + D N s/(s + N) on each error,
    /// discretized with forward Euler like its ode1 solver.
    Published,
}

impl Default for PidGains {
    fn default() -> Self {
        Self {
            structure: PidStructure::Paper,
            kp_z: 10.0,
            ki_z: 0.0,
            kd_z: 12.0,
            kp_att: [0.6, 0.6, 0.4],
            ki_att: [0.0; 3],
            kd_att: [0.25, 0.25, 0.3],
            derivative_filter: [5.0, 20.0, 20.0, 100.0],
            limit_outputs: false,
            max_tilt_reference: 0.2,
            max_torque: [0.01; 3],
        }
    }
}

/// Altitude PID (paper eq. (86)): `Fz = kpz ez + kiz ∫ez + kdz ėz + m g`
/// with `ez = z_r - z` (m); returns Fz (N), `hover` = m g (N).
#[inline]
pub fn pid_thrust<T: Real>(g: &PidGains, ez: T, ez_int: T, ezd: T, hover: T) -> T {
    T::lit(g.kp_z) * ez + T::lit(g.ki_z) * ez_int + T::lit(g.kd_z) * ezd + hover
}

/// Attitude PID (paper eqs. (87)–(89)): `C = kp e + ki ∫e + kd ė`,
/// `e = a_r - a` (rad); returns the torque (N·m).
#[inline]
pub fn pid_torque<T: Real>(kp: T, ki: T, kd: T, e: T, e_int: T, ed: T) -> T {
    kp * e + ki * e_int + kd * ed
}

/// Filtered derivative `D N s / (s + N)` of a signal, forward-Euler
/// discretized (state starts at 0, as Simulink's PID block).
#[inline]
pub fn filtered_derivative<T: Real>(d: T, n: T, e: T, state: &mut T, ts: T) -> T {
    let out = d * n * (e - *state);
    *state += ts * n * (e - *state);
    out
}

#[derive(Clone, Debug)]
pub struct Pid<T: Real = f64> {
    pub gains: PidGains,
    pd: PdReferenceGenerator<T>,
    vehicle: VehicleParams<T>,
    ts: T,
    integral: [T; 4],
    filter: [T; 4],
    last_c3: T,
}

impl<T: Real> Pid<T> {
    pub fn new(gains: PidGains, pd: PositionPdGains, vehicle: VehicleParams<T>, ts: T) -> Self {
        Self {
            gains,
            pd: PdReferenceGenerator::new(pd, ts),
            vehicle,
            ts,
            integral: [T::zero(); 4],
            filter: [T::zero(); 4],
            last_c3: T::zero(),
        }
    }
}

impl<T: Real> TableEntry<T> for Pid<T> {
    type Gains = PidGains;
    fn build(gains: &PidGains, shared: &SharedGains, vehicle: &VehicleParams<T>, ts: T) -> Self {
        Pid::new(*gains, *shared.position_pd, *vehicle, ts)
    }
}

impl Validate for PidGains {
    /// The PID has no stability proof in the paper: finite gains and
    /// positive limits and filter bandwidths.
    fn validate(&self) -> Result<(), GainError> {
        check("kp_z", self.kp_z, Rule::Finite, "")?;
        check("ki_z", self.ki_z, Rule::Finite, "")?;
        check("kd_z", self.kd_z, Rule::Finite, "")?;
        check_each("kp_att", &self.kp_att, Rule::Finite, "")?;
        check_each("ki_att", &self.ki_att, Rule::Finite, "")?;
        check_each("kd_att", &self.kd_att, Rule::Finite, "")?;
        check(
            "max_tilt_reference",
            self.max_tilt_reference,
            Rule::Positive,
            "",
        )?;
        check_each("max_torque", &self.max_torque, Rule::Positive, "")?;
        check_each(
            "derivative_filter",
            &self.derivative_filter,
            Rule::Positive,
            "",
        )
    }
}

/// The rate of error `e` of loop `i` (0 = z, 1..=3 = phi, theta, psi):
/// the exact rate of the paper's PD, or the published model's filtered
/// derivative of the error ([`filtered_derivative`], state `filter`).
#[inline]
fn error_rate<T: Real>(g: &PidGains, i: usize, e: T, exact: T, filter: &mut T, ts: T) -> T {
    match g.structure {
        PidStructure::Paper => exact,
        PidStructure::Published => {
            filtered_derivative(T::one(), T::lit(g.derivative_filter[i]), e, filter, ts)
        }
    }
}

impl PidGains {
    /// The published model's output clamps (tilt reference in rad, torques
    /// in N·m), or no clamp (infinite limits) when `limit_outputs` is off;
    /// clamping a finite value to ±∞ leaves it unchanged.
    pub fn output_limits(&self) -> (f64, [f64; 3]) {
        if self.limit_outputs {
            (self.max_tilt_reference, self.max_torque)
        } else {
            (f64::INFINITY, [f64::INFINITY; 3])
        }
    }
}

impl<T: Real> Controller<T> for Pid<T> {
    fn reset(&mut self) {
        self.integral = [T::zero(); 4];
        self.filter = [T::zero(); 4];
        self.last_c3 = T::zero();
        self.pd.reset();
    }
    #[inline(always)]
    fn update(&mut self, x: &State<T>, r: &RefSample<T>) -> ControlOutput<T> {
        let p = &self.vehicle;
        let g = &self.gains;
        let ts = self.ts;
        let ez = r.pos[2] - x[idx::Z];
        self.integral[0] += ez * ts;
        let ezd = error_rate(g, 0, ez, r.vel[2] - x[idx::ZD], &mut self.filter[0], ts);
        let fz_cmd = pid_thrust(g, ez, self.integral[0], ezd, p.hover_thrust());
        let terms = affine_terms(x, p, &p.inertia);
        let psi_acc = terms.f[5] + terms.b[5] * self.last_c3;
        let mut aref = self.pd.update(x, r, p.clamp_thrust(fz_cmd), psi_acc, p);
        let (max_tilt, max_torque) = g.output_limits();
        let (max_tilt, max_torque) = (T::lit(max_tilt), max_torque.map(T::lit));
        for a in &mut aref.angle[..2] {
            *a = clamp(*a, -max_tilt, max_tilt);
        }
        let mut tq = [T::zero(); 3];
        for i in 0..3 {
            let mut e = aref.angle[i] - x[idx::PHI + i];
            if i == 2 {
                e = wrap_angle(e);
            }
            self.integral[1 + i] += e * ts;
            let exact = aref.rate[i] - x[idx::PHID + i];
            let ed = error_rate(g, 1 + i, e, exact, &mut self.filter[1 + i], ts);
            tq[i] = pid_torque(
                T::lit(g.kp_att[i]),
                T::lit(g.ki_att[i]),
                T::lit(g.kd_att[i]),
                e,
                self.integral[1 + i],
                ed,
            );
            tq[i] = clamp(tq[i], -max_torque[i], max_torque[i]);
        }
        self.last_c3 = tq[2];
        ControlOutput {
            u: Input::<T>::new(fz_cmd, tq[0], tq[1], tq[2]),
            attitude_ref: aref.angle,
            surfaces: Surfaces::default(),
            top: None,
            lyapunov: None,
        }
    }
}

impl super::gains::Tunable for PidGains {
    const TUNABLE: &'static [super::gains::TunableGain] = {
        use super::gains::TunableGain;
        &[
            TunableGain::scalar("kp_z"),
            TunableGain::scalar("kd_z"),
            TunableGain::elements("kp_att", &[0, 1]),
            TunableGain::elements("kp_att", &[2]),
            TunableGain::elements("kd_att", &[0, 1]),
            TunableGain::elements("kd_att", &[2]),
        ]
    };
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hover_at_reference_commands_hover_thrust_and_no_torque() {
        let p = VehicleParams::default();
        let mut c = Pid::new(PidGains::default(), PositionPdGains::default(), p, 0.01);
        let out = c.update(&State::zeros(), &RefSample::hold([0.0; 4]));
        assert!((out.u[0] - p.hover_thrust()).abs() < 1e-12);
        assert!(out.u.fixed_rows::<3>(1).norm() < 1e-15);
    }
}
