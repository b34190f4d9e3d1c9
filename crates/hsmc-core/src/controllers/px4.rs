//! PX4's multicopter cascade: position P → velocity PID with acceleration
//! feed-forward (`PositionControl`, `src/modules/mc_pos_control/
//! PositionControl/PositionControl.cpp` with `ControlMath`), quaternion
//! attitude P with the reduced attitude and yaw weight (`AttitudeControl`,
//! after Brescianini, Hehn and D'Andrea, "Nonlinear quadrocopter attitude
//! control", ETH 2013) → rate PID (`RateControl`), with PX4's default
//! parameters (`multicopter_position_control_*_params.yaml`, the `MC_*`
//! parameters of mc_att_control and mc_rate_control). PX4 is BSD-3; this
//! is hsmc's own code, written from reading those files. Not in the paper.
//!
//! PX4 works in NED with FRD bodies; the law is written here in hsmc's
//! frame (z up, FLU), the same law with the signs of z and of the body's y
//! and z turned. Its outputs are normalised, and scaled for a vehicle as
//! PX4's own mapping does (docs/deviations.md):
//! - thrust in [0, 1] of the vehicle's largest thrust `fz_max`, with the
//!   hover thrust `m g / fz_max` (what PX4's hover-thrust estimator
//!   converges to; its default `MPC_THR_HOVER` is 0.5) and the least
//!   thrust the same fraction of it as PX4's defaults;
//! - torque in [−1, 1] times the vehicle's inertia times the angular
//!   acceleration one unit gives PX4's reference airframe, the Holybro
//!   X500 of its Gazebo model (2 kg, I = diag(0.0217, 0.0217, 0.04) kg·m²,
//!   rotors of 8.55 N at ±0.174 m, moment constant 0.016 m): a full unit is
//!   one side's two rotors at full thrust about roll and pitch
//!   (137 rad/s²) and two rotors' drag moment about yaw (6.84 rad/s²). The
//!   rate gains, which PX4's tuning guide tunes per vehicle, then give the
//!   same rate-loop bandwidth on every airframe.
//!
//! Left out (docs/deviations.md): the attitude reference model of recent
//! PX4 (the classic `AttitudeControl::update` is flown), the control
//! allocator's saturation flags that stop the rate integrators (the rate
//! integrators' own factor and bounds are kept), and the yaw-rate
//! feed-forward through the velocity smoothing.

use super::gains::{check, check_each, GainError, Rule, Validate};
use super::indi::{Butterworth, Lpf};
use super::se3::unit;
use super::{
    lit3, ControlOutput, Controller, SharedGains, Surfaces, TableEntry, Tunable, TunableGain,
};
use crate::math::{acos, sin_cos};
use crate::params::VehicleParams;
use crate::quat::{body_rates, euler_of, from_euler_angles, quat_conj, quat_mul, rotation};
use crate::real::{clamp, select, Real};
use crate::reference::RefSample;
use crate::{idx, Input, State};
use nalgebra::{Matrix3, Vector2, Vector3};

/// One unit of PX4's normalised torque as angular acceleration (rad/s²)
/// on its reference airframe, the Gazebo X500: `2 · 8.54858e-6 · 1000² ·
/// 0.174 / 0.021667` about roll and pitch, `2 · 8.55 · 0.016 / 0.04` about
/// yaw.
pub const REFERENCE_AUTHORITY: [f64; 3] = [137.30, 137.30, 6.8389];

