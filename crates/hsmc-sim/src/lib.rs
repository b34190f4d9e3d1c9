//! Simulation, noise, user references, metrics and file output for hsmc.
//! The math lives in `hsmc-core`; this crate runs it.

pub mod batch;
pub mod bench;
pub mod config;
pub mod faults;
pub mod flight;
pub mod floor;
pub mod leaderboard;
pub mod metrics;
pub mod montecarlo;
pub mod noise;
pub mod output;
pub mod perturb;
pub mod published;
pub mod runner;
pub mod shared;
pub mod sim;
pub mod tune;
pub mod user_reference;

pub use config::Config;
pub use sim::{simulate, simulate_logged, Divergence, LogRow, RunSpec};
