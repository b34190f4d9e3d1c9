//! The loop's stages (docs/architecture.md): the sensor, the estimator,
//! the actuators and the plant, each with its faults; [`super::simulate`]
//! calls them in order.

use super::divergence::{runaway, Divergence, DivergenceKind};
use super::EkfStatus;
use crate::config::{DivergenceConfig, FilterInput, SimulationConfig};
use crate::faults::{ActuatorFaults, SensorFaults, Wind};
use crate::noise::NoiseSources;
use hsmc_core::ekf::{ChannelMask, Ekf, ALL_CHANNELS};
use hsmc_core::math::all_finite;
use hsmc_core::mixer::{apply_actuators, ActuatorOutput};
use hsmc_core::model::Disturbance;
use hsmc_core::params::{RotorParams, VehicleParams};
use hsmc_core::reference::RefSample;
use hsmc_core::{idx, Input, State};
use std::collections::VecDeque;

/// Sensor stage: the measurement of the true state (its first `dim`
/// components) with the run's measurement noise.
pub(super) struct Sensor {
    pub(super) dim: usize,
    pub(super) faults: SensorFaults,
}

impl Sensor {
    /// The measurement and the channels that arrive.
    #[inline(always)]
    pub(super) fn measure(
        &mut self,
        noise: &mut NoiseSources<'_>,
        x: &State,
        t: f64,
    ) -> Result<(State, ChannelMask), Divergence> {
        let mut y = noise.measure(x, self.dim);
        let mask = if self.faults.is_empty() {
            ALL_CHANNELS
        } else {
            self.faults.apply(t, &mut y)
        };
        if !all_finite(&y.as_slice()[..self.dim]) {
            if let Some(i) = (0..self.dim).position(|i| !y[i].is_finite()) {
                let kind = DivergenceKind::NonFiniteMeasurement {
                    state: idx::NAMES[i],
                    value: y[i],
                };
                return Err(Divergence::at(t, kind));
            }
        }
        Ok((y, mask))
    }
}

/// Estimator stage: the EKF, the order of its prediction and update around
/// the controller, and the delay before the controller sees an estimate.
///
/// - [`FilterInput::Previous`] (a correct EKF): before the controller,
///   predict with the input applied over the last period, then update with
///   this step's measurement.
/// - [`FilterInput::Current`] (the published model): after the controller,
///   predict with the input just computed, then update.
///
/// The controller sees the posterior of `delay` steps ago, or the initial
/// estimate before there is one.
pub(super) struct Estimator {
    pub(super) ekf: Ekf,
    pub(super) order: FilterInput,
    pub(super) delay: usize,
    /// Posteriors not yet seen by the controller.
    pub(super) pending: VecDeque<State>,
    pub(super) initial: State,
    /// Input to predict with before the next update (order `Previous`).
    pub(super) last_input: Option<Input>,
    pub(super) nis: f64,
    pub(super) status: EkfStatus,
}

/// Names the first component of the estimate `x` that is not finite,
/// found after `stage` (prediction or update).
#[inline(always)]
pub(super) fn estimate_finite(x: &State, stage: &'static str, t: f64) -> Result<(), Divergence> {
    if all_finite(x.as_slice()) {
        return Ok(());
    }
    match x.iter().position(|v| !v.is_finite()) {
        None => Ok(()),
        Some(i) => Err(Divergence::at(
            t,
            DivergenceKind::NonFiniteEstimate {
                state: idx::NAMES[i],
                value: x[i],
                stage,
            },
        )),
    }
}

/// Stops a run whose vehicle at `x` is far from its reference.
#[inline(always)]
pub(super) fn tracking(
    x: &State,
    r: &RefSample,
    limits: &DivergenceConfig,
    t: f64,
) -> Result<(), Divergence> {
    let bound = limits.max_tracking_error;
    for (a, axis) in ["x", "y", "z"].iter().enumerate() {
        let error = (x[a] - r.pos[a]).abs();
        if error > bound {
            let kind = DivergenceKind::Lost { axis, error, bound };
            return Err(Divergence::at(t, kind));
        }
    }
    Ok(())
}

/// Chi-square quantiles of probability `p` for 1..=12 degrees of freedom
/// (index = dof), the innovation gate's thresholds; None if `p` is 0.
pub fn gate_thresholds(p: f64) -> Option<[f64; 13]> {
    use statrs::distribution::{ChiSquared, ContinuousCDF};
    (p > 0.0).then(|| {
        let mut th = [f64::INFINITY; 13];
        for (k, t) in th.iter_mut().enumerate().skip(1) {
            *t = ChiSquared::new(k as f64)
                .map(|d| d.inverse_cdf(p))
                .unwrap_or(f64::INFINITY);
        }
        th
    })
}

impl Estimator {
    pub(super) fn new(
        mut ekf: Ekf,
        sim: &SimulationConfig,
        gate_probability: f64,
        initial: State,
    ) -> Self {
        let delay = sim.estimate_delay as usize;
        ekf.set_gate(gate_thresholds(gate_probability));
        Self {
            ekf,
            status: EkfStatus::Updated,
            order: sim.filter_input,
            delay,
            pending: VecDeque::with_capacity(delay + 1),
            initial,
            last_input: None,
            nis: 0.0,
        }
    }