/// PX4's default parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields, default))]
pub struct Px4Gains {
    /// `MPC_XY_P`, `MPC_Z_P` (1/s).
    pub pos_p: [f64; 3],
    /// `MPC_XY_VEL_{P,I,D}_ACC`, `MPC_Z_VEL_{P,I,D}_ACC`.
    pub vel_p: [f64; 3],
    pub vel_i: [f64; 3],
    pub vel_d: [f64; 3],
    /// `MPC_XY_VEL_MAX`, `MPC_Z_VEL_MAX_UP`, `MPC_Z_VEL_MAX_DN` (m/s).
    pub vel_max_xy: f64,
    pub vel_max_up: f64,
    pub vel_max_down: f64,
    /// `MPC_TILTMAX_AIR` (deg).
    pub tilt_max: f64,
    /// The least thrust as a fraction of the hover thrust: PX4's
    /// `MPC_THR_MIN` 0.12 over its `MPC_THR_HOVER` 0.5 (an absolute 0.12
    /// is above the hover thrust of an airframe with ten times its weight
    /// in thrust, as the Hummingbird's, which then cannot descend).
    pub thr_min: f64,
    /// `MPC_THR_MAX`, `MPC_THR_XY_MARG` (normalised).
    pub thr_max: f64,
    pub thr_xy_margin: f64,
    /// `MPC_VELD_LP` (Hz): the low-pass of the velocity derivative.
    pub vel_d_cutoff: f64,
    /// `MC_ROLL_P`, `MC_PITCH_P`, `MC_YAW_P` (1/s) and `MC_YAW_WEIGHT`.
    pub att_p: [f64; 3],
    pub yaw_weight: f64,
    /// `MC_ROLLRATE_MAX`, `MC_PITCHRATE_MAX`, `MC_YAWRATE_MAX` (deg/s).
    pub rate_max: [f64; 3],
    /// `MC_*RATE_{P,I,D}` (with `MC_*RATE_K` = 1) and `MC_*R_INT_LIM`.
    pub rate_p: [f64; 3],
    pub rate_i: [f64; 3],
    pub rate_d: [f64; 3],
    pub rate_int_lim: [f64; 3],
    /// `IMU_DGYRO_CUTOFF` (Hz): the low-pass of the angular acceleration.
    pub dgyro_cutoff: f64,
}

impl Default for Px4Gains {
    fn default() -> Self {
        Self {
            pos_p: [0.95, 0.95, 1.0],
            vel_p: [1.8, 1.8, 4.0],
            vel_i: [0.4, 0.4, 2.0],
            vel_d: [0.2, 0.2, 0.0],
            vel_max_xy: 12.0,
            vel_max_up: 3.0,
            vel_max_down: 1.5,
            tilt_max: 45.0,
            thr_min: 0.24,
            thr_max: 1.0,
            thr_xy_margin: 0.3,
            vel_d_cutoff: 5.0,
            att_p: [6.5, 6.5, 2.8],
            yaw_weight: 0.4,
            rate_max: [220.0, 220.0, 200.0],
            rate_p: [0.15, 0.15, 0.2],
            rate_i: [0.2, 0.2, 0.1],
            rate_d: [0.003, 0.003, 0.0],
            rate_int_lim: [0.3, 0.3, 0.3],
            dgyro_cutoff: 30.0,
        }
    }
}

impl Validate for Px4Gains {
    fn validate(&self) -> Result<(), GainError> {
        let why = "each loop of the cascade needs a positive proportional gain";
        for (name, v) in [
            ("pos_p", &self.pos_p),
            ("vel_p", &self.vel_p),
            ("att_p", &self.att_p),
            ("rate_p", &self.rate_p),
            ("rate_max", &self.rate_max),
        ] {
            check_each(name, v, Rule::Positive, why)?;
        }
        for (name, v) in [
            ("vel_i", &self.vel_i),
            ("vel_d", &self.vel_d),
            ("rate_i", &self.rate_i),
            ("rate_d", &self.rate_d),
            ("rate_int_lim", &self.rate_int_lim),
        ] {
            check_each(name, v, Rule::NonNegative, "")?;
        }
        for (name, v) in [
            ("vel_max_xy", self.vel_max_xy),
            ("vel_max_up", self.vel_max_up),
            ("vel_max_down", self.vel_max_down),
            ("tilt_max", self.tilt_max),
            ("vel_d_cutoff", self.vel_d_cutoff),
            ("dgyro_cutoff", self.dgyro_cutoff),
        ] {
            check(name, v, Rule::Positive, "")?;
        }
        check(
            "thr_min",
            self.thr_min,
            Rule::Fraction,
            "a fraction of the hover thrust",
        )?;
        check("thr_max", self.thr_max, Rule::Positive, "")?;
        check("thr_xy_margin", self.thr_xy_margin, Rule::NonNegative, "")?;
        check("yaw_weight", self.yaw_weight, Rule::Positive, "")
    }
}

