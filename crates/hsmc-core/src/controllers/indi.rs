//! Incremental nonlinear dynamic inversion: Smeur, Chu and de Croon,
//! "Adaptive incremental nonlinear dynamic inversion for attitude control
//! of micro air vehicles" (JGCD 2016) for the attitude, and its outer loop
//! on the linear acceleration, as the Crazyflie firmware (GPL-3.0) flies
//! them at commit 2a18fc29: `src/modules/src/controller/controller_indi.c`
//! and `position_controller_indi.c` with their headers' defaults. hsmc's
//! own code, written from reading those files. Not in the paper.
//!
//! Inside it works as the firmware does, in NED and FRD (x forward, y
//! right, z down) and in counts of the legacy command: the angular
//! acceleration is the finite difference of the gyro through a
//! second-order Butterworth filter, and the actuators' state is a
//! first-order model of the commands, filtered alike; the command is the
//! filtered actuator state plus `G1⁻¹ (α_ref − α_filtered)` (the paper's
//! eq. (8), with its `G2` term for the rotors' spin-up on yaw).
//!
//! Where it differs from the firmware (docs/deviations.md): the outer loop
//! takes the world acceleration as the finite difference of the velocity
//! estimate (through the same filter), where the firmware rotates its
//! accelerometer by the filtered attitude: hsmc's controllers see the
//! state estimate, not the accelerometer; and no rotor speeds are fed
//! back (the firmware's INDI has none either). The firmware's filters and
//! actuator model are per 500 Hz step; here the filters are designed for
//! the control period and the actuator model's coefficient is the same
//! time constant at that period.

use super::cf_firmware::{self, Scale};
use super::gains::{check, check_each, GainError, Rule, Validate};
use super::{ControlOutput, Controller, SharedGains, Surfaces, TableEntry, Tunable, TunableGain};
use crate::math::sin_cos;
use crate::params::VehicleParams;
use crate::quat::body_rates;
use crate::real::{clamp, select, Real};
use crate::reference::RefSample;
use crate::{idx, Input, State};

/// The firmware's defaults (`controller_indi.h`, `position_controller_indi.c`).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields, default))]
pub struct IndiGains {
    /// Control effectiveness G1 per axis [p, q, r] (rad/s² per count) and
    /// G2 of yaw (rad/s² per count per step), Volodscoi's values.
    pub g1: [f64; 3],
    pub g2: f64,
    /// Attitude P: angle error (rad) to rate set point (1/s).
    pub att_p: [f64; 3],
    /// Rate P: rate error to angular acceleration set point (1/s).
    pub rate_p: [f64; 3],
    /// The actuator model's coefficient per 500 Hz step (first order).
    pub act_dyn: f64,
    /// Cut-off of the gyro, actuator, acceleration and attitude filters (Hz).
    pub filt_cutoff: f64,
    /// Outer loop: position P (1/s) and velocity P (1/s) per axis.
    pub k_xi: [f64; 3],
    pub k_dxi: [f64; 3],
    /// Vertical acceleration per thrust count (m/s² per count).
    pub k_thr: f64,
    /// Largest roll and pitch set point (deg).
    pub pq_clamp: f64,
    /// Largest thrust command (counts).
    pub max_thrust: f64,
}

impl Default for IndiGains {
    fn default() -> Self {
        Self {
            g1: [0.0066146, 0.0052125, 0.001497],
            g2: 0.000043475,
            att_p: [5.0; 3],
            rate_p: [24.0; 3],
            act_dyn: 0.03149,
            filt_cutoff: 8.0,
            k_xi: [1.0; 3],
            k_dxi: [5.0; 3],
            k_thr: 0.00024730,
            pq_clamp: 10.0,
            max_thrust: 60000.0,
        }
    }
}

