//! `Controller`: one controller of the table on the rigid body's true
//! state, one control period per call (`hsmc_sim::controller`).

use crate::flight::array;
use crate::{controller, err, setup, Source};
use hsmc_sim::controller::{StepController, StepReference, STATE_LEN};
use numpy::PyReadonlyArray1;
use pyo3::prelude::*;

#[pyclass(module = "hsmc._native")]
pub(crate) struct Controller(StepController);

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
        let s: [f64; STATE_LEN] = array(&state, "state")?;
        let r: [f64; 11] = array(&reference, "reference")?;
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
