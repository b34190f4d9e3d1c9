//! What the CLI and Python do with the arguments they share, in one order:
//! the fault rows over the configuration, the reference of the scenario (a
//! custom one read from that configuration), the duration, and at most one
//! plant perturbation. Each front end spells the arguments its own way
//! (`--fault`, `faults=`); [`ArgumentError::argument`] says which one an
//! error is about.

use crate::config::{Config, ConfigError, EstimatorKind, GainsSource, PlantModel, SensorSuite};
use crate::fault_suite::{with_rows, UnknownRow};
use crate::perturb::Perturbation;
use crate::runner::with_duration;
use crate::user_reference::{ReferenceError, ReferenceSource};
use hsmc_core::params::AirframeName;
use hsmc_core::reference::Scenario;

/// A scenario as a user names it: one of the paper's, or the
/// configuration's custom reference.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ScenarioChoice {
    Paper(Scenario),
    Custom,
}

impl ScenarioChoice {
    /// The names [`ScenarioChoice::from_name`] accepts, for error messages.
    pub const NAMES: &'static str =
        "setpoint, trajectory, square, 1, 2, 3, step, figure-eight, gust-hover, custom";

    pub fn from_name(s: &str) -> Option<Self> {
        if s == "custom" {
            return Some(Self::Custom);
        }
        Scenario::from_name(s).map(Self::Paper)
    }

    /// The reference it names in `cfg`.
    pub fn reference(self, cfg: &Config) -> Result<ReferenceSource, ReferenceError> {
        match self {
            Self::Paper(s) => Ok(ReferenceSource::Scenario(s)),
            Self::Custom => ReferenceSource::custom(&cfg.custom_reference),
        }
    }
}

/// The shared argument an [`ArgumentError`] is about.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Argument {
    Plant,
    Airframe,
    /// The sensor suite or the estimator.
    Sensors,
    Faults,
    CustomScenario,
    Duration,
    Perturb,
}

#[derive(Debug, thiserror::Error)]
pub enum ArgumentError {
    #[error(transparent)]
    Plant(ConfigError),
    #[error(transparent)]
    Airframe(ConfigError),
    #[error(transparent)]
    Sensors(ConfigError),
    #[error(transparent)]
    Faults(#[from] UnknownRow),
    /// Rows that do not fit the configuration (an IMU fault without the
    /// IMU EKF, a paper-measurement fault with it).
    #[error(transparent)]
    FaultRows(ConfigError),
    #[error(transparent)]
    CustomScenario(ReferenceError),
    #[error(transparent)]
    Duration(ConfigError),
    #[error("needs a scenario")]
    DurationWithoutScenario,
    #[error("the fault row 'mismatch' perturbs the plant already; give one of them")]
    TwoPerturbations,
}

impl ArgumentError {
    pub fn argument(&self) -> Argument {
        match self {
            Self::Plant(_) => Argument::Plant,
            Self::Airframe(_) => Argument::Airframe,
            Self::Sensors(_) => Argument::Sensors,
            Self::Faults(_) | Self::FaultRows(_) => Argument::Faults,
            Self::CustomScenario(_) => Argument::CustomScenario,
            Self::Duration(_) | Self::DurationWithoutScenario => Argument::Duration,
            Self::TwoPerturbations => Argument::Perturb,
        }
    }
}

/// A configuration, the reference it flies (if a scenario was named) and
/// the one plant perturbation of the run.
#[derive(Clone, Debug)]
pub struct Setup {
    pub cfg: Config,
    pub reference: Option<ReferenceSource>,
    pub perturb: Option<Perturbation>,
}

/// The plant a front end names over the configuration's.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct PlantChoice {
    /// `[plant] model`.
    pub model: Option<PlantModel>,
    /// `[vehicle] airframe`, with its nominal parameters.
    pub airframe: Option<AirframeName>,
    /// `[sensors] suite`; a suite other than the paper's also sets
    /// `[estimator] kind = "imu"` unless `estimator` says otherwise.
    pub sensors: Option<SensorSuite>,
    /// `[estimator] kind`.
    pub estimator: Option<EstimatorKind>,
}

impl PlantChoice {
    pub fn model(model: PlantModel) -> Self {
        Self::model_opt(Some(model))
    }

    /// The plant `model` if given, the airframe the configuration's.
    pub fn model_opt(model: Option<PlantModel>) -> Self {
        Self {
            model,
            ..Self::default()
        }
    }
}

