//! The plant as the paper prints it (eq. "fullmodeluav", paper-model.md §2),
//! one line per equation, with the divisions by m and I written out:
//!
//! ```text
//! m ẍ     = (sψ sφ + cψ sθ cφ) Fz − Kdx ẋ
//! m ÿ     = (sψ sθ cφ − cψ sφ) Fz − Kdy ẏ
//! m z̈     = cθ cφ Fz − Kdz ż − m g
//! Ixx φ̈  = θ̇ ψ̇ (Iyy − Izz) + C1
//! Iyy θ̈  = ψ̇ φ̇ (Izz − Ixx) + C2
//! Izz ψ̈  = φ̇ θ̇ (Ixx − Iyy) + C3
//! ```
//!
//! with the small-angle body rates Ω = [φ̇, θ̇, ψ̇], plus an optional
//! external force (world frame) and torque. This is the reference the fast
//! kernel of `fast.rs` is tested against; it is not on the speed path.

use super::Disturbance;
use crate::math::{cos, sin};
use crate::params::VehicleParams;
use crate::real::Real;
use crate::{idx, Input, State};

/// `Ẋ = F(X, U)` of eq. "fullmodeluav" written as printed (units: m, rad,
/// s, N, N·m; returns the 12 state rates).
///
/// ```
/// use hsmc_core::model::{equations::newton_euler, Disturbance};
/// use hsmc_core::{params::VehicleParams, Input, State};
/// let p = VehicleParams::default();
/// // Level hover: thrust m g balances gravity, nothing accelerates.
/// let rates = newton_euler(&State::zeros(), &Input::new(p.mass * p.gravity, 0.0, 0.0, 0.0), &p, &Disturbance::default());
/// assert!(rates.iter().all(|v| v.abs() < 1e-12));
/// ```
pub fn newton_euler<T: Real>(
    x: &State<T>,
    u: &Input<T>,
    p: &VehicleParams<T>,
    dist: &Disturbance<T>,
) -> State<T> {
    let (phi, theta, psi) = (x[idx::PHI], x[idx::THETA], x[idx::PSI]);
    let (xd, yd, zd) = (x[idx::XD], x[idx::YD], x[idx::ZD]);
    let (phid, thetad, psid) = (x[idx::PHID], x[idx::THETAD], x[idx::PSID]);
    let (fz, c1, c2, c3) = (u[0], u[1], u[2], u[3]);
    let (m, g) = (p.mass, p.gravity);
    let [ixx, iyy, izz] = p.inertia;
    let [kdx, kdy, kdz] = p.drag;
    let [fx, fy, fzd] = dist.force;
    let [tx, ty, tz] = dist.torque;

    let xdd = ((sin(psi) * sin(phi) + cos(psi) * sin(theta) * cos(phi)) * fz - kdx * xd + fx) / m;
    let ydd = ((sin(psi) * sin(theta) * cos(phi) - cos(psi) * sin(phi)) * fz - kdy * yd + fy) / m;
    let zdd = (cos(theta) * cos(phi) * fz - kdz * zd - m * g + fzd) / m;
    let phidd = (thetad * psid * (iyy - izz) + c1 + tx) / ixx;
    let thetadd = (psid * phid * (izz - ixx) + c2 + ty) / iyy;
    let psidd = (phid * thetad * (ixx - iyy) + c3 + tz) / izz;

    State::<T>::from([
        xd, yd, zd, phid, thetad, psid, xdd, ydd, zdd, phidd, thetadd, psidd,
    ])
}

#[cfg(test)]
mod tests {
    use super::super::dynamics;
    use super::*;
    use proptest::prelude::*;

    proptest! {
        /// The fast kernel (folded constants, no division) equals the
        /// printed equations to rounding, over the flight envelope.
        #[test]
        fn fast_kernel_equals_the_printed_equations(
            v in proptest::array::uniform12(-3.0..3.0f64),
            fz in 0.0..50.0f64,
            c in proptest::array::uniform3(-0.1..0.1f64),
            f in proptest::array::uniform3(-2.0..2.0f64),
            t in proptest::array::uniform3(-0.01..0.01f64),
        ) {
            let x = State::from(v);
            let u = Input::new(fz, c[0], c[1], c[2]);
            let p = VehicleParams::default();
            let d = Disturbance { force: f, torque: t };
            let (a, b) = (dynamics(&x, &u, &p, &d), newton_euler(&x, &u, &p, &d));
            for i in 0..12 {
                let tol = 1e-12 * (1.0 + b[i].abs());
                prop_assert!((a[i] - b[i]).abs() <= tol, "component {}: {} vs {}", i, a[i], b[i]);
            }
        }
    }
}
