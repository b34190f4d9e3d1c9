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
    /// A step `value` (rad/s per axis) in the gyro's bias.
    GyroBias,
    /// The accelerometer's full scale cut to `range` (m/s²).
    AccelSaturation,
    /// The GPS position off by `offset` (m).
    GpsGlitch,
    /// No motion-capture fix.
    MocapDropout,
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
            FaultKind::GyroBias => "gyro_bias",
            FaultKind::AccelSaturation => "accel_saturation",
            FaultKind::GpsGlitch => "gps_glitch",
            FaultKind::MocapDropout => "mocap_dropout",
        }
    }
}

/// What a fault does, tagged by `kind` in TOML: each kind carries only the
/// fields it uses, so a field that does not apply to it, or a missing one,
/// is a parse error naming the field.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Fault {
    Wind {
        velocity: [f64; 3],
    },
    Gust {
        velocity: [f64; 3],
    },
    Turbulence {
        /// Wind speed at 20 ft (m/s); light 7.7, moderate 15.4, severe 23.1.
        wind_speed_20ft: f64,
        /// Altitude that sets the scale lengths (m), default 10.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        altitude: Option<f64>,
        /// Speed at which the frozen turbulence field passes (m/s), default 5.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        airspeed: Option<f64>,
    },
    Dropout {
        /// State names (`x`, `y`, `z`, `phi`, ..., `psid`); default all measured.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        channels: Option<Vec<String>>,
    },
    Outliers {
        fraction: f64,
        sigma: f64,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        channels: Option<Vec<String>>,
    },
    Bias {
        value: f64,
        channels: Vec<String>,
    },
    Drift {
        value: f64,
        channels: Vec<String>,
    },
    Rate {
        rate_hz: f64,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        channels: Option<Vec<String>>,
    },
    RotorLoss {
        rotor: usize,
        loss: f64,
    },
    MotorLag {
        tau: f64,
    },
    /// A step in the gyro's bias (rad/s per axis): the IMU EKF's sensors.
    GyroBias {
        value: [f64; 3],
    },
    /// The accelerometer's full scale cut to `range` (m/s²).
    AccelSaturation {
        range: f64,
    },
    /// The GPS position off by `offset` (m).
    GpsGlitch {
        offset: [f64; 3],
    },
    /// No motion-capture fix.
    MocapDropout {},
}

impl Fault {
    pub fn kind(&self) -> FaultKind {
        match self {
            Fault::Wind { .. } => FaultKind::Wind,
            Fault::Gust { .. } => FaultKind::Gust,
            Fault::Turbulence { .. } => FaultKind::Turbulence,
            Fault::Dropout { .. } => FaultKind::Dropout,
            Fault::Outliers { .. } => FaultKind::Outliers,
            Fault::Bias { .. } => FaultKind::Bias,
            Fault::Drift { .. } => FaultKind::Drift,
            Fault::Rate { .. } => FaultKind::Rate,
            Fault::RotorLoss { .. } => FaultKind::RotorLoss,
            Fault::MotorLag { .. } => FaultKind::MotorLag,
            Fault::GyroBias { .. } => FaultKind::GyroBias,
            Fault::AccelSaturation { .. } => FaultKind::AccelSaturation,
            Fault::GpsGlitch { .. } => FaultKind::GpsGlitch,
            Fault::MocapDropout {} => FaultKind::MocapDropout,
        }
    }

    /// The channels a sensor fault names (None: all measured ones, or not a
    /// sensor fault).
    pub fn channels(&self) -> Option<&[String]> {
        match self {
            Fault::Dropout { channels }
            | Fault::Outliers { channels, .. }
            | Fault::Rate { channels, .. } => channels.as_deref(),
            Fault::Bias { channels, .. } | Fault::Drift { channels, .. } => Some(channels),
            _ => None,
        }
    }
}

/// One `[[faults]]` entry: when it acts and what it does. In TOML the
/// entry is one table, `kind` and the kind's fields beside `start` and
/// `duration`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FaultConfig {
    #[serde(flatten)]
    pub fault: Fault,
    /// Start time (s).
    pub start: f64,
    /// Duration (s); 0 means until the end of the run.
    pub duration: f64,
}

