//! The configuration's error type, shared by the modules that check what
//! they are configured with (configuration, fault models).

/// A configuration problem, naming the field.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    #[error("{file}: {msg}")]
    Parse { file: String, msg: String },
    #[error("cannot read config {file}: {source}")]
    Io {
        file: String,
        source: std::io::Error,
    },
    #[error("config field {field}: {msg}")]
    Invalid { field: String, msg: String },
}

pub fn invalid(field: &str, msg: String) -> ConfigError {
    ConfigError::Invalid {
        field: field.to_string(),
        msg,
    }
}
