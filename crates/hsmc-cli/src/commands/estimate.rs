//! `hsmc estimate --ulog FILE`: a real flight's IMU and magnetometer
//! through the IMU EKF, against the autopilot's own attitude estimate.

use crate::args::EstimateArgs;
use crate::exit::usage;
use crate::ulog;
use anyhow::{Context, Result};
use hsmc_core::ins::nav::wrap_pi;
use hsmc_core::rigid_body::{euler_state, RigidState};
use hsmc_sim::replay::{replay, replay_config};

/// Roll, pitch and yaw (rad) of a quaternion (w, x, y, z).
fn euler(q: &[f64; 4]) -> [f64; 3] {
    let e = euler_state(&RigidState::<f64, 4> {
        q: *q,
        ..RigidState::at_rest(Default::default(), 0.0)
    });
    [e[3], e[4], e[5]]
}

/// The project's attitude in PX4's frames (rotated by π about x: roll
/// kept, pitch and yaw negated).
fn to_px4(e: [f64; 3]) -> [f64; 3] {
    [e[0], -e[1], -e[2]]
}

pub(crate) fn cmd_estimate(a: &EstimateArgs) -> Result<u8> {
    if !(a.mag_noise.is_finite() && a.mag_noise > 0.0) {
        return Err(usage(format!(
            "--mag-noise: must be a finite number > 0 (got {})",
            a.mag_noise
        )));
    }
    let log = ulog::read(&a.ulog)?;
    let decl = log.declination_deg.unwrap_or(0.0).to_radians();
    // East-positive about down is negative about up.
    if !(a.accel_bias.is_finite() && a.accel_bias > 0.0) {
        return Err(usage(format!(
            "--accel-bias: must be a finite number > 0 (got {})",
            a.accel_bias
        )));
    }
    let mut cfg = replay_config(-decl, !a.mag_tilt);
    cfg.initial_sigma[4] = a.accel_bias;
    let mag = if a.no_mag { &[][..] } else { &log.mag[..] };
    let out = replay(&log.imu, mag, cfg, a.mag_noise, 1.0);
    let mut rows = Vec::new();
    let mut k = 0;
    for (t, q_px4) in &log.attitude {
        while k + 1 < out.attitude.len() && out.attitude[k + 1].0 <= *t {
            k += 1;
        }
        let Some((tk, q)) = out.attitude.get(k) else {
            break;
        };
        if tk > t {
            continue;
        }
        rows.push((*t, to_px4(euler(q)), euler(q_px4)));
    }
    let t0 = log.imu[0].t;
    if let Some(path) = &a.out {
        let mut w = csv::Writer::from_path(path)
            .with_context(|| format!("--out: cannot write {}", path.display()))?;
        w.write_record([
            "t",
            "roll",
            "pitch",
            "yaw",
            "roll_px4",
            "pitch_px4",
            "yaw_px4",
        ])?;
        for (t, ours, px4) in &rows {
            let mut rec = vec![format!("{:.6}", t - t0)];
            rec.extend(
                ours.iter()
                    .chain(px4)
                    .map(|v| format!("{:.4}", v.to_degrees())),
            );
            w.write_record(&rec)?;
        }
        w.flush()?;
    }
    let rms = |i: usize| {
        let s: f64 = rows
            .iter()
            .map(|(_, o, p)| wrap_pi(o[i] - p[i]).powi(2))
            .sum();
        (s / rows.len().max(1) as f64).sqrt().to_degrees()
    };
    println!(
        "{} IMU samples, {} magnetometer samples, {} PX4 attitudes compared over {:.1} s",
        log.imu.len(),
        mag.len(),
        rows.len(),
        log.imu.last().map_or(0.0, |s| s.t - t0)
    );
    println!(
        "RMS difference from PX4's estimate: roll {:.3}°, pitch {:.3}°, yaw {:.3}°",
        rms(0),
        rms(1),
        rms(2)
    );
    let (bg, ba) = (out.last.bg, out.last.ba);
    println!(
        "biases at the end: gyro [{:.5}, {:.5}, {:.5}] rad/s, accelerometer [{:.4}, {:.4}, {:.4}] m/s² (body x forward, y left, z up)",
        bg.x, bg.y, bg.z, ba.x, ba.y, ba.z
    );
    let st = &out.stats;
    println!(
        "magnetometer: {} fused, {} rejected by the gate; {} IMU samples refused",
        st.fused[hsmc_core::ins::AidKind::Heading as usize],
        st.rejected[hsmc_core::ins::AidKind::Heading as usize],
        st.imu_refused
    );
    Ok(0)
}
