//! Wind: constant, the 1-cosine discrete gust and Dryden turbulence. The
//! wind acts through the plant's linear drag on the air-relative velocity,
//! `F = -K (v - w) = -K v + K w` (world frame, K = the plant's drag), so it
//! enters the plant as the extra force `K w`, held over each control period.

use super::{Fault, FaultConfig};
use crate::noise::stream;
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;

const TURBULENCE_STREAM: u64 = 5;
const FT: f64 = 0.3048;

/// 1-cosine discrete gust of MIL-F-8785C §3.7.3 (MIL-HDBK-1797 §4.9.2):
/// `v = (v_m / 2) (1 - cos(π x / d_m))` over `0 <= x <= 2 d_m`, written in
/// time with the gust length `2 d_m` covered in `length` seconds: rises to
/// `peak` at `length / 2` and returns to zero at `length`.
pub fn one_minus_cosine_gust(peak: f64, tau: f64, length: f64) -> f64 {
    if !(0.0..=length).contains(&tau) {
        return 0.0;
    }
    0.5 * peak * (1.0 - (2.0 * std::f64::consts::PI * tau / length).cos())
}

/// Dryden turbulence intensities and scale lengths, MIL-F-8785C §3.7.2.3
/// low-altitude form (h < 1000 ft, in feet there): `σ_w = 0.1 W20`,
/// `σ_u = σ_v = σ_w / (0.177 + 0.000823 h)^0.4`, `L_w = h`,
/// `L_u = L_v = h / (0.177 + 0.000823 h)^1.2`. Returns ([σ_u, σ_v, σ_w] in
/// m/s, [L_u, L_v, L_w] in m) for `w20` in m/s and `altitude` in m.
pub fn dryden_low_altitude(w20: f64, altitude: f64) -> ([f64; 3], [f64; 3]) {
    let h = (altitude / FT).clamp(10.0, 1000.0);
    let d = 0.177 + 0.000823 * h;
    let sw = 0.1 * w20;
    let su = sw / d.powf(0.4);
    let lu = h / d.powf(1.2) * FT;
    ([su, su, sw], [lu, lu, h * FT])
}

/// The Dryden one-sided power spectral densities (m²/s² per rad/s) at
/// temporal frequency `omega` for airspeed `v`, MIL-F-8785C §3.7.2.2:
/// `Φ_u = σ_u² (2 L_u / (π V)) / (1 + (L_u ω / V)²)`,
/// `Φ_v,w = σ² (L / (π V)) (1 + 3 (L ω / V)²) / (1 + (L ω / V)²)²`.
pub fn dryden_psd(axis: usize, sigma: f64, scale: f64, v: f64, omega: f64) -> f64 {
    let a = (scale * omega / v).powi(2);
    if axis == 0 {
        sigma * sigma * 2.0 * scale / (std::f64::consts::PI * v) / (1.0 + a)
    } else {
        sigma * sigma * scale / (std::f64::consts::PI * v) * (1.0 + 3.0 * a)
            / ((1.0 + a) * (1.0 + a))
    }
}

/// Dryden turbulence realised with the shaping filters of MIL-HDBK-1797
/// §4.9.2 driven by unit-intensity white noise (held over each step, so its
/// samples have variance 1/dt): `H_u = σ_u √(2 L_u / V) / (1 + T_u s)`,
/// `H_v,w = σ √(L / V) (1 + √3 T s) / (1 + T s)²` with `T = L / V`; the
/// second-order filter is split as `√3 / (1 + T s) + (1 - √3) / (1 + T s)²`
/// and each first-order lag is discretised exactly for a held input. The
/// turbulence axes u, v, w are the world x, y, z (mean wind along x). The
/// simulated spectrum matches [`dryden_psd`] (tested).
pub struct DrydenTurbulence {
    gain: [f64; 3],
    a: [f64; 3],
    p: [f64; 3],
    q: [f64; 3],
    dt: f64,
    rng: ChaCha8Rng,
}

