//! Bad input, class by class: impossible settings, input files, fault
//! entries, flags (docs/robustness.md §6, cases 35-40, 43-59, 61-65).

mod common;

use common::*;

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
        &["line 1", "meteor", "rotor_loss"],
    );
    cfg_case(
        "fault_missing",
        "[[faults]]\nkind = \"wind\"\n",
        &["line 1", "a wind fault: missing field `velocity`"],
    );
    cfg_case(
        "fault_extra",
        "[[faults]]\nkind = \"wind\"\nvelocity = [1, 0, 0]\ntau = 0.1\n",
        &[
            "line 1",
            "a wind fault: unknown field `tau`, expected `velocity`",
        ],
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
fn leaderboard_checks_its_arguments_first() {
    // 66-69.
    let lb = |extra: &[&'static str]| -> Vec<&'static str> {
        ["leaderboard", "--runs", "2"]
            .iter()
            .copied()
            .chain(extra.iter().copied())
            .collect()
    };
    case(
        "lb_condition",
        &[],
        &lb(&["--conditions", "nominal,hail"]),
        2,
        &["--conditions", "hail"],
    );
    case(
        "lb_condition_twice",
        &[],
        &lb(&["--conditions", "nominal,nominal"]),
        2,
        &["--conditions", "twice"],
    );
    case(
        "lb_runs",
        &[],
        &["leaderboard", "--runs", "0"],
        2,
        &["--runs"],
    );
    case(
        "lb_tuned",
        &[(
            "t.toml",
            "[per_controller.ahsmc.controllers.ahsmc]\nc1 = -1.0\n",
        )],
        &lb(&["--tuned", "t.toml"]),
        2,
        &["c1"],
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

/// `--airframe` wins over the file's `[vehicle] airframe`, as `--help`
/// says: a Hummingbird file flown with `--airframe crazyflie` commands a
/// Crazyflie's thrust at the set point's first step (under 1 N, where the
/// Hummingbird commands 47 N).
#[test]
fn the_airframe_flag_wins_over_the_file() {
    let d = dir("flag_wins");
    std::fs::write(d.join("hb.toml"), "[vehicle]\nairframe = \"hummingbird\"\n").unwrap();
    let fz = |airframe: &[&str], out: &str| -> f64 {
        let mut args = vec![
            "run",
            "--scenario",
            "setpoint",
            "--controller",
            "se3",
            "--plant",
            "rigid-body",
            "--config",
            "hb.toml",
            "--duration",
            "0.05",
            "--out",
            out,
        ];
        args.extend_from_slice(airframe);
        let csv = written(&d, &args, out);
        let mut lines = csv.lines();
        let head: Vec<&str> = lines.next().unwrap().split(',').collect();
        let j = head.iter().position(|h| *h == "fz").unwrap();
        lines
            .next()
            .unwrap()
            .split(',')
            .nth(j)
            .unwrap()
            .parse()
            .unwrap()
    };
    let crazyflie = fz(&["--airframe", "crazyflie"], "cf.csv");
    let hummingbird = fz(&[], "hb.csv");
    assert!(
        crazyflie < 1.0 && hummingbird > 3.0,
        "{crazyflie} {hummingbird}"
    );
}
