//! `[replay]`: the settings of a replay, EKF2's defaults, and the file
//! that carries them.

use crate::error::ConfigError;
use serde::{Deserialize, Serialize};

/// `[replay]`: how the stream is fused. The defaults are EKF2's library
/// defaults (`EKF/common.h` of PX4-ECL, `struct parameters`), which its
/// replay tests run with unless they set otherwise; its sensor simulator
/// (`test/sensor_simulator/gps.cpp`) reports each fix with eph 0.5 m and
/// sacc 0.2 m/s, below those minimum noises, so the noises are EKF2's.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ReplaySettings {
    /// How late a GPS fix is (s): `gps_delay_ms` 110.
    pub gps_delay: f64,
    /// σ of a fix's horizontal position (m): `gps_pos_noise` 0.5.
    pub gps_position_noise: f64,
    /// σ of each velocity axis (m/s): `gps_vel_noise` 0.5.
    pub gps_velocity_noise: f64,
    /// How long the fixes must be good before the first is fused (s):
    /// `_min_gps_health_time_us` 10 s of `EKF/ekf.h`.
    pub gps_health_time: f64,
    /// σ of the barometric height (m): `baro_noise` 2.
    pub baro_noise: f64,
    /// σ of the magnetometer heading (rad): `mag_heading_noise` 0.3.
    pub heading_noise: f64,
    /// Innovation gates (σ): `gps_pos_innov_gate` 5, `gps_vel_innov_gate`
    /// 5, `baro_innov_gate` 5, `heading_innov_gate` 2.6.
    pub gates: ReplayGates,
    /// σ of the position held on the ground before the GPS is fused (m):
    /// EKF2 fuses its last position with σ 0.1 m every 0.2 s at rest
    /// (`controlFakePosFusion` of `EKF/control.cpp`), 10 m in the air.
    pub rest_position_noise: f64,
    pub air_position_noise: f64,
    /// The magnetic declination (degrees east of north). EKF2 looks it up
    /// in its table at its origin (`geo_lookup`); a replay takes it from
    /// here, else from EKF2's earth field in the reference, else 0.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub declination_deg: Option<f64>,
    /// How long the accelerometer and magnetometer are averaged to level
    /// the estimate before it starts (s).
    pub align: f64,
    /// Which of a GPS line's second and third values is the latitude.
    pub gps_columns: GpsColumns,
    /// The IMU noise the filter assumes, as densities (gyro rad/√s,
    /// accelerometer m/s/√s, gyro bias rad/s/√s, accelerometer bias
    /// m/s²/√s); absent: EKF2's ([`super::ins_config`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub imu_noise: Option<[f64; 4]>,
    /// The shortest time between two fused barometer or magnetometer
    /// samples (s): what comes in between is averaged into the next, and a
    /// fix closer to the last is dropped, as EKF2's interface does
    /// (`_min_obs_interval_us` of `EKF/estimator_interface.cpp`: its 110 ms
    /// horizon over its observation buffer's length less one, 6 − 1 with
    /// `sensor_interval_min_ms` 20). 0 fuses every sample.
    pub obs_interval: f64,
    /// Hand the samples to the estimator as EKF2's replay tests hand them
    /// to EKF2 ([`super::stream::as_simulator_sends`]: resampled at the sensor
    /// simulator's rates, stamped when sent) instead of each line once at
    /// its own time.
    pub as_simulator_sends: bool,
}

/// The order of a GPS line's position fields.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum GpsColumns {
    /// Altitude, longitude, latitude: as `convertULogToSensorData.py`
    /// writes them (`getGpsData`).
    AltLonLat,
    /// Altitude, latitude, longitude: as EKF2's sensor simulator reads
    /// them back (`setSingleReplaySample` of `sensor_simulator.cpp` sets
    /// the latitude from the second value), so that EKF2's own replay
    /// tests fuse every fix with its latitude and longitude exchanged.
    AltLatLon,
}

