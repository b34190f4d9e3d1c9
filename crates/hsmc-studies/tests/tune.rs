//! `hsmc tune`'s search: reproducible per seed, never worse than the
//! paper's gains, and its patch reproduces the reported objective.

use hsmc_core::controllers::ControllerKind;
use hsmc_core::reference::Scenario;
use hsmc_sim::Config;
use hsmc_studies::tune::{evaluate, patch, search_space, tune, Objective, TuneRequest};

fn request(base: &Config, seed: u64) -> TuneRequest<'_> {
    TuneRequest {
        base,
        kind: ControllerKind::Chsmc,
        scenarios: &[Scenario::Setpoint],
        seeds: &[0, 1],
        objective: Objective::Rmse,
        budget: 24,
        seed,
    }
}

#[test]
fn tuning_is_reproducible_and_its_file_gives_the_reported_objective() {
    let base = Config::default();
    let a = tune(&request(&base, 3), &|_, _| {}).unwrap();
    let b = tune(&request(&base, 3), &|_, _| {}).unwrap();
    assert_eq!(a.best, b.best);
    assert_eq!(a.history, b.history);
    assert!(a.history.len() >= 24);
    assert!(a.after.cost <= a.before.cost);
    // Every gain stays inside its box and positive (the proofs' signs).
    for (g, v) in a.space.iter().zip(&a.best) {
        assert!(
            *v >= g.lower() * (1.0 - 1e-12) && *v <= g.upper() * (1.0 + 1e-12),
            "{}",
            g.label()
        );
        assert!(*v > 0.0);
    }
    // The TOML written for --config, read back, flies to the same numbers.
    let text = toml::to_string(&patch(&base, ControllerKind::Chsmc, &a.space, &a.best)).unwrap();
    let loaded = base.overlay_toml(&text, "tuned.toml").unwrap();
    let again = evaluate(
        &loaded,
        ControllerKind::Chsmc,
        &[Scenario::Setpoint],
        &[0, 1],
        Objective::Rmse,
    )
    .unwrap();
    assert_eq!(again, a.after);
    // A different search seed explores differently.
    let c = tune(&request(&base, 4), &|_, _| {}).unwrap();
    assert_ne!(c.history, a.history);
}

#[test]
fn every_controller_has_a_search_space_of_positive_gains() {
    let base = Config::default();
    for kind in ControllerKind::ALL {
        let space = search_space(&base, kind);
        assert!(space.len() >= 6, "{kind:?}: {} gains", space.len());
        for g in &space {
            assert!(g.initial > 0.0 && g.lower() < g.initial && g.initial < g.upper());
        }
        // The paper's values as a patch leave the configuration unchanged.
        let values: Vec<f64> = space.iter().map(|g| g.initial).collect();
        let text = toml::to_string(&patch(&base, kind, &space, &values)).unwrap();
        let same = base.overlay_toml(&text, "p").unwrap();
        assert_eq!(
            same.resolve(kind, "square").unwrap().controllers,
            base.controllers,
            "{kind:?}"
        );
    }
}

/// Each shipped `configs/tuned-<controller>.toml`, loaded as `--config`
/// loads it, flies the default tuning set (three scenarios × seeds 0..9) to
/// the objective and cost its header records.
#[test]
fn shipped_tuned_files_reproduce_their_recorded_objective() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs");
    let seeds: Vec<u64> = (0..=9).collect();
    for kind in ControllerKind::paper() {
        let path = dir.join(format!("tuned-{}.toml", kind.name()));
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(text.contains("--objective target --budget 240 --seeds 0..9 --seed 1"));
        // "after" is the file's gains, "before" the paper's (whose cost
        // carries SO-SMC-EKF's chattering penalty).
        let paper = Config::default();
        let loaded = paper.overlay_file(&path).unwrap();
        for (tag, cfg) in [("# after:", &loaded), ("# before:", &paper)] {
            let line = text.lines().find(|l| l.starts_with(tag)).unwrap();
            let field = |name: &str| -> f64 {
                let rest = &line[line.find(name).unwrap() + name.len()..];
                let end = rest.find([' ', ')', ',']).unwrap();
                rest[..end].parse().unwrap()
            };
            let e = evaluate(cfg, kind, &Scenario::ALL, &seeds, Objective::Target).unwrap();
            assert!(
                (e.objective - field("objective ")).abs() < 1e-4
                    && (e.cost - field("(cost ")).abs() < 1e-4,
                "{kind:?}: {} / {} vs the header's {line}",
                e.objective,
                e.cost
            );
        }
    }
}

