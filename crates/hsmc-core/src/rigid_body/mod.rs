//! A rigid-body multirotor: position and velocity in a world frame with z
//! up, a unit quaternion body-to-world (scalar first: w, x, y, z), body
//! rates in a body frame (x forward, y left, z up) and the rotor speeds;
//! first-order motors; the aerodynamic wrench of RotorPy
//! (`rotorpy/vehicles/multirotor.py`, `Multirotor.compute_body_wrench` and
//! `_s_dot_fn`, commit 9b760b8). Where the paper's 12-state plant applies
//! thrust and torques instantly to Euler angles, this one is the vehicle a
//! controller built on that model meets.
//!
//! Generic over the float type (f64, f32, the SIMD lanes) and fixed-size:
//! no allocation, `no_std`.

use crate::model::Disturbance;
use crate::quat::{euler_state_of, from_euler_angles, quaternion_rate, rotation};
use crate::real::{clamp, Real};
use crate::{idx, Input, State};
use nalgebra::{Matrix3, Matrix4, Vector3};

pub mod airframes;

/// An airframe of `N` rotors, all thrusting along body z.
///
/// The inertia and the motor time constant are private, each with what is
/// derived from it (the inverse, whether the motors lag): outside this
/// module they change only through [`Airframe::with_inertia`] and
/// [`Airframe::with_tau_m`], which keep the two together.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Airframe<T: Real = f64, const N: usize = 4> {
    /// Mass m (kg).
    pub mass: T,
    /// Gravity g (m/s²).
    pub gravity: T,
    /// Inertia tensor about the centre of mass in the body frame (kg·m²).
    inertia: Matrix3<T>,
    /// Its inverse.
    inertia_inv: Matrix3<T>,
    /// Rotor hub positions r_i from the centre of mass, body frame (m).
    pub rotor_pos: [Vector3<T>; N],
    /// Spin directions d_i = ±1: the sign of rotor i's yaw torque.
    pub rotor_dir: [T; N],
    /// Thrust coefficient k_η: T_i = k_η ω_i² (N/(rad/s)²).
    pub k_eta: T,
    /// Yaw-torque coefficient k_m: d_i k_m ω_i² (N·m/(rad/s)²).
    pub k_m: T,
    /// In-plane rotor drag coefficient k_d (kg/rad).
    pub k_d: T,
    /// Induced-inflow (axial rotor drag) coefficient k_z (kg/rad).
    pub k_z: T,
    /// Translational lift coefficient k_h (kg/m).
    pub k_h: T,
    /// Flapping moment coefficient k_flap (kg·m/rad).
    pub k_flap: T,
    /// Parasitic drag coefficients (c_Dx, c_Dy, c_Dz) (N/(m/s)²).
    pub c_d: Vector3<T>,
    /// The paper's linear translational drag (Kdx, Kdy, Kdz) on the world
    /// airspeed (N·s/m); zero for RotorPy's airframes.
    pub linear_drag: Vector3<T>,
    /// Motor time constant τ_m (s).
    tau_m: T,
    /// `tau_m > 0`; without lag a rotor takes its clamped command at once.
    motor_lag: bool,
    /// Rotor speed range (rad/s) the motors clamp their command to.
    pub omega_min: T,
    pub omega_max: T,
    /// The aerodynamic terms (parasitic and rotor drag, flapping, lift).
    pub aero: bool,
}

impl<T: Real, const N: usize> Airframe<T, N> {
    /// Inertia tensor about the centre of mass in the body frame (kg·m²).
    pub fn inertia(&self) -> &Matrix3<T> {
        &self.inertia
    }

    /// The inverse of [`Self::inertia`].
    pub fn inertia_inv(&self) -> &Matrix3<T> {
        &self.inertia_inv
    }

    /// Motor time constant τ_m (s).
    pub fn tau_m(&self) -> T {
        self.tau_m
    }

    /// Whether the motors lag (τ_m > 0); without lag a rotor takes its
    /// clamped command at once.
    pub fn motor_lag(&self) -> bool {
        self.motor_lag
    }
}

impl<const N: usize> Airframe<f64, N> {
    /// The airframe with inertia `j`; None if `j` is not invertible.
    pub fn with_inertia(mut self, j: Matrix3<f64>) -> Option<Self> {
        self.inertia_inv = j.try_inverse()?;
        self.inertia = j;
        Some(self)
    }

    /// The airframe with motor time constant `tau_m` (s; 0 for no lag).
    pub fn with_tau_m(mut self, tau_m: f64) -> Self {
        self.tau_m = tau_m;
        self.motor_lag = tau_m > 0.0;
        self
    }

