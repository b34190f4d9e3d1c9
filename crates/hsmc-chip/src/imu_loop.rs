//! The IMU loop in f32: the Hummingbird's rigid body (RotorPy's, with its
//! first-order motors and rotor aerodynamics), integrated in the IMU's
//! 2 ms intervals; a 500 Hz IMU with white noise and a turn-on bias;
//! motion capture at 100 Hz, 20 ms late; the IMU EKF and SE3 with the
//! paper configuration's gains. The settings are those of
//! `hsmc run --airframe hummingbird --gains paper --sensors mocap
//! --controller se3` (docs/sensors.md), which the tests check.

use crate::config::default_flight_config;
use crate::noise::Gauss;
use crate::{Flight, Period, Probe, Stop, TS};
use hsmc_core::controllers::ControllerKind;
use hsmc_core::flight::FlightConfig;
use hsmc_core::flight_imu::ImuFlightController;
use hsmc_core::ins::filter::ProcessNoise;
use hsmc_core::ins::imu::ideal_imu;
use hsmc_core::ins::{Aid, Aiding, Gates, ImuLimits, ImuSample, InsConfig, Nav};
use hsmc_core::model::Disturbance;
use hsmc_core::nalgebra::{Matrix4, Vector3};
use hsmc_core::params::AirframeName;
use hsmc_core::quat::{quat_exp, quat_mul};
use hsmc_core::rigid_body::{
    airframes, derivative, euler_state, from_euler, rotor_speed_commands, step, Airframe,
    RigidState,
};
use hsmc_core::{Input, State};

/// IMU samples per control period (500 Hz).
pub const IMU_PER_PERIOD: usize = 5;
/// RK4 sub-steps per IMU interval (the simulator's 10 per period).
const SUBSTEPS: usize = 2;
/// White noise densities (rad/s/√Hz, m/s²/√Hz) and turn-on bias σ
/// (rad/s, m/s²): `[sensors.imu]`'s defaults.
const GYRO_NOISE: f64 = 1.5e-3;
const ACCEL_NOISE: f64 = 3.5e-2;
const GYRO_TURN_ON: f64 = 0.01;
const ACCEL_TURN_ON: f64 = 0.05;
/// Motion capture: σ (m, rad) and the delay in control periods
/// (`[sensors.mocap]`'s 20 ms).
const MOCAP_POSITION: f32 = 1e-3;
const MOCAP_ATTITUDE: f32 = 5e-3;
const MOCAP_DELAY: usize = 2;

/// The IMU EKF's settings (`hsmc_sim::sim::onboard::ins_config` of the
/// flight above).
pub fn imu_settings() -> InsConfig {
    let rate = IMU_PER_PERIOD as f64 / TS;
    InsConfig {
        noise: ProcessNoise {
            gyro: GYRO_NOISE,
            accel: ACCEL_NOISE,
            gyro_bias: 1e-4,
            accel_bias: 3e-4,
        },
        initial_sigma: [0.1, 0.1, 0.05, GYRO_TURN_ON, ACCEL_TURN_ON],
        gravity: airframes::nominal(AirframeName::Hummingbird).0.gravity,
        horizon: MOCAP_DELAY as f64 * TS,
        predict_period: 0.01,
        gates: Gates {
            heading: 3.0,
            ..Gates::all(5.0)
        },
        no_aid_sigma: 10.0,
        no_aid_timeout: 1.0,
        declination: 0.0,
        mag_heading_only: false,
        imu: ImuLimits {
            gyro_range: 34.9,
            accel_range: 156.9,
            period: 1.0 / rate,
        },
    }
}

/// The flight loop's settings: SE3 with the paper configuration's gains on
/// the Hummingbird's nominal vehicle and rotors.
pub fn imu_flight_config() -> FlightConfig {
    // The IMU loop has no paper EKF, so no use for its gate.
    FlightConfig {
        gate: None,
        ..default_flight_config(ControllerKind::Se3, AirframeName::Hummingbird)
    }
}

/// A flight of the IMU loop.
pub struct ImuFlight {
    fc: ImuFlightController<f32>,
    airframe: Airframe<f32>,
    /// The mixer: the nominal airframe's allocation, inverted.
    alloc_inv: Matrix4<f32>,
    body: RigidState<f32>,
    noise: Gauss,
    gyro_bias: [f32; 3],
    accel_bias: [f32; 3],
    /// The last period's IMU samples, read at the next period.
    imu: [ImuSample<f32>; IMU_PER_PERIOD],
    /// Motion-capture fixes on their way, the oldest first.
    mocap: [Option<[Aiding<f32>; 2]>; MOCAP_DELAY],
    /// The IMU's interval (s) and its white noise σ per sample (rad/s,
    /// m/s²): density·√rate.
    imu_dt: f32,
    gyro_sigma: f32,
    accel_sigma: f32,
}

