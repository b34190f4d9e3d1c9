//! Helpers of the bad-input tests (docs/robustness.md §6 lists the cases):
//! each case checks the exit code, a one-line message naming the problem,
//! no panic, and that no input or earlier output was destroyed.
// Each test binary uses only some of them.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

pub const BIN: &str = env!("CARGO_BIN_EXE_hsmc");

/// A fresh folder per case (the process id keeps parallel test runs apart).
pub fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("hsmc-bad-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

pub fn run_in(d: &Path, args: &[&str]) -> Output {
    Command::new(BIN)
        .args(args)
        .current_dir(d)
        .output()
        .expect("hsmc runs")
}

pub fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

/// Runs `args` in `d`, which must succeed, and reads the file `out` (a
/// path under `d`) it wrote.
pub fn written(d: &Path, args: &[&str], out: &str) -> String {
    let o = run_in(d, args);
    assert!(o.status.success(), "{args:?}: {}", text(&o.stderr));
    std::fs::read_to_string(d.join(out)).unwrap()
}

/// The files of `d` and their contents (to check nothing was destroyed).
pub fn snapshot(d: &Path) -> Vec<(PathBuf, Vec<u8>)> {
    let mut v: Vec<_> = std::fs::read_dir(d)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.path().is_file())
        .map(|e| (e.path(), std::fs::read(e.path()).unwrap()))
        .collect();
    v.sort();
    v
}

/// Runs `args` in a folder holding `files`; asserts exit `code`, a single
/// stderr line containing every `needles` entry (for a non-zero code), no
/// panic, and that the folder's files are unchanged and no new one appeared.
pub fn case(
    name: &str,
    files: &[(&str, &str)],
    args: &[&str],
    code: i32,
    needles: &[&str],
) -> Output {
    let d = dir(name);
    for (f, content) in files {
        std::fs::write(d.join(f), content).unwrap();
    }
    let before = snapshot(&d);
    let o = run_in(&d, args);
    check_exit(name, &o, code, needles);
    assert_eq!(
        snapshot(&d),
        before,
        "{name}: a file was changed, removed or added"
    );
    o
}

/// Asserts no panic, exit `code` and, for a non-zero code, a single
/// stderr line containing every `needles` entry; returns that line.
pub fn check_exit(name: &str, o: &Output, code: i32, needles: &[&str]) -> String {
    let err = text(&o.stderr);
    assert!(!err.contains("panicked"), "{name}: panic: {err}");
    assert_eq!(o.status.code(), Some(code), "{name}: stderr {err}");
    if code == 0 {
        return String::new();
    }
    let lines: Vec<&str> = err.lines().filter(|l| !l.trim().is_empty()).collect();
    assert_eq!(lines.len(), 1, "{name}: not one line: {err}");
    for n in needles {
        assert!(lines[0].contains(n), "{name}: '{n}' not in: {}", lines[0]);
    }
    lines[0].to_string()
}

/// Runs `args` in `d` (a folder the test prepared and checks itself) and
/// asserts as [`check_exit`]; returns the message.
pub fn refused(d: &Path, args: &[&str], code: i32, needles: &[&str]) -> String {
    check_exit(&d.display().to_string(), &run_in(d, args), code, needles)
}

/// `montecarlo --scenario S --controller C`, then `extra`.
pub fn mc_args<'a>(scenario: &'a str, controller: &'a str, extra: &[&'a str]) -> Vec<&'a str> {
    let mut a = vec![
        "montecarlo",
        "--scenario",
        scenario,
        "--controller",
        controller,
    ];
    a.extend_from_slice(extra);
    a
}

/// Starts `args` in `d` in the background, its output discarded.
pub fn spawn_in(d: &Path, args: &[&str]) -> std::process::Child {
    Command::new(BIN)
        .args(args)
        .current_dir(d)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("hsmc starts")
}

/// Waits until `ready` holds, at most 30 s (then fails naming `what`).
pub fn wait_for(what: &str, mut ready: impl FnMut() -> bool) {
    let t0 = std::time::Instant::now();
    while !ready() {
        assert!(t0.elapsed().as_secs() < 30, "{what} did not happen in 30 s");
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
}

pub fn cfg_case(name: &str, toml: &str, needles: &[&str]) {
    case(
        name,
        &[("c.toml", toml)],
        &[
            "run",
            "--scenario",
            "1",
            "--controller",
            "ahsmc",
            "--config",
            "c.toml",
        ],
        2,
        needles,
    );
}

// --- closed or full standard output, unwritable standard error -----------

/// Spawns with stdout as the write end of a pipe whose read end is closed.
pub fn with_closed_stdout(d: &Path, args: &[&str]) -> std::process::ExitStatus {
    let (reader, writer) = std::io::pipe().unwrap();
    drop(reader);
    Command::new(BIN)
        .args(args)
        .current_dir(d)
        .stdout(writer)
        .stderr(Stdio::null())
        .status()
        .unwrap()
}

pub fn with_stdout_file(d: &Path, args: &[&str], path: &str) -> Output {
    let f = std::fs::OpenOptions::new().write(true).open(path).unwrap();
    Command::new(BIN)
        .args(args)
        .current_dir(d)
        .stdout(f)
        .stderr(Stdio::piped())
        .output()
        .unwrap()
}

pub const FREE_FALL: &str = "[[faults]]\nkind = \"rotor_loss\"\nrotor = 1\nloss = 1.0\n[[faults]]\nkind = \"rotor_loss\"\nrotor = 2\nloss = 1.0\n[[faults]]\nkind = \"rotor_loss\"\nrotor = 3\nloss = 1.0\n[[faults]]\nkind = \"rotor_loss\"\nrotor = 4\nloss = 1.0\n";

pub fn mc_file(d: &Path, name: &str, controller: &str, runs: &str) -> String {
    let o = run_in(
        d,
        &mc_args("1", controller, &["--runs", runs, "--out", name]),
    );
    assert!(o.status.success(), "{}", text(&o.stderr));
    std::fs::read_to_string(d.join(name)).unwrap()
}

/// A published curve for the test `test`, or `None` where the shared
/// folder is not (the test is then skipped and named).
pub fn published(name: &str, test: &str) -> Option<String> {
    let p = hsmc_sim::shared::published_curves_or_skip(test)?.join(name);
    Some(std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display())))
}
