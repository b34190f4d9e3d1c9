//! Runs side by side in SIMD lanes give each run's scalar rows bit for bit:
//! every controller, both presets, both measurement models, perturbed
//! plants, a batch that is not a multiple of the lane width (padding), the
//! innovation gate deciding differently per lane, actuator faults and wind,
//! and lanes that diverge at different times.

use hsmc_core::controllers::ControllerKind;
use hsmc_core::ekf::MeasurementModel;
use hsmc_core::reference::Scenario;
use hsmc_sim::faults::{Fault, FaultConfig};
use hsmc_sim::montecarlo::Perturbation;
use hsmc_sim::output::csv_values;
use hsmc_sim::runner::{run_spec, spec_for, Log};
use hsmc_sim::sim::lanes::{simulate_batch_width, width, widths};
use hsmc_sim::sim::{Divergence, LogRow};
use hsmc_sim::user_reference::ReferenceSource;
use hsmc_sim::Config;

type Rows = Vec<Vec<u64>>;
/// A batch at one lane width: the width, each spec's rows and results.
type Batch = (usize, Vec<Rows>, Vec<Result<(), Divergence>>);

fn bits(r: &LogRow) -> Vec<u64> {
    let mut v = Vec::new();
    csv_values(r, &mut v);
    v.iter().map(|x| x.to_bits()).collect()
}

/// Runs `seeds` (plants perturbed by `perturb`) in a batch at every lane
/// width this CPU has and one by one; asserts every run's rows and result
/// are the same; returns how many diverged.
fn same_as_scalar(
    cfg: &Config,
    kind: ControllerKind,
    scenario: Scenario,
    seeds: &[u64],
    perturb: &Perturbation,
    what: &str,
) -> usize {
    let src = ReferenceSource::Scenario(scenario);
    let cfg = cfg.resolve(kind, scenario.name()).unwrap();
    let specs: Vec<_> = seeds
        .iter()
        .map(|&s| {
            let plant = (!perturb.is_none()).then(|| perturb.plant(&cfg.vehicle, s));
            spec_for(&cfg, &src, kind).seed(s).plant(plant)
        })
        .collect();
    let batches: Vec<Batch> = widths()
        .into_iter()
        .map(|w| {
            let mut batch: Vec<Rows> = vec![Vec::new(); seeds.len()];
            let res = simulate_batch_width(&specs, w, &mut |i, r| batch[i].push(bits(r)));
            (w, batch, res)
        })
        .collect();
    let mut diverged = 0;
    for (i, spec) in specs.iter().enumerate() {
        let mut rows: Rows = Vec::new();
        let r = run_spec(spec, Log::Stream(&mut |row| rows.push(bits(row))))
            .divergence
            .map_or(Ok(()), Err);
        for (w, batch, res) in &batches {
            let what = format!("{what} (width {w})");
            lane_equals(&what, kind, seeds[i], (&batch[i], &res[i]), (&rows, &r));
        }
        diverged += r.is_err() as usize;
    }
    diverged
}

/// One lane's rows and result against its scalar run's.
fn lane_equals(
    what: &str,
    kind: ControllerKind,
    seed: u64,
    (batch, res): (&Rows, &Result<(), Divergence>),
    (rows, r): (&Rows, &Result<(), Divergence>),
) {
    let name = kind.name();
    // Debug text: a divergence on a NaN is the same NaN.
    assert_eq!(
        format!("{res:?}"),
        format!("{r:?}"),
        "{what} {name} seed {seed}: result"
    );
    assert_eq!(batch.len(), rows.len(), "{what} {name} seed {seed}: rows");
    for (k, (a, b)) in batch.iter().zip(rows).enumerate() {
        assert_eq!(a, b, "{what} {name} seed {seed} step {k}");
    }
}

fn short(mut cfg: Config, seconds: f64) -> Config {
    cfg.simulation.durations.square = seconds;
    cfg.simulation.durations.setpoint = seconds;
    cfg
}

#[test]
fn the_lanes_are_used_on_this_cpu() {
    // The equality tests below only test lanes where the CPU has them.
    #[cfg(target_arch = "x86_64")]
    if std::is_x86_feature_detected!("avx512f") {
        assert_eq!(widths(), [4, 8]);
        assert_eq!(width(), 8);
        return;
    }
    #[cfg(target_arch = "x86_64")]
    if std::is_x86_feature_detected!("avx2") {
        assert_eq!(widths(), [4]);
        assert_eq!(width(), 4);
        return;
    }
    assert_eq!(width(), 1);
}

