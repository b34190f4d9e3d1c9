//! Outputs against inputs, devices, a second writer, the batch's
//! configuration and Ctrl-C (docs/robustness.md §6, cases 66-75 and 92;
//! caps, settings and messages are in bad_limits.rs).

mod common;

use common::*;
use std::process::Command;

const REF: &str = "t,x,y,z\n0,0,0,0\n5,1,2,3\n";

#[test]
fn no_output_replaces_an_input() {
    // 66. montecarlo's partial file would be the configuration.
    case(
        "partial_is_config",
        &[("r.csv.partial", "[simulation]\n")],
        &[
            "montecarlo",
            "--scenario",
            "1",
            "--controller",
            "pid",
            "--runs",
            "2",
            "--config",
            "r.csv.partial",
            "--out",
            "r.csv",
        ],
        2,
        &["--out r.csv", "its partial file is the input --config"],
    );
    // 67. montecarlo --out is the custom reference file.
    case(
        "mc_out_is_reference",
        &[
            ("c.toml", "[custom_reference]\nfile = \"ref.csv\"\n"),
            ("ref.csv", REF),
        ],
        &[
            "montecarlo",
            "--scenario",
            "custom",
            "--controller",
            "pid",
            "--runs",
            "2",
            "--config",
            "c.toml",
            "--out",
            "ref.csv",
        ],
        2,
        &["--out ref.csv", "custom_reference.file"],
    );
    // 68. compare writes custom_pid.csv, which is the reference.
    case(
        "compare_out_is_reference",
        &[
            ("c.toml", "[custom_reference]\nfile = \"custom_pid.csv\"\n"),
            ("custom_pid.csv", REF),
        ],
        &[
            "compare",
            "--scenario",
            "custom",
            "--config",
            "c.toml",
            "--out-dir",
            ".",
        ],
        2,
        &["--out-dir", "custom_pid.csv", "custom_reference.file"],
    );
    // 69. faults writes faults_setpoint.json, which is the configuration
    // (refused before the suite runs).
    case(
        "faults_out_is_config",
        &[("faults_setpoint.json", "[simulation]\n")],
        &[
            "faults",
            "--scenario",
            "1",
            "--runs",
            "1000",
            "--config",
            "faults_setpoint.json",
            "--out-dir",
            ".",
        ],
        2,
        &["--out-dir", "faults_setpoint.json", "is the input --config"],
    );
    // 70. A folder where the suite's CSV goes: refused before the suite
    // (1000 seeds would take minutes).
    let d = dir("faults_dir_output");
    std::fs::create_dir(d.join("faults_setpoint.csv")).unwrap();
    refused(
        &d,
        &[
            "faults",
            "--scenario",
            "1",
            "--runs",
            "1000",
            "--out-dir",
            ".",
        ],
        2,
        &["is a directory"],
    );
}

#[cfg(unix)]
#[test]
fn devices_are_written_not_replaced() {
    use std::os::unix::fs::FileTypeExt;
    // 71. --out /dev/null keeps the device; --metrics /dev/stdout prints.
    let d = dir("devices");
    let o = run_in(
        &d,
        &[
            "run",
            "--scenario",
            "1",
            "--controller",
            "pid",
            "--out",
            "/dev/null",
            "--metrics",
            "/dev/stdout",
        ],
    );
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    let t = std::fs::metadata("/dev/null").unwrap().file_type();
    assert!(t.is_char_device(), "/dev/null replaced");
    assert!(text(&o.stdout).contains("\"controller\": \"pid\""));
    assert_eq!(std::fs::read_dir(&d).unwrap().count(), 0);
}

#[test]
fn a_second_writer_is_refused_and_names_the_first() {
    // 72. Two montecarlo on one --out: the second stops at once.
    let d = dir("two_writers");
    let args = mc_args(
        "3",
        "ahsmc",
        &["--runs", "100000", "--jobs", "1", "--out", "r.csv"],
    );
    let mut first = spawn_in(&d, &args);
    let lock = d.join("r.csv.lock");
    wait_for("the first batch's lock file", || {
        std::fs::read_to_string(&lock).is_ok_and(|s| !s.is_empty())
    });
    let o = run_in(&d, &args);
    first.kill().unwrap();
    first.wait().unwrap();
    let e = check_exit("two_writers", &o, 1, &["is writing this batch"]);
    assert!(
        e.contains(&format!("process {} is writing", first.id())) && e.len() < 300,
        "{e}"
    );
    // 73. After a kill -9 the lock file stays, but the lock went with the
    // process: the next batch takes it and removes the file at the end.
    refused(
        &d,
        &mc_args("1", "pid", &["--runs", "2", "--out", "r.csv"]),
        0,
        &[],
    );
    assert!(!lock.exists() && !d.join("r.csv.partial").exists());
}

#[test]
fn a_batch_records_its_configuration() {
    // 74. --resume with another configuration is refused.
    let d = dir("resume_config");
    let csv = mc_file(&d, "r.csv", "pid", "4");
    assert!(csv.lines().next().unwrap().contains(",config,"));
    std::fs::write(d.join("r.csv.partial"), &csv).unwrap();
    std::fs::write(d.join("c.toml"), "[simulation]\nsubsteps = 5\n").unwrap();
    let before = snapshot(&d);
    let with_config = |out: &'static str, resume: bool| {
        let mut extra = vec!["--runs", "4", "--config", "c.toml", "--out", out];
        if resume {
            extra.push("--resume");
        }
        mc_args("1", "pid", &extra)
    };
    refused(
        &d,
        &with_config("r.csv", true),
        2,
        &["another batch", "config '"],
    );
    assert_eq!(snapshot(&d), before);
    // 75. mc-summary refuses to pool the two configurations.
    refused(&d, &with_config("other.csv", false), 0, &[]);
    refused(
        &d,
        &["mc-summary", "r.csv", "other.csv"],
        2,
        &["is another batch"],
    );
}

#[cfg(unix)]
#[test]
fn ctrl_c_removes_the_temporary_output() {
    // 92. SIGINT during `run --out`: exit 130, no hidden file left, the
    // output not created.
    let d = dir("sigint");
    std::fs::write(
        d.join("long.toml"),
        "[custom_reference]\nduration = 3000\nwaypoints = [[0, 0, 0, 0, 0]]\n",
    )
    .unwrap();
    let child = spawn_in(
        &d,
        &[
            "run",
            "--scenario",
            "custom",
            "--controller",
            "pid",
            "--config",
            "long.toml",
            "--out",
            "big.csv",
        ],
    );
    let hidden = |d: &std::path::Path| {
        std::fs::read_dir(d)
            .unwrap()
            .filter_map(|e| e.ok())
            .filter(|e| e.file_name().to_string_lossy().starts_with(".hsmc-"))
            .count()
    };
    wait_for("the temporary output", || hidden(&d) > 0);
    std::thread::sleep(std::time::Duration::from_millis(200));
    let s = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(s.success());
    let o = child.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(130));
    assert_eq!(hidden(&d), 0, "a temporary file was left");
    assert!(!d.join("big.csv").exists());
}
