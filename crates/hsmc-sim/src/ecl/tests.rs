use super::compare::{self, compare, parse_ekf2};
use super::stream::parse;
use super::*;

/// A level, north-facing vehicle at rest, in PX4's frames: gravity
/// read as −g on z, the field north and down (inclined 63°), for 3 s.
fn resting_stream() -> String {
    let mut s = String::new();
    for k in 1..=750 {
        let t = k * 4000;
        s += &format!("{t},imu,0,0,-9.80665,0,0,0\n");
        if k % 3 == 0 {
            s += &format!("{t},mag,0.21,0,0.43\n");
        }
        if k % 25 == 0 {
            s += &format!("{t},baro,400.0\n");
        }
    }
    s
}

#[test]
fn a_level_north_facing_resting_imu_is_level_and_north_in_both_frames() {
    let stream = parse(&resting_stream()).unwrap();
    let out = replay(&stream, &ReplaySettings::default(), 0.0, 0.0);
    let last = out.estimates.last().unwrap();
    for (i, a) in last.euler.iter().enumerate() {
        assert!(a.abs() < 1e-9, "axis {i}: {a} rad");
    }
    assert!(
        last.v.iter().chain(&last.p).all(|x| x.abs() < 1e-9),
        "{last:?}"
    );
    // The same vehicle as EKF2 logs it: the identity quaternion.
    let mut ekf2 = String::from("Timestamp");
    for i in 0..24 {
        ekf2 += &format!(",state[{i}]");
    }
    ekf2 += "\n";
    for k in 1..=29 {
        ekf2 += &format!("{},1,0,0,0{}\n", k * 100_000, ",0".repeat(20));
    }
    let rows = parse_ekf2(&ekf2).unwrap();
    assert!(rows.iter().all(|r| r.est.euler == [0.0; 3]));
}

/// A resting vehicle whose fixes jump 1e-5° north (1.11 m) at 14 s.
fn jumping_fix_stream() -> String {
    let mut s = String::new();
    for k in 1..=5000 {
        let t = k * 4000;
        s += &format!("{t},imu,0,0,-9.80665,0,0,0\n");
        if k % 3 == 0 {
            s += &format!("{t},mag,0.21,0,0.43\n");
        }
        if k % 50 == 0 {
            let lat = if t >= 14_000_000 {
                473_977_608
            } else {
                473_977_508
            };
            s += &format!("{t},gps,488099,85456074,{lat},0,0,0\n");
        }
    }
    s
}

fn at(out: &Replayed, t: f64) -> Estimate {
    *out.estimates.iter().rev().find(|e| e.t <= t).unwrap()
}

#[test]
fn fixes_are_fused_after_their_health_time_as_metres_north() {
    let stream = parse(&jumping_fix_stream()).unwrap();
    let s = ReplaySettings::default();
    let out = replay(&stream, &s, 0.0, 0.0);
    // The first fix (0.2 s) is the origin; fusion starts 10 s later.
    assert_eq!(out.gps_from, Some(10.2));
    let o = out.origin.unwrap();
    assert!(
        (o[0] - 47.3977508).abs() < 1e-9 && (o[1] - 8.5456074).abs() < 1e-9,
        "{o:?}"
    );
    let jump = 1e-5f64.to_radians() * stream::EARTH_RADIUS;
    // The line at 14 s is a fix taken 110 ms before: the estimate at the
    // delayed horizon moves at 13.89 s, not at 14 s.
    let before = at(&out, 13.88);
    assert!(
        before.p[0].abs() < 0.02 && before.p[1].abs() < 0.02,
        "{before:?}"
    );
    let taken = at(&out, 13.95);
    assert!(
        taken.p[0] > 0.05,
        "{taken:?}: not fused at the time it was taken"
    );
    // North, not east.
    let after = at(&out, 19.9);
    assert!(
        (after.p[0] - jump).abs() < 0.15 * jump,
        "{after:?} against {jump}"
    );
    assert!(after.p[1].abs() < 0.02, "{after:?}");
    // Read as EKF2's sensor simulator reads it, the same jump is a step
    // in longitude: east.
    let swapped = ReplaySettings {
        gps_columns: GpsColumns::AltLatLon,
        ..s.clone()
    };
    let out = replay(&stream, &swapped, 0.0, 0.0);
    let e = at(&out, 19.9);
    assert!(e.p[0].abs() < 0.02 && e.p[1] > 0.5 * jump, "{e:?}");
    // With a longer health time nothing is fused by then.
    let late = ReplaySettings {
        gps_health_time: 30.0,
        ..s
    };
    let out = replay(&stream, &late, 0.0, 0.0);
    assert_eq!(out.gps_from, None);
    assert!(at(&out, 19.9).p[0].abs() < 0.02);
}

