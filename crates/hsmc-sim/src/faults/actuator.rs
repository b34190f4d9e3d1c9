//! Actuator faults between the actuator limits and the plant: a rotor's
//! loss of effectiveness and a first-order lag of the rotor speeds. The
//! controller and the EKF keep assuming the commanded wrench.

use super::{is_actuator, FaultConfig, FaultKind};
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
                .filter(|f| is_actuator(f.kind))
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
        for f in self.faults.iter().filter(|f| f.kind == FaultKind::MotorLag) {
            if f.active(t) {
                // Exact discretisation of w' = (w_cmd - w) / tau for a held command.
                let alpha = 1.0 - (-self.ts / f.tau.unwrap_or(1e-6)).exp();
                let prev = self.w.unwrap_or(*w_cmd);
                for i in 0..4 {
                    w[i] = prev[i] + alpha * (w_cmd[i] - prev[i]);
                }
            }
        }
        self.w = Some(w);
        let mut w2 = w.map(|v| v * v.abs());
        for f in self
            .faults
            .iter()
            .filter(|f| f.kind == FaultKind::RotorLoss)
        {
            if f.active(t) {
                // A weaker rotor loses thrust and drag torque alike.
                w2[f.rotor.unwrap_or(1) - 1] *= 1.0 - f.loss.unwrap_or(0.0);
            }
        }
        wrench_from_rotor_squares(rotors, &w2)
    }
}
