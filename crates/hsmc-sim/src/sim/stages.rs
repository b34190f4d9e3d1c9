//! The simulator's own parts of the loop (docs/architecture.md): the
//! sensor with its faults, the innovation gate's thresholds and the checks
//! that stop a run; `run.rs` calls them per lane.

use super::divergence::{Divergence, DivergenceKind};
use crate::config::DivergenceConfig;
use crate::faults::SensorFaults;
use crate::noise::NoiseSources;
use hsmc_core::ekf::{ChannelMask, ALL_CHANNELS};
use hsmc_core::math::all_finite;
use hsmc_core::reference::RefSample;
use hsmc_core::{idx, State};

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