/// `base` (a preset) as the airframe `airframe` with its nominal values
/// and the gains of `gains` (a real airframe flies its tuned gains unless
/// told `paper`), for a configuration file to go over: what a front end's
/// `--airframe` and `--gains` do, so that the file's own `[vehicle]`,
/// `[rotors]`, `[fleet]` and gains stay.
pub fn with_airframe(
    base: Config,
    airframe: Option<AirframeName>,
    gains: Option<GainsSource>,
) -> Result<Config, ArgumentError> {
    let mut text = String::new();
    if let Some(g) = gains {
        text += &format!("gains = \"{}\"\n", g.name());
    }
    if let Some(a) = airframe {
        text += &format!("[vehicle]\nairframe = \"{}\"\n", a.name());
    }
    if text.is_empty() {
        return Ok(base);
    }
    base.overlay_toml(&text, "airframe")
        .map_err(ArgumentError::Airframe)
}

/// The TOML that names a sensor suite and an estimator (in one overlay:
/// each alone may be refused by the other's current value).
fn sensors_toml(sensors: Option<SensorSuite>, estimator: Option<EstimatorKind>) -> Option<String> {
    let estimator = estimator.or(sensors.map(EstimatorKind::for_suite));
    let mut text = String::new();
    if let Some(s) = sensors {
        text += &format!("[sensors]\nsuite = \"{}\"\n", s.name());
    }
    if let Some(e) = estimator {
        text += &format!("[estimator]\nkind = \"{}\"\n", e.name());
    }
    (!text.is_empty()).then_some(text)
}

