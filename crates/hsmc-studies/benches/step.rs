//! criterion benchmarks: `cargo bench -p hsmc-studies`. Results and the machine
//! are in BENCHMARKS.md.

use criterion::{criterion_group, criterion_main, BatchSize, Criterion};
use hsmc_core::controllers::{AnyController, Controller, ControllerKind};
use hsmc_core::ekf::{Ekf, EkfImplementation, MeasurementModel};
use hsmc_core::model::{integrate, Disturbance};
use hsmc_core::nalgebra::Vector3;
use hsmc_core::reference::Scenario;
use hsmc_core::rigid_body::{self, airframes, RigidState};
use hsmc_sim::runner::{run_spec, Log};
use hsmc_sim::sim::RunSpec;
use hsmc_sim::user_reference::ReferenceSource;
use hsmc_sim::Config;
use hsmc_studies::bench::sample_rows;
use std::hint::black_box;

fn ekf_step(c: &mut Criterion) {
    let mut g = c.benchmark_group("ekf_step");
    for (meas, mname) in [
        (MeasurementModel::Full, "full"),
        (MeasurementModel::Pose, "pose"),
    ] {
        let rows = sample_rows(ControllerKind::Ahsmc, meas);
        for (imp, iname) in [
            (EkfImplementation::Structured, "structured"),
            (EkfImplementation::Dense, "dense"),
        ] {
            let mut cfg = Config::default();
            cfg.ekf.measurement = meas;
            cfg.ekf.implementation = imp;
            let mut ekf = Ekf::new(cfg.vehicle, &cfg.ekf, rows[0].x_hat);
            let mut i = 0;
            g.bench_function(format!("{mname}/{iname}"), |b| {
                b.iter(|| {
                    let r = &rows[i % rows.len()];
                    i += 1;
                    let _ = black_box(ekf.update(black_box(&r.y)));
                    ekf.predict(black_box(&r.u), 0.01);
                })
            });
        }
    }
    g.finish();
}

fn controller_law(c: &mut Criterion) {
    let mut g = c.benchmark_group("controller_law");
    let cfg = Config::default();
    for kind in ControllerKind::ALL {
        let rows = sample_rows(kind, MeasurementModel::Full);
        let mut ctrl = AnyController::new(kind, &cfg.controllers, &cfg.vehicle, cfg.simulation.ts);
        let mut i = 0;
        g.bench_function(kind.name(), |b| {
            b.iter(|| {
                let r = &rows[i % rows.len()];
                i += 1;
                black_box(ctrl.update(black_box(&r.x_hat), &r.reference))
            })
        });
    }
    g.finish();
}

fn control_step(c: &mut Criterion) {
    let mut g = c.benchmark_group("control_step");
    for kind in ControllerKind::ALL {
        for (meas, mname) in [
            (MeasurementModel::Full, "full"),
            (MeasurementModel::Pose, "pose"),
        ] {
            let rows = sample_rows(kind, meas);
            let mut cfg = Config::default();
            cfg.ekf.measurement = meas;
            let mut ekf = Ekf::new(cfg.vehicle, &cfg.ekf, rows[0].x_hat);
            let mut ctrl =
                AnyController::new(kind, &cfg.controllers, &cfg.vehicle, cfg.simulation.ts);
            let mut i = 0;
            g.bench_function(format!("{}/{mname}", kind.name()), |b| {
                b.iter(|| {
                    let r = &rows[i % rows.len()];
                    i += 1;
                    let _ = ekf.update(black_box(&r.y));
                    let out = ctrl.update(&ekf.x, &r.reference);
                    ekf.predict(&r.u, 0.01);
                    black_box(out)
                })
            });
        }
    }
    g.finish();
}

fn plant(c: &mut Criterion) {
    let cfg = Config::default();
    let rows = sample_rows(ControllerKind::Ahsmc, MeasurementModel::Full);
    let mut i = 0;
    c.bench_function("plant_period_rk4_10", |b| {
        b.iter(|| {
            let r = &rows[i % rows.len()];
            i += 1;
            black_box(integrate(
                black_box(&r.x),
                &r.u,
                &cfg.vehicle,
                &Disturbance::default(),
                0.01,
                10,
            ))
        })
    });
    // The rigid-body plant over the same period: the Hummingbird with its
    // aerodynamics and motors, ten 1 ms RK4 sub-steps.
    let a = airframes::hummingbird();
    let h = a.hover_speed();
    let mut s = RigidState::at_rest(Vector3::new(0.0, 0.0, 1.0), h);
    let cmds = [
        [1.02 * h, 0.98 * h, 1.01 * h, 0.99 * h],
        [0.99 * h, 1.01 * h, 0.98 * h, 1.02 * h],
    ];
    let wind = Vector3::new(2.0, -1.0, 0.0);
    let mut k = 0;
    c.bench_function("rigid_body_period_rk4_10", |b| {
        b.iter(|| {
            k += 1;
            s = rigid_body::step(
                &a,
                black_box(&s),
                &cmds[k % 2],
                &wind,
                &Disturbance::default(),
                0.01,
                10,
            );
            black_box(&s);
        })
    });
}

