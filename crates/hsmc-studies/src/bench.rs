//! Quick speed measurements for `hsmc bench` (the criterion benches in
//! `benches/` measure the same things more carefully).

use hsmc_core::controllers::{AnyController, Controller, ControllerKind};
use hsmc_core::ekf::{Ekf, MeasurementModel};
use hsmc_core::model::{integrate_with, Disturbance};
use hsmc_core::reference::Scenario;
use hsmc_sim::config::Config;
use hsmc_sim::montecarlo::{run_batch, Perturbation};
use hsmc_sim::runner::{run_spec, Log};
use hsmc_sim::sim::{LogRow, RunSpec};
use hsmc_sim::user_reference::ReferenceSource;
use serde::Serialize;
use std::hint::black_box;
use std::time::Instant;

/// A recorded closed-loop trajectory to replay in the timing loops, so the
/// timed code sees realistic states.
pub fn sample_rows(kind: ControllerKind, measurement: MeasurementModel) -> Vec<LogRow> {
    let mut cfg = Config::default();
    cfg.ekf.measurement = measurement;
    let src = ReferenceSource::Scenario(Scenario::Square);
    let spec = RunSpec::new(&cfg, kind, &src, 20.0);
    run_spec(&spec, Log::Keep).rows
}

/// Median over `batches` of the mean time per call of `f` over `per_batch` calls.
pub fn median_ns(batches: usize, per_batch: usize, mut f: impl FnMut(usize)) -> f64 {
    let mut v: Vec<f64> = (0..batches)
        .map(|_| {
            let t = Instant::now();
            for i in 0..per_batch {
                f(i);
            }
            t.elapsed().as_nanos() as f64 / per_batch as f64
        })
        .collect();
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// ns for one control step: EKF update + controller (PD-SMC + position law) + EKF predict.
pub fn control_step_ns(kind: ControllerKind, measurement: MeasurementModel) -> f64 {
    let rows = sample_rows(kind, measurement);
    let mut cfg = Config::default();
    cfg.ekf.measurement = measurement;
    let mut ekf = Ekf::new(cfg.vehicle, &cfg.ekf, rows[0].x_hat);
    let mut ctrl = AnyController::new(kind, &cfg.controllers, &cfg.vehicle, cfg.simulation.ts);
    let n = rows.len();
    median_ns(21, 2000, |i| {
        let r = &rows[i % n];
        let _ = black_box(ekf.update(black_box(&r.y)));
        let out = ctrl.update(&ekf.x, &r.reference);
        ekf.predict(black_box(&r.u), 0.01);
        black_box(out);
    })
}

/// ns for one control period of the plant (RK4, configured sub-steps).
pub fn plant_period_ns() -> f64 {
    let cfg = Config::default();
    let rows = sample_rows(ControllerKind::Ahsmc, MeasurementModel::Full);
    let n = rows.len();
    let d = Disturbance::default();
    median_ns(21, 2000, |i| {
        let r = &rows[i % n];
        black_box(integrate_with(
            cfg.simulation.integrator,
            black_box(&r.x),
            &r.u,
            &cfg.vehicle,
            &d,
            0.01,
            cfg.simulation.substeps,
        ));
    })
}

/// (ms of a run that picks the AVX2 copy of the loop where the CPU has
/// AVX2, ms of one on the baseline copy) for one scenario with the default
/// configuration, rows kept in memory and the metrics accumulated,
/// timed alternately so that both see the same machine phase.
pub fn scenario_pair_ms(s: Scenario, kind: ControllerKind) -> (f64, f64) {
    let cfg = Config::default();
    let src = ReferenceSource::Scenario(s);
    let spec = RunSpec::new(&cfg, kind, &src, cfg.simulation.durations.of(s));
    let steps = (spec.duration / cfg.simulation.ts).round() as usize + 1;
    let time = |baseline: bool| {
        let t = Instant::now();
        let mut rows = Vec::with_capacity(steps);
        let spec = spec.baseline_isa(baseline);
        let r = run_spec(&spec, Log::Stream(&mut |r| rows.push(*r)));
        black_box((r.metrics, rows));
        t.elapsed().as_secs_f64() * 1e3
    };
    let (mut a, mut b) = (Vec::new(), Vec::new());
    for _ in 0..7 {
        a.push(time(false));
        b.push(time(true));
    }
    a.sort_by(f64::total_cmp);
    b.sort_by(f64::total_cmp);
    (a[a.len() / 2], b[b.len() / 2])
}

/// Monte Carlo throughput on scenario 3 with all cores (runs per second).
pub fn montecarlo_runs_per_second(kind: ControllerKind, runs: usize) -> f64 {
    let cfg = Config::default();
    let src = ReferenceSource::Scenario(Scenario::Square);
    let t = Instant::now();
    black_box(run_batch(
        &cfg,
        &src,
        kind,
        1,
        0..runs,
        &Perturbation::default(),
        &|| {},
    ));
    runs as f64 / t.elapsed().as_secs_f64()
}

/// Monte Carlo throughput in lanes and one run at a time, alternately
/// five times each (medians: the machine's speed may drift), and the lane
/// width used.
pub fn montecarlo_pair(kind: ControllerKind) -> (f64, f64, usize) {
    let runs = 4 * rayon::current_num_threads().max(1) * 8;
    let was = hsmc_sim::sim::lanes::enabled();
    hsmc_sim::sim::lanes::set_enabled(true);
    let width = hsmc_sim::sim::lanes::width();
    let (mut a, mut b) = (Vec::new(), Vec::new());
    for _ in 0..5 {
        hsmc_sim::sim::lanes::set_enabled(true);
        a.push(montecarlo_runs_per_second(kind, runs));
        hsmc_sim::sim::lanes::set_enabled(false);
        b.push(montecarlo_runs_per_second(kind, runs));
    }
    hsmc_sim::sim::lanes::set_enabled(was);
    a.sort_by(f64::total_cmp);
    b.sort_by(f64::total_cmp);
    (a[a.len() / 2], b[b.len() / 2], width)
}

#[derive(Clone, Debug, Serialize)]
pub struct BenchReport {
    pub threads: usize,
    /// By `"<controller>/<full|pose>"`.
    pub ns_per_control_step: std::collections::BTreeMap<String, f64>,
    pub ns_per_plant_period: f64,
    /// By scenario (AHSMC, logging to memory).
    pub ms_per_scenario: std::collections::BTreeMap<String, f64>,
    /// The same with the baseline (SSE2) copy of the loop, timed alternately
    /// with it (equal to it on CPUs without AVX2).
    pub ms_per_scenario_baseline: std::collections::BTreeMap<String, f64>,
    /// Scenario 3, AHSMC, all cores, runs side by side in SIMD lanes
    /// (`montecarlo_lanes` of them; 1: this CPU has none, the scalar loop).
    pub runs_per_second_montecarlo: f64,
    /// The same batch one run at a time (`--no-simd`), timed alternately.
    pub runs_per_second_montecarlo_scalar: f64,
    pub montecarlo_lanes: usize,
}

/// Everything `hsmc bench` prints (about ten seconds).
pub fn run_all() -> BenchReport {
    // Let the CPU leave its idle clock before anything is timed.
    let warm = Instant::now();
    while warm.elapsed().as_millis() < 500 {
        black_box(control_step_ns(ControllerKind::Pid, MeasurementModel::Pose));
    }
    let mut steps = std::collections::BTreeMap::new();
    for k in ControllerKind::ALL {
        for (m, name) in [
            (MeasurementModel::Full, "full"),
            (MeasurementModel::Pose, "pose"),
        ] {
            steps.insert(format!("{}/{name}", k.name()), control_step_ns(k, m));
        }
    }
    let mut scen = std::collections::BTreeMap::new();
    let mut scen_base = std::collections::BTreeMap::new();
    for s in Scenario::ALL {
        let (a, b) = scenario_pair_ms(s, ControllerKind::Ahsmc);
        scen.insert(s.name().to_string(), a);
        scen_base.insert(s.name().to_string(), b);
    }
    let (lanes, scalar, width) = montecarlo_pair(ControllerKind::Ahsmc);
    BenchReport {
        threads: rayon::current_num_threads(),
        ns_per_control_step: steps,
        ns_per_plant_period: plant_period_ns(),
        ms_per_scenario: scen,
        ms_per_scenario_baseline: scen_base,
        runs_per_second_montecarlo: lanes,
        runs_per_second_montecarlo_scalar: scalar,
        montecarlo_lanes: width,
    }
}
