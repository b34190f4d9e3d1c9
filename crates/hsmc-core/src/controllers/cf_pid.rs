//! The Crazyflie firmware's cascaded PID, its default controller: position
//! P(I) → velocity PI → attitude PI(D) → rate PI(D), as
//! bitcraze/crazyflie-firmware (GPL-3.0) implements it at commit 2a18fc29
//! in `src/modules/src/controller/controller_pid.c`,
//! `position_controller_pid.c`, `attitude_pid_controller.c` and
//! `src/utils/src/pid.c`, with the default gains of
//! `src/platform/interface/platform_defaults_cf2.h`. hsmc's own code,
//! written from reading those files. Not in the paper.
//!
//! Like the firmware it works in degrees and in the firmware's legacy
//! pitch sign (nose up positive) inside; the position loop runs every
//! `position_period` (the firmware's 100 Hz), the attitude and rate loops
//! every control period (the firmware's 500 Hz). The firmware's commands
//! are counts (thrust, roll, pitch, yaw); [`cf_firmware::Scale`] turns them
//! into newtons and newton-metres for the flown vehicle.
//!
//! Where it differs from the firmware (docs/deviations.md): the firmware's
//! 20 Hz low-pass filters on the position and velocity loops' D terms are
//! left out (their default D gains are 0, so they change nothing), the
//! int16 rounding of the rate loop's output is not applied (it is clamped
//! to ±32767 only), and the set point is always a position with a yaw
//! angle (the firmware's `modeAbs`).

use super::cf_firmware::{self, Scale};
use super::gains::{check, check_each, GainError, Rule, Validate};
use super::{ControlOutput, Controller, SharedGains, Surfaces, TableEntry, Tunable, TunableGain};
use crate::math::sin_cos;
use crate::params::VehicleParams;
use crate::real::{clamp, select, Real};
use crate::reference::RefSample;
use crate::{idx, Input, State};

/// The firmware's defaults (`platform_defaults_cf2.h`, `PID_*`), per axis
/// [x or roll, y or pitch, z or yaw].
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields, default))]
pub struct CfPidGains {
    /// Position P (1/s) and I (1/s²): position error to velocity set point.
    pub pos_kp: [f64; 3],
    pub pos_ki: [f64; 3],
    /// Velocity P (deg per m/s for x and y, thrust/1000 counts per m/s for
    /// z) and I.
    pub vel_kp: [f64; 3],
    pub vel_ki: [f64; 3],
    /// Attitude P (1/s), I (1/s²), D (1): angle error (deg) to rate set
    /// point (deg/s); the integrators' bounds (deg·s).
    pub att_kp: [f64; 3],
    pub att_ki: [f64; 3],
    pub att_kd: [f64; 3],
    pub att_i_limit: [f64; 3],
    /// Rate P, I, D: rate error (deg/s) to command counts; the
    /// integrators' bounds (deg).
    pub rate_kp: [f64; 3],
    pub rate_ki: [f64; 3],
    pub rate_kd: [f64; 3],
    pub rate_i_limit: [f64; 3],
    /// Largest velocity set point per axis (m/s; the firmware allows 10 %
    /// over it, `velMaxOverhead`).
    pub vel_max: [f64; 3],
    /// Largest roll and pitch set point (deg).
    pub rp_max: f64,
    /// Thrust at zero velocity error (counts, `PID_VEL_THRUST_BASE`) and
    /// the least thrust commanded (`PID_VEL_THRUST_MIN`).
    pub thrust_base: f64,
    pub thrust_min: f64,
    /// The period of the position and velocity loops (s, the firmware's
    /// `POSITION_RATE` of 100 Hz); rounded to a whole number of control
    /// periods, at least one.
    pub position_period: f64,
}

