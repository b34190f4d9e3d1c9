//! The speed kernel of the plant: the right-hand side with the constants
//! folded (no division), the angles' sines and cosines carried through the
//! RK4 stages and sub-steps by the addition formulas. It is tested equal to
//! the plant as printed ([`super::equations`]) to rounding.

use super::Disturbance;
use crate::math::sin_cos;
use crate::params::VehicleParams;
use crate::real::{select, Real};
use crate::{idx, Input, State};

/// `(sin, cos)` of the three Euler angles of a state.
pub type AngleTrig<T> = [(T, T); 3];

#[inline(always)]
pub(super) fn angle_trig<T: Real>(x: &State<T>) -> AngleTrig<T> {
    [
        sin_cos(x[idx::PHI]),
        sin_cos(x[idx::THETA]),
        sin_cos(x[idx::PSI]),
    ]
}

/// Largest |δ| for which [`small_sin_cos`] is exact to rounding.
pub(super) const SERIES_LIMIT: f64 = 0.004;

/// sin δ, cos δ by their Taylor series for |δ| ≤ [`SERIES_LIMIT`] (the
/// omitted terms δ⁷/5040 and δ⁸/40320 are below 1e-20).
#[inline(always)]
pub(super) fn small_sin_cos<T: Real>(delta: T) -> (T, T) {
    let d2 = delta * delta;
    // Horner form; reciprocals spelled out so the compiler multiplies.
    let sd = delta
        * (T::one() - d2 * (T::one() / T::lit(6.0)) * (T::one() - d2 * (T::one() / T::lit(20.0))));
    let cd = T::one()
        - d2 * T::lit(0.5)
            * (T::one()
                - d2 * (T::one() / T::lit(12.0)) * (T::one() - d2 * (T::one() / T::lit(30.0))));
    (sd, cd)
}

/// `(sin(a + δ), cos(a + δ))` from `(sin a, cos a)` by the addition formulas
/// with [`small_sin_cos`], so a stage or sub-step needs no new
/// trigonometric calls. Larger δ falls back to `sin_cos(a + δ)`.
#[inline(always)]
pub(super) fn rotate_trig<T: Real>((s, c): (T, T), delta: T, angle: T) -> (T, T) {
    let far = delta.abs().simd_gt(T::lit(SERIES_LIMIT));
    if T::all_lanes(far) {
        return sin_cos(angle);
    }
    let (sd, cd) = small_sin_cos(delta);
    let near = (s * cd + c * sd, c * cd - s * sd);
    if !T::any_lane(far) {
        return near;
    }
    // Lanes disagree: each takes its own branch.
    let (fs, fc) = sin_cos(angle);
    (select(far, || fs, || near.0), select(far, || fc, || near.1))
}

/// Trigonometry of the stage state `xs = x + scale k` from that of `x`
/// (the angle increments are `scale` times the angle rates in `k`).
#[inline(always)]
pub(super) fn stage_trig<T: Real>(
    t0: &AngleTrig<T>,
    k: &State<T>,
    scale: T,
    xs: &State<T>,
) -> AngleTrig<T> {
    let mut t = *t0;
    for i in 0..3 {
        t[i] = rotate_trig(t0[i], scale * k[idx::PHI + i], xs[idx::PHI + i]);
    }
    t
}

/// The plant's constants in the form the right-hand side uses, computed once
/// per control period so that no evaluation divides.
#[derive(Clone, Copy, Debug)]
pub(super) struct Coefficients<T: Real = f64> {
    pub(super) inv_m: T,
    pub(super) drag_over_m: [T; 3],
    pub(super) gravity: T,
    pub(super) inv_i: [T; 3],
    /// (Iyy - Izz)/Ixx, (Izz - Ixx)/Iyy, (Ixx - Iyy)/Izz.
    pub(super) gyro: [T; 3],
}

