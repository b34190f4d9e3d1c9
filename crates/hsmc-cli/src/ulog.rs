//! The topics of a PX4 ULog that the estimator replay reads, converted
//! from PX4's frames (world NED, body FRD) to the project's (world x, y,
//! z up; body x forward, y left, z up): a rotation by π about x, which
//! negates y and z of every vector and keeps roll while negating pitch
//! and yaw.

use anyhow::{bail, Context, Result};
use hsmc_core::ins::ImuSample;
use hsmc_sim::replay::MagSample;
use std::fs::File;
use std::io::BufReader;
use std::path::Path;
use yule_log::builder::ULogParserBuilder;
use yule_log::model::inst::{FieldValue, Format};
use yule_log::model::msg::UlogMessage;

/// What the replay needs of a log.
pub(crate) struct UlogFlight {
    pub(crate) imu: Vec<ImuSample>,
    pub(crate) mag: Vec<MagSample>,
    /// PX4's own attitude estimate (w, x, y, z), in PX4's frames.
    pub(crate) attitude: Vec<(f64, [f64; 4])>,
    /// `ATT_MAG_DECL` or `EKF2_MAG_DECL` (degrees, east positive), if set.
    pub(crate) declination_deg: Option<f64>,
}

/// NED/FRD to the project's frames.
fn frd(v: [f64; 3]) -> [f64; 3] {
    [v[0], -v[1], -v[2]]
}

fn array3(f: &Format, name: &str) -> Option<[f64; 3]> {
    f.fields
        .iter()
        .find(|x| &*x.name == name)
        .and_then(|x| match &x.value {
            FieldValue::ArrayF32(v) if v.len() >= 3 => {
                Some([v[0] as f64, v[1] as f64, v[2] as f64])
            }
            _ => None,
        })
}

fn array4(f: &Format, name: &str) -> Option<[f64; 4]> {
    f.fields
        .iter()
        .find(|x| &*x.name == name)
        .and_then(|x| match &x.value {
            FieldValue::ArrayF32(v) if v.len() >= 4 => {
                Some([v[0] as f64, v[1] as f64, v[2] as f64, v[3] as f64])
            }
            _ => None,
        })
}

fn int(f: &Format, name: &str) -> Option<i64> {
    f.fields
        .iter()
        .find(|x| &*x.name == name)
        .and_then(|x| match x.value {
            FieldValue::ScalarU8(v) => Some(v as i64),
            FieldValue::ScalarI32(v) => Some(v as i64),
            FieldValue::ScalarU64(v) => Some(v as i64),
            _ => None,
        })
}

/// Reads `sensor_combined` (gyro, accelerometer, magnetometer) and
/// `vehicle_attitude` of the ULog at `path`; times in seconds from the
/// log's clock.
pub(crate) fn read(path: &Path) -> Result<UlogFlight> {
    let file =
        File::open(path).with_context(|| format!("--ulog: cannot open {}", path.display()))?;
    let parser = ULogParserBuilder::new(BufReader::new(file))
        .include_timestamp(true)
        .set_subscription_allow_list(["sensor_combined", "vehicle_attitude"])
        .build()
        .with_context(|| format!("--ulog: {} is not a ULog file", path.display()))?;
    let mut out = UlogFlight {
        imu: Vec::new(),
        mag: Vec::new(),
        attitude: Vec::new(),
        declination_deg: None,
    };
    let mut last_mag = None;
    for message in parser {
        let message = message.with_context(|| format!("--ulog: {} is damaged", path.display()))?;
        match message {
            UlogMessage::Parameter(p) => {
                let text = p.to_string();
                for key in ["ATT_MAG_DECL: ", "EKF2_MAG_DECL: "] {
                    if let Some(v) = text.strip_prefix(key) {
                        out.declination_deg = v.trim().parse().ok();
                    }
                }
            }
            UlogMessage::LoggedData(d) => {
                let t = d.timestamp as f64 * 1e-6;
                let f = &d.data;
                match &*f.name {
                    "sensor_combined" => {
                        let (Some(g), Some(a)) =
                            (array3(f, "gyro_rad"), array3(f, "accelerometer_m_s2"))
                        else {
                            bail!("--ulog: sensor_combined has no gyro_rad or accelerometer_m_s2");
                        };
                        out.imu.push(ImuSample {
                            t,
                            gyro: frd(g),
                            accel: frd(a),
                            // Bits 0-2 for x, y, z (FRD's axes are ours
                            // but for their signs); absent in older logs.
                            clipped: {
                                let bits = int(f, "accelerometer_clipping").unwrap_or(0);
                                core::array::from_fn(|i| bits & (1 << i) != 0)
                            },
                        });
                        if let (Some(m), Some(rel)) = (
                            array3(f, "magnetometer_ga"),
                            int(f, "magnetometer_timestamp_relative"),
                        ) {
                            // A new sample only when its own time moves on.
                            let tm = d.timestamp as i64 + rel;
                            if rel != i32::MAX as i64 && last_mag != Some(tm) {
                                last_mag = Some(tm);
                                out.mag.push(MagSample {
                                    t: tm as f64 * 1e-6,
                                    m: frd(m),
                                });
                            }
                        }
                    }
                    "vehicle_attitude" => {
                        if let Some(q) = array4(f, "q") {
                            out.attitude.push((t, q));
                        }
                    }
                    _ => {}
                }
            }
            _ => {}
        }
    }
    if out.imu.len() < 2 {
        bail!("--ulog: {} has no sensor_combined samples", path.display());
    }
    out.mag.sort_by(|a, b| a.t.total_cmp(&b.t));
    Ok(out)
}
