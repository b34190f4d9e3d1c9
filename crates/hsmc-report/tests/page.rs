//! The interactive report's data: what the page would draw is what the
//! runs logged (sample for sample where kept, every extremum kept), the
//! full report holds every view and stays under 10 MB, and bad --from
//! folders are named.

use base64::Engine as _;
use hsmc_core::controllers::ControllerKind;
use hsmc_core::reference::Scenario;
use hsmc_report::page::from_dir::tabs_from_dir;
use hsmc_report::page::{Page, Tab};
use hsmc_sim::output::{write_csv, write_json, RunReport};
use hsmc_sim::runner::run;
use hsmc_sim::user_reference::ReferenceSource;
use hsmc_sim::Config;
use std::path::PathBuf;

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("hsmc-page-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn decode(s: &str) -> Vec<f32> {
    base64::engine::general_purpose::STANDARD
        .decode(s)
        .unwrap()
        .chunks(4)
        .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
        .collect()
}

fn published() -> Option<PathBuf> {
    let d = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/reference/scenario1");
    d.is_dir().then_some(d)
}

/// What `hsmc compare` writes: a CSV log and a JSON summary per run.
fn compare_dir(name: &str, s: Scenario, kinds: &[ControllerKind]) -> PathBuf {
    let d = tmp(name);
    let cfg = Config::default();
    for &k in kinds {
        let r = run(&cfg, &ReferenceSource::Scenario(s), k, 1).unwrap();
        let stem = format!("{}_{}", s.name(), k.name());
        write_csv(&d.join(format!("{stem}.csv")), &r.rows).unwrap();
        write_json(&d.join(format!("{stem}.json")), &RunReport::of(&r)).unwrap();
    }
    d
}

#[test]
fn charts_hold_the_logged_samples_and_every_extremum() {
    let kinds = [
        ControllerKind::Ahsmc,
        ControllerKind::Pid,
        ControllerKind::Sosmc,
    ];
    let d = compare_dir("traj", Scenario::Trajectory, &kinds);
    let (tabs, controllers) = tabs_from_dir(&d, None).unwrap();
    assert_eq!(controllers, ["ahsmc", "pid", "sosmc"]);
    let Tab::Flights { views, .. } = &tabs[0] else {
        panic!("no flights tab")
    };
    assert_eq!(views.len(), 1);
    let v = &views[0];
    assert_eq!(v.charts.len(), 19);
    assert!(v.html.contains("AHSMC-EKF") && v.html.contains("RMSE x (m)"));
    let logs: Vec<csv::StringRecord> = {
        let mut r = csv::Reader::from_path(d.join("trajectory_pid.csv")).unwrap();
        r.records().map(Result::unwrap).collect()
    };
    let header = csv::Reader::from_path(d.join("trajectory_pid.csv"))
        .unwrap()
        .headers()
        .unwrap()
        .clone();
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let mut decimated = 0;
    for ch in &v.charts {
        let t = decode(&ch.t);
        assert_eq!(t.len(), ch.kept);
        assert_eq!(ch.samples, logs.len());
        decimated += usize::from(ch.kept < ch.samples);
        let line = ch
            .lines
            .iter()
            .find(|l| l.controller.as_deref() == Some("pid") && l.role == "run");
        let Some(line) = line else {
            // Only the HSMCs have a top surface and a Lyapunov value.
            assert!(
                ch.column == "s_top" || ch.column == "lyapunov",
                "{}",
                ch.column
            );
            continue;
        };
        let y = decode(&line.y);
        let logged: Vec<f64> = logs
            .iter()
            .map(|r| r[col(&ch.column)].parse().unwrap())
            .collect();
        let times: Vec<f64> = logs.iter().map(|r| r[0].parse().unwrap()).collect();
        // Each kept point is the logged sample of its time.
        let mut k = 0;
        for (ti, yi) in t.iter().zip(&y) {
            while (times[k] as f32) != *ti {
                k += 1;
            }
            assert_eq!(*yi, logged[k] as f32, "{} at t = {ti}", ch.column);
        }
        let max = logged.iter().copied().fold(f64::MIN, f64::max) as f32;
        let min = logged.iter().copied().fold(f64::MAX, f64::min) as f32;
        assert!(y.contains(&max) && y.contains(&min), "{}", ch.column);
    }
    assert!(decimated > 10, "6001 samples are more than a chart shows");
    let path = v.path.as_ref().unwrap();
    assert_eq!(path.lines.len(), 4, "the reference and three runs");
    assert_eq!(path.lines[0].controller, None);
}