/// `start` and `duration` are read here and the rest as a [`Fault`]: serde
/// cannot flatten into a tagged enum that denies unknown fields.
impl<'de> Deserialize<'de> for FaultConfig {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        use serde::de::Error;
        let mut table = toml::Table::deserialize(d)?;
        let mut time = |name: &str| match table.remove(name) {
            None => Ok(0.0),
            Some(toml::Value::Float(v)) => Ok(v),
            Some(toml::Value::Integer(v)) => Ok(v as f64),
            Some(v) => Err(D::Error::custom(format!(
                "{name}: expected a number of seconds, found {}",
                v.type_str()
            ))),
        };
        let start = time("start")?;
        let duration = time("duration")?;
        let kind = table
            .get("kind")
            .and_then(|k| k.as_str())
            .map(str::to_owned);
        let fault = Fault::deserialize(toml::Value::Table(table)).map_err(|e| {
            let msg = e.message().trim_end().replace('\n', " ");
            D::Error::custom(match kind {
                // The kind exists: say which kind the fields are wrong for.
                Some(k) if !msg.starts_with("unknown variant") => format!("a {k} fault: {msg}"),
                _ => msg,
            })
        })?;
        Ok(FaultConfig {
            fault,
            start,
            duration,
        })
    }
}

impl FaultConfig {
    /// `fault` active from `start` for `duration` (0: to the end).
    pub fn new(fault: Fault, start: f64, duration: f64) -> Self {
        Self {
            fault,
            start,
            duration,
        }
    }

    pub fn kind(&self) -> FaultKind {
        self.fault.kind()
    }

    /// Active at time `t`.
    #[inline]
    pub fn active(&self, t: f64) -> bool {
        t >= self.start && (self.duration == 0.0 || t < self.start + self.duration)
    }

    /// The channel mask of the fault's channels (all `dim` measured ones if
    /// it names none).
    pub fn channel_mask(&self, dim: usize) -> u16 {
        match self.fault.channels() {
            None => (1u16 << dim) - 1,
            Some(names) => names
                .iter()
                .filter_map(|n| idx::NAMES.iter().position(|m| m == n))
                .fold(0, |m, i| m | (1 << i)),
        }
    }

