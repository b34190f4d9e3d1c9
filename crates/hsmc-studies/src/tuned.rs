//! The tuned gains of every controller, built in so that the leaderboard
//! and the floor's check run from any folder. The file is this crate's
//! `configs/tuned.toml` (so that the crate packages alone); the
//! repository's `configs/tuned.toml` is a link to it.

pub const TUNED_TOML: &str = include_str!("../configs/tuned.toml");
