//! The outputs of one command, written as a set. Every output is declared
//! before the work starts and checked then: it is none of the command's
//! inputs (by path or by file identity, its `.partial` and `.lock`
//! siblings included) and no other output, and its folder takes a new
//! file. Each is then written to a hidden temporary file beside it; only
//! when all are written are they renamed over their targets, one after the
//! other, so an interrupted command leaves the earlier set whole (the
//! renames themselves take microseconds). An output that exists and is not
//! a regular file (a device, a FIFO, `/dev/stdout`) is written directly,
//! never renamed over.
//!
//! An input that is a folder (`--from`, a folder of shards) takes every
//! file inside it with it: no output may be written there. A folder the
//! command owns (`--out-dir`, [`OutputSet::out_dir`]) is created when it is
//! declared (after the command's own checks), and removed again, if still
//! empty, when the set is dropped uncommitted or the process interrupted:
//! a refused command leaves nothing.
//! While a command writes into it, it holds an advisory lock on the folder
//! itself (no lock file), so a second command on the same `--out-dir` is
//! refused at once.
//!
//! Temporary files still open are listed process-wide, so a signal handler
//! can remove them ([`remove_temporaries`]). Their names carry the process
//! id (`.hsmc-PID-*.partial`), so the temporaries a killed process left
//! behind are removed by the next command that writes into that folder.

pub use super::temp::remove_temporaries;
use super::temp::{existing_ancestor, folder, lock_folder, probe, LockError, Temp};
pub(crate) use super::temp::{track, untrack};
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

/// Why an output was refused or could not be written; each names the flag.
#[derive(Debug, thiserror::Error)]
pub enum SetError {
    /// The output would replace an input or another output.
    #[error("{flag} {path}: {why}")]
    Collides {
        flag: String,
        path: String,
        why: String,
    },
    /// The file system refused.
    #[error("cannot write {flag} {path}: {source}")]
    Io {
        flag: String,
        path: String,
        source: io::Error,
    },
}

impl SetError {
    /// Whether this is a refusal of the flags (exit 2) rather than of the
    /// file system (exit 1).
    pub fn is_usage(&self) -> bool {
        matches!(self, SetError::Collides { .. })
    }
}

/// Where a file is: its canonical path (the canonical folder joined with
/// its name when it does not exist yet) and, when it exists, its device and
/// inode (so a hard link or a symbolic link is the same file).
#[derive(Clone, Debug)]
struct Identity {
    path: PathBuf,
    file: Option<(u64, u64)>,
}

impl Identity {
    fn of(p: &Path) -> Self {
        let path = p.canonicalize().unwrap_or_else(|_| {
            let parent = match p.parent() {
                Some(d) if !d.as_os_str().is_empty() => d,
                _ => Path::new("."),
            };
            match (parent.canonicalize(), p.file_name()) {
                (Ok(d), Some(n)) => d.join(n),
                _ => p.to_path_buf(),
            }
        });
        Self {
            path,
            file: file_id(p),
        }
    }

    fn same(&self, o: &Identity) -> bool {
        self.path == o.path || (self.file.is_some() && self.file == o.file)
    }
}

#[cfg(unix)]
fn file_id(p: &Path) -> Option<(u64, u64)> {
    use std::os::unix::fs::MetadataExt;
    std::fs::metadata(p).ok().map(|m| (m.dev(), m.ino()))
}

#[cfg(not(unix))]
fn file_id(_: &Path) -> Option<(u64, u64)> {
    None
}

/// `path` with `suffix` appended to its name (`r.csv` → `r.csv.partial`).
pub fn sibling(path: &Path, suffix: &str) -> PathBuf {
    let mut s = path.as_os_str().to_owned();
    s.push(suffix);
    PathBuf::from(s)
}

struct Planned {
    flag: String,
    path: PathBuf,
    direct: bool,
}

/// A temporary file written and waiting for its rename.
struct Staged {
    temp: Temp,
    target: PathBuf,
    flag: String,
}