#[test]
fn every_lane_equals_its_scalar_run() {
    // Eleven runs: groups of four, four and three with a padding lane
    // (width 4); of eight and of three, in four lanes with a padding lane
    // (width 8).
    let seeds = [3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13];
    let perturb = Perturbation::parse("mass=0.2,inertia=0.3,drag=0.5").unwrap();
    for (preset, base) in [("default", Config::default()), ("paper", Config::paper())] {
        for meas in [MeasurementModel::Full, MeasurementModel::Pose] {
            if preset == "paper" && meas == MeasurementModel::Pose {
                continue; // the published filter measures the full state only
            }
            let mut cfg = short(base.clone(), 8.0);
            cfg.ekf.measurement = meas;
            for kind in ControllerKind::ALL {
                let what = format!("{preset} {meas:?}");
                same_as_scalar(&cfg, kind, Scenario::Square, &seeds, &perturb, &what);
            }
        }
    }
}

#[test]
fn per_lane_gate_faults_and_wind_equal_the_scalar_runs() {
    let mut cfg = short(Config::default(), 10.0);
    let outliers = Fault::Outliers {
        fraction: 0.05,
        sigma: 30.0,
        channels: None,
    };
    let outliers = FaultConfig::new(outliers, 1.0, 8.0);
    let loss = FaultConfig::new(
        Fault::RotorLoss {
            rotor: 2,
            loss: 0.2,
        },
        4.0,
        6.0,
    );
    let wind = Fault::Turbulence {
        wind_speed_20ft: 5.0,
        altitude: None,
        airspeed: None,
    };
    let wind = FaultConfig::new(wind, 0.0, 10.0);
    // A constant wind from 2 s: its start must fall on the same step.
    let gust = Fault::Wind {
        velocity: [3.0, 0.0, 0.0],
    };
    let gust = FaultConfig::new(gust, 2.0, 5.0);
    cfg.faults = vec![outliers, loss, wind, gust];
    let seeds = [11, 12, 13, 14, 15, 16];
    for kind in ControllerKind::ALL {
        same_as_scalar(
            &cfg,
            kind,
            Scenario::Square,
            &seeds,
            &Perturbation::default(),
            "faults",
        );
    }
}

#[test]
fn the_rigid_body_plant_in_lanes_equals_its_scalar_runs() {
    // Motor lag, perturbed plants and a wind through the airspeed.
    let mut cfg = short(Config::default(), 6.0);
    cfg.plant.model = hsmc_sim::config::PlantModel::RigidBody;
    cfg.plant.tau_m = Some(0.02);
    let gust = Fault::Wind {
        velocity: [3.0, -1.0, 0.0],
    };
    cfg.faults = vec![FaultConfig::new(gust, 1.0, 4.0)];
    let perturb = Perturbation::parse("mass=0.1,inertia=0.2").unwrap();
    let seeds = [21, 22, 23, 24, 25];
    for kind in ControllerKind::ALL {
        same_as_scalar(&cfg, kind, Scenario::Square, &seeds, &perturb, "rigid body");
    }
    // A real airframe: aerodynamics, the X mixer, yaw-first desaturation
    // and each seed's own flight (pose, parameters, turbulence) per lane.
    let choice = hsmc_sim::arguments::PlantChoice {
        model: Some(hsmc_sim::config::PlantModel::RigidBody),
        airframe: Some(hsmc_core::params::AirframeName::Hummingbird),
        ..Default::default()
    };
    let real = hsmc_sim::arguments::setup(&Config::default(), choice, &[], None, None, None)
        .unwrap()
        .cfg;
    let real = short(real, 6.0);
    for kind in [ControllerKind::Se3, ControllerKind::Chsmc] {
        let none = Perturbation::default();
        same_as_scalar(&real, kind, Scenario::Square, &seeds, &none, "hummingbird");
    }
}

#[test]
fn lanes_that_diverge_report_as_their_scalar_runs() {
    // Plants up to 90 % off and a 5 m/s velocity bound: some runs stop
    // (at different steps, 0.1-0.7 s), the others finish.
    let mut cfg = short(Config::default(), 8.0);
    cfg.divergence.max_velocity = 5.0;
    let perturb = Perturbation::parse("mass=0.9,inertia=0.9").unwrap();
    let seeds: Vec<u64> = (20..28).collect();
    let mut diverged = 0;
    for kind in ControllerKind::ALL {
        diverged += same_as_scalar(
            &cfg,
            kind,
            Scenario::Setpoint,
            &seeds,
            &perturb,
            "diverging",
        );
    }
    assert!(
        diverged > 0 && diverged < ControllerKind::ALL.len() * seeds.len(),
        "the case must mix diverged and finished runs ({diverged} of {})",
        ControllerKind::ALL.len() * seeds.len()
    );
}
