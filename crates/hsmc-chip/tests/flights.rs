//! The chip's flights on the host: the settings are the simulator's for
//! the same flight, the flights reach their targets, and their digests
//! are the recorded ones (scripts/on_chip.sh checks the chip against the
//! host; this checks the host against the recorded flight).

use hsmc_chip::{
    fly, imu_flight_config, imu_settings, report, FlightLoop, NoProbe, Period, FLIGHTS,
};
use hsmc_core::controllers::ControllerKind;
use hsmc_core::params::AirframeName;
use hsmc_sim::arguments::{setup, with_airframe, PlantChoice};
use hsmc_sim::config::{Config, GainsSource, SensorSuite};

/// `hsmc run --airframe hummingbird --gains paper --sensors mocap`.
fn hummingbird_mocap() -> Config {
    let base = with_airframe(
        Config::default(),
        Some(AirframeName::Hummingbird),
        Some(GainsSource::Paper),
    )
    .unwrap();
    let choice = PlantChoice {
        sensors: Some(SensorSuite::Mocap),
        ..PlantChoice::default()
    };
    setup(&base, choice, &[], None, None, None).unwrap().cfg
}

/// `chip` is the simulator's `sim`, its gate within 1e-9: statrs's χ²
/// quantile, an iteration, differs by up to 3e-11 relative between builds
/// of hsmc-sim with different features (27.856341236015112 in the
/// workspace's build, 27.856341235206926 in `cargo test -p hsmc-chip`'s),
/// far below what could move a gate decision.
fn assert_same_config(chip: hsmc_core::flight::FlightConfig, sim: hsmc_core::flight::FlightConfig) {
    let (Some(a), Some(b)) = (chip.gate, sim.gate) else {
        panic!("gates {:?} and {:?}", chip.gate, sim.gate);
    };
    for (x, y) in a.iter().zip(&b) {
        assert!(
            x == y || ((x - y) / y).abs() < 1e-9,
            "gate {a:?} against {b:?}"
        );
    }
    assert_eq!(
        chip,
        hsmc_core::flight::FlightConfig {
            gate: chip.gate,
            ..sim
        }
    );
}

#[test]
fn the_chip_flies_the_simulators_settings() {
    let cfg = hummingbird_mocap();
    assert_eq!(imu_settings(), hsmc_sim::sim::onboard::ins_config(&cfg));
    // The IMU loop has no paper EKF, so no use for its gate.
    let want = hsmc_core::flight::FlightConfig {
        gate: None,
        ..cfg.flight_config(ControllerKind::Se3).unwrap()
    };
    assert_eq!(imu_flight_config(), want);
    let s = &cfg.sensors;
    assert_eq!(s.imu.rate, 500.0);
    assert_eq!((s.mocap.rate, s.mocap.delay), (100.0, 0.02));
    assert_eq!(
        (s.mocap.position_noise, s.mocap.attitude_noise),
        (1e-3, 5e-3)
    );
    assert_eq!(cfg.simulation.substeps, 10);
    // The paper loop: `hsmc run`'s default configuration.
    let paper = Config::default();
    assert_same_config(
        hsmc_chip::paper_flight_config(),
        paper.flight_config(ControllerKind::Ahsmc).unwrap(),
    );
    assert_eq!(paper.noise.measurement_std, [1e-3; 12]);
    assert_eq!(hsmc_chip::paper_plant(), paper.simulation.plant());
}

#[test]
fn the_crazyflie_controller_flies_the_simulators_settings() {
    let base = with_airframe(
        Config::default(),
        Some(AirframeName::Crazyflie),
        Some(GainsSource::Paper),
    )
    .unwrap();
    let cfg = setup(&base, PlantChoice::default(), &[], None, None, None)
        .unwrap()
        .cfg;
    assert_same_config(
        hsmc_chip::crazyflie_flight_config(),
        cfg.flight_config(ControllerKind::Ahsmc).unwrap(),
    );
    assert_eq!(
        f64::from(hsmc_chip::CRAZYFLIE_RATE_HZ) * cfg.simulation.ts,
        1.0
    );
    // The state of a pose and a gyro reading is the simulator's Euler state
    // of the same rigid body.
    let q = hsmc_core::quat::from_euler_angles(0.2f32, -0.3, 1.1);
    let omega = [0.5f32, -0.2, 0.9];
    let (pos, vel) = ([1.0f32, 2.0, 3.0], [0.1f32, -0.2, 0.3]);
    let want = hsmc_core::quat::euler_state_of(&pos.into(), &vel.into(), &q, &omega.into());
    let euler = [want[3], want[4], want[5]];
    let got = hsmc_chip::state_of(&pos, &vel, &euler, &omega);
    for i in 0..12 {
        assert!(
            (got[i] - want[i]).abs() < 2e-6,
            "{i}: {got:?} against {want:?}"
        );
    }
}

fn last_period(f: &hsmc_chip::Flight) -> Period {
    let mut last = None;
    fly(f, &mut NoProbe, &mut |p: &Period| last = Some(*p)).unwrap();
    last.unwrap()
}

#[test]
fn each_flight_reaches_its_target_with_its_estimate_close() {
    for f in &FLIGHTS {
        let p = last_period(f);
        let t = f64::from(f.periods - 1) * hsmc_chip::TS;
        let r = f.task.reference(t);
        let err: f64 = (0..3)
            .map(|i| (f64::from(p.truth[i]) - r.pos[i]).powi(2))
            .sum::<f64>()
            .sqrt();
        let est: f64 = (0..3)
            .map(|i| f64::from(p.truth[i] - p.estimate[i]).powi(2))
            .sum::<f64>()
            .sqrt();
        // The paper loop's AHSMC climbs to its hover in about 10 s; after
        // the 5 s of the hover flight it is 12 cm short, as `hsmc run`'s
        // f64 flight of the same set point. Every other flight ends within
        // 3 cm, and every estimate within 3 mm of the truth.
        let bound = match (f.flight_loop, f.task) {
            (FlightLoop::Paper | FlightLoop::PaperThroughC, hsmc_chip::Task::Hover) => 0.15,
            _ => 0.03,
        };
        assert!(err < bound, "{}: {err} m from its target", f.name);
        assert!(est < 3e-3, "{}: estimate {est} m off", f.name);
    }
}

/// The digest of each flight on the host, recorded when the chip and the
/// host first agreed: a change to any f32 path of the flight loop, the
/// plant or the sensors changes it.
const DIGESTS: [(&str, &str); 5] = [
    ("paper-hover", "08b5083bc15d8eb7"),
    ("paper-square", "975b1e6ccc4880f2"),
    // Through the C interface: the same flight to the bit.
    ("paper-hover-c", "08b5083bc15d8eb7"),
    ("imu-mocap-hover", "f78785c315d04118"),
    ("imu-mocap-square", "808cab0f33745b35"),
];

#[test]
fn the_flights_are_the_recorded_ones() {
    for (f, (name, digest)) in FLIGHTS.iter().zip(DIGESTS) {
        assert_eq!(f.name, name);
        let mut text = String::new();
        report(f, &mut NoProbe, &mut text).unwrap();
        let line = format!("digest {} {digest}\n", f.periods);
        assert!(text.contains(&line), "{name}: {text}");
    }
}
