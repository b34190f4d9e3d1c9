//! How many f64 multiply-adds per second this CPU does in 256-bit (AVX2)
//! and in 512-bit (AVX-512) vectors: twelve independent chains of
//! `v = v * c + b` (no fused multiply-add, as the simulator), enough to keep
//! every vector unit busy.
//!
//! ```sh
//! cargo run --release -p hsmc-sim --example vector_throughput
//! ```
//!
//! It bounds what eight lanes can gain over the scalar loop: the scalar
//! EKF's 12×12 covariance work is already four-wide (AVX2), so eight lanes
//! in AVX-512 can speed it up at most by the ratio of the two lane rates
//! printed here (BENCHMARKS.md; the measurements in CHANGELOG.md).

#[cfg(target_arch = "x86_64")]
mod probe {
    use std::arch::x86_64::*;
    use std::hint::black_box;

    const CHAINS: usize = 12;

    #[target_feature(enable = "avx,avx2")]
    pub fn avx2(n: u64) -> f64 {
        let b = _mm256_set1_pd(black_box(1e-9));
        let c = _mm256_set1_pd(black_box(0.999_999_999));
        let mut v = [_mm256_set1_pd(1.0); CHAINS];
        for _ in 0..n {
            for x in v.iter_mut() {
                *x = _mm256_add_pd(_mm256_mul_pd(*x, c), b);
            }
        }
        v.iter().map(|x| _mm256_cvtsd_f64(*x)).sum()
    }

    #[target_feature(enable = "avx,avx2,avx512f")]
    pub fn avx512(n: u64) -> f64 {
        let b = _mm512_set1_pd(black_box(1e-9));
        let c = _mm512_set1_pd(black_box(0.999_999_999));
        let mut v = [_mm512_set1_pd(1.0); CHAINS];
        for _ in 0..n {
            for x in v.iter_mut() {
                *x = _mm512_add_pd(_mm512_mul_pd(*x, c), b);
            }
        }
        v.iter().map(|x| _mm512_cvtsd_f64(*x)).sum()
    }

    /// Lane operations (one lane's multiply or add) per second.
    pub fn rate(lanes: usize, f: impl Fn(u64) -> f64) -> f64 {
        let n = black_box(20_000_000u64);
        let mut best = f64::MAX;
        for _ in 0..5 {
            let t = std::time::Instant::now();
            black_box(f(n));
            best = best.min(t.elapsed().as_secs_f64());
        }
        (n as usize * CHAINS * 2 * lanes) as f64 / best
    }
}

fn main() {
    #[cfg(target_arch = "x86_64")]
    {
        if !std::is_x86_feature_detected!("avx2") {
            println!("no AVX2 on this CPU");
            return;
        }
        // SAFETY: AVX2 detected above.
        let y = probe::rate(4, |n| unsafe { probe::avx2(n) });
        println!("AVX2    (4 lanes): {:.1} G lane-ops/s", y / 1e9);
        if std::is_x86_feature_detected!("avx512f") {
            // SAFETY: AVX-512 F detected.
            let z = probe::rate(8, |n| unsafe { probe::avx512(n) });
            println!(
                "AVX-512 (8 lanes): {:.1} G lane-ops/s (x{:.2} the AVX2 rate)",
                z / 1e9,
                z / y
            );
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    println!("x86_64 only");
}
