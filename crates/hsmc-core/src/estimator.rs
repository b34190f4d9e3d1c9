//! The estimator stage of the flight loop: the EKF, the order of its
//! prediction and update around the controller, and the delay before the
//! controller sees an estimate. The simulator's loop (at every lane width)
//! and the flight-loop API ([`crate::flight`]) both run it; nothing else
//! knows the filter order or the delay.
//!
//! What a prediction or an update that goes wrong means is the caller's:
//! the simulator stops the run, the flight loop undoes the step. So the
//! stage takes the filtering itself as a [`FilterStep`].

use crate::ekf::Ekf;
use crate::real::Real;
use crate::{Input, State};

/// Which control input the EKF's prediction receives.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum FilterInput {
    /// The control that drove the plant over the last period: predict with
    /// u_{k-1}, then update with y_k (a correct EKF).
    #[default]
    Previous,
    /// The published model: the filter runs after the controller in the
    /// same step and predicts with u_k, the control computed from the
    /// previous estimate, before updating with y_k; so the prediction uses
    /// the control one period ahead of the state it predicts, and the first
    /// step already predicts from the initial estimate. Needs a delay of at
    /// least one step.
    Current,
}

/// What the EKF did with a period's measurement.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum UpdateStatus {
    /// Fused (every channel that arrived and was finite).
    #[default]
    Updated,
    /// No usable channel (dropout, lower rate): prediction only.
    Predicted,
    /// Rejected (the innovation gate; in the flight loop also a filter
    /// error or an update undone because it left the estimate non-finite):
    /// prediction only.
    Rejected,
}

impl UpdateStatus {
    /// What an update over `dof` channels did: none arrived, or the gate
    /// accepted or rejected it.
    pub fn of(dof: usize, accepted: bool) -> Self {
        if dof == 0 {
            UpdateStatus::Predicted
        } else if accepted {
            UpdateStatus::Updated
        } else {
            UpdateStatus::Rejected
        }
    }

    /// The CSV code: 1 updated, 0 predicted only, -1 rejected.
    pub fn code(self) -> i8 {
        match self {
            UpdateStatus::Updated => 1,
            UpdateStatus::Predicted => 0,
            UpdateStatus::Rejected => -1,
        }
    }
}

/// One period's filtering as the caller defines it. A trait rather than a
/// closure so that its `#[inline(always)]` method is inlined into the
/// caller's loop (a closure this large is not, and would then miss the
/// simulator's AVX2 copy of the loop).
pub trait FilterStep<T: Real> {
    type Error;
    /// Predict with `u` (`None`: no prediction), then fuse this period's
    /// measurement.
    fn filter(&mut self, ekf: &mut Ekf<T>, u: Option<&Input<T>>) -> Result<(), Self::Error>;
}

/// The longest estimate delay (steps) the simulator accepts; an
/// [`Estimator`] holds `delay + 1` posteriors.
pub const MAX_ESTIMATE_DELAY: usize = 100;

/// The EKF with its filter order and the posteriors not yet seen by the
/// controller (at most `Q`, so `delay < Q`).
///
/// - [`FilterInput::Previous`]: before the controller, predict with the
///   input applied over the last period, then fuse this period's
///   measurement.
/// - [`FilterInput::Current`] (the published model): after the controller,
///   predict with the input just computed, then fuse.
///
/// The controller sees the posterior of `delay` steps ago, or the initial
/// estimate before there is one.
#[derive(Clone, Debug)]
pub struct Estimator<T: Real, const Q: usize> {
    pub ekf: Ekf<T>,
    order: FilterInput,
    delay: usize,
    /// Ring buffer of posteriors: `len` of them from `head`.
    pending: [State<T>; Q],
    head: usize,
    len: usize,
    initial: State<T>,
    /// The input to predict with before the next update (order `Previous`).
    last_input: Option<Input<T>>,
}