    /// Checks the ranges of entry `i`'s fields (the kind's fields are
    /// there by its type).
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
        if let Some(names) = self.fault.channels() {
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
        let velocity = |v: &[f64; 3]| {
            v.iter().enumerate().try_for_each(|(j, c)| {
                num(
                    &format!("velocity[{j}]"),
                    *c,
                    -200.0,
                    200.0,
                    "within ±200 m/s",
                )
            })
        };
        match &self.fault {
            Fault::Wind { velocity: v } => velocity(v)?,
            Fault::Gust { velocity: v } => {
                if self.duration == 0.0 {
                    return Err(invalid(
                        &field("duration"),
                        "a gust needs a duration > 0 (its length)".into(),
                    ));
                }
                velocity(v)?
            }
            Fault::Turbulence {
                wind_speed_20ft,
                altitude,
                airspeed,
            } => {
                num(
                    "wind_speed_20ft",
                    *wind_speed_20ft,
                    0.0,
                    50.0,
                    "in [0, 50] m/s",
                )?;
                if let Some(h) = altitude {
                    num(
                        "altitude",
                        *h,
                        3.048,
                        304.8,
                        "in [3.048, 304.8] m (10-1000 ft, the low-altitude model)",
                    )?;
                }
                if let Some(v) = airspeed {
                    num("airspeed", *v, 0.1, 200.0, "in [0.1, 200] m/s")?;
                }
            }
            Fault::Dropout { .. } => {}
            Fault::Outliers {
                fraction, sigma, ..
            } => {
                num("fraction", *fraction, 0.0, 1.0, "in [0, 1]")?;
                num("sigma", *sigma, 0.0, 1e9, "in [0, 1e9]")?;
            }
            Fault::Bias { value, .. } | Fault::Drift { value, .. } => {
                num("value", *value, -1e6, 1e6, "finite, within ±1e6")?;
            }
            Fault::Rate { rate_hz, .. } => {
                let r = *rate_hz;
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
            Fault::RotorLoss { rotor, loss } => {
                if !(1..=4).contains(rotor) {
                    return Err(invalid(
                        &field("rotor"),
                        format!("must be 1, 2, 3 or 4 (got {rotor})"),
                    ));
                }
                num("loss", *loss, 0.0, 1.0, "a fraction in [0, 1]")?;
            }
            Fault::MotorLag { tau } => num("tau", *tau, 1e-6, 10.0, "in (0, 10] s")?,
            Fault::GyroBias { value } => value.iter().enumerate().try_for_each(|(j, v)| {
                num(&format!("value[{j}]"), *v, -10.0, 10.0, "within ±10 rad/s")
            })?,
            Fault::AccelSaturation { range } => {
                num("range", *range, 1e-3, 1e3, "in (0, 1000] m/s²")?
            }
            Fault::GpsGlitch { offset } => offset.iter().enumerate().try_for_each(|(j, v)| {
                num(&format!("offset[{j}]"), *v, -1e4, 1e4, "within ±10 km")
            })?,
            Fault::MocapDropout {} => {}
        }
        Ok(())
    }
}

pub fn is_sensor(kind: FaultKind) -> bool {
    matches!(
        kind,
        FaultKind::Dropout
            | FaultKind::Outliers
            | FaultKind::Bias
            | FaultKind::Drift
            | FaultKind::Rate
    )
}

/// A fault of the IMU EKF's sensors (`[sensors]` other than the paper's).
pub fn is_onboard(kind: FaultKind) -> bool {
    matches!(
        kind,
        FaultKind::GyroBias
            | FaultKind::AccelSaturation
            | FaultKind::GpsGlitch
            | FaultKind::MocapDropout
    )
}

pub(crate) fn is_actuator(kind: FaultKind) -> bool {
    matches!(kind, FaultKind::RotorLoss | FaultKind::MotorLag)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One fault of each kind with its required fields, as TOML.
    const ONE_OF_EACH: [(&str, FaultKind); 10] = [
        ("kind = \"wind\"\nvelocity = [1, 0, 0]", FaultKind::Wind),
        ("kind = \"gust\"\nvelocity = [1, 0, 0]", FaultKind::Gust),
        (
            "kind = \"turbulence\"\nwind_speed_20ft = 7.7",
            FaultKind::Turbulence,
        ),
        ("kind = \"dropout\"", FaultKind::Dropout),
        (
            "kind = \"outliers\"\nfraction = 0.1\nsigma = 3",
            FaultKind::Outliers,
        ),
        (
            "kind = \"bias\"\nvalue = 1\nchannels = [\"x\"]",
            FaultKind::Bias,
        ),
        (
            "kind = \"drift\"\nvalue = 1\nchannels = [\"x\"]",
            FaultKind::Drift,
        ),
        ("kind = \"rate\"\nrate_hz = 20", FaultKind::Rate),
        (
            "kind = \"rotor_loss\"\nrotor = 1\nloss = 0.5",
            FaultKind::RotorLoss,
        ),
        ("kind = \"motor_lag\"\ntau = 0.05", FaultKind::MotorLag),
    ];

    /// The name in tables is the one the TOML takes, and an entry
    /// serializes back to itself.
    #[test]
    fn each_kind_is_named_as_in_toml_and_round_trips() {
        for (text, kind) in ONE_OF_EACH {
            assert!(text.starts_with(&format!("kind = \"{}\"", kind.name())));
            let parsed: FaultConfig = toml::from_str(&format!("start = 2\n{text}")).unwrap();
            assert_eq!(parsed.kind(), kind);
            assert_eq!((parsed.start, parsed.duration), (2.0, 0.0));
            let back: FaultConfig = toml::from_str(&toml::to_string(&parsed).unwrap()).unwrap();
            assert_eq!(back, parsed);
        }
    }

    /// A field another kind takes, a missing one, a misspelt kind and a
    /// time that is not a number are parse errors that name them.
    #[test]
    fn parse_errors_name_the_field() {
        let err = |text: &str| toml::from_str::<FaultConfig>(text).unwrap_err().to_string();
        let cases = [
            (
                "kind = \"motor_lag\"\ntau = 0.1\nloss = 0.5",
                "unknown field `loss`, expected `tau`",
            ),
            ("kind = \"bias\"\nvalue = 1", "missing field `channels`"),
            ("kind = \"wind\"", "missing field `velocity`"),
            ("kind = \"windy\"", "unknown variant `windy`"),
            ("velocity = [1, 0, 0]", "missing field `kind`"),
            (
                "kind = \"dropout\"\nstart = \"now\"",
                "start: expected a number of seconds, found string",
            ),
        ];
        for (text, want) in cases {
            let got = err(text);
            assert!(got.contains(want), "{text}: {got} does not say {want}");
        }
    }

    #[test]
    fn channel_mask_sets_the_named_states_bits() {
        let f = FaultConfig::new(Fault::Dropout { channels: None }, 0.0, 0.0);
        assert_eq!(f.channel_mask(12), 0x0fff);
        assert_eq!(f.channel_mask(6), 0b11_1111);
        let names = Some(vec!["y".into(), "psi".into(), "zd".into()]);
        let f = FaultConfig::new(Fault::Dropout { channels: names }, 0.0, 0.0);
        assert_eq!(f.channel_mask(12), (1 << 1) | (1 << 5) | (1 << 8));
    }

    /// Each range check names the field and says what is wrong.
    #[test]
    fn validation_names_the_field_and_the_reason() {
        let check = |fault: Fault| {
            FaultConfig::new(fault, 0.0, 0.0)
                .validate(2, 0.01, 12)
                .err()
                .map(|e| e.to_string())
        };
        let channels = |names: &[&str]| Some(names.iter().map(|n| n.to_string()).collect());
        let cases: [(Option<String>, &str); 7] = [
            (
                check(Fault::Dropout {
                    channels: channels(&["q"]),
                }),
                "faults[2].channels: 'q' is not a state",
            ),
            (
                check(Fault::Dropout {
                    channels: Some(vec![]),
                }),
                "faults[2].channels: must name at least one channel",
            ),
            (
                check(Fault::Rate {
                    rate_hz: 30.0,
                    channels: None,
                }),
                "faults[2].rate_hz: must divide the control rate 100 Hz (got 30)",
            ),
            (
                check(Fault::Rate {
                    rate_hz: 200.0,
                    channels: None,
                }),
                "faults[2].rate_hz: must be in (0, 100] Hz",
            ),
            (
                check(Fault::Bias {
                    value: 1.0,
                    channels: vec![],
                }),
                "faults[2].channels: must name at least one channel",
            ),
            (
                check(Fault::RotorLoss {
                    rotor: 5,
                    loss: 0.5,
                }),
                "faults[2].rotor: must be 1, 2, 3 or 4 (got 5)",
            ),
            (
                check(Fault::Gust {
                    velocity: [1.0, 0.0, 0.0],
                }),
                "faults[2].duration: a gust needs a duration > 0",
            ),
        ];
        for (got, want) in cases {
            let got = got.unwrap_or_else(|| panic!("accepted; expected {want}"));
            assert!(got.contains(want), "{got} does not say {want}");
        }
        assert!(check(Fault::Rate {
            rate_hz: 20.0,
            channels: None
        })
        .is_none());
        assert!(check(Fault::Rate {
            rate_hz: 100.0,
            channels: None
        })
        .is_none());
        assert!(check(Fault::Dropout {
            channels: channels(&["psid"])
        })
        .is_none());
        assert!(check(Fault::MotorLag { tau: 0.0 })
            .unwrap()
            .contains("faults[2].tau: must be in (0, 10] s"));
    }
}