impl Default for CfPidGains {
    fn default() -> Self {
        Self {
            pos_kp: [2.0, 2.0, 2.0],
            pos_ki: [0.0, 0.0, 0.5],
            vel_kp: [25.0, 25.0, 25.0],
            vel_ki: [1.0, 1.0, 15.0],
            att_kp: [6.0, 6.0, 6.0],
            att_ki: [3.0, 3.0, 1.0],
            att_kd: [0.0, 0.0, 0.35],
            att_i_limit: [20.0, 20.0, 360.0],
            rate_kp: [250.0, 250.0, 120.0],
            rate_ki: [500.0, 500.0, 16.7],
            rate_kd: [2.5, 2.5, 0.0],
            rate_i_limit: [33.3, 33.3, 166.7],
            vel_max: [1.0, 1.0, 1.0],
            rp_max: 20.0,
            thrust_base: 36000.0,
            thrust_min: 20000.0,
            position_period: 0.01,
        }
    }
}

impl Validate for CfPidGains {
    fn validate(&self) -> Result<(), GainError> {
        let why = "each loop of the cascade needs a positive proportional gain";
        for (name, v) in [
            ("pos_kp", &self.pos_kp),
            ("vel_kp", &self.vel_kp),
            ("att_kp", &self.att_kp),
            ("rate_kp", &self.rate_kp),
            ("vel_max", &self.vel_max),
        ] {
            check_each(name, v, Rule::Positive, why)?;
        }
        for (name, v) in [
            ("pos_ki", &self.pos_ki),
            ("vel_ki", &self.vel_ki),
            ("att_ki", &self.att_ki),
            ("att_kd", &self.att_kd),
            ("att_i_limit", &self.att_i_limit),
            ("rate_ki", &self.rate_ki),
            ("rate_kd", &self.rate_kd),
            ("rate_i_limit", &self.rate_i_limit),
        ] {
            check_each(name, v, Rule::NonNegative, "")?;
        }
        check("rp_max", self.rp_max, Rule::Positive, "")?;
        check("thrust_base", self.thrust_base, Rule::Positive, "")?;
        check("thrust_min", self.thrust_min, Rule::NonNegative, "")?;
        check("position_period", self.position_period, Rule::Positive, "")
    }
}

impl Tunable for CfPidGains {
    const TUNABLE: &'static [TunableGain] = &[
        TunableGain::elements("pos_kp", &[0, 1]),
        TunableGain::elements("pos_kp", &[2]),
        TunableGain::elements("vel_kp", &[0, 1]),
        TunableGain::elements("vel_kp", &[2]),
        TunableGain::elements("att_kp", &[0, 1]),
        TunableGain::elements("rate_kp", &[0, 1]),
        TunableGain::elements("rate_kd", &[0, 1]),
        TunableGain::elements("rate_kp", &[2]),
    ];
}

/// `pidUpdate`'s memory: the integral and the last measurement.
#[derive(Clone, Copy, Debug)]
struct PidState<T> {
    integ: T,
    prev: T,
}

/// One PID of the firmware's `pid.c`: gains, integral bound and output
/// bound (0: none, as the firmware's).
#[derive(Clone, Copy, Debug)]
struct PidGains {
    kp: f64,
    ki: f64,
    kd: f64,
    i_limit: f64,
    out_limit: f64,
}

/// `e` moved by ±360 into ±180 once, as `pidUpdate` does for yaw.
fn wrap_deg<T: Real>(e: T) -> T {
    let full = T::lit(360.0);
    let half = T::lit(180.0);
    let e = select(e.simd_gt(half), || e - full, || e);
    select(e.simd_lt(-half), || e + full, || e)
}

/// `pidUpdate`: P on the error, D on the measurement (no derivative kick),
/// I after its update, each bound as the firmware's.
fn pid_update<T: Real>(
    k: PidGains,
    s: &mut PidState<T>,
    desired: T,
    measured: T,
    dt: T,
    yaw: bool,
) -> T {
    let mut error = desired - measured;
    let mut delta = -(measured - s.prev);
    if yaw {
        error = wrap_deg(error);
        delta = wrap_deg(delta);
    }
    let mut integ = s.integ + error * dt;
    if k.i_limit != 0.0 {
        integ = clamp(integ, T::lit(-k.i_limit), T::lit(k.i_limit));
    }
    s.integ = integ;
    s.prev = measured;
    let out = error * T::lit(k.kp) + delta / dt * T::lit(k.kd) + integ * T::lit(k.ki);
    if k.out_limit != 0.0 {
        clamp(out, T::lit(-k.out_limit), T::lit(k.out_limit))
    } else {
        out
    }
}

