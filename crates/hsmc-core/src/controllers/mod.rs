//! Every controller of the paper behind one trait, and the one registry that
//! lists them ([`ControllerKind::ALL`]); the CLI's `--controller` values come
//! from it.
//!
//! To add a controller: write a file next to these with a gains struct and a
//! type implementing [`Controller`], add a variant to [`ControllerKind`],
//! [`AnyController`] and [`ControllerGains`].

pub mod ahsmc;
pub mod attitude;
pub mod chsmc;
pub mod ihsmc;
pub mod pid;
pub mod sosmc;

use crate::model::affine_terms;
use crate::params::VehicleParams;
use crate::reference::RefSample;
use crate::{idx, Input, State};
use attitude::{pd_smc_attitude, PdReferenceGenerator, PdSmcGains, PositionPdGains};

/// Sliding surfaces a controller exposes for logging: up to five values, the
/// last of which (`values[len - 1]`) is the top surface of a hierarchy.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Surfaces {
    pub values: [f64; 5],
    pub len: usize,
}

impl Surfaces {
    pub fn new(vals: &[f64]) -> Self {
        let mut values = [0.0; 5];
        let len = vals.len().min(5);
        values[..len].copy_from_slice(&vals[..len]);
        Self { values, len }
    }
    /// The top surface (the one the switching term acts on).
    pub fn top(&self) -> Option<f64> {
        (self.len > 0).then(|| self.values[self.len - 1])
    }
    pub fn as_slice(&self) -> &[f64] {
        &self.values[..self.len]
    }
}

/// What a controller commands for one control period.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ControlOutput {
    /// Command [Fz, C1, C2, C3] before actuator limits.
    pub u: Input,
    /// Attitude reference [phi_r, theta_r, psi_r] (rad) it tracks.
    pub attitude_ref: [f64; 3],
    /// Position-loop sliding surfaces (empty for the PID baseline).
    pub surfaces: Surfaces,
    /// Lyapunov value `V = S²/2` of the top surface (HSMC controllers).
    pub lyapunov: Option<f64>,
}

/// The interface every controller implements. Controllers only ever see the
/// state estimate.
pub trait Controller {
    /// Which registry entry this is.
    fn kind(&self) -> ControllerKind;
    /// Forget internal state (integrators, previous commands).
    fn reset(&mut self);
    /// One control step from the estimate `x_hat` and reference `r`.
    fn update(&mut self, x_hat: &State, r: &RefSample) -> ControlOutput;
}

/// The registry: every controller by name.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ControllerKind {
    Ahsmc,
    Ihsmc,
    Chsmc,
    Pid,
    Sosmc,
}

impl ControllerKind {
    pub const ALL: [ControllerKind; 5] = [
        ControllerKind::Ahsmc,
        ControllerKind::Ihsmc,
        ControllerKind::Chsmc,
        ControllerKind::Pid,
        ControllerKind::Sosmc,
    ];

    /// Command-line name.
    pub const fn name(self) -> &'static str {
        match self {
            ControllerKind::Ahsmc => "ahsmc",
            ControllerKind::Ihsmc => "ihsmc",
            ControllerKind::Chsmc => "chsmc",
            ControllerKind::Pid => "pid",
            ControllerKind::Sosmc => "sosmc",
        }
    }

    /// The paper's label (as in the published figures' legends).
    pub const fn label(self) -> &'static str {
        match self {
            ControllerKind::Ahsmc => "AHSMC-EKF",
            ControllerKind::Ihsmc => "IHSMC-EKF",
            ControllerKind::Chsmc => "CHSMC-EKF",
            ControllerKind::Pid => "PID-EKF",
            ControllerKind::Sosmc => "SO-SMC-EKF",
        }
    }

    pub fn from_name(s: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|k| k.name() == s)
    }

    /// Whether this is one of the paper's hierarchical sliding-mode laws.
    pub const fn is_hsmc(self) -> bool {
        matches!(
            self,
            ControllerKind::Ahsmc | ControllerKind::Ihsmc | ControllerKind::Chsmc
        )
    }
}

