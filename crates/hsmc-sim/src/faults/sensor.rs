//! Sensor faults: bias, drift and outliers change the measurement; dropout
//! and a lower measurement rate decide which channels reach the EKF.

use super::{is_sensor, Fault, FaultConfig};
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
                .filter(|f| is_sensor(f.kind()))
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
            let outlier = match f.fault {
                Fault::Outliers { fraction, .. } => self.rng.random::<f64>() < fraction,
                _ => false,
            };
            if !f.active(t) {
                continue;
            }
            let on = |i: usize| mask & (1 << i) != 0;
            match f.fault {
                Fault::Bias { value, .. } | Fault::Drift { value, .. } => {
                    let e = if matches!(f.fault, Fault::Bias { .. }) {
                        value
                    } else {
                        value * (t - f.start)
                    };
                    for i in (0..self.dim).filter(|&i| on(i)) {
                        y[i] += e;
                    }
                }
                Fault::Outliers { sigma, .. } if outlier => {
                    for i in (0..self.dim).filter(|&i| on(i)) {
                        let sign = if self.rng.random::<bool>() { 1.0 } else { -1.0 };
                        y[i] += sign * sigma * self.std[i];
                    }
                }
                Fault::Dropout { .. } => arrived &= !mask,
                Fault::Rate { rate_hz, .. } => {
                    let period = (1.0 / (rate_hz * self.ts)).round() as usize;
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

#[cfg(test)]
mod tests {
    use super::*;

    const TS: f64 = 0.01;
    const STD: [f64; 12] = [
        1e-3, 2e-3, 3e-3, 4e-3, 5e-3, 6e-3, 7e-3, 8e-3, 9e-3, 1e-2, 1.1e-2, 1.2e-2,
    ];

    fn measurement() -> State {
        State::from_fn(|i, _| 0.1 * i as f64 - 0.3)
    }

    fn names(channels: &[&str]) -> Vec<String> {
        channels.iter().map(|c| c.to_string()).collect()
    }

    /// The measurement after the faults at `t`, and the channels that arrived.
    fn apply(faults: &[FaultConfig], t: f64) -> (State, ChannelMask) {
        let mut s = SensorFaults::new(faults, &STD, 12, TS, 1);
        let mut y = measurement();
        let arrived = s.apply(t, &mut y);
        (y, arrived)
    }

    /// A bias adds `b` to its channels while active (`y + b`), nothing before
    /// or after; a drift adds `v (t - start)`.
    #[test]
    fn bias_adds_its_value_and_drift_grows_from_the_start() {
        let y0 = measurement();
        let bias = Fault::Bias {
            value: 0.3,
            channels: names(&["x", "psi"]),
        };
        let bias = FaultConfig::new(bias, 1.0, 2.0);
        let drift = Fault::Drift {
            value: -0.2,
            channels: names(&["zd"]),
        };
        let drift = FaultConfig::new(drift, 1.0, 0.0);
        for (t, b, v) in [
            (0.5, 0.0, 0.0),
            (1.5, 0.3, -0.1),
            (2.75, 0.3, -0.35),
            (3.5, 0.0, -0.5),
        ] {
            let (y, arrived) = apply(&[bias.clone(), drift.clone()], t);
            assert_eq!(arrived, 0xFFF);
            for i in 0..12 {
                let want = y0[i]
                    + match i {
                        0 | 5 => b,
                        8 => v,
                        _ => 0.0,
                    };
                assert!(
                    (y[i] - want).abs() < 1e-12,
                    "t = {t}, channel {i}: {} vs {want}",
                    y[i]
                );
            }
        }
    }

    /// At 20 Hz of a 100 Hz loop, from t = 0.32 s on: x, y, z arrive at
    /// steps 32, 37, 42, ... only (counted from the start, which is not a
    /// multiple of the period); before the start every step; the other
    /// channels every step.
    #[test]
    fn a_lower_rate_delivers_every_fifth_sample_from_its_start() {
        let rate = Fault::Rate {
            rate_hz: 20.0,
            channels: Some(names(&["x", "y", "z"])),
        };
        let f = FaultConfig::new(rate, 0.32, 0.0);
        let mut s = SensorFaults::new(&[f], &STD, 12, TS, 1);
        let mut fused = Vec::new();
        for k in 0..60 {
            let mut y = measurement();
            let arrived = s.apply(k as f64 * TS, &mut y);
            assert_eq!(
                arrived & 0xFF8,
                0xFF8,
                "step {k}: the other channels arrive"
            );
            match arrived & 0b111 {
                0b111 => fused.push(k),
                0 => {}
                m => panic!("step {k}: partial mask {m:b}"),
            }
            assert_eq!(y, measurement(), "a rate fault does not change values");
        }
        let want: Vec<usize> = (0..32).chain((32..60).step_by(5)).collect();
        assert_eq!(fused, want);
    }

    /// Dropout removes its channels from the mask while active.
    #[test]
    fn dropout_removes_its_channels_while_active() {
        let dropout = Fault::Dropout {
            channels: Some(names(&["y", "thetad"])),
        };
        let f = FaultConfig::new(dropout, 1.0, 0.5);
        assert_eq!(apply(std::slice::from_ref(&f), 0.99).1, 0xFFF);
        assert_eq!(
            apply(std::slice::from_ref(&f), 1.2).1,
            0xFFF & !(1 << 1 | 1 << 10)
        );
        assert_eq!(apply(&[f], 1.5).1, 0xFFF);
    }

    /// With `fraction` 1 every step carries an outlier: each chosen channel
    /// moves by exactly `sigma` of its own standard deviation, either sign,
    /// and both signs occur.
    #[test]
    fn outliers_are_sigma_standard_deviations_of_their_channel() {
        let outliers = Fault::Outliers {
            fraction: 1.0,
            sigma: 3.0,
            channels: Some(names(&["x", "phi", "psid"])),
        };
        let f = FaultConfig::new(outliers, 0.0, 0.0);
        let mut s = SensorFaults::new(&[f], &STD, 12, TS, 5);
        let y0 = measurement();
        let mut signs = [0usize; 2];
        for k in 0..40 {
            let mut y = measurement();
            s.apply(k as f64 * TS, &mut y);
            for i in 0..12 {
                let d = y[i] - y0[i];
                if [0, 3, 11].contains(&i) {
                    assert!((d.abs() - 3.0 * STD[i]).abs() < 1e-12, "channel {i}: {d}");
                    signs[usize::from(d > 0.0)] += 1;
                } else {
                    assert_eq!(d, 0.0, "channel {i}");
                }
            }
        }
        assert!(signs[0] > 20 && signs[1] > 20, "{signs:?}");
    }
}
