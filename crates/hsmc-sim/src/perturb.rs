//! Plant-parameter perturbations of a batch (`--perturb`): each run's plant
//! drawn from its seed's own stream.

use crate::noise::stream;
use hsmc_core::params::VehicleParams;
use rand::Rng;

const PERTURB_STREAM: u64 = 4;

/// A `--perturb` value that does not parse.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum PerturbError {
    #[error("'{0}' is not name=fraction")]
    NotNameValue(String),
    #[error("'{0}' is not a number")]
    NotANumber(String),
    #[error("{0}={1}: the fraction must be in [0, 1)")]
    OutOfRange(String, f64),
    #[error("unknown parameter '{0}' (mass, inertia, drag)")]
    UnknownParameter(String),
    #[error("'{0}' is given twice")]
    Duplicate(String),
}

/// Relative half-widths of the uniform plant-parameter perturbation.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Perturbation {
    pub mass: f64,
    pub inertia: f64,
    pub drag: f64,
}

impl Perturbation {
    /// Parses `mass=0.2,inertia=0.3,drag=0.5` (any subset).
    pub fn parse(s: &str) -> Result<Self, PerturbError> {
        let mut p = Perturbation::default();
        let mut seen: Vec<&str> = Vec::new();
        for part in s.split(',').filter(|x| !x.trim().is_empty()) {
            let (k, v) = part
                .split_once('=')
                .ok_or_else(|| PerturbError::NotNameValue(part.to_string()))?;
            let v: f64 = v
                .trim()
                .parse()
                .map_err(|_| PerturbError::NotANumber(v.to_string()))?;
            if !(0.0..1.0).contains(&v) {
                return Err(PerturbError::OutOfRange(k.to_string(), v));
            }
            let key = k.trim();
            if seen.contains(&key) {
                return Err(PerturbError::Duplicate(key.to_string()));
            }
            seen.push(key);
            match key {
                "mass" => p.mass = v,
                "inertia" => p.inertia = v,
                "drag" => p.drag = v,
                other => return Err(PerturbError::UnknownParameter(other.to_string())),
            }
        }
        Ok(p)
    }

    /// The `--perturb` text of this perturbation (empty if none).
    pub fn spec(&self) -> String {
        if self.is_none() {
            return String::new();
        }
        format!(
            "mass={},inertia={},drag={}",
            self.mass, self.inertia, self.drag
        )
    }

    pub fn is_none(&self) -> bool {
        *self == Perturbation::default()
    }

    /// The plant of the run with `seed`: each parameter scaled by an
    /// independent U(1 - f, 1 + f) drawn from the seed's own stream.
    pub fn plant(&self, nominal: &VehicleParams, seed: u64) -> VehicleParams {
        let mut rng = stream(seed, PERTURB_STREAM);
        let mut u = |f: f64| {
            if f > 0.0 {
                1.0 + rng.random_range(-f..f)
            } else {
                1.0
            }
        };
        let mut p = *nominal;
        p.mass *= u(self.mass);
        for i in 0..3 {
            p.inertia[i] *= u(self.inertia);
        }
        for i in 0..3 {
            p.drag[i] *= u(self.drag);
        }
        p
    }
}
