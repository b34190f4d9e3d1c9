//! Interval estimates and ranks of the leaderboard.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

/// Bootstrap resamples per interval.
pub const BOOTSTRAP_RESAMPLES: usize = 2000;
/// Coverage of every interval.
pub const CONFIDENCE: f64 = 0.95;

/// A mean with its 95 % interval.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Estimate {
    pub mean: f64,
    pub lo: f64,
    pub hi: f64,
}

impl Estimate {
    pub const NAN: Estimate = Estimate {
        mean: f64::NAN,
        lo: f64::NAN,
        hi: f64::NAN,
    };

    pub fn overlaps(&self, other: &Estimate) -> bool {
        self.lo <= other.hi && other.lo <= self.hi
    }
}

/// The mean of `values` and its percentile-bootstrap 95 % interval
/// ([`BOOTSTRAP_RESAMPLES`] resamples, seeded by `seed`, so the same values
/// give the same interval). NaN for no values.
pub fn bootstrap_mean(values: &[f64], seed: u64) -> Estimate {
    let n = values.len();
    if n == 0 {
        return Estimate::NAN;
    }
    let mean = values.iter().sum::<f64>() / n as f64;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut means: Vec<f64> = (0..BOOTSTRAP_RESAMPLES)
        .map(|_| (0..n).map(|_| values[rng.random_range(0..n)]).sum::<f64>() / n as f64)
        .collect();
    means.sort_by(f64::total_cmp);
    let tail = (1.0 - CONFIDENCE) / 2.0;
    let at =
        |q: f64| means[((q * BOOTSTRAP_RESAMPLES as f64) as usize).min(BOOTSTRAP_RESAMPLES - 1)];
    Estimate {
        mean,
        lo: at(tail),
        hi: at(1.0 - tail),
    }
}

/// The share `k / n` with its 95 % Wilson score interval (which, unlike the
/// bootstrap, does not collapse to a point at 0 or n).
pub fn wilson(k: usize, n: usize) -> Estimate {
    if n == 0 {
        return Estimate::NAN;
    }
    let z = 1.959_963_984_540_054;
    let (nf, p) = (n as f64, k as f64 / n as f64);
    let d = 1.0 + z * z / nf;
    let c = (p + z * z / (2.0 * nf)) / d;
    let h = z * (p * (1.0 - p) / nf + z * z / (4.0 * nf * nf)).sqrt() / d;
    Estimate {
        mean: p,
        // Exactly 0 and 1 at the ends (the formula gives them up to rounding).
        lo: if k == 0 { 0.0 } else { (c - h).max(0.0) },
        hi: if k == n { 1.0 } else { (c + h).min(1.0) },
    }
}

/// What a rank compares: the divergence share first, then the RMSE of the
/// runs that finished.
#[derive(Clone, Copy, Debug)]
pub struct Standing {
    pub divergence: Estimate,
    pub rmse: Estimate,
}

impl Standing {
    /// `self` is better than `other` with 95 % confidence: it diverges less
    /// with disjoint intervals, or, where the divergence intervals overlap,
    /// its RMSE interval lies wholly below the other's. An entry none of
    /// whose runs finished has no RMSE: any entry with one beats it.
    pub fn beats(&self, other: &Standing) -> bool {
        if !self.divergence.overlaps(&other.divergence) {
            return self.divergence.mean < other.divergence.mean;
        }
        if !other.rmse.mean.is_finite() {
            return self.rmse.mean.is_finite();
        }
        self.rmse.hi < other.rmse.lo
    }
}