    /// The same airframe in another float type.
    pub fn cast<T: Real>(&self) -> Airframe<T, N> {
        let v = |v: &Vector3<f64>| v.map(T::lit);
        Airframe {
            mass: T::lit(self.mass),
            gravity: T::lit(self.gravity),
            inertia: self.inertia.map(T::lit),
            inertia_inv: self.inertia_inv.map(T::lit),
            rotor_pos: self.rotor_pos.each_ref().map(v),
            rotor_dir: self.rotor_dir.map(T::lit),
            k_eta: T::lit(self.k_eta),
            k_m: T::lit(self.k_m),
            k_d: T::lit(self.k_d),
            k_z: T::lit(self.k_z),
            k_h: T::lit(self.k_h),
            k_flap: T::lit(self.k_flap),
            c_d: v(&self.c_d),
            linear_drag: v(&self.linear_drag),
            tau_m: T::lit(self.tau_m),
            motor_lag: self.tau_m > 0.0,
            omega_min: T::lit(self.omega_min),
            omega_max: T::lit(self.omega_max),
            aero: self.aero,
        }
    }

    /// The rotor speed at which the rotors together carry the weight
    /// (hover without aerodynamics).
    pub fn hover_speed(&self) -> f64 {
        libm::sqrt(self.mass * self.gravity / (N as f64 * self.k_eta))
    }
}

#[cfg(feature = "simd")]
impl<L: crate::real::Lanes, const N: usize> Airframe<L, N> {
    /// Lane `l` of every parameter is `of(l)`'s (a batch whose runs fly
    /// perturbed plants); `motor_lag` and `aero` are lane 0's, which the
    /// lanes of a batch share.
    pub fn from_lanes(of: impl Fn(usize) -> Airframe<f64, N>) -> Self {
        let f = |g: &dyn Fn(&Airframe<f64, N>) -> f64| L::from_lanes(|l| g(&of(l)));
        let m3 = |g: &dyn Fn(&Airframe<f64, N>) -> Matrix3<f64>| {
            Matrix3::from_fn(|r, c| f(&|a| g(a)[(r, c)]))
        };
        let v3 = |g: &dyn Fn(&Airframe<f64, N>) -> Vector3<f64>| {
            Vector3::from_fn(|i, _| f(&|a| g(a)[i]))
        };
        let first = of(0);
        Airframe {
            mass: f(&|a| a.mass),
            gravity: f(&|a| a.gravity),
            inertia: m3(&|a| a.inertia),
            inertia_inv: m3(&|a| a.inertia_inv),
            rotor_pos: core::array::from_fn(|i| v3(&|a| a.rotor_pos[i])),
            rotor_dir: core::array::from_fn(|i| f(&|a| a.rotor_dir[i])),
            k_eta: f(&|a| a.k_eta),
            k_m: f(&|a| a.k_m),
            k_d: f(&|a| a.k_d),
            k_z: f(&|a| a.k_z),
            k_h: f(&|a| a.k_h),
            k_flap: f(&|a| a.k_flap),
            c_d: v3(&|a| a.c_d),
            linear_drag: v3(&|a| a.linear_drag),
            tau_m: f(&|a| a.tau_m),
            motor_lag: first.motor_lag,
            omega_min: f(&|a| a.omega_min),
            omega_max: f(&|a| a.omega_max),
            aero: first.aero,
        }
    }
}

impl Airframe<f64, 4> {
    /// The allocation matrix A of [Fz, Mx, My, Mz] = A [ω_1², .., ω_4²]
    /// without aerodynamics: column i is (k_η, k_η y_i, −k_η x_i, d_i k_m),
    /// from the rotor positions, directions and coefficients.
    pub fn allocation(&self) -> Matrix4<f64> {
        Matrix4::from_fn(|row, i| {
            let r = &self.rotor_pos[i];
            match row {
                0 => self.k_eta,
                1 => self.k_eta * r[1],
                2 => -self.k_eta * r[0],
                _ => self.rotor_dir[i] * self.k_m,
            }
        })
    }

    /// A⁻¹, which turns a wrench into rotor speed squares; None if the
    /// rotors cannot produce every wrench (a degenerate layout).
    pub fn allocation_inverse(&self) -> Option<Matrix4<f64>> {
        self.allocation().try_inverse()
    }
}

/// The rotor speeds (rad/s) that produce the wrench `u` = [Fz, C1, C2, C3]
/// through the inverse allocation `inv`; a negative square (a wrench the
/// rotors cannot produce) gives 0.
#[inline(always)]
pub fn rotor_speed_commands<T: Real>(inv: &Matrix4<T>, u: &Input<T>) -> [T; 4] {
    let w2 = inv * u;
    core::array::from_fn(|i| w2[i].max(T::zero()).sqrt())
}

