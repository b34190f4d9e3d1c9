//! `[plant] model = "rigid-body"`: the paper's airframe as a quaternion
//! rigid body with rotor speeds, flown by every controller. Its numbers are
//! pinned (a change to the plant or the loop shows here), it stays close to
//! the paper's plant where the vehicle turns little, motor lag and wind act
//! on it, and the settings it cannot take are refused.

use hsmc_core::controllers::ControllerKind;
use hsmc_core::reference::Scenario;
use hsmc_sim::config::PlantModel;
use hsmc_sim::faults::{Fault, FaultConfig};
use hsmc_sim::runner::{run, RunResult};
use hsmc_sim::user_reference::ReferenceSource;
use hsmc_sim::Config;

fn rigid(cfg: &Config) -> Config {
    let mut c = cfg.clone();
    c.plant.model = PlantModel::RigidBody;
    c
}

fn fly(cfg: &Config, kind: ControllerKind, s: Scenario) -> RunResult {
    run(cfg, &ReferenceSource::Scenario(s), kind, 1).unwrap()
}

fn rmse(r: &RunResult, axis: usize) -> f64 {
    r.metrics.as_ref().expect("a finished run").axis(axis).rmse
}

fn rmse_x(r: &RunResult) -> f64 {
    rmse(r, 0)
}

fn max_final_error(r: &RunResult) -> f64 {
    let m = r.metrics.as_ref().expect("a finished run");
    (0..3)
        .map(|i| m.axis(i).final_error.abs())
        .fold(0.0, f64::max)
}

/// Every controller ends as close to its reference on the rigid body as on
/// the paper's plant (within 1 cm; the trajectory's 0.3 m is the lag of a
/// moving reference on both).
#[test]
fn every_controller_flies_every_scenario_as_a_rigid_body() {
    let cfg = Config::default();
    for s in [Scenario::Setpoint, Scenario::Trajectory, Scenario::Square] {
        for kind in ControllerKind::defaults(false) {
            let r = fly(&rigid(&cfg), kind, s);
            assert!(r.divergence.is_none(), "{kind:?} {s:?}: {:?}", r.divergence);
            let (body, paper) = (max_final_error(&r), max_final_error(&fly(&cfg, kind, s)));
            assert!(
                body < paper + 0.01,
                "{kind:?} {s:?}: final error {body} m, paper plant {paper} m"
            );
        }
    }
}

/// The set point (a large step, the vehicle tilts and turns) pins the
/// rigid body's numbers next to the paper plant's.
#[test]
fn setpoint_numbers_are_pinned() {
    let cfg = Config::default();
    // (controller, paper plant RMSE x, rigid body RMSE x), `hsmc compare
    // --scenario setpoint [--plant rigid-body]`.
    let table = [
        (ControllerKind::Ahsmc, 4.2986, 4.3092),
        (ControllerKind::Ihsmc, 4.4107, 5.1295),
        (ControllerKind::Chsmc, 4.3212, 4.5172),
        (ControllerKind::Pid, 3.3911, 3.4144),
        (ControllerKind::Sosmc, 3.6533, 5.1073),
    ];
    for (kind, paper, body) in table {
        let a = rmse_x(&fly(&cfg, kind, Scenario::Setpoint));
        let b = rmse_x(&fly(&rigid(&cfg), kind, Scenario::Setpoint));
        assert!((a - paper).abs() < 5e-5, "{kind:?} paper plant {a}");
        assert!((b - body).abs() < 5e-5, "{kind:?} rigid body {b}");
    }
}

/// On the trajectory (slow turns) the two plants nearly agree: the Euler
/// kinematics the paper's plant leaves out (docs/deviations.md §5) are
/// second order in the body rates.
#[test]
fn on_the_trajectory_the_rigid_body_is_close_to_the_paper_plant() {
    let cfg = Config::default();
    let a = fly(&cfg, ControllerKind::Ahsmc, Scenario::Trajectory);
    let b = fly(&rigid(&cfg), ControllerKind::Ahsmc, Scenario::Trajectory);
    for i in 0..3 {
        let (pa, pb) = (rmse(&a, i), rmse(&b, i));
        assert!((pa - pb).abs() < 0.02 * pa, "axis {i}: {pa} {pb}");
        assert!(pa != pb, "axis {i}: the plants are different models");
    }
}

