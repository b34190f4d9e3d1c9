//! The simulator driven through the flight-loop API exactly as firmware
//! drives it: each control period, read the sensor, call
//! `FlightController::step`, send the rotor command; here the sensor and
//! the motors are hsmc's plant and noise.
//!
//! ```sh
//! cargo run --release -p hsmc-cli --example firmware_loop -- \
//!     --scenario square --controller chsmc --seed 1 --out fw.csv [--f32]
//! ```
//!
//! In f64 the CSV is byte-identical to `hsmc run` with the same arguments
//! (tested in crates/hsmc-cli/tests/flight.rs); `--f32` runs the EKF and
//! the controller in single precision against the same f64 plant.

use hsmc_core::controllers::ControllerKind;
use hsmc_core::flight::{FlightController, Measurement};
use hsmc_core::nalgebra::SimdValue;
use hsmc_core::reference::{Reference, Scenario};
use hsmc_core::{Input, Real, State};
use hsmc_sim::config::presets::Preset;
use hsmc_sim::noise::NoiseSources;
use hsmc_sim::output::{csv_header, csv_line};
use hsmc_sim::{LogRow, PlantLog};
use std::io::Write;

fn main() {
    if let Err(e) = run() {
        eprintln!("error: {e}");
        std::process::exit(2);
    }
}

struct Args {
    scenario: Scenario,
    controller: ControllerKind,
    seed: u64,
    out: String,
    f32: bool,
}

fn parse() -> Result<Args, String> {
    let mut a = Args {
        scenario: Scenario::Setpoint,
        controller: ControllerKind::Ahsmc,
        seed: 1,
        out: "firmware_loop.csv".into(),
        f32: false,
    };
    let mut it = std::env::args().skip(1);
    while let Some(flag) = it.next() {
        let mut value = || it.next().ok_or(format!("{flag}: needs a value"));
        match flag.as_str() {
            "--scenario" => {
                let v = value()?;
                a.scenario = Scenario::from_name(&v).ok_or(format!("--scenario: unknown {v}"))?;
            }
            "--controller" => {
                let v = value()?;
                a.controller =
                    ControllerKind::from_name(&v).ok_or(format!("--controller: unknown {v}"))?;
            }
            "--seed" => a.seed = value()?.parse().map_err(|e| format!("--seed: {e}"))?,
            "--out" => a.out = value()?,
            "--f32" => a.f32 = true,
            _ => return Err(format!("unknown flag {flag}")),
        }
    }
    Ok(a)
}

fn run() -> Result<(), String> {
    let a = parse()?;
    let rows = if a.f32 {
        fly::<f32>(&a)?
    } else {
        fly::<f64>(&a)?
    };
    let mut f = std::fs::File::create(&a.out).map_err(|e| format!("--out {}: {e}", a.out))?;
    let mut text = csv_header().join(",");
    text.push('\n');
    let mut line = String::new();
    for r in &rows {
        csv_line(r, &mut line);
        text.push_str(&line);
        text.push('\n');
    }
    f.write_all(text.as_bytes())
        .map_err(|e| format!("--out {}: {e}", a.out))
}

/// The firmware loop, in the float type `T`; logs in f64.
fn fly<T: Real + SimdValue<SimdBool = bool>>(a: &Args) -> Result<Vec<LogRow>, String> {
    let cfg = Preset::Default
        .config()
        .resolve(a.controller, a.scenario.name())
        .map_err(|e| e.to_string())?;
    let sim = &cfg.simulation;
    let plant = sim.plant();
    let ts = sim.ts;
    let mut fc_cfg = cfg.flight_config(a.controller).map_err(|e| e.to_string())?;
    // The same seeded streams as the simulator: measurement noise, the
    // disturbances and the initial estimate error.
    let mut noise = NoiseSources::new(&cfg.noise, a.seed);
    if cfg.initial.sample_estimate_error {
        let e = noise.initial_error(&cfg.ekf.p0);
        for i in 0..12 {
            fc_cfg.initial_estimate[i] += e[i];
        }
    }
    let mut fc = FlightController::<T>::new(&fc_cfg).map_err(|e| e.to_string())?;
    let dim = cfg.ekf.measurement.dim();
    let mut x = State::from(cfg.initial.state);
    let steps = (sim.durations.of(a.scenario) / ts).round() as usize;
    let mut rows = Vec::with_capacity(steps + 1);
    for k in 0..=steps {
        let t = k as f64 * ts;
        // Sensor → flight controller → motors.
        let y = noise.measure(&x, dim);
        let r = a.scenario.sample(t);
        let cmd = fc.step(&Measurement::full(y.map(T::lit)), &r.cast(), T::lit(ts));
        let u = Input::new(cmd.fz, cmd.torque[0], cmd.torque[1], cmd.torque[2]).map(T::to_f64);
        let out = fc.output();
        rows.push(LogRow {
            t,
            x,
            x_hat: fc.estimate().map(T::to_f64),
            y,
            reference: r,
            attitude_ref: out.attitude_ref.map(T::to_f64),
            u_cmd: out.u.map(T::to_f64),
            u,
            w: cmd.rotor_speed.map(T::to_f64),
            thrust_clamped: fc.actuators().thrust_clamped,
            rotor_saturated: fc.actuators().rotor_saturated,
            surfaces: out.surfaces.values.map(T::to_f64),
            n_surfaces: out.surfaces.len,
            s_top: out.top.map(T::to_f64),
            lyapunov: out.lyapunov.map(T::to_f64),
            nis: fc.nis().to_f64(),
            nees: None,
            ekf_status: fc.update_status(),
            plant: PlantLog::NONE,
        });
        if k == steps {
            break;
        }
        x = plant.advance(&x, &u, &cfg.vehicle, &noise.disturbance());
        if !x.iter().all(|v| v.is_finite()) {
            return Err(format!("the plant diverged at t = {t} s"));
        }
    }
    Ok(rows)
}