impl<T: Real, const Q: usize> Estimator<T, Q> {
    /// The stage around `ekf`, whose estimate is the initial one. A delay
    /// of `Q` steps or more is cut to `Q - 1` (the simulator's validation
    /// refuses it before: [`MAX_ESTIMATE_DELAY`]).
    pub fn new(ekf: Ekf<T>, order: FilterInput, delay: usize) -> Self {
        const { assert!(Q > 0, "an estimator holds at least one posterior") };
        let initial = ekf.x;
        Self {
            ekf,
            order,
            delay: delay.min(Q - 1),
            pending: [initial; Q],
            head: 0,
            len: 0,
            initial,
            last_input: None,
        }
    }

    /// The estimate the filter started from.
    pub fn initial(&self) -> &State<T> {
        &self.initial
    }

    /// The input applied over the last period (order `Previous`), `None`
    /// before the first.
    pub fn last_input(&self) -> Option<&Input<T>> {
        self.last_input.as_ref()
    }

    /// The estimate the controller uses this period. In the order
    /// `Previous`, `step` filters first: it predicts with the input applied
    /// over the last period (`None` on the first step: no prediction) and
    /// fuses this period's measurement.
    #[inline(always)]
    pub fn before_control<S: FilterStep<T>>(&mut self, step: &mut S) -> Result<State<T>, S::Error> {
        // Posteriors that must stay queued: `delay` of them, one fewer in
        // the published order, whose posterior of this step comes later.
        let keep = match self.order {
            FilterInput::Previous => {
                step.filter(&mut self.ekf, self.last_input.as_ref())?;
                self.push(self.ekf.x);
                self.delay
            }
            FilterInput::Current => self.delay.saturating_sub(1),
        };
        Ok(if self.len > keep {
            self.pop()
        } else {
            self.initial
        })
    }

    /// After the actuators, with the input `u` they applied: the published
    /// order filters here, predicting with `u`; the correct order keeps `u`
    /// for the next prediction.
    #[inline(always)]
    pub fn after_control<S: FilterStep<T>>(
        &mut self,
        u: &Input<T>,
        step: &mut S,
    ) -> Result<(), S::Error> {
        match self.order {
            FilterInput::Previous => {
                self.last_input = Some(*u);
                Ok(())
            }
            FilterInput::Current => {
                step.filter(&mut self.ekf, Some(u))?;
                self.push(self.ekf.x);
                Ok(())
            }
        }
    }

    #[inline(always)]
    fn push(&mut self, x: State<T>) {
        // Never full here: `before_control` pops down to `delay < Q`
        // every step, and at most one posterior comes per step.
        let slot = (self.head + self.len) % Q;
        self.pending[slot] = x;
        self.len = (self.len + 1).min(Q);
    }

    #[inline(always)]
    fn pop(&mut self) -> State<T> {
        let x = self.pending[self.head];
        self.head = (self.head + 1) % Q;
        self.len -= 1;
        x
    }
}

/// The paper EKF's stage of a [`crate::period::period`]: `step` filters
/// where the estimator's order puts it.
pub struct Filtered<'a, T: Real, const Q: usize, S> {
    pub estimator: &'a mut Estimator<T, Q>,
    pub step: &'a mut S,
}