impl ImuFlight {
    pub fn new(seed: u64) -> Result<Self, Stop> {
        let cfg = imu_flight_config();
        let nav = Nav::<f32>::default();
        let fc =
            ImuFlightController::<f32>::new(&cfg, imu_settings(), nav, 0.0).map_err(Stop::from)?;
        let a = airframes::of(AirframeName::Hummingbird);
        let alloc_inv = a
            .allocation_inverse()
            .ok_or(Stop::Settings("rotors.layout"))?;
        let imu_dt = (TS / IMU_PER_PERIOD as f64) as f32;
        let per_sqrt_s = libm::sqrt(1.0 / f64::from(imu_dt));
        let mut noise = Gauss::new(seed);
        let gyro_bias = noise.normal3(GYRO_TURN_ON as f32);
        let accel_bias = noise.normal3(ACCEL_TURN_ON as f32);
        Ok(Self {
            fc,
            airframe: a.cast(),
            alloc_inv: alloc_inv.cast(),
            body: from_euler(&State::zeros(), a.hover_speed() as f32),
            noise,
            gyro_bias,
            accel_bias,
            imu: [ImuSample::default(); IMU_PER_PERIOD],
            mocap: [None; MOCAP_DELAY],
            imu_dt,
            gyro_sigma: (GYRO_NOISE * per_sqrt_s) as f32,
            accel_sigma: (ACCEL_NOISE * per_sqrt_s) as f32,
        })
    }

    pub fn fly(
        &mut self,
        flight: &Flight,
        probe: &mut impl Probe,
        each: &mut impl FnMut(&Period),
    ) -> Result<(), Stop> {
        let mut truth = euler_state(&self.body);
        for k in 0..flight.periods {
            let t = f64::from(k) * TS;
            let r = flight.task.reference(t).cast::<f32>();
            let due = if k == 0 { None } else { self.mocap[0].take() };
            self.mocap.rotate_left(1);
            probe.before();
            if k > 0 {
                // Refusals are counted in the estimator's statistics.
                for s in &self.imu {
                    let _ = self.fc.push_imu(s);
                }
            }
            if let Some(fix) = &due {
                self.fc.push_aidings(fix);
            }
            let cmd = self.fc.control(&r);
            probe.after();
            let u = Input::new(cmd.fz, cmd.torque[0], cmd.torque[1], cmd.torque[2]);
            each(&Period {
                k,
                truth: truth.into(),
                estimate: self.fc.estimate().into(),
                command: u.into(),
            });
            self.advance(&u, t);
            truth = euler_state(&self.body);
            if !truth.iter().all(|v| v.is_finite()) {
                return Err(Stop::Diverged(k));
            }
            self.mocap[MOCAP_DELAY - 1] = Some(self.fix(t + TS));
        }
        Ok(())
    }

    /// One control period of the body with the wrench `u`, sampling the
    /// IMU at the end of each of its intervals (the mean of the ideal IMU
    /// at the interval's two ends, as the simulator's IMU).
    fn advance(&mut self, u: &Input<f32>, t: f64) {
        let cmd = rotor_speed_commands(&self.alloc_inv, u);
        let (still, none) = (Vector3::zeros(), Disturbance::default());
        let a = &self.airframe;
        let (dt, gyro_sigma, accel_sigma) = (self.imu_dt, self.gyro_sigma, self.accel_sigma);
        let lever = Vector3::zeros();
        for j in 0..IMU_PER_PERIOD {
            let start = derivative(a, &self.body, &cmd, &still, &none);
            let before = self.body;
            self.body = step(a, &self.body, &cmd, &still, &none, dt, SUBSTEPS);
            let end = derivative(a, &self.body, &cmd, &still, &none);
            let (w0, f0) = ideal_imu(&before, &start, a.gravity, &lever);
            let (w1, f1) = ideal_imu(&self.body, &end, a.gravity, &lever);
            let (gn, an) = (
                self.noise.normal3(gyro_sigma),
                self.noise.normal3(accel_sigma),
            );
            self.imu[j] = ImuSample {
                t: t + (j + 1) as f64 * f64::from(dt),
                gyro: core::array::from_fn(|i| (w0[i] + w1[i]) * 0.5 + self.gyro_bias[i] + gn[i]),
                accel: core::array::from_fn(|i| (f0[i] + f1[i]) * 0.5 + self.accel_bias[i] + an[i]),
                clipped: [false; 3],
            };
        }
    }

    /// The motion-capture fix of the body now, stamped `t`.
    fn fix(&mut self, t: f64) -> [Aiding<f32>; 2] {
        let b = &self.body;
        let dp = self.noise.normal3(MOCAP_POSITION);
        let dq = Vector3::from(self.noise.normal3(MOCAP_ATTITUDE));
        let p = core::array::from_fn(|i| b.pos[i] + dp[i]);
        let q = quat_mul(&b.q, &quat_exp(&dq));
        [
            Aiding {
                t,
                aid: Aid::Position {
                    p,
                    sigma: [MOCAP_POSITION; 3],
                },
            },
            Aiding {
                t,
                aid: Aid::Attitude {
                    q,
                    sigma: MOCAP_ATTITUDE,
                },
            },
        ]
    }
}