/// A folder the command owns: created when declared, locked while the
/// command runs.
struct OwnedFolder {
    path: PathBuf,
    lock: std::fs::File,
}

/// The declared outputs of one command, and what is written of them.
#[derive(Default)]
pub struct OutputSet {
    inputs: Vec<(String, Identity)>,
    /// Input folders (canonical): nothing inside them is an output.
    input_dirs: Vec<(String, PathBuf)>,
    planned: Vec<(Planned, Vec<Identity>)>,
    staged: Vec<Staged>,
    owned: Vec<OwnedFolder>,
    /// Outputs of an earlier run this one does not write, removed at commit.
    retired: Vec<(String, PathBuf)>,
    /// Folders this set created, outermost first.
    created: Vec<PathBuf>,
    committed: bool,
}

impl OutputSet {
    pub fn new() -> Self {
        Self::default()
    }

    /// Records an input the outputs must not replace (`flag` names it in
    /// the error); a folder stands for every file inside it.
    pub fn input(&mut self, flag: &str, path: &Path) -> &mut Self {
        let id = Identity::of(path);
        if path.is_dir() {
            self.input_dirs.push((flag.to_string(), id.path.clone()));
        }
        self.inputs.push((flag.to_string(), id));
        self
    }

    /// Declares `dir` as a folder the command writes into (`--out-dir`):
    /// it must be a folder or not exist yet (it is then created, and
    /// removed again if the command fails); no other command may write
    /// into it meanwhile.
    pub fn out_dir(&mut self, flag: &str, dir: &Path) -> Result<(), SetError> {
        let collides = |why: String| SetError::Collides {
            flag: flag.to_string(),
            path: dir.display().to_string(),
            why,
        };
        let id = Identity::of(dir);
        if let Some((in_flag, _)) = self.inputs.iter().find(|(_, i)| i.same(&id)) {
            return Err(collides(format!(
                "is the input {in_flag}: its files would be overwritten"
            )));
        }
        if let Some((in_flag, d)) = self.input_dirs.iter().find(|(_, d)| id.path.starts_with(d)) {
            return Err(collides(format!(
                "is inside the input {in_flag} {}: its files would be overwritten",
                d.display()
            )));
        }
        match std::fs::metadata(dir) {
            Ok(m) if m.is_dir() => {}
            Ok(_) => return Err(collides("is not a folder".into())),
            Err(_) => {
                let above = existing_ancestor(dir);
                if !above.is_dir() {
                    return Err(collides(format!("{} is not a folder", above.display())));
                }
                // Created now, so that it can be locked before the work;
                // removed again if still empty when the set is dropped
                // uncommitted or the process is interrupted.
                self.create_missing(dir).map_err(|source| SetError::Io {
                    flag: flag.to_string(),
                    path: dir.display().to_string(),
                    source,
                })?;
            }
        }
        let lock = lock_folder(dir).map_err(|e| match e {
            LockError::Busy => collides(
                "another hsmc command is writing into this folder; wait for it or choose another"
                    .into(),
            ),
            LockError::Io(source) => SetError::Io {
                flag: flag.to_string(),
                path: dir.display().to_string(),
                source,
            },
        })?;
        self.owned.push(OwnedFolder {
            path: dir.to_path_buf(),
            lock,
        });
        Ok(())
    }

    /// Creates `dir` and the folders above it that are missing, recording
    /// each (outermost first) for removal if the command fails, and
    /// listing them for the signal handler.
    fn create_missing(&mut self, dir: &Path) -> io::Result<()> {
        let mut missing = Vec::new();
        let mut p = dir;
        while !p.as_os_str().is_empty() && !p.exists() {
            missing.push(p.to_path_buf());
            match p.parent() {
                Some(q) => p = q,
                None => break,
            }
        }
        std::fs::create_dir_all(dir)?;
        for m in missing.into_iter().rev() {
            track(&m);
            self.created.push(m);
        }
        Ok(())
    }

