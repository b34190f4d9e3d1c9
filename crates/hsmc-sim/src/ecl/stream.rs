//! The sensor stream of PX4-ECL's replay tests: one sample a line,
//! `timestamp_us,kind,values...`, as `test/sensor_simulator/createSensorDataFile.py`
//! writes it from a log and `sensor_simulator.cpp` (`loadSensorDataFromFile`)
//! reads it. The values are in PX4's frames (body x forward, y right,
//! z down; world north, east, down); the reader converts them once to the
//! project's (body x forward, y left, z up; world x north, y west, z up),
//! a rotation by π about x in both.

use std::fmt;

/// One sample of the stream, in the project's frames.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Sample {
    /// Specific force (m/s²) and body rate (rad/s): `sensor_combined`'s
    /// rates, not deltas.
    Imu { accel: [f64; 3], gyro: [f64; 3] },
    /// The field in the body frame (gauss).
    Mag { m: [f64; 3] },
    /// Barometric altitude (m above sea level).
    Baro { alt: f64 },
    /// A GPS fix: latitude and longitude (degrees), altitude (m) and the
    /// velocity (m/s, world x north, y west, z up).
    Gps {
        lat: f64,
        lon: f64,
        alt: f64,
        v: [f64; 3],
    },
    /// The land detector: true on the ground.
    Landed(bool),
}

/// A stream read: the samples in time order, times in seconds from the
/// stream's zero, and the lines of kinds hsmc does not fuse.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Stream {
    pub samples: Vec<(f64, Sample)>,
    /// Lines of the format's other kinds (airspeed, range, flow, vio).
    pub ignored: usize,
}

impl Stream {
    /// How many samples of each fused kind: IMU, magnetometer, barometer,
    /// GPS, land detector.
    pub fn counts(&self) -> [usize; 5] {
        let mut n = [0; 5];
        for (_, s) in &self.samples {
            n[s.kind()] += 1;
        }
        n
    }
}

impl Sample {
    /// The sample's kind in the order of [`Stream::counts`] and
    /// [`SIMULATOR_RATES`]: IMU, magnetometer, barometer, GPS, land
    /// detector.
    fn kind(&self) -> usize {
        match self {
            Sample::Imu { .. } => 0,
            Sample::Mag { .. } => 1,
            Sample::Baro { .. } => 2,
            Sample::Gps { .. } => 3,
            Sample::Landed(_) => 4,
        }
    }
}

/// Why a stream is refused: the line (from 1) and what is wrong with it.
#[derive(Clone, Debug, PartialEq)]
pub struct StreamError {
    pub line: usize,
    pub why: String,
}

impl fmt::Display for StreamError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.line == 0 {
            write!(f, "{}", self.why)
        } else {
            write!(f, "line {}: {}", self.line, self.why)
        }
    }
}

impl std::error::Error for StreamError {}

/// The longest time between two lines of one stream (µs).
pub const MAX_GAP_US: u64 = 10_000_000;

/// PX4's frames to the project's: a rotation by π about x.
fn flip(v: [f64; 3]) -> [f64; 3] {
    [v[0], -v[1], -v[2]]
}

/// The kinds of the format hsmc does not fuse, read and counted.
const OTHER_KINDS: [&str; 4] = ["airspeed", "range", "flow", "vio"];

/// How many values each fused kind has on its line.
fn arity(kind: &str) -> Option<usize> {
    Some(match kind {
        "imu" => 6,
        "mag" => 3,
        "baro" => 1,
        "gps" => 6,
        "landed" => 1,
        _ => return None,
    })
}

