//! Bad input, class by class: Monte Carlo, mc-summary and resume,
//! reproduce, lost and diverged runs (docs/robustness.md §6, cases 18-34, 41-42).

mod common;

use common::*;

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
    let Some(x) = published("setpoint_xuav.csv", "reproduce_checks_the_published_curves") else {
        return;
    };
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