/// All controllers' gains; the defaults are the paper's table.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields, default))]
pub struct ControllerGains {
    pub position_pd: PositionPdGains,
    pub attitude: PdSmcGains,
    pub ahsmc: ahsmc::AhsmcGains,
    pub ihsmc: ihsmc::IhsmcGains,
    pub chsmc: chsmc::ChsmcGains,
    pub pid: pid::PidGains,
    pub sosmc: sosmc::SosmcGains,
}

/// Any registered controller, dispatched without allocation.
#[derive(Clone, Debug)]
pub enum AnyController {
    Ahsmc(ahsmc::Ahsmc),
    Ihsmc(ihsmc::Ihsmc),
    Chsmc(chsmc::Chsmc),
    Pid(pid::Pid),
    Sosmc(sosmc::Sosmc),
}

impl AnyController {
    /// Builds the controller `kind` with `gains` for a vehicle whose nominal
    /// parameters are `p`, running at period `ts`.
    pub fn new(kind: ControllerKind, gains: &ControllerGains, p: &VehicleParams, ts: f64) -> Self {
        let cascade = Cascade::new(gains.position_pd, gains.attitude, *p, ts);
        match kind {
            ControllerKind::Ahsmc => AnyController::Ahsmc(Hsmc::new(gains.ahsmc, cascade)),
            ControllerKind::Ihsmc => AnyController::Ihsmc(Hsmc::new(gains.ihsmc, cascade)),
            ControllerKind::Chsmc => AnyController::Chsmc(Hsmc::new(gains.chsmc, cascade)),
            ControllerKind::Pid => {
                AnyController::Pid(pid::Pid::new(gains.pid, gains.position_pd, *p, ts))
            }
            ControllerKind::Sosmc => {
                AnyController::Sosmc(sosmc::Sosmc::new(gains.sosmc, gains.position_pd, *p, ts))
            }
        }
    }

    fn inner(&mut self) -> &mut dyn Controller {
        match self {
            AnyController::Ahsmc(c) => c,
            AnyController::Ihsmc(c) => c,
            AnyController::Chsmc(c) => c,
            AnyController::Pid(c) => c,
            AnyController::Sosmc(c) => c,
        }
    }
}

impl Controller for AnyController {
    fn kind(&self) -> ControllerKind {
        match self {
            AnyController::Ahsmc(_) => ControllerKind::Ahsmc,
            AnyController::Ihsmc(_) => ControllerKind::Ihsmc,
            AnyController::Chsmc(_) => ControllerKind::Chsmc,
            AnyController::Pid(_) => ControllerKind::Pid,
            AnyController::Sosmc(_) => ControllerKind::Sosmc,
        }
    }
    fn reset(&mut self) {
        self.inner().reset()
    }
    fn update(&mut self, x_hat: &State, r: &RefSample) -> ControlOutput {
        self.inner().update(x_hat, r)
    }
}

/// Position/altitude errors of §5, `[e1..e6] = [x - x_r, xd - xd_r, y - y_r,
/// yd - yd_r, z - z_r, zd - zd_r]` (paper's x1..x6 ordering).
#[inline]
pub fn position_errors(x: &State, r: &RefSample) -> [f64; 6] {
    [
        x[idx::X] - r.pos[0],
        x[idx::VX] - r.vel[0],
        x[idx::Y] - r.pos[1],
        x[idx::VY] - r.vel[1],
        x[idx::Z] - r.pos[2],
        x[idx::VZ] - r.vel[2],
    ]
}

/// A hierarchical sliding-mode position law: the thrust from the position
/// errors (implemented by each HSMC's gains, in its own file).
pub trait PositionLaw: Clone + core::fmt::Debug {
    const KIND: ControllerKind;
    /// Thrust command and the law's sliding surfaces (top one last).
    fn thrust(&self, e: &[f64; 6], a: &crate::model::AffineTerms, r: &RefSample)
        -> (f64, Surfaces);
}