/// Reads the stream `text`. Refused, naming the line: a time that is not
/// a whole number of microseconds or goes back, an unknown kind, a missing
/// or extra value, a value that is not a finite number, a latitude or
/// longitude off the globe; and a stream without IMU samples.
pub fn parse(text: &str) -> Result<Stream, StreamError> {
    let mut out = Stream::default();
    let mut last_us: Option<u64> = None;
    for (i, raw) in text.lines().enumerate() {
        let line = i + 1;
        let err = |why: String| StreamError { line, why };
        let l = raw.trim();
        if l.is_empty() {
            continue;
        }
        let mut fields = l.split(',').map(str::trim);
        let t = fields.next().unwrap_or_default();
        let us: u64 = t.parse().map_err(|_| {
            err(format!(
                "timestamp {t:?} is not a whole number of microseconds"
            ))
        })?;
        if let Some(prev) = last_us.filter(|p| us < *p) {
            return Err(err(format!(
                "timestamp {us} µs is before the previous line's {prev} µs: the stream must be in time order"
            )));
        }
        if let Some(prev) = last_us.filter(|p| us - *p > MAX_GAP_US) {
            return Err(err(format!(
                "timestamp {us} µs is {:.1} s after the previous line's: a gap of more than {} s is not one flight's stream",
                (us - prev) as f64 / 1e6,
                MAX_GAP_US / 1_000_000
            )));
        }
        last_us = Some(us);
        let kind = fields.next().unwrap_or_default();
        // The writer leaves no empty cells, but a trailing comma is harmless.
        let values: Vec<&str> = fields.filter(|f| !f.is_empty()).collect();
        if OTHER_KINDS.contains(&kind) {
            out.ignored += 1;
            continue;
        }
        let Some(n) = arity(kind) else {
            return Err(err(format!(
                "unknown kind {kind:?} (expected imu, mag, baro, gps, landed, or one of {})",
                OTHER_KINDS.join(", ")
            )));
        };
        if values.len() != n {
            return Err(err(format!(
                "{kind} has {} values, expected {n}",
                values.len()
            )));
        }
        let mut v = [0.0; 6];
        for (k, s) in values.iter().enumerate() {
            v[k] = s
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| {
                    err(format!(
                        "{kind} value {} is {s:?}, not a finite number",
                        k + 1
                    ))
                })?;
        }
        let t = us as f64 / 1e6;
        let sample = match kind {
            "imu" => Sample::Imu {
                accel: flip([v[0], v[1], v[2]]),
                gyro: flip([v[3], v[4], v[5]]),
            },
            "mag" => Sample::Mag {
                m: flip([v[0], v[1], v[2]]),
            },
            "baro" => Sample::Baro { alt: v[0] },
            "gps" => {
                // createSensorDataFile.py writes vehicle_gps_position's alt
                // (mm), lon and lat (1e-7 degrees), then vel_n, vel_e, vel_d.
                let (alt, lon, lat) = (v[0] * 1e-3, v[1] * 1e-7, v[2] * 1e-7);
                if lat.abs() > 90.0 || lon.abs() > 180.0 {
                    return Err(err(format!(
                        "gps latitude {lat}° or longitude {lon}° is off the globe"
                    )));
                }
                Sample::Gps {
                    lat,
                    lon,
                    alt,
                    v: flip([v[3], v[4], v[5]]),
                }
            }
            _ => Sample::Landed(v[0] != 0.0),
        };
        out.samples.push((t, sample));
    }
    if !out
        .samples
        .iter()
        .any(|(_, s)| matches!(s, Sample::Imu { .. }))
    {
        return Err(StreamError {
            line: 0,
            why: "no imu lines: there is nothing to replay".into(),
        });
    }
    Ok(out)
}

/// The rates (Hz) at which EKF2's sensor simulator hands each sensor to
/// the filter (`setSensorRateToDefault` of `sensor_simulator.cpp`): IMU,
/// magnetometer, barometer, GPS.
pub const SIMULATOR_RATES: [u64; 4] = [200, 80, 80, 5];

/// How old a sensor's latest line may be and still be sent again (µs):
/// longer than the slowest receiver's 0.4 s between fixes.
pub const STALE_US: u64 = 1_000_000;

