//! The simulator's plant stage: the paper's 12-state plant or the rigid
//! body (`[plant] model`), one value the loop, the lanes and the plant on
//! its own ([`crate::plant::SilPlant`]) advance the same way.

use super::rigid::RigidPlant;
use super::PlantLog;
use crate::config::{Config, PlantModel};
use crate::sensors::Truth;
use hsmc_core::model::{Disturbance, PlantStep};
use hsmc_core::nalgebra::Vector3;
use hsmc_core::params::VehicleParams;
use hsmc_core::real::Lanes;
use hsmc_core::rigid_body::{Airframe, RigidState};
use hsmc_core::{Input, State};

/// The plant's own log columns, after the others in the CSV
/// ([`PlantLog`]): none for the paper plant.
pub fn log_columns(model: PlantModel) -> &'static [&'static str] {
    match model {
        PlantModel::Paper => &[],
        PlantModel::RigidBody => &super::rigid::LOG_COLUMNS,
    }
}

/// The plant a run flies.
pub(crate) enum SimPlant<L: Lanes> {
    /// The paper's plant with the configured integrator and sub-steps;
    /// the wind acts on it as drag on the air-relative velocity.
    Paper(PlantStep),
    /// The quaternion rigid body with its rotors; the wind acts through
    /// its airspeed.
    Rigid(RigidPlant<L>),
}

/// What the plant is advanced with over one period.
pub(crate) struct PlantInput<'a, L: Lanes> {
    /// The Euler state at the period's start (the paper plant's state).
    pub x: &'a State<L>,
    /// The applied wrench [Fz, C1, C2, C3].
    pub u: &'a Input<L>,
    /// The plant's vehicle (the paper plant's parameters).
    pub params: &'a VehicleParams<L>,
    pub dist: &'a Disturbance<L>,
    /// Each lane's world wind (m/s), for a plant that takes it through its
    /// airspeed.
    pub wind: &'a [[f64; 3]],
    pub ts: L,
}

impl<L: Lanes> SimPlant<L> {
    /// The plant of `cfg` from the Euler state `x0`; lane `l` of a rigid
    /// body flies the airframe `of(l)`, and its IMU is sampled when the
    /// onboard estimator reads it.
    pub(crate) fn new(cfg: &Config, of: impl Fn(usize) -> Airframe, x0: &State<L>) -> Self {
        match cfg.plant.model {
            PlantModel::Paper => SimPlant::Paper(cfg.simulation.plant()),
            PlantModel::RigidBody => {
                let body = RigidPlant::<L>::new(cfg, of, x0);
                SimPlant::Rigid(if cfg.estimator.kind.onboard() {
                    let per_period = (cfg.sensors.imu.rate * cfg.simulation.ts).round();
                    body.with_imu(per_period as usize, cfg.sensors.imu.lever_arm)
                } else {
                    body
                })
            }
        }
    }

    /// Whether the wind reaches the plant through its airspeed (else as
    /// drag on the air-relative velocity, in the disturbance).
    pub(crate) fn takes_airspeed(&self) -> bool {
        matches!(self, SimPlant::Rigid(_))
    }

    /// Lane `l`'s IMU truth over the last period (empty without an IMU).
    pub(crate) fn imu_truth(&self, l: usize) -> &[Truth] {
        match self {
            SimPlant::Paper(_) => &[],
            SimPlant::Rigid(body) => body.imu_truth(l),
        }
    }

    /// Lane `l`'s quantities beyond the 12 Euler ones, in the columns of
    /// [`log_columns`].
    pub(crate) fn log(&self, l: usize) -> PlantLog {
        match self {
            SimPlant::Paper(_) => PlantLog::NONE,
            SimPlant::Rigid(body) => body.log(l),
        }
    }

    /// The state inside the plant beyond the Euler state the loop keeps
    /// (the rigid body's), for [`Self::restore`].
    pub(crate) fn snapshot(&self) -> Option<RigidState<L>> {
        match self {
            SimPlant::Paper(_) => None,
            SimPlant::Rigid(body) => Some(body.snapshot()),
        }
    }

    /// Back to what [`Self::snapshot`] took.
    pub(crate) fn restore(&mut self, s: Option<RigidState<L>>) {
        if let (SimPlant::Rigid(body), Some(s)) = (self, s) {
            body.restore(s);
        }
    }

    /// One period: the new Euler state.
    #[inline(always)]
    pub(crate) fn advance(&mut self, a: &PlantInput<'_, L>) -> State<L> {
        match self {
            SimPlant::Paper(p) => p.advance(a.x, a.u, a.params, a.dist),
            SimPlant::Rigid(body) => advance_rigid(body, a),
        }
    }

    /// [`Self::advance`] with the rigid body's period out of line: inlined,
    /// its RK4 made the scalar loop of the paper plant 4.6 % slower
    /// (callgrind), though it never runs there.
    #[inline(always)]
    pub(crate) fn advance_rigid_out_of_line(&mut self, a: &PlantInput<'_, L>) -> State<L> {
        match self {
            SimPlant::Rigid(body) => rigid_out_of_line(body, a),
            paper => paper.advance(a),
        }
    }
}

#[inline(always)]
fn advance_rigid<L: Lanes>(body: &mut RigidPlant<L>, a: &PlantInput<'_, L>) -> State<L> {
    let wind = Vector3::from_fn(|i, _| L::from_lanes(|l| a.wind[l][i]));
    body.advance(a.u, &wind, a.dist, a.ts)
}

#[inline(never)]
fn rigid_out_of_line<L: Lanes>(body: &mut RigidPlant<L>, a: &PlantInput<'_, L>) -> State<L> {
    advance_rigid(body, a)
}