    /// The owned folder `path`'s folder is, or lies in, if any.
    fn owner_of(&self, path: &Path) -> Option<usize> {
        let f = folder(path);
        self.owned.iter().position(|o| f.starts_with(&o.path))
    }

    /// Creates `path`'s folder (a folder inside an owned one) if it does
    /// not exist yet, recording what it created.
    fn ensure_folder(&mut self, path: &Path) -> io::Result<()> {
        let f = folder(path).to_path_buf();
        if !f.exists() {
            self.create_missing(&f)?;
        }
        Ok(())
    }

    /// Declares an output an earlier run wrote and this one does not (a
    /// figure's page past this run's last): checked as [`OutputSet::output`],
    /// and removed, if it is there, when the set commits, so that no file
    /// of another batch is left beside this one's.
    pub fn retire(&mut self, flag: &str, path: &Path) -> Result<(), SetError> {
        self.output(flag, path)?;
        self.retired.push((flag.to_string(), path.to_path_buf()));
        Ok(())
    }

    /// Declares an output and checks it now (see the module's text).
    pub fn output(&mut self, flag: &str, path: &Path) -> Result<(), SetError> {
        self.output_with(flag, path, &[])
    }

    /// As [`OutputSet::output`], with the files the output also writes
    /// beside it (`suffixes` appended to its name, e.g. `.partial`), which
    /// must not be inputs either.
    pub fn output_with(
        &mut self,
        flag: &str,
        path: &Path,
        suffixes: &[&str],
    ) -> Result<(), SetError> {
        let collides = |why: String| SetError::Collides {
            flag: flag.to_string(),
            path: path.display().to_string(),
            why,
        };
        let mut ids = vec![Identity::of(path)];
        ids.extend(suffixes.iter().map(|s| Identity::of(&sibling(path, s))));
        for (k, id) in ids.iter().enumerate() {
            let what = if k == 0 {
                "it".to_string()
            } else {
                format!("its {} file", suffixes[k - 1].trim_start_matches('.'))
            };
            if let Some((in_flag, _)) = self.inputs.iter().find(|(_, i)| i.same(id)) {
                return Err(collides(format!(
                    "{what} is the input {in_flag}: it would be overwritten"
                )));
            }
            if let Some((in_flag, d)) = self.input_dirs.iter().find(|(_, d)| id.path.starts_with(d))
            {
                return Err(collides(format!(
                    "{what} is inside the input {in_flag} {}: it could overwrite an input",
                    d.display()
                )));
            }
            if let Some((p, _)) = self
                .planned
                .iter()
                .find(|(_, other)| other.iter().any(|o| o.same(id)))
            {
                return Err(collides(format!(
                    "{what} is also the output {} {}: one would replace the other",
                    p.flag,
                    p.path.display()
                )));
            }
        }
        let existing = std::fs::metadata(path).ok();
        if existing.as_ref().is_some_and(|m| m.is_dir()) {
            return Err(collides("is a directory".into()));
        }
        let direct = existing.is_some_and(|m| !m.is_file());
        let pending = !folder(path).exists() && self.owner_of(path).is_some();
        if !direct && !pending {
            probe(path).map_err(|source| SetError::Io {
                flag: flag.to_string(),
                path: path.display().to_string(),
                source,
            })?;
        }
        self.planned.push((
            Planned {
                flag: flag.to_string(),
                path: path.to_path_buf(),
                direct,
            },
            ids,
        ));
        Ok(())
    }

    /// The flag and whether it is direct of a declared output; an output
    /// not declared yet is declared (and checked) now, under the flag of
    /// the set's first output (the folder's flag: a report's figures).
    fn planned(&mut self, path: &Path) -> Result<(String, bool), SetError> {
        if !self.planned.iter().any(|(p, _)| p.path == path) {
            let flag = self
                .planned
                .first()
                .map_or_else(|| "output".to_string(), |(p, _)| p.flag.clone());
            self.output(&flag, path)?;
        }
        let p = &self
            .planned
            .iter()
            .find(|(p, _)| p.path == path)
            .expect("declared above")
            .0;
        Ok((p.flag.clone(), p.direct))
    }

