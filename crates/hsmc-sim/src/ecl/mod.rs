//! PX4-ECL's replay flights through the IMU EKF: the sensor stream EKF2's
//! own tests replay ([`stream`]) fused as EKF2 fuses it (IMU, GPS position
//! and velocity at the GPS delay, barometric height, magnetometer heading,
//! the land detector), and the estimate compared with EKF2's output on the
//! same stream ([`compare`]).

pub mod compare;
mod settings;
pub mod stream;

use hsmc_core::ins::filter::ProcessNoise;
use hsmc_core::ins::{Aid, Aiding, Gates, ImuLimits, ImuSample, Ins, InsConfig, InsStats, Nav};
use hsmc_core::nalgebra::Vector3;
pub use settings::{GpsColumns, ReplayFile, ReplayGates, ReplaySettings};
use stream::{about_origin, Sample, Stream};

/// One estimate in PX4's frames: time (s), roll, pitch, yaw (rad, body
/// forward-right-down to north-east-down), velocity and position (north,
/// east, down; position about the first fix).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Estimate {
    pub t: f64,
    pub euler: [f64; 3],
    pub v: [f64; 3],
    pub p: [f64; 3],
}

/// The rotation by π about x that takes the project's frames to PX4's.
fn flip(v: &Vector3<f64>) -> [f64; 3] {
    [v.x, -v.y, -v.z]
}

impl Estimate {
    /// `nav` (the project's frames) at `t`, in PX4's.
    pub fn of(t: f64, nav: &Nav) -> Self {
        Self {
            t,
            euler: crate::replay::px4_euler(&nav.q),
            v: flip(&nav.v),
            p: flip(&nav.p),
        }
    }
}

/// What a replay gives: the state at the estimator's delayed horizon after
/// each of its steps (where EKF2's replay logs its own), its counts, and
/// where the GPS origin is.
pub struct Replayed {
    pub estimates: Vec<Estimate>,
    pub stats: InsStats,
    /// The first fix (latitude, longitude in degrees; altitude m), if any.
    pub origin: Option<[f64; 3]>,
    /// When the first fix was fused (s), if one was.
    pub gps_from: Option<f64>,
    /// The declination fused (degrees east).
    pub declination_deg: f64,
    /// When the estimate stopped being finite (s, its delayed time), if it
    /// did: the replay stops there, the estimates before it kept.
    pub diverged: Option<f64>,
}

/// The estimator settings of a replay: EKF2's library defaults for the
/// IMU noise (`gyro_noise` 0.015 rad/s, `accel_noise` 0.35 m/s²,
/// `gyro_bias_p_noise` 0.001 rad/s², `accel_bias_p_noise` 0.01 m/s³, each
/// per step of its 10 ms prediction, so densities σ·√0.01 s), its initial
/// σ (position `gps_pos_noise`, velocity `gps_vel_noise`, tilt 0.1 rad,
/// `switch_on_gyro_bias` 0.1 rad/s, `switch_on_accel_bias` 0.2 m/s²) and
/// its horizon (the longest delay, the GPS's).
pub fn ins_config(s: &ReplaySettings, declination_deg: f64) -> InsConfig {
    let g = &s.gates;
    InsConfig {
        noise: {
            let [gyro, accel, gyro_bias, accel_bias] =
                s.imu_noise.unwrap_or([1.5e-3, 3.5e-2, 1e-4, 1e-3]);
            ProcessNoise {
                gyro,
                accel,
                gyro_bias,
                accel_bias,
            }
        },
        initial_sigma: [s.gps_position_noise, s.gps_velocity_noise, 0.1, 0.1, 0.2],
        gravity: 9.80665,
        horizon: s.gps_delay,
        predict_period: 0.01,
        gates: Gates {
            position: g.position,
            velocity: g.velocity,
            attitude: 5.0,
            height: g.height,
            heading: g.heading,
            // EKF2's gate of its held position (`fake_pos_innov_gate`).
            fake_position: 3.0,
        },
        no_aid_sigma: fake_sigma(s.rest_position_noise),
        no_aid_timeout: NO_FIX_TIMEOUT,
        // East of north is clockwise about down: counter-clockwise about up
        // is its negative.
        declination: -declination_deg.to_radians(),
        mag_heading_only: true,
        // A replay's IMU: its range is not in the stream.
        imu: ImuLimits::NONE,
    }
}