impl Validate for IndiGains {
    fn validate(&self) -> Result<(), GainError> {
        let why = "the inversion divides by the control effectiveness";
        check_each("g1", &self.g1, Rule::Positive, why)?;
        check("g2", self.g2, Rule::NonNegative, "")?;
        check("k_thr", self.k_thr, Rule::Positive, why)?;
        let why = "each loop needs a positive gain";
        for (name, v) in [
            ("att_p", &self.att_p),
            ("rate_p", &self.rate_p),
            ("k_xi", &self.k_xi),
            ("k_dxi", &self.k_dxi),
        ] {
            check_each(name, v, Rule::Positive, why)?;
        }
        check(
            "act_dyn",
            self.act_dyn,
            Rule::Fraction,
            "a first-order model's coefficient per step",
        )?;
        check("filt_cutoff", self.filt_cutoff, Rule::Positive, "")?;
        check("pq_clamp", self.pq_clamp, Rule::Positive, "")?;
        check("max_thrust", self.max_thrust, Rule::Positive, "")
    }
}

impl Tunable for IndiGains {
    const TUNABLE: &'static [TunableGain] = &[
        TunableGain::elements("att_p", &[0, 1]),
        TunableGain::elements("rate_p", &[0, 1]),
        TunableGain::elements("att_p", &[2]),
        TunableGain::elements("rate_p", &[2]),
        TunableGain::elements("k_xi", &[0, 1]),
        TunableGain::elements("k_xi", &[2]),
        TunableGain::elements("k_dxi", &[0, 1]),
        TunableGain::elements("k_dxi", &[2]),
    ];
}

/// A second-order Butterworth low-pass's coefficients (the firmware's
/// `init_second_order_low_pass` with Q = 0.7071, Tustin with prewarping);
/// the filters of one cut-off share them, each with its own [`Lpf`].
#[derive(Clone, Copy, Debug)]
pub(crate) struct Butterworth {
    a: [f64; 2],
    b: [f64; 2],
}

/// One filter's memory: its last two inputs and outputs (zero at start,
/// as the firmware's `init_butterworth_2_low_pass(..., 0.0f)`).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Lpf<T> {
    i: [T; 2],
    pub(crate) o: [T; 2],
}

impl<T: Real> Lpf<T> {
    pub(crate) fn zero() -> Self {
        Self {
            i: [T::zero(); 2],
            o: [T::zero(); 2],
        }
    }
}

impl Butterworth {
    pub(crate) fn new(cutoff_hz: f64, sample_time: f64) -> Self {
        let tau = 1.0 / (2.0 * core::f64::consts::PI * cutoff_hz);
        let k = libm::tan(sample_time / (2.0 * tau));
        // The firmware's literal Q, not 1/√2.
        #[allow(clippy::approx_constant)]
        let q = 0.7071;
        let poly = k * k + k / q + 1.0;
        let b0 = k * k / poly;
        Self {
            a: [2.0 * (k * k - 1.0) / poly, (k * k - k / q + 1.0) / poly],
            b: [b0, 2.0 * b0],
        }
    }

    /// `update_second_order_low_pass`: the next output of the filter `m`.
    pub(crate) fn update<T: Real>(&self, m: &mut Lpf<T>, v: T) -> T {
        let out = T::lit(self.b[0]) * v + T::lit(self.b[1]) * m.i[0] + T::lit(self.b[0]) * m.i[1]
            - T::lit(self.a[0]) * m.o[0]
            - T::lit(self.a[1]) * m.o[1];
        m.i = [v, m.i[0]];
        m.o = [out, m.o[0]];
        out
    }
}

/// The loops' memory.
#[derive(Clone, Copy, Debug)]
struct Memory<T> {
    /// Gyro and actuator filters, per axis (FRD).
    rate: [Lpf<T>; 3],
    act: [Lpf<T>; 3],
    /// The actuator model's state and the last command (counts, FRD).
    u_act: [T; 3],
    du_r: T,
    /// Outer loop: acceleration, attitude and thrust filters; the thrust
    /// model's state (counts); the last thrust command; the last velocity
    /// (NED, for the acceleration).
    acc: [Lpf<T>; 3],
    ang: [Lpf<T>; 3],
    thr: Lpf<T>,
    t_inner: T,
    t_cmd: T,
    prev_vel: Option<[T; 3]>,
}

