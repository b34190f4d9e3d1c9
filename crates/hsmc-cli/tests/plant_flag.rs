//! `--plant` and `--airframe`: `hsmc run --plant rigid-body` flies what
//! `[plant] model = "rigid-body"` in `--config` flies, `--airframe` what
//! `[vehicle] airframe` does, under the file's own values; what the rigid
//! body cannot take is refused naming the flag and the setting.

mod common;
use common::*;

#[test]
fn the_flag_equals_the_configuration_key() {
    let d = dir("plant-flag");
    std::fs::write(d.join("rigid.toml"), "[plant]\nmodel = \"rigid-body\"\n").unwrap();
    let fly = |extra: &[&str], out: &str| {
        let mut args = vec![
            "run",
            "--scenario",
            "square",
            "--controller",
            "pid",
            "--out",
            out,
        ];
        args.extend_from_slice(extra);
        written(&d, &args, out)
    };
    let by_flag = fly(&["--plant", "rigid-body"], "a.csv");
    assert_eq!(by_flag, fly(&["--config", "rigid.toml"], "b.csv"));
    assert_ne!(by_flag, fly(&["--plant", "paper"], "c.csv"));
    assert_eq!(fly(&[], "d.csv"), fly(&["--plant", "paper"], "e.csv"));
}

#[test]
fn what_the_rigid_body_cannot_take_is_named() {
    case(
        "plant-paper-preset",
        &[],
        &[
            "run",
            "--scenario",
            "square",
            "--controller",
            "pid",
            "--preset",
            "paper",
            "--plant",
            "rigid-body",
        ],
        2,
        &["--plant", "simulation.integrator", "rk4"],
    );
    case(
        "plant-unknown",
        &[],
        &[
            "run",
            "--scenario",
            "square",
            "--controller",
            "pid",
            "--plant",
            "rigid",
        ],
        2,
        &["--plant", "rigid-body"],
    );
}

#[test]
fn the_airframe_flag_lies_under_the_configuration_file() {
    let d = dir("airframe-flag");
    std::fs::write(d.join("cf.toml"), "[vehicle]\nairframe = \"crazyflie\"\n").unwrap();
    std::fs::write(
        d.join("cf-heavy.toml"),
        "[vehicle]\nairframe = \"crazyflie\"\nmass = 0.032\n",
    )
    .unwrap();
    std::fs::write(d.join("heavy.toml"), "[vehicle]\nmass = 0.032\n").unwrap();
    let fly = |extra: &[&str], out: &str| {
        let mut args = vec![
            "run",
            "--scenario",
            "square",
            "--controller",
            "se3",
            "--out",
            out,
        ];
        args.extend_from_slice(extra);
        written(&d, &args, out)
    };
    let by_flag = fly(&["--airframe", "crazyflie"], "a.csv");
    assert_eq!(by_flag, fly(&["--config", "cf.toml"], "b.csv"));
    let heavy = fly(
        &["--airframe", "crazyflie", "--config", "heavy.toml"],
        "c.csv",
    );
    assert_eq!(heavy, fly(&["--config", "cf-heavy.toml"], "d.csv"));
    assert_ne!(heavy, by_flag);
    // The fault suite takes both flags too.
    let o = run_in(
        &d,
        &[
            "faults",
            "--scenario",
            "square",
            "--controller",
            "se3",
            "--runs",
            "1",
            "--airframe",
            "hummingbird",
            "--plant",
            "rigid-body",
        ],
    );
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert!(text(&o.stdout).contains("SE3-EKF"));
}
