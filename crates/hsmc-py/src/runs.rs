//! Runs and batches: `run`, `compare` and `montecarlo` as the CLI flies
//! them, with the GIL released.

use crate::{controller, err, setup, Source};
use hsmc_core::controllers::ControllerKind;
use hsmc_sim::config::Config;
use hsmc_sim::montecarlo::{run_batch, Perturbation, RunSummary};
use hsmc_sim::output::{csv_header_for, csv_values};
use hsmc_sim::runner::{self, check_logged, run_spec, spec_for, Log, RunResult};
use hsmc_sim::user_reference::ReferenceSource;
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rayon::prelude::*;

/// The run as a dict: one float64 array per CSV column, and the metrics
/// (the JSON of `hsmc run --metrics`), the divergence message or None,
/// the controller, the scenario and the seed.
fn run_dict<'py>(py: Python<'py>, r: &RunResult) -> PyResult<Bound<'py, PyDict>> {
    let header = csv_header_for(r.rows.first().map_or(&[], |row| row.plant.columns()));
    let mut columns: Vec<Vec<f64>> = vec![Vec::with_capacity(r.rows.len()); header.len()];
    let mut values = Vec::with_capacity(header.len());
    for row in &r.rows {
        csv_values(row, &mut values);
        for (c, v) in columns.iter_mut().zip(&values) {
            c.push(*v);
        }
    }
    let cols = PyDict::new(py);
    for (name, c) in header.iter().zip(columns) {
        cols.set_item(name, PyArray1::from_vec(py, c))?;
    }
    let json = serde_json::to_string(&hsmc_sim::output::RunReport::of(r)).map_err(err)?;
    let report = py.import("json")?.call_method1("loads", (json,))?;
    let d = PyDict::new(py);
    d.set_item("columns", cols)?;
    d.set_item("metrics", report.get_item("metrics")?)?;
    d.set_item("diverged", report.get_item("diverged")?)?;
    d.set_item("controller", r.controller.name())?;
    d.set_item("scenario", &r.reference)?;
    d.set_item("seed", r.seed)?;
    Ok(d)
}

fn perturbation(text: Option<&str>) -> PyResult<Option<Perturbation>> {
    text.map(|p| Perturbation::parse(p).map_err(|e| err(format!("perturb: {e}"))))
        .transpose()
}

/// One run with the plant of `perturb` (drawn for `seed`), as `hsmc run`.
fn one_run(
    cfg: &Config,
    reference: &ReferenceSource,
    kind: ControllerKind,
    seed: u64,
    perturb: Option<Perturbation>,
) -> Result<RunResult, hsmc_sim::config::ConfigError> {
    let resolved = cfg.resolve(kind, reference.name())?;
    check_logged(&resolved, reference)?;
    let plant = perturb.map(|p| p.plant(&resolved.plant_vehicle(), seed));
    Ok(run_spec(
        &spec_for(&resolved, reference, kind).seed(seed).plant(plant),
        Log::Keep,
    ))
}

#[pyfunction]
pub(crate) fn run<'py>(
    py: Python<'py>,
    scenario: &str,
    controller: &str,
    seed: u64,
    src: Source,
    perturb: Option<&str>,
) -> PyResult<Bound<'py, PyDict>> {
    let s = setup(&src, Some(scenario), perturbation(perturb)?)?;
    let kind = self::controller(controller)?;
    let reference = s.reference.expect("a scenario was named");
    let result = crate::interruptible(py, None, || {
        one_run(&s.cfg, &reference, kind, seed, s.perturb)
    })?
    .map_err(err)?;
    run_dict(py, &result)
}

#[pyfunction]
pub(crate) fn compare<'py>(
    py: Python<'py>,
    scenario: &str,
    seed: u64,
    src: Source,
    perturb: Option<&str>,
    controllers: Option<Vec<String>>,
) -> PyResult<Bound<'py, PyDict>> {
    let s = setup(&src, Some(scenario), perturbation(perturb)?)?;
    let reference = s.reference.expect("a scenario was named");
    let p = s.perturb;
    let kinds: Vec<ControllerKind> = match controllers {
        None => crate::preset(&src.0)?.controllers(s.cfg.vehicle.airframe),
        Some(names) => names
            .iter()
            .map(|n| self::controller(n))
            .collect::<PyResult<_>>()?,
    };
    let results = crate::interruptible(py, None, || {
        kinds
            .par_iter()
            .map(|&k| one_run(&s.cfg, &reference, k, seed, p))
            .collect::<Result<Vec<_>, _>>()
    })?;
    let d = PyDict::new(py);
    for res in results.map_err(err)? {
        d.set_item(res.controller.name(), run_dict(py, &res)?)?;
    }
    Ok(d)
}

