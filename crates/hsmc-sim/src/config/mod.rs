//! The whole configuration of a run: every parameter has a default and can
//! be overridden from a TOML file. `Config::default()` is the corrected model
//! of docs/deviations.md with the paper's gains.
//!
//! This file is the schema; `merge.rs` reads and layers TOML (files, presets,
//! per-controller and per-scenario patches), `validate.rs` checks ranges and
//! [`presets`] holds the `default` and `paper` presets and the corrections.

mod gains;
mod merge;
pub(crate) use merge::{parse_error, read_config_text};
pub mod presets;
mod sensors;
mod validate;
mod world;
pub(crate) use crate::error::{finite, non_negative, positive};
pub use validate::{check_steps, MAX_PLANT_STEPS, MAX_STEPS};

pub use gains::{airframe_tuned, GainsSource};
pub use presets::{corrections, Correction, Preset};
pub use world::World;

pub use crate::error::{invalid, ConfigError};
use crate::faults::FaultConfig;
pub use crate::fleet::FleetConfig;
pub use crate::noise::NoiseConfig;
pub use crate::sensors::{EstimatorConfig, EstimatorKind, SensorSuite, SensorsConfig};
use hsmc_core::controllers::ControllerGains;
use hsmc_core::ekf::EkfConfig;
use hsmc_core::model::Integrator;
use hsmc_core::params::{RotorParams, VehicleParams};
use hsmc_core::reference::Scenario;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct Config {
    /// The gains the controllers fly: a real airframe's tuned ones
    /// (`airframe`, the default) or the paper's (`paper`). First: TOML
    /// writes plain values before tables.
    #[serde(skip_serializing_if = "GainsSource::is_default")]
    pub gains: GainsSource,
    pub simulation: SimulationConfig,
    pub vehicle: VehicleParams,
    pub rotors: RotorParams,
    pub ekf: EkfConfig,
    pub noise: NoiseConfig,
    pub initial: InitialConfig,
    pub divergence: DivergenceConfig,
    pub controllers: ControllerGains,
    pub custom_reference: CustomReferenceConfig,
    /// The simulated plant where it differs from `[vehicle]`, the model the
    /// EKF and the controller use (a model mismatch); absent from the TOML
    /// when it sets nothing.
    #[serde(skip_serializing_if = "PlantConfig::is_empty")]
    pub plant: PlantConfig,
    /// What varies between flights, drawn per seed (`hsmc_sim::fleet`);
    /// absent from the TOML when nothing varies.
    #[serde(skip_serializing_if = "FleetConfig::is_none")]
    pub fleet: FleetConfig,
    /// The sensors the flight carries (`hsmc_sim::sensors`); absent from
    /// the TOML when they are the paper's.
    #[serde(skip_serializing_if = "SensorsConfig::is_default")]
    pub sensors: SensorsConfig,
    /// The estimator that reads them; absent when it is the paper's EKF
    /// with the default settings.
    #[serde(skip_serializing_if = "EstimatorConfig::is_default")]
    pub estimator: EstimatorConfig,
    /// Faults injected into the run (`[[faults]]`, see `hsmc_sim::faults`).
    pub faults: Vec<FaultConfig>,
    /// Settings that apply to one controller only: a partial configuration
    /// per controller name, merged over the rest (e.g. `[per_controller.pid.ekf]`).
    pub per_controller: BTreeMap<String, toml::Table>,
    /// Settings that apply to one scenario only (`setpoint`, `trajectory`,
    /// `square`, `custom`), merged before `per_controller`.
    pub per_scenario: BTreeMap<String, toml::Table>,
}

pub use hsmc_core::estimator::FilterInput;

/// `[plant]`: parameters of the simulated airframe that the controller and
/// the EKF do not know (they keep `[vehicle]`). The fault suite's wind rows
/// fly `drag = [0.3, 0.3, 0.3]` this way.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct PlantConfig {
    /// Mass of the plant (kg) instead of `vehicle.mass`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mass: Option<f64>,
    /// Principal inertias (kg·m²) instead of `vehicle.inertia`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub inertia: Option<[f64; 3]>,
    /// Linear drag (N·s/m) instead of `vehicle.drag`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub drag: Option<[f64; 3]>,
    /// The plant's equations: the paper's 12-state model, or a rigid body.
    #[serde(skip_serializing_if = "PlantModel::is_paper")]
    pub model: PlantModel,
    /// The rigid body's motor time constant τ_m (s) instead of the
    /// airframe's (0 for the paper's: the rotors take their command at once).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tau_m: Option<f64>,
    /// The rigid body's rotor aerodynamics on or off instead of the
    /// airframe's (off for the paper's, on for RotorPy's).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub aero: Option<bool>,
}

