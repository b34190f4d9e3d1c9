//! Bad input, class by class: standard output and error, bounded work,
//! outputs that would replace inputs (docs/robustness.md §6, cases 1-17, 60).

mod common;

use common::*;
use std::process::Command;

#[test]
fn closed_stdout_keeps_the_exit_code_and_the_files() {
    let d = dir("closed");
    std::fs::write(d.join("fall.toml"), FREE_FALL).unwrap();
    // 1. A diverged run still exits 3 when nobody reads its table.
    let s = with_closed_stdout(
        &d,
        &[
            "run",
            "--scenario",
            "1",
            "--controller",
            "pid",
            "--config",
            "fall.toml",
        ],
    );
    assert_eq!(s.code(), Some(3));
    // 2. compare goes on past its first controller and writes every file.
    let s = with_closed_stdout(&d, &["compare", "--scenario", "1", "--out-dir", "cmp"]);
    assert_eq!(s.code(), Some(0));
    // A CSV and a JSON file per controller of the table (six).
    assert_eq!(std::fs::read_dir(d.join("cmp")).unwrap().count(), 12);
    // 3. config --print to a closed pipe is not an error (the reader left).
    let s = with_closed_stdout(&d, &["config", "--print"]);
    assert_eq!(s.code(), Some(0));
}

#[test]
fn full_stdout_is_an_error() {
    let d = dir("full");
    for args in [
        &["config", "--print"][..],
        &["run", "--scenario", "1", "--controller", "ahsmc"][..],
    ] {
        // 4, 5.
        let o = with_stdout_file(&d, args, "/dev/full");
        assert_eq!(o.status.code(), Some(1), "{args:?}");
        let e = text(&o.stderr);
        assert!(
            e.contains("cannot write standard output") && e.lines().count() == 1,
            "{e}"
        );
    }
}

#[test]
fn unwritable_stderr_does_not_panic() {
    let d = dir("stderr");
    // 6. An error message that cannot be written still gives exit 2 (a
    // panic would give 101).
    let f = std::fs::OpenOptions::new()
        .write(true)
        .open("/dev/full")
        .unwrap();
    let s = Command::new(BIN)
        .args(["run", "--scenario", "1", "--controller", "lqr"])
        .current_dir(&d)
        .stderr(f)
        .status()
        .unwrap();
    assert_eq!(s.code(), Some(2));
}

// --- bounded work ----------------------------------------------------------

#[test]
fn steps_are_bounded() {
    // 7-11.
    cfg_case(
        "tiny_ts",
        "[simulation]\nts = 1e-9\n",
        &["simulation.durations.setpoint", "cap"],
    );
    cfg_case(
        "long",
        "[simulation.durations]\nsetpoint = 1e9\n",
        &["simulation.durations.setpoint", "steps"],
    );
    cfg_case(
        "ts_over_duration",
        "[simulation]\nts = 0.5\n[simulation.durations]\nsetpoint = 0.1\n",
        &[
            "simulation.durations.setpoint",
            "shorter than one control period",
        ],
    );
    // 60. A run kept in memory (compare) has a lower cap than a streamed one.
    case(
        "compare_long",
        &[("c.toml", "[simulation.durations]\nsetpoint = 36000.0\n")],
        &["compare", "--scenario", "1", "--config", "c.toml"],
        2,
        &["simulation.durations.setpoint", "in memory"],
    );
    cfg_case(
        "huge_ts",
        "[simulation]\nts = 5.0\n",
        &["simulation.ts", "at most 1 s"],
    );
    case(
        "custom_long",
        &[(
            "c.toml",
            "[custom_reference]\nwaypoints = [[0, 0, 0, 1, 0]]\nduration = 1e12\n",
        )],
        &[
            "run",
            "--scenario",
            "custom",
            "--controller",
            "pid",
            "--config",
            "c.toml",
        ],
        2,
        &["custom_reference.duration"],
    );
}

// --- outputs never replace inputs or each other ----------------------------

#[test]
fn outputs_never_replace_inputs() {
    let cfg = "[vehicle]\nmass = 2.0\n";
    // 12-15.
    case(
        "out_is_config",
        &[("c.toml", cfg)],
        &[
            "run",
            "--scenario",
            "1",
            "--controller",
            "ahsmc",
            "--config",
            "c.toml",
            "--out",
            "./c.toml",
        ],
        2,
        &["--out", "--config"],
    );
    case(
        "metrics_is_noise",
        &[("n.csv", "t,n\n0.0000,1e-3\n")],
        &[
            "run",
            "--scenario",
            "1",
            "--controller",
            "ahsmc",
            "--noise-file",
            "n.csv",
            "--metrics",
            "n.csv",
        ],
        2,
        &["--metrics", "--noise-file"],
    );
    case(
        "out_is_metrics",
        &[],
        &[
            "run",
            "--scenario",
            "1",
            "--controller",
            "ahsmc",
            "--out",
            "a.csv",
            "--metrics",
            "a.csv",
        ],
        2,
        &["--metrics", "--out"],
    );
    case(
        "mc_out_is_config",
        &[("c.toml", cfg)],
        &[
            "montecarlo",
            "--scenario",
            "1",
            "--controller",
            "ahsmc",
            "--runs",
            "2",
            "--config",
            "c.toml",
            "--out",
            "c.toml",
        ],
        2,
        &["--out", "--config"],
    );
    // 16. An output that cannot be written: exit 1, nothing left behind.
    case(
        "out_missing_dir",
        &[],
        &[
            "run",
            "--scenario",
            "1",
            "--controller",
            "ahsmc",
            "--out",
            "no/such/dir/r.csv",
        ],
        1,
        &["cannot write --out"],
    );
}

#[test]
fn an_existing_output_is_replaced_whole() {
    // 17. A second run over an earlier output replaces it atomically: the
    // file is complete (1 + 1501 lines) and no temporary file stays.
    let d = dir("replace");
    std::fs::write(d.join("r.csv"), "old\n").unwrap();
    let o = run_in(
        &d,
        &[
            "run",
            "--scenario",
            "1",
            "--controller",
            "pid",
            "--out",
            "r.csv",
        ],
    );
    assert!(o.status.success());
    assert_eq!(
        std::fs::read_to_string(d.join("r.csv"))
            .unwrap()
            .lines()
            .count(),
        1502
    );
    assert_eq!(std::fs::read_dir(&d).unwrap().count(), 1);
}
