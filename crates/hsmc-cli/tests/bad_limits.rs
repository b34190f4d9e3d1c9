//! Caps, seeds, settings that would be ignored or run without end, tuned
//! files, inputs that are not what they claim and messages
//! (docs/robustness.md §6, cases 76-91 and 93).

mod common;

use common::*;

#[test]
fn caps_and_seeds_hold_before_any_run() {
    let mc = |extra: &[&str]| {
        mc_args("1", "pid", extra)
            .iter()
            .map(|s| s.to_string())
            .collect::<Vec<_>>()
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
    refused(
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
        2,
        &["no published curves"],
    );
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
