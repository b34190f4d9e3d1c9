//! Outputs against inputs, devices, a second writer, caps, seeds, patches,
//! tuned files, messages and signals (docs/robustness.md §6, cases 66-99).

mod common;

use common::*;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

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
    let o = run_in(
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
    );
    assert_eq!(o.status.code(), Some(2), "{}", text(&o.stderr));
    assert!(text(&o.stderr).contains("is a directory"));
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
    let args = [
        "montecarlo",
        "--scenario",
        "3",
        "--controller",
        "ahsmc",
        "--runs",
        "100000",
        "--jobs",
        "1",
        "--out",
        "r.csv",
    ];
    let mut first = Command::new(BIN)
        .args(args)
        .current_dir(&d)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let lock = d.join("r.csv.lock");
    let t0 = Instant::now();
    while std::fs::read_to_string(&lock).map_or(true, |s| s.is_empty()) {
        assert!(t0.elapsed() < Duration::from_secs(30), "no lock file");
        std::thread::sleep(Duration::from_millis(20));
    }
    let o = run_in(&d, &args);
    let e = text(&o.stderr);
    first.kill().unwrap();
    first.wait().unwrap();
    assert_eq!(o.status.code(), Some(1), "{e}");
    assert!(
        e.contains(&format!("process {} is writing this batch", first.id())) && e.len() < 300,
        "{e}"
    );
    // 73. After a kill -9 the lock file stays, but the lock went with the
    // process: the next batch takes it and removes the file at the end.
    let o = run_in(
        &d,
        &[
            "montecarlo",
            "--scenario",
            "1",
            "--controller",
            "pid",
            "--runs",
            "2",
            "--out",
            "r.csv",
        ],
    );
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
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
    let o = run_in(
        &d,
        &[
            "montecarlo",
            "--scenario",
            "1",
            "--controller",
            "pid",
            "--runs",
            "4",
            "--config",
            "c.toml",
            "--out",
            "r.csv",
            "--resume",
        ],
    );
    assert_eq!(o.status.code(), Some(2), "{}", text(&o.stderr));
    let e = text(&o.stderr);
    assert!(e.contains("another batch") && e.contains("config '"), "{e}");
    assert_eq!(snapshot(&d), before);
    // 75. mc-summary refuses to pool the two configurations.
    let o = run_in(
        &d,
        &[
            "montecarlo",
            "--scenario",
            "1",
            "--controller",
            "pid",
            "--runs",
            "4",
            "--config",
            "c.toml",
            "--out",
            "other.csv",
        ],
    );
    assert!(o.status.success());
    let o = run_in(&d, &["mc-summary", "r.csv", "other.csv"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        text(&o.stderr).contains("is another batch"),
        "{}",
        text(&o.stderr)
    );
}

#[test]
fn caps_and_seeds_hold_before_any_run() {
    let mc = |extra: &[&str]| {
        let mut a = vec!["montecarlo", "--scenario", "1", "--controller", "pid"];
        a.extend_from_slice(extra);
        a.iter().map(|s| s.to_string()).collect::<Vec<_>>()
    };
    let cases: Vec<(Vec<String>, &str)> = vec![
        // 76-77. The memory caps of montecarlo and the fault suite.
        (
            mc(&["--runs", "100000000"]),
            "more than the cap of 10000000",
        ),
        (
            ["faults", "--scenario", "1", "--runs", "1000000000"]
                .map(String::from)
                .to_vec(),
            "--runs must be in 1..=100000",
        ),
        // 78-79. Seeds past the largest are refused, not wrapped to 0.
        (
            mc(&["--runs", "3", "--seed", "18446744073709551615"]),
            "passes the largest seed",
        ),
        (
            [
                "faults",
                "--scenario",
                "1",
                "--runs",
                "3",
                "--seed",
                "18446744073709551614",
            ]
            .map(String::from)
            .to_vec(),
            "passes the largest seed",
        ),
    ];
    for (i, (args, needle)) in cases.iter().enumerate() {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        case(&format!("cap{i}"), &[], &args, 2, &[needle]);
    }
}

#[test]
fn configurations_that_would_be_ignored_or_endless_are_refused() {
    // 80. Sub-steps count: 1e11 plant evaluations.
    cfg_case(
        "substeps",
        "[simulation]\nsubsteps = 10000\n[simulation.durations]\nsetpoint = 99999\n",
        &[
            "simulation.durations.setpoint",
            "plant evaluations",
            "cap of 1e8",
        ],
    );
    // 81. Two motor lags at once (only the last would act).
    cfg_case(
        "two_lags",
        "[[faults]]\nkind = \"motor_lag\"\ntau = 0.1\n[[faults]]\nkind = \"motor_lag\"\ntau = 0.2\nstart = 3\n",
        &["faults[1]", "overlaps faults[0]"],
    );
    // 82. A patch inside a patch.
    cfg_case(
        "nested_patch",
        "[per_controller.pid.per_scenario.setpoint.vehicle]\nmass = -3\n",
        &["per_controller.pid.per_scenario", "patches of its own"],
    );
    // 83. An array too long names its field.
    cfg_case(
        "array_length",
        "[controllers.attitude]\nc = [1, 2, 3, 4]\n",
        &["controllers.attitude.c", "invalid length 4"],
    );
}

