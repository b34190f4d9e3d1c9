//! Mellinger and Kumar's geometric controller ("Minimum snap trajectory
//! generation and control for quadrotors", ICRA 2011, §IV) as the
//! Crazyflie firmware flies it: `src/modules/src/controller/
//! controller_mellinger.c` (MIT licence) of bitcraze/crazyflie-firmware at
//! commit 2a18fc29, with its default gains. Not in the paper.
//!
//! Where the firmware differs from the paper it follows the firmware
//! (docs/deviations.md): the attitude error has no factor ½, the position
//! gains are forces (not accelerations) with integrators, and the moment
//! has integrators and a derivative of the roll and pitch rates.
//!
//! The gains are the firmware's numbers in its units (newtons per metre of
//! error for its 29 g vehicle, counts of its legacy roll/pitch/yaw command
//! per radian); [`cf_firmware::Scale`] turns them into the flown vehicle's
//! newtons and newton-metres, so on another vehicle they ask for the same
//! accelerations.

use super::cf_firmware::{self, Scale};
use super::gains::{check, GainError, Rule, Validate};
use super::se3::{unit, vee};
use super::{
    lit3, ControlOutput, Controller, SharedGains, Surfaces, TableEntry, Tunable, TunableGain,
};
use crate::math::sin_cos;
use crate::params::VehicleParams;
use crate::quat::{body_rates, euler_of, rotation_zyx};
use crate::real::{clamp, select, Real};
use crate::reference::RefSample;
use crate::{idx, Input, State};
use nalgebra::{Matrix3, Vector3};

/// The firmware's `g_self` defaults.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields, default))]
pub struct MellingerGains {
    /// Horizontal position P (N/m), D (N·s/m), I (N/(m·s)) and the
    /// integrator's bound (m·s).
    pub kp_xy: f64,
    pub kd_xy: f64,
    pub ki_xy: f64,
    pub i_range_xy: f64,
    /// The same for z.
    pub kp_z: f64,
    pub kd_z: f64,
    pub ki_z: f64,
    pub i_range_z: f64,
    /// Roll and pitch: attitude P (counts/rad), rate D (counts·s/rad),
    /// attitude I (counts/(rad·s)) and its bound (rad·s).
    pub kr_xy: f64,
    pub kw_xy: f64,
    pub ki_m_xy: f64,
    pub i_range_m_xy: f64,
    /// The same for yaw.
    pub kr_z: f64,
    pub kw_z: f64,
    pub ki_m_z: f64,
    pub i_range_m_z: f64,
    /// Derivative of the roll and pitch rate errors (counts·s²/rad).
    pub kd_omega_rp: f64,
    /// `massThrust`: thrust counts per newton of desired thrust. With the
    /// firmware's thrust map the collective thrust is
    /// `4 · 0.12/65535 · massThrust` = 0.967 times the desired force; the
    /// z integrator makes up the rest, as on the vehicle.
    pub mass_thrust: f64,
}

impl Default for MellingerGains {
    fn default() -> Self {
        Self {
            kp_xy: 0.4,
            kd_xy: 0.2,
            ki_xy: 0.05,
            i_range_xy: 2.0,
            kp_z: 1.25,
            kd_z: 0.4,
            ki_z: 0.05,
            i_range_z: 0.4,
            kr_xy: 70000.0,
            kw_xy: 20000.0,
            ki_m_xy: 0.0,
            i_range_m_xy: 1.0,
            kr_z: 60000.0,
            kw_z: 12000.0,
            ki_m_z: 500.0,
            i_range_m_z: 1500.0,
            kd_omega_rp: 200.0,
            mass_thrust: 132000.0,
        }
    }
}

impl Validate for MellingerGains {
    fn validate(&self) -> Result<(), GainError> {
        let why = "the law's proportional and damping terms need positive gains";
        for (name, v) in [
            ("kp_xy", self.kp_xy),
            ("kd_xy", self.kd_xy),
            ("kp_z", self.kp_z),
            ("kd_z", self.kd_z),
            ("kr_xy", self.kr_xy),
            ("kw_xy", self.kw_xy),
            ("kr_z", self.kr_z),
            ("kw_z", self.kw_z),
            ("mass_thrust", self.mass_thrust),
        ] {
            check(name, v, Rule::Positive, why)?;
        }
        for (name, v) in [
            ("ki_xy", self.ki_xy),
            ("i_range_xy", self.i_range_xy),
            ("ki_z", self.ki_z),
            ("i_range_z", self.i_range_z),
            ("ki_m_xy", self.ki_m_xy),
            ("i_range_m_xy", self.i_range_m_xy),
            ("ki_m_z", self.ki_m_z),
            ("i_range_m_z", self.i_range_m_z),
            ("kd_omega_rp", self.kd_omega_rp),
        ] {
            check(name, v, Rule::NonNegative, "")?;
        }
        Ok(())
    }
}