/// The twelve PIDs' memory: position, velocity, attitude, rate, each
/// [x or roll, y or pitch, z or yaw].
#[derive(Clone, Copy, Debug)]
struct Loops<T> {
    pos: [PidState<T>; 3],
    vel: [PidState<T>; 3],
    att: [PidState<T>; 3],
    rate: [PidState<T>; 3],
}

#[derive(Clone, Debug)]
pub struct CfPid<T: Real = f64> {
    pub gains: CfPidGains,
    scale: Scale<T>,
    dt: T,
    /// Control periods per run of the position loop.
    position_every: usize,
    loops: Loops<T>,
    /// The position loop's last output: thrust (counts), roll and pitch
    /// set points (deg, legacy pitch sign).
    thrust: T,
    roll_des: T,
    pitch_des: T,
    steps: usize,
    /// Whether the next step is the first: the firmware resets its PIDs to
    /// the state then (`controllerPidReinitialize` on a new set-point mode).
    fresh: bool,
}

impl<T: Real> TableEntry<T> for CfPid<T> {
    type Gains = CfPidGains;
    const USES_POSITION_PD: bool = false;
    const ON_PAPER_VEHICLE: bool = false;
    fn build(gains: &CfPidGains, _: &SharedGains, vehicle: &VehicleParams<T>, ts: T) -> Self {
        let zero = PidState {
            integ: T::zero(),
            prev: T::zero(),
        };
        let every = libm::round(gains.position_period / ts.to_f64()).max(1.0);
        CfPid {
            gains: *gains,
            scale: Scale::for_vehicle(vehicle),
            dt: ts,
            position_every: every as usize,
            loops: Loops {
                pos: [zero; 3],
                vel: [zero; 3],
                att: [zero; 3],
                rate: [zero; 3],
            },
            thrust: T::zero(),
            roll_des: T::zero(),
            pitch_des: T::zero(),
            steps: 0,
            fresh: true,
        }
    }
}

/// The firmware's view of the state: position and velocity (m, m/s),
/// roll, legacy pitch and yaw (deg), gyro with the legacy pitch sign
/// (deg/s), as `controllerPid` reads `state` and `sensors`.
struct FirmwareView<T> {
    pos: [T; 3],
    vel: [T; 3],
    euler: [T; 3],
    gyro: [T; 3],
}

fn view<T: Real>(x: &State<T>) -> FirmwareView<T> {
    let deg = T::lit(180.0 / core::f64::consts::PI);
    let omega = crate::quat::body_rates(
        x[idx::PHI],
        x[idx::THETA],
        [x[idx::PHID], x[idx::THETAD], x[idx::PSID]],
    );
    FirmwareView {
        pos: [x[idx::X], x[idx::Y], x[idx::Z]],
        vel: [x[idx::XD], x[idx::YD], x[idx::ZD]],
        euler: [x[idx::PHI] * deg, -x[idx::THETA] * deg, x[idx::PSI] * deg],
        gyro: [omega[0] * deg, -omega[1] * deg, omega[2] * deg],
    }
}

/// `capAngle`: into ±180 deg.
fn cap_angle<T: Real>(a: T) -> T {
    crate::math::wrap_half_period(a, 180.0)
}

impl<T: Real> CfPid<T> {
    fn pid(kp: f64, ki: f64, kd: f64, i_limit: f64, out_limit: f64) -> PidGains {
        PidGains {
            kp,
            ki,
            kd,
            i_limit,
            out_limit,
        }
    }

    /// `controllerPidReinitialize`: every PID forgets, measuring from the
    /// present state (`pidReset`).
    fn reinitialize(&mut self, v: &FirmwareView<T>) {
        for i in 0..3 {
            self.loops.pos[i] = PidState {
                integ: T::zero(),
                prev: v.pos[i],
            };
            self.loops.att[i] = PidState {
                integ: T::zero(),
                prev: v.euler[i],
            };
            for s in [&mut self.loops.vel[i], &mut self.loops.rate[i]] {
                *s = PidState {
                    integ: T::zero(),
                    prev: T::zero(),
                };
            }
        }
        self.roll_des = v.euler[0];
        self.pitch_des = v.euler[1];
    }

