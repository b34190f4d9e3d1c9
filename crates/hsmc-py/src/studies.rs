//! The studies, as `hsmc faults`, `hsmc leaderboard` and `hsmc tune` run
//! them: a shard of the fault suite or the leaderboard (the shard file's
//! text), the merge of shards into the tables one run writes, one tuning
//! candidate's evaluation, and the tuning itself (locally, or with every
//! generation's candidates handed to a Python callable).

use crate::{controller, err, setup, Source};
use hsmc_core::params::AirframeName;
use hsmc_core::reference::Scenario;
use hsmc_studies::error::StudyError;
use hsmc_studies::leaderboard::prepared::{self, prepare, Options};
use hsmc_studies::leaderboard::run_cells;
use hsmc_studies::merged::Merged;
use hsmc_studies::shard::{self, in_shard, Shard};
use hsmc_studies::suite::suite_cells;
use hsmc_studies::suite_batch::{self, faults_context};
use hsmc_studies::tune::{self as tuning, Evaluation, Objective, TuneRequest};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

fn in_pool<T: Send>(
    py: Python<'_>,
    jobs: Option<usize>,
    f: impl FnOnce() -> T + Send,
) -> PyResult<T> {
    crate::interruptible(py, jobs, f)
}

/// The scenario `name`; an error names the argument `what`.
fn scenario(name: &str, what: &str) -> PyResult<Scenario> {
    Scenario::from_name(name)
        .ok_or_else(|| err(format!("{what}: unknown '{name}' ({})", Scenario::NAMES)))
}

/// Shard `part` of `hsmc faults --scenario S [--controller C]`: the text
/// of the shard file the CLI writes.
#[pyfunction]
#[allow(clippy::too_many_arguments)]
pub(crate) fn faults_shard(
    py: Python<'_>,
    scenario: &str,
    controller: Option<&str>,
    runs: usize,
    seed: u64,
    src: Source,
    part: (usize, usize),
    jobs: Option<usize>,
) -> PyResult<String> {
    let s = setup(&src, None, None)?;
    let sc = self::scenario(scenario, "scenario")?;
    let kinds = match controller {
        Some(c) => vec![self::controller(c)?],
        None => {
            hsmc_core::controllers::ControllerKind::defaults(!s.cfg.vehicle.airframe.is_paper())
                .collect()
        }
    };
    let suite = hsmc_sim::fault_suite::suite_for(&s.cfg);
    let names: Vec<&str> = suite.iter().map(|e| e.name).collect();
    let preset = crate::preset(&src.0)?.to_string();
    let ctx = faults_context(&s.cfg, sc, &preset, &kinds, &names, (runs, seed));
    shard::check_part(part, suite.len() * kinds.len()).map_err(|e| err(format!("shard: {e}")))?;
    let reference = hsmc_sim::user_reference::ReferenceSource::Scenario(sc);
    let cfg = &s.cfg;
    let cells = in_pool(py, jobs, || {
        suite_cells(
            cfg,
            &reference,
            &kinds,
            &suite,
            (runs, seed),
            &|j| in_shard(j, part),
            &|| {},
        )
    })?
    .map_err(err)?;
    Ok(prepared::json_text(
        &ctx.shard(part, suite.len() * kinds.len(), &cells)
            .map_err(err)?,
    ))
}

fn airframe(name: Option<&str>) -> PyResult<Option<AirframeName>> {
    name.map(|a| {
        AirframeName::from_name(a).ok_or_else(|| {
            err(format!(
                "airframe: unknown '{a}' (paper, crazyflie, hummingbird)"
            ))
        })
    })
    .transpose()
}

/// Shard `part` of `hsmc leaderboard`: the text of the shard file the CLI
/// writes. `tuned` is (TOML text, its name).
#[pyfunction]
#[allow(clippy::too_many_arguments)]
pub(crate) fn leaderboard_shard(
    py: Python<'_>,
    runs: usize,
    seed: u64,
    scenarios: Option<Vec<String>>,
    conditions: Option<&str>,
    controllers: Option<&str>,
    airframe: Option<&str>,
    plant: Option<&str>,
    sensors: Option<&str>,
    tuned: Option<(String, String)>,
    part: (usize, usize),
    jobs: Option<usize>,
) -> PyResult<String> {
    let airframe = self::airframe(airframe)?;
    let scenarios: Vec<Scenario> = match scenarios {
        Some(names) => names
            .iter()
            .map(|s| self::scenario(s, "scenarios"))
            .collect::<PyResult<_>>()?,
        None => hsmc_studies::leaderboard::default_scenarios(airframe).to_vec(),
    };
    let plant = plant.map(crate::plant_model).transpose()?;
    let sensors = sensors.map(crate::sensor_suite).transpose()?;
    let p = prepare(&Options {
        runs,
        seed,
        scenarios: &scenarios,
        conditions,
        controllers,
        airframe,
        plant,
        sensors,
        tuned: tuned.as_ref().map(|(t, n)| (t.as_str(), n.as_str())),
        flag: "",
    })
    .map_err(err)?;
    shard::check_part(part, p.cell_count()).map_err(|e| err(format!("shard: {e}")))?;
    let req = p.request();
    let cells =
        in_pool(py, jobs, || run_cells(&req, &|j| in_shard(j, part), &|| {}))?.map_err(err)?;
    Ok(prepared::json_text(&p.shard(part, cells).map_err(err)?))
}

