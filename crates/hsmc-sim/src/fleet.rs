//! `[fleet]`: what varies between real flights of one airframe, drawn per
//! seed from the seed's own stream: the initial pose, the airframe's
//! parameters within their uncertainty, and light turbulence. The real
//! airframes set it (`[vehicle] airframe`); the paper's vehicle leaves it
//! off, so that its seeds vary only the sensor noise.

use crate::faults::{Fault, FaultConfig};
use crate::noise::stream;
use hsmc_core::idx;
use hsmc_core::params::VehicleParams;
use hsmc_core::rigid_body::Airframe;
use rand::Rng;
use serde::{Deserialize, Serialize};

const FLEET_STREAM: u64 = 7;

/// Half-widths of the uniform draws (0: that quantity does not vary).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct FleetConfig {
    /// Initial position offset per axis (m).
    pub position: f64,
    /// Initial roll, pitch and yaw offset (rad).
    pub attitude: f64,
    /// Relative mass error (0.05: ±5 %).
    pub mass: f64,
    /// Relative error of each principal inertia.
    pub inertia: f64,
    /// Relative thrust-coefficient error of the rigid body's rotors (the
    /// paper plant has no rotors: ignored there).
    pub k_eta: f64,
    /// Relative motor time-constant error of the rigid body.
    pub tau_m: f64,
    /// Dryden turbulence every flight meets, as its W20 (m/s; 7.7 is
    /// MIL-F-8785C's light turbulence); 0: none.
    pub turbulence: f64,
}

/// One flight's draw.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FleetDraw {
    /// Offsets of x, y, z (m) and roll, pitch, yaw (rad).
    pub pose: [f64; 6],
    pub mass: f64,
    pub inertia: [f64; 3],
    pub k_eta: f64,
    pub tau_m: f64,
}

impl FleetConfig {
    /// The light fleet variation of a real airframe: position within
    /// 0.5 m, attitude within 5°, mass ±5 %, inertia ±10 %, k_η ±5 %,
    /// τ_m ±20 %, light turbulence.
    pub const REAL_AIRFRAME: FleetConfig = FleetConfig {
        position: 0.5,
        attitude: 5.0 * core::f64::consts::PI / 180.0,
        mass: 0.05,
        inertia: 0.1,
        k_eta: 0.05,
        tau_m: 0.2,
        turbulence: 7.7,
    };

    pub fn is_none(&self) -> bool {
        *self == Self::default()
    }

    /// The draw of the flight with `seed`.
    pub fn draw(&self, seed: u64) -> FleetDraw {
        let mut rng = stream(seed, FLEET_STREAM);
        let mut u = |half: f64| {
            if half > 0.0 {
                rng.random_range(-half..half)
            } else {
                0.0
            }
        };
        let pose = [
            u(self.position),
            u(self.position),
            u(self.position),
            u(self.attitude),
            u(self.attitude),
            u(self.attitude),
        ];
        let mass = 1.0 + u(self.mass);
        let inertia = [0, 1, 2].map(|_| 1.0 + u(self.inertia));
        FleetDraw {
            pose,
            mass,
            inertia,
            k_eta: 1.0 + u(self.k_eta),
            tau_m: 1.0 + u(self.tau_m),
        }
    }

    /// The fault rows of a run with the fleet's turbulence added.
    pub fn with_turbulence(&self, faults: &[FaultConfig]) -> Vec<FaultConfig> {
        let mut all = faults.to_vec();
        if self.turbulence > 0.0 {
            all.push(FaultConfig {
                fault: Fault::Turbulence {
                    wind_speed_20ft: self.turbulence,
                    altitude: None,
                    airspeed: None,
                },
                start: 0.0,
                duration: 0.0,
            });
        }
        all
    }
}

impl FleetDraw {
    /// No variation.
    pub const NONE: FleetDraw = FleetDraw {
        pose: [0.0; 6],
        mass: 1.0,
        inertia: [1.0; 3],
        k_eta: 1.0,
        tau_m: 1.0,
    };

    /// `state` moved by the pose offsets.
    pub fn offset(&self, state: &[f64; 12]) -> [f64; 12] {
        let mut s = *state;
        for (k, i) in [idx::X, idx::Y, idx::Z, idx::PHI, idx::THETA, idx::PSI]
            .into_iter()
            .enumerate()
        {
            s[i] += self.pose[k];
        }
        s
    }

    /// The vehicle with this flight's mass and inertia.
    pub fn vehicle(&self, v: &VehicleParams) -> VehicleParams {
        let mut p = *v;
        p.mass *= self.mass;
        for i in 0..3 {
            p.inertia[i] *= self.inertia[i];
        }
        p
    }

