//! Bad input as a new user would try it (docs/robustness.md lists the
//! cases): each case checks the exit code, a one-line message naming the
//! problem, no panic, and that no input or earlier output was destroyed.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

const BIN: &str = env!("CARGO_BIN_EXE_hsmc");

/// A fresh folder per case (the process id keeps parallel test runs apart).
fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("hsmc-bad-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn run_in(d: &Path, args: &[&str]) -> Output {
    Command::new(BIN)
        .args(args)
        .current_dir(d)
        .output()
        .expect("hsmc runs")
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

/// The files of `d` and their contents (to check nothing was destroyed).
fn snapshot(d: &Path) -> Vec<(PathBuf, Vec<u8>)> {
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
fn case(name: &str, files: &[(&str, &str)], args: &[&str], code: i32, needles: &[&str]) -> Output {
    let d = dir(name);
    for (f, content) in files {
        std::fs::write(d.join(f), content).unwrap();
    }
    let before = snapshot(&d);
    let o = run_in(&d, args);
    let err = text(&o.stderr);
    assert!(!err.contains("panicked"), "{name}: panic: {err}");
    assert_eq!(o.status.code(), Some(code), "{name}: stderr {err}");
    if code != 0 {
        let lines: Vec<&str> = err.lines().filter(|l| !l.trim().is_empty()).collect();
        assert_eq!(lines.len(), 1, "{name}: not one line: {err}");
        for n in needles {
            assert!(lines[0].contains(n), "{name}: '{n}' not in: {}", lines[0]);
        }
    }
    assert_eq!(
        snapshot(&d),
        before,
        "{name}: a file was changed, removed or added"
    );
    o
}

fn cfg_case(name: &str, toml: &str, needles: &[&str]) {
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
fn with_closed_stdout(d: &Path, args: &[&str]) -> std::process::ExitStatus {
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

fn with_stdout_file(d: &Path, args: &[&str], path: &str) -> Output {
    let f = std::fs::OpenOptions::new().write(true).open(path).unwrap();
    Command::new(BIN)
        .args(args)
        .current_dir(d)
        .stdout(f)
        .stderr(Stdio::piped())
        .output()
        .unwrap()
}

const FREE_FALL: &str = "[[faults]]\nkind = \"rotor_loss\"\nrotor = 1\nloss = 1.0\n[[faults]]\nkind = \"rotor_loss\"\nrotor = 2\nloss = 1.0\n[[faults]]\nkind = \"rotor_loss\"\nrotor = 3\nloss = 1.0\n[[faults]]\nkind = \"rotor_loss\"\nrotor = 4\nloss = 1.0\n";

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
    assert_eq!(std::fs::read_dir(d.join("cmp")).unwrap().count(), 10);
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

// --- Monte Carlo -----------------------------------------------------------

#[test]
fn montecarlo_checks_its_arguments_first() {
    let mc = ["montecarlo", "--scenario", "1", "--controller", "ahsmc"];
    let with = |extra: &[&'static str]| -> Vec<&'static str> {
        mc.iter().copied().chain(extra.iter().copied()).collect()
    };
    // 18-23.
    case(
        "mc_missing_dir",
        &[],
        &with(&["--runs", "100000", "--out", "no/dir/mc.csv"]),
        1,
        &["cannot write --out"],
    );
    case(
        "mc_empty_shard",
        &[],
        &with(&["--runs", "2", "--shard", "3/4"]),
        2,
        &["--shard", "no runs"],
    );
    case("mc_runs0", &[], &with(&["--runs", "0"]), 2, &["--runs"]);
    case(
        "mc_runs_huge",
        &[],
        &with(&["--runs", "99999999999"]),
        2,
        &["--runs"],
    );
    case(
        "mc_jobs0",
        &[],
        &with(&["--runs", "2", "--jobs", "0"]),
        2,
        &["--jobs"],
    );
    case(
        "mc_jobs_huge",
        &[],
        &with(&["--runs", "2", "--jobs", "100000"]),
        2,
        &["--jobs"],
    );
    // 24. Shard arithmetic of a very large batch does not overflow: the
    // last shard of 1e9 runs over 1e9 shards is the one run 999999999.
    let d = dir("mc_big_shard");
    let o = run_in(
        &d,
        &with(&["--runs", "1000000000", "--shard", "1000000000/1000000000"]),
    );
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert!(
        text(&o.stdout).contains("runs 999999999..1000000000"),
        "{}",
        text(&o.stdout)
    );
}

fn mc_file(d: &Path, name: &str, controller: &str, runs: &str) -> String {
    let o = run_in(
        d,
        &[
            "montecarlo",
            "--scenario",
            "1",
            "--controller",
            controller,
            "--runs",
            runs,
            "--out",
            name,
        ],
    );
    assert!(o.status.success(), "{}", text(&o.stderr));
    std::fs::read_to_string(d.join(name)).unwrap()
}

#[test]
fn mc_summary_refuses_what_it_cannot_pool() {
    let d = dir("mcs_src");
    let a = mc_file(&d, "a.csv", "ahsmc", "3");
    let b = mc_file(&d, "b.csv", "pid", "3");
    let header = a.lines().next().unwrap().to_string();
    let mut nan = a.lines().map(str::to_string).collect::<Vec<_>>();
    // rmse_x of the first run (column after index, seed).
    let col = header.split(',').position(|c| c == "rmse_x").unwrap();
    let mut fields: Vec<String> = nan[1].split(',').map(str::to_string).collect();
    fields[col] = "NaN".into();
    nan[1] = fields.join(",");
    let nan = nan.join("\n") + "\n";
    // 25-28.
    case(
        "mcs_empty",
        &[("e.csv", "")],
        &["mc-summary", "e.csv"],
        2,
        &["e.csv", "no runs"],
    );
    case(
        "mcs_header",
        &[("h.csv", &format!("{header}\n"))],
        &["mc-summary", "h.csv"],
        2,
        &["h.csv", "no runs"],
    );
    case(
        "mcs_nan",
        &[("n.csv", &nan)],
        &["mc-summary", "n.csv"],
        2,
        &["n.csv", "line 2", "non-finite"],
    );
    case(
        "mcs_mixed",
        &[("a.csv", &a), ("b.csv", &b)],
        &["mc-summary", "a.csv", "b.csv"],
        2,
        &["b.csv", "another batch"],
    );
}

#[test]
fn a_killed_batch_resumes_to_the_same_file() {
    let d = dir("resume");
    let full = mc_file(&d, "full.csv", "chsmc", "6");
    // 29. A partial file as a kill leaves it: header, three rows in
    // completion order, a torn fourth line.
    let lines: Vec<&str> = full.lines().collect();
    let torn = format!(
        "{}\n{}\n{}\n{}\n{}",
        lines[0],
        lines[4],
        lines[1],
        lines[3],
        &lines[2][..20]
    );
    std::fs::write(d.join("mc.csv.partial"), torn).unwrap();
    let o = run_in(
        &d,
        &[
            "montecarlo",
            "--scenario",
            "1",
            "--controller",
            "chsmc",
            "--runs",
            "6",
            "--out",
            "mc.csv",
            "--resume",
        ],
    );
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert!(text(&o.stdout).contains("3 resumed"), "{}", text(&o.stdout));
    assert_eq!(std::fs::read_to_string(d.join("mc.csv")).unwrap(), full);
    assert!(!d.join("mc.csv.partial").exists());
    // 30. Resuming with other flags than the partial file's batch.
    std::fs::write(
        d.join("mc.csv.partial"),
        format!("{}\n{}\n", lines[0], lines[1]),
    )
    .unwrap();
    let o = run_in(
        &d,
        &[
            "montecarlo",
            "--scenario",
            "1",
            "--controller",
            "pid",
            "--runs",
            "6",
            "--out",
            "mc.csv",
            "--resume",
        ],
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(
        text(&o.stderr).contains("another batch"),
        "{}",
        text(&o.stderr)
    );
}

#[test]
fn diverged_runs_are_not_pooled() {
    // 31.
    let o = case(
        "mc_diverged",
        &[("fall.toml", FREE_FALL)],
        &[
            "montecarlo",
            "--scenario",
            "1",
            "--controller",
            "pid",
            "--runs",
            "3",
            "--config",
            "fall.toml",
        ],
        0,
        &[],
    );
    let out = text(&o.stdout);
    assert!(out.contains("3 runs, 3 diverged"), "{out}");
    assert!(
        !out.contains("| rmse_x |"),
        "diverged runs' metrics pooled: {out}"
    );
}

// --- reproduce -------------------------------------------------------------

fn published(name: &str) -> String {
    let p = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../reference/scenario1")
        .join(name);
    std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

#[test]
fn reproduce_checks_the_published_curves() {
    // 32. An explicit folder without curves.
    let d = dir("repro_empty");
    std::fs::create_dir_all(d.join("empty")).unwrap();
    let o = run_in(
        &d,
        &["reproduce", "--scenario", "1", "--reference-dir", "empty"],
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(
        text(&o.stderr).contains("no published curves"),
        "{}",
        text(&o.stderr)
    );
    // 33, 34. A curve with a broken time column, and a short one.
    let x = published("setpoint_xuav.csv");
    let mut broken: Vec<String> = x.lines().map(str::to_string).collect();
    broken[10] = broken[10].replacen("0.0900", "0.0950", 1);
    let short: String = x.lines().take(900).map(|l| format!("{l}\n")).collect();
    for (name, content, needle) in [
        (
            "repro_time",
            broken.join("\n") + "\n",
            "uniform time column",
        ),
        ("repro_short", short, "samples"),
    ] {
        let d = dir(name);
        std::fs::create_dir_all(d.join("ref")).unwrap();
        std::fs::write(d.join("ref/setpoint_xuav.csv"), content).unwrap();
        let o = run_in(
            &d,
            &["reproduce", "--scenario", "1", "--reference-dir", "ref"],
        );
        assert_eq!(o.status.code(), Some(2), "{name}");
        let e = text(&o.stderr);
        assert!(
            e.contains("setpoint_xuav.csv") && e.contains(needle) && e.lines().count() == 1,
            "{name}: {e}"
        );
    }
}

// --- physically impossible settings ----------------------------------------

#[test]
fn impossible_settings_are_refused() {
    // 35-40.
    cfg_case(
        "fz_below_hover",
        "[vehicle]\nfz_max = 10.0\n",
        &["vehicle.fz_max", "hover"],
    );
    cfg_case(
        "fz_min_negative",
        "[vehicle]\nfz_min = -1.0\n",
        &["vehicle.fz_min", ">= 0"],
    );
    cfg_case(
        "fz_min_above_hover",
        "[vehicle]\nfz_min = 25.0\n",
        &["vehicle.fz_min", "hover"],
    );
    cfg_case(
        "rotors_too_weak",
        "[rotors]\nlimits = true\nw_max = 200.0\nw_min = 100.0\n",
        &["rotors.w_max", "hover"],
    );
    cfg_case(
        "surface_sign",
        "[controllers.ahsmc]\nc1 = -0.5\n",
        &["controllers.ahsmc.c1", "> 0"],
    );
    cfg_case(
        "gate_probability",
        "[ekf]\ngate_probability = 1.5\n",
        &["ekf.gate_probability"],
    );
}

#[test]
fn a_free_fall_is_lost_not_ok() {
    // 41. All four rotors fail: the vehicle falls; the run stops as lost
    // (a free fall is 50 m below the reference after 3.2 s).
    let o = case(
        "free_fall",
        &[("fall.toml", FREE_FALL)],
        &[
            "run",
            "--scenario",
            "2",
            "--controller",
            "ahsmc",
            "--config",
            "fall.toml",
        ],
        3,
        &["lost", "z tracking error", "max_tracking_error"],
    );
    assert!(!text(&o.stdout).contains("| ok |"));
}

#[test]
fn a_non_finite_command_names_the_controller() {
    // 42.
    case(
        "inf_gain",
        &[("c.toml", "[controllers.ahsmc]\nk = 1e308\neta = 1e308\n")],
        &[
            "run",
            "--scenario",
            "1",
            "--controller",
            "ahsmc",
            "--config",
            "c.toml",
        ],
        3,
        &["ahsmc produced a non-finite command"],
    );
}

// --- input files -----------------------------------------------------------

#[test]
fn input_files_are_checked() {
    let run = ["run", "--scenario", "1", "--controller", "ahsmc"];
    let with = |extra: &[&'static str]| -> Vec<&'static str> {
        run.iter().copied().chain(extra.iter().copied()).collect()
    };
    // 43. The noise file's t column must be one sample per control step.
    case(
        "noise_t",
        &[("n.csv", "t,n\n0.0000,1e-3\n0.0200,1e-3\n")],
        &with(&["--noise-file", "n.csv"]),
        2,
        &["--noise-file", "line 3", "t = 0.02"],
    );
    // 44. A duplicated --perturb key.
    case(
        "perturb_dup",
        &[],
        &with(&["--perturb", "mass=0.1,mass=0.2"]),
        2,
        &["--perturb", "mass", "twice"],
    );
    // 45. A header-only reference file.
    case(
        "ref_header_only",
        &[
            ("r.csv", "t,x,y,z\n"),
            ("c.toml", "[custom_reference]\nfile = \"r.csv\"\n"),
        ],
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
        &["r.csv", "no waypoints"],
    );
    // 46. A configuration read from a device is capped.
    case(
        "config_device",
        &[],
        &with(&["--config", "/dev/zero"]),
        2,
        &["/dev/zero", "cap"],
    );
    // 47. A folder as configuration.
    case(
        "config_dir",
        &[],
        &with(&["--config", "."]),
        2,
        &["directory"],
    );
    // 48. A noise file that is not t,n.
    case(
        "noise_columns",
        &[("n.csv", "time,noise\n0,1\n")],
        &with(&["--noise-file", "n.csv"]),
        2,
        &["t,n"],
    );
}

// --- faults in the configuration -------------------------------------------

#[test]
fn fault_entries_are_checked() {
    // 49-55.
    cfg_case(
        "fault_kind",
        "[[faults]]\nkind = \"meteor\"\n",
        &["line 2", "meteor", "rotor_loss"],
    );
    cfg_case(
        "fault_missing",
        "[[faults]]\nkind = \"wind\"\n",
        &["faults[0].velocity", "required"],
    );
    cfg_case(
        "fault_extra",
        "[[faults]]\nkind = \"wind\"\nvelocity = [1, 0, 0]\ntau = 0.1\n",
        &["faults[0].tau", "does not apply"],
    );
    cfg_case(
        "fault_channel",
        "[[faults]]\nkind = \"bias\"\nchannels = [\"q\"]\nvalue = 1.0\n",
        &["faults[0].channels", "'q'"],
    );
    cfg_case(
        "fault_rate",
        "[[faults]]\nkind = \"rate\"\nrate_hz = 30.0\n",
        &["faults[0].rate_hz", "divide"],
    );
    cfg_case(
        "fault_rotor",
        "[[faults]]\nkind = \"rotor_loss\"\nrotor = 5\nloss = 0.1\n",
        &["faults[0].rotor"],
    );
    cfg_case(
        "fault_start",
        "[[faults]]\nkind = \"dropout\"\nstart = -1.0\n",
        &["faults[0].start"],
    );
    // 56. A partial-channel fault with the published filter.
    case(
        "fault_published_rate",
        &[("c.toml", "[[faults]]\nkind = \"rate\"\nrate_hz = 20.0\n")],
        &[
            "run",
            "--scenario",
            "1",
            "--controller",
            "ahsmc",
            "--preset",
            "paper",
            "--config",
            "c.toml",
        ],
        2,
        &["faults[0].kind", "structured"],
    );
}

// --- flags -----------------------------------------------------------------

#[test]
fn tune_checks_its_arguments_first() {
    let tune = ["tune", "--controller", "ahsmc"];
    let with = |extra: &[&'static str]| -> Vec<&'static str> {
        tune.iter().copied().chain(extra.iter().copied()).collect()
    };
    // 61-65.
    case(
        "tune_budget",
        &[],
        &with(&["--budget", "5"]),
        2,
        &["--budget"],
    );
    case(
        "tune_seeds",
        &[],
        &with(&["--seeds", "9..0"]),
        2,
        &["--seeds", "9..0"],
    );
    case(
        "tune_scenarios",
        &[],
        &with(&["--scenarios", "setpoint,moon"]),
        2,
        &["--scenarios", "moon"],
    );
    case(
        "tune_scenarios_twice",
        &[],
        &with(&["--scenarios", "square,square"]),
        2,
        &["twice"],
    );
    case(
        "tune_out_dir",
        &[],
        &with(&["--out", "no/dir/t.toml"]),
        1,
        &["cannot write --out"],
    );
}

#[test]
fn flags_are_checked() {
    // 57-59.
    case(
        "unknown_flag",
        &[],
        &[
            "run",
            "--scenario",
            "1",
            "--controller",
            "ahsmc",
            "--speed",
            "9",
        ],
        2,
        &["--speed"],
    );
    case(
        "bad_scenario",
        &[],
        &["run", "--scenario", "moon", "--controller", "ahsmc"],
        2,
        &["moon"],
    );
    case(
        "faults_runs0",
        &[],
        &["faults", "--scenario", "1", "--runs", "0"],
        2,
        &["--runs"],
    );
}