    /// `positionController` and `velocityController` for a position set
    /// point: the thrust (counts) and the roll and pitch set points (deg).
    fn position_loop(&mut self, v: &FirmwareView<T>, r: &RefSample<T>) {
        let g = self.gains;
        let dt = T::lit(g.position_period);
        let (s, c) = sin_cos(v.euler[2] / T::lit(180.0 / core::f64::consts::PI));
        let body = |x: T, y: T| (x * c + y * s, -x * s + y * c);
        let (sp_x, sp_y) = body(r.pos[0], r.pos[1]);
        let (st_x, st_y) = body(v.pos[0], v.pos[1]);
        let over = 1.1;
        let pos = |i: usize, limit: f64| Self::pid(g.pos_kp[i], g.pos_ki[i], 0.0, 5000.0, limit);
        let l = &mut self.loops;
        let vx = pid_update(
            pos(0, g.vel_max[0] * over),
            &mut l.pos[0],
            sp_x,
            st_x,
            dt,
            false,
        );
        let vy = pid_update(
            pos(1, g.vel_max[1] * over),
            &mut l.pos[1],
            sp_y,
            st_y,
            dt,
            false,
        );
        let vz_limit = g.vel_max[2].max(0.5) * over;
        let vz = pid_update(
            pos(2, vz_limit),
            &mut l.pos[2],
            r.pos[2],
            v.pos[2],
            dt,
            false,
        );
        let (bvx, bvy) = body(v.vel[0], v.vel[1]);
        let rp = g.rp_max;
        let vel = |i: usize, limit: f64| Self::pid(g.vel_kp[i], g.vel_ki[i], 0.0, 5000.0, limit);
        let pitch = -pid_update(vel(0, rp * over), &mut l.vel[0], vx, bvx, dt, false);
        let roll = -pid_update(vel(1, rp * over), &mut l.vel[1], vy, bvy, dt, false);
        self.roll_des = clamp(roll, T::lit(-rp), T::lit(rp));
        self.pitch_des = clamp(pitch, T::lit(-rp), T::lit(rp));
        // The thrust loop's output is bounded to half the command range
        // per 1000 counts (`UINT16_MAX / 2 / thrustScale`, integer halving).
        let raw = pid_update(
            vel(2, 32767.0 / 1000.0),
            &mut l.vel[2],
            vz,
            v.vel[2],
            dt,
            false,
        );
        let thrust = (raw * T::lit(1000.0) + T::lit(g.thrust_base)).max(T::lit(g.thrust_min));
        self.thrust = clamp(thrust, T::zero(), T::lit(65535.0));
    }
}

impl<T: Real> Controller<T> for CfPid<T> {
    fn reset(&mut self) {
        self.steps = 0;
        self.fresh = true;
    }