impl Tunable for Px4Gains {
    const TUNABLE: &'static [TunableGain] = &[
        TunableGain::elements("pos_p", &[0, 1]),
        TunableGain::elements("pos_p", &[2]),
        TunableGain::elements("vel_p", &[0, 1]),
        TunableGain::elements("vel_p", &[2]),
        TunableGain::elements("att_p", &[0, 1]),
        TunableGain::elements("rate_p", &[0, 1]),
        TunableGain::elements("rate_d", &[0, 1]),
        TunableGain::elements("att_p", &[2]),
    ];
}

#[derive(Clone, Copy, Debug)]
struct Memory<T> {
    vel_int: Vector3<T>,
    rate_int: Vector3<T>,
    prev_vel: Option<Vector3<T>>,
    prev_rates: Option<Vector3<T>>,
    vel_dot: [Lpf<T>; 3],
    rate_dot: [Lpf<T>; 3],
}

impl<T: Real> Memory<T> {
    fn zero() -> Self {
        Memory {
            vel_int: Vector3::zeros(),
            rate_int: Vector3::zeros(),
            prev_vel: None,
            prev_rates: None,
            vel_dot: [Lpf::zero(); 3],
            rate_dot: [Lpf::zero(); 3],
        }
    }
}

#[derive(Clone, Debug)]
pub struct Px4<T: Real = f64> {
    pub gains: Px4Gains,
    vehicle: VehicleParams<T>,
    dt: T,
    /// The velocity-derivative and angular-acceleration filters.
    lpf_vel: Butterworth,
    lpf_rate: Butterworth,
    m: Memory<T>,
}

impl<T: Real> TableEntry<T> for Px4<T> {
    type Gains = Px4Gains;
    const USES_POSITION_PD: bool = false;
    const ON_PAPER_VEHICLE: bool = false;
    fn build(gains: &Px4Gains, _: &SharedGains, vehicle: &VehicleParams<T>, ts: T) -> Self {
        let st = ts.to_f64();
        Px4 {
            gains: *gains,
            vehicle: *vehicle,
            dt: ts,
            lpf_vel: Butterworth::new(gains.vel_d_cutoff, st),
            lpf_rate: Butterworth::new(gains.dgyro_cutoff, st),
            m: Memory::zero(),
        }
    }
}

/// `ControlMath::constrainXY`: `v0 + v1` within `max`, keeping as much of
/// `v0` (the position loop's part) as fits and adding of `v1` (the
/// feed-forward) only what is left.
fn constrain_xy<T: Real>(v0: Vector2<T>, v1: Vector2<T>, max: T) -> Vector2<T> {
    let sum = v0 + v1;
    let n0 = v0.norm();
    let scaled0 = v0 * (max / n0.max(T::lit(1e-12)));
    let u1 = v1 * (T::one() / v1.norm().max(T::lit(1e-12)));
    let m = u1.dot(&v0);
    let c = v0.dot(&v0) - max * max;
    let s = -m + (m * m - c).max(T::zero()).sqrt();
    let mixed = v0 + u1 * s;
    let small0 = n0.simd_lt(T::lit(0.001));
    let fallback = pick2(small0, u1 * max, mixed);
    let inner = pick2(n0.simd_ge(max), scaled0, fallback);
    pick2(sum.norm().simd_le(max), sum, inner)
}

/// `a` where `m`, else `b`, per lane.
fn pick2<T: Real>(m: T::SimdBool, a: Vector2<T>, b: Vector2<T>) -> Vector2<T> {
    Vector2::new(select(m, || a.x, || b.x), select(m, || a.y, || b.y))
}

/// `ControlMath::limitTilt`: `b` turned towards `e3` until it is within
/// `max` (rad) of it.
fn limit_tilt<T: Real>(b: Vector3<T>, max: f64) -> Vector3<T> {
    let e3 = Vector3::new(T::zero(), T::zero(), T::one());
    let dot = clamp(b.z, -T::one(), T::one());
    let (s, c) = sin_cos(max);
    let rejection = unit(b - e3 * dot);
    let limited = e3 * T::lit(c) + rejection * T::lit(s);
    let m = dot.simd_lt(T::lit(c));
    Vector3::from_fn(|i, _| select(m, || limited[i], || b[i]))
}

