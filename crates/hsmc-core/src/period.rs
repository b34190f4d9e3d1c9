//! The control period, written once: estimate, control, actuator limits,
//! the applied input back to the estimator. The simulator's loop (scalar
//! and lanes), [`crate::flight::FlightController`] and
//! [`crate::flight_imu::ImuFlightController`] all call [`period`]; what
//! differs between them is a stage they plug in:
//!
//! - the estimator ([`EstimatorStage`]): the paper's EKF in its filter
//!   order and delay, or the IMU EKF, whose estimate is kept as samples
//!   arrive;
//! - the control law ([`ControlLaw`]): the controller itself, or the
//!   lanes' out-of-line copy of it;
//! - what a command the actuators cannot apply does ([`CommandGuard`]):
//!   the simulator stops the run, a flight loop replaces the command.
//!
//! The plant is not part of the period: the simulator advances its own
//! after it, a flight computer's is the vehicle.

use crate::controllers::{AnyController, ControlOutput, Controller};
use crate::math::all_finite;
use crate::mixer::{apply_actuators, ActuatorOutput};
use crate::params::{RotorParams, VehicleParams};
use crate::real::Real;
use crate::reference::RefSample;
use crate::{Input, State};

/// The estimator's part of a period.
pub trait EstimatorStage<T: Real> {
    type Error;
    /// Filters what arrived since the last period; the estimate the
    /// controller flies on.
    fn estimate(&mut self) -> Result<State<T>, Self::Error>;
    /// The input the actuators apply over this period.
    fn applied(&mut self, u: &Input<T>) -> Result<(), Self::Error>;
}

/// The control law of a period.
pub trait ControlLaw<T: Real> {
    fn control(&mut self, x: &State<T>, r: &RefSample<T>) -> ControlOutput<T>;
}

impl<T: Real> ControlLaw<T> for AnyController<T> {
    #[inline(always)]
    fn control(&mut self, x: &State<T>, r: &RefSample<T>) -> ControlOutput<T> {
        self.update(x, r)
    }
}

/// What a loop does with the actuator stage's output before it is
/// applied: pass it, replace it, or stop.
pub trait CommandGuard<T: Real> {
    type Error;
    fn check(
        &mut self,
        out: &ControlOutput<T>,
        act: ActuatorOutput<T>,
        limits: &Actuators<T>,
    ) -> Result<ActuatorOutput<T>, Self::Error>;
}

/// The actuator stage's parameters: the vehicle's thrust limits and the
/// rotors' mixer and speed limits.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Actuators<T: Real = f64> {
    pub vehicle: VehicleParams<T>,
    pub rotors: RotorParams<T>,
}

impl<T: Real> Actuators<T> {
    /// The wrench `u` after the thrust and rotor limits.
    #[inline(always)]
    pub fn apply(&self, u: &Input<T>) -> ActuatorOutput<T> {
        apply_actuators(&self.vehicle, &self.rotors, u)
    }
}

/// What one period produced.
#[derive(Clone, Copy, Debug)]
pub struct PeriodOutput<T: Real = f64> {
    /// The estimate the controller flew on.
    pub estimate: State<T>,
    /// The controller's output (command before the limits, attitude
    /// reference, surfaces, Lyapunov value).
    pub control: ControlOutput<T>,
    /// The command applied after the limits (and the guard).
    pub actuators: ActuatorOutput<T>,
}

/// One control period towards `r`: the estimator's estimate, the control
/// law on it, the actuator limits, the guard, and the applied input back
/// to the estimator.
#[inline(always)]
pub fn period<T, E, C, G>(
    estimator: &mut E,
    law: &mut C,
    guard: &mut G,
    limits: &Actuators<T>,
    r: &RefSample<T>,
) -> Result<PeriodOutput<T>, E::Error>
where
    T: Real,
    E: EstimatorStage<T>,
    C: ControlLaw<T>,
    G: CommandGuard<T, Error = E::Error>,
{
    let estimate = estimator.estimate()?;
    let control = law.control(&estimate, r);
    let act = limits.apply(&control.u);
    let actuators = guard.check(&control, act, limits)?;
    estimator.applied(&actuators.u)?;
    Ok(PeriodOutput {
        estimate,
        control,
        actuators,
    })
}

/// The flight loops' guard: a command or rotor speed that came out
/// non-finite (a finite but absurd estimate can overflow them) is replaced
/// by the last applied command, or the hover thrust before the first.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ReplaceNonFinite<T: Real = f64> {
    last: Option<Input<T>>,
    /// Commands replaced since [`Self::new`].
    pub replaced: u64,
}

impl<T: Real> ReplaceNonFinite<T> {
    pub fn new() -> Self {
        Self {
            last: None,
            replaced: 0,
        }
    }
}

impl<T: Real> CommandGuard<T> for ReplaceNonFinite<T> {
    type Error = core::convert::Infallible;

    #[inline(always)]
    fn check(
        &mut self,
        _out: &ControlOutput<T>,
        mut act: ActuatorOutput<T>,
        limits: &Actuators<T>,
    ) -> Result<ActuatorOutput<T>, Self::Error> {
        if !(all_finite(act.u.as_slice()) && all_finite(&act.w)) {
            self.replaced += 1;
            let v = &limits.vehicle;
            let hover = Input::new(v.hover_thrust(), T::zero(), T::zero(), T::zero());
            act = limits.apply(&self.last.unwrap_or(hover));
        }
        self.last = Some(act.u);
        Ok(act)
    }
}

/// The last finite reference: a non-finite one is replaced by it (the
/// default hold before the first), and counted.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LastFiniteReference<T: Real = f64> {
    last: RefSample<T>,
    /// References replaced since [`Self::default`].
    pub replaced: u64,
}

impl<T: Real> LastFiniteReference<T> {
    /// `r` if all of it is finite, else the last finite one.
    pub fn pass(&mut self, r: &RefSample<T>) -> RefSample<T> {
        if all_finite(&r.pos) && all_finite(&r.vel) && all_finite(&r.acc) && all_finite(&r.jerk) {
            self.last = *r;
        } else {
            self.replaced += 1;
        }
        self.last
    }
}