impl DrydenTurbulence {
    pub fn new(w20: f64, altitude: f64, airspeed: f64, dt: f64, seed: u64) -> Self {
        let (sigma, scale) = dryden_low_altitude(w20, altitude);
        let t = scale.map(|l| l / airspeed);
        Self {
            gain: [
                sigma[0] * (2.0 * scale[0] / airspeed).sqrt(),
                sigma[1] * (scale[1] / airspeed).sqrt(),
                sigma[2] * (scale[2] / airspeed).sqrt(),
            ],
            a: t.map(|t| (-dt / t).exp()),
            p: [0.0; 3],
            q: [0.0; 3],
            dt,
            rng: stream(seed, TURBULENCE_STREAM),
        }
    }

    /// The turbulence velocity for this step, then advances one step.
    pub fn sample(&mut self) -> [f64; 3] {
        let s3 = 3f64.sqrt();
        let out = [
            self.gain[0] * self.p[0],
            self.gain[1] * (s3 * self.p[1] + (1.0 - s3) * self.q[1]),
            self.gain[2] * (s3 * self.p[2] + (1.0 - s3) * self.q[2]),
        ];
        for i in 0..3 {
            let eta = self.rng.sample::<f64, _>(StandardNormal) / self.dt.sqrt();
            let a = self.a[i];
            self.q[i] = a * self.q[i] + (1.0 - a) * self.p[i];
            self.p[i] = a * self.p[i] + (1.0 - a) * eta;
        }
        out
    }

    /// Runs the filters for 20 time constants of the slowest one, so the
    /// record starts stationary (no start-up transient).
    fn warm_up(&mut self) {
        // 20 time constants of the slowest filter.
        let slowest = self.a.iter().cloned().fold(0.0, f64::max);
        let n = (20.0 / (1.0 - slowest)).min(2e6) as usize;
        for _ in 0..n {
            self.sample();
        }
    }
}

/// All wind faults of a run.
pub struct Wind {
    faults: Vec<(FaultConfig, Option<DrydenTurbulence>)>,
}

impl Wind {
    pub fn new(faults: &[FaultConfig], dt: f64, seed: u64) -> Self {
        let faults = faults
            .iter()
            .filter(|f| {
                matches!(
                    f.fault,
                    Fault::Wind { .. } | Fault::Gust { .. } | Fault::Turbulence { .. }
                )
            })
            .enumerate()
            .map(|(i, f)| {
                let turb = match f.fault {
                    Fault::Turbulence {
                        wind_speed_20ft,
                        altitude,
                        airspeed,
                    } => {
                        let mut d = DrydenTurbulence::new(
                            wind_speed_20ft,
                            altitude.unwrap_or(10.0),
                            airspeed.unwrap_or(5.0),
                            dt,
                            seed.wrapping_add((i as u64) << 32),
                        );
                        d.warm_up();
                        Some(d)
                    }
                    _ => None,
                };
                (f.clone(), turb)
            })
            .collect();
        Self { faults }
    }

    pub fn is_empty(&self) -> bool {
        self.faults.is_empty()
    }

