//! `hsmc estimate` on the real PX4 log of the shared folder: the IMU EKF's
//! attitude against PX4's own estimate, and its refusals of bad input.

mod common;
use common::*;

/// The three RMS differences (degrees) `hsmc estimate` prints.
fn rms(stdout: &str) -> [f64; 3] {
    let line = stdout
        .lines()
        .find(|l| l.starts_with("RMS difference"))
        .expect("an RMS line");
    let nums: Vec<f64> = line
        .split_whitespace()
        .filter_map(|w| w.trim_end_matches(['°', ',']).parse().ok())
        .collect();
    [nums[0], nums[1], nums[2]]
}

/// Roll and pitch within 0.5° RMS of PX4's estimate over the whole log,
/// the yaw within 3° with the magnetometer; without it the yaw drifts, and
/// estimating the accelerometer bias, which PX4's Q estimator of this log
/// does not, tilts the pitch by that bias over g.
#[test]
fn sample_log_agrees_with_px4() {
    let Some(log) =
        hsmc_sim::shared::shared_or_skip(hsmc_sim::shared::PX4_LOG, "sample_log_agrees_with_px4")
    else {
        return;
    };
    let log = log.to_str().unwrap();
    let d = dir("estimate");
    let out = run_in(&d, &["estimate", "--ulog", log, "--out", "att.csv"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let [roll, pitch, yaw] = rms(&text(&out.stdout));
    assert!(
        roll < 0.5 && pitch < 0.5 && yaw < 3.0,
        "{roll} {pitch} {yaw}"
    );
    let csv = std::fs::read_to_string(d.join("att.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next(),
        Some("t,roll,pitch,yaw,roll_px4,pitch_px4,yaw_px4")
    );
    assert!(lines.count() > 6000, "one row per PX4 attitude sample");
    let no_mag = run_in(&d, &["estimate", "--ulog", log, "--no-mag"]);
    let [.., yaw_free] = rms(&text(&no_mag.stdout));
    assert!(
        yaw_free > 10.0,
        "without the magnetometer the yaw drifts: {yaw_free}"
    );
    let biased = run_in(&d, &["estimate", "--ulog", log, "--accel-bias", "0.2"]);
    let [_, pitch_b, _] = rms(&text(&biased.stdout));
    assert!(
        pitch_b > 2.0 * pitch,
        "the estimated accelerometer bias tilts it: {pitch_b} vs {pitch}"
    );
}

#[test]
fn bad_input_is_refused_with_the_flag_named() {
    let d = dir("estimate-bad");
    let out = run_in(&d, &["estimate", "--ulog", "missing.ulg"]);
    assert_eq!(out.status.code(), Some(2));
    let err = text(&out.stderr);
    assert!(
        err.contains("--ulog") && err.contains("missing.ulg"),
        "{err}"
    );
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    std::fs::write(d.join("not.ulg"), b"not a log at all").unwrap();
    let out = run_in(&d, &["estimate", "--ulog", "not.ulg"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        text(&out.stderr).contains("--ulog"),
        "{}",
        text(&out.stderr)
    );
    let out = run_in(&d, &["estimate", "--ulog", "not.ulg", "--mag-noise", "0"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(text(&out.stderr).contains("--mag-noise"));
}

/// An output onto the log (by name or through a link) is refused before
/// anything is read, and the log stays; a folder is no log.
#[test]
fn the_log_is_never_an_output() {
    let d = dir("estimate-onto-input");
    std::fs::write(d.join("f.ulg"), b"ULog\x01\x12\x35 not really").unwrap();
    #[cfg(unix)]
    std::os::unix::fs::symlink("f.ulg", d.join("l.csv")).unwrap();
    for out in ["f.ulg", "l.csv"] {
        let o = run_in(&d, &["estimate", "--ulog", "f.ulg", "--out", out]);
        assert_eq!(o.status.code(), Some(2), "{out}");
        assert!(
            text(&o.stderr).contains("is the input --ulog"),
            "{}",
            text(&o.stderr)
        );
    }
    assert_eq!(
        std::fs::read(d.join("f.ulg")).unwrap(),
        b"ULog\x01\x12\x35 not really"
    );
    let o = run_in(&d, &["estimate", "--ulog", "."]);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o.stderr).contains("a folder"), "{}", text(&o.stderr));
}

/// A log without PX4 attitudes, or with most of them unusable, is refused
/// (exit 2), never an RMS over nothing; an attitude out of order is left
/// out and counted, not a reason to drop the rest.
#[test]
fn a_log_with_nothing_to_compare_is_refused() {
    let Some(log) = hsmc_sim::shared::shared_or_skip(
        hsmc_sim::shared::PX4_LOG,
        "a_log_with_nothing_to_compare_is_refused",
    ) else {
        return;
    };
    let bytes = std::fs::read(&log).unwrap();
    let d = dir("estimate-nothing");
    // The topic's name in its format and subscription, renamed.
    let renamed = replace_all(&bytes, b"vehicle_attitude", b"vehicle_attitudX");
    std::fs::write(d.join("no_att.ulg"), renamed).unwrap();
    let o = run_in(&d, &["estimate", "--ulog", "no_att.ulg"]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o.stdout));
    let e = text(&o.stderr);
    assert!(
        e.contains("no vehicle_attitude") && e.trim().lines().count() == 1,
        "{e}"
    );
    assert!(!text(&o.stdout).contains("RMS"));
}

fn replace_all(b: &[u8], from: &[u8], to: &[u8]) -> Vec<u8> {
    let mut out = b.to_vec();
    let mut i = 0;
    while i + from.len() <= out.len() {
        if &out[i..i + from.len()] == from {
            out[i..i + from.len()].copy_from_slice(to);
            i += from.len();
        } else {
            i += 1;
        }
    }
    out
}
