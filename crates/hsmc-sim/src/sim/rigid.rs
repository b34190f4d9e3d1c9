//! The rigid-body plant stage (`[plant] model = "rigid-body"`): the wrench
//! the actuator stage produced becomes rotor speed commands through the
//! airframe's inverse allocation, `hsmc_core::rigid_body` flies them with
//! the wind through the airspeed, and the loop sees the 12 Euler
//! quantities.

use super::PlantLog;
use crate::config::Config;
use crate::sensors::Truth;
use hsmc_core::ins::imu::ideal_imu;
use hsmc_core::model::Disturbance;
use hsmc_core::nalgebra::{Matrix4, Vector3};
use hsmc_core::quat::rotation;
use hsmc_core::real::{select, Lanes};
use hsmc_core::rigid_body::{
    derivative, euler_state, from_euler, rotor_speed_commands, step, Airframe, RigidState,
};
use hsmc_core::{Input, State};

/// The rigid body's log columns: the unit quaternion body-to-world (w, x,
/// y, z), the rotor speeds the motors reached (rad/s) and the body-frame
/// airspeed Rᵀ(v − wind) (m/s, the wind held over the period that ended).
pub const LOG_COLUMNS: [&str; 11] = [
    "qw",
    "qx",
    "qy",
    "qz",
    "rotor1",
    "rotor2",
    "rotor3",
    "rotor4",
    "airspeed_x",
    "airspeed_y",
    "airspeed_z",
];

pub(crate) struct RigidPlant<L: Lanes> {
    airframe: Airframe<L>,
    alloc_inv: Matrix4<L>,
    state: RigidState<L>,
    substeps: usize,
    /// The world wind of the last period.
    wind: Vector3<L>,
    /// `simulation.ground_clamp`: z held at 0 or above, as the paper plant.
    ground: bool,
    /// The IMU's samples of the last period, per lane (onboard estimator).
    imu: Option<ImuTap>,
}

/// The IMU samples a period into `per_period` intervals and reads, for
/// each, the mean of the ideal IMU at its two ends (trapezoid).
struct ImuTap {
    per_period: usize,
    lever: Vector3<f64>,
    truth: Vec<Vec<Truth>>,
    /// Samples taken so far: the next ends at (count + 1) · ts / per_period.
    count: u64,
}

fn clamp_ground<L: Lanes>(s: &mut RigidState<L>, on: bool) {
    if on {
        let z = s.pos.z;
        s.pos.z = select(z.simd_lt(L::zero()), L::zero, || z);
    }
}

/// Lane `l` of a lane state.
fn lane_state<L: Lanes>(s: &RigidState<L>, l: usize) -> RigidState {
    let v = |v: &Vector3<L>| Vector3::new(v.x.lane(l), v.y.lane(l), v.z.lane(l));
    RigidState {
        pos: v(&s.pos),
        vel: v(&s.vel),
        q: s.q.map(|c| c.lane(l)),
        omega: v(&s.omega),
        rotors: s.rotors.map(|w| w.lane(l)),
    }
}

impl<L: Lanes> RigidPlant<L> {
    /// Lane `l` flies the airframe `of(l)`, from the Euler state `x0` with
    /// its rotors at that airframe's hover speed.
    pub(crate) fn new(cfg: &Config, of: impl Fn(usize) -> Airframe, x0: &State<L>) -> Self {
        let airframe = Airframe::<L>::from_lanes(&of);
        let hover = L::from_lanes(|l| of(l).hover_speed());
        // The mixer's allocation is the nominal airframe's, which the lanes
        // share (a flight's k_η error is its rotors', not the mixer's);
        // validation refused layouts without an inverse.
        let inv = cfg
            .plant_airframe()
            .allocation_inverse()
            .unwrap_or_else(Matrix4::zeros);
        Self {
            airframe,
            alloc_inv: inv.map(L::lit),
            state: from_euler(x0, hover),
            substeps: cfg.simulation.substeps as usize,
            wind: Vector3::zeros(),
            ground: cfg.simulation.ground_clamp,
            imu: None,
        }
    }

