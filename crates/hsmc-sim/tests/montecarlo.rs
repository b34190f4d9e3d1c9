//! Monte Carlo batches: determinism, shards, single-run reproduction,
//! perturbation and the statistics.

use hsmc_core::controllers::ControllerKind;
use hsmc_core::reference::Scenario;
use hsmc_sim::montecarlo::{
    distributions, read_csv, run_batch, shard_range, write_csv, Perturbation,
};
use hsmc_sim::runner::{run, run_spec, spec_for, Log};
use hsmc_sim::user_reference::ReferenceSource;
use hsmc_sim::Config;

fn batch(range: std::ops::Range<usize>, p: &Perturbation) -> Vec<hsmc_sim::montecarlo::RunSummary> {
    let cfg = Config::default();
    let src = ReferenceSource::Scenario(Scenario::Setpoint);
    run_batch(&cfg, &src, ControllerKind::Chsmc, 100, range, p, &|| {})
}

#[test]
fn shards_partition_the_batch_and_reproduce_it_exactly() {
    let whole = batch(0..12, &Perturbation::default());
    let mut parts = Vec::new();
    for i in 1..=5 {
        parts.extend(batch(shard_range(12, i, 5), &Perturbation::default()));
    }
    assert_eq!(whole, parts);
    let covered: usize = (1..=5).map(|i| shard_range(12, i, 5).len()).sum();
    assert_eq!(covered, 12);
}

/// Run i of a batch with base seed b is `hsmc run --seed b+i`.
#[test]
fn a_batch_member_is_the_single_run_with_its_seed() {
    let cfg = Config::default();
    let src = ReferenceSource::Scenario(Scenario::Setpoint);
    let p = Perturbation::parse("mass=0.2,inertia=0.3,drag=0.5").unwrap();
    let rows = batch(0..3, &p);
    let single = run_spec(
        &spec_for(&cfg, &src, ControllerKind::Chsmc)
            .seed(102)
            .plant(Some(p.plant(&cfg.vehicle, 102))),
        Log::Keep,
    );
    let m = single.metrics.unwrap();
    assert_eq!(rows[2].seed, 102);
    assert!(
        (rows[2].rmse_x - m.x.rmse).abs() < 1e-12
            && (rows[2].final_z - m.z.final_error).abs() < 1e-12
    );
    assert!((rows[2].mass - 1.96).abs() > 1e-6, "mass must be perturbed");
    assert!((rows[2].mass / 1.96 - 1.0).abs() <= 0.2);
    let plain = run(&cfg, &src, ControllerKind::Chsmc, 100)
        .unwrap()
        .metrics
        .unwrap();
    let unperturbed = batch(0..1, &Perturbation::default());
    assert!((unperturbed[0].rmse_y - plain.y.rmse).abs() < 1e-12);
}

#[test]
fn perturbation_parsing_names_bad_parts() {
    assert!(Perturbation::parse("mass=0.2").is_ok());
    assert!(Perturbation::parse("weight=0.2")
        .unwrap_err()
        .to_string()
        .contains("weight"));
    assert!(Perturbation::parse("mass=1.5")
        .unwrap_err()
        .to_string()
        .contains("[0, 1)"));
    assert!(Perturbation::parse("mass")
        .unwrap_err()
        .to_string()
        .contains("name=fraction"));
}