    /// The rigid body with this flight's rotor constant and motor lag.
    pub fn airframe(&self, a: Airframe) -> Airframe {
        let mut b = a.with_tau_m(a.tau_m() * self.tau_m);
        b.k_eta = a.k_eta * self.k_eta;
        b
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn draws_stay_within_their_half_widths_and_repeat_per_seed() {
        let f = FleetConfig::REAL_AIRFRAME;
        let mut spread = [0.0f64; 6];
        for seed in 0..200 {
            let d = f.draw(seed);
            assert_eq!(d, f.draw(seed));
            for k in 0..3 {
                assert!(d.pose[k].abs() < 0.5 && d.pose[k + 3].abs() < f.attitude);
            }
            assert!((d.mass - 1.0).abs() < 0.05 && (d.tau_m - 1.0).abs() < 0.2);
            assert!(d.inertia.iter().all(|i| (i - 1.0).abs() < 0.1));
            assert!((d.k_eta - 1.0).abs() < 0.05);
            for k in 0..6 {
                spread[k] = spread[k].max(d.pose[k].abs());
            }
        }
        // Two hundred draws fill most of each interval.
        assert!(
            spread[0] > 0.45 && spread[3] > 0.9 * f.attitude,
            "{spread:?}"
        );
        assert_ne!(f.draw(1).pose, f.draw(2).pose);
        assert_eq!(FleetConfig::default().draw(3), FleetDraw::NONE);
        let faults = f.with_turbulence(&[]);
        assert!(matches!(
            faults[0].fault,
            Fault::Turbulence { wind_speed_20ft, .. } if wind_speed_20ft == 7.7
        ));
        assert!(FleetConfig::default().with_turbulence(&[]).is_empty());
    }

    /// Each quantity is uniform on its own half-width: over 6000 draws of
    /// a fleet whose half-widths all differ (so a swapped field shows), its
    /// mean is 0 (within 4 standard errors), its variance half²/3 (within
    /// 5 %: the sample variance's relative standard error here is 1.3 %),
    /// it reaches 99 % of its half-width and never passes it, and no two
    /// quantities are correlated (|r| < 0.06, 4.6 standard errors).
    #[test]
    fn draws_are_uniform_on_their_own_half_widths_and_independent() {
        let f = FleetConfig {
            position: 0.3,
            attitude: 0.07,
            mass: 0.05,
            inertia: 0.11,
            k_eta: 0.13,
            tau_m: 0.17,
            turbulence: 0.0,
        };
        let half = [
            0.3, 0.3, 0.3, 0.07, 0.07, 0.07, 0.05, 0.11, 0.11, 0.11, 0.13, 0.17,
        ];
        let n = 6000;
        let draws: Vec<[f64; 12]> = (0..n as u64)
            .map(|seed| {
                let d = f.draw(seed);
                let p = d.pose;
                let i = d.inertia;
                [
                    p[0],
                    p[1],
                    p[2],
                    p[3],
                    p[4],
                    p[5],
                    d.mass - 1.0,
                    i[0] - 1.0,
                    i[1] - 1.0,
                    i[2] - 1.0,
                    d.k_eta - 1.0,
                    d.tau_m - 1.0,
                ]
            })
            .collect();
        let mean = |k: usize| draws.iter().map(|d| d[k]).sum::<f64>() / n as f64;
        for (k, h) in half.iter().enumerate() {
            let m = mean(k);
            let var = draws.iter().map(|d| (d[k] - m).powi(2)).sum::<f64>() / (n - 1) as f64;
            let want = h * h / 3.0;
            assert!(
                m.abs() < 4.0 * (want / n as f64).sqrt(),
                "quantity {k}: mean {m}"
            );
            assert!(
                (var / want - 1.0).abs() < 0.05,
                "quantity {k}: variance {var}, want {want}"
            );
            let top = draws.iter().map(|d| d[k].abs()).fold(0.0, f64::max);
            assert!(
                top < *h && top > 0.99 * h,
                "quantity {k}: |max| {top}, half-width {h}"
            );
            for j in 0..k {
                let mj = mean(j);
                let cov = draws.iter().map(|d| (d[k] - m) * (d[j] - mj)).sum::<f64>() / n as f64;
                let r = cov / (want * half[j] * half[j] / 3.0).sqrt();
                assert!(r.abs() < 0.06, "quantities {j} and {k}: correlation {r}");
            }
        }
    }

    /// The draw of seed 1, pinned: every published real-airframe batch
    /// flies these values, so a change to the stream, the order of the
    /// draws or their sign changes results (re-pin only on purpose).
    #[test]
    fn the_draw_of_a_seed_is_pinned() {
        let d = FleetConfig::REAL_AIRFRAME.draw(1);
        let want = FleetDraw {
            pose: [
                -0.0349959814456815,
                0.2435940879377836,
                0.37183993478624866,
                0.03600008806747301,
                0.04346558083654446,
                -0.03203251593918199,
            ],
            mass: 0.9723283122214844,
            inertia: [0.9959894164817147, 0.9102071524068944, 0.9897278552295081],
            k_eta: 0.9776086598615865,
            tau_m: 0.8745548321580673,
        };
        assert_eq!(d, want);
    }

    /// The real airframes' fleet, value by value (docs/real-vehicle.md).
    #[test]
    fn the_real_airframe_fleet_is_the_documented_one() {
        let f = FleetConfig::REAL_AIRFRAME;
        assert_eq!(
            [
                f.position,
                f.attitude.to_degrees(),
                f.mass,
                f.inertia,
                f.k_eta,
                f.tau_m,
                f.turbulence
            ],
            [0.5, 5.0, 0.05, 0.1, 0.05, 0.2, 7.7]
        );
        assert!(!f.is_none() && FleetConfig::default().is_none());
    }

    #[test]
    fn a_draw_scales_the_vehicle_and_the_rotors() {
        let d = FleetDraw {
            pose: [0.1, -0.2, 0.3, 0.01, -0.02, 0.03],
            mass: 1.04,
            inertia: [0.9, 1.1, 0.95],
            k_eta: 0.97,
            tau_m: 1.2,
        };
        let v = d.vehicle(&VehicleParams::default());
        assert_eq!(v.mass, 1.96 * 1.04);
        assert_eq!(v.inertia, [0.00149 * 0.9, 0.00153 * 1.1, 0.00532 * 0.95]);
        let a = d.airframe(hsmc_core::rigid_body::airframes::crazyflie());
        assert_eq!((a.k_eta, a.tau_m()), (2.3e-8 * 0.97, 0.072 * 1.2));
        let s = d.offset(&[0.0; 12]);
        assert_eq!(s[idx::Z], 0.3);
        assert_eq!(s[idx::PSI], 0.03);
        assert_eq!(s[idx::XD], 0.0);
    }
}
