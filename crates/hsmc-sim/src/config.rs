//! The whole configuration of a run: every parameter has a default and can
//! be overridden from a TOML file. `Config::default()` is the corrected model
//! of docs/deviations.md with the paper's gains.

use hsmc_core::controllers::attitude::RateReferences;
use hsmc_core::controllers::chsmc::ChsmcSwitching;
use hsmc_core::controllers::pid::PidStructure;
use hsmc_core::controllers::sosmc::AccelerationSource;
use hsmc_core::controllers::ControllerGains;
use hsmc_core::controllers::ControllerKind;
use hsmc_core::ekf::{EkfConfig, EkfVariant, MeasurementModel};
use hsmc_core::model::Integrator;
use hsmc_core::params::{RotorParams, VehicleParams};
use hsmc_core::reference::Scenario;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct Config {
    pub simulation: SimulationConfig,
    pub vehicle: VehicleParams,
    pub rotors: RotorParams,
    pub ekf: EkfConfig,
    pub noise: NoiseConfig,
    pub initial: InitialConfig,
    pub divergence: DivergenceConfig,
    pub controllers: ControllerGains,
    pub custom_reference: CustomReferenceConfig,
    /// Settings that apply to one controller only: a partial configuration
    /// per controller name, merged over the rest (e.g. `[per_controller.pid.ekf]`).
    pub per_controller: BTreeMap<String, toml::Table>,
    /// Settings that apply to one scenario only (`setpoint`, `trajectory`,
    /// `square`, `custom`), merged before `per_controller`.
    pub per_scenario: BTreeMap<String, toml::Table>,
}

/// Which control input the EKF's prediction receives.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum FilterInput {
    /// The control that drove the plant over the last period: predict with
    /// u_{k-1}, then update with y_k (a correct EKF).
    #[default]
    Previous,
    /// The published model: the filter runs after the controller in the
    /// same step and predicts with u_k, the control computed from the
    /// previous estimate, before updating with y_k; so the prediction uses
    /// the control one period ahead of the state it predicts, and the first
    /// step already predicts from the initial estimate. Needs
    /// `estimate_delay >= 1`.
    Current,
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
}

impl Default for Durations {
    fn default() -> Self {
        Self {
            setpoint: Scenario::Setpoint.duration(),
            trajectory: Scenario::Trajectory.duration(),
            square: Scenario::Square.duration(),
        }
    }
}

impl Durations {
    pub fn of(&self, s: Scenario) -> f64 {
        match s {
            Scenario::Setpoint => self.setpoint,
            Scenario::Trajectory => self.trajectory,
            Scenario::Square => self.square,
        }
    }
}

/// Measurement noise and process disturbances, all drawn from the run's seed.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct NoiseConfig {
    /// Standard deviation of the additive white noise on each measured
    /// component, in state order (pose measurement uses the first six).
    pub measurement_std: [f64; 12],
    /// Standard deviation of a white world-frame force (N), drawn once per
    /// control period and held.
    pub force_std: [f64; 3],
    /// Standard deviation of a white body torque (N·m), held per period.
    pub torque_std: [f64; 3],
    /// Constant force added to the plant (N).
    pub force_bias: [f64; 3],
    /// Constant torque added to the plant (N·m).
    pub torque_bias: [f64; 3],
    /// Add ONE standard-normal sample per step, scaled by each component's
    /// std, to every component (the published model's single noise block)
    /// instead of independent samples.
    pub common_mode: bool,
}

