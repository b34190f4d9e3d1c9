//! Figures are written and readable; reproduce passes on the same curves and
//! fails on a shifted one; bad published files are named.

use hsmc_core::controllers::ControllerKind;
use hsmc_core::reference::Scenario;
use hsmc_report::plot::{plot_signal, plot_trajectory_3d, Format, Series};
use hsmc_report::published::PublishedCurves;
use hsmc_report::reproduce::{compare, SPREAD_SEEDS};
use hsmc_report::signals::{by_key, SIGNALS};
use hsmc_sim::runner::{run, RunResult};
use hsmc_sim::user_reference::ReferenceSource;
use hsmc_sim::Config;
use std::path::{Path, PathBuf};

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("hsmc-report-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn runs(seeds: &[u64]) -> Vec<(ControllerKind, Vec<RunResult>)> {
    let cfg = Config::paper();
    let src = ReferenceSource::Scenario(Scenario::Setpoint);
    [ControllerKind::Ahsmc, ControllerKind::Pid]
        .iter()
        .map(|&k| {
            (
                k,
                seeds
                    .iter()
                    .map(|&s| run(&cfg, &src, k, s).unwrap())
                    .collect(),
            )
        })
        .collect()
}

fn png_size(bytes: &[u8]) -> (u32, u32) {
    assert_eq!(&bytes[1..4], b"PNG");
    let be = |o: usize| u32::from_be_bytes([bytes[o], bytes[o + 1], bytes[o + 2], bytes[o + 3]]);
    (be(16), be(20))
}

#[test]
fn every_figure_renders_as_png_and_svg() {
    let d = tmp("fig");
    let rs = runs(&[1]);
    let series = Series::first_of(&rs);
    for sig in &SIGNALS {
        let png = d.join(format!("{}.png", sig.key));
        plot_signal(&png, Format::Png, sig.title, sig, &series, None).unwrap();
        assert_eq!(png_size(&std::fs::read(&png).unwrap()), (1100, 620));
    }
    let svg = d.join("x.svg");
    plot_signal(
        &svg,
        Format::Svg,
        "x",
        by_key("xuav").unwrap(),
        &series,
        None,
    )
    .unwrap();
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.contains("<svg") && text.contains("AHSMC-EKF") && text.contains("t (s)"));
    let p3 = d.join("3d.png");
    plot_trajectory_3d(&p3, Format::Png, "3d", &series).unwrap();
    assert!(std::fs::metadata(&p3).unwrap().len() > 10_000);
}

/// Writes `{dir}/setpoint_{key}.csv` with our seed-1 curves plus `offset`.
fn write_published(
    dir: &std::path::Path,
    rs: &[(ControllerKind, Vec<RunResult>)],
    key: &str,
    offset: f64,
) {
    let sig = by_key(key).unwrap();
    let mut s = String::from("t");
    for (k, _) in rs {
        s.push_str(&format!(",{}", k.label()));
    }
    s.push('\n');
    for i in 0..rs[0].1[0].rows.len() {
        s.push_str(&format!("{:.4}", rs[0].1[0].rows[i].t));
        for (_, r) in rs {
            s.push_str(&format!(",{}", (sig.value)(&r[0].rows[i]) + offset));
        }
        s.push('\n');
    }
    std::fs::write(dir.join(format!("setpoint_{key}.csv")), s).unwrap();
}

#[test]
fn reproduce_passes_on_identical_curves_and_fails_on_a_shift() {
    let rs = runs(&SPREAD_SEEDS);
    let same = tmp("same");
    write_published(&same, &rs, "xuav", 0.0);
    let devs = compare(&same, "setpoint", &rs).unwrap();
    assert_eq!(devs.len(), 2);
    assert!(devs.iter().all(|d| d.pass && d.rms < 1e-9), "{devs:?}");
    let shifted = tmp("shift");
    write_published(&shifted, &rs, "xuav", 0.5);
    let devs = compare(&shifted, "setpoint", &rs).unwrap();
    assert!(
        devs.iter().all(|d| !d.pass && (d.rms - 0.5).abs() < 1e-9),
        "{devs:?}"
    );
}

