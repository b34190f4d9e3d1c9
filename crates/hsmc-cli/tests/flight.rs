//! The flight-loop API against the simulator: `examples/firmware_loop.rs`
//! (the simulator driven through `FlightController::step` as firmware
//! would) gives `hsmc run`'s CSV byte for byte in f64, and stays within a
//! stated bound of it with the EKF and the controller in f32.

mod common;

use common::{dir, run_in, text, BIN};
use std::path::{Path, PathBuf};
use std::process::Command;

const SCENARIOS: [&str; 3] = ["setpoint", "trajectory", "square"];
const CONTROLLERS: [&str; 5] = ["ahsmc", "ihsmc", "chsmc", "pid", "sosmc"];

/// `cargo test` builds the package's examples into target/<profile>/examples
/// as `firmware_loop-<hash>` (`cargo build` also as `firmware_loop`): the
/// newest executable of those names.
fn example() -> PathBuf {
    let exe = std::env::current_exe().unwrap();
    let dir = exe
        .parent()
        .and_then(Path::parent)
        .unwrap()
        .join("examples");
    std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| {
            let name = e.file_name().to_string_lossy().into_owned();
            (name == "firmware_loop" || name.starts_with("firmware_loop-")) && !name.contains('.')
        })
        .max_by_key(|e| e.metadata().and_then(|m| m.modified()).ok())
        .map(|e| e.path())
        .unwrap_or_else(|| panic!("no firmware_loop example built in {}", dir.display()))
}

fn firmware_loop(d: &Path, s: &str, c: &str, out: &str, f32: bool) -> Vec<u8> {
    let mut args = vec![
        "--scenario",
        s,
        "--controller",
        c,
        "--seed",
        "7",
        "--out",
        out,
    ];
    if f32 {
        args.push("--f32");
    }
    let o = Command::new(example())
        .args(&args)
        .current_dir(d)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", text(&o.stderr));
    std::fs::read(d.join(out)).unwrap()
}

#[test]
fn firmware_loop_in_f64_is_byte_identical_to_hsmc_run() {
    let d = dir("flight-f64");
    for s in SCENARIOS {
        for c in CONTROLLERS {
            let fw = firmware_loop(&d, s, c, "fw.csv", false);
            let o = run_in(
                &d,
                &[
                    "run",
                    "--scenario",
                    s,
                    "--controller",
                    c,
                    "--seed",
                    "7",
                    "--out",
                    "run.csv",
                ],
            );
            assert!(o.status.success(), "{BIN}: {}", text(&o.stderr));
            let run = std::fs::read(d.join("run.csv")).unwrap();
            assert!(fw.len() > 100_000, "{s} {c}: a full log");
            assert!(
                fw == run,
                "{s} {c}: the firmware loop's CSV differs from hsmc run's"
            );
        }
    }
}

fn positions(csv: &[u8]) -> Vec<[f64; 3]> {
    let t = String::from_utf8(csv.to_vec()).unwrap();
    t.lines()
        .skip(1)
        .map(|l| {
            let v: Vec<f64> = l
                .split(',')
                .skip(1)
                .take(3)
                .map(|x| x.parse().unwrap())
                .collect();
            [v[0], v[1], v[2]]
        })
        .collect()
}

/// f32 EKF and controller, f64 plant, same seed: the true position stays
/// within 20 µm of the f64 run's at every step of all 15 runs (measured:
/// at most 1.4 µm, AHSMC-EKF, so the bound is 14× that; the measurement
/// noise is 1 mm). What limits f32, by analysis: the
/// covariance. The first update takes P from 1 to ~1e-6 (P0 = I,
/// R = 1e-6) by a cancellation, 1 - 1/(1 + 1e-6), whose f32 rounding
/// (6e-8) is a 6 % error of the result, washed out by the later updates;
/// the thrust-direction terms (products of sines and cosines of small
/// angles) lose only f32's relative 6e-8.
#[test]
fn f32_controller_and_ekf_track_within_20_micrometres_of_f64() {
    let d = dir("flight-f32");
    let mut worst: f64 = 0.0;
    for s in SCENARIOS {
        for c in CONTROLLERS {
            let p64 = positions(&firmware_loop(&d, s, c, "f64.csv", false));
            let p32 = positions(&firmware_loop(&d, s, c, "f32.csv", true));
            assert_eq!(p64.len(), p32.len(), "{s} {c}: same length");
            let m = p64
                .iter()
                .zip(&p32)
                .map(|(a, b)| (0..3).map(|i| (a[i] - b[i]).powi(2)).sum::<f64>().sqrt())
                .fold(0.0, f64::max);
            assert!(m < 2e-5, "{s} {c}: f32 differs from f64 by {m:.3e} m");
            assert!(
                m > 0.0,
                "{s} {c}: the f32 run must differ at all (is it f32?)"
            );
            worst = worst.max(m);
        }
    }
    eprintln!("largest f32/f64 position difference: {worst:.3e} m");
}
