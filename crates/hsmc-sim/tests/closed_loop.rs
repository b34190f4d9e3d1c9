//! Closed-loop behaviour of every controller on every scenario with the
//! default (corrected) configuration.

use hsmc_core::controllers::{top_surface, ControllerKind};
use hsmc_core::reference::Scenario;
use hsmc_sim::runner::{run, RunResult};
use hsmc_sim::user_reference::ReferenceSource;
use hsmc_sim::Config;

fn run_default(s: Scenario, k: ControllerKind) -> RunResult {
    run(&Config::default(), &ReferenceSource::Scenario(s), k, 1).unwrap()
}

#[test]
fn all_fifteen_runs_finish_without_nan() {
    for s in Scenario::ALL {
        for k in ControllerKind::defaults(false) {
            let r = run_default(s, k);
            assert!(
                r.divergence.is_none(),
                "{} on {}: {:?}",
                k.name(),
                s.name(),
                r.divergence
            );
            let expected = (s.duration() / 0.01).round() as usize + 1;
            assert_eq!(r.rows.len(), expected, "{} on {}", k.name(), s.name());
            for row in &r.rows {
                assert!(row
                    .x
                    .iter()
                    .chain(row.x_hat.iter())
                    .chain(row.u.iter())
                    .all(|v| v.is_finite()));
            }
        }
    }
}

/// Final position error per axis: < 0.05 m for the HSMCs, < 0.1 m for the
/// baselines (SO-SMC chatters by design), on the step scenarios.
#[test]
fn step_scenarios_converge() {
    for s in [Scenario::Setpoint, Scenario::Square] {
        for k in ControllerKind::defaults(false) {
            let m = run_default(s, k).metrics.unwrap();
            let bound = if k.is_hsmc() { 0.05 } else { 0.1 };
            for (a, name) in ["x", "y", "z"].iter().enumerate() {
                let e = m.axis(a).final_error.abs();
                assert!(
                    e < bound,
                    "{} on {}: final |e_{name}| = {e} >= {bound}",
                    k.name(),
                    s.name()
                );
            }
        }
    }
}

/// Each HSMC's top surface, evaluated on the true state, reaches the
/// boundary layer |S| <= 1 after every reference change, before the next
/// one, and stays in it; the Lyapunov value V = S²/2 decreases at every step
/// where |S| > 1 and the thrust is not clamped (outside reference jumps).
/// The true state is used because the logged S is computed from the
/// estimate, whose noise (c4 = 10 times the z noise for the IHSMC) moves S
/// by about 0.01 per step, a third of its decrease per step near |S| = 4.
#[test]
fn top_surface_reaches_the_boundary_layer_and_lyapunov_decreases() {
    let cfg = Config::default();
    for s in [Scenario::Setpoint, Scenario::Square, Scenario::Trajectory] {
        for k in ControllerKind::ALL.into_iter().filter(|k| k.is_hsmc()) {
            let r = run_default(s, k);
            let rows = &r.rows;
            let st: Vec<f64> = rows
                .iter()
                .map(|row| top_surface(k, &cfg.controllers, &row.x, &row.reference).unwrap())
                .collect();
            let jumps: Vec<usize> = (1..rows.len())
                .filter(|&i| rows[i].reference.pos != rows[i - 1].reference.pos && s.is_stepwise())
                .collect();
            let mut starts = vec![0];
            starts.extend(&jumps);
            for (n, &k0) in starts.iter().enumerate() {
                let end = starts.get(n + 1).copied().unwrap_or(rows.len());
                let reach = (k0..end).find(|&i| st[i].abs() <= 1.0);
                let reach = reach.unwrap_or_else(|| {
                    panic!(
                        "{} on {}: |S| never reaches 1 after t = {}",
                        k.name(),
                        s.name(),
                        rows[k0].t
                    )
                });
                let after_max = (reach..end).map(|i| st[i].abs()).fold(0.0, f64::max);
                assert!(
                    after_max <= 1.0,
                    "{} on {}: |S| = {after_max} left the boundary layer after t = {}",
                    k.name(),
                    s.name(),
                    rows[reach].t
                );
            }
            let mut checked = 0;
            for i in 1..rows.len() {
                let (v0, v1) = (0.5 * st[i - 1] * st[i - 1], 0.5 * st[i] * st[i]);
                if st[i - 1].abs() > 1.0 && !jumps.contains(&i) && !rows[i - 1].thrust_clamped {
                    assert!(
                        v1 < v0,
                        "{} on {}: V rose from {v0} to {v1} at t = {} with |S| > 1",
                        k.name(),
                        s.name(),
                        rows[i].t
                    );
                    checked += 1;
                }
            }
            if s.is_stepwise() {
                assert!(
                    checked > 10,
                    "{} on {}: only {checked} steps with |S| > 1",
                    k.name(),
                    s.name()
                );
            }
            // The logged (estimated) surface and Lyapunov value are consistent.
            for row in rows {
                let sh = row.s_top.unwrap();
                assert!((row.lyapunov.unwrap() - 0.5 * sh * sh).abs() < 1e-12);
            }
        }
    }
}