    /// Whether nothing was written yet.
    pub fn is_empty(&self) -> bool {
        self.staged.is_empty()
    }

    /// Writes the content of a declared output (`f` writes it); it replaces
    /// the target at [`OutputSet::commit`]. A direct output is written now.
    pub fn write<F>(&mut self, path: &Path, f: F) -> Result<(), SetError>
    where
        F: FnOnce(&mut dyn Write) -> io::Result<()>,
    {
        let (flag, direct) = self.planned(path)?;
        let io = |source| SetError::Io {
            flag: flag.clone(),
            path: path.display().to_string(),
            source,
        };
        if direct {
            let file = std::fs::OpenOptions::new()
                .write(true)
                .open(path)
                .map_err(io)?;
            let mut w = BufWriter::new(file);
            return f(&mut w).and_then(|_| w.flush()).map_err(io);
        }
        self.ensure_folder(path).map_err(io)?;
        let temp = Temp::beside(path, "").map_err(io)?;
        {
            let file = std::fs::File::create(temp.path()).map_err(io)?;
            let mut w = BufWriter::new(file);
            f(&mut w).and_then(|_| w.flush()).map_err(io)?;
        }
        self.staged.push(Staged {
            temp,
            target: path.to_path_buf(),
            flag,
        });
        Ok(())
    }

    /// As [`OutputSet::write`] for a writer that takes a path (a figure):
    /// `f` writes to a temporary path with the target's extension. A
    /// direct output gets a copy of that file.
    pub fn write_path<E: std::fmt::Display>(
        &mut self,
        path: &Path,
        f: impl FnOnce(&Path) -> Result<(), E>,
    ) -> Result<(), SetError> {
        let (flag, direct) = self.planned(path)?;
        let io = |source| SetError::Io {
            flag: flag.clone(),
            path: path.display().to_string(),
            source,
        };
        let ext = path
            .extension()
            .map(|e| format!(".{}", e.to_string_lossy()))
            .unwrap_or_default();
        if !direct {
            self.ensure_folder(path).map_err(io)?;
        }
        let temp = Temp::beside(path, &ext).map_err(io)?;
        f(temp.path()).map_err(|e| {
            // Name the output, not its temporary file.
            let msg = e.to_string().replace(
                &temp.path().display().to_string(),
                &path.display().to_string(),
            );
            io(io::Error::other(msg))
        })?;
        if direct {
            let bytes = std::fs::read(temp.path()).map_err(io)?;
            return self.write(path, |w| w.write_all(&bytes));
        }
        self.staged.push(Staged {
            temp,
            target: path.to_path_buf(),
            flag,
        });
        Ok(())
    }

    /// Renames every written output over its target, in the order written.
    pub fn commit(mut self) -> Result<(), SetError> {
        // Once a rename is done, the folders it went into stay.
        self.committed = true;
        for s in std::mem::take(&mut self.staged) {
            let target = s.target.clone();
            s.temp.persist(&target).map_err(|source| SetError::Io {
                flag: s.flag.clone(),
                path: target.display().to_string(),
                source,
            })?;
        }
        for (flag, path) in std::mem::take(&mut self.retired) {
            match std::fs::remove_file(&path) {
                Err(e) if e.kind() != io::ErrorKind::NotFound => {
                    return Err(SetError::Io {
                        flag,
                        path: path.display().to_string(),
                        source: e,
                    })
                }
                _ => {}
            }
        }
        Ok(())
    }
}