/// The shortest rotation from unit `a` to unit `b`, or None-like identity
/// flag when they are opposite (PX4's `Quaternion(src, dst)`).
fn arc<T: Real>(a: &Vector3<T>, b: &Vector3<T>) -> ([T; 4], T::SimdBool) {
    let c = a.cross(b);
    let w = T::one() + a.dot(b);
    let n = (w * w + c.norm_squared()).sqrt();
    let degenerate = n.simd_lt(T::lit(1e-5));
    let k = T::one() / n.max(T::lit(1e-12));
    ([w * k, c.x * k, c.y * k, c.z * k], degenerate)
}

fn canonical<T: Real>(q: [T; 4]) -> [T; 4] {
    let m = q[0].simd_lt(T::zero());
    q.map(|v| select(m, || -v, || v))
}

impl<T: Real> Px4<T> {
    /// `PositionControl::update`: the normalised thrust vector (world
    /// frame, z up) and the velocity integrator's update.
    fn position(&mut self, x: &State<T>, r: &RefSample<T>) -> Vector3<T> {
        let g = self.gains;
        let grav = self.vehicle.gravity;
        let hover = self.vehicle.mass * grav / self.vehicle.fz_max;
        let pos = Vector3::new(x[idx::X], x[idx::Y], x[idx::Z]);
        let vel = Vector3::new(x[idx::XD], x[idx::YD], x[idx::ZD]);
        let pos_sp = Vector3::new(r.pos[0], r.pos[1], r.pos[2]);
        let vel_ff = Vector3::new(r.vel[0], r.vel[1], r.vel[2]);
        let acc_ff = Vector3::new(r.acc[0], r.acc[1], r.acc[2]);
        // _positionControl
        let vel_pos = (pos_sp - pos).component_mul(&lit3(g.pos_p));
        let xy = constrain_xy(vel_pos.xy(), vel_ff.xy(), T::lit(g.vel_max_xy));
        let vz = clamp(
            vel_pos.z + vel_ff.z,
            T::lit(-g.vel_max_down),
            T::lit(g.vel_max_up),
        );
        let vel_sp = Vector3::new(xy.x, xy.y, vz);
        // _velocityControl; the velocity derivative is the filtered
        // difference of the estimate (PX4's `MPC_VELD_LP`).
        let m = &mut self.m;
        let prev = m.prev_vel.unwrap_or(vel);
        m.prev_vel = Some(vel);
        let lpf = self.lpf_vel;
        let vel_dot =
            Vector3::from_fn(|i, _| lpf.update(&mut m.vel_dot[i], (vel[i] - prev[i]) / self.dt));
        let mut vel_err = vel_sp - vel;
        let acc_sp = acc_ff + vel_err.component_mul(&lit3(g.vel_p)) + m.vel_int
            - vel_dot.component_mul(&lit3(g.vel_d));
        // _accelerationControl
        let b3 = limit_tilt(
            unit(Vector3::new(acc_sp.x, acc_sp.y, grav)),
            g.tilt_max.to_radians(),
        );
        let collective = hover * (T::one() + acc_sp.z / grav) / b3.z;
        let thr_min = hover * T::lit(g.thr_min);
        let collective = collective.max(thr_min);
        let mut thr = b3 * collective;
        // Vertical anti-windup: no integration further into a thrust limit.
        let at_min = thr.z.simd_le(thr_min) & vel_err.z.simd_le(T::zero());
        let at_max = thr.z.simd_ge(T::lit(g.thr_max)) & vel_err.z.simd_ge(T::zero());
        vel_err.z = select(at_min | at_max, T::zero, || vel_err.z);
        // Vertical thrust first, keeping a horizontal margin.
        let xy_norm = thr.xy().norm();
        let max2 = T::lit(g.thr_max * g.thr_max);
        let allocated = xy_norm.min(T::lit(g.thr_xy_margin));
        thr.z = thr
            .z
            .min((max2 - allocated * allocated).max(T::zero()).sqrt());
        let xy_max = (max2 - thr.z * thr.z).max(T::zero()).sqrt();
        let cut = xy_norm.simd_gt(xy_max);
        let k = select(cut, || xy_max / xy_norm.max(T::lit(1e-12)), T::one);
        thr.x *= k;
        thr.y *= k;
        // Horizontal tracking anti-windup (Rundqwist 1990), as PX4's.
        let arw = T::lit(2.0 / g.vel_p[0]);
        let limited = thr.xy() * (grav / hover);
        let e_xy = vel_err.xy() - (acc_sp.xy() - limited) * arw;
        vel_err.x = e_xy.x;
        vel_err.y = e_xy.y;
        m.vel_int += vel_err.component_mul(&lit3(g.vel_i)) * self.dt;
        m.vel_int.z = clamp(m.vel_int.z, -grav, grav);
        thr
    }

