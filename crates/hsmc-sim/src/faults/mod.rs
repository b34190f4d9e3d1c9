//! Faults injected into a run (`[[faults]]` in the configuration): wind
//! through the drag model, sensor faults, actuator faults. Each has a start
//! time and a duration; several can be active at once. They act in the
//! loop's stages (`sim.rs`): wind on the plant's force, sensor faults on
//! the measurement and on which channels reach the EKF, actuator faults
//! between the actuator limits and the plant. The controller and the EKF
//! are not told: they keep the nominal model.

mod actuator;
mod sensor;
pub mod wind;

pub use actuator::ActuatorFaults;
pub use sensor::SensorFaults;
pub use wind::{DrydenTurbulence, Wind};

use crate::error::{invalid, ConfigError};
use hsmc_core::idx;
use serde::{Deserialize, Serialize};

/// What a fault does.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FaultKind {
    /// Constant wind `velocity` (m/s, world frame).
    Wind,
    /// 1-cosine discrete gust of peak `velocity` over `duration`.
    Gust,
    /// Dryden continuous turbulence (MIL-F-8785C low altitude):
    /// `wind_speed_20ft`, `altitude`, `airspeed`.
    Turbulence,
    /// No measurement on `channels` (default: all).
    Dropout,
    /// With probability `fraction` per step, `channels` get an error of
    /// `sigma` measurement standard deviations (random sign).
    Outliers,
    /// Constant error `value` added to `channels`.
    Bias,
    /// Error growing at `value` per second on `channels`.
    Drift,
    /// `channels` measured at `rate_hz` only (a divisor of the control rate).
    Rate,
    /// Rotor `rotor` (1-4) loses the fraction `loss` of its thrust.
    RotorLoss,
    /// First-order lag with time constant `tau` on all rotor speeds.
    MotorLag,
}

impl FaultKind {
    /// The name used in TOML and in tables.
    pub fn name(self) -> &'static str {
        match self {
            FaultKind::Wind => "wind",
            FaultKind::Gust => "gust",
            FaultKind::Turbulence => "turbulence",
            FaultKind::Dropout => "dropout",
            FaultKind::Outliers => "outliers",
            FaultKind::Bias => "bias",
            FaultKind::Drift => "drift",
            FaultKind::Rate => "rate",
            FaultKind::RotorLoss => "rotor_loss",
            FaultKind::MotorLag => "motor_lag",
        }
    }
}

/// One `[[faults]]` entry; which fields apply depends on `kind`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FaultConfig {
    pub kind: FaultKind,
    /// Start time (s).
    #[serde(default)]
    pub start: f64,
    /// Duration (s); 0 means until the end of the run.
    #[serde(default)]
    pub duration: f64,
    pub velocity: Option<[f64; 3]>,
    /// Dryden: wind speed at 20 ft (m/s); light 7.7, moderate 15.4, severe 23.1.
    pub wind_speed_20ft: Option<f64>,
    /// Dryden: altitude that sets the scale lengths (m), default 10.
    pub altitude: Option<f64>,
    /// Dryden: speed at which the frozen turbulence field passes (m/s), default 5.
    pub airspeed: Option<f64>,
    /// State names (`x`, `y`, `z`, `phi`, ..., `psid`); default all measured.
    pub channels: Option<Vec<String>>,
    pub value: Option<f64>,
    pub fraction: Option<f64>,
    pub sigma: Option<f64>,
    pub rate_hz: Option<f64>,
    pub rotor: Option<usize>,
    pub loss: Option<f64>,
    pub tau: Option<f64>,
}

impl FaultConfig {
    /// A fault of `kind` active from `start` for `duration`, no parameters set.
    pub fn new(kind: FaultKind, start: f64, duration: f64) -> Self {
        Self {
            kind,
            start,
            duration,
            velocity: None,
            wind_speed_20ft: None,
            altitude: None,
            airspeed: None,
            channels: None,
            value: None,
            fraction: None,
            sigma: None,
            rate_hz: None,
            rotor: None,
            loss: None,
            tau: None,
        }
    }

    /// Active at time `t`.
    #[inline]
    pub fn active(&self, t: f64) -> bool {
        t >= self.start && (self.duration == 0.0 || t < self.start + self.duration)
    }

    /// The channel mask of `channels` (all `dim` measured ones if unset).
    pub fn channel_mask(&self, dim: usize) -> u16 {
        match &self.channels {
            None => (1u16 << dim) - 1,
            Some(names) => names
                .iter()
                .filter_map(|n| idx::NAMES.iter().position(|m| m == n))
                .fold(0, |m, i| m | (1 << i)),
        }
    }