#[test]
fn same_seed_is_bit_identical_and_other_seeds_differ() {
    let cfg = Config::default();
    let refsrc = ReferenceSource::Scenario(Scenario::Square);
    for k in ControllerKind::ALL {
        let a = run(&cfg, &refsrc, k, 7).unwrap();
        let b = run(&cfg, &refsrc, k, 7).unwrap();
        let c = run(&cfg, &refsrc, k, 8).unwrap();
        assert!(a.rows.iter().zip(&b.rows).all(|(p, q)| p
            .x
            .as_slice()
            .iter()
            .zip(q.x.as_slice())
            .all(|(u, v)| u.to_bits() == v.to_bits())));
        assert_eq!(a.rows, b.rows);
        assert_ne!(a.rows, c.rows);
    }
}

/// The paper-table attitude D gain of the PID baseline (0.4) is unstable at
/// Ts = 0.01 s; the default uses 0.25 (docs/deviations.md). This keeps the
/// evidence reproducible.
#[test]
fn pid_with_the_paper_table_attitude_d_gain_diverges() {
    let mut cfg = Config::default();
    cfg.controllers.pid.kd_att = [0.4, 0.4, 0.3];
    let r = run(
        &cfg,
        &ReferenceSource::Scenario(Scenario::Setpoint),
        ControllerKind::Pid,
        1,
    )
    .unwrap();
    let d = r.divergence.expect("kd = 0.4 must diverge");
    assert!(d.t < 1.0, "{d}");
    assert!(!r.rows.is_empty(), "rows before the divergence are kept");
}

#[test]
fn divergence_stops_with_a_message_and_keeps_rows() {
    let mut cfg = Config::default();
    cfg.noise.torque_bias = [0.5, 0.0, 0.0];
    let r = run(
        &cfg,
        &ReferenceSource::Scenario(Scenario::Setpoint),
        ControllerKind::Ahsmc,
        1,
    )
    .unwrap();
    let d = r
        .divergence
        .expect("a 0.5 N·m roll torque must flip the vehicle");
    assert!(d.to_string().contains("diverged at t ="), "{d}");
    assert_eq!(r.rows.len(), (d.t / 0.01).round() as usize);
    assert!(r.metrics.is_some());
}

#[test]
fn rotor_limits_clamp_and_show_in_the_log() {
    let mut cfg = Config::default();
    cfg.rotors.limits = true;
    // IHSMC asks for the full 50 N at take-off: more than 4 kt w_max² = 34 N.
    let r = run(
        &cfg,
        &ReferenceSource::Scenario(Scenario::Setpoint),
        ControllerKind::Ihsmc,
        1,
    )
    .unwrap();
    let sat: Vec<_> = r.rows.iter().filter(|row| row.rotor_saturated).collect();
    assert!(!sat.is_empty(), "the take-off needs more than 1000 rad/s");
    for row in &sat {
        assert!(row
            .w
            .iter()
            .all(|&w| w <= cfg.rotors.w_max + 1e-9 && w >= cfg.rotors.w_min - 1e-9));
    }
    assert!(sat
        .iter()
        .any(|row| (row.u[0] - row.u_cmd[0].clamp(0.0, 50.0)).abs() > 1e-6));
}