impl Tunable for MellingerGains {
    const TUNABLE: &'static [TunableGain] = &[
        TunableGain::scalar("kp_xy"),
        TunableGain::scalar("kd_xy"),
        TunableGain::scalar("kp_z"),
        TunableGain::scalar("kd_z"),
        TunableGain::scalar("kr_xy"),
        TunableGain::scalar("kw_xy"),
        TunableGain::scalar("kr_z"),
        TunableGain::scalar("kw_z"),
    ];
}

#[derive(Clone, Debug)]
pub struct Mellinger<T: Real = f64> {
    pub gains: MellingerGains,
    vehicle: VehicleParams<T>,
    scale: Scale<T>,
    dt: T,
    /// Position integrators `i_error_{x,y,z}` (m·s).
    i_pos: [T; 3],
    /// Attitude integrators `i_error_m_{x,y,z}` (rad·s).
    i_att: [T; 3],
    /// Roll and pitch rates of the last step (rad/s), for the rate
    /// derivative; zero at start, as the firmware's static state.
    prev_rates: [T; 2],
}

impl<T: Real> TableEntry<T> for Mellinger<T> {
    type Gains = MellingerGains;
    const USES_POSITION_PD: bool = false;
    const ON_PAPER_VEHICLE: bool = false;
    fn build(gains: &MellingerGains, _: &SharedGains, vehicle: &VehicleParams<T>, ts: T) -> Self {
        Mellinger {
            gains: *gains,
            vehicle: *vehicle,
            scale: Scale::for_vehicle(vehicle),
            dt: ts,
            i_pos: [T::zero(); 3],
            i_att: [T::zero(); 3],
            prev_rates: [T::zero(); 2],
        }
    }
}

/// `v + d`, each element kept within ±`range`.
fn integrate<T: Real>(v: &mut [T; 3], d: Vector3<T>, range: [f64; 3]) {
    for i in 0..3 {
        let r = T::lit(range[i]);
        v[i] = clamp(v[i] + d[i], -r, r);
    }
}

impl<T: Real> Mellinger<T> {
    /// The desired force (N, world frame): the paper's
    /// `F_des = −K_p e_p − K_v e_v + m g z_W + m r̈_T` (its eq. (6)) with
    /// the firmware's integral term.
    fn desired_force(&mut self, x: &State<T>, r: &RefSample<T>) -> Vector3<T> {
        let g = &self.gains;
        let ep = Vector3::new(
            r.pos[0] - x[idx::X],
            r.pos[1] - x[idx::Y],
            r.pos[2] - x[idx::Z],
        );
        let ev = Vector3::new(
            r.vel[0] - x[idx::XD],
            r.vel[1] - x[idx::YD],
            r.vel[2] - x[idx::ZD],
        );
        let (rxy, rz) = (g.i_range_xy, g.i_range_z);
        integrate(&mut self.i_pos, ep * self.dt, [rxy, rxy, rz]);
        let m = self.vehicle.mass;
        let s = self.scale.mass;
        let acc = Vector3::new(r.acc[0], r.acc[1], r.acc[2] + self.vehicle.gravity);
        let kp = lit3::<T>([g.kp_xy, g.kp_xy, g.kp_z]) * s;
        let kd = lit3::<T>([g.kd_xy, g.kd_xy, g.kd_z]) * s;
        let ki = lit3::<T>([g.ki_xy, g.ki_xy, g.ki_z]) * s;
        acc * m
            + kp.component_mul(&ep)
            + kd.component_mul(&ev)
            + ki.component_mul(&Vector3::from(self.i_pos))
    }

