//! Python bindings of hsmc: `hsmc.run`, `hsmc.compare`, `hsmc.montecarlo`
//! (the simulator, with the GIL released and all cores) and
//! `hsmc.FlightController` (the flight-loop API, for a plant written in
//! Python). Bad input raises `ValueError` with the CLI's one-line message.

use hsmc_core::controllers::ControllerKind;
use hsmc_core::flight::{Command, FlightController as Fc, Measurement, UpdateStatus};
use hsmc_core::reference::RefSample;
use hsmc_core::{Real, State};
use hsmc_sim::config::presets::Preset;
use hsmc_sim::config::Config;
use hsmc_sim::montecarlo::{run_batch, Perturbation, RunSummary};
use hsmc_sim::output::{csv_header, csv_values};
use hsmc_sim::runner::{self, RunResult};
use hsmc_sim::user_reference::ReferenceSource;
use numpy::{PyArray1, PyReadonlyArray1};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rayon::prelude::*;
use std::path::PathBuf;

fn err(msg: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(hsmc_sim::error::tidy_message(&msg.to_string()))
}

fn load(preset: &str, config: Option<PathBuf>) -> PyResult<Config> {
    let p = Preset::from_name(preset)
        .ok_or_else(|| err(format!("preset: unknown '{preset}' (default, paper)")))?;
    let base = p.config();
    match config {
        Some(path) => base.overlay_file(&path).map_err(err),
        None => Ok(base),
    }
}

fn controller(name: &str) -> PyResult<ControllerKind> {
    ControllerKind::from_name(name).ok_or_else(|| {
        err(format!(
            "controller: unknown '{name}' (one of {})",
            ControllerKind::NAMES.join(", ")
        ))
    })
}

fn reference(name: &str, cfg: &Config) -> PyResult<ReferenceSource> {
    if name == "custom" {
        return ReferenceSource::custom(&cfg.custom_reference)
            .map_err(|e| err(format!("scenario custom: {e}")));
    }
    hsmc_core::reference::Scenario::from_name(name)
        .map(ReferenceSource::Scenario)
        .ok_or_else(|| {
            err(format!(
                "scenario: unknown '{name}' (setpoint, trajectory, square, 1, 2, 3, custom)"
            ))
        })
}

/// The run as a dict: one float64 array per CSV column, and the metrics
/// (the JSON of `hsmc run --metrics`).
fn run_dict<'py>(py: Python<'py>, r: &RunResult) -> PyResult<Bound<'py, PyDict>> {
    let header = csv_header();
    let mut columns: Vec<Vec<f64>> = vec![Vec::with_capacity(r.rows.len()); header.len()];
    let mut values = Vec::with_capacity(header.len());
    for row in &r.rows {
        csv_values(row, &mut values);
        for (c, v) in columns.iter_mut().zip(&values) {
            c.push(*v);
        }
    }
    let d = PyDict::new(py);
    for (name, c) in header.iter().zip(columns) {
        d.set_item(name, PyArray1::from_vec(py, c))?;
    }
    let json = serde_json::to_string(&hsmc_sim::output::RunReport::of(r)).map_err(err)?;
    let report = py.import("json")?.call_method1("loads", (json,))?;
    d.set_item("metrics", report.get_item("metrics")?)?;
    d.set_item("diverged", report.get_item("diverged")?)?;
    d.set_item("controller", r.controller.name())?;
    d.set_item("scenario", &r.reference)?;
    d.set_item("seed", r.seed)?;
    Ok(d)
}

/// One closed-loop run, as `hsmc run --scenario S --controller C --seed N`.
#[pyfunction]
#[pyo3(signature = (scenario, controller, seed=1, preset="default", config=None))]
fn run<'py>(
    py: Python<'py>,
    scenario: &str,
    controller: &str,
    seed: u64,
    preset: &str,
    config: Option<PathBuf>,
) -> PyResult<Bound<'py, PyDict>> {
    let cfg = load(preset, config)?;
    let kind = self::controller(controller)?;
    let r = reference(scenario, &cfg)?;
    let result = py
        .allow_threads(|| runner::run(&cfg, &r, kind, seed))
        .map_err(err)?;
    run_dict(py, &result)
}