impl Default for NoiseConfig {
    fn default() -> Self {
        Self {
            measurement_std: [1e-3; 12],
            force_std: [0.0; 3],
            torque_std: [0.0; 3],
            force_bias: [0.0; 3],
            torque_bias: [0.0; 3],
            common_mode: false,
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
}

impl Default for DivergenceConfig {
    fn default() -> Self {
        Self {
            max_position: 1e4,
            max_velocity: 1e3,
            max_tilt: 1.5,
            max_rate: 1e3,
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

/// A configuration problem, naming the field.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    #[error("{file}: {msg}")]
    Parse { file: String, msg: String },
    #[error("cannot read config {file}: {source}")]
    Io {
        file: String,
        source: std::io::Error,
    },
    #[error("config field {field}: {msg}")]
    Invalid { field: String, msg: String },
}

/// The presets `--preset` selects.
pub const PRESETS: [&str; 2] = ["default", "paper"];

impl Config {
    /// A named preset: `default` (the corrected model) or `paper` (how the
    /// published figures were produced, paper-model.md §8).
    pub fn preset(name: &str) -> Option<Config> {
        match name {
            "default" => Some(Config::default()),
            "paper" => Some(Config::paper()),
            _ => None,
        }
    }

    /// The `paper` preset: every setting that reproduces the published
    /// Simulink model, each a named value (docs/deviations.md lists them).
    pub fn paper() -> Config {
        let mut c = Config::default();
        let s = &mut c.simulation;
        s.integrator = Integrator::Euler;
        s.substeps = 1;
        s.ground_clamp = true;
        s.estimate_delay = 1;
        s.filter_input = FilterInput::Current;
        s.reference_derivatives = ReferenceDerivatives::BackwardDifference;
        c.noise.common_mode = true;
        c.ekf.variant = EkfVariant::Published;
        c.ekf.published_gain_factor = 12.0;
        c.initial.state = [0.01; 12];
        c.initial.estimate = [0.001; 12];
        let g = &mut c.controllers;
        g.position_pd.yaw_frame = false;
        g.position_pd.reference_velocity = false;
        g.position_pd.rate_references = RateReferences::BackwardDifference;
        g.attitude.reference_acceleration = false;
        g.attitude.use_plant_inertia = false;
        g.ihsmc.c4 = 10.5;
        g.chsmc.switching = ChsmcSwitching::S;
        g.pid.structure = PidStructure::Published;
        g.pid.kp_att = [0.06, 0.06, 0.04];
        g.pid.kd_att = [0.04, 0.04, 0.03];
        g.pid.limit_outputs = true;
        g.sosmc.c = [0.05, 0.01, 0.2, 0.3, 0.02, 0.01, 0.2, 0.3];
        g.sosmc.published_y_sign = true;
        g.sosmc.acceleration_source = AccelerationSource::VelocityDifference;
        g.sosmc.gyroscopic_terms = [true, true, false];
        let table =
            |text: &str| -> toml::Table { text.parse().expect("preset patch is valid TOML") };
        c.per_scenario.insert(
            "setpoint".into(),
            table("[simulation]\nreference_derivatives = \"zero\"\n"),
        );
        c.per_scenario.insert(
            "square".into(),
            table("[simulation]\nreference_derivatives = \"zero\"\n"),
        );
        c.per_controller.insert(
            "pid".into(),
            table("[ekf]\nq = [1e-6,1e-6,1e-6,1e-6,1e-6,1e-6,1e-6,1e-6,1e-6,1e-6,1e-6,1e-6]\nr = [1e-5,1e-5,1e-5,1e-5,1e-5,1e-5,1e-5,1e-5,1e-5,1e-5,1e-5,1e-5]\np0 = [1e-3,1e-3,1e-3,1e-3,1e-3,1e-3,1e-3,1e-3,1e-3,1e-3,1e-3,1e-3]\n[initial]\nestimate = [0.01,0.01,0.01,0.01,0.01,0.01,0.01,0.01,0.01,0.01,0.01,0.01]\n"),
        );
        c.per_controller.insert(
            "chsmc".into(),
            table("[initial]\nstate = [0.01,0.01,0.01,0.01,0.01,0.01,0.0,0.0,0.0,0.0,0.0,0.0]\n[controllers.position_pd]\nvelocity_source = \"position_difference\"\n"),
        );
        c.per_controller.insert(
            "ihsmc".into(),
            table("[initial]\nstate = [0.01,0.01,0.01,0.01,0.01,0.01,0.01,0.0,0.0,0.0,0.0,0.0]\n[controllers.position_pd]\nvelocity_source = \"position_difference\"\n"),
        );
        c
    }

    /// The configuration one run uses: this one with its `per_scenario`
    /// patch for `scenario` and then its `per_controller` patch for `kind`
    /// merged in (the patches themselves are dropped).
    pub fn resolve(&self, kind: ControllerKind, scenario: &str) -> Result<Config, ConfigError> {
        let sp = self.per_scenario.get(scenario);
        let cp = self.per_controller.get(kind.name());
        if sp.is_none() && cp.is_none() {
            let mut c = self.clone();
            c.per_controller.clear();
            c.per_scenario.clear();
            return Ok(c);
        }
        let mut base = to_table(self)?;
        base.remove("per_controller");
        base.remove("per_scenario");
        for (name, patch) in [
            (format!("per_scenario.{scenario}"), sp),
            (format!("per_controller.{}", kind.name()), cp),
        ] {
            if let Some(p) = patch {
                merge(&mut base, p);
                let c: Config = toml::Value::Table(base.clone())
                    .try_into()
                    .map_err(|e: toml::de::Error| invalid(&name, e.message().replace('\n', " ")))?;
                c.validate().map_err(|e| invalid(&name, e.to_string()))?;
            }
        }
        toml::Value::Table(base)
            .try_into()
            .map_err(|e: toml::de::Error| invalid("config", e.message().to_string()))
    }
}

fn to_table(c: &Config) -> Result<toml::Table, ConfigError> {
    match toml::Value::try_from(c) {
        Ok(toml::Value::Table(t)) => Ok(t),
        Ok(_) => Err(invalid("config", "is not a table".into())),
        Err(e) => Err(invalid("config", e.to_string())),
    }
}

/// Deep merge of `patch` into `base` (tables merge, other values replace).
fn merge(base: &mut toml::Table, patch: &toml::Table) {
    for (k, v) in patch {
        match (base.get_mut(k), v) {
            (Some(toml::Value::Table(b)), toml::Value::Table(p)) => merge(b, p),
            _ => {
                base.insert(k.clone(), v.clone());
            }
        }
    }
}

fn invalid(field: &str, msg: String) -> ConfigError {
    ConfigError::Invalid {
        field: field.to_string(),
        msg,
    }
}

fn positive(field: &str, v: f64) -> Result<(), ConfigError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(invalid(
            field,
            format!("must be a finite number > 0 (got {v})"),
        ))
    }
}

fn non_negative(field: &str, v: f64) -> Result<(), ConfigError> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(invalid(
            field,
            format!("must be a finite number >= 0 (got {v})"),
        ))
    }
}

