//! The output set's temporary files and folders: the hidden files an
//! output is written to before its rename (named with the process id, so
//! that those of a dead process can be told and removed), the process-wide
//! list a signal handler clears, the probe that a folder takes new files,
//! and the advisory lock on a folder a command writes into.

use std::io;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

pub(super) enum LockError {
    Busy,
    Io(io::Error),
}

/// An advisory lock on the folder itself (released when the handle is
/// dropped or the process ends, however it ends).
pub(super) fn lock_folder(dir: &Path) -> Result<std::fs::File, LockError> {
    let f = std::fs::File::open(dir).map_err(LockError::Io)?;
    match f.try_lock() {
        Ok(()) => Ok(f),
        Err(std::fs::TryLockError::WouldBlock) => Err(LockError::Busy),
        Err(std::fs::TryLockError::Error(e)) => Err(LockError::Io(e)),
    }
}

/// The nearest folder above `p` (or `p`) that exists; `.` for a relative
/// path none of whose parts exists.
pub(super) fn existing_ancestor(p: &Path) -> PathBuf {
    let mut q = p;
    loop {
        if q.exists() {
            return q.to_path_buf();
        }
        match q.parent() {
            Some(r) if !r.as_os_str().is_empty() => q = r,
            _ => return PathBuf::from("."),
        }
    }
}

/// Whether `path`'s folder takes a new file: a probe is created and removed.
pub(super) fn probe(path: &Path) -> io::Result<()> {
    probe_in(folder(path))
}

fn probe_in(dir: &Path) -> io::Result<()> {
    tempfile::Builder::new()
        .prefix(&temp_prefix())
        .suffix(".probe")
        .tempfile_in(dir)
        .map(drop)
}

/// `.hsmc-PID-`: the prefix of this process's temporary files.
fn temp_prefix() -> String {
    format!(".hsmc-{}-", std::process::id())
}

/// The process id in a temporary file's name `.hsmc-PID-*.partial*` or
/// `.hsmc-PID-*.probe`.
pub(super) fn temp_owner(name: &str) -> Option<u32> {
    let rest = name.strip_prefix(".hsmc-")?;
    if !(rest.contains(".partial") || rest.ends_with(".probe")) {
        return None;
    }
    rest.split('-').next()?.parse().ok()
}

/// Removes the temporary files in `dir` of processes that no longer run
/// (where /proc tells); once per folder and process.
fn sweep_stale(dir: &Path) {
    static SWEPT: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());
    if !Path::new("/proc/self").exists() {
        return;
    }
    let key = dir.canonicalize().unwrap_or_else(|_| dir.to_path_buf());
    {
        let mut swept = SWEPT.lock().unwrap_or_else(|e| e.into_inner());
        if swept.contains(&key) {
            return;
        }
        swept.push(key);
    }
    let me = std::process::id();
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let name = e.file_name();
        let Some(pid) = name.to_str().and_then(temp_owner) else {
            continue;
        };
        if pid != me && !Path::new("/proc").join(pid.to_string()).exists() {
            let _ = std::fs::remove_file(e.path());
        }
    }
}

pub(super) fn folder(path: &Path) -> &Path {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    }
}

/// The temporary files of this process not yet renamed or removed.
static LIVE: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

pub(super) fn live() -> std::sync::MutexGuard<'static, Vec<PathBuf>> {
    LIVE.lock().unwrap_or_else(|e| e.into_inner())
}

/// Lists `path` for [`remove_temporaries`] (a lock file).
pub(crate) fn track(path: &Path) {
    live().push(path.to_path_buf());
}

/// Takes `path` off that list.
pub(crate) fn untrack(path: &Path) {
    live().retain(|q| q != path);
}

/// Removes every temporary file this process has open (from a signal
/// handler, before exiting); returns how many.
pub fn remove_temporaries() -> usize {
    let mut l = live();
    let n = l.len();
    // Files first, then the folders a command created (outermost last),
    // each only if nothing else was put into it.
    let list: Vec<PathBuf> = l.drain(..).collect();
    for p in &list {
        let _ = std::fs::remove_file(p);
    }
    for p in list.iter().rev() {
        let _ = std::fs::remove_dir(p);
    }
    n
}

/// A hidden temporary file beside its target, removed when dropped unless
/// persisted, and listed in [`LIVE`] meanwhile.
pub(super) struct Temp {
    path: Option<tempfile::TempPath>,
}

impl Temp {
    pub(super) fn beside(target: &Path, ext: &str) -> io::Result<Self> {
        let suffix = format!(".partial{ext}");
        sweep_stale(folder(target));
        let file = tempfile::Builder::new()
            .prefix(&temp_prefix())
            .suffix(&suffix)
            .tempfile_in(folder(target))?;
        let path = file.into_temp_path();
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            // tempfile creates 0600; outputs are ordinary files.
            std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o644))?;
        }
        live().push(path.to_path_buf());
        Ok(Self { path: Some(path) })
    }

    pub(super) fn path(&self) -> &Path {
        self.path.as_deref().expect("a live temporary")
    }

    pub(super) fn persist(mut self, target: &Path) -> io::Result<()> {
        let p = self.path.take().expect("a live temporary");
        let name = p.to_path_buf();
        let r = p.persist(target).map_err(|e| e.error);
        live().retain(|q| *q != name);
        r
    }
}

impl Drop for Temp {
    fn drop(&mut self) {
        if let Some(p) = self.path.take() {
            let name = p.to_path_buf();
            drop(p);
            live().retain(|q| *q != name);
        }
    }
}