/// A replayed noise sequence replaces the seeded draws: the measurement is
/// the true state plus the replayed sample in every component, whatever the
/// seed, and zero past the sequence's end.
#[test]
fn replayed_noise_overrides_the_seed() {
    use hsmc_sim::runner::{run_spec, Log};
    use hsmc_sim::sim::RunSpec;
    let cfg = Config::paper()
        .resolve(ControllerKind::Pid, "setpoint")
        .unwrap();
    let src = ReferenceSource::Scenario(Scenario::Setpoint);
    let replay = [1e-3, -2e-3, 5e-4];
    let rows_for = |seed| {
        let spec = RunSpec::new(&cfg, ControllerKind::Pid, &src, 0.05)
            .seed(seed)
            .noise_replay(Some(&replay));
        run_spec(&spec, Log::Keep).rows
    };
    let (a, b) = (rows_for(1), rows_for(2));
    assert_eq!(a, b);
    for (k, row) in a.iter().enumerate() {
        let n = replay.get(k).copied().unwrap_or(0.0);
        for i in 0..12 {
            assert!(
                (row.y[i] - row.x[i] - n).abs() < 1e-15,
                "step {k} component {i}"
            );
        }
    }
}

/// The AVX2 copy of the loop that a run picks on CPUs with AVX2 gives
/// bit-identical runs to the baseline copy (no fused multiply-add, and
/// vector width does not change IEEE arithmetic), for every controller,
/// both presets and both measurement models. (On a CPU without AVX2 both
/// calls run the baseline and the test holds trivially.)
#[test]
fn avx2_and_baseline_loops_are_bit_identical() {
    use hsmc_core::ekf::MeasurementModel;
    use hsmc_sim::runner::{run_spec, Log};
    use hsmc_sim::sim::RunSpec;
    let src = ReferenceSource::Scenario(Scenario::Square);
    for preset in [Config::default(), Config::paper()] {
        for measurement in [MeasurementModel::Full, MeasurementModel::Pose] {
            if preset.ekf.variant == hsmc_core::ekf::EkfVariant::Published
                && measurement == MeasurementModel::Pose
            {
                continue;
            }
            for kind in ControllerKind::ALL {
                let mut cfg = preset.resolve(kind, "square").unwrap();
                cfg.ekf.measurement = measurement;
                let spec = RunSpec::new(&cfg, kind, &src, 12.0).seed(5);
                let (mut a, mut b) = (Vec::new(), Vec::new());
                let ra = run_spec(&spec, Log::Stream(&mut |r| a.push(*r)));
                let rb = run_spec(&spec.baseline_isa(true), Log::Stream(&mut |r| b.push(*r)));
                // Debug text: a divergence on a NaN is the same NaN.
                assert_eq!(
                    format!("{:?}", ra.divergence),
                    format!("{:?}", rb.divergence)
                );
                assert_eq!(a.len(), b.len());
                for (x, y) in a.iter().zip(&b) {
                    assert!(
                        x.x.iter()
                            .zip(y.x.iter())
                            .all(|(p, q)| p.to_bits() == q.to_bits())
                            && x.u
                                .iter()
                                .zip(y.u.iter())
                                .all(|(p, q)| p.to_bits() == q.to_bits())
                            && x.x_hat
                                .iter()
                                .zip(y.x_hat.iter())
                                .all(|(p, q)| p.to_bits() == q.to_bits()),
                        "{} t = {}",
                        kind.name(),
                        x.t
                    );
                }
            }
        }
    }
}