/// `cfg` flying the airframe and the plant of `plant` (where given, checked
/// as the `[vehicle] airframe` and `[plant] model` keys are), with the fault rows `faults` applied, the reference of
/// `scenario`, `duration` (s) set for that reference, and the perturbation
/// of `perturb` or of the mismatch row (not both).
pub fn setup(
    cfg: &Config,
    plant: PlantChoice,
    faults: &[&str],
    scenario: Option<ScenarioChoice>,
    duration: Option<f64>,
    perturb: Option<Perturbation>,
) -> Result<Setup, ArgumentError> {
    let airframed;
    let cfg = match plant.airframe {
        None => cfg,
        Some(_) => {
            airframed = with_airframe(cfg.clone(), plant.airframe, None)?;
            &airframed
        }
    };
    let with_plant;
    let cfg = match plant.model {
        None => cfg,
        Some(m) => {
            let text = format!("[plant]\nmodel = \"{}\"\n", m.name());
            with_plant = cfg
                .overlay_toml(&text, "plant")
                .map_err(ArgumentError::Plant)?;
            &with_plant
        }
    };
    let with_sensors;
    let cfg = match sensors_toml(plant.sensors, plant.estimator) {
        None => cfg,
        Some(text) => {
            with_sensors = cfg
                .overlay_toml(&text, "sensors")
                .map_err(ArgumentError::Sensors)?;
            &with_sensors
        }
    };
    let (cfg, row_perturb) = with_rows(cfg, faults)?;
    if !faults.is_empty() {
        cfg.validate().map_err(ArgumentError::FaultRows)?;
    }
    let reference = scenario
        .map(|s| s.reference(&cfg))
        .transpose()
        .map_err(ArgumentError::CustomScenario)?;
    let cfg = match (duration, &reference) {
        (None, _) => cfg,
        (Some(d), Some(r)) => with_duration(cfg, r, d).map_err(ArgumentError::Duration)?,
        (Some(_), None) => return Err(ArgumentError::DurationWithoutScenario),
    };
    let perturb = match (perturb, row_perturb) {
        (Some(_), Some(_)) => return Err(ArgumentError::TwoPerturbations),
        (p, r) => p.or(r),
    };
    Ok(Setup {
        cfg,
        reference,
        perturb,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::presets::Preset;

    fn base() -> Config {
        Preset::Default.config()
    }

    /// A row that does not fit the configuration is refused, naming
    /// `--fault`, not flown as if it were not there.
    #[test]
    fn rows_that_do_not_fit_the_sensors_are_refused() {
        for (sensors, row) in [(None, "gyro_bias"), (Some(SensorSuite::Mocap), "dropout")] {
            let choice = PlantChoice {
                sensors,
                airframe: sensors.map(|_| AirframeName::Hummingbird),
                ..PlantChoice::model_opt(sensors.map(|_| PlantModel::RigidBody))
            };
            let e = setup(&base(), choice, &[row], None, None, None).unwrap_err();
            assert_eq!(e.argument(), Argument::Faults, "{row}: {e}");
            assert!(e.to_string().contains(row), "{e}");
        }
    }

    #[test]
    fn rows_then_duration_then_one_perturbation() {
        let s = setup(
            &base(),
            PlantChoice::default(),
            &["mismatch"],
            Some(ScenarioChoice::Paper(Scenario::Square)),
            Some(3.0),
            None,
        )
        .unwrap();
        assert_eq!(s.cfg.simulation.durations.square, 3.0);
        assert_eq!(
            s.cfg.simulation.durations.setpoint,
            base().simulation.durations.setpoint
        );
        assert!(s.perturb.is_some(), "the mismatch row perturbs the plant");
        assert_eq!(
            s.reference,
            Some(ReferenceSource::Scenario(Scenario::Square))
        );
    }

    #[test]
    fn each_error_names_its_argument() {
        let sq = Some(ScenarioChoice::Paper(Scenario::Square));
        let arg = |faults: &[&str], sc, d, p| {
            setup(&base(), PlantChoice::default(), faults, sc, d, p)
                .unwrap_err()
                .argument()
        };
        assert_eq!(arg(&["nope"], sq, None, None), Argument::Faults);
        assert_eq!(arg(&[], sq, Some(-1.0), None), Argument::Duration);
        assert_eq!(arg(&[], None, Some(1.0), None), Argument::Duration);
        let p = Some(Perturbation::default());
        assert_eq!(arg(&["mismatch"], sq, None, p), Argument::Perturb);
        let mut cfg = base();
        cfg.custom_reference.waypoints.clear();
        let e = setup(
            &cfg,
            PlantChoice::default(),
            &[],
            Some(ScenarioChoice::Custom),
            None,
            None,
        )
        .unwrap_err();
        assert_eq!(e.argument(), Argument::CustomScenario);
        // The paper preset's Euler integrator cannot fly the rigid body.
        let paper = crate::config::presets::Preset::Paper.config();
        let rigid = PlantChoice::model(PlantModel::RigidBody);
        let e = setup(&paper, rigid, &[], sq, None, None).unwrap_err();
        assert_eq!(e.argument(), Argument::Plant);
        assert!(e.to_string().contains("simulation.integrator"), "{e}");
        let s = setup(&base(), rigid, &[], sq, None, None).unwrap();
        assert_eq!(s.cfg.plant.model, PlantModel::RigidBody);
    }

    /// Naming an airframe sets its nominal values under what the
    /// configuration itself sets beside the name; naming it again, or
    /// going back to the paper's, keeps nothing of the other.
    #[test]
    fn an_airframe_lays_its_values_under_the_configuration() {
        use hsmc_core::params::RotorLayout;
        let cf = PlantChoice {
            model: Some(PlantModel::RigidBody),
            airframe: Some(AirframeName::Crazyflie),
            ..PlantChoice::default()
        };
        let s = setup(&base(), cf, &[], None, None, None).unwrap();
        let (v, r) = (&s.cfg.vehicle, &s.cfg.rotors);
        assert_eq!(
            (v.mass, v.inertia[2], r.layout),
            (0.03, 2.89e-5, RotorLayout::X)
        );
        assert_eq!(
            (r.kt, r.kd, r.arm, r.w_max, r.limits),
            (2.3e-8, 7.8e-10, 0.043, 2500.0, true)
        );
        assert_eq!(s.cfg.plant_airframe().tau_m(), 0.072);
        assert_eq!(s.cfg.fleet, crate::fleet::FleetConfig::REAL_AIRFRAME);
        assert!(s.cfg.plant_airframe().aero);
        let own = base()
            .overlay_toml("[vehicle]\nairframe = \"crazyflie\"\nmass = 0.031\n", "f")
            .unwrap();
        assert_eq!((own.vehicle.mass, own.vehicle.inertia[0]), (0.031, 1.43e-5));
        let again = setup(&own, cf, &[], None, None, None).unwrap();
        assert_eq!(
            again.cfg.vehicle.mass, 0.031,
            "the same airframe again keeps the file's mass"
        );
        let back = PlantChoice {
            model: None,
            airframe: Some(AirframeName::Paper),
            ..Default::default()
        };
        let paper = setup(&s.cfg, back, &[], None, None, None).unwrap().cfg;
        assert_eq!(paper.vehicle, base().vehicle);
        assert_eq!(paper.rotors, base().rotors);
        assert!(paper.fleet.is_none());
        // A front end lays --airframe under its configuration file.
        let under = with_airframe(base(), Some(AirframeName::Crazyflie), None)
            .unwrap()
            .overlay_toml("[vehicle]\nmass = 0.031\n[fleet]\nturbulence = 0.0\n", "f")
            .unwrap();
        assert_eq!((under.vehicle.mass, under.fleet.turbulence), (0.031, 0.0));
        assert_eq!(under.rotors.kt, 2.3e-8);
        let e = base()
            .overlay_toml("[vehicle]\nairframe = \"x500\"\n", "f")
            .unwrap_err();
        assert!(
            e.to_string().contains("line 2: unknown variant `x500`"),
            "{e}"
        );
    }

    #[test]
    fn scenario_names() {
        assert_eq!(
            ScenarioChoice::from_name("custom"),
            Some(ScenarioChoice::Custom)
        );
        assert_eq!(
            ScenarioChoice::from_name("2"),
            Some(ScenarioChoice::Paper(Scenario::Trajectory))
        );
        assert_eq!(ScenarioChoice::from_name("circle"), None);
    }
}