/// The stream as EKF2's replay tests hand it to EKF2
/// (`runReplayMicroseconds` of `sensor_simulator.cpp`): time advances in
/// 1 ms steps; at each, every line stamped before it is applied, then each
/// sensor whose period ([`SIMULATOR_RATES`]) has passed since it last sent
/// sends its latest line, stamped with the step's time. So the 250 Hz IMU
/// reaches EKF2 at 200 Hz, each barometer line is sent again until the
/// next, each fix twice at 5 Hz, and every sample up to a period later
/// than it was read. One departure: before a sensor's first line the
/// simulator sends its placeholder (a barometer at 122.2 m, a field of
/// (0.2, 0, 0.4) gauss); here a sensor sends nothing until its first line,
/// and nothing once its latest line is older than [`STALE_US`] (the simulator
/// repeats it for as long as the stream lasts).
pub fn as_simulator_sends(s: &Stream) -> Stream {
    let periods = SIMULATOR_RATES.map(|r| 1_000_000 / r);
    let mut latest: [Option<(u64, Sample)>; 4] = [None; 4];
    let mut last_sent = [0u64; 4];
    let mut out = Stream {
        samples: Vec::with_capacity(s.samples.len()),
        ignored: s.ignored,
    };
    let end_us = s
        .samples
        .last()
        .map_or(0, |(t, _)| (t * 1e6).round() as u64);
    let mut next = 0;
    let mut now = 0u64;
    while now <= end_us + 1000 {
        let t_now = now as f64 / 1e6;
        // Lines stamped before this step (the simulator's `<`).
        while next < s.samples.len() && (s.samples[next].0 * 1e6).round() < now as f64 {
            let (t, x) = s.samples[next];
            // The land detector is applied at once, never resent.
            match latest.get_mut(x.kind()) {
                Some(slot) => *slot = Some(((t * 1e6).round() as u64, x)),
                None => out.samples.push((t_now, x)),
            }
            next += 1;
        }
        for k in 0..4 {
            if now >= last_sent[k] && now - last_sent[k] >= periods[k] {
                last_sent[k] = now;
                if let Some((_, x)) = latest[k].filter(|(t, _)| now - t <= STALE_US) {
                    out.samples.push((t_now, x));
                }
            }
        }
        now += 1000;
    }
    out
}

/// EKF2's radius of the Earth (m), `CONSTANTS_RADIUS_OF_EARTH` of PX4's
/// `geo.h`, with which it projects a fix about its origin.
pub const EARTH_RADIUS: f64 = 6_371_000.0;

