//! The rows of the standard fault suite (`hsmc faults`): each fault alone
//! at a stated severity, as configuration settings, so that `hsmc run
//! --fault`, `hsmc config --print --fault` and Python's `faults=` fly the
//! same rows the suite does. The suite's runner and its classification are
//! in hsmc-studies.

use crate::config::Config;
use crate::faults::{Fault, FaultConfig};
use crate::perturb::Perturbation;
use crate::sensors::{AidingKind, SensorSuite};
use hsmc_core::ekf::MeasurementModel;
use std::borrow::Cow;

mod scale;
pub use scale::{standard_suite_on, VehicleScale, MOTOR_LAG_MULTIPLE, PAPER_MOTOR_LAG};
use scale::{PAPER_TORQUE_3X_BOUND, PAPER_TORQUE_IN_BOUND};

/// Linear drag (N·s/m, all axes) of the airframe the wind rows fly on the
/// paper's vehicle. The paper's 5.6e-4 N·s/m turns a 10 m/s wind into
/// 5.6 mN (0.03 % of the hover thrust), which no controller notices;
/// 0.3 N·s/m is the order of the rotor drag of a 2 kg multirotor. The
/// controller and the EKF keep the paper's drag (a model mismatch that the
/// fault-free baseline of these rows shares, so the rows measure the wind
/// alone). Another vehicle without aerodynamics of its own gets the same
/// share of its weight per m/s ([`VehicleScale`]).
pub const AIRFRAME_DRAG: f64 = 0.3;

/// One row of the suite.
#[derive(Clone, Debug)]
pub struct SuiteEntry {
    pub name: &'static str,
    /// The severity in words (docs/robustness.md shows it), on the vehicle
    /// the row was sized for.
    pub severity: Cow<'static, str>,
    pub faults: Vec<FaultConfig>,
    /// Plant mass/inertia/drag perturbation (the model-mismatch row).
    pub perturb: Option<Perturbation>,
    /// The airframe's drag instead of the paper's (wind rows); the
    /// fault-free baseline flies it too.
    pub airframe_drag: Option<f64>,
    /// Measurement model instead of the configured one (the fault-free
    /// baseline keeps the configured one).
    pub measurement: Option<MeasurementModel>,
    /// Innovation gate probability instead of the configured one.
    pub gate_probability: Option<f64>,
    /// Constant body torque (N·m) on the plant from the start: a matched
    /// disturbance.
    pub torque: Option<[f64; 3]>,
}

impl SuiteEntry {
    fn new(name: &'static str, severity: &'static str, faults: Vec<FaultConfig>) -> Self {
        Self {
            name,
            severity: Cow::Borrowed(severity),
            faults,
            perturb: None,
            airframe_drag: None,
            measurement: None,
            gate_probability: None,
            torque: None,
        }
    }

    /// The configuration of this row and of its fault-free baseline: every
    /// setting of the row is a configuration key (the airframe's drag is
    /// `plant.drag`), so `hsmc run --config` flies it; only the mismatch
    /// row's per-seed plant also needs `--perturb` ([`Self::plant`]).
    pub fn configs(&self, base: &Config) -> (Config, Config) {
        let mut nominal = base.clone();
        if let Some(d) = self.airframe_drag {
            nominal.plant.drag = Some([d; 3]);
        }
        let mut faulty = nominal.clone();
        if let Some(m) = self.measurement {
            faulty.ekf.measurement = m;
        }
        faulty.faults.extend(self.faults.iter().cloned());
        if let Some(g) = self.gate_probability {
            faulty.ekf.gate_probability = g;
        }
        if let Some(t) = self.torque {
            for i in 0..3 {
                faulty.noise.torque_bias[i] += t[i];
            }
        }
        (faulty, nominal)
    }

    /// The perturbed plant of seed `seed` on the mismatch row's faulty runs
    /// (`cfg` from [`Self::configs`]); otherwise None: the plant is
    /// `cfg.plant_vehicle()`.
    pub fn plant(
        &self,
        cfg: &Config,
        seed: u64,
        faulty: bool,
    ) -> Option<hsmc_core::params::VehicleParams> {
        match &self.perturb {
            Some(pert) if faulty => Some(pert.plant(&cfg.plant_vehicle(), seed)),
            _ => None,
        }
    }
}

