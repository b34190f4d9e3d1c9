//! What a study refuses: its options, shards that are not one batch, a row
//! that is not one its tables write, a candidate evaluated elsewhere that
//! failed. Each is one line naming what it refuses.

use hsmc_sim::config::ConfigError;

#[derive(Debug, thiserror::Error)]
pub enum StudyError {
    /// An option refused, named as the front end spells it.
    #[error("{0}")]
    Options(String),
    /// Shards that are not the parts of one batch.
    #[error("{0}")]
    Shards(String),
    /// A table row, or a shard's context, that the study does not write.
    #[error("{0}")]
    Row(String),
    /// An evaluation done elsewhere (a worker, a callback) that failed.
    #[error("{0}")]
    Evaluation(String),
    #[error(transparent)]
    Config(#[from] ConfigError),
}

impl StudyError {
    /// The merged row of cell `index` refused, for `why`.
    pub fn cell(index: usize, why: String) -> Self {
        StudyError::Row(format!("cell {index}: {why}"))
    }
}