#[test]
fn bad_published_file_is_named() {
    let d = tmp("bad");
    std::fs::write(d.join("setpoint_xuav.csv"), "t,AHSMC-EKF\n0,1\n0.01,abc\n").unwrap();
    let e = PublishedCurves::load(&d, "setpoint", "xuav")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("setpoint_xuav.csv") && e.contains("line 3"),
        "{e}"
    );
    assert!(PublishedCurves::load(&d, "square", "xuav")
        .unwrap()
        .is_none());
}

/// A run that stops early never passes, however close its first samples are.
#[test]
fn reproduce_fails_a_run_that_stopped_early() {
    let mut rs = runs(&SPREAD_SEEDS);
    let dir = tmp("short");
    write_published(&dir, &rs, "xuav", 0.0);
    for r in &mut rs[0].1 {
        r.rows.truncate(100);
    }
    let devs = compare(&dir, "setpoint", &rs).unwrap();
    let d = devs.iter().find(|d| d.controller == "ahsmc").unwrap();
    assert!(
        !d.pass && d.samples == 100 && d.published_samples == 1501,
        "{d:?}"
    );
}

/// The published scenario-1 curves, in the shared folder beside the checkout.
/// `None` where it is not (the test is then skipped and named).
fn published_dir(test: &str) -> Option<PathBuf> {
    hsmc_sim::shared::published_curves_or_skip(test)
}

fn rms_vs_published(dir: &Path, rows: &[hsmc_sim::LogRow], key: &str, label: &str) -> f64 {
    let p = PublishedCurves::load(dir, "setpoint", key)
        .unwrap()
        .unwrap();
    let col = &p.methods[label];
    let sig = by_key(key).unwrap();
    let n = col.len().min(rows.len());
    let sq: f64 = (0..n)
        .map(|i| ((sig.value)(&rows[i]) - col[i]).powi(2))
        .sum();
    (sq / n as f64).sqrt()
}

fn replayed(dir: &Path, kind: ControllerKind, patch: impl Fn(&mut Config)) -> RunResult {
    use hsmc_report::noise_recovery::recover;
    let cfg = Config::paper();
    let src = ReferenceSource::Scenario(Scenario::Setpoint);
    let noise = recover(dir, &src, &cfg).unwrap().unwrap();
    let mut c = cfg.resolve(kind, "setpoint").unwrap();
    patch(&mut c);
    use hsmc_sim::runner::{run_spec, spec_for, Log};
    run_spec(
        &spec_for(&c, &src, kind)
            .seed(0)
            .noise_replay(Some(&noise.samples)),
        Log::Keep,
    )
}

/// RMS deviation of a replayed run from its published curve; a run that
/// stopped early counts as infinitely far.
fn replay_deviation(dir: &Path, r: &RunResult, key: &str) -> f64 {
    if r.divergence.is_some() {
        return f64::INFINITY;
    }
    rms_vs_published(dir, &r.rows, key, r.controller.label())
}

/// With the published runs' own noise (recovered from the three HSMC
/// models' curves), the paper preset reproduces the published runs far
/// inside the seed-to-seed spread (x: PID 4.5 cm, AHSMC 1.8 mm, IHSMC and
/// CHSMC 4 cm RMS). The PID and SO-SMC curves were not used to recover the
/// noise, so they are independent checks. Measured RMS x, y, z: PID 0.1,
/// 0.1, 0.0 mm; AHSMC 0.8, 1.0, 0.3; IHSMC 1.6, 1.8, 0.2; CHSMC 0.7, 0.9,
/// 0.1; SO-SMC z 0.03 mm, psi 0.1 mrad (its x, y chatter with sign() and
/// drift to 5 mm and 4 cm: not bounded here). The bounds leave 2-5x for
/// the ~1e-5 m that the CSVs' six digits leave in the recovered noise.
#[test]
fn recovered_published_noise_reproduces_the_published_runs() {
    use hsmc_report::noise_recovery::recover;
    let Some(dir) = published_dir("recovered_published_noise_reproduces_the_published_runs") else {
        return;
    };
    let dir = dir.as_path();
    let cfg = Config::paper();
    let src = ReferenceSource::Scenario(Scenario::Setpoint);
    let noise = recover(dir, &src, &cfg).unwrap().unwrap();
    // One per published step but the last, which has no later estimate.
    let published = PublishedCurves::load(dir, "setpoint", "xuav")
        .unwrap()
        .unwrap();
    assert_eq!(noise.samples.len(), published.t.len() - 1);
    assert!(noise.residual < 5e-5, "residual {}", noise.residual);
    for (kind, bound) in [
        (ControllerKind::Pid, 5e-4),
        (ControllerKind::Ahsmc, 3e-3),
        (ControllerKind::Ihsmc, 5e-3),
        (ControllerKind::Chsmc, 3e-3),
    ] {
        let r = replayed(dir, kind, |_| {});
        for key in ["xuav", "yuav", "zuav"] {
            let d = replay_deviation(dir, &r, key);
            assert!(d < bound, "{} {key}: {d}", kind.name());
        }
    }
    let r = replayed(dir, ControllerKind::Sosmc, |_| {});
    assert!(replay_deviation(dir, &r, "zuav") < 1e-3);
    assert!(replay_deviation(dir, &r, "psiuav") < 5e-4);
}