impl GpsColumns {
    /// The latitude and longitude of a line read as written (`lat`, `lon`).
    pub fn lat_lon(self, lat: f64, lon: f64) -> (f64, f64) {
        match self {
            GpsColumns::AltLonLat => (lat, lon),
            GpsColumns::AltLatLon => (lon, lat),
        }
    }
}

/// `[replay.gates]`, in σ.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ReplayGates {
    pub position: f64,
    pub velocity: f64,
    pub height: f64,
    pub heading: f64,
}

impl Default for ReplayGates {
    fn default() -> Self {
        Self {
            position: 5.0,
            velocity: 5.0,
            height: 5.0,
            heading: 2.6,
        }
    }
}

impl Default for ReplaySettings {
    fn default() -> Self {
        Self {
            gps_delay: 0.11,
            gps_position_noise: 0.5,
            gps_velocity_noise: 0.5,
            gps_health_time: 10.0,
            baro_noise: 2.0,
            heading_noise: 0.3,
            gates: ReplayGates::default(),
            rest_position_noise: 0.1,
            air_position_noise: 10.0,
            declination_deg: None,
            align: 0.1,
            gps_columns: GpsColumns::AltLonLat,
            as_simulator_sends: false,
            obs_interval: 0.022,
            imu_noise: None,
        }
    }
}

/// The file a `--config` of `hsmc estimate --replay` is: `[replay]` only.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReplayFile {
    #[serde(default)]
    pub replay: ReplaySettings,
}

impl ReplaySettings {
    /// The `[replay]` table of the TOML file `path`, checked: an error names
    /// the file, and the line or the field.
    pub fn from_file(path: &std::path::Path) -> Result<Self, ConfigError> {
        let (name, text) = crate::config::read_config_text(path)?;
        let file: ReplayFile =
            toml::from_str(&text).map_err(|e| crate::config::parse_error(&e, &text, &name))?;
        file.replay.validate().map_err(|e| ConfigError::Parse {
            file: name.clone(),
            msg: e.to_string(),
        })?;
        Ok(file.replay)
    }

    /// Each setting is a finite number in its range, named as the file
    /// names it.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let g = &self.gates;
        let positive = [
            ("gps_position_noise", self.gps_position_noise),
            ("gps_velocity_noise", self.gps_velocity_noise),
            ("baro_noise", self.baro_noise),
            ("heading_noise", self.heading_noise),
            ("rest_position_noise", self.rest_position_noise),
            ("air_position_noise", self.air_position_noise),
            ("gates.position", g.position),
            ("gates.velocity", g.velocity),
            ("gates.height", g.height),
            ("gates.heading", g.heading),
        ];
        for (name, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(bad(name, format!("must be a finite number > 0 (got {v})")));
            }
        }
        let at_least_zero = [
            ("gps_delay", self.gps_delay, 1.0),
            ("gps_health_time", self.gps_health_time, 3600.0),
            ("align", self.align, 60.0),
            ("obs_interval", self.obs_interval, 1.0),
        ];
        for (name, v, max) in at_least_zero {
            if !(v.is_finite() && (0.0..=max).contains(&v)) {
                return Err(bad(name, format!("must be in [0, {max}] s (got {v})")));
            }
        }
        for (i, v) in self.imu_noise.iter().flatten().enumerate() {
            if !(v.is_finite() && *v > 0.0) {
                return Err(bad(
                    &format!("imu_noise[{i}]"),
                    format!("must be a finite number > 0 (got {v})"),
                ));
            }
        }
        if let Some(d) = self.declination_deg {
            if !(d.is_finite() && d.abs() <= 180.0) {
                return Err(bad(
                    "declination_deg",
                    format!("must be in [-180, 180] degrees (got {d})"),
                ));
            }
        }
        Ok(())
    }
}

fn bad(name: &str, why: String) -> ConfigError {
    crate::error::invalid(&format!("replay.{name}"), why)
}
