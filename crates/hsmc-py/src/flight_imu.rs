//! `ImuFlightController`: the flight loop on an IMU, samples and aiding
//! measurements in as they arrive, a command per control period.

use crate::{controller, err, setup, Source};
use hsmc_core::flight_imu::ImuFlightController as Fc;
use hsmc_core::ins::{Aid, Aiding, ImuSample, Nav};
use hsmc_core::reference::RefSample;
use hsmc_core::State;
use hsmc_sim::config::EstimatorKind;
use numpy::{PyArray1, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::PyDict;

#[pyclass(module = "hsmc._native")]
pub(crate) struct ImuFlightController {
    inner: Box<Fc>,
}

fn values(a: &PyReadonlyArray1<'_, f64>, what: &str, n: usize) -> PyResult<Vec<f64>> {
    let s = a.as_slice().map_err(|e| err(format!("{what}: {e}")))?;
    if s.len() != n {
        return Err(err(format!("{what}: needs {n} values (got {})", s.len())));
    }
    Ok(s.to_vec())
}

fn three(v: &[f64]) -> [f64; 3] {
    [v[0], v[1], v[2]]
}

#[pymethods]
impl ImuFlightController {
    #[new]
    fn new(controller: &str, src: Source) -> PyResult<Self> {
        let kind = self::controller(controller)?;
        let s = setup(&src, None, None)?;
        let cfg = s.cfg.resolve(kind, "custom").map_err(err)?;
        if cfg.estimator.kind != EstimatorKind::Imu {
            return Err(err(
                "estimator: the IMU flight controller needs estimator='imu' (or sensors='mocap'/'gps')",
            ));
        }
        let fc = cfg.flight_config(kind).map_err(err)?;
        let ins = hsmc_sim::sim::onboard::ins_config(&cfg);
        let nav = Nav::from_euler(&State::from(cfg.initial.estimate));
        let inner = Fc::new(&fc, ins, nav, 0.0).map_err(err)?;
        Ok(Self {
            inner: Box::new(inner),
        })
    }

    /// Whether the sample was taken (a refused one is counted).
    fn push_imu(
        &mut self,
        t: f64,
        gyro: PyReadonlyArray1<'_, f64>,
        accel: PyReadonlyArray1<'_, f64>,
        clipped: [bool; 3],
    ) -> PyResult<bool> {
        let s = ImuSample {
            t,
            gyro: three(&values(&gyro, "gyro", 3)?),
            accel: three(&values(&accel, "accel", 3)?),
            clipped,
        };
        Ok(self.inner.push_imu(&s).is_ok())
    }

    /// Whether the measurement was taken.
    fn push_aiding(
        &mut self,
        kind: &str,
        t: f64,
        v: PyReadonlyArray1<'_, f64>,
        sigma: PyReadonlyArray1<'_, f64>,
    ) -> PyResult<bool> {
        let aid = match kind {
            "position" => Aid::Position {
                p: three(&values(&v, "values", 3)?),
                sigma: three(&values(&sigma, "sigma", 3)?),
            },
            "velocity" => Aid::Velocity {
                v: three(&values(&v, "values", 3)?),
                sigma: three(&values(&sigma, "sigma", 3)?),
            },
            "attitude" => {
                let q = values(&v, "values", 4)?;
                Aid::Attitude {
                    q: [q[0], q[1], q[2], q[3]],
                    sigma: values(&sigma, "sigma", 1)?[0],
                }
            }
            "height" => Aid::Height {
                z: values(&v, "values", 1)?[0],
                sigma: values(&sigma, "sigma", 1)?[0],
            },
            "magnetometer" => Aid::Magnetometer {
                m: three(&values(&v, "values", 3)?),
                sigma: values(&sigma, "sigma", 1)?[0],
            },
            other => {
                return Err(err(format!(
                    "kind: unknown '{other}' (position, velocity, attitude, height, magnetometer)"
                )))
            }
        };
        Ok(self.inner.push_aiding(&Aiding { t, aid }).is_ok())
    }

    /// `r` 16 values: position, velocity, acceleration, jerk, each
    /// [x, y, z, psi].
    fn control<'py>(
        &mut self,
        py: Python<'py>,
        r: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let r = values(&r, "reference", 16)?;
        let part = |k: usize| [r[4 * k], r[4 * k + 1], r[4 * k + 2], r[4 * k + 3]];
        let c = self.inner.control(&RefSample {
            pos: part(0),
            vel: part(1),
            acc: part(2),
            jerk: part(3),
        });
        let d = PyDict::new(py);
        d.set_item("fz", c.fz)?;
        d.set_item("torque", PyArray1::from_vec(py, c.torque.to_vec()))?;
        d.set_item(
            "rotor_speed",
            PyArray1::from_vec(py, c.rotor_speed.to_vec()),
        )?;
        d.set_item("saturated", c.saturated)?;
        Ok(d)
    }

    #[getter]
    fn estimate<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.inner.estimate().iter().copied().collect())
    }

    /// The flight loop's counters (`steps`, `invalid_reference`,
    /// `invalid_commands`; the paper filter's stay 0 here).
    #[getter]
    fn counters<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        crate::flight::counters_dict(py, self.inner.counters())
    }

    #[getter]
    fn stats<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = self.inner.stats();
        let d = PyDict::new(py);
        d.set_item("imu_samples", s.imu_samples)?;
        d.set_item("imu_refused", s.imu_refused)?;
        d.set_item("imu_out_of_range", s.imu_out_of_range)?;
        d.set_item("imu_timing", s.imu_timing)?;
        d.set_item("imu_resyncs", s.imu_resyncs)?;
        let kinds = [
            "position",
            "velocity",
            "attitude",
            "height",
            "heading",
            "fake_position",
        ];
        let per = |v: &[u64; 6]| -> PyResult<Bound<'py, PyDict>> {
            let k = PyDict::new(py);
            for (name, n) in kinds.iter().zip(v) {
                k.set_item(name, n)?;
            }
            Ok(k)
        };
        d.set_item("fused", per(&s.fused)?)?;
        d.set_item("rejected", per(&s.rejected)?)?;
        d.set_item("implausible", per(&s.implausible)?)?;
        d.set_item("late", s.late)?;
        d.set_item("refused", s.refused)?;
        Ok(d)
    }
}
