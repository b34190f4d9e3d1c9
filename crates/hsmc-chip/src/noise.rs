//! The sensors' noise on the chip: a seeded ChaCha8 stream and Gaussian
//! draws from it by Box–Muller.
//!
//! Box–Muller with the `libm` crate's `logf`, `sqrtf` and `sincosf` here,
//! rather than `rand_distr`, because the chip and the host must draw the
//! same bits: `rand_distr`'s float functions come from `std` or from libm
//! according to a feature, which the workspace turns on for the host and
//! the chip cannot.

use rand_chacha::rand_core::{RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Standard normal draws from the seed of a flight.
#[derive(Clone, Debug)]
pub struct Gauss {
    rng: ChaCha8Rng,
    spare: Option<f32>,
}

/// 2⁻²⁴: a uniform draw's 24 bits to [0, 1).
const UNIT: f32 = 1.0 / 16_777_216.0;

impl Gauss {
    pub fn new(seed: u64) -> Self {
        Self {
            rng: ChaCha8Rng::seed_from_u64(seed),
            spare: None,
        }
    }

    /// One standard normal value (the second of each pair is kept for the
    /// next call).
    pub fn draw(&mut self) -> f32 {
        if let Some(s) = self.spare.take() {
            return s;
        }
        // u1 in (0, 1], so that its logarithm is finite.
        let u1 = ((self.rng.next_u32() >> 8) as f32 + 1.0) * UNIT;
        let u2 = (self.rng.next_u32() >> 8) as f32 * UNIT;
        let r = libm::sqrtf(-2.0 * libm::logf(u1));
        let (s, c) = libm::sincosf(core::f32::consts::TAU * u2);
        self.spare = Some(r * s);
        r * c
    }

    /// Three draws scaled by `sigma`.
    pub fn normal3(&mut self, sigma: f32) -> [f32; 3] {
        [
            self.draw() * sigma,
            self.draw() * sigma,
            self.draw() * sigma,
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_draws_have_unit_variance_and_repeat_per_seed() {
        let mut g = Gauss::new(7);
        let n = 200_000;
        let (mut sum, mut sq) = (0.0f64, 0.0f64);
        for _ in 0..n {
            let x = f64::from(g.draw());
            sum += x;
            sq += x * x;
        }
        let mean = sum / n as f64;
        let var = sq / n as f64 - mean * mean;
        // 4.5 standard errors: 4.5/√n for the mean, 4.5·√(2/n) for the
        // variance.
        assert!(mean.abs() < 4.5 / (n as f64).sqrt(), "mean {mean}");
        assert!(
            (var - 1.0).abs() < 4.5 * (2.0 / n as f64).sqrt(),
            "variance {var}"
        );
        let (mut a, mut b) = (Gauss::new(3), Gauss::new(3));
        let mut c = Gauss::new(4);
        let xs: [f32; 5] = core::array::from_fn(|_| a.draw());
        assert_eq!(xs, core::array::from_fn(|_| b.draw()));
        assert_ne!(xs, core::array::from_fn(|_| c.draw()));
    }
}
