//! `[sensors]` and `[estimator]`: the sensors a flight carries and the
//! estimator that reads them. Defaults and their sources are in
//! docs/sensors.md.

use super::SensorsConfig;
use serde::{Deserialize, Serialize};

/// The most IMU samples the estimator buffers (`hsmc_core::ins::Ins`'s
/// default): the horizon times the IMU rate stays below it.
pub const IMU_BUFFER: usize = 256;

/// `estimator.kind`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum EstimatorKind {
    /// The paper's 12-state EKF on the C = I measurement (`[ekf]`).
    #[default]
    Paper,
    /// The error-state EKF predicted with the IMU (`hsmc_core::ins`).
    Imu,
}

/// One estimator of the table: what the configuration's checks, the
/// outputs and the front ends ask of it. Its filter is built in
/// `sim/estimation.rs`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct EstimatorEntry {
    pub kind: EstimatorKind,
    /// The name `estimator.kind` and `--estimator` take.
    pub name: &'static str,
    /// The name an output's world gives it.
    pub label: &'static str,
    /// Whether it reads the onboard sensors (the rigid body's IMU and the
    /// suite's aiding sensors) rather than the paper's C = I measurement
    /// of the whole state.
    pub onboard: bool,
}

/// The estimator table, in the order of [`EstimatorKind`]'s variants.
pub const ESTIMATORS: [EstimatorEntry; 2] = [
    EstimatorEntry {
        kind: EstimatorKind::Paper,
        name: "paper",
        label: "paper EKF",
        onboard: false,
    },
    EstimatorEntry {
        kind: EstimatorKind::Imu,
        name: "imu",
        label: "IMU EKF",
        onboard: true,
    },
];

impl EstimatorKind {
    /// Its entry of [`ESTIMATORS`].
    pub fn entry(self) -> &'static EstimatorEntry {
        &ESTIMATORS[self as usize]
    }
    pub fn name(self) -> &'static str {
        self.entry().name
    }
    /// The estimator named `name` ([`Self::name`]).
    pub fn from_name(name: &str) -> Option<Self> {
        ESTIMATORS.iter().find(|e| e.name == name).map(|e| e.kind)
    }
    /// Every estimator's name, comma-separated (for an error message).
    pub fn names() -> String {
        let names: Vec<&str> = ESTIMATORS.iter().map(|e| e.name).collect();
        names.join(", ")
    }
    /// Whether it reads the onboard sensors ([`EstimatorEntry::onboard`]).
    pub fn onboard(self) -> bool {
        self.entry().onboard
    }
    /// The estimator that reads `suite`: the paper's suite is the paper's
    /// measurement, the others are onboard sensors (the first onboard
    /// estimator of the table).
    pub fn for_suite(suite: super::SensorSuite) -> Self {
        let onboard = suite != super::SensorSuite::Paper;
        let first = ESTIMATORS.iter().find(|e| e.onboard == onboard);
        first.map_or(Self::default(), |e| e.kind)
    }
}

impl SensorsConfig {
    pub fn is_default(&self) -> bool {
        *self == Self::default()
    }

    /// The longest delay of the suite's aiding sensors (s).
    pub fn longest_delay(&self) -> f64 {
        let each = self
            .suite
            .sensors()
            .iter()
            .map(|k| self.sensor(*k).schedule().1);
        each.fold(0.0, f64::max)
    }

    /// The measurements per second of the suite's aiding sensors together.
    pub fn aiding_rate(&self) -> f64 {
        let each = self
            .suite
            .sensors()
            .iter()
            .map(|k| self.sensor(*k).schedule().0);
        each.fold(0.0, |a, r| a + r)
    }
}

/// `[sensors.imu]`. Densities: the white noise's σ per sample is
/// density·√rate; the bias walks by density·√dt per sample.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ImuConfig {
    /// Sample rate (Hz), a whole multiple of the control rate.
    pub rate: f64,
    /// Gyro white-noise density (rad/s/√Hz).
    pub gyro_noise: f64,
    /// Accelerometer white-noise density (m/s²/√Hz).
    pub accel_noise: f64,
    /// Gyro bias random-walk density (rad/s/√s).
    pub gyro_bias_walk: f64,
    /// Accelerometer bias random-walk density (m/s²/√s).
    pub accel_bias_walk: f64,
    /// σ of the bias drawn at power-on, per axis (rad/s, m/s²).
    pub gyro_turn_on: f64,
    pub accel_turn_on: f64,
    /// Full-scale range (rad/s, m/s²; 0: none).
    pub gyro_range: f64,
    pub accel_range: f64,
    /// Quantisation step (rad/s, m/s²; 0: none).
    pub gyro_lsb: f64,
    pub accel_lsb: f64,
    /// Position of the IMU in the body frame from the centre of mass (m).
    pub lever_arm: [f64; 3],
}