    /// `ControlMath::thrustToAttitude`: body z along the thrust, body x
    /// from the yaw's y axis (`y_C × b3`).
    fn attitude_setpoint(thr: &Vector3<T>, yaw: T) -> Matrix3<T> {
        let b3 = unit(*thr);
        let (s, c) = sin_cos(yaw);
        let y_c = Vector3::new(-s, c, T::zero());
        let b1 = unit(y_c.cross(&b3));
        let b2 = b3.cross(&b1);
        Matrix3::from_columns(&[b1, b2, b3])
    }

    /// `AttitudeControl::update` (classic): roll and pitch by the reduced
    /// attitude, yaw weighted by `MC_YAW_WEIGHT`, rates limited.
    fn rate_setpoint(&self, q: &[T; 4], qd: &[T; 4], yaw_rate: T) -> Vector3<T> {
        let g = self.gains;
        let e_z = rotation(q).column(2).into_owned();
        let e_z_d = rotation(qd).column(2).into_owned();
        let (red, degenerate) = arc(&e_z, &e_z_d);
        let red = quat_mul(&red, q);
        let red: [T; 4] = core::array::from_fn(|i| select(degenerate, || qd[i], || red[i]));
        let dyaw = canonical(quat_mul(&quat_conj(&red), qd));
        let w = T::lit(g.yaw_weight.min(1.0));
        let half_c = (w * acos(clamp(dyaw[0], -T::one(), T::one()))).cos();
        let half_s = (w * clamp(dyaw[3], -T::one(), T::one()).asin()).sin();
        let qd = quat_mul(&red, &[half_c, T::zero(), T::zero(), half_s]);
        let qe = canonical(quat_mul(&quat_conj(q), &qd));
        let mut k = g.att_p;
        if g.yaw_weight > 1e-4 {
            k[2] /= g.yaw_weight.min(1.0);
        }
        let eq = Vector3::new(qe[1], qe[2], qe[3]) * T::lit(2.0);
        let world_z_in_body = rotation(q).row(2).transpose();
        let rate = eq.component_mul(&lit3(k)) + world_z_in_body * yaw_rate;
        Vector3::from_fn(|i, _| {
            let lim = T::lit(g.rate_max[i].to_radians());
            clamp(rate[i], -lim, lim)
        })
    }

    /// `RateControl::update`: PID on the rate with the derivative on the
    /// filtered angular acceleration; the integrator's gain fades with
    /// the rate error (zero at 400 deg/s).
    fn torque(&mut self, omega: Vector3<T>, rate_sp: Vector3<T>) -> Vector3<T> {
        let g = self.gains;
        let m = &mut self.m;
        let prev = m.prev_rates.unwrap_or(omega);
        m.prev_rates = Some(omega);
        let lpf = self.lpf_rate;
        let accel =
            Vector3::from_fn(|i, _| lpf.update(&mut m.rate_dot[i], (omega[i] - prev[i]) / self.dt));
        let err = rate_sp - omega;
        let torque =
            err.component_mul(&lit3(g.rate_p)) + m.rate_int - accel.component_mul(&lit3(g.rate_d));
        let fade = T::lit(400f64.to_radians());
        for i in 0..3 {
            let f = err[i] / fade;
            let factor = (T::one() - f * f).max(T::zero());
            let lim = T::lit(g.rate_int_lim[i]);
            let next = m.rate_int[i] + factor * T::lit(g.rate_i[i]) * err[i] * self.dt;
            m.rate_int[i] = clamp(next, -lim, lim);
        }
        torque
    }
}

impl<T: Real> Controller<T> for Px4<T> {
    fn reset(&mut self) {
        self.m = Memory::zero();
    }

