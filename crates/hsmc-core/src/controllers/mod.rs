//! Every controller of the paper behind one trait ([`Controller`]), listed
//! once in the controller table of [`registry`]; the kinds, the dispatch,
//! the gain sections, the name lists, the CLI's `--controller` values and
//! the plot colours all come from that table.
//!
//! To add a controller (docs/architecture.md has the details):
//! 1. write one file next to these with its gains type (implementing
//!    [`Validate`], `Default` with the paper's values and, under the `serde`
//!    feature, `Serialize`/`Deserialize`) and its controller type
//!    (implementing [`Controller`] and [`TableEntry`]); a new hierarchical
//!    position law only implements [`hsmc::PositionLaw`] and is used as
//!    `Hsmc<YourGains>`;
//! 2. add one entry to the table in `registry.rs`.

pub mod ahsmc;
pub mod attitude;
pub mod cf_firmware;
pub mod cf_pid;
pub mod chsmc;
#[cfg(any(test, feature = "example-controller"))]
pub mod example_pd;
pub mod gains;
pub mod hsmc;
pub mod ihsmc;
pub mod indi;
pub mod mellinger;
pub mod pd_smc;
pub mod pid;
pub mod position_pd;
pub mod px4;
pub mod registry;
pub mod se3;
pub mod sosmc;

use crate::params::VehicleParams;
use crate::real::Real;
use crate::reference::RefSample;
use crate::{Input, State};
use attitude::{PdSmcGains, PositionPdGains};

pub use gains::{GainError, Rule, Tunable, TunableGain, Validate};
pub use hsmc::{position_errors, Cascade, Hsmc, PositionLaw};
pub use registry::{top_surface, AnyController, ControllerGains, ControllerKind};

/// A gains triple as a vector of the controller's float type.
pub(crate) fn lit3<T: Real>(v: [f64; 3]) -> nalgebra::Vector3<T> {
    nalgebra::Vector3::from(v.map(T::lit))
}

/// Sliding surfaces a controller exposes for logging: up to five values, the
/// last of which (`values[len - 1]`) is the top surface of a hierarchy.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Surfaces<T: Real = f64> {
    pub values: [T; 5],
    pub len: usize,
}

impl<T: Real> Surfaces<T> {
    pub fn new(vals: &[T]) -> Self {
        let mut values = [T::zero(); 5];
        let len = vals.len().min(5);
        values[..len].copy_from_slice(&vals[..len]);
        Self { values, len }
    }
    /// The last surface (for a hierarchy: the one the switching term acts on).
    pub fn top(&self) -> Option<T> {
        (self.len > 0).then(|| self.values[self.len - 1])
    }
    pub fn as_slice(&self) -> &[T] {
        &self.values[..self.len]
    }
}

/// What a controller commands for one control period.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ControlOutput<T: Real = f64> {
    /// Command [Fz, C1, C2, C3] before actuator limits.
    pub u: Input<T>,
    /// Attitude reference [phi_r, theta_r, psi_r] (rad) it tracks.
    pub attitude_ref: [T; 3],
    /// Position-loop sliding surfaces (empty for the PID baseline).
    pub surfaces: Surfaces<T>,
    /// Top surface of a hierarchical law (None for the baselines, whose
    /// surfaces form no hierarchy).
    pub top: Option<T>,
    /// Lyapunov value `V = S²/2` of the top surface (HSMC controllers).
    pub lyapunov: Option<T>,
}

/// The interface every controller implements. Controllers only ever see the
/// state estimate.
pub trait Controller<T: Real = f64> {
    /// Forget internal state (integrators, previous commands).
    fn reset(&mut self);
    /// One control step from the estimate `x_hat` and reference `r`.
    fn update(&mut self, x_hat: &State<T>, r: &RefSample<T>) -> ControlOutput<T>;
}

/// The gains every controller may share: the position PD that gives the
/// attitude references, and the PD-SMC attitude law.
#[derive(Clone, Copy, Debug)]
pub struct SharedGains<'a> {
    pub position_pd: &'a PositionPdGains,
    pub attitude: &'a PdSmcGains,
}

/// What the controller table needs of a controller type.
pub trait TableEntry<T: Real = f64>: Controller<T> + Sized {
    /// Its own section of [`ControllerGains`].
    type Gains: Validate;
    /// Whether it takes its attitude references from the shared position
    /// PD (`[controllers.position_pd]`), so that a tuner searches those too.
    const USES_POSITION_PD: bool = true;
    /// Whether the default lists (a comparison, a fault suite, a
    /// leaderboard) fly it on the paper's vehicle. The controllers of
    /// real firmware (Crazyflie, PX4) are made for real airframes, and
    /// the paper's 12 m set point is no flight a real vehicle is given:
    /// on the paper's vehicle they fly only when named.
    const ON_PAPER_VEHICLE: bool = true;
    /// Builds it for a vehicle whose nominal parameters are `vehicle`, at
    /// control period `ts`.
    fn build(gains: &Self::Gains, shared: &SharedGains, vehicle: &VehicleParams<T>, ts: T) -> Self;
    /// The top sliding surface of its hierarchy at state `x` (estimate or
    /// true state); None for a law without one.
    fn top_surface_at(gains: &Self::Gains, x: &State<T>, r: &RefSample<T>) -> Option<T> {
        let _ = (gains, x, r);
        None
    }
}

