//! A batch's rows in `OUT.partial` while it runs: each summary is appended
//! and flushed as its run ends, so a killed batch resumes (`--resume`) and
//! runs only what is missing. At the end every row written, sorted by
//! index, replaces `OUT` atomically and the partial file goes: what `OUT`
//! holds is what was written, never only what is in memory.

use super::{read_csv_rows, write_csv, BatchId, RunSummary};
use std::fs::File;
use std::ops::Range;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// Why the partial file could not be used.
#[derive(Debug, thiserror::Error)]
pub enum PartialError {
    /// `--resume` found rows it cannot continue (another batch or shard,
    /// an unreadable row): a usage error.
    #[error("--resume: {0}")]
    Resume(String),
    /// The file system refused (open, write, rename, remove).
    #[error("{0}")]
    Io(String),
    /// Another process writes the same output.
    #[error("{0}")]
    Busy(String),
}

/// `OUT.partial`: the rows of a batch in progress.
pub fn partial_path(out: &Path) -> PathBuf {
    crate::output::set::sibling(out, ".partial")
}

/// `OUT.lock`: held (an advisory lock) by the one process writing `OUT`;
/// it holds that process's id.
pub fn lock_path(out: &Path) -> PathBuf {
    crate::output::set::sibling(out, ".lock")
}

/// The lock on `OUT.lock`, released when dropped (or when the process
/// ends, however it ends); the file is removed when the batch finishes.
struct OutLock {
    file: File,
    path: PathBuf,
}

impl OutLock {
    /// Takes the lock at once or says which process holds it.
    fn take(out: &Path) -> Result<Self, PartialError> {
        use std::io::{Read, Seek, Write};
        let path = lock_path(out);
        let io = |e: std::io::Error| {
            PartialError::Io(format!(
                "cannot lock --out {} ({}): {e}",
                out.display(),
                path.display()
            ))
        };
        loop {
            let mut file = std::fs::OpenOptions::new()
                .read(true)
                .write(true)
                .create(true)
                .truncate(false)
                .open(&path)
                .map_err(io)?;
            match file.try_lock() {
                Ok(()) => {}
                Err(std::fs::TryLockError::WouldBlock) => {
                    let mut pid = String::new();
                    let _ = file.read_to_string(&mut pid);
                    let pid = pid.trim();
                    let who = if pid.is_empty() {
                        "another process".to_string()
                    } else {
                        format!("process {}", pid.chars().take(20).collect::<String>())
                    };
                    return Err(PartialError::Busy(format!(
                        "--out {}: {who} is writing this batch (it holds {}); wait for it or choose another --out",
                        out.display(),
                        path.display()
                    )));
                }
                Err(std::fs::TryLockError::Error(e)) => return Err(io(e)),
            }
            // The holder before us may have removed the file after we
            // opened it: lock the file the path names now.
            if same_file(&file, &path) {
                let pid = (|| {
                    file.set_len(0)?;
                    file.rewind()?;
                    write!(file, "{}", std::process::id())?;
                    file.flush()
                })();
                if let Err(e) = pid {
                    // A full disk: the lock file goes with the refusal.
                    let _ = std::fs::remove_file(&path);
                    return Err(io(e));
                }
                crate::output::set::track(&path);
                return Ok(Self { file, path });
            }
        }
    }
}

#[cfg(unix)]
fn same_file(f: &File, p: &Path) -> bool {
    use std::os::unix::fs::MetadataExt;
    match (f.metadata(), std::fs::metadata(p)) {
        (Ok(a), Ok(b)) => a.dev() == b.dev() && a.ino() == b.ino(),
        _ => false,
    }
}

#[cfg(not(unix))]
fn same_file(_: &File, p: &Path) -> bool {
    p.exists()
}

impl Drop for OutLock {
    fn drop(&mut self) {
        // Removed while still held, so no other process locks a name that
        // is about to go.
        let _ = std::fs::remove_file(&self.path);
        crate::output::set::untrack(&self.path);
        let _ = self.file.unlock();
    }
}

/// The open partial file of a batch written to `out`.
pub struct PartialBatch {
    out: PathBuf,
    path: PathBuf,
    writer: Mutex<csv::Writer<File>>,
    error: Mutex<Option<String>>,
    lock: OutLock,
}