    /// The moment in counts of the firmware's command, in the body's own
    /// axes: `M = −K_R e_R + K_ω e_ω` (the paper's eq. (11)) with the
    /// firmware's `e_R = (R_desᵀ R − Rᵀ R_des)^∨` (no ½), integrators and
    /// roll and pitch rate derivative; each within ±32000.
    fn moment_counts(
        &mut self,
        rot: &Matrix3<T>,
        rot_des: &Matrix3<T>,
        omega: Vector3<T>,
        yaw_rate: T,
    ) -> Vector3<T> {
        let g = &self.gains;
        let e_r = vee(&(rot_des.transpose() * rot - rot.transpose() * rot_des));
        let e_w = Vector3::new(T::zero(), T::zero(), yaw_rate) - omega;
        // The firmware differentiates the roll and pitch rate errors; the
        // set point's roll and pitch rates are zero here.
        let d_rates: [T; 2] = core::array::from_fn(|i| -(omega[i] - self.prev_rates[i]) / self.dt);
        self.prev_rates = [omega[0], omega[1]];
        let (rxy, rz) = (g.i_range_m_xy, g.i_range_m_z);
        integrate(&mut self.i_att, -e_r * self.dt, [rxy, rxy, rz]);
        let kr = lit3::<T>([g.kr_xy, g.kr_xy, g.kr_z]);
        let kw = lit3::<T>([g.kw_xy, g.kw_xy, g.kw_z]);
        let ki = lit3::<T>([g.ki_m_xy, g.ki_m_xy, g.ki_m_z]);
        let kd = T::lit(g.kd_omega_rp);
        let m = -kr.component_mul(&e_r)
            + kw.component_mul(&e_w)
            + ki.component_mul(&Vector3::from(self.i_att))
            + Vector3::new(kd * d_rates[0], kd * d_rates[1], T::zero());
        let lim = T::lit(cf_firmware::MOMENT_LIMIT);
        m.map(|v| clamp(v, -lim, lim))
    }
}

/// The desired rotation of the paper's eqs. (8)-(10): `z_B,des` along the
/// desired force, `y_B,des = z_B,des × x_C / ‖·‖` with
/// `x_C = (cos ψ_T, sin ψ_T, 0)`, `x_B,des = y_B,des × z_B,des`.
pub fn desired_rotation<T: Real>(force: &Vector3<T>, yaw: T) -> Matrix3<T> {
    let zb = unit(*force);
    let (s, c) = sin_cos(yaw);
    let xc = Vector3::new(c, s, T::zero());
    let yb = unit(zb.cross(&xc));
    let xb = yb.cross(&zb);
    Matrix3::from_columns(&[xb, yb, zb])
}

impl<T: Real> Controller<T> for Mellinger<T> {
    fn reset(&mut self) {
        self.i_pos = [T::zero(); 3];
        self.i_att = [T::zero(); 3];
        self.prev_rates = [T::zero(); 2];
    }

