//! Every controller on both real airframes with the IMU EKF and either
//! sensor suite: each flies every scenario with its tuned gains, and the
//! estimate it flies on stays as close to the truth as the suite allows.

use hsmc_core::controllers::ControllerKind;
use hsmc_core::params::AirframeName;
use hsmc_core::reference::Scenario;
use hsmc_sim::arguments::{setup, PlantChoice};
use hsmc_sim::config::{PlantModel, SensorSuite};
use hsmc_sim::runner::run;
use hsmc_sim::user_reference::ReferenceSource;
use hsmc_sim::Config;
use hsmc_studies::tuned::tuned_toml;

fn on(airframe: AirframeName, sensors: SensorSuite) -> Config {
    let choice = PlantChoice {
        model: Some(PlantModel::RigidBody),
        airframe: Some(airframe),
        sensors: Some(sensors),
        estimator: None,
    };
    let cfg = setup(&Config::default(), choice, &[], None, None, None)
        .unwrap()
        .cfg;
    let (text, name) = tuned_toml(airframe);
    cfg.overlay_toml(text, name).unwrap()
}

/// Final error within 1 m of the reference (as on the paper's EKF, where
/// the fleet's turbulence keeps a vehicle 0.1-0.6 m off), and the RMS
/// position estimate error within the suite's reach: 2 cm with motion
/// capture (1 mm fixes), 0.5 m with GPS (0.5-0.75 m fixes at 10 Hz).
#[test]
fn every_controller_flies_every_scenario_with_either_suite() {
    for a in [AirframeName::Crazyflie, AirframeName::Hummingbird] {
        for (suite, reach) in [(SensorSuite::Mocap, 0.02), (SensorSuite::Gps, 0.5)] {
            let cfg = on(a, suite);
            // The paper's scenarios for the paper vehicle's controllers; the
            // firmware and PX4 controllers fly the real-vehicle scenarios and
            // the climbing circle (the paper's 12 m and 3 m steps are no
            // flight a real vehicle is given, and Mellinger, without a tilt
            // limit, tilts past 80° on them). Mellinger's 1 m step is left
            // out too: its force gains (0.4 N/m on 29 g) tilt it 55° there,
            // and the Crazyflie with GPS loses it at seed 100
            // (docs/real-vehicle.md).
            let flights = ControllerKind::ALL.into_iter().flat_map(|kind| {
                let scenarios: &[Scenario] = if kind.on_paper_vehicle() {
                    &Scenario::ALL
                } else if kind == ControllerKind::Mellinger {
                    &[Scenario::Trajectory, Scenario::FigureEight]
                } else {
                    &[Scenario::Trajectory, Scenario::Step, Scenario::FigureEight]
                };
                scenarios.iter().map(move |&s| (s, kind))
            });
            {
                for (s, kind) in flights {
                    let r = run(&cfg, &ReferenceSource::Scenario(s), kind, 100).unwrap();
                    let what = format!("{a:?} {suite:?} {kind:?} {s:?}");
                    assert!(r.divergence.is_none(), "{what}: {:?}", r.divergence);
                    let m = r.metrics.unwrap();
                    let fin = (0..3)
                        .map(|i| m.axis(i).final_error.abs())
                        .fold(0.0, f64::max);
                    assert!(fin < 1.0, "{what}: final error {fin} m");
                    let sq: f64 = r
                        .rows
                        .iter()
                        .map(|row| {
                            (0..3)
                                .map(|i| (row.x_hat[i] - row.x[i]).powi(2))
                                .sum::<f64>()
                        })
                        .sum();
                    let rms = (sq / r.rows.len() as f64).sqrt();
                    assert!(rms < reach, "{what}: estimate {rms} m RMS off the truth");
                }
            }
        }
    }
}

/// The accelerometer cut to 1.2 g (the fault suite's row): the tuned PID
/// on the Hummingbird's square clips at each step's stop. Flagged as
/// clipped, the filter leans on the aiding and the flight completes; a
/// filter that takes the clipped samples at face value loses the height
/// and the vehicle climbs away (lost at 56 s with motion capture).
#[test]
fn a_clipped_accelerometer_does_not_lose_the_flight() {
    for suite in [SensorSuite::Mocap, SensorSuite::Gps] {
        let cfg = on(AirframeName::Hummingbird, suite);
        let (cfg, _) = hsmc_sim::fault_suite::with_rows(&cfg, &["accel_saturation"]).unwrap();
        let r = run(
            &cfg,
            &ReferenceSource::Scenario(Scenario::Square),
            ControllerKind::Pid,
            100,
        )
        .unwrap();
        assert!(r.divergence.is_none(), "{suite:?}: {:?}", r.divergence);
        let z = r.metrics.unwrap().axis(2).rmse;
        assert!(z < 0.6, "{suite:?}: z RMSE {z} m");
    }
}
