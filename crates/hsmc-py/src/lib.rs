//! The native part of the Python package `hsmc` (`hsmc._native`): the
//! simulator's runs and batches (the GIL released, all cores), the flight
//! controller, the plant and the references. The package's Python layer
//! (`python/hsmc`) checks and converts the arguments, documents the API and
//! gives the results their types; everything here takes them positionally.

use hsmc_core::controllers::ControllerKind;
use hsmc_core::params::AirframeName;
use hsmc_sim::arguments::{self, Argument, ScenarioChoice, Setup};
use hsmc_sim::config::presets::Preset;
use hsmc_sim::config::{Config, EstimatorKind, PlantModel, SensorSuite};
use hsmc_sim::montecarlo::Perturbation;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use std::path::Path;

mod flight;
mod flight_imu;
mod plant;
mod rigid;
mod runs;
mod step;
mod studies;

pub(crate) fn err(msg: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(hsmc_sim::error::tidy_message(&msg.to_string()))
}

/// Where a configuration comes from, as the Python layer sorted it:
/// `(preset, kind, text, faults, duration, airframe, plant)` with kind
/// "none", "path", "toml" or "json" and `text` the path or the text.
#[derive(FromPyObject)]
pub(crate) struct Source(
    String,
    String,
    String,
    Vec<String>,
    Option<f64>,
    Option<String>,
    Option<String>,
    Option<String>,
    Option<String>,
);

pub(crate) fn preset(name: &str) -> PyResult<Preset> {
    Preset::from_name(name).ok_or_else(|| err(format!("preset: unknown '{name}' (default, paper)")))
}

/// `base` with the configuration `text` of `kind` over it; `airframe=`,
/// if given, wins over the configuration's own `[vehicle] airframe`.
fn overlay(base: Config, kind: &str, text: &str, airframe: Option<&str>) -> PyResult<Config> {
    match kind {
        "none" => Ok(base),
        "path" => base.overlay_file_as(Path::new(text), airframe).map_err(err),
        "toml" => base.overlay_toml_as(text, "config", airframe).map_err(err),
        "json" => {
            // A dict, through JSON into TOML text: the same parser and
            // checks as a TOML string, so both give the same configuration.
            let table: toml::Table =
                serde_json::from_str(text).map_err(|e| err(format!("config: {e}")))?;
            let toml = toml::to_string(&table).map_err(|e| err(format!("config: {e}")))?;
            base.overlay_generated(&toml, "config", airframe)
                .map_err(err)
        }
        other => Err(err(format!("config: unknown source kind '{other}'"))),
    }
}

/// The preset of `src` as its airframe: what its configuration goes over
/// (the airframe lies under it, as the CLI's `--airframe`).
fn base_of(src: &Source) -> PyResult<Config> {
    let airframe = src
        .5
        .as_deref()
        .map(|a| {
            AirframeName::from_name(a).ok_or_else(|| {
                err(format!(
                    "airframe: unknown '{a}' (paper, crazyflie, hummingbird)"
                ))
            })
        })
        .transpose()?;
    arguments::with_airframe(preset(&src.0)?.config(), airframe, None)
        .map_err(|e| err(format!("airframe: {e}")))
}

/// The configuration of `src` as a rigid body: the plant model laid under
/// it too, so that it may set the rigid body's `[plant]` (`tau_m`, `aero`).
pub(crate) fn rigid_config(src: &Source) -> PyResult<Config> {
    let base = base_of(src)?
        .overlay_toml("[plant]\nmodel = \"rigid-body\"\n", "plant")
        .map_err(err)?;
    overlay(base, &src.1, &src.2, src.5.as_deref())
}

/// The configuration of `src`, the reference of `scenario` and the one
/// plant perturbation of `perturb` or of the fault rows, as the CLI does.
pub(crate) fn setup(
    src: &Source,
    scenario: Option<&str>,
    perturb: Option<Perturbation>,
) -> PyResult<Setup> {
    let Source(_, kind, text, faults, duration, _, plant, sensors, estimator) = src;
    let cfg = overlay(base_of(src)?, kind, text, src.5.as_deref())?;
    let names: Vec<&str> = faults.iter().map(String::as_str).collect();
    let choice = scenario
        .map(|s| {
            ScenarioChoice::from_name(s).ok_or_else(|| {
                err(format!(
                    "scenario: unknown '{s}' ({})",
                    ScenarioChoice::NAMES
                ))
            })
        })
        .transpose()?;
    let plant = arguments::PlantChoice {
        model: plant.as_deref().map(plant_model).transpose()?,
        airframe: None,
        sensors: sensors.as_deref().map(sensor_suite).transpose()?,
        estimator: estimator
            .as_deref()
            .map(|e| {
                EstimatorKind::from_name(e).ok_or_else(|| {
                    err(format!(
                        "estimator: unknown '{e}' ({})",
                        EstimatorKind::names()
                    ))
                })
            })
            .transpose()?,
    };
    arguments::setup(&cfg, plant, &names, choice, *duration, perturb).map_err(|e| {
        let name = match e.argument() {
            Argument::Plant => "plant",
            Argument::Airframe => "airframe",
            Argument::Sensors => "sensors",
            Argument::Faults => "faults",
            Argument::CustomScenario => "scenario custom",
            Argument::Duration => "duration",
            Argument::Perturb => "perturb",
        };
        err(format!("{name}: {e}"))
    })
}

