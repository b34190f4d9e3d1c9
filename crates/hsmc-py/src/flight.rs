//! `FlightController`: the flight-loop API for a plant of one's own, in f64
//! or f32, with what the Rust type exposes after each step.

use crate::{controller, err, setup, Source};
use hsmc_core::flight::{Command, FlightController as Fc, Measurement, UpdateStatus};
use hsmc_core::reference::RefSample;
use hsmc_core::{Real, State};
use numpy::{PyArray1, PyArray2, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::PyDict;

enum Inner {
    F64(Box<Fc<f64>>),
    F32(Box<Fc<f32>>),
}

#[pyclass(module = "hsmc._native")]
pub(crate) struct FlightController {
    inner: Inner,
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

/// What the controller, the actuator stage and the filter did in the last
/// step, as a dict of floats and float64 arrays.
fn last_step<'py, T: Real<SimdBool = bool>>(
    py: Python<'py>,
    c: &Fc<T>,
) -> PyResult<Bound<'py, PyDict>> {
    let f = |v: &[T]| PyArray1::from_vec(py, v.iter().map(|x| x.to_f64()).collect());
    let out = c.output();
    let act = c.actuators();
    let d = PyDict::new(py);
    d.set_item("command", f(out.u.as_slice()))?;
    d.set_item("attitude_ref", f(&out.attitude_ref))?;
    d.set_item("surfaces", f(&out.surfaces.values[..out.surfaces.len]))?;
    d.set_item("top_surface", out.top.map(T::to_f64))?;
    d.set_item("lyapunov", out.lyapunov.map(T::to_f64))?;
    d.set_item("applied", f(act.u.as_slice()))?;
    d.set_item("rotor_speed", f(&act.w))?;
    d.set_item("thrust_clamped", act.thrust_clamped)?;
    d.set_item("rotor_saturated", act.rotor_saturated)?;
    d.set_item("nis", c.nis().to_f64())?;
    Ok(d)
}

fn covariance<'py, T: Real<SimdBool = bool>>(
    py: Python<'py>,
    c: &Fc<T>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let p = &c.ekf().p;
    let rows: Vec<Vec<f64>> = (0..12)
        .map(|i| (0..12).map(|j| p[(i, j)].to_f64()).collect())
        .collect();
    PyArray2::from_vec2(py, &rows).map_err(err)
}

pub(crate) fn array<const N: usize>(
    a: &PyReadonlyArray1<'_, f64>,
    what: &str,
) -> PyResult<[f64; N]> {
    let s = a.as_slice().map_err(|e| err(format!("{what}: {e}")))?;
    s.try_into()
        .map_err(|_| err(format!("{what}: needs {N} values (got {})", s.len())))
}

#[pymethods]
impl FlightController {
    #[new]
    fn new(controller: &str, src: Source, precision: &str) -> PyResult<Self> {
        let kind = self::controller(controller)?;
        let s = setup(&src, None, None)?;
        let cfg = s.cfg.resolve(kind, "custom").map_err(err)?;
        let fc = cfg.flight_config(kind).map_err(|e| {
            if src.0 == "paper" {
                err(format!(
                    "preset: 'paper' has the published loop order, which the flight controller does not fly ({e}); use preset='default' (the paper's gains are its gains too)"
                ))
            } else {
                err(e)
            }
        })?;
        let inner = match precision {
            "f64" => Inner::F64(Box::new(Fc::new(&fc).map_err(err)?)),
            "f32" => Inner::F32(Box::new(Fc::new(&fc).map_err(err)?)),
            p => return Err(err(format!("precision: unknown '{p}' (f64, f32)"))),
        };
        Ok(Self { inner })
    }

    /// `y` 12 values; `r` 16: position, velocity, acceleration, jerk, each
    /// [x, y, z, psi].
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        y: PyReadonlyArray1<'py, f64>,
        r: PyReadonlyArray1<'py, f64>,
        dt: f64,
        channels: u16,
    ) -> PyResult<Bound<'py, PyDict>> {
        let values = State::from(array::<12>(&y, "y")?);
        let r = array::<16>(&r, "reference")?;
        let part = |k: usize| [r[4 * k], r[4 * k + 1], r[4 * k + 2], r[4 * k + 3]];
        let r = RefSample {
            pos: part(0),
            vel: part(1),
            acc: part(2),
            jerk: part(3),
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

    fn reset(&mut self) {
        match &mut self.inner {
            Inner::F64(c) => c.reset(),
            Inner::F32(c) => c.reset(),
        }
    }

    #[getter]
    fn estimate<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let v: Vec<f64> = match &self.inner {
            Inner::F64(c) => c.estimate().iter().copied().collect(),
            Inner::F32(c) => c.estimate().iter().map(|&v| f64::from(v)).collect(),
        };
        PyArray1::from_vec(py, v)
    }

    #[getter]
    fn covariance<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        match &self.inner {
            Inner::F64(c) => covariance(py, c),
            Inner::F32(c) => covariance(py, c),
        }
    }

    #[getter]
    fn last_step<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        match &self.inner {
            Inner::F64(c) => last_step(py, c),
            Inner::F32(c) => last_step(py, c),
        }
    }

    #[getter]
    fn controller(&self) -> &'static str {
        match &self.inner {
            Inner::F64(c) => c.kind().name(),
            Inner::F32(c) => c.kind().name(),
        }
    }

    #[getter]
    fn precision(&self) -> &'static str {
        match &self.inner {
            Inner::F64(_) => "f64",
            Inner::F32(_) => "f32",
        }
    }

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

    #[getter]
    fn counters<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let c = match &self.inner {
            Inner::F64(c) => *c.counters(),
            Inner::F32(c) => *c.counters(),
        };
        counters_dict(py, &c)
    }
}

/// A flight loop's counters as a dict (both flight controllers' `counters`).
pub(crate) fn counters_dict<'py>(
    py: Python<'py>,
    c: &hsmc_core::flight::Counters,
) -> PyResult<Bound<'py, PyDict>> {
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