    fn update(&mut self, x: &State<T>, r: &RefSample<T>) -> ControlOutput<T> {
        let force = self.desired_force(x, r);
        let rot = rotation_zyx(x[idx::PHI], x[idx::THETA], x[idx::PSI]);
        let thrust_des = force.dot(&rot.column(2));
        let rot_des = desired_rotation(&force, r.pos[3]);
        let omega = body_rates(
            x[idx::PHI],
            x[idx::THETA],
            [x[idx::PHID], x[idx::THETAD], x[idx::PSID]],
        );
        let counts = self.moment_counts(&rot, &rot_des, omega, r.vel[3]);
        let thrust_counts = T::lit(self.gains.mass_thrust) * thrust_des;
        let fz = T::lit(cf_firmware::thrust_of_counts(1.0)) * thrust_counts;
        // The firmware gives no moment without thrust, and clears its
        // integrators there.
        let on = fz.simd_gt(T::zero());
        let torque: [T; 3] =
            core::array::from_fn(|i| select(on, || counts[i] * self.scale.torque[i], T::zero));
        for v in self.i_pos.iter_mut().chain(self.i_att.iter_mut()) {
            *v = select(on, || *v, T::zero);
        }
        ControlOutput {
            u: Input::new(fz, torque[0], torque[1], torque[2]),
            attitude_ref: euler_of(&rot_des),
            surfaces: Surfaces::default(),
            top: None,
            lyapunov: None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    use cf_firmware::vehicle as crazyflie;

    fn build(v: &VehicleParams) -> Mellinger {
        let g = super::super::ControllerGains::default();
        Mellinger::build(&MellingerGains::default(), &g.shared(), v, 0.002)
    }

    /// Level at hover on the set point: the thrust is massThrust counts
    /// per newton of m g (plus one step of the z integrator, zero here),
    /// through the thrust map, and no moment.
    #[test]
    fn hover_on_the_set_point_is_the_firmwares_hover_thrust() {
        let v = crazyflie();
        let mut c = build(&v);
        let mut x = State::zeros();
        x[idx::Z] = 1.0;
        let out = c.update(&x, &RefSample::hold([0.0, 0.0, 1.0, 0.0]));
        let counts = 132000.0 * 0.029 * v.gravity;
        assert_relative_eq!(
            out.u[0],
            counts * 4.0 * 0.12 / 65535.0,
            max_relative = 1e-14
        );
        for i in 1..4 {
            assert!(out.u[i].abs() < 1e-18, "{:?}", out.u);
        }
    }

    /// A hand-worked roll error: level, yaw 0, the set point 0.1 m to the
    /// left (+y). F = (0, f_y, m g) with f_y = 0.4·0.1 plus one step of the
    /// integrator; z_B,des = (0, s, c) with s = f_y/‖F‖, y_B,des = (0, c, −s),
    /// x_B,des = e_x, so R_des = R_x(−α) with sin α = s, and
    /// e_R = (R_desᵀ − R_des)^∨ = (2s, 0, 0): M_x = −k_R 2s, a negative roll
    /// moment that lowers the left side and tilts the thrust towards +y.
    #[test]
    fn a_lateral_error_rolls_towards_the_set_point() {
        let v = crazyflie();
        let mut c = build(&v);
        let x = State::zeros();
        let r = RefSample::hold([0.0, 0.1, 0.0, 0.0]);
        let out = c.update(&x, &r);
        let fy = 0.4 * 0.1 + 0.05 * 0.1 * 0.002;
        let fz = 0.029 * v.gravity;
        let s = fy / (fy * fy + fz * fz).sqrt();
        let m_x = -70000.0 * 2.0 * s;
        assert!(m_x.abs() < 32000.0, "inside the moment limit: {m_x}");
        let per = cf_firmware::torque_per_count()[0];
        assert_relative_eq!(out.u[1], m_x * per, max_relative = 1e-9);
        assert!(
            out.u[2].abs() < 1e-18 && out.u[3].abs() < 1e-18,
            "{:?}",
            out.u
        );
        assert_relative_eq!(out.attitude_ref[0], -s.asin(), max_relative = 1e-12);
    }

    /// The rate terms by hand: on the set point, level, rolling at 0.01
    /// rad/s from rest: M_x = −k_ω ω − k_dω (ω − 0)/dt.
    #[test]
    fn the_rate_terms_damp_and_differentiate() {
        let v = crazyflie();
        let mut c = build(&v);
        let mut x = State::zeros();
        x[idx::PHID] = 0.01;
        let out = c.update(&x, &RefSample::hold([0.0; 4]));
        let m_x = -20000.0 * 0.01 - 200.0 * 0.01 / 0.002;
        let per = cf_firmware::torque_per_count()[0];
        assert_relative_eq!(out.u[1], m_x * per, max_relative = 1e-12);
        // The next step at the same rate: no derivative any more.
        let out = c.update(&x, &RefSample::hold([0.0; 4]));
        assert_relative_eq!(out.u[1], -20000.0 * 0.01 * per, max_relative = 1e-9);
    }

    /// A set point far below asks for negative thrust: the firmware gives
    /// no moment then and clears its integrators.
    #[test]
    fn no_thrust_no_moment_and_the_integrators_clear() {
        let v = crazyflie();
        let mut c = build(&v);
        let mut x = State::zeros();
        x[idx::Z] = 10.0;
        x[idx::PHI] = 0.2;
        let out = c.update(&x, &RefSample::hold([0.0; 4]));
        assert!(out.u[0] < 0.0);
        assert_eq!([out.u[1], out.u[2], out.u[3]], [0.0; 3]);
        assert_eq!(c.i_pos, [0.0; 3]);
        assert_eq!(c.i_att, [0.0; 3]);
    }

    /// On a vehicle ten times heavier, with ten times the inertia, the
    /// same state gives ten times the force and moments.
    #[test]
    fn the_gains_scale_with_mass_and_inertia() {
        let v = crazyflie();
        let big = VehicleParams {
            mass: v.mass * 10.0,
            inertia: v.inertia.map(|i| i * 10.0),
            ..v
        };
        let mut x = crate::controllers::test_support::tilted_state();
        x[idx::PHI] = 0.05;
        x[idx::THETA] = -0.03;
        x[idx::PHID] = 0.001;
        let r = crate::controllers::test_support::near_reference(&x);
        let a = build(&v).update(&x, &r).u;
        let b = build(&big).update(&x, &r).u;
        for i in 0..4 {
            assert_relative_eq!(b[i], 10.0 * a[i], max_relative = 1e-12);
        }
    }
}
