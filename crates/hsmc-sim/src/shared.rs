//! Data from outside the project (the published curves, a real PX4 log) is
//! never committed: it lives in the `shared` folder beside the checkout
//! (`../shared` from the workspace root), where every developer's checkout
//! and CI have it. A user's clone has none: the tests that need it are
//! skipped there ([`shared_or_skip`]), each recorded in the file named by
//! [`SKIPPED_FILE_VAR`] so that the test script names them at the end, and
//! with [`REQUIRE_VAR`] set (CI) a missing file fails the test instead.

use std::path::{Path, PathBuf};

/// The published scenario-1 curves (one CSV per figure), in the shared folder.
pub const PUBLISHED_CURVES: &str = "reference/scenario1";
/// The PX4 flight log (ULog) of the shared folder.
pub const PX4_LOG: &str = "reference/px4/sample.ulg";
/// One of PX4-ECL's replay flights: the sensor stream EKF2's tests replay,
/// and EKF2's output on it.
pub const ECL_STREAM: &str = "reference/px4-ecl/replay_data/ekf_gsf_reset.csv";
pub const ECL_EKF2: &str = "reference/px4-ecl/change_indication/ekf_gsf_reset.csv";

/// A file or folder that should be in the shared folder and is not.
#[derive(Debug, thiserror::Error)]
#[error(
    "missing {}: data from outside the project is read from the shared folder beside \
     the checkout, never committed (docs/reproduce.md says where it comes from)",
    path.display()
)]
pub struct MissingShared {
    pub path: PathBuf,
}

/// The environment variable that names the shared folder instead (for a
/// copy of the workspace elsewhere, as cargo-mutants makes).
pub const SHARED_DIR_VAR: &str = "HSMC_SHARED_DIR";

/// The shared folder: [`SHARED_DIR_VAR`] if set, else the folder beside the
/// workspace this crate was built in.
pub fn shared_dir() -> PathBuf {
    if let Some(d) = std::env::var_os(SHARED_DIR_VAR) {
        return PathBuf::from(d);
    }
    let manifest = Path::new(env!("CARGO_MANIFEST_DIR"));
    // crates/<name> -> the workspace root -> its parent.
    let root = manifest.parent().and_then(Path::parent).unwrap_or(manifest);
    root.parent().unwrap_or(root).join("shared")
}

/// Set (to anything) where the shared folder must be present (CI): a
/// test that needs a missing file then fails instead of being skipped.
pub const REQUIRE_VAR: &str = "HSMC_REQUIRE_SHARED";

/// The file a skipped test appends its line to (the test script reads it).
pub const SKIPPED_FILE_VAR: &str = "HSMC_SKIPPED_FILE";

/// `rel` inside the shared folder for the test `test`: `Some` if it is
/// there; if not, a panic naming the path where [`REQUIRE_VAR`] is set,
/// else `None` after recording the skip (stderr, and a line
/// `test<TAB>rel` in the file [`SKIPPED_FILE_VAR`] names).
pub fn shared_or_skip(rel: &str, test: &str) -> Option<PathBuf> {
    match shared_path(rel) {
        Ok(p) => Some(p),
        Err(e) if std::env::var_os(REQUIRE_VAR).is_some() => panic!("{e} ({REQUIRE_VAR} is set)"),
        Err(e) => {
            eprintln!("skipped {test}: {e}");
            if let Some(f) = std::env::var_os(SKIPPED_FILE_VAR) {
                use std::io::Write;
                if let Ok(mut f) = std::fs::OpenOptions::new()
                    .append(true)
                    .create(true)
                    .open(f)
                {
                    let _ = writeln!(f, "{test}\t{rel}");
                }
            }
            None
        }
    }
}

/// The published curves' folder for `test`, or `None` (skipped: see
/// [`shared_or_skip`]).
pub fn published_curves_or_skip(test: &str) -> Option<PathBuf> {
    shared_or_skip(PUBLISHED_CURVES, test)
}

/// `rel` inside the shared folder, if it exists there.
pub fn shared_path(rel: &str) -> Result<PathBuf, MissingShared> {
    let path = shared_dir().join(rel);
    if path.exists() {
        Ok(path)
    } else {
        Err(MissingShared { path })
    }
}