/// The state of a rigid-body multirotor, or its time derivative.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RigidState<T: Real = f64, const N: usize = 4> {
    /// Position in the world frame (m).
    pub pos: Vector3<T>,
    /// Velocity in the world frame (m/s).
    pub vel: Vector3<T>,
    /// Unit quaternion body-to-world, scalar first (w, x, y, z).
    pub q: [T; 4],
    /// Body rates Ω (rad/s).
    pub omega: Vector3<T>,
    /// Rotor speeds ω_i (rad/s).
    pub rotors: [T; N],
}

impl<T: Real, const N: usize> RigidState<T, N> {
    /// At rest at `pos`, level, rotors at `rotor_speed`.
    pub fn at_rest(pos: Vector3<T>, rotor_speed: T) -> Self {
        Self {
            pos,
            vel: Vector3::zeros(),
            q: [T::lit(1.0), T::zero(), T::zero(), T::zero()],
            omega: Vector3::zeros(),
            rotors: [rotor_speed; N],
        }
    }

    /// `self + h d` component by component.
    #[inline(always)]
    fn plus(&self, h: T, d: &Self) -> Self {
        let mut q = self.q;
        for (q, dq) in q.iter_mut().zip(d.q) {
            *q += h * dq;
        }
        let mut rotors = self.rotors;
        for (w, dw) in rotors.iter_mut().zip(d.rotors) {
            *w += h * dw;
        }
        Self {
            pos: self.pos + d.pos * h,
            vel: self.vel + d.vel * h,
            q,
            omega: self.omega + d.omega * h,
            rotors,
        }
    }

    /// The quaternion scaled back to unit norm.
    #[inline(always)]
    fn normalized(mut self) -> Self {
        let [w, x, y, z] = self.q;
        let inv = T::lit(1.0) / (w * w + x * x + y * y + z * z).sqrt();
        self.q = self.q.map(|c| c * inv);
        self
    }
}

/// The force and moment on the body, in the body frame, of rotors at
/// `rotors` (rad/s) with body rates `omega` and body airspeed `v_air`:
/// RotorPy's `compute_body_wrench`. Thrust T_i = k_η ω_i² along body z; with
/// `aero`, parasitic drag D = −‖v_a‖ diag(c_D) v_a at the centre of mass,
/// rotor drag H_i = −ω_i diag(k_d, k_d, k_z) v_i at each hub (v_i = v_a +
/// Ω × r_i), flapping moment −k_flap ω_i (v_i × e_z) and translational lift
/// T_i += k_h (v_i,x² + v_i,y²). F = Σ(T_i e_z + H_i) + D, M = Σ r_i ×
/// (T_i e_z + H_i) + Σ d_i k_m ω_i² e_z + Σ M_flap,i.
#[inline(always)]
pub fn body_wrench<T: Real, const N: usize>(
    a: &Airframe<T, N>,
    omega: &Vector3<T>,
    rotors: &[T; N],
    v_air: &Vector3<T>,
) -> (Vector3<T>, Vector3<T>) {
    let mut force = Vector3::zeros();
    let mut moment = Vector3::zeros();
    if a.aero {
        let speed = v_air.dot(v_air).sqrt();
        force -= v_air.component_mul(&a.c_d) * speed;
    }
    for i in 0..N {
        let w = rotors[i];
        let r = &a.rotor_pos[i];
        let mut f = Vector3::new(T::zero(), T::zero(), a.k_eta * w * w);
        if a.aero {
            let v = v_air + omega.cross(r);
            f[2] += a.k_h * (v[0] * v[0] + v[1] * v[1]);
            f -= Vector3::new(a.k_d * v[0], a.k_d * v[1], a.k_z * v[2]) * w;
            // -k_flap ω_i (v_i × e_z) = -k_flap ω_i (v_y, -v_x, 0).
            moment -= Vector3::new(v[1], -v[0], T::zero()) * (a.k_flap * w);
        }
        moment += r.cross(&f);
        moment[2] += a.rotor_dir[i] * a.k_m * w * w;
        force += f;
    }
    (force, moment)
}

