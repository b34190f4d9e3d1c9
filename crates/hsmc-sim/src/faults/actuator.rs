//! Actuator faults between the actuator limits and the plant: a rotor's
//! loss of effectiveness and a first-order lag of the rotor speeds. The
//! controller and the EKF keep assuming the commanded wrench.

use super::{is_actuator, Fault, FaultConfig};
use hsmc_core::mixer::wrench_from_rotor_squares;
use hsmc_core::params::RotorParams;
use hsmc_core::Input;

/// The actuator faults of a run and the rotor speeds they hold.
pub struct ActuatorFaults {
    faults: Vec<FaultConfig>,
    /// Rotor speeds after the lag (None before the first command).
    w: Option<[f64; 4]>,
    ts: f64,
}

impl ActuatorFaults {
    pub fn new(faults: &[FaultConfig], ts: f64) -> Self {
        Self {
            faults: faults
                .iter()
                .filter(|f| is_actuator(f.kind()))
                .cloned()
                .collect(),
            w: None,
            ts,
        }
    }

    pub fn is_empty(&self) -> bool {
        self.faults.is_empty()
    }

    /// The wrench the rotors produce at `t` when commanded to speeds `w_cmd`
    /// (signed: a negative speed stands for a negative w²).
    pub fn apply(&mut self, t: f64, w_cmd: &[f64; 4], rotors: &RotorParams) -> Input {
        let mut w = *w_cmd;
        for f in &self.faults {
            if let (Fault::MotorLag { tau }, true) = (&f.fault, f.active(t)) {
                // Exact discretisation of w' = (w_cmd - w) / tau for a held command.
                let alpha = 1.0 - (-self.ts / tau).exp();
                let prev = self.w.unwrap_or(*w_cmd);
                for i in 0..4 {
                    w[i] = prev[i] + alpha * (w_cmd[i] - prev[i]);
                }
            }
        }
        self.w = Some(w);
        let mut w2 = w.map(|v| v * v.abs());
        for f in &self.faults {
            if let (Fault::RotorLoss { rotor, loss }, true) = (&f.fault, f.active(t)) {
                // A weaker rotor loses thrust and drag torque alike.
                w2[rotor - 1] *= 1.0 - loss;
            }
        }
        wrench_from_rotor_squares(rotors, &w2)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Rotor r (1-4) at 60 % loss: its w² scaled by 0.4 in the "+" mixer
    /// `Fz = k_t Σ w²`, `C1 = l k_t (w4² - w2²)`, `C2 = l k_t (w3² - w1²)`,
    /// `C3 = k_d (-w1² + w2² - w3² + w4²)`, written out per rotor.
    #[test]
    fn rotor_loss_weakens_the_named_rotor_only() {
        let rotors = RotorParams::default();
        let (kt, kd, l) = (rotors.kt, rotors.kd, rotors.arm);
        let w_cmd = [400.0, 410.0, 420.0, 430.0];
        let mut seen = Vec::new();
        for r in 1..=4 {
            let f = FaultConfig::new(
                Fault::RotorLoss {
                    rotor: r,
                    loss: 0.6,
                },
                1.0,
                0.0,
            );
            let mut a = ActuatorFaults::new(&[f], 0.01);
            let before = a.apply(0.5, &w_cmd, &rotors);
            let got = a.apply(1.5, &w_cmd, &rotors);
            let sq: Vec<f64> = (0..4)
                .map(|i| w_cmd[i] * w_cmd[i] * if i + 1 == r { 0.4 } else { 1.0 })
                .collect();
            let want = [
                kt * (sq[0] + sq[1] + sq[2] + sq[3]),
                l * kt * (sq[3] - sq[1]),
                l * kt * (sq[2] - sq[0]),
                kd * (-sq[0] + sq[1] - sq[2] + sq[3]),
            ];
            for i in 0..4 {
                assert!(
                    (got[i] - want[i]).abs() <= 1e-12 * want[0],
                    "rotor {r}, wrench[{i}]: {} vs {}",
                    got[i],
                    want[i]
                );
            }
            // Before the start: the commanded wrench, unweakened.
            let full = kt * w_cmd.iter().map(|w| w * w).sum::<f64>();
            assert!((before[0] - full).abs() <= 1e-12 * full);
            seen.push(got);
        }
        for a in 0..4 {
            for b in a + 1..4 {
                assert_ne!(
                    seen[a],
                    seen[b],
                    "rotors {} and {} give the same wrench",
                    a + 1,
                    b + 1
                );
            }
        }
    }
}
