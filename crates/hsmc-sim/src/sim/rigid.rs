//! The rigid-body plant stage (`[plant] model = "rigid-body"`): the wrench
//! the actuator stage produced becomes rotor speed commands through the
//! airframe's inverse allocation, `hsmc_core::rigid_body` flies them with
//! the wind through the airspeed, and the loop sees the 12 Euler
//! quantities.

use super::RigidLog;
use crate::config::Config;
use hsmc_core::model::Disturbance;
use hsmc_core::nalgebra::{Matrix4, Vector3};
use hsmc_core::real::{select, Lanes};
use hsmc_core::rigid_body::{
    euler_state, from_euler, rotation, rotor_speed_commands, step_with, Airframe, RigidState,
};
use hsmc_core::{Input, State};

pub(crate) struct RigidPlant<L: Lanes> {
    airframe: Airframe<L>,
    alloc_inv: Matrix4<L>,
    state: RigidState<L>,
    substeps: usize,
    /// The world wind of the last period.
    wind: Vector3<L>,
    /// `simulation.ground_clamp`: z held at 0 or above, as the paper plant.
    ground: bool,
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
        }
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
        self.state = step_with(
            &self.airframe,
            &self.state,
            &cmd,
            wind,
            ext,
            ts,
            self.substeps,
        );
        if self.ground {
            let z = self.state.pos.z;
            self.state.pos.z = select(z.simd_lt(L::zero()), L::zero, || z);
        }
        euler_state(&self.state)
    }

    /// Lane `l`'s quaternion, rotor speeds and body airspeed.
    pub(crate) fn log(&self, l: usize) -> RigidLog {
        let s = &self.state;
        let lane = |v: &Vector3<L>| Vector3::new(v.x.lane(l), v.y.lane(l), v.z.lane(l));
        let q = s.q.map(|c| c.lane(l));
        let r = rotation(&q);
        let air = r.transpose() * (lane(&s.vel) - lane(&self.wind));
        RigidLog {
            q,
            rotors: s.rotors.map(|w| w.lane(l)),
            airspeed: [air.x, air.y, air.z],
        }
    }
}
