//! The studies of hsmc, each owning its computation and its tables: the
//! fault suite, tuning, the leaderboard, the published targets, the
//! set-point floor and the speed benchmark. They run on hsmc-sim's engine
//! and batch runner; hsmc-cli parses their flags and prints, hsmc-report
//! draws them.

pub mod bench;
pub mod error;
pub mod floor;
pub mod leaderboard;
pub mod merged;
pub mod published;
pub mod shard;
pub mod suite;
pub mod suite_batch;
pub mod suite_outcome;
pub mod suite_table;
pub mod tune;
pub mod tuned;
