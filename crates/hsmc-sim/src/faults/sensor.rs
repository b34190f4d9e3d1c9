//! Sensor faults: bias, drift and outliers change the measurement; dropout
//! and a lower measurement rate decide which channels reach the EKF.

use super::{is_sensor, FaultConfig, FaultKind};
use crate::noise::stream;
use hsmc_core::ekf::ChannelMask;
use hsmc_core::State;
use rand::Rng;
use rand_chacha::ChaCha8Rng;

const OUTLIER_STREAM: u64 = 6;

/// The sensor faults of a run.
pub struct SensorFaults {
    faults: Vec<(FaultConfig, ChannelMask)>,
    std: [f64; 12],
    dim: usize,
    ts: f64,
    rng: ChaCha8Rng,
}

impl SensorFaults {
    pub fn new(faults: &[FaultConfig], std: &[f64; 12], dim: usize, ts: f64, seed: u64) -> Self {
        Self {
            faults: faults
                .iter()
                .filter(|f| is_sensor(f.kind))
                .map(|f| (f.clone(), f.channel_mask(dim)))
                .collect(),
            std: *std,
            dim,
            ts,
            rng: stream(seed, OUTLIER_STREAM),
        }
    }

    pub fn is_empty(&self) -> bool {
        self.faults.is_empty()
    }

    /// Applies the active faults to the measurement `y` at time `t` and
    /// returns the channels that arrive.
    pub fn apply(&mut self, t: f64, y: &mut State) -> ChannelMask {
        let mut arrived: ChannelMask = (1 << self.dim) - 1;
        for (f, mask) in &self.faults {
            // Outlier draws happen every step, active or not, so a fault's
            // start time does not shift the random sequence.
            let outlier = f.kind == FaultKind::Outliers
                && self.rng.random::<f64>() < f.fraction.unwrap_or(0.0);
            if !f.active(t) {
                continue;
            }
            let on = |i: usize| mask & (1 << i) != 0;
            match f.kind {
                FaultKind::Bias | FaultKind::Drift => {
                    let v = f.value.unwrap_or(0.0);
                    let e = if f.kind == FaultKind::Bias {
                        v
                    } else {
                        v * (t - f.start)
                    };
                    for i in (0..self.dim).filter(|&i| on(i)) {
                        y[i] += e;
                    }
                }
                FaultKind::Outliers if outlier => {
                    let size = f.sigma.unwrap_or(0.0);
                    for i in (0..self.dim).filter(|&i| on(i)) {
                        let sign = if self.rng.random::<bool>() { 1.0 } else { -1.0 };
                        y[i] += sign * size * self.std[i];
                    }
                }
                FaultKind::Dropout => arrived &= !mask,
                FaultKind::Rate => {
                    let period = (1.0 / (f.rate_hz.unwrap_or(1.0) * self.ts)).round() as usize;
                    let since = ((t - f.start) / self.ts).round() as usize;
                    if !since.is_multiple_of(period.max(1)) {
                        arrived &= !mask;
                    }
                }
                _ => {}
            }
        }
        arrived
    }
}
