//! What the three hierarchical sliding-mode controllers share: the position
//! errors, the [`PositionLaw`] each of them implements in its own file, and
//! the [`Cascade`] (PD attitude references and PD-SMC torques) that turns a
//! law's thrust into a full command.

use super::attitude::{pd_smc_attitude, PdReferenceGenerator, PdSmcGains, PositionPdGains};
use super::{ControlOutput, Controller, SharedGains, Surfaces, TableEntry, Validate};
use crate::model::{affine_terms, AffineTerms};
use crate::params::VehicleParams;
use crate::reference::RefSample;
use crate::{idx, Input, State};

/// Position/altitude errors of §5, `[e1..e6] = [x - x_r, xd - xd_r, y - y_r,
/// yd - yd_r, z - z_r, zd - zd_r]` (paper's x1..x6 ordering).
#[inline]
pub fn position_errors(x: &State, r: &RefSample) -> [f64; 6] {
    [
        x[idx::X] - r.pos[0],
        x[idx::XD] - r.vel[0],
        x[idx::Y] - r.pos[1],
        x[idx::YD] - r.vel[1],
        x[idx::Z] - r.pos[2],
        x[idx::ZD] - r.vel[2],
    ]
}

/// A hierarchical sliding-mode position law: the thrust from the position
/// errors (implemented by each HSMC's gains, in its own file).
pub trait PositionLaw: Copy + core::fmt::Debug + Validate {
    /// Thrust command and the law's sliding surfaces (top one last).
    fn thrust(&self, e: &[f64; 6], a: &AffineTerms, r: &RefSample) -> (f64, Surfaces);
    /// The top surface of the hierarchy for position errors `e`.
    fn top_surface(&self, e: &[f64; 6]) -> f64;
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

impl<L: PositionLaw> TableEntry for Hsmc<L> {
    type Gains = L;
    fn build(gains: &L, shared: &SharedGains, vehicle: &VehicleParams, ts: f64) -> Self {
        Hsmc::new(
            *gains,
            Cascade::new(*shared.position_pd, *shared.attitude, *vehicle, ts),
        )
    }
    fn top_surface_at(gains: &L, x: &State, r: &RefSample) -> Option<f64> {
        Some(gains.top_surface(&position_errors(x, r)))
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
        terms: &AffineTerms,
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
            top: surfaces.top(),
            lyapunov: surfaces.top().map(|s| 0.5 * s * s),
        }
    }
}
