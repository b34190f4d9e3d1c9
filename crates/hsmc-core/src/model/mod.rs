//! The 12-state Newton–Euler plant of the paper (eq. "fullmodeluav",
//! paper-model.md §2) and its fixed-step integrators.
//!
//! [`equations`] is the plant as the paper prints it, term by term;
//! `fast.rs` is the kernel the integrators run, tested equal to it.

pub mod equations;
mod fast;

use crate::math::sin_cos;
use crate::params::VehicleParams;
use crate::real::Real;
use crate::{idx, Input, State};
#[cfg(test)]
use fast::rotate_trig;
pub use fast::AngleTrig;
use fast::{angle_trig, dynamics_trig, rk4_step_coeffs, rk4_step_trig, Coefficients};

/// External disturbance held over one control period: world-frame force (N)
/// and body torques (N·m) added to the plant's right-hand side.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Disturbance<T: Real = f64> {
    pub force: [T; 3],
    pub torque: [T; 3],
}

/// Thrust direction terms of the translational dynamics, without the 1/m
/// factor: `[s_psi s_phi + c_psi s_theta c_phi, s_psi s_theta c_phi - c_psi s_phi,
/// c_theta c_phi]` (paper eq. "dyna", rows xdd, ydd, zdd).
#[inline(always)]
pub fn thrust_direction<T: Real>(phi: T, theta: T, psi: T) -> [T; 3] {
    let (sf, cf) = sin_cos(phi);
    let (st, ct) = sin_cos(theta);
    let (ss, cs) = sin_cos(psi);
    [ss * sf + cs * st * cf, ss * st * cf - cs * sf, ct * cf]
}

/// Time derivative of [`thrust_direction`] for angle rates `[phid, thetad, psid]`.
#[inline(always)]
pub fn thrust_direction_rate<T: Real>(angles: [T; 3], rates: [T; 3]) -> [T; 3] {
    let (sf, cf) = sin_cos(angles[0]);
    let (st, ct) = sin_cos(angles[1]);
    let (ss, cs) = sin_cos(angles[2]);
    let [pr, qr, rr] = rates;
    [
        (ss * cf - cs * st * sf) * pr + cs * ct * cf * qr + (cs * sf - ss * st * cf) * rr,
        (-ss * st * sf - cs * cf) * pr + ss * ct * cf * qr + (cs * st * cf + ss * sf) * rr,
        -ct * sf * pr - st * cf * qr,
    ]
}

/// The affine decomposition `xdd_i = f_i + b_i u` used by every sliding-mode
/// law (paper eq. "redyna" with the appendix's 1/m and 1/I factors kept).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AffineTerms<T: Real = f64> {
    /// Drift terms [f_x, f_y, f_z, f_phi, f_theta, f_psi] (m/s², rad/s²).
    pub f: [T; 6],
    /// Input gains [b_x, b_y, b_z] (1/kg) for Fz and [b_phi, b_theta, b_psi]
    /// (1/(kg·m²)) for C1, C2, C3.
    pub b: [T; 6],
}

/// Computes f_i and b_i of `xdd_i = f_i + b_i u` at state `x`, using the
/// inertias `inertia` (the controller may use other inertias than the plant).
#[inline(always)]
pub fn affine_terms<T: Real>(
    x: &State<T>,
    p: &VehicleParams<T>,
    inertia: &[T; 3],
) -> AffineTerms<T> {
    let [ixx, iyy, izz] = *inertia;
    let d = thrust_direction(x[idx::PHI], x[idx::THETA], x[idx::PSI]);
    let (pr, qr, rr) = (x[idx::PHID], x[idx::THETAD], x[idx::PSID]);
    let m = p.mass;
    AffineTerms {
        f: [
            -p.drag[0] * x[idx::XD] / m,
            -p.drag[1] * x[idx::YD] / m,
            -p.drag[2] * x[idx::ZD] / m - p.gravity,
            qr * rr * (iyy - izz) / ixx,
            rr * pr * (izz - ixx) / iyy,
            pr * qr * (ixx - iyy) / izz,
        ],
        b: [
            d[0] / m,
            d[1] / m,
            d[2] / m,
            T::one() / ixx,
            T::one() / iyy,
            T::one() / izz,
        ],
    }
}

