//! The simulator's estimator stage of [`hsmc_core::period::period`]: the
//! paper's EKF over every lane together, or the IMU EKF of each lane on
//! the rigid body's IMU. Each also says what its lanes' log rows show.

use super::onboard::{Onboard, OnboardReport};
use super::plant::SimPlant;
use super::run::{LoopEstimator, Stages, Stop, MAX_LANES};
use super::stages::estimate_finite;
use crate::config::{Config, EstimatorKind};
use hsmc_core::ekf::Ekf;
use hsmc_core::estimator::{FilterStep, UpdateStatus};
use hsmc_core::period::EstimatorStage;
use hsmc_core::real::{lane_of, pack, Lanes};
use hsmc_core::{Input, State};
use std::marker::PhantomData;

/// The estimator a run flies on.
// One per run, built once and never moved in the loop: boxing a variant
// would only add an indirection to every period.
#[allow(clippy::large_enum_variant)]
pub(super) enum Estimation<L: Lanes> {
    /// `[estimator] kind = "paper"`: the 12-state EKF in lanes.
    Paper(LoopEstimator<L>),
    /// `[estimator] kind = "imu"`: one IMU EKF per lane, and the last
    /// period's report of each.
    Imu {
        lanes: Vec<Onboard>,
        last: [Option<OnboardReport>; MAX_LANES],
    },
}

impl<L: Lanes> Estimation<L> {
    /// The estimator of `cfg` for `lanes` lanes: the paper's EKF `ekf`
    /// over all of them, or an IMU EKF per lane from its first estimate
    /// `x0_hat[l]` with its sensors' noise from `seed(l)` (validation asks
    /// for the rigid body).
    pub(super) fn new(
        cfg: &Config,
        ekf: Ekf<L>,
        lanes: usize,
        seed: impl Fn(usize) -> u64,
        x0_hat: &[State; MAX_LANES],
    ) -> Self {
        let sim = &cfg.simulation;
        match cfg.estimator.kind {
            EstimatorKind::Paper => Estimation::Paper(LoopEstimator::<L>::new(
                ekf,
                sim.filter_input,
                sim.estimate_delay as usize,
            )),
            EstimatorKind::Imu => Estimation::Imu {
                lanes: (0..lanes)
                    .map(|l| Onboard::new(cfg, seed(l), &x0_hat[l]))
                    .collect(),
                last: [None; MAX_LANES],
            },
        }
    }
}

/// What a lane's log row shows of the estimator.
pub(super) struct EstimateLog {
    pub x_hat: State,
    pub nis: f64,
    pub status: UpdateStatus,
    /// NEES of the true state (the paper EKF, when asked for).
    pub nees: Option<f64>,
}

impl<L: Lanes> Estimation<L> {
    /// Lane `l`'s estimate, NIS and status after the period; `paper` is
    /// what the paper filter's update reported, `x` the true state.
    pub(super) fn log(
        &self,
        l: usize,
        paper: (f64, UpdateStatus),
        x: &State,
        nees: bool,
        x0: &State,
    ) -> EstimateLog {
        match self {
            Estimation::Paper(est) => EstimateLog {
                x_hat: lane_of(&est.ekf.x, l),
                nis: paper.0,
                status: paper.1,
                nees: if nees { est.ekf.lane(l).nees(x) } else { None },
            },
            Estimation::Imu { last, .. } => match last[l] {
                Some(r) => EstimateLog {
                    x_hat: r.estimate,
                    nis: r.nis,
                    status: r.status,
                    nees: None,
                },
                None => EstimateLog {
                    x_hat: *x0,
                    nis: paper.0,
                    status: paper.1,
                    nees: None,
                },
            },
        }
    }
}

/// One period of [`Estimation`]: the paper filter's step (its
/// measurement and report), the plant whose IMU the onboard filters read,
/// the initial estimates and the time.
pub(super) struct EstimationPeriod<'a, L: Lanes, F, S> {
    pub estimation: &'a mut Estimation<L>,
    pub step: &'a mut F,
    pub plant: &'a SimPlant<L>,
    pub x0: &'a [State; MAX_LANES],
    pub t: f64,
    pub stages: PhantomData<S>,
}

impl<L: Lanes, F: FilterStep<L, Error = Stop>, S: Stages<L>> EstimatorStage<L>
    for EstimationPeriod<'_, L, F, S>
{
    type Error = Stop;

    #[inline(always)]
    fn estimate(&mut self) -> Result<State<L>, Stop> {
        match self.estimation {
            Estimation::Paper(est) => S::before_control(est, self.step),
            Estimation::Imu { lanes, last } => {
                for (l, o) in lanes.iter_mut().enumerate() {
                    let rep = o.period(self.plant.imu_truth(l));
                    if let Err(d) = estimate_finite(&rep.estimate, "update", self.t) {
                        return Err(Stop::Diverged(vec![(l, d)]));
                    }
                    last[l] = Some(rep);
                }
                let x0 = self.x0;
                Ok(pack(|l| last[l].map_or(x0[l], |r| r.estimate)))
            }
        }
    }

    #[inline(always)]
    fn applied(&mut self, u: &Input<L>) -> Result<(), Stop> {
        match self.estimation {
            Estimation::Paper(est) => S::after_control(est, u, self.step),
            // A strapdown filter has no input: the IMU measured its effect.
            Estimation::Imu { .. } => Ok(()),
        }
    }
}
