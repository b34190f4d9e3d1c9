//! The plant behind C's `hsmc_plant_*` and Python's `hsmc.Plant`: a flight
//! controller stepping it period by period flies `hsmc run`'s trajectory
//! bit for bit, on the paper plant and on the rigid body its `[plant]
//! model` names.

use hsmc_core::controllers::ControllerKind;
use hsmc_core::flight::{FlightController, Measurement};
use hsmc_core::reference::Scenario;
use hsmc_sim::config::PlantModel;
use hsmc_sim::plant::SilPlant;
use hsmc_sim::runner::run;
use hsmc_sim::user_reference::ReferenceSource;
use hsmc_sim::Config;

/// The true states of `steps` periods of a loop of [`SilPlant`] and
/// [`FlightController`] towards the references `hsmc run` used.
fn sil_loop(cfg: &Config, kind: ControllerKind, seed: u64, steps: usize) -> Vec<[f64; 12]> {
    let reference = ReferenceSource::Scenario(Scenario::Square);
    let resolved = cfg.resolve(kind, reference.name()).unwrap();
    let rows = run(cfg, &reference, kind, seed).unwrap().rows;
    let mut fc = FlightController::<f64>::new(&resolved.flight_config(kind).unwrap()).unwrap();
    let mut plant = SilPlant::new(resolved, seed);
    let mut x = vec![(*plant.state()).into()];
    for row in &rows[..steps] {
        let cmd = fc.step(
            &Measurement::full(plant.measure()),
            &row.reference,
            plant.ts(),
        );
        let u = hsmc_core::Input::new(cmd.fz, cmd.torque[0], cmd.torque[1], cmd.torque[2]);
        plant.step(&u).unwrap();
        x.push((*plant.state()).into());
    }
    x
}

fn run_states(cfg: &Config, kind: ControllerKind, seed: u64, steps: usize) -> Vec<[f64; 12]> {
    let reference = ReferenceSource::Scenario(Scenario::Square);
    let rows = run(cfg, &reference, kind, seed).unwrap().rows;
    rows[..=steps].iter().map(|r| r.x.into()).collect()
}

#[test]
fn the_rigid_body_model_is_flown_as_hsmc_run_flies_it() {
    let mut cfg = Config::default();
    cfg.plant.model = PlantModel::RigidBody;
    cfg.plant.mass = Some(2.1);
    let steps = 600;
    for kind in [ControllerKind::Ahsmc, ControllerKind::Pid] {
        let sil = sil_loop(&cfg, kind, 5, steps);
        assert_eq!(sil, run_states(&cfg, kind, 5, steps), "{kind:?}");
        // The paper plant's run is another trajectory: the model is read.
        let mut paper = cfg.clone();
        paper.plant.model = PlantModel::Paper;
        let other = run_states(&paper, kind, 5, steps);
        let apart = (0..3)
            .map(|i| (sil[steps][i] - other[steps][i]).abs())
            .fold(0.0, f64::max);
        assert!(
            apart > 1e-4,
            "{kind:?}: the rigid body flew the paper plant ({apart} m)"
        );
    }
}

#[test]
fn the_paper_model_is_flown_as_hsmc_run_flies_it() {
    let mut cfg = Config::default();
    cfg.plant.drag = Some([0.3; 3]);
    let steps = 400;
    let kind = ControllerKind::Chsmc;
    assert_eq!(
        sil_loop(&cfg, kind, 2, steps),
        run_states(&cfg, kind, 2, steps)
    );
}

/// The paper plant integrates any thrust (1e308 overflows it: refused,
/// state kept); the rigid body's rotors saturate, so the same command
/// flies as full rotor speed.
#[test]
fn a_huge_command_saturates_the_rigid_body_and_overflows_the_paper_plant() {
    let huge = hsmc_core::Input::new(1e308, 1e308, 1e308, 1e308);
    let mut paper = SilPlant::new(Config::default(), 1);
    let before = *paper.state();
    assert_eq!(
        paper.step(&huge),
        Err(hsmc_sim::plant::PlantError::Diverged)
    );
    assert_eq!(*paper.state(), before);
    let mut cfg = Config::default();
    cfg.plant.model = PlantModel::RigidBody;
    let mut body = SilPlant::new(cfg.clone(), 1);
    body.step(&huge).unwrap();
    assert!(body.state().iter().all(|v| v.is_finite()));
    let full = hsmc_core::Input::new(1e308, 0.0, 0.0, 0.0);
    let mut body = SilPlant::new(cfg.clone(), 1);
    body.step(&full).unwrap();
    assert!(body.state().iter().all(|v| v.is_finite()));
    // Climbing at full thrust: above the hover thrust's climb rate.
    let mut hover = SilPlant::new(cfg, 1);
    hover
        .step(&hsmc_core::Input::new(19.2276, 0.0, 0.0, 0.0))
        .unwrap();
    assert!(
        body.state()[8] > hover.state()[8] + 0.01,
        "{:?}",
        body.state()
    );
}