#[test]
fn two_folders_of_one_scenario_give_two_views() {
    let d = compare_dir("twice", Scenario::Setpoint, &[ControllerKind::Pid]);
    let mut tabs = Vec::new();
    let mut controllers = Vec::new();
    hsmc_report::page::from_dir::add_dirs(&mut tabs, &mut controllers, &[d.clone(), d], None)
        .unwrap();
    let Tab::Flights { views, .. } = &tabs[0] else {
        panic!("no flights tab")
    };
    let ids: Vec<&str> = views.iter().map(|v| v.id.as_str()).collect();
    assert_eq!(ids, ["setpoint", "setpoint-2"]);
}

#[test]
fn bad_folders_are_named() {
    let d = tmp("empty");
    let e = tabs_from_dir(&d, None).unwrap_err().to_string();
    assert!(
        e.contains("no output of compare") && e.contains("hsmc-page"),
        "{e}"
    );
    std::fs::write(
        d.join("faults_setpoint.csv"),
        "scenario,fault\nsetpoint,wind\n",
    )
    .unwrap();
    let e = tabs_from_dir(&d, None).unwrap_err().to_string();
    assert!(
        e.contains("faults_setpoint.csv") && e.contains("line 2"),
        "{e}"
    );
    let e = tabs_from_dir(&d.join("missing"), None)
        .unwrap_err()
        .to_string();
    assert!(e.contains("cannot read --from"), "{e}");
}

/// A faults table, two Monte Carlo CSVs and a tuning run, as the batch
/// commands write them.
fn batch_dir(name: &str) -> PathBuf {
    let d = tmp(name);
    std::fs::write(
        d.join("faults_setpoint.csv"),
        "scenario,fault,severity,controller,seeds,held,degraded,lost,diverged,median_divergence_time,median_rmse,median_rmse_fault_free,median_final_error,median_final_error_fault_free,not_applicable\n\
         setpoint,wind,5 m/s,ahsmc,4,0.25,0.25,0.5,0.0,,8.1,7.9,2.0,0.04,\n\
         setpoint,wind,5 m/s,se3,4,0,0,0,0,,NaN,NaN,NaN,NaN,no attitude loop\n",
    )
    .unwrap();
    // The Monte Carlo CSVs through their writer: 50 AHSMC runs and one
    // diverged PID run.
    let run = |controller: &str, runs, i: usize, rmse_x, diverged, mass| {
        hsmc_sim::montecarlo::RunSummary {
            scenario: "setpoint".into(),
            controller: controller.into(),
            preset: "default".into(),
            base_seed: 1,
            batch_runs: runs,
            perturb: String::new(),
            config: "c".into(),
            index: i,
            seed: i as u64 + 1,
            rmse_x,
            rmse_y: 0.1,
            rmse_z: 0.1,
            rmse_psi: 0.01,
            final_x: 0.0,
            final_y: 0.0,
            final_z: 0.0,
            final_psi: 0.0,
            max_abs_s: None,
            diverged,
            diverged_at: diverged.then_some(2.5),
            mass,
            ixx: 0.00149,
            iyy: 0.00153,
            izz: 0.00532,
            drag_x: 0.00055670,
            drag_y: 0.00055670,
            drag_z: 0.0006354,
        }
    };
    let write = |name: &str, rows: &[hsmc_sim::montecarlo::RunSummary]| {
        let f = std::fs::File::create(d.join(name)).unwrap();
        hsmc_sim::montecarlo::write_csv(f, rows).unwrap();
    };
    let a: Vec<_> = (0..50)
        .map(|i| {
            let mass = 1.9 + (i % 5) as f64 * 0.01;
            run("ahsmc", 50, i, 4.0 + i as f64 * 0.01, false, mass)
        })
        .collect();
    write("a.csv", &a);
    write("b.csv", &[run("pid", 1, 0, 3.0, true, 1.96)]);
    std::fs::write(
        d.join("pid.convergence.csv"),
        "evaluation,cost,best\n1,5.5,5.5\n2,inf,5.5\n3,2.25,2.25\n",
    )
    .unwrap();
    std::fs::write(d.join("pid.toml"), "# tuned\n[per_controller.pid]\n").unwrap();
    d
}

