//! SE3-EKF baseline: geometric tracking control on SE(3) (Lee, Leok and
//! McClamroch, "Geometric tracking control of a quadrotor UAV on SE(3)",
//! CDC 2010) as RotorPy's `SE3Control` writes it
//! (`rotorpy/controllers/quadrotor_control.py`, commit 9b760b8): the
//! baseline a RotorPy or PX4 user compares against. Not in the paper.
//!
//! It sees the 12 Euler quantities of the estimate like every controller
//! here: the rotation is the ZYX one of (φ, θ, ψ) and the body rates come
//! from the Euler rates ([`body_rates`]).

use super::gains::{check, check_each, GainError, Rule, Validate};
use super::{ControlOutput, Controller, SharedGains, Surfaces, TableEntry, Tunable, TunableGain};
use crate::math::sin_cos;
use crate::params::VehicleParams;
use crate::quat::{body_rates, euler_of, rotation_zyx};
use crate::real::{select, Real};
use crate::reference::RefSample;
use crate::{idx, Input, State};
use nalgebra::{Matrix3, Vector3};

/// RotorPy's gains (`SE3Control.__init__`): position P and D per axis
/// [x, y, z] (1/s², 1/s), attitude P and D (1/s², 1/s) scaled by the
/// inertia in the moment; and a tilt limit RotorPy does not have.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields, default))]
pub struct Se3Gains {
    pub kp_pos: [f64; 3],
    pub kd_pos: [f64; 3],
    pub kp_att: f64,
    pub kd_att: f64,
    /// Largest angle (rad) between the commanded thrust and the vertical:
    /// the horizontal part of the force is cut to `F_z tan(max_tilt)`, and
    /// `F_z` kept at 0.1 m g or more.
    /// 45° is the default of PX4's multicopter position controller
    /// parameter `MPC_TILTMAX_AIR`; without it RotorPy's gains tilt past 80° on the paper's 12 m step.
    /// π/2 or more: no limit (RotorPy's law).
    pub max_tilt: f64,
}

impl Default for Se3Gains {
    fn default() -> Self {
        Self {
            kp_pos: [6.5, 6.5, 15.0],
            kd_pos: [4.0, 4.0, 9.0],
            kp_att: 544.0,
            kd_att: 46.64,
            max_tilt: core::f64::consts::FRAC_PI_4,
        }
    }
}

impl Validate for Se3Gains {
    /// Lee et al.'s stability result needs every gain positive.
    fn validate(&self) -> Result<(), GainError> {
        let why = "the SE(3) law's stability needs positive gains";
        check_each("kp_pos", &self.kp_pos, Rule::Positive, why)?;
        check_each("kd_pos", &self.kd_pos, Rule::Positive, why)?;
        check("kp_att", self.kp_att, Rule::Positive, why)?;
        check("kd_att", self.kd_att, Rule::Positive, why)?;
        check("max_tilt", self.max_tilt, Rule::Positive, "")
    }
}

impl Tunable for Se3Gains {
    const TUNABLE: &'static [TunableGain] = &[
        TunableGain::elements("kp_pos", &[0, 1]),
        TunableGain::elements("kp_pos", &[2]),
        TunableGain::elements("kd_pos", &[0, 1]),
        TunableGain::elements("kd_pos", &[2]),
        TunableGain::scalar("kp_att"),
        TunableGain::scalar("kd_att"),
    ];
}

/// The unit vector along `v`; `v` itself if its norm is below 1e-12 (a
/// degenerate direction Lee et al. leave undefined).
pub(crate) fn unit<T: Real>(v: Vector3<T>) -> Vector3<T> {
    let n = v.norm().max(T::lit(1e-12));
    v / n
}

/// `f` kept within `max_tilt` of the vertical (no change for `max_tilt` ≥
/// π/2): its vertical part at least `floor` (a quadrotor cannot push down,
/// and a downward `f` would turn R_d upside down), its horizontal part cut
/// to the vertical's `tan(max_tilt)`.
fn tilt_limited<T: Real>(f: Vector3<T>, max_tilt: f64, floor: T) -> Vector3<T> {
    if max_tilt >= core::f64::consts::FRAC_PI_2 {
        return f;
    }
    let (s, c) = sin_cos(max_tilt);
    let z = f.z.max(floor);
    let limit = z * T::lit(s / c);
    let h = (f.x * f.x + f.y * f.y).sqrt();
    let scale = select(h.simd_gt(limit), || limit / h.max(T::lit(1e-12)), T::one);
    Vector3::new(f.x * scale, f.y * scale, z)
}

