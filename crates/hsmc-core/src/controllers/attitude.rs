//! The attitude loop every position law shares (the paper's PD-SMC-AC,
//! paper-model.md §4): the position PD that gives the roll and pitch
//! references ([`super::position_pd`]) and the sliding-mode law that tracks
//! them ([`super::pd_smc`]), under one name.

pub use super::pd_smc::*;
pub use super::position_pd::*;