#[cfg(test)]
pub(crate) mod test_support {
    use crate::model::{affine_terms, dynamics, AffineTerms, Disturbance};
    use crate::params::VehicleParams;
    use crate::reference::RefSample;
    use crate::{idx, Input, State};

    /// A tilted, moving state where b_x and b_y are far from zero.
    pub fn tilted_state() -> State {
        let mut x = State::zeros();
        let v = [
            1.0, -2.0, 3.0, 0.15, 0.12, 0.6, 0.4, -0.3, 0.2, 0.1, 0.05, -0.1,
        ];
        for i in 0..12 {
            x[i] = v[i];
        }
        x
    }

    pub fn reference() -> RefSample {
        RefSample {
            pos: [1.5, -1.0, 4.0, 0.5],
            vel: [0.2, 0.1, 0.5, 0.0],
            acc: [-0.1, 0.05, 0.0, 0.0],
            jerk: [0.0; 4],
        }
    }

    /// A reference close to `x`: every position surface lies inside the
    /// boundary layer (|s| < 1), where sat is linear.
    pub fn near_reference(x: &State) -> RefSample {
        RefSample {
            pos: [x[idx::X] - 0.02, x[idx::Y] + 0.03, x[idx::Z] - 0.01, 0.5],
            vel: [
                x[idx::XD] + 0.01,
                x[idx::YD] - 0.02,
                x[idx::ZD] + 0.015,
                0.0,
            ],
            acc: [-0.1, 0.05, 0.0, 0.0],
            jerk: [0.0; 4],
        }
    }

    /// A reference far from [`tilted_state`]: the top surfaces lie outside
    /// the boundary layer (|s| > 1).
    pub fn far_reference() -> RefSample {
        RefSample {
            pos: [4.0, -5.0, 9.0, 0.5],
            ..reference()
        }
    }

    /// The reaching law `ṡ = -K s - η sat(s)` written out by region, not
    /// through `sat`, so a wrong boundary layer cannot cancel on both sides.
    pub fn reaching_rate(k: f64, eta: f64, s: f64) -> f64 {
        if s.abs() <= 1.0 {
            -k * s - eta * s
        } else {
            -k * s - eta * s.signum()
        }
    }

    /// Checks that `law` enforces `Ṡ = -K S - η sat(S)` on its top surface
    /// near the surface (|S| < 1) and far from it (|S| > 1). Every top
    /// surface is linear in the errors, so its rate is the surface of the
    /// error rates.
    pub fn assert_reaching_law<L: super::PositionLaw>(law: &L, k: f64, eta: f64) {
        let x = tilted_state();
        for (r, inside) in [(near_reference(&x), true), (far_reference(), false)] {
            let e = super::position_errors(&x, &r);
            let (u, _) = law.thrust(&e, &terms(&x), &r);
            let s = law.top_surface(&e);
            assert_eq!(s.abs() < 1.0, inside, "S = {s}");
            let rate = law.top_surface(&error_rates(&x, &r, u));
            let want = reaching_rate(k, eta, s);
            assert!((rate - want).abs() < 1e-9, "S = {s}: {rate} vs {want}");
        }
    }

    pub fn terms(x: &State) -> AffineTerms {
        let p = VehicleParams::default();
        affine_terms(x, &p, &p.inertia)
    }

    /// Error derivatives [e1d..e6d] under thrust `fz` (torques irrelevant).
    pub fn error_rates(x: &State, r: &RefSample, fz: f64) -> [f64; 6] {
        let p = VehicleParams::default();
        let xd = dynamics(
            x,
            &Input::new(fz, 0.0, 0.0, 0.0),
            &p,
            &Disturbance::default(),
        );
        [
            xd[idx::X] - r.vel[0],
            xd[idx::XD] - r.acc[0],
            xd[idx::Y] - r.vel[1],
            xd[idx::YD] - r.acc[1],
            xd[idx::Z] - r.vel[2],
            xd[idx::ZD] - r.acc[2],
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn registry_names_round_trip_and_are_unique() {
        for k in ControllerKind::ALL {
            assert_eq!(ControllerKind::from_name(k.name()), Some(k));
        }
        assert_eq!(ControllerKind::from_name("lqr"), None);
        let p = VehicleParams::default();
        for k in ControllerKind::ALL {
            let c = AnyController::new(k, &ControllerGains::default(), &p, 0.01);
            assert_eq!(c.kind(), k);
        }
    }
}