/// The replay tells settings apart that the seed-to-seed spread hides:
/// the PID filter's P0 = 0 (instead of the preset's 1e-3), the filter fed
/// the previous control instead of the same step's, and the SO-SMC with
/// its switching and linear reaching gains the other way round each move
/// the run well past the bounds above.
#[test]
fn replay_rejects_the_alternatives_to_the_preset() {
    let Some(dir) = published_dir("replay_rejects_the_alternatives_to_the_preset") else {
        return;
    };
    let dir = dir.as_path();
    use hsmc_sim::config::FilterInput;
    let pid = replayed(dir, ControllerKind::Pid, |c| c.ekf.p0 = [0.0; 12]);
    assert!(replay_deviation(dir, &pid, "xuav") > 3e-3);
    let pid = replayed(dir, ControllerKind::Pid, |c| {
        c.simulation.filter_input = FilterInput::Previous
    });
    assert!(replay_deviation(dir, &pid, "xuav") > 3e-3);
    let so = replayed(dir, ControllerKind::Sosmc, |c| {
        std::mem::swap(&mut c.controllers.sosmc.eta, &mut c.controllers.sosmc.eps)
    });
    assert!(replay_deviation(dir, &so, "zuav") > 1e-2);
}

/// Per controller and axis, the replayed run's RMS deviation from the
/// published curve stays within 3x of what it measured (the table below,
/// measured 2026-12-13; SO-SMC's x and y chatter
/// with sign() and are the loosest), so a change of any one setting of the paper preset that moves a run by
/// more than its own noise floor fails here (the bounds above are common
/// to all axes and loose by up to 25x).
#[test]
fn replay_deviation_per_controller_and_axis_within_3x_of_measured() {
    let Some(dir) = published_dir("replay_deviation_per_controller_and_axis_within_3x_of_measured")
    else {
        return;
    };
    let dir = dir.as_path();
    let measured: [(ControllerKind, [(&str, f64); 4]); 5] = [
        (
            ControllerKind::Pid,
            [
                ("xuav", 1.152e-04),
                ("yuav", 1.149e-04),
                ("zuav", 2.795e-05),
                ("psiuav", 1.952e-06),
            ],
        ),
        (
            ControllerKind::Ahsmc,
            [
                ("xuav", 8.034e-04),
                ("yuav", 1.022e-03),
                ("zuav", 2.951e-04),
                ("psiuav", 1.568e-06),
            ],
        ),
        (
            ControllerKind::Ihsmc,
            [
                ("xuav", 1.610e-03),
                ("yuav", 1.840e-03),
                ("zuav", 1.876e-04),
                ("psiuav", 2.062e-05),
            ],
        ),
        (
            ControllerKind::Chsmc,
            [
                ("xuav", 7.159e-04),
                ("yuav", 9.108e-04),
                ("zuav", 9.052e-05),
                ("psiuav", 1.707e-05),
            ],
        ),
        (
            ControllerKind::Sosmc,
            [
                ("xuav", 4.756e-03),
                ("yuav", 3.650e-02),
                ("zuav", 2.816e-05),
                ("psiuav", 6.206e-05),
            ],
        ),
    ];
    for (kind, axes) in measured {
        let r = replayed(dir, kind, |_| {});
        for (key, m) in axes {
            let d = replay_deviation(dir, &r, key);
            assert!(d <= 3.0 * m, "{} {key}: {d:.3e} > 3 x {m:.3e}", kind.name());
        }
    }
}