impl<T: Real> Coefficients<T> {
    #[inline]
    pub(super) fn new(p: &VehicleParams<T>) -> Self {
        let [ixx, iyy, izz] = p.inertia;
        let inv_m = T::one() / p.mass;
        Self {
            inv_m,
            drag_over_m: p.drag.map(|d| d * inv_m),
            gravity: p.gravity,
            inv_i: [T::one() / ixx, T::one() / iyy, T::one() / izz],
            gyro: [(iyy - izz) / ixx, (izz - ixx) / iyy, (ixx - iyy) / izz],
        }
    }
}

/// [`dynamics`] with the angles' sines and cosines and the constants given.
#[inline(always)]
pub(super) fn dynamics_trig<T: Real>(
    x: &State<T>,
    u: &Input<T>,
    c: &Coefficients<T>,
    dist: &Disturbance<T>,
    t: &AngleTrig<T>,
) -> State<T> {
    let [(sf, cf), (st, ct), (ss, cs)] = *t;
    let dir = [ss * sf + cs * st * cf, ss * st * cf - cs * sf, ct * cf];
    let rates = [x[idx::PHID], x[idx::THETAD], x[idx::PSID]];
    let gyro = [
        rates[1] * rates[2],
        rates[2] * rates[0],
        rates[0] * rates[1],
    ];
    let mut xdot = State::<T>::zeros();
    for i in 0..6 {
        xdot[i] = x[i + 6];
    }
    for i in 0..3 {
        xdot[6 + i] =
            -c.drag_over_m[i] * x[idx::XD + i] + (dir[i] * u[0] + dist.force[i]) * c.inv_m;
        xdot[9 + i] = gyro[i] * c.gyro[i] + (u[1 + i] + dist.torque[i]) * c.inv_i[i];
    }
    xdot[8] -= c.gravity;
    xdot
}

#[inline(always)]
pub(super) fn rk4_step_coeffs<T: Real>(
    x: &State<T>,
    u: &Input<T>,
    p: &Coefficients<T>,
    dist: &Disturbance<T>,
    h: T,
) -> State<T> {
    x + rk4_increment(x, u, p, dist, h, &angle_trig(x))
}

/// One RK4 step from `x` whose angles' trigonometry `t0` is known, in
/// place: `x` becomes the new state and `t0` its angles' trigonometry
/// (carried by [`rotate_trig`], so consecutive sub-steps call no
/// trigonometric function). In place, so that a lane type's state (768
/// bytes for eight lanes) is not copied back each sub-step.
#[inline(always)]
pub(super) fn rk4_step_trig<T: Real>(
    x: &mut State<T>,
    u: &Input<T>,
    p: &Coefficients<T>,
    dist: &Disturbance<T>,
    h: T,
    t0: &mut AngleTrig<T>,
) {
    let incr = rk4_increment(x, u, p, dist, h, t0);
    *x += incr;
    *t0 = stage_trig(t0, &incr, T::one(), x);
}

/// The RK4 increment `h (k1 + 2 k2 + 2 k3 + k4) / 6` from `x` whose angles'
/// trigonometry is `t0`.
#[inline(always)]
fn rk4_increment<T: Real>(
    x: &State<T>,
    u: &Input<T>,
    p: &Coefficients<T>,
    dist: &Disturbance<T>,
    h: T,
    t0: &AngleTrig<T>,
) -> State<T> {
    let k1 = dynamics_trig(x, u, p, dist, t0);
    let x2 = x + k1 * (T::lit(0.5) * h);
    let k2 = dynamics_trig(&x2, u, p, dist, &stage_trig(t0, &k1, T::lit(0.5) * h, &x2));
    let x3 = x + k2 * (T::lit(0.5) * h);
    let k3 = dynamics_trig(&x3, u, p, dist, &stage_trig(t0, &k2, T::lit(0.5) * h, &x3));
    let x4 = x + k3 * h;
    let k4 = dynamics_trig(&x4, u, p, dist, &stage_trig(t0, &k3, h, &x4));
    (k1 + k2 * T::lit(2.0) + k3 * T::lit(2.0) + k4) * (h / T::lit(6.0))
}