/// Right-hand side `Xdot = F(X, U)` of the paper's Newton–Euler model
/// (paper-model.md §2), with small-angle body rates Omega = [phid, thetad, psid]
/// and an optional disturbance.
#[inline]
pub fn dynamics<T: Real>(
    x: &State<T>,
    u: &Input<T>,
    p: &VehicleParams<T>,
    dist: &Disturbance<T>,
) -> State<T> {
    dynamics_trig(x, u, &Coefficients::new(p), dist, &angle_trig(x))
}

/// One classical fourth-order Runge–Kutta step of length `h` with the input
/// and disturbance held (zero-order hold). The stages' trigonometry is
/// carried from the step's start by `rotate_trig` (fast.rs).
#[inline(always)]
pub fn rk4_step<T: Real>(
    x: &State<T>,
    u: &Input<T>,
    p: &VehicleParams<T>,
    dist: &Disturbance<T>,
    h: T,
) -> State<T> {
    rk4_step_coeffs(x, u, &Coefficients::new(p), dist, h)
}

/// One explicit Euler step (the published model's ode1), kept for comparison.
#[inline]
pub fn euler_step<T: Real>(
    x: &State<T>,
    u: &Input<T>,
    p: &VehicleParams<T>,
    dist: &Disturbance<T>,
    h: T,
) -> State<T> {
    x + dynamics(x, u, p, dist) * h
}

/// Fixed-step integration method of the plant.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum Integrator {
    /// Classical fourth-order Runge–Kutta.
    #[default]
    Rk4,
    /// Explicit Euler (Simulink's ode1, as the published model).
    Euler,
}

/// The plant over one control period as a simulator steps it: the
/// integrator with its sub-steps, then the ground if it is on. The
/// simulator's plant stage, the C interface's plant and the firmware-loop
/// example all step through [`PlantStep::advance`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlantStep {
    pub integrator: Integrator,
    /// Control period (s).
    pub ts: f64,
    pub substeps: u32,
    /// Hold the vehicle at z >= 0 (the ground).
    pub ground_clamp: bool,
}

impl PlantStep {
    /// The state one control period after `x` with `u` and `dist` held.
    #[inline(always)]
    pub fn advance<T: Real>(
        &self,
        x: &State<T>,
        u: &Input<T>,
        params: &VehicleParams<T>,
        dist: &Disturbance<T>,
    ) -> State<T> {
        let mut next = integrate_with(
            self.integrator,
            x,
            u,
            params,
            dist,
            T::lit(self.ts),
            self.substeps,
        );
        if self.ground_clamp {
            let z = next[idx::Z];
            next[idx::Z] = crate::real::select(z.simd_lt(T::zero()), T::zero, || z);
        }
        next
    }
}

/// Integrates over one control period `ts` with `substeps` RK4 sub-steps.
#[inline]
pub fn integrate<T: Real>(
    x: &State<T>,
    u: &Input<T>,
    p: &VehicleParams<T>,
    dist: &Disturbance<T>,
    ts: T,
    substeps: u32,
) -> State<T> {
    integrate_with(Integrator::Rk4, x, u, p, dist, ts, substeps)
}

