//! `hsmc estimate --ulog FILE`: a real flight's IMU and magnetometer
//! through the IMU EKF, against the autopilot's own attitude estimate.

use super::{declare, set_error};
use crate::args::EstimateArgs;
use crate::exit::usage;
use crate::ulog;
use anyhow::Result;
use hsmc_core::quat::wrap_pi;
use hsmc_sim::output::OutputSet;
use hsmc_sim::replay::{euler, px4_euler, replay, replay_config};
use std::io::Write;

/// The attitudes compared: PX4's at its own timestamps against the
/// replay's latest estimate at or before each, and what was left out.
struct Compared {
    rows: Vec<Row>,
    /// PX4 attitudes whose time is not after the previous one's.
    out_of_order: usize,
    /// PX4 attitudes or estimates that are not finite (or a zero quaternion).
    not_finite: usize,
    /// PX4 attitudes before the first estimate.
    before_start: usize,
}

fn finite_quaternion(q: &[f64; 4]) -> bool {
    q.iter().all(|v| v.is_finite()) && q.iter().map(|v| v * v).sum::<f64>() > 0.25
}

fn compare(px4: &[(f64, [f64; 4])], ours: &[(f64, [f64; 4])]) -> Compared {
    let mut c = Compared {
        rows: Vec::new(),
        out_of_order: 0,
        not_finite: 0,
        before_start: 0,
    };
    let mut k = 0;
    let mut last_t = f64::NEG_INFINITY;
    for (i, (t, q_px4)) in px4.iter().enumerate() {
        // A timestamp out of order is skipped, not a reason to stop: one
        // not after the last kept, or after both its successors (one pushed
        // into the future would otherwise hide every later one).
        let after = |j: usize| px4.get(i + j).is_some_and(|n| *t > n.0);
        if !(t.is_finite() && *t > last_t) || (after(1) && after(2)) {
            c.out_of_order += 1;
            continue;
        }
        last_t = *t;
        while k + 1 < ours.len() && ours[k + 1].0 <= *t {
            k += 1;
        }
        let Some((tk, q)) = ours.get(k) else {
            c.before_start += 1;
            continue;
        };
        if tk > t {
            c.before_start += 1;
            continue;
        }
        if !finite_quaternion(q_px4) || !finite_quaternion(q) {
            c.not_finite += 1;
            continue;
        }
        let (o, p) = (px4_euler(q), euler(q_px4));
        if o.iter().chain(&p).any(|v| !v.is_finite()) {
            c.not_finite += 1;
            continue;
        }
        c.rows.push((*t, o, p));
    }
    c
}

type Row = (f64, [f64; 3], [f64; 3]);

/// The CSV of `--out`: times from `t0`, angles in degrees.
fn write_rows(w: &mut dyn Write, rows: &[Row], t0: f64) -> csv::Result<()> {
    let mut w = csv::Writer::from_writer(w);
    w.write_record([
        "t",
        "roll",
        "pitch",
        "yaw",
        "roll_px4",
        "pitch_px4",
        "yaw_px4",
    ])?;
    for (t, ours, px4) in rows {
        let mut rec = vec![format!("{:.6}", t - t0)];
        rec.extend(
            ours.iter()
                .chain(px4)
                .map(|v| format!("{:.4}", v.to_degrees())),
        );
        w.write_record(&rec)?;
    }
    w.flush()?;
    Ok(())
}