impl PartialBatch {
    /// Opens `out`'s partial file before any run. With `resume` and a
    /// partial file present, returns its rows (a torn last line cut, so
    /// that run is simply run again), which must all belong to `id` and
    /// `range`; otherwise the file starts empty.
    pub fn open(
        out: &Path,
        resume: bool,
        id: &BatchId,
        range: &Range<usize>,
    ) -> Result<(Self, Vec<RunSummary>), PartialError> {
        let lock = OutLock::take(out)?;
        let path = partial_path(out);
        let mut done = Vec::new();
        if resume && path.exists() {
            drop_torn_line(&path)?;
            done = read_csv_rows(&path, true).map_err(|e| PartialError::Resume(e.to_string()))?;
            if let Some(r) = done
                .iter()
                .find(|r| r.batch() != *id || !range.contains(&r.index))
            {
                let what = if r.batch() == *id {
                    format!(
                        "index {} outside this shard's runs {}..{}",
                        r.index, range.start, range.end
                    )
                } else {
                    format!("the file's vs these flags': {}", r.batch().differences(id))
                };
                return Err(PartialError::Resume(format!(
                    "{} holds run {} of another batch or shard ({what})",
                    path.display(),
                    r.index
                )));
            }
        }
        let cannot_write = |e: std::io::Error| {
            PartialError::Io(format!(
                "cannot write --out {} (its partial file {}): {e}",
                out.display(),
                path.display()
            ))
        };
        let f = std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(&path)
            .map_err(cannot_write)?;
        if !resume {
            f.set_len(0).map_err(cannot_write)?;
        }
        let fresh = f.metadata().map(|m| m.len() == 0).unwrap_or(true);
        let writer = csv::WriterBuilder::new().has_headers(fresh).from_writer(f);
        let batch = Self {
            out: out.to_path_buf(),
            path,
            writer: Mutex::new(writer),
            error: Mutex::new(None),
            lock,
        };
        Ok((batch, done))
    }

    /// Appends one finished run and flushes it (from any worker thread).
    /// The first failure is kept and reported by [`PartialBatch::finish`].
    pub fn append(&self, r: &RunSummary) {
        let mut w = self.writer.lock().unwrap_or_else(|e| e.into_inner());
        if let Err(e) = w.serialize(r).and_then(|_| w.flush().map_err(Into::into)) {
            self.error
                .lock()
                .unwrap_or_else(|e| e.into_inner())
                .get_or_insert(e.to_string());
        }
    }

    /// Every row written (resumed and new), sorted by index, into `out`
    /// atomically; the partial file is then removed.
    pub fn finish(self) -> Result<Vec<RunSummary>, PartialError> {
        let out = self.out.display();
        if let Some(e) = self.error.into_inner().unwrap_or_else(|e| e.into_inner()) {
            return Err(PartialError::Io(format!("cannot write --out {out}: {e}")));
        }
        drop(self.writer);
        let lock = self.lock;
        let mut all =
            read_csv_rows(&self.path, true).map_err(|e| PartialError::Io(e.to_string()))?;
        all.sort_by_key(|r| r.index);
        crate::output::write_atomic(&self.out, |w| {
            write_csv(w, &all).map_err(std::io::Error::other)
        })
        .map_err(|e| PartialError::Io(format!("cannot write --out {out}: {e}")))?;
        std::fs::remove_file(&self.path)
            .map_err(|e| PartialError::Io(format!("cannot remove {}: {e}", self.path.display())))?;
        drop(lock);
        Ok(all)
    }
}

/// A batch killed while writing can leave a torn last line: cut it.
fn drop_torn_line(p: &Path) -> Result<(), PartialError> {
    let io = |what: &str, e: std::io::Error| {
        PartialError::Io(format!("cannot {what} {}: {e}", p.display()))
    };
    let bytes = std::fs::read(p).map_err(|e| io("read", e))?;
    if bytes.last().is_some_and(|&b| b != b'\n') {
        let keep = bytes.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
        std::fs::OpenOptions::new()
            .write(true)
            .open(p)
            .and_then(|f| f.set_len(keep as u64))
            .map_err(|e| io("repair", e))?;
    }
    Ok(())
}
