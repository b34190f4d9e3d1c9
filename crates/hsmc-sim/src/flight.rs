//! The flight-loop API's configuration from a simulator configuration, and
//! the one-line errors for the settings it does not cover.

use crate::config::{Config, FilterInput, ReferenceDerivatives};
use crate::sim::gate_thresholds;
use hsmc_core::controllers::ControllerKind;
use hsmc_core::flight::FlightConfig;

/// A setting the flight loop does not cover (field, what it needs).
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{field}: {needs}")]
pub struct FlightConfigError {
    pub field: &'static str,
    pub needs: &'static str,
}

impl Config {
    /// What a [`hsmc_core::flight::FlightController`] needs to fly `kind`
    /// as the simulator does with this (resolved) configuration, with the
    /// innovation-gate thresholds of `ekf.gate_probability`. The flight
    /// loop runs the corrected order only: filter with the input applied
    /// over the last period, no estimate delay, the reference's analytic
    /// derivatives (the `default` preset; the paper preset differs).
    pub fn flight_config(&self, kind: ControllerKind) -> Result<FlightConfig, FlightConfigError> {
        let sim = &self.simulation;
        let refuse = |field, needs| Err(FlightConfigError { field, needs });
        if sim.filter_input != FilterInput::Previous {
            return refuse(
                "simulation.filter_input",
                "the flight loop filters with the previous input only (\"previous\")",
            );
        }
        if sim.estimate_delay != 0 {
            return refuse(
                "simulation.estimate_delay",
                "the flight loop has no estimate delay (0)",
            );
        }
        if sim.reference_derivatives != ReferenceDerivatives::Analytic {
            return refuse(
                "simulation.reference_derivatives",
                "the flight loop takes the reference as given (\"analytic\")",
            );
        }
        Ok(FlightConfig {
            controller: kind,
            gains: self.controllers,
            vehicle: self.vehicle,
            rotors: self.rotors,
            ekf: self.ekf,
            ts: sim.ts,
            gate: gate_thresholds(self.ekf.gate_probability),
            initial_estimate: self.initial.estimate,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::presets::Preset;

    #[test]
    fn default_preset_flies_and_paper_preset_is_refused_by_name() {
        let fc = Preset::Default
            .config()
            .flight_config(ControllerKind::Pid)
            .unwrap();
        assert_eq!(fc.ts, 0.01);
        assert!(fc.gate.is_some(), "the default gate is on");
        let e = Preset::Paper
            .config()
            .flight_config(ControllerKind::Pid)
            .unwrap_err();
        assert_eq!(e.field, "simulation.filter_input");
        assert!(
            e.to_string().starts_with("simulation.filter_input: "),
            "{e}"
        );
    }
}
