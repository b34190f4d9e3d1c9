//! The onboard estimator stage (`[estimator] kind = "imu"`): per lane, the
//! IMU and the suite's aiding sensors read the rigid body's motion at the
//! IMU rate, and the IMU EKF (`hsmc_core::ins`) turns them into the
//! 12-state estimate the controller takes. It runs in f64 per lane at
//! every lane width, so lanes equal scalar runs.

use crate::config::Config;
use crate::faults::FaultConfig;
use crate::sensors::{AidingSensors, Imu, ImuFaultState, Truth};
use hsmc_core::estimator::UpdateStatus;
use hsmc_core::ins::filter::ProcessNoise;
use hsmc_core::ins::{Gates, Ins, InsConfig, Nav, NisSum};
use hsmc_core::State;

/// The estimator settings `cfg` gives: the IMU noise it flies with, the
/// gates, and the horizon of the suite's longest delay (0 without delayed
/// fusion: each measurement is then fused as it arrives).
pub fn ins_config(cfg: &Config) -> InsConfig {
    let s = &cfg.sensors;
    let e = &cfg.estimator;
    let g = &e.gates;
    let gates = Gates {
        position: g.position,
        velocity: g.velocity,
        attitude: g.attitude,
        height: g.height,
        heading: g.heading,
        // The pseudo-measurement stands for a position.
        fake_position: g.position,
    };
    let has_position = s.suite != crate::sensors::SensorSuite::Paper;
    InsConfig {
        noise: {
            let i = &s.imu;
            let [gyro, accel, gyro_bias, accel_bias] = e.imu_noise.unwrap_or([
                i.gyro_noise,
                i.accel_noise,
                i.gyro_bias_walk,
                i.accel_bias_walk,
            ]);
            ProcessNoise {
                gyro,
                accel,
                gyro_bias,
                accel_bias,
            }
        },
        initial_sigma: [
            e.initial_sigma[0],
            e.initial_sigma[1],
            e.initial_sigma[2],
            s.imu.gyro_turn_on,
            s.imu.accel_turn_on,
        ],
        gravity: cfg.vehicle.gravity,
        horizon: if e.delayed_fusion {
            s.longest_delay()
        } else {
            0.0
        },
        predict_period: e.predict_period,
        gates,
        no_aid_sigma: if has_position { e.no_aid_noise } else { 0.0 },
        no_aid_timeout: e.no_aid_timeout,
        declination: s.mag.declination(),
        mag_heading_only: e.mag_heading_only,
        imu: hsmc_core::ins::ImuLimits {
            gyro_range: s.imu.gyro_range,
            accel_range: s.imu.accel_range,
            period: 1.0 / s.imu.rate,
        },
    }
}

/// One lane's sensors and estimator.
pub struct Onboard {
    pub ins: Ins,
    pub imu: Imu,
    pub aiding: AidingSensors,
    /// ν²/S summed over every component fused since the start.
    pub nis_total: NisSum,
    /// The faults of the IMU and the aiding sensors.
    faults: Vec<FaultConfig>,
    imu_dt: f64,
    fused: u64,
    rejected: u64,
}

/// What a period of the onboard estimator gave.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OnboardReport {
    pub estimate: State,
    /// Mean ν²/S of the period's fused components (0 if none).
    pub nis: f64,
    pub status: UpdateStatus,
}

impl Onboard {
    /// The sensors of flight `seed`, the estimate starting at `x0_hat`.
    pub fn new(cfg: &Config, seed: u64, x0_hat: &State) -> Self {
        Self {
            ins: Ins::new(ins_config(cfg), Nav::from_euler(x0_hat), 0.0),
            imu: Imu::new(&cfg.sensors.imu, seed),
            aiding: AidingSensors::new(&cfg.sensors, cfg.estimator.delayed_fusion, seed),
            nis_total: NisSum::default(),
            faults: cfg
                .faults
                .iter()
                .filter(|f| crate::faults::is_onboard(f.kind()))
                .cloned()
                .collect(),
            imu_dt: 1.0 / cfg.sensors.imu.rate,
            fused: 0,
            rejected: 0,
        }
    }