    /// Samples the IMU `per_period` times a period, at `lever` (body, m).
    pub(crate) fn with_imu(mut self, per_period: usize, lever: [f64; 3]) -> Self {
        self.imu = Some(ImuTap {
            per_period,
            lever: Vector3::from(lever),
            truth: (0..L::WIDTH)
                .map(|_| Vec::with_capacity(per_period))
                .collect(),
            count: 0,
        });
        self
    }

    /// Lane `l`'s IMU truth over the last period (empty before the first).
    pub(crate) fn imu_truth(&self, l: usize) -> &[Truth] {
        self.imu.as_ref().map_or(&[], |tap| &tap.truth[l])
    }

    /// One control period `ts` with the wrench `u`, the world wind `wind`
    /// and the disturbance `ext` held; the new Euler state.
    #[inline(always)]
    pub(crate) fn advance(
        &mut self,
        u: &Input<L>,
        wind: &Vector3<L>,
        ext: &Disturbance<L>,
        ts: L,
    ) -> State<L> {
        let cmd = rotor_speed_commands(&self.alloc_inv, u);
        self.wind = *wind;
        if self.imu.is_some() {
            self.advance_sampled(&cmd, wind, ext, ts);
            return euler_state(&self.state);
        }
        self.state = step(
            &self.airframe,
            &self.state,
            &cmd,
            wind,
            ext,
            ts,
            self.substeps,
        );
        self.clamp_ground();
        euler_state(&self.state)
    }

    /// The body's state, for [`Self::restore`].
    pub(crate) fn snapshot(&self) -> RigidState<L> {
        self.state
    }

    /// Back to a state [`Self::snapshot`] took.
    pub(crate) fn restore(&mut self, s: RigidState<L>) {
        self.state = s;
    }

    fn clamp_ground(&mut self) {
        clamp_ground(&mut self.state, self.ground);
    }

    /// [`Self::advance`] in the IMU's intervals (the same sub-step length),
    /// recording what the IMU reads in each.
    #[inline(never)]
    fn advance_sampled(&mut self, cmd: &[L; 4], wind: &Vector3<L>, ext: &Disturbance<L>, ts: L) {
        let Some(tap) = self.imu.as_mut() else {
            return;
        };
        let n = tap.per_period;
        let substeps = self.substeps.div_ceil(n).max(1);
        let dt = ts / L::lit(n as f64);
        for lane in &mut tap.truth {
            lane.clear();
        }
        let a = &self.airframe;
        for j in 0..n {
            let start = derivative(a, &self.state, cmd, wind, ext);
            let before = self.state;
            self.state = step(a, &self.state, cmd, wind, ext, dt, substeps);
            clamp_ground(&mut self.state, self.ground);
            let end = derivative(a, &self.state, cmd, wind, ext);
            for (l, lane) in tap.truth.iter_mut().enumerate() {
                let g = a.gravity.lane(l);
                let (w0, f0) = ideal_imu(
                    &lane_state(&before, l),
                    &lane_state(&start, l),
                    g,
                    &tap.lever,
                );
                let s = lane_state(&self.state, l);
                let (w1, f1) = ideal_imu(&s, &lane_state(&end, l), g, &tap.lever);
                lane.push(Truth {
                    t: (tap.count + j as u64 + 1) as f64 * dt.lane(l),
                    gyro: (w0 + w1) * 0.5,
                    accel: (f0 + f1) * 0.5,
                    p: s.pos,
                    v: s.vel,
                    q: s.q,
                });
            }
        }
        tap.count += n as u64;
    }

    /// Lane `l`'s quaternion, rotor speeds and body airspeed, in the
    /// columns of [`LOG_COLUMNS`].
    pub(crate) fn log(&self, l: usize) -> PlantLog {
        let s = &self.state;
        let lane = |v: &Vector3<L>| Vector3::new(v.x.lane(l), v.y.lane(l), v.z.lane(l));
        let q = s.q.map(|c| c.lane(l));
        let r = rotation(&q);
        let air = r.transpose() * (lane(&s.vel) - lane(&self.wind));
        let w = s.rotors.map(|w| w.lane(l));
        PlantLog::new(
            &LOG_COLUMNS,
            &[
                q[0], q[1], q[2], q[3], w[0], w[1], w[2], w[3], air.x, air.y, air.z,
            ],
        )
    }
}
