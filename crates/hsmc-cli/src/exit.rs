//! Exit codes, one-line errors, and output that survives a closed or full
//! standard output or an unwritable standard error.
//!
//! `out!` writes a line to stdout. If the reader went away (`| head`:
//! broken pipe) the rest of the output is dropped quietly and the work goes
//! on (files are still written, the exit code still says how it went); any
//! other write error (`> /dev/full`) is remembered and reported at the end
//! with exit code 1 at least. `err!` writes to stderr and never panics.

use std::sync::Mutex;

/// `println!` that never panics and never ends the program (see the module).
macro_rules! out {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        if !$crate::exit::stdout_closed() {
            let mut o = std::io::stdout().lock();
            if let Err(e) = writeln!(o, $($t)*).and_then(|_| o.flush()) {
                $crate::exit::stdout_failed(e);
            }
        }
    }};
}

/// `eprintln!` that ignores an unwritable stderr instead of panicking.
macro_rules! err {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stderr(), $($t)*);
    }};
}

/// The first stdout write error, if any.
static STDOUT_ERROR: Mutex<Option<std::io::ErrorKind>> = Mutex::new(None);
static STDOUT_MESSAGE: Mutex<String> = Mutex::new(String::new());

pub(crate) fn stdout_failed(e: std::io::Error) {
    let mut k = STDOUT_ERROR.lock().unwrap_or_else(|p| p.into_inner());
    if k.is_none() {
        *k = Some(e.kind());
        *STDOUT_MESSAGE.lock().unwrap_or_else(|p| p.into_inner()) = e.to_string();
    }
}

/// Stdout failed before: write nothing more to it.
pub(crate) fn stdout_closed() -> bool {
    STDOUT_ERROR
        .lock()
        .unwrap_or_else(|p| p.into_inner())
        .is_some()
}

/// The exit code after the command returned `code`: a stdout error other
/// than a closed pipe is reported and makes the run fail.
pub(crate) fn finish(code: u8) -> u8 {
    use std::io::Write as _;
    if !stdout_closed() {
        if let Err(e) = std::io::stdout().flush() {
            stdout_failed(e);
        }
    }
    let kind = *STDOUT_ERROR.lock().unwrap_or_else(|p| p.into_inner());
    match kind {
        Some(std::io::ErrorKind::BrokenPipe) | None => code,
        Some(_) => {
            let msg = STDOUT_MESSAGE
                .lock()
                .unwrap_or_else(|p| p.into_inner())
                .clone();
            err!("error: cannot write standard output: {msg}");
            code.max(1)
        }
    }
}

/// Exit code for bad usage or bad input.
pub(crate) const EXIT_USAGE: u8 = 2;
/// Exit code for a run that diverged or was lost (its outputs are still written).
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
