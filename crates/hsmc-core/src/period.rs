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

#[cfg(test)]
mod tests {
    use super::*;
    use core::convert::Infallible;

    /// Records what the sequence hands it.
    #[derive(Default)]
    struct Recorder {
        estimate: State,
        applied: Option<Input>,
        calls: [u8; 2],
    }

    impl EstimatorStage<f64> for Recorder {
        type Error = Infallible;
        fn estimate(&mut self) -> Result<State, Infallible> {
            self.calls[0] += 1;
            Ok(self.estimate)
        }
        fn applied(&mut self, u: &Input) -> Result<(), Infallible> {
            self.calls[1] += 1;
            self.applied = Some(*u);
            Ok(())
        }
    }

    /// A law whose command is the estimate's first four components plus
    /// the reference's x.
    struct Echo(Option<State>);

    impl ControlLaw<f64> for Echo {
        fn control(&mut self, x: &State, r: &RefSample) -> ControlOutput<f64> {
            self.0 = Some(*x);
            ControlOutput {
                u: Input::new(x[0] + r.pos[0], x[1], x[2], x[3]),
                ..ControlOutput::default()
            }
        }
    }

    fn limits() -> Actuators {
        Actuators {
            vehicle: VehicleParams::default(),
            rotors: RotorParams::default(),
        }
    }

    #[test]
    fn the_law_flies_the_estimate_and_the_estimator_gets_the_limited_command() {
        let mut x = State::zeros();
        x[0] = 50.0; // above fz_max: the limits clamp it
        x[1] = 0.01;
        let mut est = Recorder {
            estimate: x,
            ..Recorder::default()
        };
        let mut law = Echo(None);
        let mut guard = ReplaceNonFinite::new();
        let r = RefSample::hold([3.0, 0.0, 1.0, 0.0]);
        let p = period(&mut est, &mut law, &mut guard, &limits(), &r).unwrap();
        assert_eq!(law.0, Some(x));
        assert_eq!(p.estimate, x);
        assert_eq!(p.control.u[0], 53.0);
        let fz_max = VehicleParams::default().fz_max;
        assert_eq!(p.actuators.u[0], fz_max);
        assert!(p.actuators.thrust_clamped);
        assert_eq!(est.applied, Some(p.actuators.u));
        assert_eq!(est.calls, [1, 1]);
        assert_eq!(guard.replaced, 0);
    }

    #[test]
    fn a_non_finite_command_is_replaced_by_hover_then_by_the_last_applied() {
        let lim = limits();
        let mut guard = ReplaceNonFinite::new();
        let r = RefSample::default();
        let fly = |x0: f64, guard: &mut ReplaceNonFinite| {
            let mut est = Recorder {
                estimate: State::from_element(x0),
                ..Recorder::default()
            };
            let p = period(&mut est, &mut Echo(None), guard, &lim, &r).unwrap();
            assert_eq!(est.applied, Some(p.actuators.u));
            p.actuators.u
        };
        let hover = VehicleParams::default().hover_thrust();
        assert_eq!(fly(f64::NAN, &mut guard), Input::new(hover, 0.0, 0.0, 0.0));
        assert_eq!(guard.replaced, 1);
        let good = fly(0.001, &mut guard);
        assert_eq!(good, Input::new(0.001, 0.001, 0.001, 0.001));
        // An infinite torque: the rotor speeds are not finite either.
        assert_eq!(fly(f64::INFINITY, &mut guard), good);
        assert_eq!(guard.replaced, 2);
        // A finite command whose rotor speeds overflow is replaced too.
        let mut est = Recorder::default();
        est.estimate[1] = 1e308;
        let p = period(&mut est, &mut Echo(None), &mut guard, &lim, &r).unwrap();
        assert_eq!(p.actuators.u, good);
        assert_eq!(guard.replaced, 3);
    }

    #[test]
    fn a_non_finite_reference_is_replaced_by_the_last_finite_one() {
        let mut refs = LastFiniteReference::default();
        assert_eq!(
            refs.pass(&RefSample::hold([f64::NAN, 0.0, 0.0, 0.0])),
            RefSample::default()
        );
        let good = RefSample::hold([1.0, 2.0, 3.0, 0.5]);
        assert_eq!(refs.pass(&good), good);
        for bad in [
            RefSample {
                vel: [f64::INFINITY; 4],
                ..good
            },
            RefSample {
                acc: [0.0, f64::NAN, 0.0, 0.0],
                ..good
            },
            RefSample {
                jerk: [0.0, 0.0, 0.0, f64::NAN],
                ..good
            },
        ] {
            assert_eq!(refs.pass(&bad), good);
        }
        assert_eq!(refs.replaced, 4);
    }
}