/// vee of a skew-symmetric matrix: `S = [s]×` → s.
pub(crate) fn vee<T: Real>(s: &Matrix3<T>) -> Vector3<T> {
    Vector3::new(-s[(1, 2)], s[(0, 2)], -s[(0, 1)])
}

/// One step of Lee et al.'s law (their eqs. (15), (16) with RotorPy's
/// choices): `F = m(−k_x e_x − k_v e_v + ẍ_d + g e_3)` (tilt-limited),
/// thrust `F · R e_3`,
/// `R_d = [b2 × b3, b3 × c1 / ‖·‖, F/‖F‖]` with `c1 = (cos ψ_d, sin ψ_d, 0)`,
/// `e_R = ½ (R_dᵀ R − Rᵀ R_d)^∨`, `e_Ω = Ω − (0, 0, ψ̇_d)`, moment
/// `J(−k_R e_R − k_Ω e_Ω) + Ω × JΩ`. Returns the wrench and R_d's Euler angles.
pub fn se3_wrench<T: Real>(
    g: &Se3Gains,
    v: &VehicleParams<T>,
    x: &State<T>,
    r: &RefSample<T>,
) -> (Input<T>, [T; 3]) {
    let pos = Vector3::new(x[idx::X], x[idx::Y], x[idx::Z]);
    let vel = Vector3::new(x[idx::XD], x[idx::YD], x[idx::ZD]);
    let ex = pos - Vector3::new(r.pos[0], r.pos[1], r.pos[2]);
    let ev = vel - Vector3::new(r.vel[0], r.vel[1], r.vel[2]);
    let acc = Vector3::new(r.acc[0], r.acc[1], r.acc[2] + v.gravity);
    let kp = super::lit3(g.kp_pos);
    let kd = super::lit3(g.kd_pos);
    let f_des = tilt_limited(
        (acc - kp.component_mul(&ex) - kd.component_mul(&ev)) * v.mass,
        g.max_tilt,
        T::lit(0.1) * v.mass * v.gravity,
    );
    let rot = rotation_zyx(x[idx::PHI], x[idx::THETA], x[idx::PSI]);
    let thrust = f_des.dot(&rot.column(2));
    let b3 = unit(f_des);
    let (sp, cp) = sin_cos(r.pos[3]);
    let c1 = Vector3::new(cp, sp, T::zero());
    let b2 = unit(b3.cross(&c1));
    let b1 = b2.cross(&b3);
    let rot_des = Matrix3::from_columns(&[b1, b2, b3]);
    let half = T::lit(0.5);
    let e_r = vee(&((rot_des.transpose() * rot - rot.transpose() * rot_des) * half));
    let omega = body_rates(
        x[idx::PHI],
        x[idx::THETA],
        [x[idx::PHID], x[idx::THETAD], x[idx::PSID]],
    );
    let e_w = omega - Vector3::new(T::zero(), T::zero(), r.vel[3]);
    let j = Matrix3::from_diagonal(&Vector3::from(v.inertia));
    let m = j * (e_r * -T::lit(g.kp_att) - e_w * T::lit(g.kd_att)) + omega.cross(&(j * omega));
    (Input::new(thrust, m[0], m[1], m[2]), euler_of(&rot_des))
}

#[derive(Clone, Debug)]
pub struct Se3<T: Real = f64> {
    pub gains: Se3Gains,
    vehicle: VehicleParams<T>,
}

impl<T: Real> TableEntry<T> for Se3<T> {
    type Gains = Se3Gains;
    const USES_POSITION_PD: bool = false;
    fn build(gains: &Se3Gains, _: &SharedGains, vehicle: &VehicleParams<T>, _: T) -> Self {
        Se3 {
            gains: *gains,
            vehicle: *vehicle,
        }
    }
}

impl<T: Real> Controller<T> for Se3<T> {
    fn reset(&mut self) {}