    /// Checks the fields of entry `i` for its kind: the ones it needs are
    /// present and in range, the others absent.
    pub fn validate(&self, i: usize, ts: f64, dim: usize) -> Result<(), ConfigError> {
        let field = |f: &str| format!("faults[{i}].{f}");
        let num = |f: &str, v: f64, lo: f64, hi: f64, what: &str| {
            if v.is_finite() && v >= lo && v <= hi {
                Ok(())
            } else {
                Err(invalid(&field(f), format!("must be {what} (got {v})")))
            }
        };
        num("start", self.start, 0.0, f64::MAX, "a finite number >= 0")?;
        num(
            "duration",
            self.duration,
            0.0,
            f64::MAX,
            "a finite number >= 0 (0: to the end)",
        )?;
        let (needs, optional): (&[&str], &[&str]) = match self.kind {
            FaultKind::Wind | FaultKind::Gust => (&["velocity"], &[]),
            FaultKind::Turbulence => (&["wind_speed_20ft"], &["altitude", "airspeed"]),
            FaultKind::Dropout => (&[], &["channels"]),
            FaultKind::Outliers => (&["fraction", "sigma"], &["channels"]),
            FaultKind::Bias | FaultKind::Drift => (&["value", "channels"], &[]),
            FaultKind::Rate => (&["rate_hz"], &["channels"]),
            FaultKind::RotorLoss => (&["rotor", "loss"], &[]),
            FaultKind::MotorLag => (&["tau"], &[]),
        };
        let set = [
            ("velocity", self.velocity.is_some()),
            ("wind_speed_20ft", self.wind_speed_20ft.is_some()),
            ("altitude", self.altitude.is_some()),
            ("airspeed", self.airspeed.is_some()),
            ("channels", self.channels.is_some()),
            ("value", self.value.is_some()),
            ("fraction", self.fraction.is_some()),
            ("sigma", self.sigma.is_some()),
            ("rate_hz", self.rate_hz.is_some()),
            ("rotor", self.rotor.is_some()),
            ("loss", self.loss.is_some()),
            ("tau", self.tau.is_some()),
        ];
        let kind = self.kind.name();
        for (name, is_set) in set {
            if needs.contains(&name) && !is_set {
                return Err(invalid(
                    &field(name),
                    format!("is required for kind {kind}"),
                ));
            }
            if is_set && !needs.contains(&name) && !optional.contains(&name) {
                return Err(invalid(
                    &field(name),
                    format!("does not apply to kind {kind}"),
                ));
            }
        }
        if self.kind == FaultKind::Gust && self.duration == 0.0 {
            return Err(invalid(
                &field("duration"),
                "a gust needs a duration > 0 (its length)".into(),
            ));
        }
        if let Some(v) = self.velocity {
            for (j, c) in v.iter().enumerate() {
                num(
                    &format!("velocity[{j}]"),
                    *c,
                    -200.0,
                    200.0,
                    "within ±200 m/s",
                )?;
            }
        }
        if let Some(w) = self.wind_speed_20ft {
            num("wind_speed_20ft", w, 0.0, 50.0, "in [0, 50] m/s")?;
        }
        if let Some(h) = self.altitude {
            num(
                "altitude",
                h,
                3.048,
                304.8,
                "in [3.048, 304.8] m (10-1000 ft, the low-altitude model)",
            )?;
        }
        if let Some(v) = self.airspeed {
            num("airspeed", v, 0.1, 200.0, "in [0.1, 200] m/s")?;
        }
        if let Some(names) = &self.channels {
            if names.is_empty() {
                return Err(invalid(
                    &field("channels"),
                    "must name at least one channel".into(),
                ));
            }
            for n in names {
                match idx::NAMES.iter().position(|m| m == n) {
                    None => {
                        return Err(invalid(
                            &field("channels"),
                            format!("'{n}' is not a state ({})", idx::NAMES.join(", ")),
                        ))
                    }
                    Some(j) if j >= dim => {
                        return Err(invalid(
                            &field("channels"),
                            format!("'{n}' is not measured by the {dim}-component measurement"),
                        ))
                    }
                    _ => {}
                }
            }
        }
        if let Some(v) = self.value {
            num("value", v, -1e6, 1e6, "finite, within ±1e6")?;
        }
        if let Some(f) = self.fraction {
            num("fraction", f, 0.0, 1.0, "in [0, 1]")?;
        }
        if let Some(s) = self.sigma {
            num("sigma", s, 0.0, 1e9, "in [0, 1e9]")?;
        }
        if let Some(r) = self.rate_hz {
            num(
                "rate_hz",
                r,
                1e-6,
                1.0 / ts,
                &format!("in (0, {}] Hz (the control rate)", 1.0 / ts),
            )?;
            let period = 1.0 / (r * ts);
            if (period - period.round()).abs() > 1e-6 {
                return Err(invalid(
                    &field("rate_hz"),
                    format!("must divide the control rate {} Hz (got {r})", 1.0 / ts),
                ));
            }
        }
        if let Some(r) = self.rotor {
            if !(1..=4).contains(&r) {
                return Err(invalid(
                    &field("rotor"),
                    format!("must be 1, 2, 3 or 4 (got {r})"),
                ));
            }
        }
        if let Some(l) = self.loss {
            num("loss", l, 0.0, 1.0, "a fraction in [0, 1]")?;
        }
        if let Some(t) = self.tau {
            num("tau", t, 1e-6, 10.0, "in (0, 10] s")?;
        }
        Ok(())
    }
}

