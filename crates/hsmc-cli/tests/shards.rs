//! `--shard I/K` of the leaderboard and the fault suite, and `hsmc merge`:
//! the merged shards write the files and the printout of one run, byte for
//! byte; shards of another batch, missing or given twice, are refused.

mod common;

use common::*;
use std::path::Path;

fn ok(d: &Path, args: &[&str]) -> String {
    let o = run_in(d, args);
    check_exit(&args.join(" "), &o, 0, &[]);
    text(&o.stdout)
}

fn same_files(a: &Path, b: &Path, names: &[&str]) {
    for n in names {
        let (x, y) = (std::fs::read(a.join(n)).unwrap(), std::fs::read(b.join(n)));
        assert!(
            y.as_ref().is_ok_and(|y| *y == x),
            "{n} differs from one run's"
        );
    }
}

#[test]
fn merged_leaderboard_shards_are_the_one_run_leaderboard() {
    let d = dir("lb_shards");
    let lb = [
        "leaderboard",
        "--runs",
        "2",
        "--scenarios",
        "setpoint",
        "--conditions",
        "nominal,wind",
    ];
    let with = |extra: &[&'static str]| -> Vec<&'static str> {
        lb.iter().copied().chain(extra.iter().copied()).collect()
    };
    let printed = ok(&d, &with(&["--out-dir", "one"]));
    // Three shards of 25 cells, round robin: 9, 8 and 8 cells.
    for (i, n) in [("1/3", 9), ("2/3", 8), ("3/3", 8)] {
        let line = ok(&d, &with(&["--shard", i, "--out-dir", "parts"]));
        assert!(line.contains(&format!("{n} of 25 cells")), "{line}");
    }
    let merged = ok(&d, &["merge", "--out-dir", "merged", "parts"]);
    assert_eq!(
        merged.replace("merged/", "one/"),
        printed,
        "the merge prints what one run prints (but for the folder it wrote)"
    );
    same_files(
        &d.join("one"),
        &d.join("merged"),
        &[
            "leaderboard.csv",
            "leaderboard.json",
            "leaderboard.md",
            "leaderboard_floor.json",
            "leaderboard.png",
        ],
    );
    // Ranks are the merge's own: a shard holds unranked cells.
    let part = std::fs::read_to_string(d.join("parts/leaderboard.shard-1-of-3.json")).unwrap();
    assert!(part.contains("\"study\": \"leaderboard\""));

    let s = |i: &str| format!("parts/leaderboard.shard-{i}-of-3.json");
    refused(
        &d,
        &["merge", "--out-dir", "m", &s("1"), &s("3")],
        2,
        &["shard 2 of 3 missing"],
    );
    refused(
        &d,
        &["merge", "--out-dir", "m", "parts", &s("2")],
        2,
        &["shard 2/3 is given twice"],
    );
    // Another batch: three seeds instead of two.
    ok(
        &d,
        &[
            "leaderboard",
            "--runs",
            "3",
            "--scenarios",
            "setpoint",
            "--conditions",
            "nominal,wind",
            "--shard",
            "2/3",
            "--out-dir",
            "other",
        ],
    );
    refused(
        &d,
        &[
            "merge",
            "--out-dir",
            "m",
            &s("1"),
            "other/leaderboard.shard-2-of-3.json",
            &s("3"),
        ],
        2,
        &["different batches", "runs: 2 vs 3"],
    );
    assert!(!d.join("m").join("leaderboard.csv").exists());
    // Rows edited in a shard file: each refused, naming the cell.
    let one: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join(s("1"))).unwrap()).unwrap();
    for (name, field, value, needle) in [
        ("controller", 2, "sosmc", "out of the batch's order"),
        (
            "unknown",
            2,
            "lucky",
            "not a scenario, condition and controller",
        ),
        ("runs", 4, "3", "3 runs, where the batch flies 2"),
        ("rmse", 9, "NaN", "position_rmse NaN"),
    ] {
        let mut e = one.clone();
        e["rows"][0]["record"][field] = value.into();
        let f = format!("{name}.shard-1-of-3.json");
        std::fs::write(d.join(&f), e.to_string()).unwrap();
        refused(
            &d,
            &["merge", "--out-dir", "m", &f, &s("2"), &s("3")],
            2,
            &[needle],
        );
    }
    refused(&d, &with(&["--shard", "1/3"]), 2, &["--out-dir"]);
    refused(
        &d,
        &with(&["--shard", "4/3", "--out-dir", "x"]),
        2,
        &["--shard"],
    );
}

