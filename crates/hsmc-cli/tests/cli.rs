//! The command line as a user meets it: exit codes, one-line errors, files.

use std::path::PathBuf;
use std::process::{Command, Output};

fn hsmc(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_hsmc"))
        .args(args)
        .output()
        .expect("hsmc runs")
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("hsmc-cli-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn run_writes_csv_and_metrics_json() {
    let d = tmp("run");
    let (csv, json) = (d.join("r.csv"), d.join("r.json"));
    let o = hsmc(&[
        "run",
        "--scenario",
        "1",
        "--controller",
        "ahsmc",
        "--seed",
        "3",
        "--out",
        csv.to_str().unwrap(),
        "--metrics",
        json.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(&csv).unwrap();
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    for c in [
        "t", "x", "psid", "x_hat", "psid_hat", "x_ref", "psi_ref", "fz", "c1", "c2", "c3", "s_top",
    ] {
        assert!(header.contains(&c), "missing {c}");
    }
    assert_eq!(text.lines().count(), 1 + 1501);
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    for axis in ["x", "y", "z", "psi"] {
        for k in [
            "rmse",
            "iae",
            "max_abs_error",
            "final_error",
            "overshoot",
            "settling_time",
        ] {
            assert!(m["metrics"][axis].get(k).is_some(), "{axis}.{k}");
        }
    }
    assert!(m["metrics"]["control_effort"]["fz"].as_f64().unwrap() > 0.0);
    assert!(m["metrics"]["estimation_rmse"]["zd"].as_f64().is_some());
    assert_eq!(m["seed"], 3);
    assert!(m["diverged"].is_null());
}

#[test]
fn bad_usage_exits_2_with_one_line_naming_the_flag() {
    for (args, needle) in [
        (
            vec!["run", "--scenario", "1", "--controller", "lqr"],
            "--controller",
        ),
        (
            vec!["run", "--scenario", "circle", "--controller", "pid"],
            "--scenario",
        ),
        (
            vec![
                "run",
                "--scenario",
                "1",
                "--controller",
                "pid",
                "--seed",
                "abc",
            ],
            "--seed",
        ),
        (vec!["run", "--controller", "pid"], "--scenario"),
        (
            vec![
                "run",
                "--scenario",
                "1",
                "--controller",
                "pid",
                "--config",
                "/nonexistent/x.toml",
            ],
            "/nonexistent/x.toml",
        ),
        (vec!["compare", "--scenario", "custom"], "custom_reference"),
    ] {
        let o = hsmc(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        let e = stderr(&o);
        assert_eq!(e.trim_end().lines().count(), 1, "{args:?}: {e}");
        assert!(e.contains(needle), "{args:?}: {e}");
    }
}

#[test]
fn bad_config_field_is_named() {
    let d = tmp("cfg");
    let f = d.join("bad.toml");
    std::fs::write(&f, "[controllers.ahsmc]\neta = -1.0\n").unwrap();
    let o = hsmc(&[
        "run",
        "--scenario",
        "1",
        "--controller",
        "ahsmc",
        "--config",
        f.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("controllers.ahsmc.eta"),
        "{}",
        stderr(&o)
    );
    std::fs::write(&f, "[vehicle]\nmass = \"heavy\"\n").unwrap();
    let o = hsmc(&["config", "--config", f.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(
        e.contains("line 2") && e.trim_end().lines().count() == 1,
        "{e}"
    );
}

#[test]
fn config_print_is_the_full_default_and_reads_back() {
    let o = hsmc(&["config", "--print"]);
    assert!(o.status.success());
    let text = String::from_utf8(o.stdout).unwrap();
    for section in [
        "[vehicle]",
        "[ekf]",
        "[controllers.ahsmc]",
        "[controllers.sosmc]",
        "[noise]",
        "[rotors]",
    ] {
        assert!(text.contains(section), "missing {section}");
    }
    let cfg = hsmc_sim::Config::from_toml_str(&text, "printed").unwrap();
    assert_eq!(cfg, hsmc_sim::Config::default());
}

#[test]
fn compare_prints_a_row_per_controller_and_writes_files() {
    let d = tmp("cmp");
    let o = hsmc(&[
        "compare",
        "--scenario",
        "setpoint",
        "--out-dir",
        d.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = String::from_utf8(o.stdout).unwrap();
    for label in [
        "AHSMC-EKF",
        "IHSMC-EKF",
        "CHSMC-EKF",
        "PID-EKF",
        "SO-SMC-EKF",
    ] {
        assert_eq!(
            out.lines()
                .filter(|l| l.starts_with(&format!("| {label} ")))
                .count(),
            1,
            "{out}"
        );
    }
    // The physical floor under the set-point table (docs/tuning.md).
    assert!(
        out.lines().last().unwrap().starts_with(
            "| physical floor (no controller can go below; docs/tuning.md) | 2.2285 | 2.2285 | 2.5160 |"
        ) && out.contains("position RMSE >= 4.7522 m"),
        "{out}"
    );
    for c in ["ahsmc", "ihsmc", "chsmc", "pid", "sosmc"] {
        assert!(d.join(format!("setpoint_{c}.csv")).exists());
        assert!(d.join(format!("setpoint_{c}.json")).exists());
    }
}

#[test]
fn divergence_exits_3_and_keeps_the_log() {
    let d = tmp("div");
    let f = d.join("flip.toml");
    std::fs::write(&f, "[noise]\ntorque_bias = [0.5, 0.0, 0.0]\n").unwrap();
    let csv = d.join("div.csv");
    let o = hsmc(&[
        "run",
        "--scenario",
        "1",
        "--controller",
        "ahsmc",
        "--config",
        f.to_str().unwrap(),
        "--out",
        csv.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    assert!(stderr(&o).contains("diverged at t ="));
    let rows = std::fs::read_to_string(&csv).unwrap().lines().count();
    assert!(rows > 2, "{rows}");
}

#[test]
fn custom_waypoint_reference_runs() {
    let d = tmp("custom");
    let f = d.join("wp.toml");
    std::fs::write(&f, "[custom_reference]\nwaypoints = [[0.0, 0.0, 0.0, 1.0, 0.0], [5.0, 1.0, 1.0, 2.0, 0.3]]\ninterpolation = \"smooth\"\nduration = 12.0\n").unwrap();
    let json = d.join("m.json");
    let o = hsmc(&[
        "run",
        "--scenario",
        "custom",
        "--controller",
        "chsmc",
        "--config",
        f.to_str().unwrap(),
        "--metrics",
        json.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(m["scenario"], "custom");
    assert!(m["metrics"]["z"]["final_error"].as_f64().unwrap().abs() < 0.05);
}

#[test]
fn a_custom_flight_is_plotted_and_reported() {
    let d = tmp("custom_page");
    let f = d.join("wp.toml");
    std::fs::write(&f, "[custom_reference]\nwaypoints = [[0.0, 0.0, 0.0, 1.0, 0.0], [5.0, 1.0, 1.0, 2.0, 0.3]]\ninterpolation = \"smooth\"\nduration = 12.0\n").unwrap();
    let (cfg, figs, cmp, page) = (
        f.to_str().unwrap(),
        d.join("figs"),
        d.join("cmp"),
        d.join("page"),
    );
    let o = hsmc(&[
        "plot",
        "--scenario",
        "custom",
        "--config",
        cfg,
        "--out-dir",
        figs.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(figs.join("custom_zuav.png").is_file() && figs.join("custom_3d.png").is_file());
    let o = hsmc(&[
        "compare",
        "--scenario",
        "custom",
        "--config",
        cfg,
        "--out-dir",
        cmp.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = hsmc(&[
        "report",
        "--from",
        cmp.to_str().unwrap(),
        "--out-dir",
        page.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let html = std::fs::read_to_string(page.join("report.html")).unwrap();
    assert!(html.contains("\"id\":\"custom\"") && html.contains("uPlot"));
    // A folder with no batch output, or none at all: exit 2, one line.
    for bad in [figs.to_str().unwrap(), "no/such/folder"] {
        let o = hsmc(&["report", "--from", bad, "--out-dir", page.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
        assert!(
            stderr(&o).contains("--from") && stderr(&o).trim().lines().count() == 1,
            "{}",
            stderr(&o)
        );
    }
    let o = hsmc(&[
        "plot",
        "--scenario",
        "custom",
        "--out-dir",
        figs.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("--scenario custom: reference: custom_reference.waypoints is empty"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn montecarlo_writes_a_row_per_run_and_shards_merge() {
    let d = tmp("mc");
    let (a, b) = (d.join("a.csv"), d.join("b.csv"));
    for (shard, out) in [("1/2", &a), ("2/2", &b)] {
        let o = hsmc(&[
            "montecarlo",
            "--scenario",
            "1",
            "--controller",
            "pid",
            "--runs",
            "5",
            "--seed",
            "40",
            "--shard",
            shard,
            "--out",
            out.to_str().unwrap(),
            "--jobs",
            "1",
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        assert!(String::from_utf8_lossy(&o.stdout).contains("| rmse_x |"));
    }
    let rows = |p: &PathBuf| std::fs::read_to_string(p).unwrap().lines().count() - 1;
    assert_eq!(rows(&a) + rows(&b), 5);
    let o = hsmc(&["mc-summary", a.to_str().unwrap(), b.to_str().unwrap()]);
    assert!(o.status.success());
    assert!(String::from_utf8_lossy(&o.stdout).starts_with("5 runs, 0 diverged"));
    for (bad, needle) in [
        (vec!["--runs", "4", "--shard", "3/2"], "--shard"),
        (vec!["--runs", "0"], "--runs"),
        (vec!["--runs", "4", "--perturb", "mass=2"], "--perturb"),
    ] {
        let mut args = vec!["montecarlo", "--scenario", "1", "--controller", "pid"];
        args.extend(bad.iter());
        let o = hsmc(&args);
        assert_eq!(o.status.code(), Some(2), "{bad:?}");
        let e = stderr(&o);
        assert!(
            e.trim_end().lines().count() == 1 && e.contains(needle),
            "{bad:?}: {e}"
        );
    }
}

#[test]
fn noise_file_is_replayed_and_a_bad_one_is_named() {
    let d = tmp("noise");
    let noise = d.join("n.csv");
    std::fs::write(&noise, "t,n\n0,0.002\n0.01,-0.001\n").unwrap();
    let out = d.join("r.csv");
    let o = hsmc(&[
        "run",
        "--scenario",
        "1",
        "--controller",
        "pid",
        "--preset",
        "paper",
        "--noise-file",
        noise.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(&out).unwrap();
    assert_eq!(text.lines().count(), 1 + 1501);
    std::fs::write(&noise, "t,n\n0,abc\n").unwrap();
    let o = hsmc(&[
        "run",
        "--scenario",
        "1",
        "--controller",
        "pid",
        "--noise-file",
        noise.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(
        e.contains("--noise-file") && e.contains("line 2") && e.lines().count() == 1,
        "{e}"
    );
}

/// The lanes change nothing: a batch of seven (one group of four, one of
/// three with a padding lane) gives the same CSV bytes as `--no-simd`, with
/// perturbed plants, under both presets.
#[test]
fn montecarlo_in_lanes_equals_no_simd_byte_for_byte() {
    let d = tmp("lanes");
    for preset in ["default", "paper"] {
        let mut files = Vec::new();
        for flag in [None, Some("--no-simd")] {
            let out = d.join(format!("{preset}-{}.csv", flag.is_some()));
            let o = out.to_str().unwrap().to_string();
            let mut args = vec![
                "montecarlo",
                "--scenario",
                "square",
                "--controller",
                "chsmc",
                "--preset",
                preset,
                "--runs",
                "7",
                "--perturb",
                "mass=0.2,inertia=0.2",
                "--out",
                &o,
            ];
            args.extend(flag);
            let r = hsmc(&args);
            assert!(r.status.success(), "{preset} {flag:?}: {}", stderr(&r));
            files.push(std::fs::read(&out).unwrap());
        }
        assert!(files[0].len() > 1000, "{preset}: a CSV of seven rows");
        assert_eq!(files[0], files[1], "{preset}: lanes and --no-simd differ");
    }
}
