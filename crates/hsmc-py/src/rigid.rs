//! `RigidBody`: the rigid-body plant of `hsmc_core::rigid_body` for a
//! controller designed in Python (state: position, velocity, quaternion
//! w x y z, body rates, rotor speeds; 17 values for four rotors).

use crate::err;
use hsmc_core::model::Disturbance;
use hsmc_core::nalgebra::Vector3;
use hsmc_core::rigid_body::{self, airframes, Airframe, RigidState};
use numpy::{PyArray1, PyReadonlyArray1};
use pyo3::prelude::*;

const ROTORS: usize = 4;
/// 13 + the rotor speeds.
const STATE_LEN: usize = 13 + ROTORS;
/// The longest RK4 sub-step of `step` (s).
const MAX_SUBSTEP: f64 = 1e-3;
/// The most sub-steps one `step` takes (dt up to 1000 s).
const MAX_SUBSTEPS: usize = 1_000_000;

#[pyclass(module = "hsmc._native")]
pub(crate) struct RigidBody(Airframe);

fn values<const N: usize>(a: &PyReadonlyArray1<'_, f64>, name: &str) -> PyResult<[f64; N]> {
    let s = a.as_slice().map_err(|e| err(format!("{name}: {e}")))?;
    let v: [f64; N] = s
        .try_into()
        .map_err(|_| err(format!("{name}: needs {N} values (got {})", s.len())))?;
    if let Some(i) = v.iter().position(|x| !x.is_finite()) {
        return Err(err(format!("{name}: element {i} is not finite ({})", v[i])));
    }
    Ok(v)
}

fn state_of(a: &PyReadonlyArray1<'_, f64>) -> PyResult<RigidState> {
    let v: [f64; STATE_LEN] = values(a, "state")?;
    let q = [v[6], v[7], v[8], v[9]];
    let norm = q.iter().map(|c| c * c).sum::<f64>().sqrt();
    if (norm - 1.0).abs() > 1e-6 {
        return Err(err(format!(
            "state: the quaternion (elements 6..10, w x y z) must have unit norm (got {norm})"
        )));
    }
    Ok(RigidState {
        pos: Vector3::new(v[0], v[1], v[2]),
        vel: Vector3::new(v[3], v[4], v[5]),
        q,
        omega: Vector3::new(v[10], v[11], v[12]),
        rotors: [v[13], v[14], v[15], v[16]],
    })
}

/// The checked state, rotor speed command and wind of a call.
fn inputs(
    state: &PyReadonlyArray1<'_, f64>,
    cmd: &PyReadonlyArray1<'_, f64>,
    wind: &PyReadonlyArray1<'_, f64>,
) -> PyResult<(RigidState, [f64; ROTORS], Vector3<f64>)> {
    Ok((
        state_of(state)?,
        values(cmd, "rotor_speed_cmd")?,
        Vector3::from(values::<3>(wind, "wind")?),
    ))
}

fn array_of<'py>(py: Python<'py>, s: &RigidState) -> Bound<'py, PyArray1<f64>> {
    let mut v = Vec::with_capacity(STATE_LEN);
    v.extend(s.pos.iter().chain(s.vel.iter()));
    v.extend(s.q);
    v.extend(s.omega.iter());
    v.extend(s.rotors);
    PyArray1::from_vec(py, v)
}

#[pymethods]
impl RigidBody {
    #[new]
    fn new(airframe: &str, aero: bool) -> PyResult<Self> {
        let mut a = airframes::by_name(airframe).ok_or_else(|| {
            err(format!(
                "airframe: unknown '{airframe}' (one of {})",
                airframes::NAMES.join(", ")
            ))
        })?;
        a.aero = aero;
        Ok(Self(a))
    }

    /// The airframe the configuration `src` flies as a rigid body
    /// (`Config::plant_airframe`: its vehicle, rotors and `[plant]`), with
    /// the aerodynamics `aero`.
    #[staticmethod]
    fn configured(src: crate::Source, aero: bool) -> PyResult<Self> {
        let mut a = crate::rigid_config(&src)?.plant_airframe();
        a.aero = aero;
        Ok(Self(a))
    }

    fn derivative<'py>(
        &self,
        py: Python<'py>,
        state: PyReadonlyArray1<'py, f64>,
        cmd: PyReadonlyArray1<'py, f64>,
        wind: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let (s, cmd, wind) = inputs(&state, &cmd, &wind)?;
        Ok(array_of(
            py,
            &rigid_body::derivative(&self.0, &s, &cmd, &wind, &Disturbance::default()),
        ))
    }

    fn step<'py>(
        &self,
        py: Python<'py>,
        state: PyReadonlyArray1<'py, f64>,
        cmd: PyReadonlyArray1<'py, f64>,
        wind: PyReadonlyArray1<'py, f64>,
        dt: f64,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let (s, cmd, wind) = inputs(&state, &cmd, &wind)?;
        if !(dt.is_finite() && dt > 0.0) {
            return Err(err(format!("dt: must be > 0 and finite (got {dt})")));
        }
        let n = rigid_body::substeps_for(dt, MAX_SUBSTEP);
        if n > MAX_SUBSTEPS {
            return Err(err(format!(
                "dt: at most {} s in one step (got {dt})",
                MAX_SUBSTEPS as f64 * MAX_SUBSTEP
            )));
        }
        let next = py.allow_threads(|| {
            rigid_body::step(&self.0, &s, &cmd, &wind, &Disturbance::default(), dt, n)
        });
        if !next
            .q
            .iter()
            .chain(next.rotors.iter())
            .all(|v| v.is_finite())
            || !next
                .pos
                .iter()
                .chain(next.vel.iter())
                .chain(next.omega.iter())
                .all(|v| v.is_finite())
        {
            return Err(err(
                "step: the state is not finite after this step (diverged)",
            ));
        }
        Ok(array_of(py, &next))
    }

    /// The 12 Euler quantities of a state (what the flight controller
    /// measures).
    fn euler<'py>(
        &self,
        py: Python<'py>,
        state: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let s = state_of(&state)?;
        let e = rigid_body::euler_state(&s);
        Ok(PyArray1::from_vec(py, e.iter().copied().collect()))
    }

    #[getter]
    fn hover_speed(&self) -> f64 {
        self.0.hover_speed()
    }

    #[getter]
    fn mass(&self) -> f64 {
        self.0.mass
    }

    #[getter]
    fn rotor_range(&self) -> (f64, f64) {
        (self.0.omega_min, self.0.omega_max)
    }
}