    fn update(&mut self, x_hat: &State<T>, r: &RefSample<T>) -> ControlOutput<T> {
        let (u, attitude_ref) = se3_wrench(&self.gains, &self.vehicle, x_hat, r);
        ControlOutput {
            u,
            attitude_ref,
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

    /// At hover on the reference the law commands m g and no moment.
    #[test]
    fn hover_on_the_reference_is_m_g_and_no_moment() {
        let v = VehicleParams::default();
        let mut x = State::zeros();
        x[idx::Z] = 2.0;
        x[idx::PSI] = 0.3;
        let r = RefSample::hold([0.0, 0.0, 2.0, 0.3]);
        let (u, att) = se3_wrench(&Se3Gains::default(), &v, &x, &r);
        assert_relative_eq!(u[0], v.mass * v.gravity, max_relative = 1e-14);
        for i in 1..4 {
            assert!(u[i].abs() < 1e-15, "{u:?}");
        }
        assert_relative_eq!(att[2], 0.3, epsilon = 1e-15);
        assert!(att[0].abs() < 1e-15 && att[1].abs() < 1e-15, "{att:?}");
    }

    /// A hand-worked case: 1 m to the left of the reference (e_x = (0, 1, 0))
    /// at rest, level, yaw 0: F = m (0, −6.5, g), thrust m g;
    /// b3 = F/‖F‖ = (0, −s, c) with s = 6.5/‖(6.5, g)‖, b2 = b3 × e1/‖·‖ =
    /// (0, c, s), b1 = e1, so R_d = Rx(atan2(s, c));
    /// e_R = ½(R_dᵀ − R_d)^∨ = (−s, 0, 0) and M = J (k_R s, 0, 0).
    #[test]
    fn a_lateral_error_rolls_towards_the_reference() {
        let v = VehicleParams::default();
        let g = Se3Gains::default();
        let mut x = State::zeros();
        x[idx::Y] = 1.0;
        let r = RefSample::hold([0.0; 4]);
        let (u, att) = se3_wrench(&g, &v, &x, &r);
        let n = (6.5f64 * 6.5 + v.gravity * v.gravity).sqrt();
        let (s, c) = (6.5 / n, v.gravity / n);
        assert_relative_eq!(u[0], v.mass * v.gravity, max_relative = 1e-14);
        assert_relative_eq!(u[1], v.inertia[0] * g.kp_att * s, max_relative = 1e-12);
        assert!(u[2].abs() < 1e-15 && u[3].abs() < 1e-15, "{u:?}");
        // Rolling right (φ > 0) tilts the thrust towards −y.
        assert_relative_eq!(att[0], s.atan2(c), max_relative = 1e-12);
    }

    /// Far from the reference the force leans exactly `max_tilt`; with the
    /// limit off it leans as RotorPy's.
    #[test]
    fn the_tilt_limit_caps_the_desired_attitude() {
        let v = VehicleParams::default();
        let mut x = State::zeros();
        x[idx::X] = -12.0;
        let r = RefSample::hold([0.0; 4]);
        let mut g = Se3Gains::default();
        let (u, att) = se3_wrench(&g, &v, &x, &r);
        assert_relative_eq!(att[1], core::f64::consts::FRAC_PI_4, epsilon = 1e-12);
        assert_relative_eq!(u[0], v.mass * v.gravity, max_relative = 1e-12);
        g.max_tilt = 2.0;
        let (_, att) = se3_wrench(&g, &v, &x, &r);
        assert_relative_eq!(att[1], (6.5f64 * 12.0).atan2(v.gravity), epsilon = 1e-12);
    }

    /// Rolling and pitching on the reference (e_R = 0, R_d = I): the moment
    /// is the rate damping and the gyroscopic term by hand,
    /// `M = −k_Ω J Ω + Ω × JΩ` with Ω = (0.3, −0.2, 0) rad/s, so
    /// `M_z = Ω_x Ω_y (I_yy − I_xx)`.
    #[test]
    fn the_moment_damps_the_rates_and_cancels_the_gyroscopic_term() {
        let v = VehicleParams::default();
        let g = Se3Gains::default();
        let mut x = State::zeros();
        x[idx::PHID] = 0.3;
        x[idx::THETAD] = -0.2;
        let (u, _) = se3_wrench(&g, &v, &x, &RefSample::hold([0.0; 4]));
        let [ixx, iyy, _] = v.inertia;
        assert_relative_eq!(u[1], -g.kd_att * ixx * 0.3, max_relative = 1e-12);
        assert_relative_eq!(u[2], g.kd_att * iyy * 0.2, max_relative = 1e-12);
        assert_relative_eq!(u[3], 0.3 * -0.2 * (iyy - ixx), max_relative = 1e-12);
    }

    /// The body rates invert the rigid body's Euler-rate map.
    #[test]
    fn body_rates_invert_the_euler_rates() {
        use crate::rigid_body::{euler_state, from_euler};
        let mut x = State::zeros();
        let vals = [0.3, -0.2, 1.1, 0.4, -0.5, 0.7];
        for (k, i) in [
            idx::PHI,
            idx::THETA,
            idx::PSI,
            idx::PHID,
            idx::THETAD,
            idx::PSID,
        ]
        .into_iter()
        .enumerate()
        {
            x[i] = vals[k];
        }
        let rb: crate::rigid_body::RigidState = from_euler(&x, 0.0);
        let w = body_rates(x[idx::PHI], x[idx::THETA], [vals[3], vals[4], vals[5]]);
        for i in 0..3 {
            assert_relative_eq!(w[i], rb.omega[i], epsilon = 1e-14);
        }
        let back = euler_state(&rb);
        assert_relative_eq!(back[idx::THETAD], vals[4], epsilon = 1e-12);
        let rot = rotation_zyx(0.3, -0.2, 1.1);
        let e = euler_of(&rot);
        assert_relative_eq!(e[0], 0.3, epsilon = 1e-14);
        assert_relative_eq!(e[1], -0.2, epsilon = 1e-14);
        assert_relative_eq!(e[2], 1.1, epsilon = 1e-14);
    }

    /// Every entry of R(φ, θ, ψ) equals nalgebra's ZYX rotation
    /// (`Rotation3::from_euler_angles(roll, pitch, yaw)` = Rz Ry Rx), and R
    /// is orthonormal, over angles in every quadrant.
    #[test]
    fn rotation_is_nalgebras_zyx_rotation_entry_by_entry() {
        for (phi, theta, psi) in [
            (0.3, -0.2, 1.1),
            (-1.2, 0.7, -2.5),
            (2.9, -1.3, 0.4),
            (0.05, 1.4, 3.0),
        ] {
            let r = rotation_zyx(phi, theta, psi);
            let want = nalgebra::Rotation3::from_euler_angles(phi, theta, psi);
            for i in 0..3 {
                for j in 0..3 {
                    assert_relative_eq!(r[(i, j)], want[(i, j)], epsilon = 1e-15);
                }
            }
            assert_relative_eq!(r.transpose() * r, Matrix3::identity(), epsilon = 1e-14);
        }
    }

    /// The tilt limit at 30° on an error along both axes: the force leans
    /// exactly 30°, along the error's horizontal direction; far above the
    /// reference (the force would point down) the vertical part is held at
    /// its floor, a tenth of the weight, and the thrust is that floor.
    #[test]
    fn the_tilt_limit_holds_any_angle_and_direction_and_the_floor() {
        let v = VehicleParams::default();
        let g = Se3Gains {
            max_tilt: 30f64.to_radians(),
            ..Se3Gains::default()
        };
        let mut x = State::zeros();
        x[idx::X] = -9.0;
        x[idx::Y] = 5.0;
        let r = RefSample::hold([0.0; 4]);
        let (u, att) = se3_wrench(&g, &v, &x, &r);
        let rd = rotation_zyx(att[0], att[1], att[2]);
        let b3 = rd.column(2);
        assert_relative_eq!(b3[2].acos(), 30f64.to_radians(), epsilon = 1e-12);
        // Along (9, −5) of the error, pulled towards the reference.
        assert_relative_eq!(b3[1] / b3[0], -5.0 / 9.0, max_relative = 1e-12);
        assert!(b3[0] > 0.0);
        assert_relative_eq!(u[0], v.mass * v.gravity, max_relative = 1e-12);
        let mut high = State::zeros();
        high[idx::Z] = 10.0;
        let (u, att) = se3_wrench(&g, &v, &high, &r);
        assert_relative_eq!(u[0], 0.1 * v.mass * v.gravity, max_relative = 1e-12);
        assert!(att[0].abs() < 1e-15 && att[1].abs() < 1e-15, "{att:?}");
    }

    /// The reference velocity by hand: level and at rest on the reference
    /// point, which moves at 1 m/s along x: e_v = (−1, 0, 0), so F = m (k_v,x,
    /// 0, g), thrust m g and R_d pitched forward by atan2(k_v,x, g).
    #[test]
    fn a_moving_reference_pitches_towards_its_velocity() {
        let v = VehicleParams::default();
        let g = Se3Gains::default();
        let x = State::zeros();
        let mut r = RefSample::hold([0.0; 4]);
        r.vel[0] = 1.0;
        let (u, att) = se3_wrench(&g, &v, &x, &r);
        assert_relative_eq!(u[0], v.mass * v.gravity, max_relative = 1e-14);
        assert_relative_eq!(att[1], g.kd_pos[0].atan2(v.gravity), epsilon = 1e-12);
        assert!(att[0].abs() < 1e-15, "{att:?}");
    }
}