/// EKF2 stamps each averaged sample half a prediction period earlier
/// (`FILTER_UPDATE_PERIOD_MS / 2` of `EKF/estimator_interface.cpp`).
const HALF_PREDICTION: f64 = 0.005;

/// EKF2's interface stage for one sensor: samples averaged until
/// `interval` has passed since the last one it let through, which is then
/// the mean, at the mean time less [`HALF_PREDICTION`].
#[derive(Default)]
struct Averager {
    sum: [f64; 3],
    t_sum: f64,
    n: f64,
    /// When the last sample was let through.
    last: Option<f64>,
}

impl Averager {
    fn add(&mut self, t: f64, v: [f64; 3], interval: f64) -> Option<(f64, [f64; 3])> {
        for i in 0..3 {
            self.sum[i] += v[i];
        }
        self.t_sum += t;
        self.n += 1.0;
        if self.last.is_some_and(|l| t - l <= interval) {
            return None;
        }
        self.last = Some(t);
        let n = core::mem::take(&mut self.n);
        let mean = core::mem::take(&mut self.sum).map(|s| s / n);
        let tm = core::mem::take(&mut self.t_sum) / n;
        Some((tm - HALF_PREDICTION, mean))
    }
}

/// A fix that arrived at `t`, at `p` about the origin, moving at `v`, as
/// EKF2 fuses it: taken `gps_delay` and half a prediction period before
/// `t`, its horizontal position, and its velocity with the vertical axis
/// trusted 1.5 times less (`controlGpsFusion` of `EKF/control.cpp`).
fn gps_aids(s: &ReplaySettings, t: f64, p: [f64; 2], v: [f64; 3]) -> [Aiding; 2] {
    let tm = t - s.gps_delay - HALF_PREDICTION;
    let sv = s.gps_velocity_noise;
    [
        Aiding {
            t: tm,
            aid: Aid::Horizontal {
                p,
                sigma: s.gps_position_noise,
            },
        },
        Aiding {
            t: tm,
            aid: Aid::Velocity {
                v,
                sigma: [sv, sv, 1.5 * sv],
            },
        },
    ]
}

/// How long without a fused fix before the held position is fused (s):
/// longer than the 0.4 s between the slowest receivers' fixes.
const NO_FIX_TIMEOUT: f64 = 1.0;

/// The σ per 10 ms step that fuses as much as EKF2's σ every 0.2 s.
fn fake_sigma(sigma_per_fifth: f64) -> f64 {
    sigma_per_fifth * (0.2f64 / 0.01).sqrt()
}

/// The mean of what `pick` takes of the samples before `until`, if any.
fn mean_before(
    stream: &Stream,
    until: f64,
    pick: impl Fn(&Sample) -> Option<[f64; 3]>,
) -> Option<[f64; 3]> {
    crate::replay::mean3(
        stream
            .samples
            .iter()
            .take_while(|(t, _)| *t <= until)
            .filter_map(|(_, x)| pick(x)),
    )
}