    /// The wind velocity (m/s, world) at `t`; advances the turbulence.
    pub fn velocity(&mut self, t: f64) -> [f64; 3] {
        let mut w = [0.0; 3];
        for (f, turb) in &mut self.faults {
            let v = match (turb, &f.fault) {
                (Some(d), _) => d.sample(),
                (None, Fault::Wind { velocity } | Fault::Gust { velocity }) => *velocity,
                (None, _) => [0.0; 3],
            };
            if !f.active(t) {
                continue;
            }
            for i in 0..3 {
                w[i] += match f.fault {
                    Fault::Gust { .. } => one_minus_cosine_gust(v[i], t - f.start, f.duration),
                    _ => v[i],
                };
            }
        }
        w
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gust_rises_to_its_peak_at_half_length_and_returns_to_zero() {
        assert_eq!(one_minus_cosine_gust(6.0, 0.0, 4.0), 0.0);
        assert!((one_minus_cosine_gust(6.0, 2.0, 4.0) - 6.0).abs() < 1e-12);
        assert!((one_minus_cosine_gust(6.0, 1.0, 4.0) - 3.0).abs() < 1e-12);
        assert!(one_minus_cosine_gust(6.0, 4.0, 4.0).abs() < 1e-12);
        assert_eq!(one_minus_cosine_gust(6.0, 4.5, 4.0), 0.0);
    }

    /// MIL-F-8785C §3.7.2.3 at h = 100 ft, W20 = 15 m/s, worked by hand:
    /// 0.177 + 0.000823·100 = 0.2593; σ_w = 1.5 m/s, σ_u = σ_v = 1.5 ·
    /// 0.2593^-0.4 = 2.57377 m/s; L_w = 100 ft = 30.48 m, L_u = L_v =
    /// 100 / 0.2593^1.2 ft = 153.976 m. The lateral axis has the
    /// longitudinal intensity and scale (not half of them, not L_w).
    #[test]
    fn low_altitude_intensities_follow_mil_f_8785c() {
        let (s, l) = dryden_low_altitude(15.0, 100.0 * FT);
        assert!((s[2] - 1.5).abs() < 1e-12);
        for axis in [0, 1] {
            assert!(
                (s[axis] - 2.573_773_069).abs() < 1e-8,
                "σ[{axis}] = {}",
                s[axis]
            );
            assert!(
                (l[axis] - 153.975_613_279).abs() < 1e-8,
                "L[{axis}] = {}",
                l[axis]
            );
        }
        assert!((l[2] - 30.48).abs() < 1e-12);
        // h = 10 m (32.8 ft), the suite's altitude: L_u = L_v = 67.366 m, L_w = 10 m.
        let (s, l) = dryden_low_altitude(15.0, 10.0);
        assert!(
            (l[0] - 67.365_951_224).abs() < 1e-8 && l[1] == l[0] && (l[2] - 10.0).abs() < 1e-12
        );
        assert!((s[0] - 2.832_944_553).abs() < 1e-8 && s[1] == s[0]);
        // Below 10 ft and above 1000 ft the low-altitude form is held at its ends.
        assert_eq!(
            dryden_low_altitude(15.0, 1.0),
            dryden_low_altitude(15.0, 2.0)
        );
        assert_eq!(
            dryden_low_altitude(15.0, 900.0),
            dryden_low_altitude(15.0, 400.0)
        );
        assert_ne!(
            dryden_low_altitude(15.0, 200.0),
            dryden_low_altitude(15.0, 400.0)
        );
    }

    /// Relative standard error of a Welch band estimate: `m` adjacent bins
    /// of `k` Hann-windowed segments of `n` samples that overlap by half.
    /// Periodogram ordinates of a locally flat spectrum correlate as
    /// `ρ = |Σ w_a w_b e^(-2πi j t/n)|² / (Σ w²)²` (j bins apart, within a
    /// segment or between neighbours); the band sum's variance is the sum of
    /// all those correlations (the degrees of freedom are 2 (m k)² / Σρ).
    fn welch_band_relative_se(win: &[f64], m: usize, k: usize) -> f64 {
        let n = win.len();
        let wss: f64 = win.iter().map(|w| w * w).sum();
        let rho = |j: usize, shift: usize| {
            let (mut re, mut im) = (0.0, 0.0);
            for t in 0..n - shift {
                let ph = -2.0 * std::f64::consts::PI * (j * t) as f64 / n as f64;
                let w = win[t] * win[t + shift];
                re += w * ph.cos();
                im += w * ph.sin();
            }
            (re * re + im * im) / (wss * wss)
        };
        let band = |shift: usize| -> f64 {
            (0..m)
                .map(|a| (0..m).map(|b| rho(a.abs_diff(b), shift)).sum::<f64>())
                .sum()
        };
        let var = k as f64 * band(0) + 2.0 * (k - 1) as f64 * band(n / 2);
        var.sqrt() / (m * k) as f64
    }

    /// Welch estimate of the one-sided PSD (per rad/s) against the analytic
    /// Dryden spectrum, per axis, in bands from 0.03 to 2 Hz, and the
    /// variance against σ². The tolerances come from the estimates' own
    /// sampling error: 4 standard errors (the band's from its degrees of
    /// freedom, [`welch_band_relative_se`]; the variance's `√(2 T / T_rec)`
    /// with the filter time constant T) plus 2 % for the held-noise
    /// discretisation and the window's leakage. Over seeds 1..=20 the mean
    /// ratio per band is 0.977-1.032 and the standard deviation of
    /// (ratio - 1) / se is 0.92-1.25: the standard errors are the right size.
    fn dryden_spectrum_matches(seed: u64) {
        let (dt, v, w20, h) = (0.01, 5.0, 15.0, 10.0);
        let (sigma, scale) = dryden_low_altitude(w20, h);
        let mut d = DrydenTurbulence::new(w20, h, v, dt, seed);
        d.warm_up();
        let seg = 16384usize;
        let nseg = 40;
        let x: Vec<[f64; 3]> = (0..seg * nseg).map(|_| d.sample()).collect();
        let win: Vec<f64> = (0..seg)
            .map(|k| 0.5 - 0.5 * (2.0 * std::f64::consts::PI * k as f64 / seg as f64).cos())
            .collect();
        let wss: f64 = win.iter().map(|w| w * w).sum();
        // Segments overlapping by half: 2 nseg - 1 of them.
        let starts: Vec<usize> = (0..2 * nseg - 1).map(|s| s * seg / 2).collect();
        let record = x.len() as f64 * dt;
        for axis in 0..3 {
            let var = x.iter().map(|s| s[axis] * s[axis]).sum::<f64>() / x.len() as f64;
            let tol = 4.0 * (2.0 * scale[axis] / v / record).sqrt() + 0.02;
            assert!(
                (var / (sigma[axis] * sigma[axis]) - 1.0).abs() < tol,
                "seed {seed}, axis {axis}: variance {var} vs σ² {} (tolerance {tol:.3})",
                sigma[axis] * sigma[axis]
            );
            for (f_lo, f_hi) in [(0.03, 0.05), (0.1, 0.12), (0.5, 0.55), (1.8, 2.0)] {
                let (k_lo, k_hi) = (
                    (f_lo * seg as f64 * dt) as usize,
                    (f_hi * seg as f64 * dt) as usize,
                );
                let mut est = 0.0;
                let mut ana = 0.0;
                for &s0 in &starts {
                    let chunk = &x[s0..s0 + seg];
                    for k in k_lo..=k_hi {
                        let om = 2.0 * std::f64::consts::PI * k as f64 / (seg as f64 * dt);
                        // e^(-i ω n dt) by rotation, renormalised every 1024 steps.
                        let (c, s) = ((om * dt).cos(), -(om * dt).sin());
                        let (mut pr, mut pi) = (1.0, 0.0);
                        let (mut re, mut im) = (0.0, 0.0);
                        for (n, v) in chunk.iter().enumerate() {
                            let wv = win[n] * v[axis];
                            re += wv * pr;
                            im += wv * pi;
                            (pr, pi) = (pr * c - pi * s, pr * s + pi * c);
                            if n % 1024 == 1023 {
                                let ph = -om * (n + 1) as f64 * dt;
                                (pr, pi) = (ph.cos(), ph.sin());
                            }
                        }
                        // Two-sided S(f) = dt |X|² / Σw²; one-sided per rad/s = S / π.
                        est += dt * (re * re + im * im) / wss / std::f64::consts::PI;
                        ana += dryden_psd(axis, sigma[axis], scale[axis], v, om);
                    }
                }
                let ratio = est / ana;
                let se = welch_band_relative_se(&win, k_hi - k_lo + 1, starts.len());
                let tol = 4.0 * se + 0.02;
                assert!(
                    (ratio - 1.0).abs() < tol,
                    "seed {seed}, axis {axis}, {f_lo}-{f_hi} Hz: simulated/analytic PSD = {ratio:.3} (tolerance {tol:.3})"
                );
                if std::env::var_os("HSMC_PRINT_DRYDEN").is_some() {
                    println!("seed {seed} axis {axis} band {f_lo}-{f_hi}: ratio {ratio:.4} se {se:.4} z {:.2}", (ratio - 1.0) / se);
                }
            }
        }
    }

    #[test]
    fn simulated_dryden_spectrum_matches_the_analytic_psd() {
        dryden_spectrum_matches(7);
    }

    /// The same for seeds 1..=20 (about 20 s):
    /// `cargo test --release -p hsmc-sim dryden -- --ignored`.
    #[test]
    #[ignore]
    fn simulated_dryden_spectrum_matches_for_twenty_seeds() {
        for seed in 1..=20 {
            dryden_spectrum_matches(seed);
        }
    }
}
