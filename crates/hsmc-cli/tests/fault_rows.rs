//! `--fault` and `--duration`: a row of the fault suite flown by `hsmc run`
//! equals the file `hsmc config --print --fault` writes, flown with
//! `--config`; the flags' refusals name them.

mod common;
use common::*;

fn ok(d: &std::path::Path, args: &[&str]) -> String {
    let o = run_in(d, args);
    assert!(o.status.success(), "{args:?}: {}", text(&o.stderr));
    text(&o.stdout)
}

/// `args` and then `extra`, flown in `d` with `--out out`: the file written.
fn flown(d: &std::path::Path, args: &[&str], extra: &[&str], out: &str) -> String {
    let mut all = args.to_vec();
    all.extend_from_slice(extra);
    all.extend_from_slice(&["--out", out]);
    ok(d, &all);
    std::fs::read_to_string(d.join(out)).unwrap()
}

#[test]
fn a_fault_row_equals_its_printed_configuration() {
    let d = dir("fault-rows");
    for row in ["wind", "pose_only", "torque_3x_bound", "outliers_gated"] {
        let toml = ok(&d, &["config", "--print", "--fault", row]);
        std::fs::write(d.join("row.toml"), &toml).unwrap();
        let run = |extra: &[&str], out: &str| {
            flown(
                &d,
                &["run", "--scenario", "square", "--controller", "ihsmc"],
                extra,
                out,
            )
        };
        let by_flag = run(&["--fault", row], "a.csv");
        let by_file = run(&["--config", "row.toml"], "b.csv");
        let plain = run(&[], "c.csv");
        assert!(by_flag == by_file, "{row}: --fault and --config differ");
        assert!(by_flag != plain, "{row}: the row changes nothing");
    }
    // The wind rows' airframe drag is a [plant] key.
    let toml = ok(&d, &["config", "--print", "--fault", "gust"]);
    assert!(toml.contains("[plant]\ndrag = [0.3, 0.3, 0.3]"), "{toml}");
    assert!(!ok(&d, &["config", "--print"]).contains("[plant]"));
}

#[test]
fn the_mismatch_row_is_the_perturbation_it_names() {
    let d = dir("fault-mismatch");
    let mc = |extra: &[&str], out: &str| {
        let args = [
            "montecarlo",
            "--scenario",
            "setpoint",
            "--controller",
            "pid",
            "--runs",
            "4",
        ];
        flown(&d, &args, extra, out)
    };
    let a = mc(&["--fault", "mismatch"], "a.csv");
    let b = mc(&["--perturb", "mass=0.3,inertia=0.3,drag=0.3"], "b.csv");
    assert_eq!(a, b);
    assert!(a.contains("mass=0.3,inertia=0.3,drag=0.3"));
}

#[test]
fn duration_sets_the_scenarios_time() {
    let d = dir("duration");
    std::fs::write(d.join("d.toml"), "[simulation.durations]\nsquare = 4.5\n").unwrap();
    let run = ["run", "--scenario", "square", "--controller", "pid"];
    let a = flown(&d, &run, &["--duration", "4.5"], "a.csv");
    assert_eq!(a, flown(&d, &run, &["--config", "d.toml"], "b.csv"));
    assert_eq!(a.lines().count(), 1 + 451);
    assert!(a.lines().last().unwrap().starts_with("4.5,"));
}

#[test]
fn bad_fault_and_duration_flags_are_named() {
    let base = ["run", "--scenario", "square", "--controller", "pid"];
    fn with<'a>(base: &[&'a str], extra: &[&'a str]) -> Vec<&'a str> {
        let mut v = base.to_vec();
        v.extend_from_slice(extra);
        v
    }
    case(
        "fault-unknown",
        &[],
        &with(&base, &["--fault", "storm"]),
        2,
        &["--fault: unknown fault 'storm'", "mismatch"],
    );
    case(
        "duration-negative",
        &[],
        &with(&base, &["--duration", "-1"]),
        2,
        &["--duration", "simulation.durations.square", "> 0"],
    );
    case(
        "duration-nan",
        &[],
        &with(&base, &["--duration", "NaN"]),
        2,
        &["--duration", "must be > 0 and finite"],
    );
    case(
        "duration-steps",
        &[],
        &with(&base, &["--duration", "1e12"]),
        2,
        &["--duration", "simulation.durations.square"],
    );
    case(
        "fault-and-perturb",
        &[],
        &with(&base, &["--fault", "mismatch", "--perturb", "mass=0.1"]),
        2,
        &["--perturb: the fault row 'mismatch' perturbs the plant already"],
    );
    case(
        "compare-mismatch",
        &[],
        &["compare", "--scenario", "square", "--fault", "mismatch"],
        2,
        &["--fault mismatch: its plant differs per seed"],
    );
    case(
        "config-fault-unknown",
        &[],
        &["config", "--print", "--fault", "x"],
        2,
        &["--fault: unknown fault 'x'"],
    );
}
