//! Why a run stopped: the divergence and where its first non-finite value
//! appeared, and the limits of `[divergence]`.

use crate::config::DivergenceConfig;
use hsmc_core::ekf::EkfError;
use hsmc_core::{idx, State};

/// Why a run stopped early, and when.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("simulation diverged at t = {t:.2} s: {kind}")]
pub struct Divergence {
    pub t: f64,
    pub kind: DivergenceKind,
}

/// What made a run stop.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum DivergenceKind {
    #[error("{controller} produced a non-finite command {command:?}")]
    NonFiniteCommand {
        controller: &'static str,
        command: [f64; 4],
    },
    #[error("the plant state {state} became {value} while integrating a finite state and input (the plant's dynamics overflowed)")]
    NonFiniteState { state: &'static str, value: f64 },
    #[error("the measurement of {state} is {value} (sensor stage, before the EKF)")]
    NonFiniteMeasurement { state: &'static str, value: f64 },
    #[error("the EKF estimate of {state} became {value} in its {stage} from finite inputs")]
    NonFiniteEstimate {
        state: &'static str,
        value: f64,
        stage: &'static str,
    },
    #[error("lost: the {axis} tracking error {error:.2} m exceeds divergence.max_tracking_error = {bound} m")]
    Lost {
        axis: &'static str,
        error: f64,
        bound: f64,
    },
    #[error("|{state}| = {value:.4} exceeds {limit} = {bound}")]
    LimitExceeded {
        state: &'static str,
        value: f64,
        limit: &'static str,
        bound: f64,
    },
    #[error("EKF update failed: {0}")]
    Ekf(EkfError),
}

impl Divergence {
    pub(super) fn at(t: f64, kind: DivergenceKind) -> Self {
        Self { t, kind }
    }
}

/// The first divergence limit the state violates, if any.
pub(super) fn runaway(x: &State, d: &DivergenceConfig) -> Option<DivergenceKind> {
    if let Some(i) = x.iter().position(|v| !v.is_finite()) {
        return Some(DivergenceKind::NonFiniteState {
            state: idx::NAMES[i],
            value: x[i],
        });
    }
    state_limits(d)
        .iter()
        .find(|(i, lim, _)| x[*i].abs() > *lim)
        .map(|&(i, bound, limit)| DivergenceKind::LimitExceeded {
            state: idx::NAMES[i],
            value: x[i].abs(),
            limit,
            bound,
        })
}

/// Each state's bound in [`runaway`] (component, bound, setting), in the
/// order they are tested.
#[inline(always)]
pub(super) fn state_limits(d: &DivergenceConfig) -> [(usize, f64, &'static str); 12] {
    [
        (idx::X, d.max_position, "divergence.max_position"),
        (idx::Y, d.max_position, "divergence.max_position"),
        (idx::Z, d.max_position, "divergence.max_position"),
        (idx::PHI, d.max_tilt, "divergence.max_tilt"),
        (idx::THETA, d.max_tilt, "divergence.max_tilt"),
        (idx::XD, d.max_velocity, "divergence.max_velocity"),
        (idx::YD, d.max_velocity, "divergence.max_velocity"),
        (idx::ZD, d.max_velocity, "divergence.max_velocity"),
        (idx::PHID, d.max_rate, "divergence.max_rate"),
        (idx::THETAD, d.max_rate, "divergence.max_rate"),
        (idx::PSID, d.max_rate, "divergence.max_rate"),
        (idx::PSI, f64::INFINITY, ""),
    ]
}
