//! `--plant`: `hsmc run --plant rigid-body` flies what `[plant] model =
//! "rigid-body"` in `--config` flies, and what the rigid body cannot take
//! is refused naming the flag and the setting.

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
        let o = run_in(&d, &args);
        assert!(o.status.success(), "{extra:?}: {}", text(&o.stderr));
        std::fs::read_to_string(d.join(out)).unwrap()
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