/// `[plant] model`: the equations the simulator flies.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum PlantModel {
    /// The paper's 12-state Newton–Euler model (thrust and torques applied
    /// at once to Euler angles).
    #[default]
    Paper,
    /// A quaternion rigid body with rotor speeds (`hsmc_core::rigid_body`):
    /// the airframe of `vehicle.airframe` with the values of `[vehicle]`,
    /// `[rotors]` (its layout too) and `[plant]`, its wrench commanded
    /// through the rotor speeds (clamped to `rotors.w_min..w_max`),
    /// first-order motors, the airframe's rotor aerodynamics, wind through
    /// the airspeed, RK4 in `simulation.substeps` sub-steps (at most 1 ms
    /// each).
    RigidBody,
}

/// One plant of the table: what the configuration's checks and the front
/// ends ask of it. How it flies is its variant of `sim/plant.rs`'s
/// `SimPlant`, with its log columns there.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PlantEntry {
    pub model: PlantModel,
    /// The name `[plant] model` and `--plant` take.
    pub name: &'static str,
    /// Whether it flies rotors of its own: motors (`plant.tau_m`), rotor
    /// aerodynamics (`plant.aero`), an IMU of the specific force, and the
    /// rigid body's integration checks. A plant without them takes its
    /// wrench at once.
    pub rotors: bool,
}

/// The plant table, in the order of [`PlantModel`]'s variants.
pub const PLANTS: [PlantEntry; 2] = [
    PlantEntry {
        model: PlantModel::Paper,
        name: "paper",
        rotors: false,
    },
    PlantEntry {
        model: PlantModel::RigidBody,
        name: "rigid-body",
        rotors: true,
    },
];

impl PlantModel {
    pub fn is_paper(&self) -> bool {
        *self == PlantModel::Paper
    }

    /// Every plant, in the order of the docs.
    pub const ALL: [PlantModel; PLANTS.len()] = {
        let mut all = [PlantModel::Paper; PLANTS.len()];
        let mut i = 0;
        while i < PLANTS.len() {
            all[i] = PLANTS[i].model;
            i += 1;
        }
        all
    };

    /// Its entry of [`PLANTS`].
    pub fn entry(self) -> &'static PlantEntry {
        &PLANTS[self as usize]
    }

    /// The plant named `name` ([`Self::name`]).
    pub fn from_name(name: &str) -> Option<Self> {
        PLANTS.iter().find(|p| p.name == name).map(|p| p.model)
    }

    /// The name `[plant] model` and `--plant` take.
    pub fn name(self) -> &'static str {
        self.entry().name
    }

    /// The plant the airframe `a` flies unless told otherwise: a real
    /// airframe is a rigid body (RotorPy's), and its tuned gains are the
    /// rigid body's; the paper's airframe is the paper's 12-state plant.
    pub fn for_airframe(a: hsmc_core::params::AirframeName) -> Self {
        if a.is_paper() {
            PlantModel::Paper
        } else {
            PlantModel::RigidBody
        }
    }
}

impl PlantConfig {
    pub fn is_empty(&self) -> bool {
        *self == Self::default()
    }
}

impl Config {
    /// The parameters the simulated plant flies: `[vehicle]` with the
    /// overrides of `[plant]`.
    pub fn plant_vehicle(&self) -> VehicleParams {
        let mut v = self.vehicle;
        if let Some(m) = self.plant.mass {
            v.mass = m;
        }
        if let Some(i) = self.plant.inertia {
            v.inertia = i;
        }
        if let Some(d) = self.plant.drag {
            v.drag = d;
        }
        v
    }

    /// The rigid-body airframe `[plant] model = "rigid-body"` flies:
    /// `vehicle.airframe` with the plant's vehicle, the rotors, and
    /// `plant.tau_m` and `plant.aero` where given.
    pub fn plant_airframe(&self) -> hsmc_core::rigid_body::Airframe {
        self.airframe_for(&self.plant_vehicle())
    }

    /// [`Config::plant_airframe`] with the vehicle `v` (a perturbed plant).
    pub fn airframe_for(&self, v: &VehicleParams) -> hsmc_core::rigid_body::Airframe {
        let mut a =
            hsmc_core::rigid_body::airframes::configured(self.vehicle.airframe, v, &self.rotors);
        if let Some(t) = self.plant.tau_m {
            a = a.with_tau_m(t);
        }
        if let Some(on) = self.plant.aero {
            a.aero = on;
        }
        a
    }
}

