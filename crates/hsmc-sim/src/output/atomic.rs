//! Outputs are written to a temporary file next to the target and renamed
//! over it when complete, so an interrupted run never leaves a truncated
//! file that looks complete (nor half of a pair next to a stale other half).

use super::set::{OutputSet, SetError};
use std::io::{self, Write};
use std::path::Path;

/// Writes `path` atomically: `f` writes the content to a temporary file in
/// the same folder, which replaces `path` only if `f` and the flush succeed.
/// A `path` that exists and is not a regular file (a device, a FIFO) is
/// written directly ([`super::set`]).
pub fn write_atomic<F>(path: &Path, f: F) -> io::Result<()>
where
    F: FnOnce(&mut dyn Write) -> io::Result<()>,
{
    let mut set = OutputSet::new();
    let io = |e: SetError| match e {
        SetError::Io { source, .. } => source,
        other => io::Error::other(other.to_string()),
    };
    set.output("", path).map_err(io)?;
    set.write(path, f).map_err(io)?;
    set.commit().map_err(io)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_failed_write_leaves_the_old_file_and_no_partial() {
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join("out.csv");
        std::fs::write(&p, "old\n").unwrap();
        let e = write_atomic(&p, |w| {
            w.write_all(b"new, half")?;
            Err(io::Error::other("interrupted"))
        });
        assert!(e.is_err());
        assert_eq!(std::fs::read_to_string(&p).unwrap(), "old\n");
        assert_eq!(std::fs::read_dir(d.path()).unwrap().count(), 1);
        write_atomic(&p, |w| w.write_all(b"new\n")).unwrap();
        assert_eq!(std::fs::read_to_string(&p).unwrap(), "new\n");
    }
}