    /// Reads the period's true motion `truth` (sample by sample) and
    /// returns the estimate at its end.
    pub fn period(&mut self, truth: &[Truth]) -> OnboardReport {
        let dt = self.imu_dt;
        for x in truth {
            let f = ImuFaultState::at(&self.faults, x.t);
            let m = self.imu.sample_faulty(x, &f);
            // Refusals are counted in the estimator's statistics.
            let _ = self.ins.push_imu(&m);
            self.aiding.observe_faulty(x, dt, &f);
            let mut arrived = [None; 8];
            let mut n = 0;
            while let Some(a) = self.aiding.arrived(x.t) {
                if n == arrived.len() {
                    self.ins.push_aidings(arrived.iter().flatten());
                    n = 0;
                }
                arrived[n] = Some(a);
                n += 1;
            }
            self.ins.push_aidings(arrived[..n].iter().flatten());
        }
        let nis = self.ins.take_nis();
        self.nis_total.sum += nis.sum;
        self.nis_total.count += nis.count;
        let st = self.ins.stats();
        let fused: u64 = st.fused.iter().sum();
        let rejected: u64 = st.rejected.iter().sum();
        let status = if rejected > self.rejected {
            UpdateStatus::Rejected
        } else if fused > self.fused {
            UpdateStatus::Updated
        } else {
            UpdateStatus::Predicted
        };
        (self.fused, self.rejected) = (fused, rejected);
        OnboardReport {
            estimate: self.ins.estimate(),
            nis: if nis.count > 0 {
                nis.sum / nis.count as f64
            } else {
                0.0
            },
            status,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use hsmc_core::ins::filter::block;

    /// Every setting of `[estimator]` and `[sensors]` the estimator takes,
    /// each given a value of its own, lands in its own field of the
    /// estimator's settings (and the initial covariance), through the TOML
    /// a user writes.
    #[test]
    fn each_setting_feeds_its_own_estimator_quantity() {
        let text = r#"
[plant]
model = "rigid-body"
[estimator]
kind = "imu"
delayed_fusion = true
predict_period = 0.004
no_aid_noise = 7.5
no_aid_timeout = 2.5
initial_sigma = [0.31, 0.27, 0.043]
mag_heading_only = true
[estimator.gates]
position = 4.1
velocity = 4.2
attitude = 4.3
height = 4.4
heading = 2.9
[sensors]
suite = "gps"
[sensors.imu]
rate = 400.0
gyro_noise = 1.1e-3
accel_noise = 2.2e-2
gyro_bias_walk = 3.3e-5
accel_bias_walk = 4.4e-4
gyro_turn_on = 0.017
accel_turn_on = 0.061
gyro_range = 30.5
accel_range = 150.5
[sensors.gps]
delay = 0.13
[sensors.baro]
delay = 0.05
[sensors.mag]
delay = 0.07
field = [0.2, 0.1, -0.4]
"#;
        let cfg = Config::from_toml_str(text, "test.toml").unwrap();
        let c = ins_config(&cfg);
        let n = c.noise;
        assert_eq!(
            [n.gyro, n.accel, n.gyro_bias, n.accel_bias],
            [1.1e-3, 2.2e-2, 3.3e-5, 4.4e-4]
        );
        assert_eq!(c.initial_sigma, [0.31, 0.27, 0.043, 0.017, 0.061]);
        assert_eq!(c.gravity, cfg.vehicle.gravity);
        // The longest of the GPS, barometer and magnetometer delays.
        assert_eq!(c.horizon, 0.13);
        assert_eq!(c.predict_period, 0.004);
        let gates = Gates {
            position: 4.1,
            velocity: 4.2,
            attitude: 4.3,
            height: 4.4,
            heading: 2.9,
            fake_position: 4.1,
        };
        assert_eq!(c.gates, gates);
        assert_eq!((c.no_aid_sigma, c.no_aid_timeout), (7.5, 2.5));
        assert_eq!(c.declination, 0.1f64.atan2(0.2));
        assert!(c.mag_heading_only);
        let l = c.imu;
        assert_eq!(
            [l.gyro_range, l.accel_range, l.period],
            [30.5, 150.5, 1.0 / 400.0]
        );

        // The filter's own IMU noise overrides the sensor's.
        let own = text.replace(
            "kind = \"imu\"",
            "kind = \"imu\"\nimu_noise = [5e-3, 6e-2, 7e-5, 8e-4]",
        );
        let mut cfg2 = Config::from_toml_str(&own, "test.toml").unwrap();
        let n = ins_config(&cfg2).noise;
        assert_eq!(
            [n.gyro, n.accel, n.gyro_bias, n.accel_bias],
            [5e-3, 6e-2, 7e-5, 8e-4]
        );
        // Without delayed fusion there is no horizon; the barometer's or
        // the magnetometer's delay, when longest, sets it.
        cfg2.estimator.delayed_fusion = false;
        assert_eq!(ins_config(&cfg2).horizon, 0.0);
        cfg2.estimator.delayed_fusion = true;
        cfg2.sensors.gps.delay = 0.01;
        assert_eq!(ins_config(&cfg2).horizon, 0.07);
        cfg2.sensors.baro.delay = 0.09;
        assert_eq!(ins_config(&cfg2).horizon, 0.09);
        // Motion capture: its delay; the paper suite: no pseudo-measurement.
        cfg2.sensors.suite = crate::sensors::SensorSuite::Mocap;
        cfg2.sensors.mocap.delay = 0.025;
        assert_eq!(ins_config(&cfg2).horizon, 0.025);
        assert_eq!(ins_config(&cfg2).no_aid_sigma, 7.5);
        cfg2.sensors.suite = crate::sensors::SensorSuite::Paper;
        assert_eq!(ins_config(&cfg2).no_aid_sigma, 0.0);

        // The initial covariance: σ² of position, velocity, attitude and
        // the two biases on its diagonal, nothing off it.
        let onboard = Onboard::new(&cfg, 3, &State::zeros());
        let (_, p, _) = onboard.ins.delayed();
        let sig = [0.31, 0.27, 0.043, 0.017, 0.061];
        for (b, at) in [block::P, block::V, block::TH, block::BG, block::BA]
            .into_iter()
            .enumerate()
        {
            for i in 0..3 {
                assert_eq!(p[(at + i, at + i)], sig[b] * sig[b], "block {b}, axis {i}");
            }
        }
        assert_eq!(p.iter().filter(|v| **v != 0.0).count(), 15);
        assert_eq!(onboard.imu_dt, 1.0 / 400.0);
    }
}
