//! `hsmc estimate --replay FILE [--reference EKF2.csv]`: one of PX4-ECL's
//! replay streams through the IMU EKF, fused as EKF2 fuses it, against
//! EKF2's own output on that stream.

use super::{declare, set_error};
use crate::args::EstimateArgs;
use crate::exit::{usage, EXIT_DIVERGED};
use anyhow::Result;
use hsmc_core::ins::AidKind;
use hsmc_sim::ecl::compare::{self, Comparison, Ekf2Row};
use hsmc_sim::ecl::stream;
use hsmc_sim::ecl::{replay, Estimate, ReplaySettings};
use hsmc_sim::output::OutputSet;
use std::io::Write;
use std::path::Path;

/// The text of the input `path` of `flag`, or a one-line usage error.
fn read_text(flag: &str, path: &Path) -> Result<String> {
    let bad = |why: String| usage(format!("{flag} {}: {why}", path.display()));
    let bytes = hsmc_sim::files::read_capped(path).map_err(|e| bad(format!("cannot read: {e}")))?;
    String::from_utf8(bytes).map_err(|_| bad("not UTF-8 text".into()))
}

fn settings(path: Option<&Path>) -> Result<ReplaySettings> {
    let Some(p) = path else {
        return Ok(ReplaySettings::default());
    };
    ReplaySettings::from_file(p).map_err(|e| usage(format!("--config {e}")))
}

/// The nine values of [`NAMES`] of an estimate: degrees, m/s, m.
fn values(e: &Estimate) -> impl Iterator<Item = String> + '_ {
    let angles = e.euler.iter().map(|a| format!("{:.4}", a.to_degrees()));
    angles.chain(e.v.iter().chain(&e.p).map(|x| format!("{x:.4}")))
}

const NAMES: [&str; 9] = ["roll", "pitch", "yaw", "vn", "ve", "vd", "pn", "pe", "pd"];

/// `--out`: our estimate every 0.1 s, or at each compared time with
/// EKF2's (its height less the origin offset).
fn write_out(w: &mut dyn Write, ours: &[Estimate], c: Option<&Comparison>) -> csv::Result<()> {
    let mut w = csv::Writer::from_writer(w);
    let mut header = vec!["t".to_string()];
    header.extend(NAMES.iter().map(|n| n.to_string()));
    if c.is_some() {
        header.extend(NAMES.iter().map(|n| format!("{n}_ekf2")));
    }
    w.write_record(&header)?;
    match c {
        Some(c) => {
            for p in &c.pairs {
                let mut e = p.ekf2;
                e.p[2] -= c.height_offset;
                let t = std::iter::once(format!("{:.6}", e.t));
                w.write_record(t.chain(values(&p.ours)).chain(values(&e)))?;
            }
        }
        None => {
            let mut next = f64::NEG_INFINITY;
            for e in ours {
                if e.t + 1e-9 >= next {
                    w.write_record(std::iter::once(format!("{:.6}", e.t)).chain(values(e)))?;
                    next = e.t + 0.1;
                }
            }
        }
    }
    w.flush()?;
    Ok(())
}

