//! Range checks of `[sensors]` and `[estimator]`.

use super::{finite, invalid, non_negative, positive, ConfigError};
use crate::sensors::{
    AidingKind, EstimatorConfig, EstimatorKind, SensorSuite, SensorsConfig, IMU_BUFFER,
};

impl SensorsConfig {
    /// Checks the sensors and the estimator `e` for a control period `ts`
    /// on a plant that is (`rigid`) or is not the rigid body.
    pub fn validate(&self, e: &EstimatorConfig, ts: f64, rigid: bool) -> Result<(), ConfigError> {
        let (name, onboard) = (e.kind.name(), e.kind.onboard());
        match (self.suite, onboard) {
            (SensorSuite::Paper, false) => return Ok(()),
            (SensorSuite::Paper, true) => {
                return Err(invalid(
                    "estimator.kind",
                    format!("\"{name}\" needs sensors.suite = \"mocap\" or \"gps\" (--sensors): the paper's suite has no IMU"),
                ))
            }
            (s, false) => {
                let want = EstimatorKind::for_suite(s).name();
                return Err(invalid(
                    "sensors.suite",
                    format!("\"{}\" needs estimator.kind = \"{want}\" (--estimator {want}): the {} measures the whole state", s.name(), e.kind.entry().label),
                ))
            }
            _ => {}
        }
        if !rigid {
            return Err(invalid(
                "estimator.kind",
                format!("\"{name}\" needs plant.model = \"rigid-body\" (--plant rigid-body): the IMU reads the rigid body's specific force"),
            ));
        }
        let i = &self.imu;
        positive("sensors.imu.rate", i.rate)?;
        let per_period = i.rate * ts;
        if per_period < 0.999 || (per_period - per_period.round()).abs() > 1e-6 {
            return Err(invalid(
                "sensors.imu.rate",
                format!("must be a whole multiple of the control rate 1/simulation.ts = {} Hz (got {} Hz)", 1.0 / ts, i.rate),
            ));
        }
        for (name, v) in [
            ("sensors.imu.gyro_noise", i.gyro_noise),
            ("sensors.imu.accel_noise", i.accel_noise),
            ("sensors.imu.gyro_bias_walk", i.gyro_bias_walk),
            ("sensors.imu.accel_bias_walk", i.accel_bias_walk),
            ("sensors.imu.gyro_turn_on", i.gyro_turn_on),
            ("sensors.imu.accel_turn_on", i.accel_turn_on),
            ("sensors.imu.gyro_range", i.gyro_range),
            ("sensors.imu.accel_range", i.accel_range),
            ("sensors.imu.gyro_lsb", i.gyro_lsb),
            ("sensors.imu.accel_lsb", i.accel_lsb),
        ] {
            non_negative(name, v)?;
        }
        for (k, v) in i.lever_arm.iter().enumerate() {
            finite(&format!("sensors.imu.lever_arm[{k}]"), *v)?;
        }
        for k in AidingKind::ALL {
            let section = format!("sensors.{}", k.section());
            let sensor = self.sensor(k);
            sensor.validate(&section, self.suite.flies(k))?;
            let (rate, _) = sensor.schedule();
            // An aiding sensor faster than the IMU has nothing to be fused
            // between (the estimator predicts once per IMU sample); a
            // slower one is the rule.
            if rate > i.rate {
                return Err(invalid(
                    &format!("{section}.rate"),
                    format!("{rate} Hz is faster than sensors.imu.rate = {} Hz: an aiding sensor may be at most as fast as the IMU", i.rate),
                ));
            }
        }
        non_negative("estimator.no_aid_noise", e.no_aid_noise)?;
        non_negative("estimator.predict_period", e.predict_period)?;
        for (name, v) in [
            ("estimator.no_aid_timeout", e.no_aid_timeout),
            ("estimator.gates.position", e.gates.position),
            ("estimator.gates.velocity", e.gates.velocity),
            ("estimator.gates.attitude", e.gates.attitude),
            ("estimator.gates.height", e.gates.height),
            ("estimator.gates.heading", e.gates.heading),
        ] {
            positive(name, v)?;
        }
        for (k, v) in e.imu_noise.iter().flatten().enumerate() {
            non_negative(&format!("estimator.imu_noise[{k}]"), *v)?;
        }
        for (k, v) in e.initial_sigma.iter().enumerate() {
            positive(&format!("estimator.initial_sigma[{k}]"), *v)?;
        }
        let combined = e.predict_period * i.rate;
        if combined > hsmc_core::ins::downsample::MAX_COMBINED as f64 {
            return Err(invalid(
                "estimator.predict_period",
                format!("{} s at sensors.imu.rate = {} Hz combines {combined:.0} IMU samples; at most {}", e.predict_period, i.rate, hsmc_core::ins::downsample::MAX_COMBINED),
            ));
        }
        let samples = self.longest_delay() * i.rate;
        if e.delayed_fusion && samples >= (IMU_BUFFER - 1) as f64 {
            return Err(invalid(
                "sensors",
                format!("the longest delay ({} s) at sensors.imu.rate = {} Hz is {samples:.0} IMU samples; the estimator buffers {}", self.longest_delay(), i.rate, IMU_BUFFER - 1),
            ));
        }
        Ok(())
    }
}