impl Default for ImuConfig {
    fn default() -> Self {
        Self {
            rate: 500.0,
            gyro_noise: 1.5e-3,
            accel_noise: 3.5e-2,
            gyro_bias_walk: 1e-4,
            accel_bias_walk: 3e-4,
            gyro_turn_on: 0.01,
            accel_turn_on: 0.05,
            gyro_range: 34.9,
            accel_range: 156.9,
            gyro_lsb: 0.0,
            accel_lsb: 0.0,
            lever_arm: [0.0; 3],
        }
    }
}

/// `[estimator]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EstimatorConfig {
    pub kind: EstimatorKind,
    /// Fuse late measurements at the time they were taken (the delayed
    /// horizon); false fuses each as if taken when it arrives.
    pub delayed_fusion: bool,
    /// The covariance prediction period (s): the IMU's samples are combined
    /// over it, as PX4 EKF2 does over `EKF2_PREDICT_US` (10 ms); the output
    /// follows every sample. 0 predicts with each sample.
    pub predict_period: f64,
    /// Innovation gates (σ).
    pub gates: GatesConfig,
    /// σ of the constant-position pseudo-measurement (m) once no position
    /// has been fused for `no_aid_timeout` s (0: off).
    pub no_aid_noise: f64,
    pub no_aid_timeout: f64,
    /// Initial σ of position (m), velocity (m/s) and attitude (rad); the
    /// biases start at the IMU's turn-on σ.
    pub initial_sigma: [f64; 3],
    /// The IMU noise the filter assumes, as `[sensors.imu]`'s densities
    /// (gyro, accelerometer, gyro bias walk, accelerometer bias walk);
    /// absent: the IMU's own.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub imu_noise: Option<[f64; 4]>,
    /// The magnetometer corrects the yaw only (PX4's heading fusion);
    /// false fuses its heading with the exact row, tilt included.
    pub mag_heading_only: bool,
}

impl Default for EstimatorConfig {
    fn default() -> Self {
        Self {
            kind: EstimatorKind::Paper,
            delayed_fusion: true,
            predict_period: 0.01,
            gates: GatesConfig::default(),
            no_aid_noise: 10.0,
            no_aid_timeout: 1.0,
            initial_sigma: [0.1, 0.1, 0.05],
            imu_noise: None,
            mag_heading_only: false,
        }
    }
}

impl EstimatorConfig {
    pub fn is_default(&self) -> bool {
        *self == Self::default()
    }
}

/// `[estimator.gates]`, in σ.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GatesConfig {
    pub position: f64,
    pub velocity: f64,
    pub attitude: f64,
    pub height: f64,
    pub heading: f64,
}

impl Default for GatesConfig {
    fn default() -> Self {
        Self {
            position: 5.0,
            velocity: 5.0,
            attitude: 5.0,
            height: 5.0,
            heading: 3.0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sensors::SensorSuite;

    #[test]
    fn each_estimator_finds_its_own_entry_and_name() {
        for (i, e) in ESTIMATORS.iter().enumerate() {
            assert_eq!(e.kind as usize, i, "{}: out of the variants' order", e.name);
            assert_eq!(e.kind.entry(), e);
            assert_eq!(EstimatorKind::from_name(e.name), Some(e.kind));
            // The serialised name is the table's.
            let toml = toml::to_string(&EstimatorConfig {
                kind: e.kind,
                ..EstimatorConfig::default()
            })
            .unwrap();
            assert!(toml.contains(&format!("kind = \"{}\"", e.name)), "{toml}");
        }
        assert_eq!(EstimatorKind::from_name("ekf2"), None);
        assert_eq!(EstimatorKind::names(), "paper, imu");
        assert_eq!(
            EstimatorKind::for_suite(SensorSuite::Paper),
            EstimatorKind::Paper
        );
        for s in &SensorSuite::ALL[1..] {
            assert_eq!(EstimatorKind::for_suite(*s), EstimatorKind::Imu);
        }
    }
}
