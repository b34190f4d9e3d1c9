//! The flight loop on an IMU: samples and aiding measurements go in as
//! they arrive, the IMU EKF ([`crate::ins`]) keeps the estimate, and once
//! per control period the controller and the actuator limits turn it into
//! a command, as PX4's estimator and controller threads do.
//!
//! ```
//! use hsmc_core::flight::FlightConfig;
//! use hsmc_core::flight_imu::ImuFlightController;
//! use hsmc_core::ins::{filter::ProcessNoise, Aid, Aiding, Gates, ImuLimits, ImuSample, InsConfig, Nav};
//! use hsmc_core::reference::RefSample;
//!
//! let ins = InsConfig {
//!     noise: ProcessNoise { gyro: 1.5e-3, accel: 3.5e-2, gyro_bias: 1e-4, accel_bias: 3e-4 },
//!     initial_sigma: [0.1, 0.1, 0.05, 0.01, 0.05],
//!     gravity: 9.81,
//!     horizon: 0.02,
//!     predict_period: 0.01,
//!     gates: Gates::all(5.0),
//!     no_aid_sigma: 10.0,
//!     no_aid_timeout: 1.0,
//!     declination: 0.0,
//!     mag_heading_only: false,
//!     imu: ImuLimits { gyro_range: 34.9, accel_range: 156.9, period: 0.002 },
//! };
//! let mut fc = ImuFlightController::new(&FlightConfig::default(), ins, Nav::default(), 0.0).unwrap();
//! for k in 1..=5 {
//!     let s = ImuSample { t: k as f64 * 0.002, gyro: [0.0; 3], accel: [0.0, 0.0, 9.81], ..Default::default() };
//!     fc.push_imu(&s).unwrap();
//! }
//! let fix = Aiding { t: 0.005, aid: Aid::Position { p: [0.0; 3], sigma: [1e-3; 3] } };
//! fc.push_aiding(&fix).unwrap();
//! let cmd = fc.control(&RefSample::hold([0.0, 0.0, 1.0, 0.0]));
//! assert!(cmd.fz > 0.0);
//! ```
//!
//! No allocation, no panic: refused samples and measurements are counted
//! in [`InsStats`]; a non-finite reference is replaced by the last finite
//! one and a non-finite command by the last applied one (hover before),
//! each counted in [`Counters`].

use crate::controllers::{AnyController, ControlOutput};
use crate::flight::{Command, Counters, FlightConfig, FlightError};
use crate::ins::{Aiding, ImuSample, Ins, InsConfig, InsStats, Nav, Refusal};
use crate::mixer::ActuatorOutput;
use crate::period::{period, Actuators, LastFiniteReference, ReplaceNonFinite};
use crate::real::ScalarReal;
use crate::reference::RefSample;
use crate::{Input, State};

/// The IMU EKF, a controller and the actuator limits, computing in `T`
/// (f64, or a flight computer's f32; the samples' times stay f64).
#[derive(Clone, Debug)]
pub struct ImuFlightController<T: ScalarReal = f64> {
    ins: Ins<256, 32, T>,
    controller: AnyController<T>,
    limits: Actuators<T>,
    reference: LastFiniteReference<T>,
    guard: ReplaceNonFinite<T>,
    output: ControlOutput<T>,
    actuators: ActuatorOutput<T>,
    counters: Counters,
}

impl<T: ScalarReal> ImuFlightController<T> {
    /// `cfg`'s controller, vehicle and rotors (its EKF settings are the
    /// paper filter's and unused here) over the estimator `ins` starting
    /// at `nav` at time `t0`.
    pub fn new(
        cfg: &FlightConfig,
        ins: InsConfig,
        nav: Nav<T>,
        t0: f64,
    ) -> Result<Self, FlightError> {
        // The paper-EKF controller's checks cover the controller, the
        // gains, the period and the vehicle.
        crate::flight::FlightController::<f64>::new(cfg)?;
        let checks = [
            ("ins.gravity", ins.gravity.is_finite() && ins.gravity > 0.0),
            ("ins.horizon", ins.horizon.is_finite() && ins.horizon >= 0.0),
            (
                "ins.predict_period",
                ins.predict_period.is_finite() && ins.predict_period >= 0.0,
            ),
            (
                "ins.initial_sigma",
                ins.initial_sigma.iter().all(|s| s.is_finite() && *s > 0.0),
            ),
            ("ins.gates", ins.gates.values().iter().all(|g| *g > 0.0)),
            ("t0", t0.is_finite()),
            ("nav", nav.is_finite()),
        ];
        if let Some((name, _)) = checks.iter().find(|(_, ok)| !ok) {
            return Err(FlightError::Parameter(name));
        }
        let vehicle = cfg.vehicle.cast::<T>();
        let limits = Actuators {
            vehicle,
            rotors: cfg.rotors.cast::<T>(),
        };
        Ok(Self {
            ins: Ins::new(ins, nav, t0),
            controller: AnyController::new(cfg.controller, &cfg.gains, &vehicle, T::lit(cfg.ts)),
            limits,
            reference: LastFiniteReference::default(),
            guard: ReplaceNonFinite::new(),
            output: ControlOutput::default(),
            actuators: limits.apply(&Input::zeros()),
            counters: Counters::default(),
        })
    }

    /// An IMU sample, as it arrives (later than the previous one).
    pub fn push_imu(&mut self, s: &ImuSample<T>) -> Result<(), Refusal> {
        self.ins.push_imu(s)
    }

    /// An aiding measurement stamped with the time it was taken: fused at
    /// that time if it is within the estimator's horizon, refused if older.
    pub fn push_aiding(&mut self, a: &Aiding<T>) -> Result<(), Refusal> {
        self.ins.push_aiding(a)
    }

    /// Several measurements that arrived together (the output is carried
    /// forward once); how many were refused.
    pub fn push_aidings<'a>(&mut self, aids: impl IntoIterator<Item = &'a Aiding<T>>) -> usize {
        self.ins.push_aidings(aids)
    }

    /// One control period on the current estimate: the command to apply.
    pub fn control(&mut self, r: &RefSample<T>) -> Command<T> {
        self.counters.steps += 1;
        let r = self.reference.pass(r);
        let Ok(p) = period(
            &mut self.ins,
            &mut self.controller,
            &mut self.guard,
            &self.limits,
            &r,
        );
        self.counters.invalid_reference = self.reference.replaced;
        self.counters.invalid_commands = self.guard.replaced;
        self.output = p.control;
        self.actuators = p.actuators;
        Command::of(&p.actuators, false)
    }

    /// The 12 Euler quantities the controller takes, at the newest sample.
    pub fn estimate(&self) -> State<T> {
        self.ins.estimate()
    }
    pub fn ins(&self) -> &Ins<256, 32, T> {
        &self.ins
    }
    pub fn stats(&self) -> &InsStats {
        self.ins.stats()
    }
    pub fn counters(&self) -> &Counters {
        &self.counters
    }
    pub fn output(&self) -> &ControlOutput<T> {
        &self.output
    }
}