/// EKF2 rows at rest whose height jumps 100 m at 3 s (a reset), against
/// our estimate at rest at the origin.
#[test]
fn resets_bound_the_comparison_and_the_height_origin_is_removed() {
    let mut text = String::from("Timestamp");
    for i in 0..24 {
        text += &format!(",state[{i}]");
    }
    text += "\n";
    for k in 1..=100 {
        let pd = if k >= 30 { -100.0 } else { 0.0 };
        text += &format!(
            "{},1,0,0,0,0,0,0,0,0,{pd},0,0,0,0,0,0,0.2,0.01,0.4{}\n",
            k * 100_000,
            ",0".repeat(5)
        );
    }
    let rows = parse_ekf2(&text).unwrap();
    assert_eq!(compare::resets(&rows), vec![3.0]);
    let dec = compare::declination_deg(&rows).unwrap();
    assert!((dec - 0.01f64.atan2(0.2).to_degrees()).abs() < 1e-12);
    let ours: Vec<Estimate> = (0..1100)
        .map(|k| Estimate {
            t: k as f64 * 0.01,
            euler: [0.0; 3],
            v: [0.0; 3],
            p: [0.0, 0.0, 0.05],
        })
        .collect();
    let c = compare(&ours, &rows, 1.0).unwrap();
    // From the reset (later than 1 s after the start at 0.1 s).
    assert_eq!(c.from, 3.0);
    assert_eq!(c.pairs.len(), 71);
    assert!(
        (c.height_offset + 100.05).abs() < 1e-9,
        "{}",
        c.height_offset
    );
    assert!(c.height.abs() < 1e-9 && c.horizontal[2] == 0.0 && c.velocity[3] == 0.0);
    // A skip past the reset starts there instead.
    assert_eq!(compare(&ours, &rows, 5.0).unwrap().from, 5.1);
}

#[test]
fn settings_out_of_range_are_refused_by_name() {
    let ok = ReplaySettings::default();
    assert!(ok.validate().is_ok());
    let cases: [(&str, ReplaySettings); 4] = [
        (
            "replay.baro_noise",
            ReplaySettings {
                baro_noise: 0.0,
                ..ok.clone()
            },
        ),
        (
            "replay.gates.velocity",
            ReplaySettings {
                gates: ReplayGates {
                    velocity: f64::NAN,
                    ..ReplayGates::default()
                },
                ..ok.clone()
            },
        ),
        (
            "replay.gps_delay",
            ReplaySettings {
                gps_delay: -0.1,
                ..ok.clone()
            },
        ),
        (
            "replay.declination_deg",
            ReplaySettings {
                declination_deg: Some(400.0),
                ..ok.clone()
            },
        ),
    ];
    for (name, s) in cases {
        let e = s.validate().unwrap_err().to_string();
        assert!(e.contains(name), "{name}: {e}");
    }
}

/// The simulator's sends: the 250 Hz IMU at 200 Hz (the latest line at
/// each 5 ms step), a barometer line sent again every 13 ms until the
/// next, a fix every 200 ms, each stamped when sent; nothing of a sensor
/// before its first line.
#[test]
fn the_sensor_simulator_resamples_and_restamps() {
    let mut text = String::new();
    for k in 1..=250 {
        text += &format!("{},imu,0,0,-9.8,0,0,{}\n", k * 4000, k);
    }
    text += "300000,baro,100.0\n500000,baro,101.0\n52000,gps,1,2,3,0,0,0\n";
    // The GPS line must be in time order: put it where it belongs.
    let mut lines: Vec<&str> = text.lines().collect();
    lines.sort_by_key(|l| l.split(',').next().unwrap().parse::<u64>().unwrap());
    let s = parse(&lines.join("\n")).unwrap();
    let sent = stream::as_simulator_sends(&s);
    let of = |pick: fn(&Sample) -> Option<f64>| -> Vec<(f64, f64)> {
        sent.samples
            .iter()
            .filter_map(|(t, x)| pick(x).map(|v| (*t, v)))
            .collect()
    };
    let imu = of(|x| match x {
        Sample::Imu { gyro, .. } => Some(-gyro[2]),
        _ => None,
    });
    // Every 5 ms, the line stamped before the step: at 5 ms the 4 ms line
    // (k = 1), at 10 ms the 8 ms line (k = 2), at 20 ms the 16 ms line (4).
    assert_eq!(imu[0], (0.005, 1.0));
    assert_eq!(imu[1], (0.010, 2.0));
    assert_eq!(imu[3], (0.020, 4.0));
    assert_eq!(imu.len(), 200);
    let baro = of(|x| match x {
        Sample::Baro { alt } => Some(*alt),
        _ => None,
    });
    // Not before the first line at 300 ms: its period of 12.5 ms is 13 of
    // the simulator's 1 ms steps (a send once 12.5 ms have passed), so
    // the sends are at multiples of 13 ms.
    assert_eq!(baro[0], (0.312, 100.0));
    assert!(
        baro.windows(2)
            .all(|w| (w[1].0 - w[0].0 - 0.013).abs() < 1e-9),
        "{baro:?}"
    );
    assert!(
        baro.iter().all(|(t, v)| (*t < 0.5) == (*v == 100.0)),
        "{baro:?}"
    );
    let gps = of(|x| match x {
        Sample::Gps { alt, .. } => Some(*alt),
        _ => None,
    });
    assert_eq!(
        gps.iter().map(|g| g.0).collect::<Vec<_>>(),
        vec![0.2, 0.4, 0.6, 0.8, 1.0]
    );
}

