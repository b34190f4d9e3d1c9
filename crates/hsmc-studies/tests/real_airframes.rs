//! The real airframes on the rigid-body plant: every controller flies every
//! scenario with its tuned gains, each seed draws its own flight, and the
//! rigid body's log columns are what they say.

use hsmc_core::controllers::ControllerKind;
use hsmc_core::idx;
use hsmc_core::params::AirframeName;
use hsmc_core::quat::rotation;
use hsmc_core::reference::Scenario;
use hsmc_sim::arguments::{setup, PlantChoice};
use hsmc_sim::config::PlantModel;
use hsmc_sim::runner::{run, RunResult};
use hsmc_sim::sim::log_columns;
use hsmc_sim::user_reference::ReferenceSource;
use hsmc_sim::Config;
use hsmc_studies::tuned::tuned_toml;

fn on(airframe: AirframeName) -> Config {
    let choice = PlantChoice {
        model: Some(PlantModel::RigidBody),
        airframe: Some(airframe),
        ..Default::default()
    };
    setup(&Config::default(), choice, &[], None, None, None)
        .unwrap()
        .cfg
}

fn fly(cfg: &Config, kind: ControllerKind, s: Scenario, seed: u64) -> RunResult {
    run(cfg, &ReferenceSource::Scenario(s), kind, seed).unwrap()
}

/// Out of the box (the gains of `configs/<airframe>/tuned.toml`, laid
/// under every configuration that names the airframe) every controller
/// flies every scenario on the Crazyflie and the Hummingbird and ends
/// within 1 m of its reference: the fleet's light turbulence (gusts of
/// about 1 m/s RMS) keeps a vehicle decimetres off (0.1-0.6 m at seed
/// 100), a lost one drifts metres. With the paper's gains the Crazyflie's
/// PID and SE3 diverge.
///
/// The firmware and PX4 controllers are left out here: through the paper
/// EKF's estimated rates their rate loops (up to 170 rad/s on the
/// Crazyflie) go unstable; they fly with the gyro's rates, the IMU EKF's
/// (onboard_flights.rs).
#[test]
fn every_controller_flies_every_scenario_on_both_airframes() {
    for a in [AirframeName::Crazyflie, AirframeName::Hummingbird] {
        let cfg = on(a);
        for s in Scenario::ALL {
            for kind in ControllerKind::defaults(false) {
                let r = fly(&cfg, kind, s, 100);
                assert!(
                    r.divergence.is_none(),
                    "{a:?} {kind:?} {s:?}: {:?}",
                    r.divergence
                );
                let m = r.metrics.unwrap();
                let fin = (0..3)
                    .map(|i| m.axis(i).final_error.abs())
                    .fold(0.0, f64::max);
                assert!(fin < 1.0, "{a:?} {kind:?} {s:?}: final error {fin} m");
            }
        }
    }
}

/// Each seed starts its flight somewhere else (within the fleet's 0.5 m and
/// 5°), the same seed in the same place; the estimate starts there too
/// (with a tiny initial covariance the first update cannot move it there).
#[test]
fn a_seed_draws_its_own_flight() {
    let mut cfg = on(AirframeName::Hummingbird);
    cfg.ekf.p0 = [1e-12; 12];
    let first = |seed| fly(&cfg, ControllerKind::Se3, Scenario::Square, seed).rows[0];
    let (a, b) = (first(3), first(4));
    assert_eq!(a.x, first(3).x);
    assert_ne!(a.x[idx::X], b.x[idx::X]);
    for r in [a, b] {
        for i in [idx::X, idx::Y, idx::Z] {
            assert!(r.x[i].abs() < 0.5 && r.x[i] != 0.0, "{:?}", r.x);
            assert!(
                (r.x_hat[i] - r.x[i]).abs() < 0.05,
                "{:?} vs {:?}",
                r.x_hat,
                r.x
            );
        }
        for i in [idx::PHI, idx::THETA, idx::PSI] {
            assert!(r.x[i].abs() < 5f64.to_radians() && r.x[i] != 0.0);
        }
    }
    // The paper's vehicle draws no flight: only the noise differs.
    let paper = on(AirframeName::Paper);
    let start = |seed| fly(&paper, ControllerKind::Se3, Scenario::Square, seed).rows[0].x;
    assert_eq!(start(3), start(4));
}

/// The rigid body's columns: a unit quaternion whose ZYX angles are the
/// logged Euler state, the airspeed Rᵀ v (no wind on the paper's vehicle)
/// and rotor speeds that lag their commands.
/// The rigid body's own logged quantities, read by column name.
struct RigidColumns {
    q: [f64; 4],
    rotors: [f64; 4],
    airspeed: [f64; 3],
}