/// How the reference's derivatives reach the controllers.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum ReferenceDerivatives {
    /// The reference's own analytic derivatives.
    #[default]
    Analytic,
    /// Backward differences of the sampled reference (published model,
    /// scenario 2; gives one-sample spikes at steps).
    BackwardDifference,
    /// All derivatives zero (published model, scenarios 1 and 3).
    Zero,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SimulationConfig {
    /// Control period Ts (s).
    pub ts: f64,
    /// RK4 plant sub-steps per control period.
    pub substeps: u32,
    /// Plant integration method.
    pub integrator: Integrator,
    /// Hold z at or above 0 (the published model's ground).
    pub ground_clamp: bool,
    /// Control periods between the EKF's output and its use by the
    /// controller (the published model: 1).
    pub estimate_delay: u32,
    pub filter_input: FilterInput,
    pub reference_derivatives: ReferenceDerivatives,
    /// Duration of each scenario (s).
    pub durations: Durations,
}

impl SimulationConfig {
    /// The plant's step over one control period (integrator, sub-steps,
    /// ground), which lives with the plant in the core.
    pub fn plant(&self) -> hsmc_core::model::PlantStep {
        hsmc_core::model::PlantStep {
            integrator: self.integrator,
            ts: self.ts,
            substeps: self.substeps,
            ground_clamp: self.ground_clamp,
        }
    }
}

impl Default for SimulationConfig {
    fn default() -> Self {
        Self {
            ts: 0.01,
            substeps: 10,
            integrator: Integrator::Rk4,
            ground_clamp: false,
            estimate_delay: 0,
            filter_input: FilterInput::Previous,
            reference_derivatives: ReferenceDerivatives::Analytic,
            durations: Durations::default(),
        }
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Durations {
    pub setpoint: f64,
    pub trajectory: f64,
    pub square: f64,
    /// The real-vehicle scenarios' (left out of a written configuration
    /// while they are their defaults, so that the paper's files are as
    /// they were).
    #[serde(skip_serializing_if = "is_step_default")]
    pub step: f64,
    #[serde(skip_serializing_if = "is_eight_default")]
    pub figure_eight: f64,
    #[serde(skip_serializing_if = "is_gust_hover_default")]
    pub gust_hover: f64,
}

fn is_step_default(v: &f64) -> bool {
    *v == Scenario::Step.duration()
}

fn is_eight_default(v: &f64) -> bool {
    *v == Scenario::FigureEight.duration()
}

fn is_gust_hover_default(v: &f64) -> bool {
    *v == Scenario::GustHover.duration()
}

impl Default for Durations {
    fn default() -> Self {
        Self {
            setpoint: Scenario::Setpoint.duration(),
            trajectory: Scenario::Trajectory.duration(),
            square: Scenario::Square.duration(),
            step: Scenario::Step.duration(),
            figure_eight: Scenario::FigureEight.duration(),
            gust_hover: Scenario::GustHover.duration(),
        }
    }
}

impl Durations {
    pub fn of(&self, s: Scenario) -> f64 {
        match s {
            Scenario::Setpoint => self.setpoint,
            Scenario::Trajectory => self.trajectory,
            Scenario::Square => self.square,
            Scenario::Step => self.step,
            Scenario::FigureEight => self.figure_eight,
            Scenario::GustHover => self.gust_hover,
        }
    }

    /// The key of `s`'s duration under `[simulation.durations]`.
    pub fn key(s: Scenario) -> &'static str {
        match s {
            Scenario::Setpoint => "setpoint",
            Scenario::Trajectory => "trajectory",
            Scenario::Square => "square",
            Scenario::Step => "step",
            Scenario::FigureEight => "figure_eight",
            Scenario::GustHover => "gust_hover",
        }
    }

    pub fn of_mut(&mut self, s: Scenario) -> &mut f64 {
        match s {
            Scenario::Setpoint => &mut self.setpoint,
            Scenario::Trajectory => &mut self.trajectory,
            Scenario::Square => &mut self.square,
            Scenario::Step => &mut self.step,
            Scenario::FigureEight => &mut self.figure_eight,
            Scenario::GustHover => &mut self.gust_hover,
        }
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct InitialConfig {
    /// True initial state (paper §7: all zero).
    pub state: [f64; 12],
    /// Initial estimate x̂0.
    pub estimate: [f64; 12],
    /// Add a draw from N(0, P0) to x̂0, so the initial error matches the
    /// filter's initial covariance (for consistency studies).
    pub sample_estimate_error: bool,
}

/// Limits beyond which a run is declared diverged and stopped.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DivergenceConfig {
    /// Largest |x|, |y|, |z| (m).
    pub max_position: f64,
    /// Largest speed component (m/s).
    pub max_velocity: f64,
    /// Largest |phi|, |theta| (rad); beyond ~pi/2 the vehicle has flipped.
    pub max_tilt: f64,
    /// Largest body-rate component (rad/s).
    pub max_rate: f64,
    /// Largest position tracking error on any of x, y, z (m): beyond it the
    /// run is "lost" (the vehicle is not where the reference is, e.g.
    /// falling), and stopped.
    pub max_tracking_error: f64,
}

impl Default for DivergenceConfig {
    fn default() -> Self {
        Self {
            max_position: 1e3,
            max_velocity: 100.0,
            max_tilt: 1.5,
            max_rate: 1e3,
            max_tracking_error: 50.0,
        }
    }
}

/// How waypoints are joined.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Interpolation {
    /// Piecewise constant: each waypoint is held until the next (steps).
    #[default]
    Hold,
    /// Straight lines at constant speed between waypoints.
    Linear,
    /// Quintic minimum-jerk blends: position, velocity, acceleration and jerk continuous except at the waypoints' zero-rate joints.
    Smooth,
}

/// A user reference for `--scenario custom`: a waypoint list or a CSV file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CustomReferenceConfig {
    /// Rows `[t, x, y, z, psi]`, times increasing.
    pub waypoints: Vec<[f64; 5]>,
    /// CSV file with columns `t,x,y,z[,psi]` (used when not empty; relative
    /// paths are relative to the working directory).
    pub file: String,
    pub interpolation: Interpolation,
    /// Duration (s); 0 means last waypoint time + 10 s.
    pub duration: f64,
}