/// The shards (shard-file texts) of one batch merged: a dict with the
/// study, its CSV and JSON as one run writes them, and its printout (the
/// leaderboard's markdown document, the fault suite's table).
#[pyfunction]
pub(crate) fn merge<'py>(py: Python<'py>, texts: Vec<String>) -> PyResult<Bound<'py, PyDict>> {
    let shards = texts
        .iter()
        .enumerate()
        .map(|(i, t)| {
            serde_json::from_str::<Shard>(t)
                .map_err(|e| err(format!("shards[{i}]: not a shard file ({e})")))
        })
        .collect::<PyResult<Vec<_>>>()?;
    let merged = hsmc_studies::merged::merge(&shards).map_err(|e| err(format!("shards: {e}")))?;
    let d = PyDict::new(py);
    match merged {
        Merged::Leaderboard(ctx, cells) => {
            d.set_item("study", prepared::STUDY)?;
            d.set_item("csv", prepared::csv_text(&cells))?;
            d.set_item("json", prepared::json_text(&cells))?;
            d.set_item("text", ctx.document(&cells).map_err(err)?)?;
        }
        Merged::Faults(ctx, cells) => {
            d.set_item("study", suite_batch::STUDY)?;
            d.set_item("csv", suite_batch::csv_text(&cells))?;
            d.set_item("json", prepared::json_text(&cells))?;
            d.set_item("text", ctx.printout(&cells))?;
        }
    }
    Ok(d)
}

fn objective(name: &str) -> PyResult<Objective> {
    [
        Objective::Target,
        Objective::Rmse,
        Objective::Itae,
        Objective::EffortWeighted,
    ]
    .into_iter()
    .find(|o| o.name() == name)
    .ok_or_else(|| {
        err(format!(
            "objective: unknown '{name}' (target, rmse, itae, effort-weighted)"
        ))
    })
}

const EVALUATION_FLOATS: [&str; 5] = ["cost", "objective", "effort", "limit_share", "fz_variation"];

fn evaluation_dict<'py>(py: Python<'py>, e: &Evaluation) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (k, v) in
        EVALUATION_FLOATS
            .iter()
            .zip([e.cost, e.objective, e.effort, e.limit_share, e.fz_variation])
    {
        d.set_item(k, v)?;
    }
    d.set_item("rmse", e.rmse.to_vec())?;
    d.set_item("diverged", e.diverged)?;
    d.set_item("runs", e.runs)?;
    Ok(d)
}

fn evaluation_of(d: &Bound<'_, PyAny>) -> PyResult<Evaluation> {
    let f = |k: &str| -> PyResult<f64> { d.get_item(k)?.extract() };
    let rmse: Vec<f64> = d.get_item("rmse")?.extract()?;
    Ok(Evaluation {
        cost: f("cost")?,
        objective: f("objective")?,
        rmse: rmse
            .try_into()
            .map_err(|_| err("evaluation: rmse needs 4 values"))?,
        effort: f("effort")?,
        limit_share: f("limit_share")?,
        fz_variation: f("fz_variation")?,
        diverged: d.get_item("diverged")?.extract()?,
        runs: d.get_item("runs")?.extract()?,
    })
}

/// One tuning candidate's evaluation, as `hsmc tune` scores it.
#[pyfunction]
#[allow(clippy::too_many_arguments)]
pub(crate) fn evaluate<'py>(
    py: Python<'py>,
    controller: &str,
    gains: Vec<f64>,
    scenarios: Vec<String>,
    seeds: Vec<u64>,
    objective: &str,
    src: Source,
    jobs: Option<usize>,
) -> PyResult<Bound<'py, PyDict>> {
    let kind = self::controller(controller)?;
    let scenarios: Vec<Scenario> = scenarios
        .iter()
        .map(|s| self::scenario(s, "scenarios"))
        .collect::<PyResult<_>>()?;
    let objective = self::objective(objective)?;
    let base = setup(&src, None, None)?.cfg;
    let e = in_pool(py, jobs, || {
        tuning::evaluate_gains(&base, kind, &gains, &scenarios, &seeds, objective)
    })?
    .map_err(err)?;
    evaluation_dict(py, &e)
}