    fn update(&mut self, x: &State<T>, r: &RefSample<T>) -> ControlOutput<T> {
        let thr = self.position(x, r);
        let rot_des = Self::attitude_setpoint(&thr, r.pos[3]);
        let att_des = euler_of(&rot_des);
        let qd = from_euler_angles(att_des[0], att_des[1], att_des[2]);
        let q = from_euler_angles(x[idx::PHI], x[idx::THETA], x[idx::PSI]);
        let omega = body_rates(
            x[idx::PHI],
            x[idx::THETA],
            [x[idx::PHID], x[idx::THETAD], x[idx::PSID]],
        );
        let rate_sp = self.rate_setpoint(&q, &qd, r.vel[3]);
        let torque = self.torque(omega, rate_sp);
        let v = &self.vehicle;
        // The thrust's length along body z, as PX4's `thrust_body`.
        let along = thr.dot(&rotation(&q).column(2));
        let fz = along * v.fz_max;
        let tau: [T; 3] = core::array::from_fn(|i| {
            clamp(torque[i], -T::one(), T::one()) * v.inertia[i] * T::lit(REFERENCE_AUTHORITY[i])
        });
        ControlOutput {
            u: Input::new(fz, tau[0], tau[1], tau[2]),
            attitude_ref: att_des,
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

    fn build() -> Px4 {
        let v = VehicleParams::default();
        let g = super::super::ControllerGains::default();
        Px4::build(&Px4Gains::default(), &g.shared(), &v, 0.01)
    }

    /// Level on the set point at rest: the hover thrust m g and no moment.
    #[test]
    fn hover_on_the_set_point_is_the_hover_thrust() {
        let mut c = build();
        let v = VehicleParams::default();
        let mut x = State::zeros();
        x[idx::Z] = 1.0;
        let out = c.update(&x, &RefSample::hold([0.0, 0.0, 1.0, 0.0]));
        assert_relative_eq!(out.u[0], v.mass * v.gravity, max_relative = 1e-12);
        for i in 1..4 {
            assert!(out.u[i].abs() < 1e-15, "{:?}", out.u);
        }
    }

    /// Far from the set point the tilt is PX4's 45° at most, and the
    /// velocity set point the horizontal limit.
    #[test]
    fn the_tilt_is_limited() {
        let mut c = build();
        let x = State::zeros();
        let out = c.update(&x, &RefSample::hold([50.0, 0.0, 0.0, 0.0]));
        assert_relative_eq!(
            out.attitude_ref[1],
            core::f64::consts::FRAC_PI_4,
            epsilon = 1e-9
        );
        // Forward is nose down: a positive pitch reference, and a
        // positive pitch moment from level.
        assert!(out.u[2] > 0.0, "{:?}", out.u);
    }

    #[test]
    fn constrain_xy_keeps_the_position_part_first() {
        let v = |x: f64, y: f64| Vector2::new(x, y);
        // Within the limit: the sum.
        assert_eq!(constrain_xy(v(1.0, 0.0), v(0.0, 1.0), 2.0), v(1.0, 1.0));
        // The position part alone over the limit: it, cut to the limit.
        assert_eq!(constrain_xy(v(3.0, 0.0), v(0.0, 1.0), 2.0), v(2.0, 0.0));
        // Between: all of v0 and the part of v1 that reaches the limit.
        let w = constrain_xy(v(1.0, 0.0), v(0.0, 5.0), 2.0);
        assert_relative_eq!(w.norm(), 2.0, max_relative = 1e-12);
        assert_relative_eq!(w.x, 1.0, max_relative = 1e-12);
    }

    /// A yaw error alone gives a yaw rate of K_yaw · error (the weight
    /// cancels in PX4's gain), limited to 200 deg/s.
    #[test]
    fn a_pure_yaw_error_is_the_yaw_gain() {
        let c = build();
        let q = from_euler_angles(0.0, 0.0, 0.0);
        let qd = from_euler_angles(0.0, 0.0, 0.1);
        let rate = c.rate_setpoint(&q, &qd, 0.0);
        // eq_z = 2 sin(w · 0.05) of the weighted half angle, K_z = 2.8/0.4.
        let want = 2.0 * (0.4f64 * 0.05).sin() * 2.8 / 0.4;
        assert_relative_eq!(rate[2], want, max_relative = 1e-9);
        assert!(rate[0].abs() < 1e-15 && rate[1].abs() < 1e-15);
    }
}
