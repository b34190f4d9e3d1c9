//! The sensor table: each aiding sensor listed once (its kind, its section
//! of `[sensors]` and its settings type, which implements
//! [`AidingSensor`]), and each sensor suite once (its name, the aiding
//! sensors it flies and what it is called in a sentence).
//! [`SensorsConfig`], [`AidingKind`] and [`SensorSuite`] are generated
//! from it; nothing else lists the sensors or the suites. A new sensor is
//! one file (its settings, checks and measurement) and one line here; a
//! new suite is one entry.

use super::aiding::AidingSensor;
use super::ImuConfig;
use serde::{Deserialize, Serialize};

macro_rules! sensor_table {
    (
        sensors { $($kind:ident: $field:ident: $cfg:ty),+ $(,)? }
        suites { $(
            $(#[$doc:meta])*
            $suite:ident {
                name: $name:literal,
                sensors: [$($flies:ident),* $(,)?],
                described: $described:literal $(,)?
            }
        ),+ $(,)? }
    ) => {
        /// An aiding sensor of the table.
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
        pub enum AidingKind {
            $($kind),+
        }

        impl AidingKind {
            /// The table's sensors, in order.
            pub const ALL: [AidingKind; [$(stringify!($field)),+].len()] = [$(AidingKind::$kind),+];

            /// Its section of `[sensors]`.
            pub const fn section(self) -> &'static str {
                match self {
                    $(AidingKind::$kind => stringify!($field)),+
                }
            }
        }

        /// `[sensors]`: the suite that flies and every sensor's settings.
        #[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Default)]
        #[serde(deny_unknown_fields, default)]
        pub struct SensorsConfig {
            pub suite: SensorSuite,
            pub imu: ImuConfig,
            $(pub $field: $cfg,)+
        }

        impl SensorsConfig {
            /// The settings of the aiding sensor `k`.
            pub fn sensor(&self, k: AidingKind) -> &dyn AidingSensor {
                match k {
                    $(AidingKind::$kind => &self.$field),+
                }
            }
        }

        /// `sensors.suite`: which sensors fly.
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
        #[serde(rename_all = "kebab-case")]
        #[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
        pub enum SensorSuite {
            /// The paper's measurement of the whole state (C = I, `[ekf]`
            /// and `[noise]`).
            #[default]
            Paper,
            $($(#[$doc])* $suite),+
        }

        impl SensorSuite {
            /// Every suite, the paper's first.
            pub const ALL: [SensorSuite; 1 + [$($name),+].len()] =
                [SensorSuite::Paper, $(SensorSuite::$suite),+];
            /// Their names, in the same order.
            pub const NAMES: [&'static str; 1 + [$($name),+].len()] = ["paper", $($name),+];

            /// `sensors.suite`'s value (and `--sensors`').
            pub const fn name(self) -> &'static str {
                match self {
                    SensorSuite::Paper => "paper",
                    $(SensorSuite::$suite => $name),+
                }
            }

            pub fn from_name(name: &str) -> Option<Self> {
                Self::ALL.into_iter().find(|s| s.name() == name)
            }

            /// The aiding sensors it flies, besides its IMU (the paper's
            /// suite has neither).
            pub const fn sensors(self) -> &'static [AidingKind] {
                match self {
                    SensorSuite::Paper => &[],
                    $(SensorSuite::$suite => &[$(AidingKind::$flies),*]),+
                }
            }

            /// What it is, in a sentence ("an IMU and motion capture").
            pub const fn described(self) -> &'static str {
                match self {
                    SensorSuite::Paper => "the full-state measurement",
                    $(SensorSuite::$suite => $described),+
                }
            }

            pub fn flies(self, k: AidingKind) -> bool {
                self.sensors().contains(&k)
            }

            /// The suites that fly `k`, quoted, joined with "or".
            pub fn flying(k: AidingKind) -> String {
                let names: Vec<String> = Self::ALL
                    .iter()
                    .filter(|s| s.flies(k))
                    .map(|s| format!("\"{}\"", s.name()))
                    .collect();
                names.join(" or ")
            }
        }
    };
}

/// The standard sensors and suites, followed by `$extra` ones.
macro_rules! standard_sensors {
    ($($sensor:ident: $field:ident: $cfg:ty,)* ; $($suite:tt)*) => {
        sensor_table! {
            sensors {
                Mocap: mocap: super::mocap::MocapConfig,
                Gps: gps: super::gps::GpsConfig,
                Baro: baro: super::baro::BaroConfig,
                Mag: mag: super::mag::MagConfig,
                $($sensor: $field: $cfg,)*
            }
            suites {
                /// IMU and motion capture (position and attitude): the lab.
                Mocap {
                    name: "mocap",
                    sensors: [Mocap],
                    described: "an IMU and motion capture",
                },
                /// IMU, GPS (position and velocity), barometer and
                /// magnetometer: outdoors.
                Gps {
                    name: "gps",
                    sensors: [Gps, Baro, Mag],
                    described: "an IMU, GPS, barometer and magnetometer",
                },
                $($suite)*
            }
        }
    };
}

#[cfg(not(feature = "example-sensor"))]
standard_sensors! {;}

// With the `example-sensor` feature: one more sensor, a downward range
// finder (sensors/range.rs), and a suite that flies it in the barometer's
// place, to show that one file and two entries make a sensor of every
// command and binding.
#[cfg(feature = "example-sensor")]
standard_sensors! {
    Range: range: super::range::RangeConfig,
    ;
    /// IMU, GPS, a downward range finder and magnetometer.
    GpsRange {
        name: "gps-range",
        sensors: [Gps, Range, Mag],
        described: "an IMU, GPS, range finder and magnetometer",
    },
}