pub(crate) fn is_sensor(kind: FaultKind) -> bool {
    matches!(
        kind,
        FaultKind::Dropout
            | FaultKind::Outliers
            | FaultKind::Bias
            | FaultKind::Drift
            | FaultKind::Rate
    )
}

pub(crate) fn is_actuator(kind: FaultKind) -> bool {
    matches!(kind, FaultKind::RotorLoss | FaultKind::MotorLag)
}

#[cfg(test)]
mod tests {
    use super::*;

    const KINDS: [FaultKind; 10] = [
        FaultKind::Wind,
        FaultKind::Gust,
        FaultKind::Turbulence,
        FaultKind::Dropout,
        FaultKind::Outliers,
        FaultKind::Bias,
        FaultKind::Drift,
        FaultKind::Rate,
        FaultKind::RotorLoss,
        FaultKind::MotorLag,
    ];

    /// The name in tables is the one the TOML takes.
    #[test]
    fn each_kind_is_named_as_in_toml() {
        for kind in KINDS {
            let parsed: FaultConfig =
                toml::from_str(&format!("kind = \"{}\"", kind.name())).unwrap();
            assert_eq!(parsed.kind, kind);
        }
    }

    #[test]
    fn channel_mask_sets_the_named_states_bits() {
        let mut f = FaultConfig::new(FaultKind::Dropout, 0.0, 0.0);
        assert_eq!(f.channel_mask(12), 0x0fff);
        assert_eq!(f.channel_mask(6), 0b11_1111);
        f.channels = Some(vec!["y".into(), "psi".into(), "zd".into()]);
        assert_eq!(f.channel_mask(12), (1 << 1) | (1 << 5) | (1 << 8));
    }

    /// Each check names the field and says what is wrong.
    #[test]
    fn validation_names_the_field_and_the_reason() {
        let with = |kind, edit: &dyn Fn(&mut FaultConfig)| {
            let mut f = FaultConfig::new(kind, 0.0, 0.0);
            edit(&mut f);
            f.validate(2, 0.01, 12).err().map(|e| e.to_string())
        };
        let cases: [(Option<String>, &str); 8] = [
            (
                with(FaultKind::Dropout, &|f| f.channels = Some(vec!["q".into()])),
                "faults[2].channels: 'q' is not a state",
            ),
            (
                with(FaultKind::Dropout, &|f| f.channels = Some(vec![])),
                "faults[2].channels: must name at least one channel",
            ),
            (
                with(FaultKind::Rate, &|f| f.rate_hz = Some(30.0)),
                "faults[2].rate_hz: must divide the control rate 100 Hz (got 30)",
            ),
            (
                with(FaultKind::Rate, &|f| f.rate_hz = Some(200.0)),
                "faults[2].rate_hz: must be in (0, 100] Hz",
            ),
            (
                with(FaultKind::Bias, &|f| f.value = Some(1.0)),
                "faults[2].channels: is required for kind bias",
            ),
            (
                with(FaultKind::MotorLag, &|f| {
                    f.tau = Some(0.1);
                    f.loss = Some(0.5)
                }),
                "faults[2].loss: does not apply to kind motor_lag",
            ),
            (
                with(FaultKind::RotorLoss, &|f| {
                    f.rotor = Some(5);
                    f.loss = Some(0.5)
                }),
                "faults[2].rotor: must be 1, 2, 3 or 4 (got 5)",
            ),
            (
                with(FaultKind::Gust, &|f| f.velocity = Some([1.0, 0.0, 0.0])),
                "faults[2].duration: a gust needs a duration > 0",
            ),
        ];
        for (got, want) in cases {
            let got = got.unwrap_or_else(|| panic!("accepted; expected {want}"));
            assert!(got.contains(want), "{got} does not say {want}");
        }
        let ok = |kind, edit: &dyn Fn(&mut FaultConfig)| with(kind, edit).is_none();
        assert!(ok(FaultKind::Rate, &|f| f.rate_hz = Some(20.0)));
        assert!(ok(FaultKind::Rate, &|f| f.rate_hz = Some(100.0)));
        assert!(ok(FaultKind::Dropout, &|f| f.channels =
            Some(vec!["psid".into()])));
    }
}
