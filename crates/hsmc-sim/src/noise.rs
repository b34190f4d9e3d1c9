//! Seeded randomness. One seed drives everything; each source draws from its
//! own ChaCha stream, so enabling a disturbance does not change the
//! measurement noise of the same seed.

use hsmc_core::model::Disturbance;
use hsmc_core::State;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use serde::{Deserialize, Serialize};

/// Measurement noise and process disturbances, all drawn from the run's seed.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct NoiseConfig {
    /// Standard deviation of the additive white noise on each measured
    /// component, in state order (pose measurement uses the first six).
    pub measurement_std: [f64; 12],
    /// Standard deviation of a white world-frame force (N), drawn once per
    /// control period and held.
    pub force_std: [f64; 3],
    /// Standard deviation of a white body torque (N·m), held per period.
    pub torque_std: [f64; 3],
    /// Constant force added to the plant (N).
    pub force_bias: [f64; 3],
    /// Constant torque added to the plant (N·m).
    pub torque_bias: [f64; 3],
    /// Add ONE standard-normal sample per step, scaled by each component's
    /// std, to every component (the published model's single noise block)
    /// instead of independent samples.
    pub common_mode: bool,
}

impl Default for NoiseConfig {
    fn default() -> Self {
        Self {
            measurement_std: [1e-3; 12],
            force_std: [0.0; 3],
            torque_std: [0.0; 3],
            force_bias: [0.0; 3],
            torque_bias: [0.0; 3],
            common_mode: false,
        }
    }
}

const MEASUREMENT_STREAM: u64 = 1;
const DISTURBANCE_STREAM: u64 = 2;
const INITIAL_STREAM: u64 = 3;

/// A ChaCha8 generator for `seed` on a given stream.
pub fn stream(seed: u64, stream: u64) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(stream);
    rng
}

#[inline]
fn normal(rng: &mut ChaCha8Rng) -> f64 {
    rng.sample::<f64, _>(StandardNormal)
}

/// Standard normals drawn ahead from one stream, in the stream's order: the
/// same values, drawn in a tight loop instead of one at a time between the
/// stages of a step (Monte Carlo 12 % faster, measured in CHANGELOG.md).
struct Ahead {
    rng: ChaCha8Rng,
    buf: [f64; AHEAD],
    next: usize,
}

const AHEAD: usize = 96;

impl Ahead {
    fn new(rng: ChaCha8Rng) -> Self {
        Self {
            rng,
            buf: [0.0; AHEAD],
            next: AHEAD,
        }
    }

    #[inline]
    fn normal(&mut self) -> f64 {
        if self.next == AHEAD {
            for v in self.buf.iter_mut() {
                *v = normal(&mut self.rng);
            }
            self.next = 0;
        }
        self.next += 1;
        self.buf[self.next - 1]
    }
}

/// Measurement noise, process disturbance and initial-error generators.
pub struct NoiseSources<'a> {
    cfg: NoiseConfig,
    /// Recorded measurement noise replayed instead of the seeded draws.
    replay: Option<&'a [f64]>,
    step: usize,
    measurement: Ahead,
    disturbance: ChaCha8Rng,
    initial: ChaCha8Rng,
}

impl<'a> NoiseSources<'a> {
    pub fn new(cfg: &NoiseConfig, seed: u64) -> Self {
        Self::with_replay(cfg, seed, None)
    }

    /// As [`NoiseSources::new`], but with `replay` the measurement noise of
    /// step k is `replay[k]` added to every measured component (one common
    /// sample per step, as the published model's noise; 0 past the end).
    /// The seed still drives the disturbances and the initial error.
    pub fn with_replay(cfg: &NoiseConfig, seed: u64, replay: Option<&'a [f64]>) -> Self {
        Self {
            cfg: cfg.clone(),
            replay,
            step: 0,
            measurement: Ahead::new(stream(seed, MEASUREMENT_STREAM)),
            disturbance: stream(seed, DISTURBANCE_STREAM),
            initial: stream(seed, INITIAL_STREAM),
        }
    }

    /// `y = x + n`, `n_i ~ N(0, std_i²)` independent (or one common draw
    /// scaled by std_i with `common_mode`), for the first `dim` components.
    pub fn measure(&mut self, x: &State, dim: usize) -> State {
        let mut y = *x;
        if let Some(samples) = self.replay {
            let n = samples.get(self.step).copied().unwrap_or(0.0);
            self.step += 1;
            for v in y.iter_mut().take(dim) {
                *v += n;
            }
            return y;
        }
        if self.cfg.common_mode {
            let n = self.measurement.normal();
            for i in 0..dim {
                y[i] += self.cfg.measurement_std[i] * n;
            }
            return y;
        }
        for i in 0..dim {
            let sd = self.cfg.measurement_std[i];
            if sd > 0.0 {
                y[i] += sd * self.measurement.normal();
            }
        }
        y
    }