/// Replays `stream` with `settings`, the estimate starting at `start` (s;
/// EKF2's start) or, if later, once `settings.align` s of IMU samples and
/// a magnetometer sample (if the stream has one) have come: levelled on
/// their means, at rest at the origin.
pub fn replay(
    stream: &Stream,
    settings: &ReplaySettings,
    declination_deg: f64,
    start: f64,
) -> Replayed {
    let sent;
    let stream = if settings.as_simulator_sends {
        sent = stream::as_simulator_sends(stream);
        &sent
    } else {
        stream
    };
    let first_imu = stream
        .samples
        .iter()
        .find(|(_, s)| matches!(s, Sample::Imu { .. }))
        .map_or(0.0, |(t, _)| *t);
    let first_mag = stream
        .samples
        .iter()
        .find(|(_, s)| matches!(s, Sample::Mag { .. }))
        .map(|(t, _)| *t);
    let t0 = start
        .max(first_imu + settings.align)
        .max(first_mag.unwrap_or(f64::NEG_INFINITY));
    let accel = mean_before(stream, t0, |s| match s {
        Sample::Imu { accel, .. } => Some(*accel),
        _ => None,
    })
    .unwrap_or([0.0, 0.0, 9.80665]);
    let field = mean_before(stream, t0, |s| match s {
        Sample::Mag { m } => Some(*m),
        _ => None,
    });
    let cfg = ins_config(settings, declination_deg);
    let mut ins: Ins = Ins::aligned(cfg, &accel, field.as_ref(), t0);
    let columns = settings.gps_columns;
    let first_fix = stream.samples.iter().find_map(|(t, s)| match s {
        Sample::Gps { lat, lon, alt, .. } => {
            let (lat, lon) = columns.lat_lon(*lat, *lon);
            Some((*t, [lat, lon, *alt]))
        }
        _ => None,
    });
    // The barometer's reading when the first fix came (or its first):
    // heights are about the first fix.
    let baro0 = first_fix
        .and_then(|(tf, _)| {
            stream.samples.iter().rev().find_map(|(t, s)| match s {
                Sample::Baro { alt } if *t <= tf => Some(*alt),
                _ => None,
            })
        })
        .or_else(|| {
            stream.samples.iter().find_map(|(_, s)| match s {
                Sample::Baro { alt } => Some(*alt),
                _ => None,
            })
        });
    let mut out = Replayed {
        estimates: Vec::new(),
        stats: InsStats::default(),
        origin: first_fix.map(|(_, o)| o),
        gps_from: None,
        declination_deg,
        diverged: None,
    };
    let mut last_delayed = f64::NEG_INFINITY;
    let (mut mag_in, mut baro_in) = (Averager::default(), Averager::default());
    let mut last_fix: Option<f64> = None;
    let mut landed = true;
    for (t, s) in stream.samples.iter().filter(|(t, _)| *t > t0) {
        let (t, s) = (*t, *s);
        match s {
            Sample::Imu { accel, gyro } => {
                // Refusals (a repeated time stamp) are counted in the statistics.
                let _ = ins.push_imu(&ImuSample {
                    t,
                    gyro,
                    accel,
                    clipped: [false; 3],
                });
                let (nav, _, td) = ins.delayed();
                if !nav.is_finite() {
                    out.diverged = Some(td);
                    break;
                }
                if td > last_delayed {
                    last_delayed = td;
                    out.estimates.push(Estimate::of(td, nav));
                }
            }
            Sample::Mag { m } => {
                let Some((tm, m)) = mag_in.add(t, m, settings.obs_interval) else {
                    continue;
                };
                let aid = Aid::Magnetometer {
                    m,
                    sigma: settings.heading_noise,
                };
                let _ = ins.push_aiding(&Aiding { t: tm, aid });
            }
            Sample::Baro { alt } => {
                let Some((tm, [alt, ..])) = baro_in.add(t, [alt, 0.0, 0.0], settings.obs_interval)
                else {
                    continue;
                };
                let z = alt - baro0.unwrap_or(alt);
                let aid = Aid::Height {
                    z,
                    sigma: settings.baro_noise,
                };
                let _ = ins.push_aiding(&Aiding { t: tm, aid });
            }
            Sample::Gps { lat, lon, v, .. } => {
                let Some((tf, o)) = first_fix else { continue };
                if t < tf + settings.gps_health_time
                    || last_fix.is_some_and(|l| t - l <= settings.obs_interval)
                {
                    continue;
                }
                last_fix = Some(t);
                out.gps_from.get_or_insert(t);
                let (lat, lon) = columns.lat_lon(lat, lon);
                let aids = gps_aids(settings, t, about_origin(o[0], o[1], lat, lon), v);
                ins.push_aidings(&aids);
            }
            Sample::Landed(l) if l != landed => {
                landed = l;
                let noise = if l {
                    settings.rest_position_noise
                } else {
                    settings.air_position_noise
                };
                ins.set_no_aid_sigma(fake_sigma(noise));
            }
            Sample::Landed(_) => {}
        }
    }
    out.stats = *ins.stats();
    out
}

#[cfg(test)]
mod tests;