/// Every controller (or those named) on one scenario, in parallel: a dict
/// from controller name to its run.
#[pyfunction]
#[pyo3(signature = (scenario, seed=1, preset="default", config=None, controllers=None))]
fn compare<'py>(
    py: Python<'py>,
    scenario: &str,
    seed: u64,
    preset: &str,
    config: Option<PathBuf>,
    controllers: Option<Vec<String>>,
) -> PyResult<Bound<'py, PyDict>> {
    let cfg = load(preset, config)?;
    let r = reference(scenario, &cfg)?;
    let kinds: Vec<ControllerKind> = match controllers {
        None => ControllerKind::ALL.to_vec(),
        Some(names) => names
            .iter()
            .map(|n| self::controller(n))
            .collect::<PyResult<_>>()?,
    };
    let results = py.allow_threads(|| {
        kinds
            .par_iter()
            .map(|&k| runner::run(&cfg, &r, k, seed))
            .collect::<Result<Vec<_>, _>>()
    });
    let d = PyDict::new(py);
    for res in results.map_err(err)? {
        d.set_item(res.controller.name(), run_dict(py, &res)?)?;
    }
    Ok(d)
}

/// A Monte Carlo batch as `hsmc montecarlo`: runs `runs` seeds from `seed`
/// on all cores (or `jobs` threads) with the GIL released; a dict of the
/// summary CSV's columns (one entry per run, in index order).
#[pyfunction]
#[pyo3(signature = (scenario, controller, runs=100, seed=1, preset="default", config=None, perturb=None, jobs=None))]
#[allow(clippy::too_many_arguments)]
fn montecarlo<'py>(
    py: Python<'py>,
    scenario: &str,
    controller: &str,
    runs: usize,
    seed: u64,
    preset: &str,
    config: Option<PathBuf>,
    perturb: Option<&str>,
    jobs: Option<usize>,
) -> PyResult<Bound<'py, PyDict>> {
    if runs == 0 || runs > hsmc_sim::montecarlo::MAX_RUNS {
        return Err(err(format!(
            "runs: must be in 1..={} (got {runs})",
            hsmc_sim::montecarlo::MAX_RUNS
        )));
    }
    if hsmc_sim::montecarlo::last_seed(seed, runs).is_none() {
        return Err(err(format!(
            "seed {seed} + runs {runs} passes the largest seed {}",
            u64::MAX
        )));
    }
    if jobs == Some(0) || jobs.is_some_and(|j| j > 256) {
        return Err(err(format!(
            "jobs: must be in 1..=256 (got {})",
            jobs.unwrap_or(0)
        )));
    }
    let cfg = load(preset, config)?;
    let kind = self::controller(controller)?;
    let reference = reference(scenario, &cfg)?;
    let resolved = cfg.resolve(kind, reference.name()).map_err(err)?;
    hsmc_sim::config::check_steps(
        &runner::duration_field(&reference),
        runner::duration_of(&resolved, &reference),
        resolved.simulation.ts,
        resolved.simulation.substeps,
    )
    .map_err(err)?;
    let perturbation = match perturb {
        Some(p) => Perturbation::parse(p).map_err(|e| err(format!("perturb: {e}")))?,
        None => Perturbation::default(),
    };
    let pool = match jobs {
        None => None,
        Some(j) => Some(
            rayon::ThreadPoolBuilder::new()
                .num_threads(j)
                .build()
                .map_err(err)?,
        ),
    };
    // In chunks, with Python's signal handlers run between them, so Ctrl-C
    // stops a long batch (KeyboardInterrupt) within one chunk. Each run
    // depends on its index only: the rows are those of one whole batch.
    const CHUNK: usize = 256;
    let mut rows = Vec::new();
    for start in (0..runs).step_by(CHUNK) {
        let range = start..(start + CHUNK).min(runs);
        let batch = || {
            run_batch(
                &resolved,
                &reference,
                kind,
                seed,
                range.clone(),
                &perturbation,
                &|| {},
            )
        };
        rows.extend(py.allow_threads(|| match &pool {
            None => batch(),
            Some(p) => p.install(batch),
        }));
        py.check_signals()?;
    }
    summary_dict(py, &rows)
}

