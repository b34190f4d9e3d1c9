//! Range checks of every field; the first problem names the field.

use super::{invalid, Config, ConfigError, FilterInput};
use hsmc_core::controllers::ControllerKind;
use hsmc_core::ekf::{EkfVariant, MeasurementModel};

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
