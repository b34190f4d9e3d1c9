//! Exit codes, one-line errors and output that survives a closed stdout.

/// `println!` that ends the program quietly when stdout is closed (e.g.
/// piped into `head`) instead of panicking.
macro_rules! out {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        if writeln!(std::io::stdout(), $($t)*).is_err() {
            std::process::exit(0);
        }
    }};
}

/// Exit code for bad usage or bad input.
pub(crate) const EXIT_USAGE: u8 = 2;
/// Exit code for a run that diverged (its outputs are still written).
pub(crate) const EXIT_DIVERGED: u8 = 3;
/// Exit code when a reproduced curve deviates beyond its tolerance.
pub(crate) const EXIT_DEVIATES: u8 = 4;

/// An input error: reported on one line with exit code 2.
#[derive(Debug)]
pub(crate) struct UsageError(String);
impl std::fmt::Display for UsageError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}
impl std::error::Error for UsageError {}

pub(crate) fn usage(msg: impl std::fmt::Display) -> anyhow::Error {
    UsageError(msg.to_string()).into()
}

/// Clap's multi-line messages folded into one line.
pub(crate) fn one_line(e: &clap::Error) -> String {
    e.to_string()
        .lines()
        .map(str::trim)
        .filter(|l| {
            !l.is_empty() && !l.starts_with("Usage:") && !l.starts_with("For more information")
        })
        .collect::<Vec<_>>()
        .join(" ")
}