    #[inline(always)]
    pub(super) fn filter(
        &mut self,
        u: &Input,
        y: &State,
        mask: ChannelMask,
        ts: f64,
        t: f64,
    ) -> Result<(), Divergence> {
        self.ekf.predict(u, ts);
        self.check_finite("prediction", t)?;
        self.update(y, mask, t)
    }

    #[inline(always)]
    pub(super) fn update(
        &mut self,
        y: &State,
        mask: ChannelMask,
        t: f64,
    ) -> Result<(), Divergence> {
        let g = self
            .ekf
            .update_gated(y, mask)
            .map_err(|e| Divergence::at(t, DivergenceKind::Ekf(e)))?;
        self.nis = g.nis;
        self.status = EkfStatus::of(g.dof, g.accepted);
        self.check_finite("update", t)?;
        self.pending.push_back(self.ekf.x);
        Ok(())
    }

    /// Names the first estimate component that is not finite.
    #[inline(always)]
    pub(super) fn check_finite(&self, stage: &'static str, t: f64) -> Result<(), Divergence> {
        estimate_finite(&self.ekf.x, stage, t)
    }

    /// The estimate the controller uses this step (order `Previous`: after
    /// filtering `y`).
    #[inline(always)]
    pub(super) fn before_control(
        &mut self,
        y: &State,
        mask: ChannelMask,
        ts: f64,
        t: f64,
    ) -> Result<State, Divergence> {
        // Posteriors that must stay queued: `delay` of them, one fewer in the
        // published order, whose posterior of this step comes later.
        let keep = match self.order {
            FilterInput::Previous => {
                match self.last_input {
                    Some(u) => self.filter(&u, y, mask, ts, t)?,
                    None => self.update(y, mask, t)?,
                }
                self.delay
            }
            FilterInput::Current => self.delay.saturating_sub(1),
        };
        Ok(if self.pending.len() > keep {
            self.pending.pop_front().unwrap_or(self.ekf.x)
        } else {
            self.initial
        })
    }

    /// After the actuators: the published order filters here; the correct
    /// order keeps the applied input for the next prediction.
    #[inline(always)]
    pub(super) fn after_control(
        &mut self,
        u: &Input,
        y: &State,
        mask: ChannelMask,
        ts: f64,
        t: f64,
    ) -> Result<(), Divergence> {
        match self.order {
            FilterInput::Previous => {
                self.last_input = Some(*u);
                Ok(())
            }
            FilterInput::Current => self.filter(u, y, mask, ts, t),
        }
    }
}

/// Actuator stage: the thrust limit, the mixer and the rotor limits of the
/// plant's vehicle.
pub(super) struct Actuators<'a> {
    pub(super) vehicle: VehicleParams,
    pub(super) rotors: &'a RotorParams,
    pub(super) faults: ActuatorFaults,
}

impl Actuators<'_> {
    /// The limited command (what the flight computer knows it applied)
    /// and the wrench the rotors produce (different under actuator faults).
    #[inline(always)]
    pub(super) fn apply(&mut self, cmd: &Input, t: f64) -> (ActuatorOutput, Input) {
        let act = apply_actuators(&self.vehicle, self.rotors, cmd);
        let produced = if self.faults.is_empty() {
            act.u
        } else {
            self.faults.apply(t, &act.w, self.rotors)
        };
        (act, produced)
    }
}

/// Plant stage: the true state, its integrator, the ground and the
/// divergence limits.
pub(super) struct Plant<'a> {
    pub(super) x: State,
    pub(super) params: VehicleParams,
    pub(super) sim: &'a SimulationConfig,
    pub(super) limits: &'a DivergenceConfig,
    pub(super) wind: Wind,
}

impl Plant<'_> {
    /// Integrates one control period with `u` and the disturbance `dist`
    /// held; `t` is the period's end.
    #[inline(always)]
    pub(super) fn step(&mut self, u: &Input, dist: &Disturbance, t: f64) -> Result<(), Divergence> {
        let sim = self.sim;
        let mut dist = *dist;
        if !self.wind.is_empty() {
            // Drag on the air-relative velocity: -K (v - w) = -K v + K w.
            let w = self.wind.velocity(t - sim.ts);
            for i in 0..3 {
                dist.force[i] += self.params.drag[i] * w[i];
            }
        }
        self.x = sim.advance(&self.x, u, &self.params, &dist);
        match runaway(&self.x, self.limits) {
            Some(kind) => Err(Divergence::at(t, kind)),
            None => Ok(()),
        }
    }

    /// Stops a run whose vehicle is far from its reference.
    #[inline(always)]
    pub(super) fn check_tracking(&self, r: &RefSample, t: f64) -> Result<(), Divergence> {
        tracking(&self.x, r, self.limits, t)
    }
}