impl<T: Real> Memory<T> {
    fn zero() -> Self {
        let z = Lpf::zero();
        Memory {
            rate: [z; 3],
            act: [z; 3],
            u_act: [T::zero(); 3],
            du_r: T::zero(),
            acc: [z; 3],
            ang: [z; 3],
            thr: z,
            t_inner: T::zero(),
            t_cmd: T::zero(),
            prev_vel: None,
        }
    }
}

#[derive(Clone, Debug)]
pub struct Indi<T: Real = f64> {
    pub gains: IndiGains,
    scale: Scale<T>,
    dt: T,
    /// The actuator model's coefficient at this period.
    alpha: f64,
    /// The filters' coefficients (one cut-off for all, as the firmware's).
    lpf: Butterworth,
    m: Memory<T>,
}

impl<T: Real> TableEntry<T> for Indi<T> {
    type Gains = IndiGains;
    const USES_POSITION_PD: bool = false;
    const ON_PAPER_VEHICLE: bool = false;
    fn build(gains: &IndiGains, _: &SharedGains, vehicle: &VehicleParams<T>, ts: T) -> Self {
        let st = ts.to_f64();
        Indi {
            gains: *gains,
            scale: Scale::for_vehicle(vehicle),
            dt: ts,
            alpha: 1.0 - libm::pow(1.0 - gains.act_dyn, st * 500.0),
            lpf: Butterworth::new(gains.filt_cutoff, st),
            m: Memory::zero(),
        }
    }
}

/// The outer loop's command: roll and pitch set points (rad, FRD) and
/// thrust (counts).
struct Outer<T> {
    roll: T,
    pitch: T,
    thrust: T,
}

impl<T: Real> Indi<T> {
    /// `positionControllerINDI`: the linear-acceleration error inverted
    /// through the thrust direction's derivatives by roll, pitch and
    /// thrust (the firmware's G matrix) about the filtered attitude.
    fn outer(&mut self, pos: [T; 3], vel: [T; 3], att: [T; 3], r: &RefSample<T>) -> Outer<T> {
        let g = self.gains;
        let m = &mut self.m;
        let ref_pos = [r.pos[0], -r.pos[1], -r.pos[2]];
        let acc_ref: [T; 3] = core::array::from_fn(|i| {
            let v_ref = T::lit(g.k_xi[i]) * (ref_pos[i] - pos[i]);
            T::lit(g.k_dxi[i]) * (v_ref - vel[i])
        });
        let prev = m.prev_vel.unwrap_or(vel);
        m.prev_vel = Some(vel);
        let lpf = self.lpf;
        let acc: [T; 3] =
            core::array::from_fn(|i| lpf.update(&mut m.acc[i], (vel[i] - prev[i]) / self.dt));
        let af: [T; 3] = core::array::from_fn(|i| lpf.update(&mut m.ang[i], att[i]));
        let err: [T; 3] = core::array::from_fn(|i| acc_ref[i] - acc[i]);
        let (sf, cf) = sin_cos(af[0]);
        let (st, ct) = sin_cos(af[1]);
        let (sp, cp) = sin_cos(af[2]);
        let grav = T::lit(-9.81);
        let gm = [
            [
                (cf * sp - sf * st * cp) * grav,
                cf * ct * cp * grav,
                sf * sp + cf * st * cp,
            ],
            [
                (-cf * cp - sf * st * sp) * grav,
                cf * ct * sp * grav,
                -sf * cp + cf * st * sp,
            ],
            [-sf * ct * grav, -cf * st * grav, cf * ct],
        ];
        let x = solve3(&gm, &err);
        let t_tilde = -x[2] / T::lit(g.k_thr);
        let t_filtered = lpf.update(&mut m.thr, m.t_cmd);
        m.t_inner = m.t_inner + T::lit(self.alpha) * (t_filtered - m.t_inner);
        m.t_cmd = clamp(t_tilde + m.t_inner, T::zero(), T::lit(g.max_thrust));
        let lim = T::lit(g.pq_clamp.to_radians());
        Outer {
            roll: clamp(af[0] + x[0], -lim, lim),
            pitch: clamp(af[1] + x[1], -lim, lim),
            thrust: m.t_cmd,
        }
    }
}