pub(crate) fn cmd_estimate(a: &EstimateArgs) -> Result<u8> {
    let Some(ulog_path) = &a.ulog else {
        return super::estimate_replay::cmd_replay(a);
    };
    for (flag, v) in [("--mag-noise", a.mag_noise), ("--accel-bias", a.accel_bias)] {
        if !(v.is_finite() && v > 0.0) {
            return Err(usage(format!(
                "{flag}: must be a finite number > 0 (got {v})"
            )));
        }
    }
    let mut set = OutputSet::new();
    set.input("--ulog", ulog_path);
    if let Some(path) = &a.out {
        declare(&mut set, &[("--out", path)])?;
    }
    let log = ulog::read(ulog_path)?;
    let bad = |why: String| usage(format!("--ulog {}: {why}", ulog_path.display()));
    if log.attitude.is_empty() {
        return Err(bad(
            "no vehicle_attitude samples: there is no PX4 attitude to compare with".into(),
        ));
    }
    let decl = log.declination_deg.unwrap_or(0.0).to_radians();
    // East-positive about down is negative about up.
    let mut cfg = replay_config(-decl, !a.mag_tilt);
    cfg.initial_sigma[4] = a.accel_bias;
    let mag = if a.no_mag { &[][..] } else { &log.mag[..] };
    let out = replay(&log.imu, mag, cfg, a.mag_noise, 1.0);
    let st = &out.stats;
    if 2 * st.imu_refused > log.imu.len() as u64 {
        return Err(bad(format!(
            "{} of {} IMU samples refused (out of order, repeated or not finite): fewer than half usable",
            st.imu_refused,
            log.imu.len()
        )));
    }
    let c = compare(&log.attitude, &out.attitude);
    if 2 * c.rows.len() < log.attitude.len() {
        return Err(bad(format!(
            "{} of {} PX4 attitudes comparable ({} out of order, {} not finite, {} before the first estimate): fewer than half",
            c.rows.len(),
            log.attitude.len(),
            c.out_of_order,
            c.not_finite,
            c.before_start
        )));
    }
    let rows = &c.rows;
    let t0 = log.imu[0].t;
    if let Some(path) = &a.out {
        set.write(path, |w| {
            write_rows(w, rows, t0).map_err(std::io::Error::other)
        })
        .map_err(set_error)?;
    }
    let rms = |i: usize| {
        let s: f64 = rows
            .iter()
            .map(|(_, o, p)| wrap_pi(o[i] - p[i]).powi(2))
            .sum();
        (s / rows.len() as f64).sqrt().to_degrees()
    };
    set.commit().map_err(set_error)?;
    out!(
        "{} IMU samples, {} magnetometer samples, {} PX4 attitudes compared over {:.1} s",
        log.imu.len(),
        mag.len(),
        rows.len(),
        log.imu.last().map_or(0.0, |s| s.t - t0)
    );
    let left_out = c.out_of_order + c.not_finite + c.before_start;
    if left_out > 0 {
        out!(
            "{left_out} PX4 attitudes left out: {} out of order, {} not finite, {} before the first estimate",
            c.out_of_order,
            c.not_finite,
            c.before_start
        );
    }
    out!(
        "RMS difference from PX4's estimate: roll {:.3}°, pitch {:.3}°, yaw {:.3}°",
        rms(0),
        rms(1),
        rms(2)
    );
    let (bg, ba) = (out.last.bg, out.last.ba);
    out!(
        "biases at the end: gyro [{:.5}, {:.5}, {:.5}] rad/s, accelerometer [{:.4}, {:.4}, {:.4}] m/s² (body x forward, y left, z up)",
        bg.x, bg.y, bg.z, ba.x, ba.y, ba.z
    );
    out!(
        "magnetometer: {} fused, {} rejected by the gate; {} IMU samples refused",
        st.fused[hsmc_core::ins::AidKind::Heading as usize],
        st.rejected[hsmc_core::ins::AidKind::Heading as usize],
        st.imu_refused
    );
    Ok(0)
}

#[cfg(test)]
mod tests {
    use super::*;

    const LEVEL: [f64; 4] = [1.0, 0.0, 0.0, 0.0];

    /// One timestamp pushed into the future and one into the past are
    /// each left out and counted; the rest are compared. Non-finite
    /// attitudes never reach the rows.
    #[test]
    fn a_timestamp_out_of_order_costs_only_itself() {
        let ours: Vec<(f64, [f64; 4])> = (0..100).map(|i| (i as f64 * 0.1, LEVEL)).collect();
        let mut px4: Vec<(f64, [f64; 4])> =
            (1..90).map(|i| (i as f64 * 0.1 + 0.05, LEVEL)).collect();
        px4[10].0 = 1e9;
        px4[40].0 = 0.0;
        px4[60].1 = [f64::NAN, 0.0, 0.0, 0.0];
        px4[61].1 = [0.0; 4];
        let c = compare(&px4, &ours);
        assert_eq!((c.out_of_order, c.not_finite, c.before_start), (2, 2, 0));
        assert_eq!(c.rows.len(), 89 - 4);
        assert!(c.rows.windows(2).all(|w| w[0].0 < w[1].0));
        assert!(c
            .rows
            .iter()
            .all(|(_, o, p)| o.iter().chain(p).all(|v| v.abs() < 1e-12)));
    }
}