/// The target objective by hand: at the margin × target on every axis
/// only the scaled RMSE counts; 1 % past it adds the penalty.
#[test]
fn target_objective_matches_its_definition() {
    use hsmc_studies::published::{median_published, target_rmse};
    use hsmc_studies::tune::{target_objective, TARGET_MARGIN, TARGET_PENALTY};
    let (s, k) = (Scenario::Square, ControllerKind::Ihsmc);
    let t = target_rmse(s, k).unwrap();
    let m = median_published(s);
    let at = t.map(|v| v * TARGET_MARGIN);
    let base: f64 = (0..4).map(|a| at[a] / m[a] / 4.0).sum();
    assert!((target_objective(&at, s, k) - base).abs() < 1e-12);
    let mut past = at;
    past[2] *= 1.01;
    let want = base + at[2] * 0.01 / m[2] / 4.0 + TARGET_PENALTY * 0.01;
    assert!((target_objective(&past, s, k) - want).abs() < 1e-9);
}

/// The ITAE, RMSE and effort-weighted objectives by hand from the logged
/// runs of the same seeds: `Σ_axes Σ_k t_k |e_k| Ts / T²`, `Σ_axes √(mean
/// e²)` and that plus `0.1 √(mean ((Fz - m g) / m g)²) + 10 √(mean |C|²)`,
/// averaged over the runs.
#[test]
fn objectives_match_their_definitions_on_logged_runs() {
    use hsmc_sim::metrics::tracking_errors;
    use hsmc_sim::runner::{duration_of, run};
    use hsmc_sim::user_reference::ReferenceSource;
    let cfg = Config::default();
    let (kind, scenario, seeds) = (ControllerKind::Pid, Scenario::Square, [3u64, 4]);
    let src = ReferenceSource::Scenario(scenario);
    let (ts, big_t) = (cfg.simulation.ts, duration_of(&cfg, &src));
    let hover = cfg.vehicle.hover_thrust();
    let (mut itae, mut rmse, mut effort) = (0.0, 0.0, 0.0);
    // The figures reported beside the objective: ∫ Fz² dt / T, the share
    // of steps at a thrust limit, Σ |ΔFz| / T.
    let (mut fz_sq, mut share, mut variation) = (0.0, 0.0, 0.0);
    let mut axes = [0.0; 4];
    for seed in seeds {
        let rows = run(&cfg, &src, kind, seed).unwrap().rows;
        let n = rows.len() as f64;
        let (mut sq, mut thrust, mut torque) = ([0.0; 4], 0.0, 0.0);
        for r in &rows {
            for (a, e) in tracking_errors(r).into_iter().enumerate() {
                itae += r.t * e.abs() * ts / (big_t * big_t) / seeds.len() as f64;
                sq[a] += e * e;
            }
            thrust += ((r.u[0] - hover) / hover).powi(2);
            fz_sq += r.u[0] * r.u[0] * ts / big_t / seeds.len() as f64;
            share += f64::from(u8::from(r.thrust_clamped)) / n / seeds.len() as f64;
            torque += r.u[1].powi(2) + r.u[2].powi(2) + r.u[3].powi(2);
        }
        variation += rows
            .windows(2)
            .map(|w| (w[1].u[0] - w[0].u[0]).abs())
            .sum::<f64>()
            / big_t
            / seeds.len() as f64;
        for a in 0..4 {
            axes[a] += (sq[a] / n).sqrt() / seeds.len() as f64;
        }
        let run_rmse = sq.iter().map(|s| (s / n).sqrt()).sum::<f64>();
        rmse += run_rmse / seeds.len() as f64;
        effort += (run_rmse + 0.1 * (thrust / n).sqrt() + 10.0 * (torque / n).sqrt())
            / seeds.len() as f64;
    }
    assert!(
        effort > rmse * 1.01,
        "the effort terms count: {effort} vs {rmse}"
    );
    for (objective, want) in [
        (Objective::Itae, itae),
        (Objective::Rmse, rmse),
        (Objective::EffortWeighted, effort),
    ] {
        let e = evaluate(&cfg, kind, &[scenario], &seeds, objective).unwrap();
        assert!(
            (e.objective - want).abs() < 1e-12 * want,
            "{objective:?}: {} vs {want} by hand",
            e.objective
        );
        for (name, got, want) in [
            ("effort", e.effort, fz_sq),
            ("limit share", e.limit_share, share),
            ("thrust variation", e.fz_variation, variation),
            ("RMSE x", e.rmse[0], axes[0]),
            ("RMSE y", e.rmse[1], axes[1]),
            ("RMSE z", e.rmse[2], axes[2]),
            ("RMSE psi", e.rmse[3], axes[3]),
        ] {
            assert!(
                (got - want).abs() <= 1e-12 * want.abs(),
                "{name}: {got} vs {want} by hand"
            );
        }
    }
    assert!(share > 0.0 && variation > 0.0, "{share} {variation}");
    // ∫ t |e| dt / T² <= mean |e| <= RMSE on every axis; the square's
    // steps every 10 s keep it well above zero.
    assert!(itae > 1e-3 && itae < rmse, "{itae} vs {rmse}");
}