/// EKF2's interface averages the barometer and magnetometer between the
/// samples it lets through, at most one per interval, stamped at their
/// mean time less half a prediction period.
#[test]
fn samples_closer_than_the_interval_are_averaged() {
    let mut a = Averager::default();
    assert_eq!(
        a.add(0.1, [1.0, 0.0, 0.0], 0.022),
        Some((0.095, [1.0, 0.0, 0.0]))
    );
    assert_eq!(a.add(0.11, [2.0, 0.0, 0.0], 0.022), None);
    assert_eq!(a.add(0.12, [4.0, 0.0, 0.0], 0.022), None);
    let (t, v) = a.add(0.13, [6.0, 0.0, 0.0], 0.022).unwrap();
    assert!(
        (t - 0.115).abs() < 1e-12 && v == [4.0, 0.0, 0.0],
        "{t} {v:?}"
    );
}

#[test]
fn a_fix_is_fused_as_ekf2_fuses_it() {
    let s = ReplaySettings::default();
    let [pos, vel] = gps_aids(&s, 10.0, [1.0, -2.0], [0.5, 0.25, -1.0]);
    // 110 ms late, and half of the 10 ms prediction period.
    assert!((pos.t - 9.885).abs() < 1e-12 && pos.t == vel.t, "{pos:?}");
    assert_eq!(
        pos.aid,
        Aid::Horizontal {
            p: [1.0, -2.0],
            sigma: 0.5
        }
    );
    assert_eq!(
        vel.aid,
        Aid::Velocity {
            v: [0.5, 0.25, -1.0],
            sigma: [0.5, 0.5, 0.75]
        }
    );
}

/// Declination east of north turns the heading east: a vehicle whose nose
/// points at magnetic north, 10° east of true north, has a yaw of +10° in
/// PX4's frames (clockwise about down).
#[test]
fn an_east_declination_is_a_yaw_east() {
    let stream = parse(&resting_stream()).unwrap();
    let out = replay(&stream, &ReplaySettings::default(), 10.0, 0.0);
    let yaw = out.estimates.last().unwrap().euler[2].to_degrees();
    assert!((yaw - 10.0).abs() < 1e-6, "{yaw}");
}

/// A sensor that stops is not sent again for ever: its last line is
/// resent for a second, then no more.
#[test]
fn a_stopped_sensor_is_not_resent_past_a_second() {
    let mut text = String::new();
    for k in 1..=750 {
        text += &format!("{},imu,0,0,-9.8,0,0,0\n", k * 4000);
        if k == 25 {
            text += &format!("{},baro,100.0\n", k * 4000);
        }
    }
    let sent = stream::as_simulator_sends(&parse(&text).unwrap());
    let baro: Vec<f64> = sent
        .samples
        .iter()
        .filter(|(_, x)| matches!(x, Sample::Baro { .. }))
        .map(|(t, _)| *t)
        .collect();
    assert!(
        baro.first().is_some_and(|t| *t > 0.1 && *t < 0.115),
        "{baro:?}"
    );
    assert!(
        baro.last().is_some_and(|t| *t <= 1.1 && *t > 1.08),
        "{baro:?}"
    );
}