/// Each fault acts on the sensors the flight has: the paper's measurement
/// faults on the C = I measurement, the IMU EKF's on its IMU, GPS or
/// motion capture.
pub(super) fn faults_match_sensors(cfg: &super::Config) -> Result<(), ConfigError> {
    use crate::faults::{is_onboard, is_sensor, FaultKind};
    let imu = cfg.estimator.kind.onboard();
    for (i, f) in cfg.faults.iter().enumerate() {
        let k = f.kind();
        let field = format!("faults[{i}]");
        let needs = match k {
            FaultKind::GpsGlitch => Some(AidingKind::Gps),
            FaultKind::MocapDropout => Some(AidingKind::Mocap),
            _ => None,
        };
        if is_sensor(k) && imu {
            return Err(invalid(
                &field,
                format!("a {} fault acts on the paper's measurement (sensors.suite = \"paper\"); the IMU EKF's sensors take gyro_bias, accel_saturation, gps_glitch and mocap_dropout", k.name()),
            ));
        }
        if is_onboard(k) && !imu {
            return Err(invalid(
                &field,
                format!(
                    "a {} fault needs the IMU EKF's sensors (--sensors mocap or gps)",
                    k.name()
                ),
            ));
        }
        if let Some(s) = needs.filter(|s| !cfg.sensors.suite.flies(*s)) {
            return Err(invalid(
                &field,
                format!(
                    "a {} fault needs sensors.suite = {}",
                    k.name(),
                    SensorSuite::flying(s)
                ),
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use crate::config::Config;

    fn gps(extra: &str) -> Result<Config, crate::config::ConfigError> {
        let text = format!(
            "[vehicle]\nairframe = \"hummingbird\"\n[plant]\nmodel = \"rigid-body\"\n\
             [sensors]\nsuite = \"gps\"\n[estimator]\nkind = \"imu\"\n{extra}"
        );
        Config::default().overlay_toml(&text, "t.toml")
    }

    /// Rates no sensor has: an aiding sensor faster than the IMU, a rate
    /// that stalls a schedule (1e300 Hz), an IMU whose samples alone pass
    /// the work cap; a magnetic field that is not a number; an exact
    /// sensor (σ = 0, which the estimator refuses).
    #[test]
    fn impossible_rates_and_fields_are_refused() {
        assert!(gps("").is_ok());
        for (extra, needle) in [
            ("[sensors.gps]\nrate = 5000.0\n", "sensors.gps.rate"),
            ("[sensors.gps]\nrate = 1e300\n", "sensors.gps.rate"),
            ("[sensors.mag]\nrate = 1e300\n", "sensors.mag.rate"),
            (
                "predict_period = 0.0\ndelayed_fusion = false\n[sensors.imu]\nrate = 1e8\n",
                "sensor samples",
            ),
            (
                "[sensors.mag]\nfield = [nan, 0.0, -0.43]\n",
                "sensors.mag.field[0]",
            ),
            (
                "[sensors.baro]\nnoise = 0.0\n",
                "sensors.baro.noise: must be > 0",
            ),
        ] {
            let e = gps(extra).unwrap_err().to_string();
            assert!(e.contains(needle), "{extra}: {e}");
        }
    }

    /// The work of a step counts the plant's sub-steps and, with the IMU
    /// estimator, each sensor's samples in one period.
    #[test]
    fn the_work_of_a_step_counts_every_sensor_sample() {
        use crate::config::validate::work_per_step;
        let paper = Config::default();
        assert_eq!(work_per_step(&paper), f64::from(paper.simulation.substeps));
        let c = gps("").unwrap();
        let s = &c.sensors;
        let want = f64::from(c.simulation.substeps)
            + (s.imu.rate + s.gps.rate + s.baro.rate + s.mag.rate) * c.simulation.ts;
        assert!(
            (work_per_step(&c) - want).abs() < 1e-9,
            "{} vs {want}",
            work_per_step(&c)
        );
        assert!(work_per_step(&c) > f64::from(c.simulation.substeps) + 5.0);
    }

    /// `[sensors]` and `[estimator]` are left out of the written TOML while
    /// they are the paper's (so a paper configuration reads as it always did
    /// and its batch digest stays), and written once anything in them differs.
    #[test]
    fn sensor_and_estimator_sections_are_written_only_when_set() {
        let plain = toml::to_string(&Config::default()).unwrap();
        assert!(
            !plain.contains("[sensors") && !plain.contains("[estimator"),
            "{plain}"
        );
        let mut cfg = Config::default();
        cfg.sensors.mag.noise = 0.02;
        let text = toml::to_string(&cfg).unwrap();
        assert!(text.contains("[sensors") && !text.contains("[estimator"));
        let mut cfg = Config::default();
        cfg.estimator.no_aid_timeout = 2.0;
        let text = toml::to_string(&cfg).unwrap();
        assert!(text.contains("[estimator") && !text.contains("[sensors"));
    }
}