impl Drop for OutputSet {
    fn drop(&mut self) {
        // The temporaries go first, then the folders this set created, if
        // nothing else was put into them.
        self.staged.clear();
        for d in self.created.iter().rev() {
            if !self.committed {
                let _ = std::fs::remove_dir(d);
            }
            untrack(d);
        }
        for o in &self.owned {
            let _ = o.lock.unlock();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::temp::{live, temp_owner};
    use super::*;

    #[test]
    fn a_set_replaces_its_files_together_or_not_at_all() {
        let d = tempfile::tempdir().unwrap();
        let (a, b) = (d.path().join("a.csv"), d.path().join("b.png"));
        std::fs::write(&a, "old a").unwrap();
        std::fs::write(&b, "old b").unwrap();
        let mut set = OutputSet::new();
        set.output("--a", &a).unwrap();
        set.output("--b", &b).unwrap();
        set.write(&a, |w| w.write_all(b"new a")).unwrap();
        // The figure fails half-way: nothing is replaced, nothing is left.
        let e = set.write_path(&b, |p: &Path| {
            std::fs::write(p, "half").unwrap();
            Err("disk full")
        });
        assert!(e.unwrap_err().to_string().contains("--b"));
        drop(set);
        assert_eq!(std::fs::read_to_string(&a).unwrap(), "old a");
        assert_eq!(std::fs::read_to_string(&b).unwrap(), "old b");
        assert_eq!(std::fs::read_dir(d.path()).unwrap().count(), 2);
        assert!(!live().iter().any(|p| p.starts_with(d.path())));
        // Both written: both replaced at commit, not before.
        let mut set = OutputSet::new();
        set.write(&a, |w| w.write_all(b"new a")).unwrap();
        set.write_path(&b, |p: &Path| std::fs::write(p, "new b"))
            .unwrap();
        assert_eq!(std::fs::read_to_string(&a).unwrap(), "old a");
        set.commit().unwrap();
        assert_eq!(std::fs::read_to_string(&a).unwrap(), "new a");
        assert_eq!(std::fs::read_to_string(&b).unwrap(), "new b");
        assert_eq!(std::fs::read_dir(d.path()).unwrap().count(), 2);
    }

    #[test]
    fn inputs_are_refused_by_path_link_and_sibling() {
        let d = tempfile::tempdir().unwrap();
        let cfg = d.path().join("c.toml");
        std::fs::write(&cfg, "x").unwrap();
        let link = d.path().join("link.csv");
        std::fs::hard_link(&cfg, &link).unwrap();
        let mut set = OutputSet::new();
        set.input("--config", &cfg);
        let e = set.output("--out", &link).unwrap_err();
        assert!(
            e.is_usage() && e.to_string().contains("is the input --config"),
            "{e}"
        );
        let e = set
            .output("--out", &d.path().join("c.toml.nope"))
            .map(|_| ());
        assert!(e.is_ok());
        // r.csv's partial file is c.toml: refused.
        let partial = d.path().join("r.csv.partial");
        std::fs::rename(&cfg, &partial).unwrap();
        let mut set = OutputSet::new();
        set.input("--config", &partial);
        let e = set
            .output_with("--out", &d.path().join("r.csv"), &[".partial"])
            .unwrap_err();
        assert!(
            e.to_string().contains("its partial file is the input"),
            "{e}"
        );
        assert_eq!(std::fs::read_to_string(&partial).unwrap(), "x");
    }

    /// A refused, failed or interrupted command leaves no `--out-dir`
    /// behind; one that commits leaves its files there.
    #[test]
    fn an_out_dir_appears_only_with_its_files() {
        let d = tempfile::tempdir().unwrap();
        let out = d.path().join("a/b");
        let mut set = OutputSet::new();
        set.out_dir("--out-dir", &out).unwrap();
        set.output("--out-dir", &out.join("x.csv")).unwrap();
        assert!(out.is_dir(), "created (and locked) when declared");
        set.write(&out.join("x.csv"), |w| w.write_all(b"x"))
            .unwrap();
        drop(set);
        assert!(!d.path().join("a").exists(), "left behind uncommitted");
        // Listed for the signal handler while the command runs, and no
        // longer once it is done.
        let mut set = OutputSet::new();
        set.out_dir("--out-dir", &out).unwrap();
        assert!(live().contains(&out) && live().contains(&d.path().join("a")));
        drop(set);
        assert!(!live().iter().any(|p| p.starts_with(d.path())));
        let mut set = OutputSet::new();
        set.out_dir("--out-dir", &out).unwrap();
        set.write(&out.join("x.csv"), |w| w.write_all(b"x"))
            .unwrap();
        set.commit().unwrap();
        assert_eq!(std::fs::read(out.join("x.csv")).unwrap(), b"x");
        // A file where the folder should be.
        let f = d.path().join("file");
        std::fs::write(&f, "").unwrap();
        let e = OutputSet::new().out_dir("--out-dir", &f).unwrap_err();
        assert!(
            e.is_usage() && e.to_string().contains("not a folder"),
            "{e}"
        );
    }

    /// A second set on the same `--out-dir` is refused while the first
    /// holds it, and takes it once the first is gone.
    #[test]
    fn one_command_at_a_time_writes_into_a_folder() {
        let d = tempfile::tempdir().unwrap();
        let mut first = OutputSet::new();
        first.out_dir("--out-dir", d.path()).unwrap();
        let e = OutputSet::new().out_dir("--out-dir", d.path()).unwrap_err();
        assert!(
            e.is_usage() && e.to_string().contains("another hsmc command"),
            "{e}"
        );
        drop(first);
        OutputSet::new().out_dir("--out-dir", d.path()).unwrap();
    }

    /// Nothing inside an input folder is an output: the folder itself as
    /// `--out-dir`, a folder inside it, or a file in it.
    #[test]
    fn an_input_folder_takes_its_files_with_it() {
        let d = tempfile::tempdir().unwrap();
        let input = d.path().join("shards");
        std::fs::create_dir(&input).unwrap();
        let mut set = OutputSet::new();
        set.input("(a shard)", &input);
        for e in [
            set.out_dir("--out-dir", &input).unwrap_err(),
            set.out_dir("--out-dir", &input.join("sub")).unwrap_err(),
            set.output("--out-dir", &input.join("m.csv")).unwrap_err(),
        ] {
            assert!(e.is_usage() && e.to_string().contains("(a shard)"), "{e}");
        }
        set.output("--out-dir", &d.path().join("m.csv")).unwrap();
    }

    /// The temporaries of a process that no longer runs are removed by the
    /// next write into their folder; a live process's are left.
    #[cfg(target_os = "linux")]
    #[test]
    fn stale_temporaries_of_dead_processes_are_removed() {
        let d = tempfile::tempdir().unwrap();
        // Process ids above the kernel's pid_max (4194304) never run.
        let dead = d.path().join(".hsmc-999999999-AbCd.partial.png");
        let probe = d.path().join(".hsmc-999999998-x.probe");
        let alive = d
            .path()
            .join(format!(".hsmc-{}-keep.partial", std::process::id()));
        let other = d.path().join(".hsmc-notes.txt");
        for f in [&dead, &probe, &alive, &other] {
            std::fs::write(f, "").unwrap();
        }
        let mut set = OutputSet::new();
        set.write(&d.path().join("r.csv"), |w| w.write_all(b"r"))
            .unwrap();
        set.commit().unwrap();
        assert!(!dead.exists() && !probe.exists());
        assert!(alive.exists() && other.exists());
        assert_eq!(temp_owner(".hsmc-12-ab.partial"), Some(12));
        assert_eq!(temp_owner(".hsmc-12-ab.csv"), None);
    }

    #[cfg(unix)]
    #[test]
    fn a_device_is_written_directly() {
        let mut set = OutputSet::new();
        let null = Path::new("/dev/null");
        set.output("--out", null).unwrap();
        set.write(null, |w| w.write_all(b"gone")).unwrap();
        set.commit().unwrap();
        use std::os::unix::fs::FileTypeExt;
        assert!(std::fs::metadata(null)
            .unwrap()
            .file_type()
            .is_char_device());
    }
}