/// The search space of `controller` over `src`: (label, paper value, lower, upper) per gain.
#[pyfunction]
pub(crate) fn tune_space(controller: &str, src: Source) -> PyResult<Vec<(String, f64, f64, f64)>> {
    let base = setup(&src, None, None)?.cfg;
    Ok(tuning::search_space(&base, self::controller(controller)?)
        .iter()
        .map(|g| (g.label(), g.initial, g.lower(), g.upper()))
        .collect())
}

/// `hsmc tune`: locally, or with `evaluate_batch(list of gains lists) ->
/// list of evaluation dicts` flying each generation's candidates (the
/// same search and result). Returns the tuned TOML as `hsmc tune --out`
/// writes it (its header naming `command`), the convergence CSV, the
/// gains, the evaluations before and after and every cost.
#[pyfunction]
#[allow(clippy::too_many_arguments)]
pub(crate) fn tune<'py>(
    py: Python<'py>,
    controller: &str,
    scenarios: Vec<String>,
    objective: &str,
    budget: usize,
    seeds: Vec<u64>,
    seed: u64,
    src: Source,
    vehicle: &str,
    evaluate_batch: Option<Bound<'py, PyAny>>,
    jobs: Option<usize>,
) -> PyResult<Bound<'py, PyDict>> {
    if !(10..=100_000).contains(&budget) {
        return Err(err(format!(
            "budget: must be in 10..=100000 (got {budget})"
        )));
    }
    let kind = self::controller(controller)?;
    let scenarios: Vec<Scenario> = scenarios
        .iter()
        .map(|s| self::scenario(s, "scenarios"))
        .collect::<PyResult<_>>()?;
    let base = setup(&src, None, None)?.cfg;
    let (Some(&first), Some(&last)) = (seeds.first(), seeds.last()) else {
        return Err(err("seeds: none given"));
    };
    if seeds.iter().zip(first..).any(|(&s, want)| s != want) {
        return Err(err(
            "seeds: must be consecutive and ascending, as --seeds A..B (e.g. range(0, 10))",
        ));
    }
    let preset = crate::preset(&src.0)?.to_string();
    let command = tuning::text::tune_command(
        kind,
        &scenarios,
        self::objective(objective)?,
        budget,
        (first, last),
        seed,
        &preset,
        vehicle,
    );
    let req = TuneRequest {
        base: &base,
        kind,
        scenarios: &scenarios,
        seeds: &seeds,
        objective: self::objective(objective)?,
        budget,
        seed,
    };
    let r = match evaluate_batch {
        None => in_pool(py, jobs, || tuning::tune(&req, &|_, _| {}))?.map_err(err)?,
        Some(f) => {
            let mut failure: Option<PyErr> = None;
            let mut batch = |gains: &[Vec<f64>]| -> Result<Vec<Evaluation>, StudyError> {
                let call = || -> PyResult<Vec<Evaluation>> {
                    let out = f.call1((PyList::new(py, gains)?,))?;
                    out.try_iter()?
                        .map(|e| evaluation_of(&e?))
                        .collect::<PyResult<Vec<_>>>()
                };
                call().map_err(|e| {
                    let why = StudyError::Evaluation(e.to_string());
                    failure = Some(e);
                    why
                })
            };
            match tuning::tune_batched(&req, &mut batch, &mut |_| {}) {
                Ok(r) => r,
                Err(msg) => return Err(failure.take().unwrap_or_else(|| err(msg))),
            }
        }
    };
    let d = PyDict::new(py);
    d.set_item(
        "toml",
        tuning::text::tuned_toml(&base, kind, &preset, &command, &r).map_err(err)?,
    )?;
    d.set_item("convergence_csv", tuning::text::convergence_csv(&r.history))?;
    let gains = PyDict::new(py);
    for (g, v) in r.space.iter().zip(&r.best) {
        gains.set_item(g.label(), v)?;
    }
    d.set_item("gains", gains)?;
    d.set_item("before", evaluation_dict(py, &r.before)?)?;
    d.set_item("after", evaluation_dict(py, &r.after)?)?;
    d.set_item("history", r.history.clone())?;
    d.set_item(
        "summary",
        format!(
            "{}\n{}",
            tuning::text::summary("before", &r.before),
            tuning::text::summary("after", &r.after)
        ),
    )?;
    Ok(d)
}