/// Runs `f` without the GIL, on `jobs` threads (None: all cores), while
/// this thread polls Python's signal handlers every 50 ms: on Ctrl-C the
/// batch runner stops at its next group (`hsmc_sim::batch::cancel`), the
/// work is dropped and KeyboardInterrupt raised here, within a second.
/// Every call that can run long goes through here, so none can forget it;
/// a signal pending when the work ends is raised before any result (or
/// numpy array) is built.
pub(crate) fn interruptible<T: Send>(
    py: Python<'_>,
    jobs: Option<usize>,
    f: impl FnOnce() -> T + Send,
) -> PyResult<T> {
    use std::sync::atomic::{AtomicBool, Ordering};
    use std::time::{Duration, Instant};
    let pool = pool(jobs)?;
    let done = AtomicBool::new(false);
    std::thread::scope(|scope| {
        let handle = scope.spawn(|| {
            let out = match &pool {
                None => f(),
                Some(p) => p.install(f),
            };
            done.store(true, Ordering::Release);
            out
        });
        loop {
            py.allow_threads(|| {
                let t0 = Instant::now();
                while !done.load(Ordering::Acquire) && t0.elapsed() < Duration::from_millis(50) {
                    std::thread::sleep(Duration::from_millis(1));
                }
            });
            let finished = done.load(Ordering::Acquire);
            if let Err(e) = py.check_signals() {
                hsmc_sim::batch::cancel();
                // The work may end in a panic on its incomplete outputs:
                // discarded with them.
                let _ = py.allow_threads(|| handle.join());
                hsmc_sim::batch::clear_cancel();
                return Err(e);
            }
            if finished {
                return match py.allow_threads(|| handle.join()) {
                    Ok(v) => Ok(v),
                    Err(p) => std::panic::resume_unwind(p),
                };
            }
        }
    })
}

/// A pool of `jobs` threads (None: rayon's global pool, all cores).
pub(crate) fn pool(jobs: Option<usize>) -> PyResult<Option<rayon::ThreadPool>> {
    jobs.map(|j| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(j)
            .build()
            .map_err(err)
    })
    .transpose()
}

pub(crate) fn plant_model(name: &str) -> PyResult<PlantModel> {
    PlantModel::from_name(name).ok_or_else(|| {
        let names: Vec<_> = PlantModel::ALL.iter().map(|m| m.name()).collect();
        err(format!("plant: unknown '{name}' ({})", names.join(", ")))
    })
}

pub(crate) fn sensor_suite(name: &str) -> PyResult<SensorSuite> {
    SensorSuite::from_name(name).ok_or_else(|| {
        err(format!(
            "sensors: unknown '{name}' ({})",
            SensorSuite::NAMES.join(", ")
        ))
    })
}

pub(crate) fn controller(name: &str) -> PyResult<ControllerKind> {
    ControllerKind::from_name(name).ok_or_else(|| {
        err(format!(
            "controller: unknown '{name}' (one of {})",
            ControllerKind::NAMES.join(", ")
        ))
    })
}

/// The resolved configuration (per-controller and per-scenario settings
/// applied when both are named) as JSON text.
#[pyfunction]
fn config_json(src: Source, scenario: Option<&str>, controller: Option<&str>) -> PyResult<String> {
    let s = setup(&src, scenario, None)?;
    let cfg = match (controller, &s.reference) {
        (Some(c), Some(r)) => s.cfg.resolve(self::controller(c)?, r.name()).map_err(err)?,
        (Some(c), None) => s.cfg.resolve(self::controller(c)?, "custom").map_err(err)?,
        (None, _) => s.cfg,
    };
    serde_json::to_string(&cfg).map_err(err)
}

/// The names of the fault suite's rows, in order.
#[pyfunction]
fn fault_rows() -> Vec<&'static str> {
    hsmc_sim::fault_suite::row_names()
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    // Work stopped by Ctrl-C may panic on its incomplete outputs in a
    // worker thread; [`interruptible`] discards it, and it says nothing.
    let previous = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        if !hsmc_sim::batch::cancelled() {
            previous(info)
        }
    }));
    m.add_function(wrap_pyfunction!(runs::run, m)?)?;
    m.add_function(wrap_pyfunction!(runs::compare, m)?)?;
    m.add_function(wrap_pyfunction!(runs::montecarlo, m)?)?;
    m.add_function(wrap_pyfunction!(runs::columns, m)?)?;
    m.add_function(wrap_pyfunction!(plant::reference, m)?)?;
    m.add_function(wrap_pyfunction!(config_json, m)?)?;
    m.add_function(wrap_pyfunction!(fault_rows, m)?)?;
    m.add_function(wrap_pyfunction!(studies::faults_shard, m)?)?;
    m.add_function(wrap_pyfunction!(studies::leaderboard_shard, m)?)?;
    m.add_function(wrap_pyfunction!(studies::merge, m)?)?;
    m.add_function(wrap_pyfunction!(studies::evaluate, m)?)?;
    m.add_function(wrap_pyfunction!(studies::tune_space, m)?)?;
    m.add_function(wrap_pyfunction!(studies::tune, m)?)?;
    m.add_class::<flight::FlightController>()?;
    m.add_class::<flight_imu::ImuFlightController>()?;
    m.add_class::<rigid::RigidBody>()?;
    m.add_class::<plant::Plant>()?;
    m.add_class::<step::Controller>()?;
    m.add("CONTROLLERS", ControllerKind::NAMES.to_vec())?;
    m.add(
        "PAPER_VEHICLE_CONTROLLERS",
        ControllerKind::defaults(false)
            .map(ControllerKind::name)
            .collect::<Vec<_>>(),
    )?;
    m.add(
        "AIRFRAMES",
        hsmc_core::rigid_body::airframes::NAMES.to_vec(),
    )?;
    m.add("MAX_RUNS", hsmc_sim::montecarlo::MAX_RUNS)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
