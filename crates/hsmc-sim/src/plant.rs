//! The simulator's plant on its own, stepped by a flight controller outside
//! the simulator (software in the loop): what the C interface's
//! `hsmc_plant_*` and Python's `hsmc.Plant` hold. `[plant] model` picks
//! the paper's 12-state plant or the rigid body, as in `hsmc run`.

use crate::config::Config;
use crate::noise::NoiseSources;
use crate::sim::plant::{PlantInput, SimPlant};
use hsmc_core::params::VehicleParams;
use hsmc_core::{Input, State};

/// A command the plant refused; its state is unchanged.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
pub enum PlantError {
    #[error("cmd: thrust and torques must be finite")]
    NotFinite,
    #[error("cmd: the plant's state is not finite after this command (diverged); state kept")]
    Diverged,
}

/// The plant of a configuration (its `[plant]` model and overrides of
/// `[vehicle]`, the integrator and sub-steps of `[simulation]`) from its
/// initial state, with the measurement noise and disturbances of one seed.
/// Wind and the fault rows are the simulator's, not the plant's: they are
/// not applied here.
pub struct SilPlant {
    cfg: Config,
    vehicle: VehicleParams,
    /// The 12 Euler quantities (of the rigid body, if it is one).
    x: State,
    plant: SimPlant<f64>,
    noise: NoiseSources<'static>,
}

impl SilPlant {
    pub fn new(cfg: Config, seed: u64) -> Self {
        let noise = NoiseSources::new(&cfg.noise, seed);
        let x = State::from(cfg.initial.state);
        let vehicle = cfg.plant_vehicle();
        let plant = SimPlant::new(&cfg, |_| cfg.airframe_for(&vehicle), &x);
        Self {
            cfg,
            vehicle,
            x,
            plant,
            noise,
        }
    }

    /// A noisy measurement of all 12 state components.
    pub fn measure(&mut self) -> State {
        self.noise.measure(&self.x, 12)
    }

    /// One control period (`simulation.ts`) with `u` = [Fz, C1, C2, C3]
    /// held and the seed's next disturbance.
    pub fn step(&mut self, u: &Input) -> Result<(), PlantError> {
        if !u.iter().all(|v| v.is_finite()) {
            return Err(PlantError::NotFinite);
        }
        let d = self.noise.disturbance();
        let before = self.plant.snapshot();
        let input = PlantInput {
            x: &self.x,
            u,
            params: &self.vehicle,
            dist: &d,
            wind: &[[0.0; 3]],
            ts: self.cfg.simulation.ts,
        };
        let next = self.plant.advance(&input);
        // A finite but huge command (1e308) overflows the state: the
        // simulator calls this a divergence; the plant keeps its last state.
        if !next.iter().all(|v| v.is_finite()) {
            self.plant.restore(before);
            return Err(PlantError::Diverged);
        }
        self.x = next;
        Ok(())
    }

    /// The true state.
    pub fn state(&self) -> &State {
        &self.x
    }

    /// The control period `simulation.ts` (s).
    pub fn ts(&self) -> f64 {
        self.cfg.simulation.ts
    }
}