fn finite(field: &str, v: f64) -> Result<(), ConfigError> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(invalid(field, format!("must be finite (got {v})")))
    }
}

fn each(
    field: &str,
    vals: &[f64],
    check: fn(&str, f64) -> Result<(), ConfigError>,
) -> Result<(), ConfigError> {
    for (i, &v) in vals.iter().enumerate() {
        check(&format!("{field}[{i}]"), v)?;
    }
    Ok(())
}

impl Config {
    /// Parses TOML text over the defaults; unknown or mistyped fields are
    /// errors naming the field and line.
    pub fn from_toml_str(text: &str, file: &str) -> Result<Self, ConfigError> {
        Self::default().overlay_toml(text, file)
    }

    /// Parses TOML text over this configuration (a preset): the text names
    /// only what it changes. Every controller/scenario patch is checked too.
    pub fn overlay_toml(&self, text: &str, file: &str) -> Result<Self, ConfigError> {
        let parse_err = |e: toml::de::Error| {
            let line = e
                .span()
                .map(|s| text[..s.start.min(text.len())].matches('\n').count() + 1);
            let msg = e.message().replace('\n', " ");
            ConfigError::Parse {
                file: file.to_string(),
                msg: match line {
                    Some(l) => format!("line {l}: {msg}"),
                    None => msg,
                },
            }
        };
        let patch: toml::Table = text.parse().map_err(parse_err)?;
        // Check names and types against the schema with the file's own spans.
        let _: Config = toml::from_str(text).map_err(parse_err)?;
        let mut base = to_table(self)?;
        merge(&mut base, &patch);
        let cfg: Config = toml::Value::Table(base)
            .try_into()
            .map_err(|e: toml::de::Error| ConfigError::Parse {
                file: file.to_string(),
                msg: e.message().replace('\n', " "),
            })?;
        cfg.validate()?;
        for kind in ControllerKind::ALL {
            for sc in ["setpoint", "trajectory", "square", "custom"] {
                cfg.resolve(kind, sc)?;
            }
        }
        Ok(cfg)
    }

    pub fn from_file(path: &Path) -> Result<Self, ConfigError> {
        Self::default().overlay_file(path)
    }