impl<T: Real, const Q: usize, S: FilterStep<T>> crate::period::EstimatorStage<T>
    for Filtered<'_, T, Q, S>
{
    type Error = S::Error;

    #[inline(always)]
    fn estimate(&mut self) -> Result<State<T>, S::Error> {
        self.estimator.before_control(self.step)
    }

    #[inline(always)]
    fn applied(&mut self, u: &Input<T>) -> Result<(), S::Error> {
        self.estimator.after_control(u, self.step)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ekf::EkfConfig;
    use crate::params::VehicleParams;

    fn estimator<const Q: usize>(order: FilterInput, delay: usize) -> Estimator<f64, Q> {
        let ekf = Ekf::new(
            VehicleParams::default(),
            &EkfConfig::default(),
            State::zeros(),
        );
        Estimator::new(ekf, order, delay)
    }

    /// A "filter" that writes its count of calls into the estimate (so the
    /// estimate the controller sees tells whose posterior it is) and
    /// records the input it was given; fails when told to.
    #[derive(Default)]
    struct Mark {
        calls: usize,
        inputs: [Option<f64>; 8],
        fail: bool,
    }

    impl FilterStep<f64> for Mark {
        type Error = &'static str;
        fn filter(&mut self, ekf: &mut Ekf, u: Option<&Input>) -> Result<(), &'static str> {
            if self.fail {
                return Err("bad");
            }
            self.inputs[self.calls] = u.map(|u| u[0]);
            self.calls += 1;
            ekf.x[0] = self.calls as f64;
            Ok(())
        }
    }

    #[test]
    fn previous_order_shows_the_posterior_of_delay_steps_ago() {
        let mut e = estimator::<4>(FilterInput::Previous, 2);
        let mut m = Mark::default();
        let mut seen = [0.0; 6];
        for (k, s) in seen.iter_mut().enumerate() {
            *s = e.before_control(&mut m).unwrap()[0];
            e.after_control(&Input::from_element(k as f64), &mut m)
                .unwrap();
        }
        // The initial estimate (0) twice, then the posteriors of steps 1, 2, ...
        assert_eq!(seen, [0.0, 0.0, 1.0, 2.0, 3.0, 4.0]);
        // Filtered once a step, before the controller, with the last input.
        assert_eq!(m.calls, 6);
        let first = [None, Some(0.0), Some(1.0), Some(2.0), Some(3.0), Some(4.0)];
        assert_eq!(m.inputs[..6], first);
        assert_eq!(e.last_input().map(|u| u[0]), Some(5.0));
    }

    #[test]
    fn current_order_filters_after_the_controller_with_its_input() {
        let mut e = estimator::<4>(FilterInput::Current, 1);
        let mut m = Mark::default();
        let mut seen = [0.0; 4];
        for (k, s) in seen.iter_mut().enumerate() {
            *s = e.before_control(&mut m).unwrap()[0];
            assert_eq!(m.calls, k, "no filtering before the controller");
            e.after_control(&Input::from_element(k as f64 + 10.0), &mut m)
                .unwrap();
        }
        assert_eq!(seen, [0.0, 1.0, 2.0, 3.0]);
        assert_eq!(
            m.inputs[..4],
            [Some(10.0), Some(11.0), Some(12.0), Some(13.0)]
        );
        assert_eq!(e.last_input(), None);
    }

    #[test]
    fn a_failed_filter_queues_nothing_and_passes_the_error() {
        let mut e = estimator::<2>(FilterInput::Previous, 0);
        let mut m = Mark {
            fail: true,
            ..Default::default()
        };
        assert_eq!(e.before_control(&mut m), Err("bad"));
        assert_eq!(e.len, 0);
        m.fail = false;
        assert_eq!(e.before_control(&mut m).unwrap()[0], 1.0);
    }

    #[test]
    fn a_delay_beyond_the_capacity_is_cut_to_fit() {
        let mut e = estimator::<3>(FilterInput::Previous, 10);
        let mut m = Mark::default();
        let seen: [f64; 5] = core::array::from_fn(|_| e.before_control(&mut m).unwrap()[0]);
        assert_eq!(seen, [0.0, 0.0, 1.0, 2.0, 3.0]);
    }

    #[test]
    fn status_codes_and_outcomes() {
        assert_eq!(UpdateStatus::of(0, true), UpdateStatus::Predicted);
        assert_eq!(UpdateStatus::of(0, false), UpdateStatus::Predicted);
        assert_eq!(UpdateStatus::of(3, true), UpdateStatus::Updated);
        assert_eq!(UpdateStatus::of(3, false), UpdateStatus::Rejected);
        let codes = [
            UpdateStatus::Updated,
            UpdateStatus::Predicted,
            UpdateStatus::Rejected,
        ]
        .map(UpdateStatus::code);
        assert_eq!(codes, [1, 0, -1]);
    }
}
