//! Simulation, noise, user references, metrics and file output for hsmc.
//! The math lives in `hsmc-core`; this crate runs it.

pub mod arguments;
pub mod batch;
pub mod config;
pub mod controller;
pub mod ecl;
pub mod error;
pub mod fault_suite;
pub mod faults;
pub mod files;
pub mod fleet;
pub mod flight;
pub mod metrics;
pub mod montecarlo;
pub mod noise;
pub mod output;
pub mod perturb;
pub mod plant;
pub mod replay;
pub mod runner;
pub mod sensors;
pub mod shared;
pub mod sim;
pub mod user_reference;

pub use config::Config;
pub use runner::{run, run_spec, Log, RunResult};
pub use sim::{Divergence, LogRow, PlantLog, RunSpec};
