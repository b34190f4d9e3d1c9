//! What a configuration flies, as every output names it: the airframe,
//! the plant, the sensors, the estimator and the gains (the preset and the
//! seed are the command's, and each heading adds them).

use super::Config;
use serde::{Deserialize, Serialize};

/// The world a run flies in (the metadata of its JSON, the headings of
/// its tables and figures).
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct World {
    pub airframe: String,
    pub plant: String,
    pub sensors: String,
    pub estimator: String,
    /// "paper" or the tuned gains' file (configs/<airframe>/tuned.toml).
    pub gains: String,
}

impl Config {
    /// The world this configuration flies.
    pub fn world(&self) -> World {
        World {
            airframe: self.vehicle.airframe.name().to_string(),
            plant: self.plant.model.name().to_string(),
            sensors: self.sensors.suite.name().to_string(),
            estimator: self.estimator.kind.entry().label.to_string(),
            gains: self.gains_name().to_string(),
        }
    }
}

impl World {
    /// Everything but the gains: "airframe crazyflie, rigid-body plant, gps
    /// sensors, IMU EKF" (what a leaderboard's paper and tuned entries
    /// share).
    pub fn vehicle(&self) -> String {
        format!(
            "airframe {}, {} plant, {} sensors, {}",
            self.airframe, self.plant, self.sensors, self.estimator
        )
    }
}

impl std::fmt::Display for World {
    /// "airframe crazyflie, rigid-body plant, gps sensors, IMU EKF, tuned
    /// gains (configs/crazyflie/tuned.toml)".
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}, ", self.vehicle())?;
        match self.gains.as_str() {
            "paper" => write!(f, "paper gains"),
            file => write!(f, "tuned gains ({file})"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_real_airframe_names_its_tuned_gains() {
        let paper = Config::default().world();
        assert_eq!(
            paper.to_string(),
            "airframe paper, paper plant, paper sensors, paper EKF, paper gains"
        );
        let cf = Config::default()
            .overlay_toml(
                "[vehicle]\nairframe = \"crazyflie\"\n[plant]\nmodel = \"rigid-body\"\n",
                "f",
            )
            .unwrap();
        assert_eq!(
            cf.world().to_string(),
            "airframe crazyflie, rigid-body plant, paper sensors, paper EKF, tuned gains (configs/crazyflie/tuned.toml)"
        );
        let published = cf.overlay_toml("gains = \"paper\"\n", "f").unwrap();
        assert_eq!(published.world().gains, "paper");
    }
}