/// `G⁻¹ e` for a 3×3 `G` by its adjugate (the firmware forms
/// `(GᵀG)⁻¹Gᵀ`, the same matrix for a square `G`).
fn solve3<T: Real>(g: &[[T; 3]; 3], e: &[T; 3]) -> [T; 3] {
    let c = |i: usize, j: usize| {
        let (r0, r1) = ((i + 1) % 3, (i + 2) % 3);
        let (c0, c1) = ((j + 1) % 3, (j + 2) % 3);
        g[r0][c0] * g[r1][c1] - g[r0][c1] * g[r1][c0]
    };
    let det = g[0][0] * c(0, 0) + g[0][1] * c(0, 1) + g[0][2] * c(0, 2);
    core::array::from_fn(|i| (c(0, i) * e[0] + c(1, i) * e[1] + c(2, i) * e[2]) / det)
}

impl<T: Real> Controller<T> for Indi<T> {
    fn reset(&mut self) {
        self.m = Memory::zero();
    }

    fn update(&mut self, x: &State<T>, r: &RefSample<T>) -> ControlOutput<T> {
        let g = self.gains;
        // NED position and velocity, FRD Euler angles and rates.
        let pos = [x[idx::X], -x[idx::Y], -x[idx::Z]];
        let vel = [x[idx::XD], -x[idx::YD], -x[idx::ZD]];
        let att = [x[idx::PHI], -x[idx::THETA], -x[idx::PSI]];
        let omega = body_rates(
            x[idx::PHI],
            x[idx::THETA],
            [x[idx::PHID], x[idx::THETAD], x[idx::PSID]],
        );
        let rates = [omega[0], -omega[1], -omega[2]];
        let outer = self.outer(pos, vel, att, r);
        // The firmware caps the set point's yaw to ±180 deg and does not
        // wrap the yaw error.
        let yaw_des = -crate::math::wrap_angle(r.pos[3]);
        let desired = [outer.roll, outer.pitch, yaw_des];
        let m = &mut self.m;
        let dt = self.dt;
        let mut u_in = [T::zero(); 3];
        for i in 0..3 {
            let rate_des = T::lit(g.att_p[i]) * (desired[i] - att[i]);
            let before = m.rate[i].o[0];
            let now = self.lpf.update(&mut m.rate[i], rates[i]);
            let rate_d = (now - before) / dt;
            let act = self.lpf.update(&mut m.act[i], m.u_act[i]);
            let accel_ref = T::lit(g.rate_p[i]) * (rate_des - rates[i]);
            let du = if i == 2 {
                (accel_ref - rate_d + T::lit(g.g2) * m.du_r) / T::lit(g.g1[2] + g.g2)
            } else {
                (accel_ref - rate_d) / T::lit(g.g1[i])
            };
            if i == 2 {
                m.du_r = du;
            }
            let bound = T::lit(cf_firmware::MOMENT_LIMIT);
            u_in[i] = clamp(act + du, -bound, bound);
            m.u_act[i] = m.u_act[i] + T::lit(self.alpha) * (u_in[i] - m.u_act[i]);
        }
        // Below 300 counts of thrust the firmware holds the increments at
        // zero ("without this the inputs will increment to the maximum
        // before even getting in the air").
        let on = outer.thrust.simd_ge(T::lit(300.0));
        for i in 0..3 {
            u_in[i] = select(on, || u_in[i], T::zero);
            m.u_act[i] = select(on, || m.u_act[i], T::zero);
        }
        let sc = &self.scale;
        // FRD counts to FLU moments: (p, −q, −r).
        let torque = [
            u_in[0] * sc.torque[0],
            -u_in[1] * sc.torque[1],
            -u_in[2] * sc.torque[2],
        ];
        let fz = outer.thrust * T::lit(cf_firmware::thrust_of_counts(1.0)) * sc.mass;
        ControlOutput {
            u: Input::new(fz, torque[0], torque[1], torque[2]),
            attitude_ref: [outer.roll, -outer.pitch, -yaw_des],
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

    fn build(ts: f64) -> Indi {
        let g = super::super::ControllerGains::default();
        Indi::build(
            &IndiGains::default(),
            &g.shared(),
            &cf_firmware::vehicle(),
            ts,
        )
    }

    /// The filter passes a constant with unit gain and its coefficients
    /// are the firmware's formula's.
    #[test]
    fn the_butterworth_filter_has_unit_gain() {
        let f = Butterworth::new(8.0, 0.002);
        let mut m = Lpf::zero();
        let mut out = 0.0;
        for _ in 0..2000 {
            out = f.update(&mut m, 3.0f64);
        }
        assert_relative_eq!(out, 3.0, max_relative = 1e-9);
        let s = f.b[0] + f.b[1] + f.b[0];
        assert_relative_eq!(s, 1.0 + f.a[0] + f.a[1], max_relative = 1e-12);
    }

    /// At 500 Hz the actuator model's coefficient is the firmware's.
    #[test]
    fn the_actuator_model_is_the_firmwares_at_500_hz() {
        assert_relative_eq!(build(0.002).alpha, 0.03149, max_relative = 1e-12);
        // At 100 Hz, five of its steps in one.
        assert_relative_eq!(
            build(0.01).alpha,
            1.0 - (1.0f64 - 0.03149).powi(5),
            max_relative = 1e-12
        );
    }

    /// The inversion solves G x = e: a pure vertical acceleration error
    /// at level flight asks for thrust only.
    #[test]
    fn a_vertical_error_asks_for_thrust_only() {
        let z = 0.0f64;
        let one = 1.0f64;
        let g = -9.81;
        // Level, yaw 0: G = [[0, g, 0], [−g, 0, 0], [0, 0, 1]].
        let gm = [[z, g, z], [-g, z, z], [z, z, one]];
        let x = solve3(&gm, &[0.0, 0.0, -2.0]);
        assert_eq!(&x[..2], &[0.0, 0.0]);
        assert_relative_eq!(x[2], -2.0, max_relative = 1e-15);
        // A northward error (x) pitches nose down: θ_FRD < 0.
        let x = solve3(&gm, &[1.0, 0.0, 0.0]);
        assert_relative_eq!(x[1], 1.0 / g, max_relative = 1e-15);
    }

    /// Holding a hover below the set point: the thrust grows from the
    /// thrust model's zero start and the vehicle is asked to climb; no
    /// moment while level, still and on heading.
    #[test]
    fn below_the_set_point_it_climbs_without_moments() {
        let mut c = build(0.002);
        let x = State::zeros();
        let r = RefSample::hold([0.0, 0.0, 0.5, 0.0]);
        let mut last = 0.0;
        for _ in 0..50 {
            let u = c.update(&x, &r).u;
            assert!(u[0] >= last, "{u:?}");
            last = u[0];
            assert_eq!([u[1], u[2], u[3]], [0.0; 3]);
        }
        assert!(last > 0.0);
        c.reset();
        assert_eq!(c.m.t_cmd, 0.0);
    }

    /// A roll rate is damped: the moment opposes it.
    #[test]
    fn a_roll_rate_is_damped() {
        let mut c = build(0.002);
        let mut x = State::zeros();
        let r = RefSample::hold([0.0, 0.0, 1.0, 0.0]);
        // The thrust is incremental: held 1 m below the set point (no
        // acceleration measured) it builds up past its 300-count threshold.
        for _ in 0..200 {
            c.update(&x, &r);
        }
        x[idx::PHID] = 0.5;
        let u = c.update(&x, &r).u;
        assert!(u[1] < 0.0, "{u:?}");
    }
}