/// An HSMC controller: its position law plus the shared attitude [`Cascade`].
#[derive(Clone, Debug)]
pub struct Hsmc<L: PositionLaw> {
    pub gains: L,
    cascade: Cascade,
}

impl<L: PositionLaw> Hsmc<L> {
    pub fn new(gains: L, cascade: Cascade) -> Self {
        Self { gains, cascade }
    }
}

impl<L: PositionLaw> Controller for Hsmc<L> {
    fn kind(&self) -> ControllerKind {
        L::KIND
    }
    fn reset(&mut self) {
        self.cascade.reset();
    }
    fn update(&mut self, x: &State, r: &RefSample) -> ControlOutput {
        let p = self.cascade.vehicle;
        let a = affine_terms(x, &p, &p.inertia);
        let (fz, s) = self.gains.thrust(&position_errors(x, r), &a, r);
        self.cascade.finish(x, r, fz, s, &a)
    }
}

/// Top sliding surface of an HSMC controller at state `x` (estimate or true
/// state), `None` for the baselines.
pub fn top_surface(
    kind: ControllerKind,
    g: &ControllerGains,
    x: &State,
    r: &RefSample,
) -> Option<f64> {
    let e = position_errors(x, r);
    match kind {
        ControllerKind::Ahsmc => Some(ahsmc::ahsmc_surfaces(&g.ahsmc, &e)[4]),
        ControllerKind::Ihsmc => Some(ihsmc::ihsmc_surfaces(&g.ihsmc, &e)[4]),
        ControllerKind::Chsmc => Some(chsmc::chsmc_surfaces(&g.chsmc, &e)[2]),
        ControllerKind::Pid | ControllerKind::Sosmc => None,
    }
}

/// The inner loop shared by the three HSMCs: given their thrust, the PD
/// attitude references and the PD-SMC torques.
#[derive(Clone, Debug)]
pub struct Cascade {
    pub pd: PdReferenceGenerator,
    pub attitude: PdSmcGains,
    pub vehicle: VehicleParams,
    last_c3: f64,
}

impl Cascade {
    pub fn new(pd: PositionPdGains, attitude: PdSmcGains, vehicle: VehicleParams, ts: f64) -> Self {
        Self {
            pd: PdReferenceGenerator::new(pd, ts),
            attitude,
            vehicle,
            last_c3: 0.0,
        }
    }

    pub fn reset(&mut self) {
        self.last_c3 = 0.0;
        self.pd.reset();
    }

    /// Completes a control step from the position law's thrust command.
    /// `terms` are the plant-inertia affine terms at `x` the position law
    /// already computed.
    pub fn finish(
        &mut self,
        x: &State,
        r: &RefSample,
        fz_cmd: f64,
        surfaces: Surfaces,
        terms: &crate::model::AffineTerms,
    ) -> ControlOutput {
        let p = &self.vehicle;
        let fz = p.clamp_thrust(fz_cmd);
        let psi_acc = terms.f[5] + terms.b[5] * self.last_c3;
        let aref = self.pd.update(x, r, fz, psi_acc, p);
        let (tq, _) = pd_smc_attitude(&self.attitude, x, &aref, p);
        self.last_c3 = tq[2];
        ControlOutput {
            u: Input::new(fz_cmd, tq[0], tq[1], tq[2]),
            attitude_ref: aref.angle,
            surfaces,
            lyapunov: surfaces.top().map(|s| 0.5 * s * s),
        }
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
                x[idx::VX] + 0.01,
                x[idx::VY] - 0.02,
                x[idx::VZ] + 0.015,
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
            xd[idx::VX] - r.acc[0],
            xd[idx::Y] - r.vel[1],
            xd[idx::VY] - r.acc[1],
            xd[idx::Z] - r.vel[2],
            xd[idx::VZ] - r.acc[2],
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