fn summary_dict<'py>(py: Python<'py>, rows: &[RunSummary]) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let col = |f: fn(&RunSummary) -> f64| PyArray1::from_vec(py, rows.iter().map(f).collect());
    d.set_item(
        "index",
        PyArray1::from_vec(py, rows.iter().map(|r| r.index as u64).collect()),
    )?;
    d.set_item(
        "seed",
        PyArray1::from_vec(py, rows.iter().map(|r| r.seed).collect()),
    )?;
    d.set_item("rmse_x", col(|r| r.rmse_x))?;
    d.set_item("rmse_y", col(|r| r.rmse_y))?;
    d.set_item("rmse_z", col(|r| r.rmse_z))?;
    d.set_item("rmse_psi", col(|r| r.rmse_psi))?;
    d.set_item("final_x", col(|r| r.final_x))?;
    d.set_item("final_y", col(|r| r.final_y))?;
    d.set_item("final_z", col(|r| r.final_z))?;
    d.set_item("final_psi", col(|r| r.final_psi))?;
    d.set_item("max_abs_s", col(|r| r.max_abs_s.unwrap_or(f64::NAN)))?;
    d.set_item(
        "diverged",
        PyArray1::from_vec(py, rows.iter().map(|r| r.diverged).collect()),
    )?;
    d.set_item("diverged_at", col(|r| r.diverged_at.unwrap_or(f64::NAN)))?;
    d.set_item("mass", col(|r| r.mass))?;
    d.set_item("ixx", col(|r| r.ixx))?;
    d.set_item("iyy", col(|r| r.iyy))?;
    d.set_item("izz", col(|r| r.izz))?;
    d.set_item("drag_x", col(|r| r.drag_x))?;
    d.set_item("drag_y", col(|r| r.drag_y))?;
    d.set_item("drag_z", col(|r| r.drag_z))?;
    Ok(d)
}

enum Inner {
    F64(Box<Fc<f64>>),
    F32(Box<Fc<f32>>),
}

/// The flight-loop API: EKF, controller and actuator limits, one `step`
/// per control period, for a plant of your own.
#[pyclass(module = "hsmc")]
struct FlightController {
    inner: Inner,
}

/// 12 values from a 1-D float64 array or any sequence of numbers; a
/// wrong dtype or shape is named (numpy's own message names neither).
fn array12(a: &Bound<'_, PyAny>, what: &str) -> PyResult<[f64; 12]> {
    let v: Vec<f64> = match a.extract::<PyReadonlyArray1<'_, f64>>() {
        Ok(arr) => arr
            .as_slice()
            .map_err(|e| err(format!("{what}: {e}")))?
            .to_vec(),
        Err(_) => a.extract::<Vec<f64>>().map_err(|_| {
            let dtype = a
                .getattr("dtype")
                .map(|d| d.to_string())
                .unwrap_or_else(|_| a.get_type().to_string());
            let shape = a
                .getattr("shape")
                .map(|d| d.to_string())
                .unwrap_or_else(|_| "?".into());
            err(format!(
                "{what}: needs a 1-D array of 12 float64 values (got dtype {dtype}, shape {shape})"
            ))
        })?,
    };
    v.as_slice()
        .try_into()
        .map_err(|_| err(format!("{what}: needs 12 values (got {})", v.len())))
}

fn array4(v: Option<Vec<f64>>, what: &str) -> PyResult<[f64; 4]> {
    match v {
        None => Ok([0.0; 4]),
        Some(v) => v
            .as_slice()
            .try_into()
            .map_err(|_| err(format!("{what}: needs 4 values (got {})", v.len()))),
    }
}

fn command_dict<'py, T: Real>(py: Python<'py>, c: &Command<T>) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("fz", c.fz.to_f64())?;
    d.set_item(
        "torque",
        PyArray1::from_vec(py, c.torque.map(T::to_f64).to_vec()),
    )?;
    d.set_item(
        "rotor_speed",
        PyArray1::from_vec(py, c.rotor_speed.map(T::to_f64).to_vec()),
    )?;
    d.set_item("saturated", c.saturated)?;
    d.set_item("measurement_rejected", c.measurement_rejected)?;
    Ok(d)
}

