//! `Controller`: one controller of the table on the rigid body's true
//! state, one control period per call (`hsmc_sim::controller`).

use crate::{controller, err, setup, Source};
use hsmc_sim::controller::{StepController, StepReference, STATE_LEN};
use numpy::PyReadonlyArray1;
use pyo3::prelude::*;

#[pyclass(module = "hsmc._native")]
pub(crate) struct Controller(StepController);

fn values<const N: usize>(a: &PyReadonlyArray1<'_, f64>, what: &str) -> PyResult<[f64; N]> {
    let s = a.as_slice().map_err(|e| err(format!("{what}: {e}")))?;
    s.try_into()
        .map_err(|_| err(format!("{what}: needs {N} values (got {})", s.len())))
}

#[pymethods]
impl Controller {
    #[new]
    fn new(name: &str, src: Source) -> PyResult<Self> {
        let kind = controller(name)?;
        let s = setup(&src, None, None)?;
        let cfg = s.cfg.resolve(kind, "custom").map_err(err)?;
        Ok(Self(StepController::new(&cfg, kind)))
    }

    fn reset(&mut self) {
        self.0.reset();
    }

    /// `state` 13 values; `reference` 11: pos, vel, acc (3 each), yaw,
    /// yaw rate. Returns (thrust, [Mx, My, Mz]).
    fn control(
        &mut self,
        t: f64,
        state: PyReadonlyArray1<'_, f64>,
        reference: PyReadonlyArray1<'_, f64>,
    ) -> PyResult<(f64, [f64; 3])> {
        let s: [f64; STATE_LEN] = values(&state, "state")?;
        let r: [f64; 11] = values(&reference, "reference")?;
        let three = |k: usize| [r[k], r[k + 1], r[k + 2]];
        let r = StepReference {
            pos: three(0),
            vel: three(3),
            acc: three(6),
            yaw: r[9],
            yaw_rate: r[10],
        };
        let w = self.0.control(t, &s, &r).map_err(err)?;
        Ok((w.thrust, w.torque))
    }

    #[getter]
    fn name(&self) -> &'static str {
        self.0.kind().name()
    }

    #[getter]
    fn ts(&self) -> f64 {
        self.0.ts()
    }
}