/// The published scenario-1 curves' folder; panics naming the path when it
/// is missing (for examples, which need it; tests use
/// [`published_curves_or_skip`]).
pub fn published_curves_dir() -> PathBuf {
    shared_path(PUBLISHED_CURVES).unwrap_or_else(|e| panic!("{e}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_shared_folder_is_beside_the_workspace_root() {
        if std::env::var_os(SHARED_DIR_VAR).is_some() {
            return; // named by the environment (a copied workspace)
        }
        let beside = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../..");
        let dir = shared_dir();
        assert_eq!(dir.file_name().unwrap(), "shared");
        assert_eq!(
            dir.parent().unwrap().canonicalize().unwrap(),
            beside.canonicalize().unwrap()
        );
        let e = shared_path("no/such/file.csv").unwrap_err();
        assert!(
            e.path.ends_with("shared/no/such/file.csv"),
            "{}",
            e.path.display()
        );
        assert!(e
            .to_string()
            .starts_with(&format!("missing {}:", e.path.display())));
    }

    /// Where the shared folder is (CI, a developer's checkout), its files
    /// are the ones the tests read.
    #[test]
    fn the_published_curves_and_the_px4_log_are_in_the_shared_folder() {
        let Some(curves) = published_curves_or_skip(
            "the_published_curves_and_the_px4_log_are_in_the_shared_folder",
        ) else {
            return;
        };
        assert!(curves.join("setpoint_xuav.csv").is_file());
        assert!(shared_path(PX4_LOG).unwrap().is_file());
    }

    /// FNV-1a, 64 bits: a checksum to compare files by.
    fn checksum(bytes: &[u8]) -> u64 {
        bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
            (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
        })
    }

    fn files_under(dir: &Path, out: &mut Vec<PathBuf>) {
        for e in std::fs::read_dir(dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display())) {
            let p = e.unwrap().path();
            if p.is_dir() {
                files_under(&p, out);
            } else {
                out.push(p);
            }
        }
    }

    /// No file that git tracks has the contents of a file of the shared
    /// folder (same size and checksum, then confirmed byte for byte): data
    /// from outside is read from there, never copied into the project.
    #[test]
    fn no_file_in_the_repository_is_a_copy_of_a_shared_one() {
        let Some(shared) =
            shared_or_skip(".", "no_file_in_the_repository_is_a_copy_of_a_shared_one")
        else {
            return;
        };
        let mut theirs = Vec::new();
        files_under(&shared, &mut theirs);
        let sums: std::collections::HashMap<(u64, u64), &PathBuf> = theirs
            .iter()
            .filter_map(|p| {
                let b = std::fs::read(p).ok()?;
                (!b.is_empty()).then(|| ((b.len() as u64, checksum(&b)), p))
            })
            .collect();
        assert!(
            sums.len() >= 16,
            "{} files under {}",
            sums.len(),
            shared.display()
        );
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
        let out = std::process::Command::new("git")
            .arg("-C")
            .arg(&root)
            .args(["ls-files", "-z"])
            .output()
            .expect("git ls-files: git is needed to list the tracked files");
        assert!(
            out.status.success(),
            "git ls-files failed in {}",
            root.display()
        );
        let tracked: Vec<&[u8]> = out
            .stdout
            .split(|&b| b == 0)
            .filter(|p| !p.is_empty())
            .collect();
        assert!(tracked.len() > 100, "{} tracked files", tracked.len());
        let mut copies = Vec::new();
        for t in tracked {
            let path = root.join(String::from_utf8_lossy(t).as_ref());
            let Ok(b) = std::fs::read(&path) else {
                continue;
            };
            if let Some(src) = sums.get(&(b.len() as u64, checksum(&b))) {
                if std::fs::read(src).is_ok_and(|s| s == b) {
                    copies.push(format!(
                        "{} = {}",
                        String::from_utf8_lossy(t),
                        src.display()
                    ));
                }
            }
        }
        assert!(
            copies.is_empty(),
            "tracked copies of shared files:\n{}",
            copies.join("\n")
        );
    }
}