impl Default for CustomReferenceConfig {
    fn default() -> Self {
        Self {
            waypoints: Vec::new(),
            file: String::new(),
            interpolation: Interpolation::Hold,
            duration: 0.0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use hsmc_core::controllers::ControllerKind;

    #[test]
    fn default_round_trips_through_toml() {
        let c = Config::default();
        let back = Config::from_toml_str(&c.to_toml(), "default").unwrap();
        assert_eq!(c, back);
        let p = Config::paper();
        let back = Config::default()
            .overlay_toml(&p.to_toml(), "paper")
            .unwrap();
        assert_eq!(p, back);
    }

    #[test]
    fn each_plant_finds_its_own_entry_and_name() {
        for (i, p) in PLANTS.iter().enumerate() {
            assert_eq!(
                p.model as usize, i,
                "{}: out of the variants' order",
                p.name
            );
            assert_eq!(PlantModel::ALL[i], p.model);
            assert_eq!(p.model.entry(), p);
            assert_eq!(PlantModel::from_name(p.name), Some(p.model));
            // The serialised name is the table's.
            let mut c = Config::default();
            c.plant.model = p.model;
            let back = Config::from_toml_str(&c.to_toml(), "plant").unwrap();
            assert_eq!(back.plant.model, p.model);
            if !p.model.is_paper() {
                assert!(c.to_toml().contains(&format!("model = \"{}\"", p.name)));
            }
        }
        assert_eq!(PlantModel::from_name("paper-plant"), None);
        // Only the rigid body has rotors of its own.
        let rotors: Vec<_> = PLANTS.iter().map(|p| p.rotors).collect();
        assert_eq!(rotors, [false, true]);
        for &a in hsmc_core::params::AirframeName::ALL.iter() {
            let want = if a.is_paper() {
                PlantModel::Paper
            } else {
                PlantModel::RigidBody
            };
            assert_eq!(PlantModel::for_airframe(a), want, "{}", a.name());
        }
    }

    #[test]
    fn per_controller_and_scenario_patches_apply_in_order() {
        let p = Config::paper();
        let pid = p.resolve(ControllerKind::Pid, "square").unwrap();
        assert_eq!(pid.ekf.q[0], 1e-6);
        assert_eq!(pid.ekf.p0[3], 1e-3);
        assert_eq!(
            pid.simulation.reference_derivatives,
            ReferenceDerivatives::Zero
        );
        assert!(pid.per_controller.is_empty());
        let ah = p.resolve(ControllerKind::Ahsmc, "trajectory").unwrap();
        assert_eq!(ah.ekf.q[0], 1e-5);
        assert_eq!(
            ah.simulation.reference_derivatives,
            ReferenceDerivatives::BackwardDifference
        );
        let ch = p.resolve(ControllerKind::Chsmc, "setpoint").unwrap();
        assert_eq!(ch.initial.state[6], 0.0);
        assert_eq!(ch.initial.state[0], 0.01);
        let e = Config::from_toml_str("[per_controller.lqr.ekf]\nq = 1\n", "f")
            .unwrap_err()
            .to_string();
        assert!(e.contains("per_controller.lqr"), "{e}");
        let e = Config::from_toml_str("[per_controller.pid.vehicle]\nmass = -2.0\n", "f")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("per_controller.pid") && e.contains("vehicle.mass"),
            "{e}"
        );
    }

    #[test]
    fn plant_keys_change_the_plant_only_and_are_checked() {
        let c =
            Config::from_toml_str("[plant]\nmass = 2.5\ndrag = [0.3, 0.2, 0.1]\n", "p").unwrap();
        let p = c.plant_vehicle();
        assert_eq!(
            (p.mass, p.drag, p.inertia),
            (2.5, [0.3, 0.2, 0.1], c.vehicle.inertia)
        );
        assert_eq!(
            c.vehicle,
            VehicleParams::default(),
            "the model keeps [vehicle]"
        );
        assert!(c.to_toml().contains("[plant]\nmass = 2.5\n"));
        assert!(
            !Config::default().to_toml().contains("[plant]"),
            "absent when empty"
        );
        let c = Config::from_toml_str("[plant]\ninertia = [0.1, 0.1, 0.2]\n", "p").unwrap();
        assert_eq!(c.plant_vehicle().inertia, [0.1, 0.1, 0.2]);
        for (toml, field) in [
            ("[plant]\nmass = 0.0\n", "plant.mass"),
            ("[plant]\ninertia = [0.1, -0.1, 0.2]\n", "plant.inertia"),
            ("[plant]\ndrag = [0.1, 0.1, -1.0]\n", "plant.drag"),
        ] {
            let e = Config::from_toml_str(toml, "p").unwrap_err().to_string();
            assert!(e.contains(field), "{e}");
        }
        let e = Config::from_toml_str("[plant]\ngravity = 9.0\n", "p")
            .unwrap_err()
            .to_string();
        assert!(e.contains("gravity"), "{e}");
    }

    #[test]
    fn partial_file_overrides_only_what_it_names() {
        let c = Config::from_toml_str("[vehicle]\nmass = 2.5\n[controllers.ahsmc]\nk = 0.5\n", "t")
            .unwrap();
        assert_eq!(c.vehicle.mass, 2.5);
        assert_eq!(c.controllers.ahsmc.k, 0.5);
        assert_eq!(c.controllers.ahsmc.eta, 0.25);
        assert_eq!(c.vehicle.inertia, VehicleParams::default().inertia);
    }

    #[test]
    fn errors_name_the_field_on_one_line() {
        let e = Config::from_toml_str("[vehicle]\nmas = 2.5\n", "f.toml")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("mas") && e.contains("line 2") && !e.contains('\n'),
            "{e}"
        );
        let e = Config::from_toml_str("[vehicle]\nmass = -1.0\n", "f.toml")
            .unwrap_err()
            .to_string();
        assert!(e.contains("vehicle.mass") && e.contains("> 0"), "{e}");
        let e = Config::from_toml_str("[ekf]\nmeasurement = \"gps\"\n", "f.toml")
            .unwrap_err()
            .to_string();
        assert!(e.contains("gps") && !e.contains('\n'), "{e}");
        let e = Config::from_toml_str("[simulation]\nsubsteps = 0\n", "f.toml")
            .unwrap_err()
            .to_string();
        assert!(e.contains("simulation.substeps"), "{e}");
        let e = Config::from_toml_str(
            "[simulation]\nfilter_input = \"current\"\nestimate_delay = 0\n",
            "f.toml",
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("simulation.filter_input"), "{e}");
    }

    /// Every scenario's duration key is the one `[simulation.durations]`
    /// reads (it sets that scenario's duration and no other), and a NaN or
    /// non-positive duration under it is refused, naming it.
    #[test]
    fn every_scenario_duration_is_read_and_checked_under_its_key() {
        for s in Scenario::EVERY {
            let key = Durations::key(s);
            let c = Config::default()
                .overlay_toml(&format!("[simulation.durations]\n{key} = 7.5\n"), "t")
                .unwrap();
            for o in Scenario::EVERY {
                let want = if o == s { 7.5 } else { o.duration() };
                assert_eq!(c.simulation.durations.of(o), want, "{key} / {}", o.name());
            }
            for bad in ["nan", "-1.0", "0.0"] {
                let e = Config::default()
                    .overlay_toml(&format!("[simulation.durations]\n{key} = {bad}\n"), "t")
                    .unwrap_err()
                    .to_string();
                assert!(e.contains(&format!("simulation.durations.{key}")), "{e}");
            }
        }
    }
}