#[test]
fn csv_round_trip_and_distribution() {
    let rows = batch(0..8, &Perturbation::default());
    let path = std::env::temp_dir().join(format!("hsmc-mc-{}.csv", std::process::id()));
    write_csv(std::fs::File::create(&path).unwrap(), &rows).unwrap();
    let back = read_csv(&path).unwrap();
    assert_eq!(back.len(), rows.len());
    assert!(back
        .iter()
        .zip(&rows)
        .all(|(a, b)| a.seed == b.seed && a.rmse_x == b.rmse_x && a.diverged == b.diverged));
    let d = distributions(&rows);
    let x = d.iter().find(|d| d.metric == "rmse_x").unwrap();
    let mut xs: Vec<f64> = rows.iter().map(|r| r.rmse_x).collect();
    xs.sort_by(f64::total_cmp);
    assert!(x.p5 >= xs[0] && x.p95 <= xs[7] && x.p5 <= x.p50 && x.p50 <= x.p95);
    assert_eq!(x.worst, xs[7]);
    let worst = rows.iter().find(|r| r.rmse_x == xs[7]).unwrap();
    assert_eq!(x.worst_seed, worst.seed);
    let mean = xs.iter().sum::<f64>() / 8.0;
    assert!((x.mean - mean).abs() < 1e-15);
}

#[test]
fn a_diverging_member_is_reported_not_fatal() {
    let mut cfg = Config::default();
    cfg.noise.torque_bias = [0.5, 0.0, 0.0];
    let src = ReferenceSource::Scenario(Scenario::Setpoint);
    let p = Perturbation::default();
    let r = run_batch(&cfg, &src, ControllerKind::Ahsmc, 1, 0..1, &p, &|| {}).remove(0);
    assert!(r.diverged && r.diverged_at.is_some_and(|t| t > 0.0 && t < 15.0));
}

/// Each perturbation alone changes only its own parameter, within
/// U(1 - f, 1 + f) of nominal, independently per component, and covers the
/// range over seeds.
#[test]
fn each_perturbation_alone_changes_only_its_parameter() {
    let nominal = hsmc_core::params::VehicleParams::default();
    let cases = [
        (
            "mass",
            Perturbation {
                mass: 0.2,
                ..Default::default()
            },
        ),
        (
            "inertia",
            Perturbation {
                inertia: 0.3,
                ..Default::default()
            },
        ),
        (
            "drag",
            Perturbation {
                drag: 0.5,
                ..Default::default()
            },
        ),
    ];
    for (name, p) in cases {
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for seed in 0..400 {
            let q = p.plant(&nominal, seed);
            // Ratios to nominal, grouped as [mass], [inertia x3], [drag x3].
            let ratio = |a: &[f64], b: &[f64]| -> Vec<f64> {
                a.iter().zip(b).map(|(x, y)| x / y).collect()
            };
            let groups = [
                ("mass", ratio(&[q.mass], &[nominal.mass]), p.mass),
                ("inertia", ratio(&q.inertia, &nominal.inertia), p.inertia),
                ("drag", ratio(&q.drag, &nominal.drag), p.drag),
            ];
            let (_, changed, f) = groups.iter().find(|g| g.0 == name).unwrap().clone();
            let unchanged: Vec<f64> = groups
                .iter()
                .filter(|g| g.0 != name)
                .flat_map(|g| g.1.clone())
                .collect();
            assert!(
                unchanged.iter().all(|&u| u == 1.0),
                "{name} seed {seed}: {unchanged:?}"
            );
            for &c in &changed {
                assert!((1.0 - f..1.0 + f).contains(&c), "{name} seed {seed}: {c}");
                lo = lo.min(c);
                hi = hi.max(c);
            }
            if changed.len() == 3 {
                assert!(
                    changed[0] != changed[1] && changed[1] != changed[2],
                    "{name}: not independent"
                );
            }
            assert_eq!(q.gravity, nominal.gravity);
            assert_eq!((q.fz_min, q.fz_max), (nominal.fz_min, nominal.fz_max));
        }
        // 400+ draws of U(1-f, 1+f) reach within 5 % of f of both ends.
        assert!(
            lo < 1.0 - 0.95 * p_f(&p) && hi > 1.0 + 0.95 * p_f(&p),
            "{name}: [{lo}, {hi}]"
        );
    }
}

fn p_f(p: &Perturbation) -> f64 {
    p.mass.max(p.inertia).max(p.drag)
}
