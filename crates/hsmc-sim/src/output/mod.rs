//! File formats: the per-step CSV log ([`csv`]), the metrics JSON
//! ([`json`]), measurement-noise sequences ([`noise`]) and the markdown
//! comparison table ([`markdown`]). Input files are read by
//! [`crate::files`].

pub mod atomic;
pub mod csv;
pub mod json;
pub mod markdown;
pub mod noise;
pub mod set;
mod temp;

pub use self::csv::{csv_header, csv_header_for, csv_line, csv_values, write_csv};
pub use atomic::write_atomic;
pub use json::{write_json, RunReport};
pub use noise::{read_noise_csv, write_noise_csv, ReadError};
pub use set::{remove_temporaries, OutputSet, SetError};