#[test]
fn a_tuned_file_sets_gains_only() {
    for (i, (toml, needle)) in [
        (
            "[vehicle]\nmass = 1.0\n",
            "vehicle: a tuned file may only set gains",
        ),
        (
            "[per_controller.pid.faults]\nx = 1\n",
            "per_controller.pid.faults: a tuned file may only set gains",
        ),
        ("# nothing\n", "sets no gain"),
    ]
    .into_iter()
    .enumerate()
    {
        // 84-86.
        case(
            &format!("tuned{i}"),
            &[("t.toml", toml)],
            &["leaderboard", "--runs", "1", "--tuned", "t.toml"],
            2,
            &["--tuned t.toml", needle],
        );
    }
}

#[test]
fn inputs_that_are_not_what_they_claim() {
    // 87. plot --reference-dir without curves (as reproduce).
    let d = dir("plot_refdir");
    std::fs::create_dir(d.join("empty")).unwrap();
    let o = run_in(
        &d,
        &[
            "plot",
            "--scenario",
            "1",
            "--reference-dir",
            "empty",
            "--out-dir",
            "figs",
        ],
    );
    assert_eq!(o.status.code(), Some(2), "{}", text(&o.stderr));
    assert!(text(&o.stderr).contains("no published curves"));
    // 88-89. mc-summary: a batch of 0 runs, a seed that is not base + index.
    let good = mc_file(&d, "r.csv", "pid", "2");
    let mut lines: Vec<String> = good.lines().map(String::from).collect();
    let zero: Vec<String> = lines[1]
        .split(',')
        .enumerate()
        .map(|(i, f)| {
            if i == 4 {
                "0".to_string()
            } else {
                f.to_string()
            }
        })
        .collect();
    let seed: Vec<String> = lines[2]
        .split(',')
        .enumerate()
        .map(|(i, f)| {
            if i == 8 {
                "77".to_string()
            } else {
                f.to_string()
            }
        })
        .collect();
    for (i, (row, needle)) in [(zero, "a batch of 0 runs"), (seed, "has seed 77")]
        .into_iter()
        .enumerate()
    {
        lines[1] = row.join(",");
        let f = format!("{}\n{}\n", lines[0], lines[1]);
        case(
            &format!("summary{i}"),
            &[("s.csv", &f)],
            &["mc-summary", "s.csv"],
            2,
            &[needle],
        );
    }
}

#[cfg(unix)]
#[test]
fn a_summary_file_is_streamed_with_its_lines_capped() {
    // 93. /dev/zero as a summary file: refused at its first 64 KiB.
    case(
        "summary_zero",
        &[],
        &["mc-summary", "/dev/zero"],
        2,
        &["/dev/zero", "a line longer than 64 KiB"],
    );
}

#[test]
fn messages_stay_short_and_name_the_field() {
    // 90. 5e-324 in its shortest form, not 330 digits.
    let o = case(
        "subnormal",
        &[("c.toml", "[simulation]\nts = 5e-324\n")],
        &[
            "run",
            "--scenario",
            "1",
            "--controller",
            "pid",
            "--config",
            "c.toml",
        ],
        2,
        &["5e-324"],
    );
    assert!(text(&o.stderr).len() < 300);
    // 91. A 1 MB string is not echoed whole.
    let big = format!("[ekf]\nvariant = \"{}\"\n", "x".repeat(1 << 20));
    let o = case(
        "huge_string",
        &[("c.toml", &big)],
        &[
            "run",
            "--scenario",
            "1",
            "--controller",
            "pid",
            "--config",
            "c.toml",
        ],
        2,
        &["c.toml", "characters)"],
    );
    assert!(
        text(&o.stderr).chars().count() < 300,
        "{}",
        text(&o.stderr).len()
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
    let child = Command::new(BIN)
        .args([
            "run",
            "--scenario",
            "custom",
            "--controller",
            "pid",
            "--config",
            "long.toml",
            "--out",
            "big.csv",
        ])
        .current_dir(&d)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let hidden = |d: &std::path::Path| {
        std::fs::read_dir(d)
            .unwrap()
            .filter_map(|e| e.ok())
            .filter(|e| e.file_name().to_string_lossy().starts_with(".hsmc-"))
            .count()
    };
    let t0 = Instant::now();
    while hidden(&d) == 0 {
        assert!(t0.elapsed() < Duration::from_secs(30), "no temporary file");
        std::thread::sleep(Duration::from_millis(20));
    }
    std::thread::sleep(Duration::from_millis(200));
    let s = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(s.success());
    let o = child.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(130), "{}", text(&o.stderr));
    assert_eq!(hidden(&d), 0, "a temporary file was left");
    assert!(!d.join("big.csv").exists());
}