fn scenario(c: &mut Criterion) {
    let mut g = c.benchmark_group("scenario_60s");
    g.sample_size(20);
    let cfg = Config::default();
    let src = ReferenceSource::Scenario(Scenario::Square);
    let spec = |kind| RunSpec::new(&cfg, kind, &src, 60.0);
    g.bench_function("square/ahsmc/logged", |b| {
        b.iter(|| black_box(run_spec(&spec(ControllerKind::Ahsmc), Log::Keep)))
    });
    g.bench_function("square/ahsmc/unlogged", |b| {
        b.iter_batched(
            || 0.0f64,
            |mut acc| {
                let _ = run_spec(
                    &spec(ControllerKind::Ahsmc),
                    Log::Stream(&mut |r| acc += r.x[0]),
                );
                black_box(acc)
            },
            BatchSize::SmallInput,
        )
    });
    g.finish();
}

/// One simulated second of each estimator: the paper's EKF at 100 Hz
/// (update and prediction with the full measurement), and the IMU EKF at
/// 500 Hz with each suite's measurements at their rates and delays.
fn estimator_second(c: &mut Criterion) {
    use hsmc_core::ins::{Ins, Nav};
    use hsmc_sim::sensors::{AidingSensors, Imu, SensorSuite, Truth};
    let mut g = c.benchmark_group("estimator_second");
    let rows = sample_rows(ControllerKind::Ahsmc, MeasurementModel::Full);
    let cfg = Config::default();
    let mut ekf = Ekf::new(cfg.vehicle, &cfg.ekf, rows[0].x_hat);
    let mut i = 0;
    g.bench_function("paper_ekf_100hz", |b| {
        b.iter(|| {
            for _ in 0..100 {
                let r = &rows[i % rows.len()];
                i += 1;
                let _ = black_box(ekf.update(black_box(&r.y)));
                ekf.predict(black_box(&r.u), 0.01);
            }
        })
    });
    for suite in [SensorSuite::Mocap, SensorSuite::Gps] {
        let text = format!(
            "[vehicle]\nairframe = \"hummingbird\"\n[plant]\nmodel = \"rigid-body\"\n\
             [sensors]\nsuite = \"{}\"\n[estimator]\nkind = \"imu\"\n",
            suite.name()
        );
        let cfg = Config::default().overlay_toml(&text, "bench").unwrap();
        // Ten seconds of sensor data, replayed second after second.
        let rate = cfg.sensors.imu.rate;
        let mut imu = Imu::new(&cfg.sensors.imu, 1);
        let mut aiding = AidingSensors::new(&cfg.sensors, true, 1);
        let mut data = Vec::new();
        for k in 1..=(10.0 * rate) as usize {
            let t = k as f64 / rate;
            let x = Truth {
                t,
                gyro: Vector3::zeros(),
                accel: Vector3::new(0.0, 0.0, cfg.vehicle.gravity),
                p: Vector3::new(0.0, 0.0, 1.0),
                v: Vector3::zeros(),
                q: [1.0, 0.0, 0.0, 0.0],
            };
            let s = imu.sample(&x);
            aiding.observe(&x, 1.0 / rate);
            let mut aids = Vec::new();
            while let Some(a) = aiding.arrived(t) {
                aids.push(a);
            }
            data.push((s, aids));
        }
        let ins_cfg = hsmc_sim::sim::onboard::ins_config(&cfg);
        let mut ins: Ins = Ins::new(ins_cfg, Nav::default(), 0.0);
        let mut second = 0usize;
        g.bench_function(format!("imu_ekf_500hz_{}", suite.name()), |b| {
            b.iter(|| {
                let chunk = second % 10;
                if chunk == 0 {
                    ins = Ins::new(ins_cfg, Nav::default(), 0.0);
                }
                second += 1;
                for (s, aids) in &data[chunk * rate as usize..(chunk + 1) * rate as usize] {
                    let _ = ins.push_imu(black_box(s));
                    ins.push_aidings(black_box(aids));
                }
                black_box(ins.estimate())
            })
        });
    }
    g.finish();
}

criterion_group!(
    benches,
    estimator_second,
    ekf_step,
    controller_law,
    control_step,
    plant,
    scenario
);
criterion_main!(benches);