    /// Reads a TOML file over this configuration (a preset).
    pub fn overlay_file(&self, path: &Path) -> Result<Self, ConfigError> {
        let name = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|source| ConfigError::Io {
            file: name.clone(),
            source,
        })?;
        self.overlay_toml(&text, &name)
    }

    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("the configuration is always representable as TOML")
    }

    /// Checks every numeric field for range; the first problem is returned.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let s = &self.simulation;
        positive("simulation.ts", s.ts)?;
        if s.substeps == 0 || s.substeps > 10_000 {
            return Err(invalid(
                "simulation.substeps",
                format!("must be in 1..=10000 (got {})", s.substeps),
            ));
        }
        positive("simulation.durations.setpoint", s.durations.setpoint)?;
        positive("simulation.durations.trajectory", s.durations.trajectory)?;
        positive("simulation.durations.square", s.durations.square)?;
        let v = &self.vehicle;
        positive("vehicle.mass", v.mass)?;
        non_negative("vehicle.gravity", v.gravity)?;
        each("vehicle.inertia", &v.inertia, positive)?;
        each("vehicle.drag", &v.drag, non_negative)?;
        finite("vehicle.fz_min", v.fz_min)?;
        finite("vehicle.fz_max", v.fz_max)?;
        if v.fz_min >= v.fz_max {
            return Err(invalid(
                "vehicle.fz_max",
                format!("must exceed vehicle.fz_min ({} >= {})", v.fz_min, v.fz_max),
            ));
        }
        let r = &self.rotors;
        positive("rotors.kt", r.kt)?;
        positive("rotors.kd", r.kd)?;
        positive("rotors.arm", r.arm)?;
        non_negative("rotors.w_min", r.w_min)?;
        positive("rotors.w_max", r.w_max)?;
        if r.w_min >= r.w_max {
            return Err(invalid(
                "rotors.w_max",
                format!("must exceed rotors.w_min ({} >= {})", r.w_min, r.w_max),
            ));
        }
        let e = &self.ekf;
        each("ekf.q", &e.q, non_negative)?;
        each("ekf.q_cross", &e.q_cross, finite)?;
        for i in 0..6 {
            if e.q_cross[i].powi(2) > e.q[i] * e.q[i + 6] * (1.0 + 1e-9) {
                return Err(invalid(
                    &format!("ekf.q_cross[{i}]"),
                    format!(
                        "makes Q indefinite: q_cross² must not exceed q[{i}] * q[{}]",
                        i + 6
                    ),
                ));
            }
        }
        each("ekf.r", &e.r[..e.measurement.dim()], positive)?;
        if e.variant == EkfVariant::Published {
            // The published filter starts the PID model at P0 = 0.
            each("ekf.p0", &e.p0, non_negative)?;
            finite("ekf.published_gain_factor", e.published_gain_factor)?;
            if e.measurement != MeasurementModel::Full {
                return Err(invalid(
                    "ekf.measurement",
                    "the published filter supports only \"full\"".into(),
                ));
            }
        } else {
            each("ekf.p0", &e.p0, positive)?;
        }
        if s.estimate_delay > 100 {
            return Err(invalid(
                "simulation.estimate_delay",
                format!("must be at most 100 (got {})", s.estimate_delay),
            ));
        }
        if s.filter_input == FilterInput::Current && s.estimate_delay == 0 {
            return Err(invalid(
                "simulation.filter_input",
                "\"current\" needs simulation.estimate_delay >= 1 (the filter runs after the controller)".into(),
            ));
        }
        let n = &self.noise;
        each("noise.measurement_std", &n.measurement_std, non_negative)?;
        each("noise.force_std", &n.force_std, non_negative)?;
        each("noise.torque_std", &n.torque_std, non_negative)?;
        each("noise.force_bias", &n.force_bias, finite)?;
        each("noise.torque_bias", &n.torque_bias, finite)?;
        each("initial.state", &self.initial.state, finite)?;
        each("initial.estimate", &self.initial.estimate, finite)?;
        let d = &self.divergence;
        positive("divergence.max_position", d.max_position)?;
        positive("divergence.max_velocity", d.max_velocity)?;
        positive("divergence.max_tilt", d.max_tilt)?;
        positive("divergence.max_rate", d.max_rate)?;
        self.validate_gains()?;
        for name in self.per_controller.keys() {
            if ControllerKind::from_name(name).is_none() {
                return Err(invalid(
                    &format!("per_controller.{name}"),
                    format!("is not a controller ({})", ControllerKind::NAMES.join(", ")),
                ));
            }
        }
        for name in self.per_scenario.keys() {
            if !["setpoint", "trajectory", "square", "custom"].contains(&name.as_str()) {
                return Err(invalid(
                    &format!("per_scenario.{name}"),
                    "is not a scenario (setpoint, trajectory, square, custom)".into(),
                ));
            }
        }
        let c = &self.custom_reference;
        non_negative("custom_reference.duration", c.duration)?;
        for (i, w) in c.waypoints.iter().enumerate() {
            each(&format!("custom_reference.waypoints[{i}]"), w, finite)?;
            if i > 0 && w[0] <= c.waypoints[i - 1][0] {
                return Err(invalid(
                    &format!("custom_reference.waypoints[{i}]"),
                    "times must increase".into(),
                ));
            }
        }
        Ok(())
    }

    /// Each gains section checks itself (hsmc_core::controllers::Validate).
    fn validate_gains(&self) -> Result<(), ConfigError> {
        self.controllers.validate().map_err(|(section, e)| {
            invalid(
                &format!("controllers.{section}.{}", e.path()),
                e.to_string(),
            )
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
}
