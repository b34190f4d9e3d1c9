//! Figures, the comparison with the published curves (`hsmc reproduce`) and
//! the HTML report (`hsmc report`).

pub mod convergence;
pub mod heatmap;
pub mod leaderboard;
pub mod noise_recovery;
pub mod page;
pub mod plot;
pub mod published;
pub mod report;
pub mod reproduce;
pub mod signals;

use std::path::PathBuf;

/// Why a figure, a comparison or the report could not be made.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    #[error(transparent)]
    Plot(#[from] plot::PlotError),
    #[error(transparent)]
    Published(#[from] published::PublishedError),
    #[error(transparent)]
    Recovery(#[from] noise_recovery::RecoveryError),
    #[error(transparent)]
    Config(#[from] hsmc_sim::config::ConfigError),
    #[error(transparent)]
    Output(#[from] hsmc_sim::output::SetError),
    #[error("{path}: {msg}")]
    Input { path: PathBuf, msg: String },
}