#[test]
fn merged_fault_suite_and_montecarlo_shards_are_one_run() {
    let d = dir("faults_shards");
    let fs = [
        "faults",
        "--scenario",
        "setpoint",
        "--controller",
        "ahsmc",
        "--runs",
        "2",
    ];
    let with = |extra: &[&'static str]| -> Vec<&'static str> {
        fs.iter().copied().chain(extra.iter().copied()).collect()
    };
    let printed = ok(&d, &with(&["--out-dir", "one"]));
    ok(&d, &with(&["--shard", "2/2", "--out-dir", "parts"]));
    ok(&d, &with(&["--shard", "1/2", "--out-dir", "parts"]));
    let merged = ok(&d, &["merge", "--out-dir", "merged", "parts"]);
    assert_eq!(merged, printed);
    same_files(
        &d.join("one"),
        &d.join("merged"),
        &[
            "faults_setpoint.csv",
            "faults_setpoint.json",
            "faults_setpoint.png",
        ],
    );

    // The shards are inputs: merged into their own folder, refused, and
    // a refused merge leaves no --out-dir behind.
    refused(
        &d,
        &["merge", "--out-dir", "parts", "parts"],
        2,
        &["--out-dir parts", "is the input"],
    );
    refused(
        &d,
        &["merge", "--out-dir", "parts/sub", "parts"],
        2,
        &["inside the input"],
    );
    assert!(!d.join("parts/sub").exists() && !d.join("parts/faults_setpoint.csv").exists());
    // Edited shard files: each refused in one line, nothing written.
    let part1 = std::fs::read_to_string(d.join("parts/faults_setpoint.shard-1-of-2.json")).unwrap();
    let part2 = d.join("parts/faults_setpoint.shard-2-of-2.json");
    let mut v: serde_json::Value = serde_json::from_str(&part1).unwrap();
    type Edit<'a> = (&'a str, &'a dyn Fn(&mut serde_json::Value), &'a str);
    let edits: [Edit; 6] = [
        ("cells", &|v| v["cells"] = serde_json::json!(1e12), "cells"),
        (
            "of",
            &|v| v["of"] = serde_json::json!(99999999999u64),
            "at most 100000 shards",
        ),
        (
            "nan",
            &|v| v["rows"][0]["record"][5] = "NaN".into(),
            "not fractions",
        ),
        (
            "controller",
            &|v| v["rows"][0]["record"][3] = "pid".into(),
            "cell 0: the row of",
        ),
        (
            "seeds",
            &|v| v["rows"][0]["record"][4] = "3".into(),
            "3 seeds",
        ),
        (
            "twice",
            &|v| v["rows"][1]["index"] = serde_json::json!(0),
            "cell 0 twice",
        ),
    ];
    for (name, edit, needle) in edits {
        let mut e = v.clone();
        edit(&mut e);
        let f = format!("{name}.shard-1-of-2.json");
        std::fs::write(d.join(&f), e.to_string()).unwrap();
        let o = run_in(
            &d,
            &["merge", "--out-dir", "m", &f, part2.to_str().unwrap()],
        );
        check_exit(name, &o, 2, &[needle]);
        assert!(text(&o.stderr).trim().lines().count() == 1, "{name}");
        assert!(!d.join("m").exists(), "{name}: an empty --out-dir");
    }
    v["rows"] = serde_json::json!([]);
    std::fs::write(d.join("none.shard-1-of-2.json"), v.to_string()).unwrap();
    let o = run_in(
        &d,
        &[
            "merge",
            "--out-dir",
            "m",
            "none.shard-1-of-2.json",
            part2.to_str().unwrap(),
        ],
    );
    check_exit("no rows", &o, 2, &["holds 0 cells"]);

    let mc = mc_args("setpoint", "ahsmc", &["--runs", "7"]);
    let mut one = mc.clone();
    one.extend(["--out", "mc.csv"]);
    ok(&d, &one);
    for (i, f) in [("1/3", "a.csv"), ("2/3", "b.csv"), ("3/3", "c.csv")] {
        let mut part = mc.clone();
        part.extend(["--shard", i, "--out", f]);
        ok(&d, &part);
    }
    ok(&d, &["merge", "--out-dir", "mc", "c.csv", "a.csv", "b.csv"]);
    assert_eq!(
        std::fs::read(d.join("mc.csv")).unwrap(),
        std::fs::read(d.join("mc/montecarlo.csv")).unwrap()
    );
    // Every set of shards short of the whole batch is refused, whichever
    // shard is missing (the first, a middle one or the last), and so is
    // every set beyond it (a shard twice, a shard of another split).
    let mut half = mc.clone();
    half.extend(["--shard", "2/2", "--out", "half.csv"]);
    ok(&d, &half);
    let short: [(&[&str], &str); 6] = [
        (&["a.csv"], "runs 2..7 of the batch"),
        (&["b.csv"], "run 0 of the batch of 7 runs"),
        (&["c.csv"], "run 0 of the batch of 7 runs"),
        (&["a.csv", "b.csv"], "runs 4..7 of the batch"),
        (&["a.csv", "c.csv"], "run 2 of the batch of 7 runs"),
        (&["b.csv", "c.csv"], "run 0 of the batch of 7 runs"),
    ];
    let beyond: [(&[&str], &str); 2] = [
        (
            &["a.csv", "b.csv", "c.csv", "b.csv"],
            "run 2 is in two of the files",
        ),
        (
            &["a.csv", "b.csv", "c.csv", "half.csv"],
            "is in two of the files",
        ),
    ];
    for (files, needle) in short.iter().chain(&beyond) {
        let args: Vec<&str> = ["merge", "--out-dir", "m"]
            .iter()
            .chain(*files)
            .copied()
            .collect();
        refused(&d, &args, 2, &[needle]);
        assert!(!d.join("m").exists(), "{files:?}: nothing written");
    }
    refused(
        &d,
        &["merge", "--out-dir", "m", "a.csv", "parts"],
        2,
        &["not one batch"],
    );
    std::fs::write(d.join("notes.txt"), "x").unwrap();
    refused(
        &d,
        &["merge", "--out-dir", "m", "notes.txt"],
        2,
        &["notes.txt", "not a shard file"],
    );
    std::fs::create_dir_all(d.join("empty")).unwrap();
    refused(
        &d,
        &["merge", "--out-dir", "m", "empty"],
        2,
        &["empty", "no shard files"],
    );
}