    fn update(&mut self, x: &State<T>, r: &RefSample<T>) -> ControlOutput<T> {
        let v = view(x);
        if self.fresh {
            self.reinitialize(&v);
            self.fresh = false;
        }
        let deg = T::lit(180.0 / core::f64::consts::PI);
        let yaw_des = cap_angle(r.pos[3] * deg);
        // Not `is_multiple_of`: the chip's rustc (1.85) has none.
        #[allow(clippy::manual_is_multiple_of)]
        let position_due = self.steps % self.position_every == 0;
        if position_due {
            self.position_loop(&v, r);
        }
        self.steps = self.steps.wrapping_add(1);
        let g = self.gains;
        let att = |i: usize| {
            CfPid::<T>::pid(g.att_kp[i], g.att_ki[i], g.att_kd[i], g.att_i_limit[i], 0.0)
        };
        let rate = |i: usize| {
            CfPid::<T>::pid(
                g.rate_kp[i],
                g.rate_ki[i],
                g.rate_kd[i],
                g.rate_i_limit[i],
                0.0,
            )
        };
        let dt = self.dt;
        let l = &mut self.loops;
        let desired = [self.roll_des, self.pitch_des, yaw_des];
        let rates: [T; 3] = core::array::from_fn(|i| {
            pid_update(att(i), &mut l.att[i], desired[i], v.euler[i], dt, i == 2)
        });
        let lim = T::lit(32767.0);
        let out: [T; 3] = core::array::from_fn(|i| {
            clamp(
                pid_update(rate(i), &mut l.rate[i], rates[i], v.gyro[i], dt, false),
                -lim,
                lim,
            )
        });
        // The legacy command is (roll, pitch, −yaw) = out: in the body's
        // axes (FLU) the moments are (out_x, −out_y, out_z) counts.
        let sc = &self.scale;
        let torque = [
            out[0] * sc.torque[0],
            -out[1] * sc.torque[1],
            out[2] * sc.torque[2],
        ];
        let fz = self.thrust * T::lit(cf_firmware::thrust_of_counts(1.0)) * sc.mass;
        ControlOutput {
            u: Input::new(fz, torque[0], torque[1], torque[2]),
            attitude_ref: [self.roll_des / deg, -self.pitch_des / deg, yaw_des / deg],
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

    fn build(ts: f64) -> CfPid {
        let g = super::super::ControllerGains::default();
        CfPid::build(
            &CfPidGains::default(),
            &g.shared(),
            &cf_firmware::vehicle(),
            ts,
        )
    }

    /// Level on the set point at rest: the thrust base and no moment.
    #[test]
    fn on_the_set_point_it_commands_the_thrust_base() {
        let mut c = build(0.002);
        let mut x = State::zeros();
        x[idx::Z] = 1.0;
        let out = c.update(&x, &RefSample::hold([0.0, 0.0, 1.0, 0.0]));
        assert_relative_eq!(
            out.u[0],
            cf_firmware::thrust_of_counts(36000.0),
            max_relative = 1e-14
        );
        assert_eq!([out.u[1], out.u[2], out.u[3]], [0.0; 3]);
    }

    /// The cascade by hand, one step from rest 0.1 m behind the set point
    /// (x): velocity set point 2·0.1 = 0.2 m/s; pitch set point (legacy)
    /// −(25·0.2 + 1·0.2·0.01) deg; the attitude loop asks 6 + 3·dt times
    /// that as a rate; the rate loop 250 + 500·dt times that, plus nothing
    /// from D (the gyro is zero, as the reset's previous rate).
    #[test]
    fn one_step_of_the_cascade_by_hand() {
        let dt = 0.002;
        let mut c = build(dt);
        let mut x = State::zeros();
        x[idx::X] = -0.1;
        let out = c.update(&x, &RefSample::hold([0.0; 4]));
        let vx = 2.0 * 0.1;
        let pitch = -(25.0 * vx + 1.0 * vx * 0.01);
        let rate = 6.0 * pitch + 3.0 * pitch * dt;
        let cmd = 250.0 * rate + 500.0 * rate * dt;
        let per = cf_firmware::torque_per_count()[1];
        // Legacy pitch negative (nose down) is a positive FLU τy.
        assert_relative_eq!(out.u[2], -cmd * per, max_relative = 1e-12);
        assert!(out.u[2] > 0.0);
        assert_relative_eq!(
            out.attitude_ref[1],
            -pitch.to_radians(),
            max_relative = 1e-12
        );
    }

    /// The position loop runs every fifth period at 500 Hz: its thrust is
    /// held in between, while the rate loop runs every period.
    #[test]
    fn the_position_loop_runs_at_its_own_rate() {
        let mut c = build(0.002);
        assert_eq!(c.position_every, 5);
        let r = RefSample::hold([0.0, 0.0, 1.0, 0.0]);
        let mut x = State::zeros();
        let first = c.update(&x, &r).u[0];
        x[idx::Z] = 0.5;
        for _ in 0..4 {
            assert_eq!(c.update(&x, &r).u[0], first);
        }
        assert!(c.update(&x, &r).u[0] < first);
        assert_eq!(build(0.01).position_every, 1);
    }

    #[test]
    fn yaw_errors_wrap_and_angles_cap() {
        assert_eq!(wrap_deg(190.0), -170.0);
        assert_eq!(wrap_deg(-190.0), 170.0);
        assert_eq!(wrap_deg(90.0), 90.0);
        assert!((cap_angle(190.0) + 170.0f64).abs() < 1e-12);
        assert!((cap_angle(-540.0) + 180.0f64).abs() < 1e-12);
        assert!((cap_angle(30.0) - 30.0f64).abs() < 1e-12);
    }
}