/// The fix (`lat`, `lon` in degrees) about the origin (`lat0`, `lon0`),
/// projected as EKF2 projects it (`map_projection_project` of PX4's
/// `geo.cpp`: azimuthal equidistant about the origin), in metres north and
/// west (the project's world x and y).
pub fn about_origin(lat0: f64, lon0: f64, lat: f64, lon: f64) -> [f64; 2] {
    let (p0, p) = (lat0.to_radians(), lat.to_radians());
    let dl = (lon - lon0).to_radians();
    let (s0, c0) = p0.sin_cos();
    let (s, c) = p.sin_cos();
    let cos_d = (s0 * s + c0 * c * dl.cos()).clamp(-1.0, 1.0);
    let d = cos_d.acos();
    let k = if d > 0.0 { d / d.sin() } else { 1.0 };
    let north = k * (c0 * s - s0 * c * dl.cos()) * EARTH_RADIUS;
    let east = k * c * dl.sin() * EARTH_RADIUS;
    [north, -east]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_level_north_facing_resting_imu_reads_gravity_up_in_the_project_frame() {
        // PX4's accelerometer at rest reads −g along its z (down).
        let s = parse("4000,imu,0,0,-9.80665,0,0,0\n8000,mag,0.2,0,0.4\n").unwrap();
        assert_eq!(
            s.samples[0],
            (
                0.004,
                Sample::Imu {
                    accel: [0.0, 0.0, 9.80665],
                    gyro: [0.0, 0.0, 0.0]
                }
            )
        );
        // North and down in PX4's body frame: north and down (−z up) here.
        assert_eq!(
            s.samples[1].1,
            Sample::Mag {
                m: [0.2, 0.0, -0.4]
            }
        );
    }

    #[test]
    fn gps_fields_are_altitude_longitude_latitude_and_ned_velocity() {
        let s = parse(
            "0,imu,0,0,-9.8,0,0,0\n52000,gps,488099.0,85456074.0,473977508.0,1.5,-0.5,0.25\n",
        )
        .unwrap();
        let Sample::Gps { lat, lon, alt, v } = s.samples[1].1 else {
            panic!("{:?}", s.samples[1]);
        };
        assert!((lat - 47.3977508).abs() < 1e-12 && (lon - 8.5456074).abs() < 1e-12);
        assert!((alt - 488.099).abs() < 1e-9);
        // North, east, down to north, west, up.
        assert_eq!(v, [1.5, 0.5, -0.25]);
    }

    #[test]
    fn the_projection_is_metres_north_and_west() {
        let (lat0, lon0) = (47.3977508, 8.5456074);
        // 1e-4 degrees of latitude is 11.12 m north at any longitude.
        let [n, w] = about_origin(lat0, lon0, lat0 + 1e-4, lon0);
        assert!(
            (n - 1e-4f64.to_radians() * EARTH_RADIUS).abs() < 1e-3,
            "{n}"
        );
        assert!(w.abs() < 1e-6);
        // 1e-4 degrees of longitude east is cos(lat) as far, to the west's minus.
        let [n, w] = about_origin(lat0, lon0, lat0, lon0 + 1e-4);
        let east = 1e-4f64.to_radians() * EARTH_RADIUS * lat0.to_radians().cos();
        assert!((w + east).abs() < 1e-3, "{w} against −{east}");
        assert!(n.abs() < 1e-3);
        assert_eq!(about_origin(lat0, lon0, lat0, lon0), [0.0, 0.0]);
    }

    #[test]
    fn a_bad_stream_is_refused_naming_its_line() {
        let imu = "0,imu,0,0,-9.8,0,0,0\n";
        let cases = [
            (
                "8000,imu,0,0,-9.8,0,0,0\n4000,imu,0,0,-9.8,0,0,0\n",
                2,
                "before the previous",
            ),
            ("x,imu,0,0,-9.8,0,0,0\n", 1, "microseconds"),
            ("-5,imu,0,0,-9.8,0,0,0\n", 1, "microseconds"),
            ("0,imu,0,0,NaN,0,0,0\n", 1, "not a finite number"),
            ("0,imu,0,0,inf,0,0,0\n", 1, "not a finite number"),
            ("0,imu,0,0,-9.8,0,0\n", 1, "expected 6"),
            ("0,sonar,1\n", 1, "unknown kind"),
            ("0,baro,1,2\n", 1, "expected 1"),
            ("0,gps,0,1e10,1e10,0,0,0\n", 1, "off the globe"),
            ("0,mag,0.2,0,0.4\n", 0, "no imu lines"),
            (
                "0,imu,0,0,-9.8,0,0,0\n10000001,imu,0,0,-9.8,0,0,0\n",
                2,
                "gap of more than 10 s",
            ),
            (
                "0,imu,0,0,-9.8,0,0,0\n18446744073709551615,imu,0,0,-9.8,0,0,0\n",
                2,
                "gap",
            ),
            ("", 0, "no imu lines"),
        ];
        for (text, line, why) in cases {
            let e = parse(text).unwrap_err();
            assert_eq!(e.line, line, "{text:?}: {e}");
            assert!(e.to_string().contains(why), "{text:?}: {e}");
        }
        // The format's other kinds are read and counted, not fused.
        let s = parse(&format!("{imu}10,flow,1,2,3,4,5,6\n20,airspeed,1,2\n")).unwrap();
        assert_eq!((s.samples.len(), s.ignored), (1, 2));
        assert_eq!(s.counts(), [1, 0, 0, 0, 0]);
    }
}
