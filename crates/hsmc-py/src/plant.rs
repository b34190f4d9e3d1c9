//! `Plant` (the simulator's plant, stepped from Python as the C interface's
//! `hsmc_plant_*` steps it) and `reference` (a scenario's reference and
//! its derivatives).

use crate::{err, setup, Source};
use hsmc_core::reference::Reference;
use hsmc_core::Input;
use hsmc_sim::plant::SilPlant;
use numpy::{PyArray1, PyArray2, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::PyDict;

#[pyclass(module = "hsmc._native")]
pub(crate) struct Plant(SilPlant);

#[pymethods]
impl Plant {
    #[new]
    fn new(src: Source, seed: u64) -> PyResult<Self> {
        let s = setup(&src, None, None)?;
        if s.perturb.is_some() {
            return Err(err(
                "faults: 'mismatch' draws the plant per seed in a run; set [plant] in config instead",
            ));
        }
        Ok(Self(SilPlant::new(s.cfg, seed)))
    }

    fn measure<'py>(&mut self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.0.measure().iter().copied().collect())
    }

    /// `u` = [Fz, C1, C2, C3].
    fn step(&mut self, u: PyReadonlyArray1<'_, f64>) -> PyResult<()> {
        let u = u.as_slice().map_err(|e| err(format!("command: {e}")))?;
        let u: [f64; 4] = u
            .try_into()
            .map_err(|_| err(format!("command: needs 4 values (got {})", u.len())))?;
        self.0.step(&Input::from(u)).map_err(err)
    }

    #[getter]
    fn state<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.0.state().iter().copied().collect())
    }

    #[getter]
    fn ts(&self) -> f64 {
        self.0.ts()
    }
}

/// The reference of `scenario` at the times `t`: four (n, 4) arrays
/// (position, velocity, acceleration, jerk; columns x, y, z, psi).
#[pyfunction]
pub(crate) fn reference<'py>(
    py: Python<'py>,
    scenario: &str,
    t: PyReadonlyArray1<'py, f64>,
    src: Source,
) -> PyResult<Bound<'py, PyDict>> {
    let s = setup(&src, Some(scenario), None)?;
    let r = s.reference.expect("a scenario was named");
    let t = t.as_slice().map_err(|e| err(format!("t: {e}")))?;
    if let Some(bad) = t.iter().find(|v| !v.is_finite()) {
        return Err(err(format!("t: must be finite (got {bad})")));
    }
    let samples: Vec<_> = t.iter().map(|&ti| r.sample(ti)).collect();
    let d = PyDict::new(py);
    type Part = (
        &'static str,
        fn(&hsmc_core::reference::RefSample) -> [f64; 4],
    );
    let parts: [Part; 4] = [
        ("position", |s| s.pos),
        ("velocity", |s| s.vel),
        ("acceleration", |s| s.acc),
        ("jerk", |s| s.jerk),
    ];
    for (name, f) in parts {
        let rows: Vec<Vec<f64>> = samples.iter().map(|s| f(s).to_vec()).collect();
        let a = if rows.is_empty() {
            PyArray2::zeros(py, [0, 4], false)
        } else {
            PyArray2::from_vec2(py, &rows).map_err(err)?
        };
        d.set_item(name, a)?;
    }
    Ok(d)
}