/// The time derivative of `s` with rotor commands `cmd` (rad/s, clamped to
/// the motors' range), the world-frame wind `wind` (m/s) and an external
/// force (world frame, N) and torque (body frame, N·m) `ext`, as the paper
/// plant adds its disturbance (`Disturbance::default()` for none):
/// RotorPy's `_s_dot_fn` without the ground. v̇ = (R F − K_lin (v − w) +
/// F_ext)/m − g e_z, Ω̇ = J⁻¹(M + M_ext − Ω × JΩ), q̇ = ½ q ⊗ (0, Ω),
/// ω̇_i = (ω_cmd,i − ω_i)/τ_m.
#[inline(always)]
pub fn derivative<T: Real, const N: usize>(
    a: &Airframe<T, N>,
    s: &RigidState<T, N>,
    cmd: &[T; N],
    wind: &Vector3<T>,
    ext: &Disturbance<T>,
) -> RigidState<T, N> {
    let r = rotation(&s.q);
    let air_world = s.vel - wind;
    let v_air = r.transpose() * air_world;
    let (f_body, m_body) = body_wrench(a, &s.omega, &s.rotors, &v_air);
    let f_world = r * f_body - a.linear_drag.component_mul(&air_world) + Vector3::from(ext.force);
    let mut acc = f_world / a.mass;
    acc[2] -= a.gravity;
    let j_omega = a.inertia * s.omega;
    let moment = m_body + Vector3::from(ext.torque);
    let omega_dot = a.inertia_inv * (moment - s.omega.cross(&j_omega));
    let mut rotors = [T::zero(); N];
    if a.motor_lag {
        for ((d, c), w) in rotors.iter_mut().zip(cmd).zip(&s.rotors) {
            *d = (clamp(*c, a.omega_min, a.omega_max) - *w) / a.tau_m;
        }
    }
    RigidState {
        pos: s.vel,
        vel: acc,
        q: quaternion_rate(&s.q, &s.omega),
        omega: omega_dot,
        rotors,
    }
}

/// The number of RK4 sub-steps that keeps each at most `max_substep`
/// seconds within a period `dt`.
pub fn substeps_for(dt: f64, max_substep: f64) -> usize {
    libm::ceil(dt / max_substep - 1e-9).max(1.0) as usize
}

/// One period `dt` with `cmd`, `wind` and `ext` held ([`derivative`]):
/// `substeps` classical RK4 steps, the quaternion renormalised after each.
/// Without motor lag the rotors take their clamped command at the start of
/// the period.
#[inline(always)]
pub fn step<T: Real, const N: usize>(
    a: &Airframe<T, N>,
    s: &RigidState<T, N>,
    cmd: &[T; N],
    wind: &Vector3<T>,
    ext: &Disturbance<T>,
    dt: T,
    substeps: usize,
) -> RigidState<T, N> {
    let mut x = *s;
    if !a.motor_lag {
        x.rotors = cmd.map(|c| clamp(c, a.omega_min, a.omega_max));
    }
    let h = dt / T::lit(substeps as f64);
    let half = h * T::lit(0.5);
    let sixth = h / T::lit(6.0);
    let two = T::lit(2.0);
    for _ in 0..substeps {
        let k1 = derivative(a, &x, cmd, wind, ext);
        let k2 = derivative(a, &x.plus(half, &k1), cmd, wind, ext);
        let k3 = derivative(a, &x.plus(half, &k2), cmd, wind, ext);
        let k4 = derivative(a, &x.plus(h, &k3), cmd, wind, ext);
        let sum = k1.plus(two, &k2).plus(two, &k3).plus(T::lit(1.0), &k4);
        x = x.plus(sixth, &sum).normalized();
    }
    x
}

/// The 12 Euler quantities of the body's state ([`crate::quat::euler_state_of`]).
#[inline(always)]
pub fn euler_state<T: Real, const N: usize>(s: &RigidState<T, N>) -> State<T> {
    euler_state_of(&s.pos, &s.vel, &s.q, &s.omega)
}

/// The rigid-body state of the 12 Euler quantities `e` (the inverse of
/// [`euler_state`] away from θ = ±π/2), rotors at `rotor_speed`: the ZYX
/// quaternion and the body rates Ω = W(φ, θ)⁻¹ [φ̇, θ̇, ψ̇].
#[inline(always)]
pub fn from_euler<T: Real, const N: usize>(e: &State<T>, rotor_speed: T) -> RigidState<T, N> {
    let q = from_euler_angles(e[idx::PHI], e[idx::THETA], e[idx::PSI]);
    let (sphi, cphi) = e[idx::PHI].sin_cos();
    let (sth, cth) = e[idx::THETA].sin_cos();
    let (pd, td, yd) = (e[idx::PHID], e[idx::THETAD], e[idx::PSID]);
    RigidState {
        pos: Vector3::new(e[idx::X], e[idx::Y], e[idx::Z]),
        vel: Vector3::new(e[idx::XD], e[idx::YD], e[idx::ZD]),
        q,
        omega: Vector3::new(
            pd - sth * yd,
            cphi * td + sphi * cth * yd,
            cphi * cth * yd - sphi * td,
        ),
        rotors: [rotor_speed; N],
    }
}

#[cfg(test)]
mod airframe_tests;
#[cfg(test)]
mod precision_tests;
#[cfg(test)]
mod tests;