/// Runs per chunk of a batch: Python's signal handlers (Ctrl-C) and the
/// progress callback run between chunks.
const CHUNK: usize = 256;

#[pyfunction]
#[allow(clippy::too_many_arguments)]
pub(crate) fn montecarlo<'py>(
    py: Python<'py>,
    scenario: &str,
    controller: &str,
    runs: usize,
    seed: u64,
    src: Source,
    perturb: Option<&str>,
    jobs: Option<usize>,
    progress: Option<Bound<'py, PyAny>>,
    start: usize,
) -> PyResult<Bound<'py, PyDict>> {
    if runs == 0 || runs > hsmc_sim::montecarlo::MAX_RUNS {
        return Err(err(format!(
            "runs: must be in 1..={} (got {runs})",
            hsmc_sim::montecarlo::MAX_RUNS
        )));
    }
    let end = start
        .checked_add(runs)
        .filter(|&e| e <= hsmc_sim::montecarlo::MAX_RUNS)
        .ok_or_else(|| {
            err(format!(
                "start: {start} + runs {runs} passes the largest batch, {} runs",
                hsmc_sim::montecarlo::MAX_RUNS
            ))
        })?;
    if hsmc_sim::montecarlo::last_seed(seed, end).is_none() {
        return Err(err(format!(
            "seed: {seed} + start {start} + runs {runs} passes the largest seed {}",
            u64::MAX
        )));
    }
    if jobs == Some(0) || jobs.is_some_and(|j| j > 256) {
        return Err(err(format!(
            "jobs: must be in 1..=256 (got {})",
            jobs.unwrap_or(0)
        )));
    }
    let s = setup(&src, Some(scenario), perturbation(perturb)?)?;
    let kind = self::controller(controller)?;
    let reference = s.reference.expect("a scenario was named");
    let resolved = s.cfg.resolve(kind, reference.name()).map_err(err)?;
    hsmc_sim::config::check_steps(
        &runner::duration_field(&reference),
        runner::duration_of(&resolved, &reference),
        &resolved,
    )
    .map_err(err)?;
    let perturbation = s.perturb.unwrap_or_default();
    // Each run depends on its index only: the chunks' rows, and those of
    // a part of a batch (`start`), are those of one whole batch.
    let mut rows = Vec::with_capacity(runs);
    for first in (start..end).step_by(CHUNK) {
        let range = first..(first + CHUNK).min(end);
        let n = range.len();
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
        rows.extend(crate::interruptible(py, jobs, batch)?);
        if let Some(f) = &progress {
            f.call1((n,))?;
        }
    }
    summary_dict(py, &rows)
}

/// A summary CSV column: its name and the field it shows.
type SummaryColumn = (&'static str, fn(&RunSummary) -> f64);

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
    let floats: [SummaryColumn; 8] = [
        ("rmse_x", |r| r.rmse_x),
        ("rmse_y", |r| r.rmse_y),
        ("rmse_z", |r| r.rmse_z),
        ("rmse_psi", |r| r.rmse_psi),
        ("final_x", |r| r.final_x),
        ("final_y", |r| r.final_y),
        ("final_z", |r| r.final_z),
        ("final_psi", |r| r.final_psi),
    ];
    for (name, f) in floats {
        d.set_item(name, col(f))?;
    }
    d.set_item("max_abs_s", col(|r| r.max_abs_s.unwrap_or(f64::NAN)))?;
    d.set_item(
        "diverged",
        PyArray1::from_vec(py, rows.iter().map(|r| r.diverged).collect()),
    )?;
    d.set_item("diverged_at", col(|r| r.diverged_at.unwrap_or(f64::NAN)))?;
    let plant: [SummaryColumn; 7] = [
        ("mass", |r| r.mass),
        ("ixx", |r| r.ixx),
        ("iyy", |r| r.iyy),
        ("izz", |r| r.izz),
        ("drag_x", |r| r.drag_x),
        ("drag_y", |r| r.drag_y),
        ("drag_z", |r| r.drag_z),
    ];
    for (name, f) in plant {
        d.set_item(name, col(f))?;
    }
    Ok(d)
}

/// The CSV column names of a run on `plant`, in order.
#[pyfunction]
#[pyo3(signature = (plant = "paper"))]
pub(crate) fn columns(plant: &str) -> PyResult<Vec<String>> {
    Ok(csv_header_for(hsmc_sim::sim::log_columns(
        crate::plant_model(plant)?,
    )))
}