    /// Disturbance for the next control period (bias plus white part).
    pub fn disturbance(&mut self) -> Disturbance {
        let mut d = Disturbance {
            force: self.cfg.force_bias,
            torque: self.cfg.torque_bias,
        };
        for i in 0..3 {
            if self.cfg.force_std[i] > 0.0 {
                d.force[i] += self.cfg.force_std[i] * normal(&mut self.disturbance);
            }
            if self.cfg.torque_std[i] > 0.0 {
                d.torque[i] += self.cfg.torque_std[i] * normal(&mut self.disturbance);
            }
        }
        d
    }

    /// A draw from N(0, diag(var)).
    pub fn initial_error(&mut self, var: &[f64; 12]) -> State {
        State::from_fn(|i, _| var[i].sqrt() * normal(&mut self.initial))
    }
}

/// Discrete process noise of white forces and torques held over one period
/// `ts`: with σ_a the induced acceleration, a position-like state gets
/// `(ts²/2)² σ_a²`, its rate `ts² σ_a²` and their covariance `ts³/2 σ_a²`.
/// Returns `(q, q_cross)` for [`hsmc_core::ekf::EkfConfig`].
pub fn matched_process_noise(
    cfg: &NoiseConfig,
    mass: f64,
    inertia: &[f64; 3],
    ts: f64,
) -> ([f64; 12], [f64; 6]) {
    let mut q = [0.0; 12];
    let mut cross = [0.0; 6];
    for i in 0..3 {
        for (j, sa) in [
            (i, cfg.force_std[i] / mass),
            (3 + i, cfg.torque_std[i] / inertia[i]),
        ] {
            let var = sa * sa;
            q[j] = 0.25 * ts.powi(4) * var;
            q[6 + j] = ts * ts * var;
            cross[j] = 0.5 * ts.powi(3) * var;
        }
    }
    (q, cross)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cfg() -> NoiseConfig {
        NoiseConfig {
            measurement_std: [0.5, 2.0, 0.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 3.0],
            ..NoiseConfig::default()
        }
    }

    const N: usize = 20_000;

    /// Sample mean and variance of component `i` of `N` measurements of 0.
    fn moments(c: &NoiseConfig, i: usize) -> (f64, f64) {
        let mut src = NoiseSources::new(c, 7);
        let v: Vec<f64> = (0..N)
            .map(|_| src.measure(&State::zeros(), 12)[i])
            .collect();
        let mean = v.iter().sum::<f64>() / N as f64;
        (
            mean,
            v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (N - 1) as f64,
        )
    }

    /// Each component has the configured variance (within 5 %: the
    /// sample variance of 20 000 normals has a relative sd of 1 %).
    #[test]
    fn measurement_noise_has_the_configured_variance() {
        for (i, sd) in [(0, 0.5), (1, 2.0), (11, 3.0)] {
            let (mean, var) = moments(&cfg(), i);
            assert!(
                mean.abs() < 5.0 * sd / (N as f64).sqrt(),
                "component {i}: mean {mean}"
            );
            assert!(
                (var / (sd * sd) - 1.0).abs() < 0.05,
                "component {i}: var {var}"
            );
        }
        assert_eq!(moments(&cfg(), 2), (0.0, 0.0));
    }

    #[test]
    fn independent_components_are_uncorrelated() {
        let mut src = NoiseSources::new(&cfg(), 3);
        let ys: Vec<State> = (0..N).map(|_| src.measure(&State::zeros(), 12)).collect();
        let corr: f64 = ys.iter().map(|y| y[0] * y[1]).sum::<f64>() / N as f64 / (0.5 * 2.0);
        assert!(corr.abs() < 0.05, "corr {corr}");
    }

    /// Common mode: one standard-normal draw per step, scaled by each
    /// component's std, with unit variance after scaling.
    #[test]
    fn common_mode_is_one_draw_scaled_per_component() {
        let c = NoiseConfig {
            common_mode: true,
            ..cfg()
        };
        let mut src = NoiseSources::new(&c, 11);
        let mut sq = 0.0;
        for _ in 0..N {
            let y = src.measure(&State::zeros(), 12);
            let n = y[3];
            assert!((y[0] - 0.5 * n).abs() < 1e-15 && (y[1] - 2.0 * n).abs() < 1e-15);
            assert_eq!(y[2], 0.0);
            assert!((y[11] - 3.0 * n).abs() < 1e-15);
            sq += n * n;
        }
        assert!((sq / N as f64 - 1.0).abs() < 0.05, "var {}", sq / N as f64);
        // Only the first `dim` components are measured.
        let y = NoiseSources::new(&c, 11).measure(&State::zeros(), 6);
        assert!(y[6] == 0.0 && y[5] != 0.0);
    }

    /// Each source draws from its own stream: turning the disturbance on
    /// leaves the measurement noise of the same seed unchanged, and the
    /// seed changes both.
    #[test]
    fn streams_are_independent_per_source_and_per_seed() {
        let quiet = cfg();
        let noisy = NoiseConfig {
            force_std: [1.0; 3],
            torque_std: [0.1; 3],
            ..cfg()
        };
        let (mut a, mut b, mut other) = (
            NoiseSources::new(&quiet, 5),
            NoiseSources::new(&noisy, 5),
            NoiseSources::new(&quiet, 6),
        );
        let mut corr = 0.0;
        for _ in 0..N {
            let _ = a.disturbance();
            let d = b.disturbance();
            let (ya, yb) = (
                a.measure(&State::zeros(), 12),
                b.measure(&State::zeros(), 12),
            );
            assert_eq!(ya, yb);
            assert_ne!(ya, other.measure(&State::zeros(), 12));
            corr += d.force[0] * yb[3];
        }
        assert!((corr / N as f64).abs() < 0.05, "corr {}", corr / N as f64);
    }

    /// The draws ahead are the stream's draws one at a time, in order,
    /// across refills (11 components drawn per step, so refills fall in
    /// the middle of a step; 1000 steps).
    #[test]
    fn measurement_noise_drawn_ahead_is_the_stream_in_order() {
        let c = cfg();
        let mut src = NoiseSources::new(&c, 9);
        let mut direct = stream(9, MEASUREMENT_STREAM);
        for _ in 0..1000 {
            let y = src.measure(&State::zeros(), 12);
            for i in 0..12 {
                let sd = c.measurement_std[i];
                if sd > 0.0 {
                    assert_eq!(y[i].to_bits(), (sd * normal(&mut direct)).to_bits());
                }
            }
        }
    }

    #[test]
    fn disturbance_is_bias_plus_white_part() {
        let c = NoiseConfig {
            force_bias: [0.5, 0.0, -1.0],
            torque_bias: [0.0, 0.01, 0.0],
            force_std: [0.0, 2.0, 0.0],
            ..NoiseConfig::default()
        };
        let mut src = NoiseSources::new(&c, 1);
        let mut sq = 0.0;
        for _ in 0..N {
            let d = src.disturbance();
            assert_eq!((d.force[0], d.force[2]), (0.5, -1.0));
            assert_eq!(d.torque, [0.0, 0.01, 0.0]);
            sq += d.force[1] * d.force[1];
        }
        assert!((sq / N as f64 / 4.0 - 1.0).abs() < 0.05);
    }

    #[test]
    fn initial_error_has_the_given_variances() {
        let mut src = NoiseSources::new(&NoiseConfig::default(), 2);
        let var = [4.0, 0.0, 1e-2, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0];
        let mut sq = [0.0; 3];
        for _ in 0..N {
            let e = src.initial_error(&var);
            for i in 0..3 {
                sq[i] += e[i] * e[i];
            }
        }
        assert!((sq[0] / N as f64 / 4.0 - 1.0).abs() < 0.05);
        assert_eq!(sq[1], 0.0);
        assert!((sq[2] / N as f64 / 1e-2 - 1.0).abs() < 0.05);
    }

    #[test]
    fn matched_process_noise_of_a_held_white_force() {
        let c = NoiseConfig {
            force_std: [2.0, 0.0, 0.0],
            torque_std: [0.0, 0.0, 0.1],
            ..NoiseConfig::default()
        };
        let (q, cross) = matched_process_noise(&c, 2.0, &[1.0, 1.0, 0.5], 0.1);
        // sigma_a = 1 m/s² on x, 0.2 rad/s² on psi.
        assert!((q[0] - 0.25e-4).abs() < 1e-18 && (q[6] - 1e-2).abs() < 1e-15);
        assert!((cross[0] - 0.5e-3).abs() < 1e-15);
        assert!((q[5] - 0.25e-4 * 0.04).abs() < 1e-18 && (q[11] - 4e-4).abs() < 1e-15);
        assert_eq!((q[1], q[7], cross[1]), (0.0, 0.0, 0.0));
    }
}
