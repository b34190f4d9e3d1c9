//! What the three hierarchical sliding-mode controllers share: the position
//! errors, the [`PositionLaw`] each of them implements in its own file, and
//! the [`Cascade`] (PD attitude references and PD-SMC torques) that turns a
//! law's thrust into a full command.

use super::attitude::{pd_smc_attitude, PdReferenceGenerator, PdSmcGains, PositionPdGains};
use super::{ControlOutput, Controller, SharedGains, Surfaces, TableEntry, Validate};
use crate::model::{affine_terms, AffineTerms};
use crate::params::VehicleParams;
use crate::real::Real;
use crate::reference::RefSample;
use crate::{idx, Input, State};

/// Position/altitude errors of §5, `[e1..e6] = [x - x_r, xd - xd_r, y - y_r,
/// yd - yd_r, z - z_r, zd - zd_r]` (paper's x1..x6 ordering).
#[inline]
pub fn position_errors<T: Real>(x: &State<T>, r: &RefSample<T>) -> [T; 6] {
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
    fn thrust<T: Real>(&self, e: &[T; 6], a: &AffineTerms<T>, r: &RefSample<T>)
        -> (T, Surfaces<T>);
    /// The top surface of the hierarchy for position errors `e`.
    fn top_surface<T: Real>(&self, e: &[T; 6]) -> T;
}

/// An HSMC controller: its position law plus the shared attitude [`Cascade`].
#[derive(Clone, Debug)]
pub struct Hsmc<L: PositionLaw, T: Real = f64> {
    pub gains: L,
    cascade: Cascade<T>,
}

impl<L: PositionLaw, T: Real> Hsmc<L, T> {
    pub fn new(gains: L, cascade: Cascade<T>) -> Self {
        Self { gains, cascade }
    }
}

impl<L: PositionLaw, T: Real> Controller<T> for Hsmc<L, T> {
    fn reset(&mut self) {
        self.cascade.reset();
    }
    #[inline(always)]
    fn update(&mut self, x: &State<T>, r: &RefSample<T>) -> ControlOutput<T> {
        let p = self.cascade.vehicle;
        let a = affine_terms(x, &p, &p.inertia);
        let (fz, s) = self.gains.thrust(&position_errors(x, r), &a, r);
        self.cascade.finish(x, r, fz, s, &a)
    }
}

impl<L: PositionLaw, T: Real> TableEntry<T> for Hsmc<L, T> {
    type Gains = L;
    fn build(gains: &L, shared: &SharedGains, vehicle: &VehicleParams<T>, ts: T) -> Self {
        Hsmc::new(
            *gains,
            Cascade::new(*shared.position_pd, *shared.attitude, *vehicle, ts),
        )
    }
    fn top_surface_at(gains: &L, x: &State<T>, r: &RefSample<T>) -> Option<T> {
        Some(gains.top_surface(&position_errors(x, r)))
    }
}

/// The inner loop shared by the three HSMCs: given their thrust, the PD
/// attitude references and the PD-SMC torques.
#[derive(Clone, Debug)]
pub struct Cascade<T: Real = f64> {
    pub pd: PdReferenceGenerator<T>,
    pub attitude: PdSmcGains,
    pub vehicle: VehicleParams<T>,
    last_c3: T,
}

impl<T: Real> Cascade<T> {
    pub fn new(
        pd: PositionPdGains,
        attitude: PdSmcGains,
        vehicle: VehicleParams<T>,
        ts: T,
    ) -> Self {
        Self {
            pd: PdReferenceGenerator::new(pd, ts),
            attitude,
            vehicle,
            last_c3: T::zero(),
        }
    }

    pub fn reset(&mut self) {
        self.last_c3 = T::zero();
        self.pd.reset();
    }

    /// Completes a control step from the position law's thrust command.
    /// `terms` are the plant-inertia affine terms at `x` the position law
    /// already computed.
    #[inline(always)]
    pub fn finish(
        &mut self,
        x: &State<T>,
        r: &RefSample<T>,
        fz_cmd: T,
        surfaces: Surfaces<T>,
        terms: &AffineTerms<T>,
    ) -> ControlOutput<T> {
        let p = &self.vehicle;
        let fz = p.clamp_thrust(fz_cmd);
        let psi_acc = terms.f[5] + terms.b[5] * self.last_c3;
        let aref = self.pd.update(x, r, fz, psi_acc, p);
        let (tq, _) = pd_smc_attitude(&self.attitude, x, &aref, p);
        self.last_c3 = tq[2];
        ControlOutput {
            u: Input::<T>::new(fz_cmd, tq[0], tq[1], tq[2]),
            attitude_ref: aref.angle,
            surfaces,
            top: surfaces.top(),
            lyapunov: surfaces.top().map(|s| T::lit(0.5) * s * s),
        }
    }
}
