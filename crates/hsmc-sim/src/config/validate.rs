//! Range checks of every field; the first problem names the field.

use super::{finite, invalid, non_negative, positive, Config, ConfigError, Durations, FilterInput};
use crate::faults::Fault;
use hsmc_core::controllers::ControllerKind;
use hsmc_core::ekf::{EkfImplementation, EkfVariant, MeasurementModel};
use hsmc_core::estimator::MAX_ESTIMATE_DELAY;
use hsmc_core::reference::Scenario;

/// Most control steps in one run (1e7: 27.8 h at the paper's Ts = 0.01 s).
/// Memory does not grow with the steps where outputs stream (`hsmc run
/// --out`, Monte Carlo); the cap bounds the work of one run.
pub const MAX_STEPS: f64 = 1e7;

/// Two motor lags acting at once do not compose (each would replace the
/// other's filtered speeds: only the last would act), so they are refused;
/// every other kind composes (winds and biases add, dropouts and rates
/// take the union of their channels, rotor losses multiply).
fn overlapping_lags(faults: &[crate::faults::FaultConfig]) -> Result<(), ConfigError> {
    let end = |f: &crate::faults::FaultConfig| {
        if f.duration == 0.0 {
            f64::INFINITY
        } else {
            f.start + f.duration
        }
    };
    let lags: Vec<(usize, &crate::faults::FaultConfig)> = faults
        .iter()
        .enumerate()
        .filter(|(_, f)| matches!(f.fault, Fault::MotorLag { .. }))
        .collect();
    for (k, (i, a)) in lags.iter().enumerate() {
        for (j, b) in &lags[..k] {
            if a.start < end(b) && b.start < end(a) {
                return Err(invalid(
                    &format!("faults[{i}]"),
                    format!("a motor_lag fault overlaps faults[{j}], another motor_lag: two lags at once do not compose (give one with the combined time constant)"),
                ));
            }
        }
    }
    Ok(())
}

/// Most units of work in a run: plant evaluations (control steps ×
/// sub-steps) and sensor samples together, 10⁸, about ten seconds of one
/// core.
pub const MAX_PLANT_STEPS: f64 = 1e8;

/// The work of one control period of `cfg`: the plant's sub-steps and,
/// with the IMU estimator, every sensor sample (the IMU's and each aiding
/// sensor's), each of which the estimator processes. The one estimate of
/// a run's cost: the CLI, C and Python all check it through
/// [`check_steps`].
pub fn work_per_step(cfg: &Config) -> f64 {
    let s = &cfg.simulation;
    let mut w = f64::from(s.substeps);
    if cfg.estimator.kind.onboard() {
        let se = &cfg.sensors;
        w += (se.imu.rate + se.aiding_rate()) * s.ts;
    }
    w
}