/// Each objective's name is the one the command line and the TOML take.
#[test]
fn objective_names_are_their_serialised_names() {
    for o in [
        Objective::Target,
        Objective::Rmse,
        Objective::Itae,
        Objective::EffortWeighted,
    ] {
        assert_eq!(serde_json::to_value(o).unwrap(), o.name(), "{o:?}");
    }
}

/// A run that diverges costs `DIVERGED_COST (2 - t / T)` (more the earlier
/// it stops), is counted, and is left out of the objective. A rotor loss
/// from t = 20 s diverges AHSMC-EKF on the square (60 s) and never acts on
/// the set point (15 s).
#[test]
fn a_diverged_run_costs_more_the_earlier_it_stops() {
    use hsmc_sim::faults::{Fault, FaultConfig};
    use hsmc_sim::runner::{duration_of, run};
    use hsmc_sim::user_reference::ReferenceSource;
    use hsmc_studies::tune::DIVERGED_COST;
    let mut cfg = Config::default();
    let loss = FaultConfig::new(
        Fault::RotorLoss {
            rotor: 1,
            loss: 0.1,
        },
        20.0,
        0.0,
    );
    cfg.faults = vec![loss];
    let (kind, seed) = (ControllerKind::Ahsmc, 100);
    let src = ReferenceSource::Scenario(Scenario::Square);
    let stop = run(&cfg, &src, kind, seed)
        .unwrap()
        .divergence
        .expect("a 10 % rotor loss diverges AHSMC-EKF")
        .t;
    let square = evaluate(&cfg, kind, &[Scenario::Square], &[seed], Objective::Rmse).unwrap();
    assert_eq!((square.runs, square.diverged), (1, 1));
    assert!(square.objective.is_nan());
    let want = DIVERGED_COST * (2.0 - stop / duration_of(&cfg, &src));
    assert!(
        (square.cost - want).abs() < 1e-12 * want,
        "{} vs {want}",
        square.cost
    );
    assert!(square.cost > DIVERGED_COST);
    // With the set point beside it: one of two diverged, the objective is
    // the set point's alone, the cost the mean of both.
    let setpoint = evaluate(&cfg, kind, &[Scenario::Setpoint], &[seed], Objective::Rmse).unwrap();
    assert_eq!(setpoint.diverged, 0);
    let both = evaluate(
        &cfg,
        kind,
        &[Scenario::Setpoint, Scenario::Square],
        &[seed],
        Objective::Rmse,
    )
    .unwrap();
    assert_eq!((both.runs, both.diverged), (2, 1));
    assert_eq!(both.objective, setpoint.objective);
    assert!((both.cost - (setpoint.cost + square.cost) / 2.0).abs() < 1e-12 * both.cost);
}

/// Labels name the configuration field and the array elements a gain sets.
#[test]
fn gain_labels_name_the_field_and_elements() {
    let space = search_space(&Config::default(), ControllerKind::Chsmc);
    let labels: Vec<String> = space.iter().map(|g| g.label()).collect();
    assert_eq!(
        labels,
        [
            "chsmc.c1",
            "chsmc.c2",
            "chsmc.c3",
            "chsmc.alpha",
            "chsmc.k",
            "chsmc.eta",
            "position_pd.kp[0,1]",
            "position_pd.kd[0,1]",
            "attitude.c[0,1]",
            "attitude.c[2]",
            "attitude.k[0,1]",
            "attitude.k[2]"
        ]
    );
    // The box: one decade either side of the paper's value.
    for g in &space {
        assert!((g.lower() - g.initial / 10.0).abs() <= 1e-12 * g.initial);
        assert!((g.upper() - g.initial * 10.0).abs() <= 1e-12 * g.initial);
    }
}

/// An array gain sets each of its elements, keeping their ratios to the
/// first: doubling the gain doubles every element it names, and only those.
#[test]
fn an_array_gain_scales_its_elements() {
    let base = Config::default();
    let kind = ControllerKind::Chsmc;
    let space = search_space(&base, kind);
    let j = space
        .iter()
        .position(|g| g.elements.len() > 1)
        .expect("a group gain");
    let mut values: Vec<f64> = space.iter().map(|g| g.initial).collect();
    values[j] *= 2.0;
    let text = toml::to_string(&patch(&base, kind, &space, &values)).unwrap();
    let patched = base.overlay_toml(&text, "p").unwrap();
    let field = |c: &Config| {
        let t = toml::Table::try_from(c.resolve(kind, "square").unwrap().controllers).unwrap();
        t[space[j].section][space[j].field]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_float().unwrap())
            .collect::<Vec<f64>>()
    };
    let (before, after) = (field(&base), field(&patched));
    for i in 0..before.len() {
        let factor = if space[j].elements.contains(&i) {
            2.0
        } else {
            1.0
        };
        assert!(
            (after[i] - factor * before[i]).abs() <= 1e-12 * before[i].abs(),
            "{}[{i}]: {} -> {}",
            space[j].label(),
            before[i],
            after[i]
        );
    }
}
