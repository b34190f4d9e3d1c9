//! The leaderboard's files as a user meets them: its tables, the floor and
//! the figure pages, and a smaller batch in the same folder retiring the
//! pages past its last.

mod common;

use common::*;

#[test]
fn leaderboard_writes_its_tables_with_the_floor_and_figure() {
    let d = dir("leaderboard");
    let o = run_in(
        &d,
        &[
            "leaderboard",
            "--runs",
            "2",
            "--scenarios",
            "setpoint",
            "--conditions",
            "nominal,dropout",
            "--out-dir",
            d.to_str().unwrap(),
        ],
    );
    assert!(o.status.success(), "{}", text(&o.stderr));
    let md = std::fs::read_to_string(d.join("leaderboard.md")).unwrap();
    // The terminal has the summary, one ranked table per scenario, and
    // where the document and the figure are; the document the rest.
    let out = String::from_utf8_lossy(&o.stdout);
    let png_path = d.join("leaderboard.png");
    for needle in [
        "Position RMSE (airframe paper, paper plant, paper sensors, paper EKF), seeds 100..101",
        "setpoint — nominal:",
        "| rank | controller (gains) | position RMSE (m) [95 % CI] | diverged | ranks over the 2 conditions: best–worst (median) |",
        &format!("the figure: {}", png_path.display()),
    ] {
        assert!(out.contains(needle), "no '{needle}' in\n{out}");
    }
    // Ten ranked entries and five unranked published-model rows.
    assert_eq!(
        out.lines().filter(|l| l.starts_with("| ")).count(),
        1 + 15,
        "{out}"
    );
    assert!(!out.contains("minimum-time manoeuvre"), "{out}");
    for needle in [
        "physical floor",
        "minimum-time manoeuvre",
        "AHSMC-EKF (tuned)",
        "PID-EKF (published model)",
        "| setpoint | AHSMC-EKF | published | 4.2171 |",
        "dropout",
    ] {
        assert!(md.contains(needle), "no '{needle}' in\n{md}");
    }
    let csv = std::fs::read_to_string(d.join("leaderboard.csv")).unwrap();
    // Header + 2 conditions × 10 entries + 5 published-model cells.
    assert_eq!(csv.lines().count(), 1 + 20 + 5);
    let png = std::fs::read(d.join("leaderboard.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
    // A row of 480-px panels per condition (nominal and dropout), under
    // the title's 40 px: the IHDR's height.
    let height = u32::from_be_bytes([png[20], png[21], png[22], png[23]]);
    assert_eq!(height, 2 * 480 + 40);
    let json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(d.join("leaderboard.json")).unwrap()).unwrap();
    assert_eq!(json.as_array().unwrap().len(), 25);
}

/// A leaderboard with fewer pages than the one before it in the same
/// folder removes the pages past its last: no figure of another batch is
/// left beside its own.
#[test]
fn a_smaller_leaderboard_retires_the_pages_past_its_last() {
    let d = dir("leaderboard_pages");
    let lb = |conditions: &str| {
        let o = run_in(
            &d,
            &[
                "leaderboard",
                "--runs",
                "1",
                "--scenarios",
                "setpoint",
                "--conditions",
                conditions,
                "--out-dir",
                d.to_str().unwrap(),
            ],
        );
        assert!(o.status.success(), "{}", text(&o.stderr));
    };
    // 17 conditions on one scenario: 12 panels, then 5.
    lb("all");
    assert!(d.join("leaderboard.png").exists() && d.join("leaderboard-2.png").exists());
    assert!(!d.join("leaderboard-3.png").exists());
    lb("nominal,wind");
    assert!(d.join("leaderboard.png").exists());
    assert!(
        !d.join("leaderboard-2.png").exists(),
        "the stale page stays"
    );
}