/// A run of `duration` of `cfg` has between 1 and [`MAX_STEPS`] control
/// steps, and at most [`MAX_PLANT_STEPS`] units of work
/// ([`work_per_step`] each).
pub fn check_steps(field: &str, duration: f64, cfg: &Config) -> Result<(), ConfigError> {
    let (ts, work) = (cfg.simulation.ts, work_per_step(cfg));
    if duration < ts {
        return Err(invalid(
            field,
            format!("{duration} s is shorter than one control period simulation.ts = {ts} s"),
        ));
    }
    if duration / ts > MAX_STEPS {
        return Err(invalid(
            field,
            format!(
                "{duration} s at simulation.ts = {ts} s is {:.3e} steps, more than the cap of {MAX_STEPS:e}",
                duration / ts
            ),
        ));
    }
    let evaluations = duration / ts * work;
    if evaluations > MAX_PLANT_STEPS {
        let substeps = cfg.simulation.substeps;
        let sensors = work - f64::from(substeps);
        let what = if sensors > 0.0 {
            format!("simulation.substeps = {substeps} and {sensors:.4e} sensor samples per step")
        } else {
            format!("simulation.substeps = {substeps}")
        };
        return Err(invalid(
            field,
            format!(
                "{duration} s at simulation.ts = {ts} s with {what} is {evaluations:.3e} plant evaluations and sensor samples, more than the cap of {MAX_PLANT_STEPS:e}"
            ),
        ));
    }
    Ok(())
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
        if s.ts > 1.0 {
            return Err(invalid(
                "simulation.ts",
                format!("must be at most 1 s (got {})", s.ts),
            ));
        }
        // Every scenario's, the real-vehicle ones too: a NaN duration
        // would fly a run of NaN seconds.
        let durations = Scenario::EVERY.map(|sc| {
            (
                format!("simulation.durations.{}", Durations::key(sc)),
                s.durations.of(sc),
            )
        });
        for (field, d) in &durations {
            positive(field, *d)?;
        }
        let v = &self.vehicle;
        positive("vehicle.mass", v.mass)?;
        non_negative("vehicle.gravity", v.gravity)?;
        each("vehicle.inertia", &v.inertia, positive)?;
        each("vehicle.drag", &v.drag, non_negative)?;
        if let Some(m) = self.plant.mass {
            positive("plant.mass", m)?;
        }
        if let Some(i) = &self.plant.inertia {
            each("plant.inertia", i, positive)?;
        }
        if let Some(d) = &self.plant.drag {
            each("plant.drag", d, non_negative)?;
        }
        if let Some(t) = self.plant.tau_m {
            non_negative("plant.tau_m", t)?;
        }
        let f = &self.fleet;
        non_negative("fleet.position", f.position)?;
        non_negative("fleet.turbulence", f.turbulence)?;
        if !(f.attitude >= 0.0 && f.attitude < 0.5) {
            return Err(invalid(
                "fleet.attitude",
                format!("must be in [0, 0.5) rad (got {})", f.attitude),
            ));
        }
        for (name, v) in [
            ("fleet.mass", f.mass),
            ("fleet.inertia", f.inertia),
            ("fleet.k_eta", f.k_eta),
            ("fleet.tau_m", f.tau_m),
        ] {
            if !(0.0..1.0).contains(&v) {
                return Err(invalid(
                    name,
                    format!("must be a fraction in [0, 1) (got {v})"),
                ));
            }
        }
        self.sensors
            .validate(&self.estimator, s.ts, self.plant.model.entry().rotors)?;
        super::sensors::faults_match_sensors(self)?;
        // After the sensors: their rates are part of a step's work.
        for (field, d) in &durations {
            check_steps(field, *d, self)?;
        }
        if self.plant.model.entry().rotors {
            self.validate_rigid_body()?;
        } else if self.plant.tau_m.is_some() {
            return Err(invalid(
                "plant.tau_m",
                "needs plant.model = \"rigid-body\" (the paper's plant has no motors)".into(),
            ));
        } else if self.plant.aero.is_some() {
            return Err(invalid(
                "plant.aero",
                "needs plant.model = \"rigid-body\" (the paper's plant has no rotor aerodynamics)"
                    .into(),
            ));
        }
        finite("vehicle.fz_min", v.fz_min)?;
        finite("vehicle.fz_max", v.fz_max)?;
        if v.fz_min < 0.0 {
            return Err(invalid(
                "vehicle.fz_min",
                format!(
                    "must be >= 0: rotors cannot pull downwards (got {})",
                    v.fz_min
                ),
            ));
        }
        if v.fz_min >= v.fz_max {
            return Err(invalid(
                "vehicle.fz_max",
                format!("must exceed vehicle.fz_min ({} >= {})", v.fz_min, v.fz_max),
            ));
        }
        if v.fz_max <= v.hover_thrust() {
            return Err(invalid(
                "vehicle.fz_max",
                format!(
                    "must exceed the hover thrust m g = {:.3} N, or the vehicle cannot fly (got {})",
                    v.hover_thrust(),
                    v.fz_max
                ),
            ));
        }
        if v.fz_min >= v.hover_thrust() {
            return Err(invalid(
                "vehicle.fz_min",
                format!(
                    "must be below the hover thrust m g = {:.3} N, or the vehicle cannot descend (got {})",
                    v.hover_thrust(),
                    v.fz_min
                ),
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
        if r.limits {
            let most = 4.0 * r.kt * r.w_max * r.w_max;
            if most <= v.hover_thrust() {
                return Err(invalid(
                    "rotors.w_max",
                    format!(
                        "four rotors at w_max give {most:.3} N, not more than the hover thrust {:.3} N",
                        v.hover_thrust()
                    ),
                ));
            }
            let least = 4.0 * r.kt * r.w_min * r.w_min;
            if least >= v.hover_thrust() {
                return Err(invalid(
                    "rotors.w_min",
                    format!(
                        "four rotors at w_min give {least:.3} N, not less than the hover thrust {:.3} N",
                        v.hover_thrust()
                    ),
                ));
            }
        }
        let e = &self.ekf;
        if !(e.gate_probability == 0.0 || (e.gate_probability > 0.5 && e.gate_probability < 1.0)) {
            return Err(invalid(
                "ekf.gate_probability",
                format!(
                    "must be 0 (gate off) or in (0.5, 1) (got {})",
                    e.gate_probability
                ),
            ));
        }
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
        if s.estimate_delay as usize > MAX_ESTIMATE_DELAY {
            return Err(invalid(
                "simulation.estimate_delay",
                format!(
                    "must be at most {MAX_ESTIMATE_DELAY} (got {})",
                    s.estimate_delay
                ),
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
        positive("divergence.max_tracking_error", d.max_tracking_error)?;
        let dim = e.measurement.dim();
        for (i, f) in self.faults.iter().enumerate() {
            f.validate(i, s.ts, dim)?;
            let partial = matches!(
                f.fault,
                Fault::Rate { .. } | Fault::Dropout { channels: Some(_) }
            );
            if partial
                && (e.variant != EkfVariant::Corrected
                    || e.implementation != EkfImplementation::Structured)
            {
                return Err(invalid(
                    &format!("faults[{i}].kind"),
                    "a fault on some channels only needs ekf.variant = \"corrected\" and ekf.implementation = \"structured\" (sequential fusion)".into(),
                ));
            }
        }
        overlapping_lags(&self.faults)?;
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
            if name != "custom" && hsmc_core::reference::Scenario::from_name(name).is_none() {
                return Err(invalid(
                    &format!("per_scenario.{name}"),
                    format!(
                        "is not a scenario ({}, custom)",
                        hsmc_core::reference::Scenario::NAMES
                    ),
                ));
            }
        }
        let c = &self.custom_reference;
        non_negative("custom_reference.duration", c.duration)?;
        if c.duration > 0.0 {
            check_steps("custom_reference.duration", c.duration, self)?;
        }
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

    /// What the rigid-body plant does not take: the paper plant's own
    /// integrator and ground, and rotor speeds it cannot reach.
    fn validate_rigid_body(&self) -> Result<(), ConfigError> {
        let s = &self.simulation;
        let rigid = "with plant.model = \"rigid-body\"";
        if s.integrator != hsmc_core::model::Integrator::Rk4 {
            return Err(invalid(
                "simulation.integrator",
                format!("must be \"rk4\" {rigid} (the rigid body integrates with RK4)"),
            ));
        }
        if s.ts / (s.substeps as f64) > 1e-3 + 1e-12 {
            return Err(invalid(
                "simulation.substeps",
                format!(
                    "must make sub-steps of at most 1 ms {rigid} (ts = {} s needs at least {})",
                    s.ts,
                    hsmc_core::rigid_body::substeps_for(s.ts, 1e-3)
                ),
            ));
        }
        let airframe = self.plant_airframe();
        if airframe.allocation_inverse().is_none() {
            return Err(invalid(
                "rotors",
                format!("kt, kd and arm must be > 0 {rigid} (the mixer has no inverse)"),
            ));
        }
        // The rigid body's rotors are always clamped to w_min..w_max: the
        // hover speed must lie inside, or the vehicle cannot lift or
        // cannot descend.
        let hover = airframe.hover_speed();
        let r = &self.rotors;
        if !hover.is_finite() || hover >= r.w_max {
            return Err(invalid(
                "rotors.w_max",
                format!("{} rad/s is not above the hover speed {hover:.4e} rad/s {rigid}: the rotors cannot lift the vehicle", r.w_max),
            ));
        }
        if hover <= r.w_min {
            return Err(invalid(
                "rotors.w_min",
                format!("{} rad/s is not below the hover speed {hover:.4e} rad/s {rigid}: the vehicle cannot descend", r.w_min),
            ));
        }
        let r = &self.rotors;
        if !(r.w_min >= 0.0 && r.w_min < r.w_max && r.w_max.is_finite()) {
            return Err(invalid(
                "rotors.w_max",
                format!(
                    "must exceed rotors.w_min >= 0 {rigid} (got {}..{})",
                    r.w_min, r.w_max
                ),
            ));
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