/// Rank of each standing: 1 + the number of others that beat it, so
/// entries whose intervals overlap share a rank (and a rank can be skipped,
/// as in sports: 1, 1, 3).
pub fn ranks(standings: &[Standing]) -> Vec<usize> {
    standings
        .iter()
        .map(|s| 1 + standings.iter().filter(|o| o.beats(s)).count())
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand_distr::{Distribution, Normal};

    /// Two runs: 0 of 2 and 2 of 2 diverged have overlapping Wilson
    /// intervals, so the RMSE decides, and the entry with none has none.
    #[test]
    fn an_entry_without_a_finished_run_ranks_behind_every_other() {
        let e = |mean: f64, lo: f64, hi: f64| Estimate { mean, lo, hi };
        let finished = Standing {
            divergence: wilson(0, 2),
            rmse: e(5.7, 5.6, 5.8),
        };
        let none = Standing {
            divergence: wilson(2, 2),
            rmse: e(f64::NAN, f64::NAN, f64::NAN),
        };
        assert!(finished.divergence.overlaps(&none.divergence));
        assert!(finished.beats(&none) && !none.beats(&finished));
        assert_eq!(ranks(&[none, finished]), vec![2, 1]);
    }

    /// Over 400 samples of 100 draws of N(1, 0.5²), the bootstrap interval
    /// holds the true mean in 95 % ± 3 % of them (3.3 binomial standard
    /// deviations of 400 trials; the percentile bootstrap under-covers a
    /// little at n = 100).
    #[test]
    fn bootstrap_interval_covers_the_mean_95_percent_of_the_time() {
        let normal = Normal::new(1.0, 0.5).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let trials = 400;
        let mut hit = 0;
        for t in 0..trials {
            let v: Vec<f64> = (0..100).map(|_| normal.sample(&mut rng)).collect();
            let e = bootstrap_mean(&v, t);
            assert!(e.lo <= e.mean && e.mean <= e.hi);
            hit += usize::from(e.lo <= 1.0 && 1.0 <= e.hi);
        }
        let coverage = hit as f64 / trials as f64;
        assert!((coverage - 0.95).abs() < 0.03, "coverage {coverage}");
        // Width: about 2 · 1.96 · 0.5 / √100 = 0.196.
        let v: Vec<f64> = (0..100).map(|_| normal.sample(&mut rng)).collect();
        let e = bootstrap_mean(&v, 1);
        assert!((e.hi - e.lo - 0.196).abs() < 0.04, "{e:?}");
        assert_eq!(e, bootstrap_mean(&v, 1));
    }

    /// The interval's ends are the 51st and 1951st smallest of the 2000
    /// resampled means (0-based order statistics 50 and 1950: 2.5 % of them
    /// lie below the lower end, 2.5 % above the upper one), resampled here
    /// by hand from the same stream.
    #[test]
    fn bootstrap_ends_are_the_50th_and_1950th_order_statistics() {
        let v: Vec<f64> = (0..37).map(|i| ((i * 7919) % 101) as f64 / 10.0).collect();
        let seed = 11;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut means: Vec<f64> = (0..BOOTSTRAP_RESAMPLES)
            .map(|_| {
                (0..v.len())
                    .map(|_| v[rng.random_range(0..v.len())])
                    .sum::<f64>()
                    / v.len() as f64
            })
            .collect();
        means.sort_by(f64::total_cmp);
        let e = bootstrap_mean(&v, seed);
        assert_eq!(e.lo, means[50]);
        assert_eq!(e.hi, means[1950]);
        assert_ne!(
            means[49], means[50],
            "the order statistics must differ to tell them apart"
        );
        assert_ne!(means[1950], means[1951]);
        assert_eq!(e.mean, v.iter().sum::<f64>() / v.len() as f64);
        assert!(bootstrap_mean(&[], 1).mean.is_nan());
    }

    #[test]
    fn wilson_interval_matches_the_closed_form() {
        // 0 of 100: [0, z²/(n + z²)] = [0, 0.0370].
        let e = wilson(0, 100);
        assert!(e.lo == 0.0 && (e.hi - 0.036_98).abs() < 1e-4, "{e:?}");
        // 50 of 100: 0.5 ± 0.0962 (Wilson gives 0.4038..0.5962).
        let e = wilson(50, 100);
        assert!((e.lo - 0.4038).abs() < 1e-4 && (e.hi - 0.5962).abs() < 1e-4);
    }

    fn standing(div: (usize, usize), rmse: (f64, f64)) -> Standing {
        Standing {
            divergence: wilson(div.0, div.1),
            rmse: Estimate {
                mean: (rmse.0 + rmse.1) / 2.0,
                lo: rmse.0,
                hi: rmse.1,
            },
        }
    }

    /// Overlapping intervals tie; a disjoint one ranks ahead; divergence
    /// counts before the RMSE.
    #[test]
    fn ranks_tie_where_intervals_overlap() {
        let s = [
            standing((0, 100), (1.0, 1.2)),
            standing((0, 100), (1.1, 1.3)),
            standing((0, 100), (1.25, 1.4)),
            standing((0, 100), (2.0, 2.1)),
            standing((40, 100), (0.1, 0.2)),
        ];
        // 0 and 1 overlap; 2 overlaps 1 but not 0; 3 is beaten by 0, 1, 2;
        // 4 has the lowest RMSE but diverges in 40 %.
        assert_eq!(ranks(&s), vec![1, 1, 2, 4, 5]);
        // Intervals that touch overlap: neither beats the other.
        let (a, b) = (
            standing((0, 100), (1.0, 2.0)),
            standing((0, 100), (2.0, 3.0)),
        );
        assert!(!a.beats(&b) && !b.beats(&a));
    }
}