#[pymethods]
impl FlightController {
    /// A controller from the default (or named) preset with an optional
    /// TOML file over it; `precision` "f64" or "f32".
    #[new]
    #[pyo3(signature = (controller, preset="default", config=None, precision="f64"))]
    fn new(
        controller: &str,
        preset: &str,
        config: Option<PathBuf>,
        precision: &str,
    ) -> PyResult<Self> {
        let kind = self::controller(controller)?;
        let cfg = load(preset, config)?.resolve(kind, "custom").map_err(err)?;
        let fc = cfg.flight_config(kind).map_err(err)?;
        let inner = match precision {
            "f64" => Inner::F64(Box::new(Fc::new(&fc).map_err(err)?)),
            "f32" => Inner::F32(Box::new(Fc::new(&fc).map_err(err)?)),
            p => return Err(err(format!("precision: unknown '{p}' (f64, f32)"))),
        };
        Ok(Self { inner })
    }

    /// One control period: `y` the 12 measured values (state order),
    /// `position` the reference [x, y, z, psi] and its derivatives,
    /// `dt` the time since the last step, `channels` the bit mask of the
    /// components that arrived. Returns the command as a dict.
    #[pyo3(signature = (y, position, dt, velocity=None, acceleration=None, jerk=None, channels=0x0fff))]
    #[allow(clippy::too_many_arguments)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        y: Bound<'py, PyAny>,
        position: Vec<f64>,
        dt: f64,
        velocity: Option<Vec<f64>>,
        acceleration: Option<Vec<f64>>,
        jerk: Option<Vec<f64>>,
        channels: u16,
    ) -> PyResult<Bound<'py, PyDict>> {
        let values = State::from(array12(&y, "y")?);
        let r = RefSample {
            pos: array4(Some(position), "position")?,
            vel: array4(velocity, "velocity")?,
            acc: array4(acceleration, "acceleration")?,
            jerk: array4(jerk, "jerk")?,
        };
        match &mut self.inner {
            Inner::F64(c) => command_dict(py, &c.step(&Measurement { values, channels }, &r, dt)),
            Inner::F32(c) => {
                let m = Measurement {
                    values: values.map(|v| v as f32),
                    channels,
                };
                command_dict(py, &c.step(&m, &r.cast(), dt as f32))
            }
        }
    }

    /// Back to the initial estimate and controller state.
    fn reset(&mut self) {
        match &mut self.inner {
            Inner::F64(c) => c.reset(),
            Inner::F32(c) => c.reset(),
        }
    }

    /// The current estimate (12 values, state order).
    #[getter]
    fn estimate<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let v: Vec<f64> = match &self.inner {
            Inner::F64(c) => c.estimate().iter().copied().collect(),
            Inner::F32(c) => c.estimate().iter().map(|&v| f64::from(v)).collect(),
        };
        PyArray1::from_vec(py, v)
    }

    /// What the EKF did with the last measurement: "updated", "predicted"
    /// or "rejected".
    #[getter]
    fn update_status(&self) -> &'static str {
        let s = match &self.inner {
            Inner::F64(c) => c.update_status(),
            Inner::F32(c) => c.update_status(),
        };
        match s {
            UpdateStatus::Updated => "updated",
            UpdateStatus::Predicted => "predicted",
            UpdateStatus::Rejected => "rejected",
        }
    }

    /// Counts of refused or repaired inputs since construction or reset.
    #[getter]
    fn counters<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let c = match &self.inner {
            Inner::F64(c) => *c.counters(),
            Inner::F32(c) => *c.counters(),
        };
        let d = PyDict::new(py);
        d.set_item("steps", c.steps)?;
        d.set_item("skipped_channels", c.skipped_channels)?;
        d.set_item("gate_rejections", c.gate_rejections)?;
        d.set_item("filter_errors", c.filter_errors)?;
        d.set_item("estimate_restored", c.estimate_restored)?;
        d.set_item("invalid_dt", c.invalid_dt)?;
        d.set_item("invalid_reference", c.invalid_reference)?;
        d.set_item("invalid_commands", c.invalid_commands)?;
        Ok(d)
    }
}

/// The CSV column names of a run, in order.
#[pyfunction]
fn columns() -> Vec<String> {
    csv_header()
}

#[pymodule]
fn hsmc(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_function(wrap_pyfunction!(compare, m)?)?;
    m.add_function(wrap_pyfunction!(montecarlo, m)?)?;
    m.add_function(wrap_pyfunction!(columns, m)?)?;
    m.add_class::<FlightController>()?;
    m.add("CONTROLLERS", ControllerKind::NAMES.to_vec())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