#[test]
fn motor_lag_and_wind_act_on_the_rigid_body() {
    let base = rigid(&Config::default());
    let plain = fly(&base, ControllerKind::Pid, Scenario::Square);
    let mut lag = base.clone();
    lag.plant.tau_m = Some(0.05);
    let lagged = fly(&lag, ControllerKind::Pid, Scenario::Square);
    let mut windy = base.clone();
    windy.faults = vec![FaultConfig::new(
        Fault::Wind {
            velocity: [4.0, 0.0, 0.0],
        },
        5.0,
        30.0,
    )];
    let blown = fly(&windy, ControllerKind::Pid, Scenario::Square);
    // Lag delays the response: the RMSE grows; the wind pushes along x.
    assert!(
        rmse_x(&lagged) > rmse_x(&plain) + 1e-3,
        "{} {}",
        rmse_x(&lagged),
        rmse_x(&plain)
    );
    let row = blown.rows.iter().find(|r| r.t >= 10.0).unwrap();
    let calm = plain.rows.iter().find(|r| r.t >= 10.0).unwrap();
    assert!(row.x[0] - calm.x[0] > 1e-3, "{} {}", row.x[0], calm.x[0]);
}

/// The ground as the paper plant's (`simulation.ground_clamp`): starting
/// at z = 0 and sinking at 2 m/s, the rigid body falls below the ground
/// without it and stays at or above z = 0 with it.
#[test]
fn the_ground_holds_the_rigid_body_at_z_zero() {
    let mut cfg = rigid(&Config::default());
    cfg.initial.state[hsmc_core::idx::ZD] = -2.0;
    let lowest = |cfg: &Config| {
        let r = fly(cfg, ControllerKind::Ahsmc, Scenario::Square);
        r.rows
            .iter()
            .map(|row| row.x[2])
            .fold(f64::INFINITY, f64::min)
    };
    let free = lowest(&cfg);
    assert!(free < -0.05, "{free}");
    cfg.simulation.ground_clamp = true;
    let held = lowest(&cfg);
    assert!(held >= 0.0, "{held}");
}

#[test]
fn settings_the_rigid_body_cannot_take_are_refused() {
    let err = |text: &str| {
        Config::default()
            .overlay_toml(text, "c.toml")
            .unwrap_err()
            .to_string()
    };
    let e = err("[plant]\nmodel = \"rigid-body\"\n[simulation]\nintegrator = \"euler\"\n");
    assert!(
        e.contains("simulation.integrator") && e.contains("rk4"),
        "{e}"
    );
    let e = err("[plant]\nmodel = \"rigid-body\"\n[simulation]\nsubsteps = 5\n");
    assert!(
        e.contains("simulation.substeps") && e.contains("at least 10"),
        "{e}"
    );
    let e = err("[plant]\ntau_m = 0.02\n");
    assert!(e.contains("plant.tau_m") && e.contains("rigid-body"), "{e}");
    let e = err("[plant]\nmodel = \"rigid-body\"\ntau_m = -1.0\n");
    assert!(e.contains("plant.tau_m"), "{e}");
    let e = err("[plant]\nmodel = \"rigid\"\n");
    assert!(e.contains("rigid-body"), "{e}");
}

/// With motor lag the rotors start at the hover speed: a vehicle asked to
/// hold the origin holds it from the first step (from rest they would sag
/// by centimetres while they spin up).
#[test]
fn with_motor_lag_a_hover_holds_from_the_first_step() {
    let mut cfg = rigid(&Config::default());
    cfg.plant.tau_m = Some(0.05);
    cfg.custom_reference.waypoints = vec![[0.0, 0.0, 0.0, 0.0, 0.0]];
    cfg.custom_reference.duration = 2.0;
    let reference = ReferenceSource::custom(&cfg.custom_reference).unwrap();
    let r = run(&cfg, &reference, ControllerKind::Pid, 1).unwrap();
    let sag = r.rows.iter().map(|row| row.x[2].abs()).fold(0.0, f64::max);
    assert!(sag < 1e-3, "z left the origin by {sag} m");
}