/// The standard suite (docs/robustness.md lists it with its severities).
pub fn standard_suite() -> Vec<SuiteEntry> {
    let fault = FaultConfig::new;
    let pos = || Some(vec!["x".to_string(), "y".to_string(), "z".to_string()]);
    // The two outlier rows differ in the gate alone.
    let outliers = || {
        vec![fault(
            Fault::Outliers {
                fraction: 0.05,
                sigma: 100.0,
                channels: None,
            },
            0.0,
            0.0,
        )]
    };
    let mut v = vec![
        SuiteEntry::new(
            "wind",
            "5 m/s along x from t = 2 s",
            vec![fault(
                Fault::Wind {
                    velocity: [5.0, 0.0, 0.0],
                },
                2.0,
                0.0,
            )],
        ),
        SuiteEntry::new(
            "gust",
            "1-cosine gust, peak (8, 4, 0) m/s, 3-7 s",
            vec![fault(
                Fault::Gust {
                    velocity: [8.0, 4.0, 0.0],
                },
                3.0,
                4.0,
            )],
        ),
        SuiteEntry::new(
            "turbulence",
            "Dryden, moderate (W20 = 15.4 m/s), h = 10 m, V = 5 m/s",
            vec![fault(
                Fault::Turbulence {
                    wind_speed_20ft: 15.4,
                    altitude: Some(10.0),
                    airspeed: Some(5.0),
                },
                0.0,
                0.0,
            )],
        ),
        SuiteEntry::new(
            "dropout",
            "no measurement for 1 s from t = 5 s",
            vec![fault(Fault::Dropout { channels: None }, 5.0, 1.0)],
        ),
        SuiteEntry::new(
            "outliers",
            "5 % of samples, 100 σ on every channel, gate off",
            outliers(),
        ),
        SuiteEntry::new(
            "outliers_gated",
            "as outliers, chi-square gate p = 0.9999 (the default)",
            outliers(),
        ),
        SuiteEntry::new(
            "bias",
            "z measured 0.2 m high from t = 2 s",
            vec![fault(
                Fault::Bias {
                    value: 0.2,
                    channels: vec!["z".into()],
                },
                2.0,
                0.0,
            )],
        ),
        SuiteEntry::new(
            "drift",
            "x drifts 0.02 m/s from t = 2 s",
            vec![fault(
                Fault::Drift {
                    value: 0.02,
                    channels: vec!["x".into()],
                },
                2.0,
                0.0,
            )],
        ),
        SuiteEntry::new(
            "slow_position",
            "x, y, z at 20 Hz (control at 100 Hz)",
            vec![fault(
                Fault::Rate {
                    rate_hz: 20.0,
                    channels: pos(),
                },
                0.0,
                0.0,
            )],
        ),
        SuiteEntry::new(
            "pose_only",
            "pose measurement (x, y, z, phi, theta, psi)",
            vec![],
        ),
        SuiteEntry::new(
            "torque_in_bound",
            "roll torque 0.3 mN·m (half the PD-SMC bound I_xx k_phi = 0.6 mN·m)",
            vec![],
        ),
        SuiteEntry::new(
            "torque_3x_bound",
            "roll torque 1.8 mN·m (3 × the PD-SMC bound)",
            vec![],
        ),
        SuiteEntry::new(
            "rotor_loss_1",
            "rotor 1 loses 1 % of its thrust from t = 5 s (12 mN·m of pitch torque)",
            vec![fault(
                Fault::RotorLoss {
                    rotor: 1,
                    loss: 0.01,
                },
                5.0,
                0.0,
            )],
        ),
        SuiteEntry::new(
            "rotor_loss_10",
            "rotor 1 loses 10 % of its thrust from t = 5 s",
            vec![fault(
                Fault::RotorLoss {
                    rotor: 1,
                    loss: 0.1,
                },
                5.0,
                0.0,
            )],
        ),
        SuiteEntry::new(
            "motor_lag",
            "rotor speeds lag with tau = 50 ms",
            vec![fault(
                Fault::MotorLag {
                    tau: PAPER_MOTOR_LAG,
                },
                0.0,
                0.0,
            )],
        ),
        SuiteEntry::new(
            "mismatch",
            "plant mass, inertia, drag each U(±30 %)",
            vec![],
        ),
    ];
    for e in &mut v {
        match e.name {
            "wind" | "gust" | "turbulence" => e.airframe_drag = Some(AIRFRAME_DRAG),
            "outliers" => e.gate_probability = Some(0.0),
            "torque_in_bound" => e.torque = Some([PAPER_TORQUE_IN_BOUND, 0.0, 0.0]),
            "torque_3x_bound" => e.torque = Some([PAPER_TORQUE_3X_BOUND, 0.0, 0.0]),
            "outliers_gated" => e.gate_probability = Some(0.9999),
            "pose_only" => e.measurement = Some(MeasurementModel::Pose),
            "mismatch" => {
                e.perturb = Some(Perturbation {
                    mass: 0.3,
                    inertia: 0.3,
                    drag: 0.3,
                })
            }
            _ => {}
        }
    }
    v
}