impl RigidColumns {
    fn of(row: &hsmc_sim::LogRow) -> Self {
        let get = |name: &str| row.plant.get(name).expect(name);
        Self {
            q: ["qw", "qx", "qy", "qz"].map(get),
            rotors: ["rotor1", "rotor2", "rotor3", "rotor4"].map(get),
            airspeed: ["airspeed_x", "airspeed_y", "airspeed_z"].map(get),
        }
    }
}

#[test]
fn the_rigid_log_is_consistent_with_the_state() {
    let mut cfg = on(AirframeName::Paper);
    cfg.plant.tau_m = Some(0.05);
    let r = fly(&cfg, ControllerKind::Ahsmc, Scenario::Square, 1);
    let mut lagged = 0.0f64;
    for row in &r.rows {
        assert_eq!(row.plant.columns(), log_columns(PlantModel::RigidBody));
        let g = RigidColumns::of(row);
        let n: f64 = g.q.iter().map(|c| c * c).sum::<f64>().sqrt();
        assert!((n - 1.0).abs() < 1e-12);
        let rot = rotation(&g.q);
        let phi = rot[(2, 1)].atan2(rot[(2, 2)]);
        assert!((phi - row.x[idx::PHI]).abs() < 1e-9, "t = {}", row.t);
        let v = hsmc_core::nalgebra::Vector3::new(row.x[idx::XD], row.x[idx::YD], row.x[idx::ZD]);
        let air = rot.transpose() * v;
        for i in 0..3 {
            assert!((air[i] - g.airspeed[i]).abs() < 1e-12, "t = {}", row.t);
        }
        for i in 0..4 {
            lagged = lagged.max((g.rotors[i] - row.w[i]).abs());
        }
    }
    // 50 ms of lag: the rotors trail the commanded speeds by up to tens of
    // rad/s on the square's corners.
    assert!(lagged > 10.0, "{lagged}");
    let paper = fly(
        &Config::default(),
        ControllerKind::Ahsmc,
        Scenario::Square,
        1,
    );
    assert!(paper.rows.iter().all(|r| r.plant.columns().is_empty()));
}

/// The fleet's turbulence reaches the rigid body through its airspeed:
/// the airspeed parts from Rᵀ v by the wind (RMS over 1 m/s at W20 =
/// 7.7 m/s), and not at all with `[fleet] turbulence = 0`.
#[test]
fn the_fleet_turbulence_blows_through_the_airspeed() {
    let wind_rms = |cfg: &Config| {
        let r = fly(cfg, ControllerKind::Se3, Scenario::Square, 7);
        let mut sum = 0.0;
        for row in &r.rows {
            let g = RigidColumns::of(row);
            let v =
                hsmc_core::nalgebra::Vector3::new(row.x[idx::XD], row.x[idx::YD], row.x[idx::ZD]);
            let air = rotation(&g.q).transpose() * v;
            sum += (0..3)
                .map(|i| (air[i] - g.airspeed[i]).powi(2))
                .sum::<f64>();
        }
        (sum / r.rows.len() as f64).sqrt()
    };
    let mut cfg = on(AirframeName::Hummingbird);
    let gusty = wind_rms(&cfg);
    assert!(gusty > 1.0 && gusty < 5.0, "{gusty}");
    cfg.fleet.turbulence = 0.0;
    assert!(wind_rms(&cfg) < 1e-12);
}

/// A real airframe's leaderboard flies its rigid body and the nominal
/// condition by default, its "paper" entries with the published gains and
/// its "tuned" ones with the airframe's.
#[test]
fn a_real_airframes_leaderboard_defaults_to_its_rigid_body() {
    use hsmc_studies::leaderboard::prepared::{prepare, Options};
    let p = prepare(&Options {
        runs: 2,
        seed: 100,
        scenarios: &[Scenario::Setpoint],
        conditions: None,
        controllers: None,
        airframe: Some(AirframeName::Crazyflie),
        plant: None,
        sensors: None,
        tuned: None,
        flag: "--",
    })
    .unwrap();
    assert_eq!(p.paper.plant.model, PlantModel::RigidBody);
    let names: Vec<&str> = p.conditions.iter().map(|c| c.name).collect();
    assert_eq!(names, ["nominal"]);
    let se3 = ControllerKind::from_name("se3").unwrap();
    let gains = |c: &Config| c.resolve(se3, "setpoint").unwrap().controllers.se3;
    assert_eq!(gains(&p.paper), gains(&Config::default()));
    let (text, name) = tuned_toml(AirframeName::Crazyflie);
    assert_eq!(
        gains(&p.tuned),
        gains(
            &on(AirframeName::Crazyflie)
                .overlay_toml(text, name)
                .unwrap()
        )
    );
    assert_ne!(gains(&p.tuned), gains(&p.paper));
}