/// Integrates over one control period with `substeps` steps of `method`.
/// (Inlined so that hsmc-sim's AVX2 copy of the loop compiles it for AVX2.)
#[inline(always)]
pub fn integrate_with<T: Real>(
    method: Integrator,
    x: &State<T>,
    u: &Input<T>,
    p: &VehicleParams<T>,
    dist: &Disturbance<T>,
    ts: T,
    substeps: u32,
) -> State<T> {
    let n = substeps.max(1);
    let h = ts / T::lit(f64::from(n));
    let c = Coefficients::new(p);
    let mut s = *x;
    match method {
        Integrator::Rk4 => {
            // Exact trigonometry once per period, carried through the sub-steps.
            let mut t = angle_trig(x);
            for _ in 0..n {
                rk4_step_trig(&mut s, u, &c, dist, h, &mut t);
            }
        }
        Integrator::Euler => {
            for _ in 0..n {
                s = euler_step(&s, u, p, dist, h);
            }
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn hover_is_an_equilibrium() {
        let p = VehicleParams::default();
        let x = State::zeros();
        let u = Input::new(p.hover_thrust(), 0.0, 0.0, 0.0);
        let xdot = dynamics(&x, &u, &p, &Disturbance::default());
        assert!(xdot.norm() < 1e-12, "{xdot}");
    }

    #[test]
    fn small_angle_signs_match_the_pd_reference_convention() {
        // For psi = 0: xdd ~ theta Fz/m and ydd ~ -phi Fz/m (paper-model.md §4).
        let p = VehicleParams::default();
        let fz = p.hover_thrust();
        let mut x = State::zeros();
        x[idx::THETA] = 0.01;
        let xdot = dynamics(
            &x,
            &Input::new(fz, 0.0, 0.0, 0.0),
            &p,
            &Disturbance::default(),
        );
        assert!(xdot[idx::XD] > 0.0);
        let mut x = State::zeros();
        x[idx::PHI] = 0.01;
        let xdot = dynamics(
            &x,
            &Input::new(fz, 0.0, 0.0, 0.0),
            &p,
            &Disturbance::default(),
        );
        assert!(xdot[idx::YD] < 0.0);
    }

    #[test]
    fn trig_rotation_matches_libm() {
        for &a in &[0.0, 0.3, -1.2, 2.9] {
            for &d in &[
                0.0, 1e-6, -3e-4, 0.0039, -0.004, 0.005, -0.0099, 0.0199, -0.02, 0.3,
            ] {
                let (s, c) = rotate_trig(sin_cos(a), d, a + d);
                let (s0, c0) = sin_cos(a + d);
                assert!(
                    (s - s0).abs() < 4e-16 && (c - c0).abs() < 4e-16,
                    "a {a} d {d}: {s} {s0} {c} {c0}"
                );
            }
        }
    }

    /// The sub-steps carry the trigonometry instead of recomputing it; the
    /// result equals sub-steps that each start from libm's sin/cos.
    #[test]
    fn carried_trigonometry_equals_fresh_trigonometry() {
        let p = VehicleParams::default();
        let mut x = State::zeros();
        x[idx::PHI] = 0.4;
        x[idx::THETA] = -0.3;
        x[idx::PSI] = 2.0;
        x[idx::PHID] = 3.0;
        x[idx::THETAD] = -2.5;
        x[idx::PSID] = 1.5;
        let u = Input::new(25.0, 0.01, -0.02, 0.005);
        let d = Disturbance::default();
        let carried = integrate(&x, &u, &p, &d, 0.01, 10);
        let mut fresh = x;
        for _ in 0..10 {
            fresh = rk4_step(&fresh, &u, &p, &d, 0.001);
        }
        assert!(
            (carried - fresh).amax() < 1e-15,
            "{}",
            (carried - fresh).amax()
        );
    }

    #[test]
    fn rk4_is_fourth_order() {
        // Error ratio when halving the step must approach 2^4 = 16.
        let p = VehicleParams::default();
        let mut x0 = State::zeros();
        x0[idx::PHI] = 0.3;
        x0[idx::THETA] = -0.2;
        x0[idx::PHID] = 1.0;
        x0[idx::THETAD] = -2.0;
        x0[idx::PSID] = 3.0;
        let u = Input::new(25.0, 1e-3, -1e-3, 2e-3);
        let d = Disturbance::default();
        let exact = integrate(&x0, &u, &p, &d, 0.2, 4096);
        let e1 = (integrate(&x0, &u, &p, &d, 0.2, 8) - exact).norm();
        let e2 = (integrate(&x0, &u, &p, &d, 0.2, 16) - exact).norm();
        let ratio = e1 / e2;
        assert!(ratio > 12.0 && ratio < 20.0, "ratio {ratio}");
    }

    #[test]
    fn affine_terms_reproduce_dynamics() {
        let p = VehicleParams::default();
        let mut x = State::zeros();
        for i in 0..12 {
            x[i] = 0.1 * (i as f64 + 1.0) * if i % 2 == 0 { 1.0 } else { -1.0 };
        }
        let u = Input::new(21.0, 0.002, -0.001, 0.003);
        let a = affine_terms(&x, &p, &p.inertia);
        let xdot = dynamics(&x, &u, &p, &Disturbance::default());
        for i in 0..3 {
            assert_relative_eq!(xdot[6 + i], a.f[i] + a.b[i] * u[0], epsilon = 1e-12);
            assert_relative_eq!(
                xdot[9 + i],
                a.f[3 + i] + a.b[3 + i] * u[1 + i],
                epsilon = 1e-12
            );
        }
    }
}