pub(crate) fn cmd_replay(a: &EstimateArgs) -> Result<u8> {
    let path = a
        .replay
        .as_deref()
        .expect("the argument group requires --ulog or --replay");
    if !(a.skip.is_finite() && a.skip >= 0.0) {
        return Err(usage(format!(
            "--skip: must be a finite number ≥ 0 (got {})",
            a.skip
        )));
    }
    let mut set = OutputSet::new();
    set.input("--replay", path);
    if let Some(r) = &a.reference {
        set.input("--reference", r);
    }
    if let Some(c) = &a.config {
        set.input("--config", c);
    }
    if let Some(p) = &a.out {
        declare(&mut set, &[("--out", p)])?;
    }
    let s = settings(a.config.as_deref())?;
    let text = read_text("--replay", path)?;
    let stream =
        stream::parse(&text).map_err(|e| usage(format!("--replay {}: {e}", path.display())))?;
    let ekf2: Option<Vec<Ekf2Row>> = match &a.reference {
        Some(r) => {
            let text = read_text("--reference", r)?;
            Some(
                compare::parse_ekf2(&text)
                    .map_err(|e| usage(format!("--reference {}: {e}", r.display())))?,
            )
        }
        None => None,
    };
    let bad_ref = |why: String| {
        usage(format!(
            "--reference {}: {why}",
            a.reference.as_deref().unwrap_or(Path::new("")).display()
        ))
    };
    let (start, declination) = match &ekf2 {
        Some(rows) => (
            compare::start(rows)
                .ok_or_else(|| bad_ref("EKF2 never starts: every row is blank".into()))?,
            s.declination_deg
                .or_else(|| compare::declination_deg(rows))
                .unwrap_or(0.0),
        ),
        None => (0.0, s.declination_deg.unwrap_or(0.0)),
    };
    let end = stream.samples.last().map_or(0.0, |(t, _)| *t);
    if start >= end {
        return Err(bad_ref(format!(
            "EKF2 starts at {start} s, after the stream ends ({end} s): nothing to compare"
        )));
    }
    let out = replay(&stream, &s, declination, start);
    if out.estimates.is_empty() {
        return Err(usage(format!(
            "--replay {}: no IMU sample after the {} s of alignment: nothing replayed",
            path.display(),
            s.align
        )));
    }
    let imu_lines = stream.counts()[0] as u64;
    if 2 * out.stats.imu_refused > imu_lines {
        return Err(usage(format!(
            "--replay {}: {} of {imu_lines} IMU samples refused (repeated times or not finite): fewer than half usable",
            path.display(),
            out.stats.imu_refused
        )));
    }
    let c = match &ekf2 {
        Some(rows) => Some(
            compare::compare(&out.estimates, rows, a.skip).ok_or_else(|| {
                bad_ref(format!(
                    "no EKF2 row {} s after its start overlaps the replay: nothing to compare",
                    a.skip
                ))
            })?,
        ),
        None => None,
    };
    if let Some(p) = &a.out {
        set.write(p, |w| {
            write_out(w, &out.estimates, c.as_ref()).map_err(std::io::Error::other)
        })
        .map_err(set_error)?;
    }
    set.commit().map_err(set_error)?;
    let [imu, mag, baro, gps, landed] = stream.counts();
    let span = stream.samples.last().map_or(0.0, |(t, _)| *t);
    out!(
        "{imu} IMU, {mag} magnetometer, {baro} barometer, {gps} GPS and {landed} land-detector samples over {span:.1} s{}",
        if stream.ignored > 0 {
            format!(" ({} of other kinds not fused)", stream.ignored)
        } else {
            String::new()
        }
    );
    match (out.origin, out.gps_from) {
        (Some(o), Some(t)) => out!(
            "origin: the first fix, {:.7}° N {:.7}° E {:.2} m; fixes fused from {t:.2} s, {:.0} ms late; declination {:.2}° E",
            o[0],
            o[1],
            o[2],
            s.gps_delay * 1e3,
            out.declination_deg
        ),
        _ => out!("no GPS fix fused; declination {:.2}° E", out.declination_deg),
    }
    let st = &out.stats;
    let kinds = [
        ("position", AidKind::Position),
        ("velocity", AidKind::Velocity),
        ("height", AidKind::Height),
        ("heading", AidKind::Heading),
    ];
    let counts: Vec<String> = kinds
        .iter()
        .map(|(n, k)| {
            format!(
                "{n} {}/{}",
                st.fused[*k as usize],
                st.fused[*k as usize] + st.rejected[*k as usize]
            )
        })
        .collect();
    out!(
        "fused (components passing the gate / all): {}",
        counts.join(", ")
    );
    if c.is_some() && a.config.is_none() {
        out!(
            "note: EKF2's replay tests read a fix's latitude from its second value and resample the stream; --config configs/replay/ekf2-replay-test.toml fuses it as they did"
        );
    }
    if let Some(c) = &c {
        let resets: Vec<String> = c.resets.iter().map(|t| format!("{t:.2} s")).collect();
        out!(
            "compared with EKF2 at {} of its times from {:.2} s{}; EKF2's height origin (the barometer it started on) is {:.2} m below ours",
            c.pairs.len(),
            c.from,
            if resets.is_empty() {
                String::new()
            } else {
                format!(" (EKF2 reset its states at {})", resets.join(", "))
            },
            -c.height_offset
        );
        out!(
            "RMS difference from EKF2: roll {:.3}°, pitch {:.3}°, yaw {:.3}°; velocity {:.3} m/s (north {:.3}, east {:.3}, down {:.3}); horizontal position {:.3} m; height {:.3} m",
            c.attitude[0],
            c.attitude[1],
            c.attitude[2],
            c.velocity[3],
            c.velocity[0],
            c.velocity[1],
            c.velocity[2],
            c.horizontal[2],
            c.height
        );
    }
    if let Some(t) = out.diverged {
        out!(
            "the estimate stopped being finite at {t:.3} s (an IMU sample beyond any sensor's range?): the replay stopped there; the {} estimates before it are the output",
            out.estimates.len()
        );
        return Ok(EXIT_DIVERGED);
    }
    Ok(0)
}