/// The configured disturbance force and torque act on the rigid body as on
/// the paper's plant: a force along +x pushes it along +x, a roll torque
/// rolls it, in the first half second, before the controller answers.
#[test]
fn the_disturbance_acts_on_the_rigid_body() {
    let cfg = rigid(&Config::default());
    let early = |c: &Config, state: usize| {
        let r = fly(c, ControllerKind::Pid, Scenario::Square);
        r.rows.iter().find(|row| row.t >= 0.5).unwrap().x[state]
    };
    let mut pushed = cfg.clone();
    pushed.noise.force_bias = [2.0, 0.0, 0.0];
    let mut rolled = cfg.clone();
    rolled.noise.torque_bias = [0.01, 0.0, 0.0];
    let (x0, phi0) = (early(&cfg, 0), early(&cfg, 3));
    assert!(early(&pushed, 0) - x0 > 0.05, "{} {x0}", early(&pushed, 0));
    assert!(
        early(&rolled, 3) - phi0 > 0.01,
        "{} {phi0}",
        early(&rolled, 3)
    );
}

/// What the rigid body loses on the set point is the rotor limits, not the
/// Euler kinematics: the paper's plant with its rotor limits on loses as
/// much, and the rigid body with rotors up to 1300 rad/s loses nearly
/// nothing (docs/deviations.md §5).
#[test]
fn the_set_point_losses_are_the_rotor_limits() {
    let paper = Config::default();
    let mut limited = paper.clone();
    limited.rotors.limits = true;
    let mut wide = rigid(&paper);
    wide.rotors.w_min = 0.0;
    wide.rotors.w_max = 1300.0;
    for kind in [ControllerKind::Ihsmc, ControllerKind::Sosmc] {
        let at = |c: &Config| rmse_x(&fly(c, kind, Scenario::Setpoint));
        let (p, l, b, w) = (at(&paper), at(&limited), at(&rigid(&paper)), at(&wide));
        assert!(
            b > 1.1 * p,
            "{kind:?}: the rigid body loses ({b} against {p})"
        );
        assert!(
            (l - b).abs() < 0.01 * b,
            "{kind:?}: limited paper plant {l}, rigid body {b}"
        );
        assert!(
            (w - p).abs() < 0.01 * p,
            "{kind:?}: wide rotors {w}, paper plant {p}"
        );
    }
}

/// The gust hover is a hover with its three gusts as 1-cosine gust
/// faults of the same peaks and times: its flight equals, bit for bit, a
/// held [0, 0, 1] with those faults configured, and differs from the
/// calm hover (the gusts reach the plant).
#[test]
fn the_gust_hover_flies_its_gusts() {
    use hsmc_core::reference::{Reference, HOVER_GUSTS};
    use hsmc_sim::config::Interpolation;
    use hsmc_sim::user_reference::Waypoints;
    let base = rigid(&Config::default());
    let kind = ControllerKind::Ahsmc;
    let gusty = ReferenceSource::Scenario(Scenario::GustHover);
    assert_eq!(gusty.gusts(), &HOVER_GUSTS[..]);
    let flown = run(&base, &gusty, kind, 1).unwrap();
    let hold = Waypoints::new(vec![[0.0, 0.0, 0.0, 1.0, 0.0]], Interpolation::Hold).unwrap();
    let hold = ReferenceSource::Custom(hold);
    let mut cfg = base.clone();
    cfg.custom_reference.duration = Scenario::GustHover.duration();
    let calm = run(&cfg, &hold, kind, 1).unwrap();
    cfg.faults = HOVER_GUSTS
        .iter()
        .map(|g| FaultConfig::new(Fault::Gust { velocity: g.peak }, g.start, g.length))
        .collect();
    let faulted = run(&cfg, &hold, kind, 1).unwrap();
    let states = |r: &RunResult| r.rows.iter().map(|r| r.x).collect::<Vec<_>>();
    assert_eq!(flown.rows.len(), faulted.rows.len());
    assert_eq!(states(&flown), states(&faulted));
    // The paper's airframe drag (5.6e-4 N·s/m) moves it little, but it moves.
    assert_ne!(states(&flown), states(&calm));
}