#[test]
fn fault_suites_and_batches_become_their_tabs() {
    let d = batch_dir("batches");
    let (tabs, _) = tabs_from_dir(&d, None).unwrap();
    let json = serde_json::to_value(
        tabs.iter()
            .map(|t| serde_json::to_value(t).unwrap())
            .collect::<Vec<_>>(),
    )
    .unwrap();
    let faults = json
        .as_array()
        .unwrap()
        .iter()
        .find(|t| t["id"] == "faults")
        .unwrap();
    let cells = faults["suites"][0]["cells"].as_array().unwrap();
    assert_eq!(
        (cells[0]["lost"].as_f64(), cells[0]["seeds"].as_u64()),
        (Some(0.5), Some(4))
    );
    assert_eq!(cells[1]["not_applicable"], "no attitude loop");
    let mc = json
        .as_array()
        .unwrap()
        .iter()
        .find(|t| t["id"] == "montecarlo")
        .unwrap();
    let g = &mc["groups"][0];
    assert_eq!(g["runs"]["ahsmc"], serde_json::json!([50, 0]));
    assert_eq!(g["runs"]["pid"], serde_json::json!([1, 1]));
    let h = g["histograms"].as_array().unwrap();
    let rmse = h.iter().find(|h| h["metric"] == "rmse_x (m)").unwrap();
    let total: u64 = rmse["counts"]["ahsmc"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c.as_u64().unwrap())
        .sum();
    assert_eq!(total, 50);
    let tuning = json
        .as_array()
        .unwrap()
        .iter()
        .find(|t| t["id"] == "tuning")
        .unwrap();
    assert_eq!(
        tuning["runs"][0]["cost"],
        serde_json::json!([5.5, null, 2.25])
    );
    assert_eq!(tuning["runs"][0]["toml"], "# tuned\n[per_controller.pid]\n");
    // Shared bins from PID's 3.0 m to AHSMC's 4.49 m: PID's run is in the first.
    assert_eq!(rmse["counts"]["pid"][0], 1);
    assert_eq!(rmse["edges"][0], 3.0);
}

#[test]
fn the_full_report_has_every_view_and_fits_in_ten_megabytes() {
    let published = published();
    let include = [batch_dir("include")];
    let (page, md): (Page, String) =
        hsmc_report::report::build_report(published.as_deref(), 1, &include).unwrap();
    assert!(md.contains("reverted"));
    let ids: Vec<&str> = page.tabs.iter().map(Tab::id).collect();
    assert_eq!(
        ids,
        [
            "flights",
            "faults",
            "tuning",
            "montecarlo",
            "deviations",
            "ablation"
        ]
    );
    let Tab::Flights { views, .. } = &page.tabs[0] else {
        panic!()
    };
    let names: Vec<&str> = views.iter().map(|v| v.id.as_str()).collect();
    assert_eq!(
        names,
        [
            "setpoint-default",
            "setpoint-paper",
            "trajectory-default",
            "trajectory-paper",
            "square-default",
            "square-paper"
        ]
    );
    for v in views {
        assert_eq!(v.charts.len(), 19, "{}", v.id);
        let published_lines = v.charts[0]
            .lines
            .iter()
            .filter(|l| l.role == "published")
            .count();
        let want = if v.id == "setpoint-paper" && published.is_some() {
            5
        } else {
            0
        };
        assert_eq!(published_lines, want, "{}", v.id);
    }
    let labels: Vec<&str> = page.controllers.iter().map(|c| c.label.as_str()).collect();
    // The paper's five, then the fault suite's SE3.
    assert_eq!(
        labels,
        [
            "AHSMC-EKF",
            "IHSMC-EKF",
            "CHSMC-EKF",
            "PID-EKF",
            "SO-SMC-EKF",
            "SE3-EKF"
        ]
    );
    let html = page.render();
    assert!(html.len() < 10_000_000, "{} bytes", html.len());
    assert!(
        !html.contains("src=\"http") && !html.contains("href=\"http"),
        "nothing loads from the network"
    );
    if published.is_some() {
        let Tab::Html { html: dev, .. } = &page.tabs[4] else {
            panic!()
        };
        assert!(
            dev.contains("<th>unit</th>")
                && dev.contains("<td>N</td>")
                && dev.contains("AHSMC-EKF")
        );
        assert!(
            !dev.contains("<td>ahsmc</td>"),
            "labels, not command-line names"
        );
    }
}