/// The IMU EKF's sensor faults of `suite`, at stated severities: the
/// IMU's, then each of its aiding sensors'.
pub fn onboard_rows(suite: SensorSuite) -> Vec<SuiteEntry> {
    if suite == SensorSuite::Paper {
        return Vec::new();
    }
    let mut v = imu_rows();
    for k in suite.sensors() {
        v.extend(sensor_rows(*k));
    }
    v
}

fn imu_rows() -> Vec<SuiteEntry> {
    let fault = FaultConfig::new;
    vec![
        SuiteEntry::new(
            "gyro_bias",
            "gyro bias step of 0.05 rad/s on every axis from t = 2 s",
            vec![fault(Fault::GyroBias { value: [0.05; 3] }, 2.0, 0.0)],
        ),
        SuiteEntry::new(
            "accel_saturation",
            "accelerometer full scale cut to 1.2 g (11.8 m/s²) from t = 2 s",
            vec![fault(Fault::AccelSaturation { range: 11.8 }, 2.0, 0.0)],
        ),
    ]
}

/// The faults of the aiding sensor `k` (a sensor may have none).
fn sensor_rows(k: AidingKind) -> Vec<SuiteEntry> {
    let fault = FaultConfig::new;
    match k {
        AidingKind::Gps => vec![SuiteEntry::new(
            "gps_glitch",
            "GPS position 10 m off along x for 2 s from t = 5 s",
            vec![fault(
                Fault::GpsGlitch {
                    offset: [10.0, 0.0, 0.0],
                },
                5.0,
                2.0,
            )],
        )],
        AidingKind::Mocap => vec![SuiteEntry::new(
            "mocap_dropout",
            "no motion-capture fix for 1 s from t = 5 s",
            vec![fault(Fault::MocapDropout {}, 5.0, 1.0)],
        )],
        _ => Vec::new(),
    }
}

/// The suite `cfg`'s sensors fly: the standard rows on the paper's
/// measurement; on the IMU EKF the standard rows that do not act on that
/// measurement (wind, torques, rotors, mismatch) and the IMU EKF's own
/// sensor faults.
pub fn suite_for(cfg: &Config) -> Vec<SuiteEntry> {
    if !cfg.estimator.kind.onboard() {
        return standard_suite_on(cfg);
    }
    let mut v: Vec<SuiteEntry> = standard_suite_on(cfg)
        .into_iter()
        .filter(|e| {
            e.measurement.is_none()
                && e.gate_probability.is_none()
                && !e.faults.iter().any(|f| crate::faults::is_sensor(f.kind()))
        })
        .collect();
    v.extend(onboard_rows(cfg.sensors.suite));
    v
}

/// Every row `--fault` can name, sized for `cfg`'s plant: the standard
/// suite's, then the IMU EKF's sensor faults (the IMU's, then each aiding
/// sensor's).
fn all_rows(cfg: &Config) -> Vec<SuiteEntry> {
    let mut suite = standard_suite_on(cfg);
    suite.extend(imu_rows());
    suite.extend(AidingKind::ALL.into_iter().flat_map(sensor_rows));
    suite
}

/// The names of every row `--fault` can name, in order: the standard
/// suite's, then the IMU EKF's sensor faults.
pub fn row_names() -> Vec<&'static str> {
    all_rows(&Config::default())
        .iter()
        .map(|e| e.name)
        .collect()
}

/// A name that is not a row of the fault suite.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("unknown fault '{name}' (one of {})", row_names().join(", "))]
pub struct UnknownRow {
    pub name: String,
}

/// What `hsmc run --fault` and Python's `faults=` fly: the named rows of
/// [`row_names`] applied over `cfg` in order (faults, sensor, gate,
/// torque and `[plant]` settings, as [`SuiteEntry::configs`]) sized for
/// `cfg`'s plant ([`standard_suite_on`]), and the per-seed plant
/// perturbation of the mismatch row if it is named.
pub fn with_rows(
    cfg: &Config,
    names: &[&str],
) -> Result<(Config, Option<Perturbation>), UnknownRow> {
    let suite = all_rows(cfg);
    let mut out = cfg.clone();
    let mut perturb = None;
    for &name in names {
        let e = suite
            .iter()
            .find(|e| e.name == name.trim())
            .ok_or_else(|| UnknownRow {
                name: name.trim().to_string(),
            })?;
        out = e.configs(&out).0;
        perturb = perturb.or(e.perturb);
    }
    Ok((out, perturb))
}
