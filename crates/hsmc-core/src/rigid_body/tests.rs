use super::airframes::{crazyflie, hummingbird, paper_plus};
use super::*;
use crate::mixer::wrench_from_rotor_squares;
use crate::params::{RotorParams, VehicleParams};
use crate::{Input, State};
use std::vec::Vec;

/// One period without wind or an external force.
fn calm(a: &Airframe, s: &RigidState, cmd: &[f64; 4], dt: f64, substeps: usize) -> RigidState {
    step(
        a,
        s,
        cmd,
        &Vector3::zeros(),
        &Disturbance::default(),
        dt,
        substeps,
    )
}

fn paper() -> Airframe {
    paper_plus(&VehicleParams::default(), &RotorParams::default())
}

/// A tumbling, moving state away from every symmetry.
pub(super) fn moving(a: &Airframe) -> RigidState {
    let h = a.hover_speed();
    let n = (0.3f64 * 0.3 + 0.1 * 0.1 + 0.2 * 0.2 + 1.0).sqrt();
    RigidState {
        pos: Vector3::new(1.0, -2.0, 3.0),
        vel: Vector3::new(2.0, -1.0, 0.5),
        q: [1.0 / n, 0.3 / n, -0.1 / n, 0.2 / n],
        omega: Vector3::new(0.4, -0.7, 0.25),
        rotors: [0.9 * h, 1.05 * h, 1.1 * h, 0.95 * h],
    }
}

fn max_abs(s: &RigidState) -> f64 {
    let mut m: f64 = 0.0;
    for v in s.pos.iter().chain(s.vel.iter()).chain(s.omega.iter()) {
        m = m.max(v.abs());
    }
    for v in s.q.iter().chain(s.rotors.iter()) {
        m = m.max(v.abs());
    }
    m
}

fn diff(a: &RigidState, b: &RigidState) -> f64 {
    max_abs(&a.plus(-1.0, b))
}

#[test]
fn hover_is_an_equilibrium() {
    for a in [crazyflie(), hummingbird(), paper()] {
        let h = a.hover_speed();
        let s = RigidState::at_rest(Vector3::new(0.0, 0.0, 1.0), h);
        let d = derivative(&a, &s, &[h; 4], &Vector3::zeros(), &Disturbance::default());
        assert!(max_abs(&d) < 1e-12, "{d:?}");
        // Off hover it is not: 1 % more speed climbs at 2.01 % of g.
        let faster = RigidState::at_rest(s.pos, 1.01 * h);
        let up = derivative(
            &a,
            &faster,
            &[1.01 * h; 4],
            &Vector3::zeros(),
            &Disturbance::default(),
        );
        assert!(
            (up.vel[2] / a.gravity - 0.0201).abs() < 1e-9,
            "{}",
            up.vel[2]
        );
    }
}

/// The paper's airframe in its "+" layout gives the paper's mixer.
#[test]
fn the_plus_layout_is_the_papers_mixer() {
    let a = paper();
    let w = [700.0, 760.0, 720.0, 790.0];
    let (f, m) = body_wrench(
        &a,
        &Vector3::new(0.3, -0.2, 0.1),
        &w,
        &Vector3::new(1.0, 2.0, 3.0),
    );
    let u = wrench_from_rotor_squares(&RotorParams::default(), &w.map(|v| v * v));
    assert_eq!((f[0], f[1]), (0.0, 0.0));
    for (got, want) in [f[2], m[0], m[1], m[2]].iter().zip(u.iter()) {
        assert!(
            (got - want).abs() <= 1e-12 * want.abs().max(1.0),
            "{got} {want}"
        );
    }
}

/// RotorPy's `compute_body_wrench` written as it is there, with hat maps
/// and matrices, for the hand-checked comparison.
fn rotorpy_wrench(a: &Airframe, omega: &Vector3<f64>, w: &[f64; 4], va: &Vector3<f64>) -> [f64; 6] {
    let hat = |v: &Vector3<f64>| Matrix3::new(0.0, -v[2], v[1], v[2], 0.0, -v[0], -v[1], v[0], 0.0);
    let rotor_drag = Matrix3::from_diagonal(&Vector3::new(a.k_d, a.k_d, a.k_z));
    let drag = Matrix3::from_diagonal(&a.c_d);
    let e3 = Vector3::new(0.0, 0.0, 1.0);
    let d = -va.norm() * (drag * va);
    let (mut f, mut m) = (d, Vector3::zeros());
    for i in 0..4 {
        let local = va + hat(omega) * a.rotor_pos[i];
        let t = e3 * (a.k_eta * w[i] * w[i] + a.k_h * (local[0] * local[0] + local[1] * local[1]));
        let h = -w[i] * (rotor_drag * local);
        let flap = -a.k_flap * w[i] * (hat(&local) * e3);
        m += -(hat(&a.rotor_pos[i]).transpose() * (t + h))
            + a.rotor_dir[i] * a.k_m * w[i] * w[i] * e3
            + flap;
        f += t + h;
    }
    [f[0], f[1], f[2], m[0], m[1], m[2]]
}

#[test]
fn the_wrench_is_rotorpys() {
    let mut flapping = hummingbird();
    flapping.k_flap = 2e-6; // RotorPy's airframes have none; test the term anyway
    let omega = Vector3::new(0.5, -1.2, 0.8);
    let w = [400.0, 450.0, 500.0, 550.0];
    let va = Vector3::new(3.0, -2.0, 1.5);
    for a in [crazyflie(), hummingbird(), flapping] {
        let (f, m) = body_wrench(&a, &omega, &w, &va);
        let want = rotorpy_wrench(&a, &omega, &w, &va);
        for (got, want) in [f[0], f[1], f[2], m[0], m[1], m[2]].iter().zip(want) {
            assert!(
                (got - want).abs() <= 1e-12 * want.abs().max(1e-3),
                "{got} {want}"
            );
        }
    }
    // A few numbers by hand (Hummingbird): thrust k_η ω² summed, the
    // parasitic drag on z -c_Dz |v_a| v_z, and the rotor drag's x sum.
    let a = hummingbird();
    let (f, _) = body_wrench(&a, &Vector3::zeros(), &w, &va);
    let thrust =
        5.57e-6 * (400.0f64.powi(2) + 450.0f64.powi(2) + 500.0f64.powi(2) + 550.0f64.powi(2));
    let speed = (9.0f64 + 4.0 + 2.25).sqrt();
    let lift = 4.0 * 3.39e-3 * (9.0 + 4.0);
    let fz = thrust + lift - 1e-2 * speed * 1.5 - 2.32e-4 * 1.5 * 1900.0;
    let fx = -0.5e-2 * speed * 3.0 - 1.19e-4 * 3.0 * 1900.0;
    assert!(
        (f[2] - fz).abs() < 1e-12 && (f[0] - fx).abs() < 1e-12,
        "{f:?} {fz} {fx}"
    );
}

#[test]
fn rk4_is_fourth_order() {
    let a = hummingbird();
    let s = moving(&a);
    let cmd = [480.0, 430.0, 520.0, 450.0];
    let wind = Vector3::new(1.0, 0.5, 0.0);
    let fine = step(&a, &s, &cmd, &wind, &Disturbance::default(), 0.02, 1024);
    let e1 = diff(
        &step(&a, &s, &cmd, &wind, &Disturbance::default(), 0.02, 16),
        &fine,
    );
    let e2 = diff(
        &step(&a, &s, &cmd, &wind, &Disturbance::default(), 0.02, 32),
        &fine,
    );
    // Halving the step divides the error by 2⁴ = 16 (sub-steps of 1.25 and
    // 0.625 ms, inside the motors' 5 ms time constant; the renormalisation
    // leaves the ratio within 12..20).
    assert!(e1 / e2 > 12.0 && e1 / e2 < 20.0, "{e1} {e2}");
}

#[test]
fn the_quaternion_stays_unit() {
    let a = hummingbird();
    let mut s = moving(&a);
    let cmd = [520.0, 430.0, 480.0, 450.0]; // tumbles
    for _ in 0..1000 {
        s = calm(&a, &s, &cmd, 0.01, 10);
        let [w, x, y, z] = s.q;
        assert!(((w * w + x * x + y * y + z * z).sqrt() - 1.0).abs() < 1e-12);
    }
    assert!(s.omega.norm() > 1.0, "the vehicle tumbles: {:?}", s.omega);
}

/// Without forces and torques the rotational energy and the angular
/// momentum in the world frame are constants of the motion.
#[test]
fn torque_free_motion_keeps_energy_and_momentum() {
    let mut a = hummingbird();
    a.aero = false;
    a.gravity = 0.0;
    a = a
        .with_inertia(Matrix3::new(
            3.6e-3, 1e-4, -2e-4, 1e-4, 4.1e-3, 3e-4, -2e-4, 3e-4, 7.0e-3,
        ))
        .unwrap();
    let mut s = RigidState::at_rest(Vector3::zeros(), 0.0);
    s.omega = Vector3::new(1.0, 2.0, 3.0); // near the intermediate axis: it tumbles
    let energy = |s: &RigidState| 0.5 * s.omega.dot(&(a.inertia * s.omega));
    let momentum = |s: &RigidState| rotation(&s.q) * (a.inertia * s.omega);
    let (e0, l0) = (energy(&s), momentum(&s));
    for _ in 0..1000 {
        s = calm(&a, &s, &[0.0; 4], 0.01, 10);
    }
    // 10 s at 1 ms sub-steps: RK4's drift, far above rounding.
    assert!((energy(&s) - e0).abs() < 1e-10 * e0, "{} {e0}", energy(&s));
    assert!((momentum(&s) - l0).norm() < 1e-10 * l0.norm());
    assert!(
        (s.omega - Vector3::new(1.0, 2.0, 3.0)).norm() > 0.1,
        "the rates change"
    );
}

#[test]
fn a_motor_step_reaches_63_percent_at_tau() {
    let a = crazyflie();
    let mut s = RigidState::at_rest(Vector3::zeros(), 0.0);
    let cmd = [1000.0, 1000.0, 1000.0, 1000.0];
    // 72 steps of 1 ms: τ_m.
    for _ in 0..72 {
        s = calm(&a, &s, &cmd, 0.001, 1);
    }
    let want = 1000.0 * (1.0 - (-1.0f64).exp());
    assert!((s.rotors[0] - want).abs() < 1e-6, "{} {want}", s.rotors[0]);
    // The command is clamped to the motors' range.
    let s = calm(&a, &s, &[9000.0; 4], 10.0, 10_000);
    assert!((s.rotors[0] - 2500.0).abs() < 1e-6);
}

/// With a linear drag only, level and thrust equal to the weight, the
/// horizontal velocity relaxes to the wind as w (1 − e^(−K t / m)).
#[test]
fn a_constant_wind_gives_the_analytic_drift() {
    let mut a = paper();
    a.linear_drag = Vector3::new(0.5, 0.25, 0.0);
    let h = a.hover_speed();
    let wind = Vector3::new(3.0, -2.0, 0.0);
    let mut s = RigidState::at_rest(Vector3::zeros(), h);
    for _ in 0..200 {
        s = step(&a, &s, &[h; 4], &wind, &Disturbance::default(), 0.01, 10);
    }
    for (i, k) in [(0, 0.5), (1, 0.25)] {
        let want = wind[i] * (1.0 - (-k * 2.0 / a.mass).exp());
        assert!((s.vel[i] - want).abs() < 1e-9, "{i}: {} {want}", s.vel[i]);
    }
    assert!(s.vel[2].abs() < 1e-9 && s.omega.norm() < 1e-12);
}

#[test]
fn euler_state_recovers_the_zyx_angles_and_their_rates() {
    let quat = |phi: f64, theta: f64, psi: f64| {
        let (sf, cf) = (0.5 * phi).sin_cos();
        let (st, ct) = (0.5 * theta).sin_cos();
        let (ss, cs) = (0.5 * psi).sin_cos();
        [
            cf * ct * cs + sf * st * ss,
            sf * ct * cs - cf * st * ss,
            cf * st * cs + sf * ct * ss,
            cf * ct * ss - sf * st * cs,
        ]
    };
    let a = hummingbird();
    let mut s = moving(&a);
    s.q = quat(0.3, -0.2, 2.5);
    let e = euler_state(&s);
    for (i, want) in [(idx::PHI, 0.3), (idx::THETA, -0.2), (idx::PSI, 2.5)] {
        assert!((e[i] - want).abs() < 1e-14, "{i}: {}", e[i]);
    }
    // R(q) is R_z(ψ) R_y(θ) R_x(φ): its third column is the paper's thrust direction.
    let d = crate::model::thrust_direction(0.3, -0.2, 2.5);
    let r = rotation(&s.q);
    for i in 0..3 {
        assert!((r[(i, 2)] - d[i]).abs() < 1e-14);
    }
    // The Euler rates are the angles' time derivatives (central difference
    // of the quaternion carried by the body rates alone).
    let dt = 1e-6;
    let spin = |s: &RigidState, h: f64| {
        let mut t = *s;
        let qd = quaternion_rate(&s.q, &s.omega);
        let mut q = s.q;
        for (q, d) in q.iter_mut().zip(qd) {
            *q += h * d;
        }
        t.q = q;
        euler_state(&t.normalized())
    };
    let (ahead, behind) = (spin(&s, dt), spin(&s, -dt));
    for (rate, angle) in [
        (idx::PHID, idx::PHI),
        (idx::THETAD, idx::THETA),
        (idx::PSID, idx::PSI),
    ] {
        let fd = (ahead[angle] - behind[angle]) / (2.0 * dt);
        assert!((e[rate] - fd).abs() < 1e-6, "{rate}: {} {fd}", e[rate]);
    }
    let pos: Vec<f64> = (0..3)
        .map(|i| e[idx::X + i] - s.pos[i] + e[idx::XD + i] - s.vel[i])
        .collect();
    assert_eq!(pos, [0.0; 3]);
}

/// The paper's airframe as a rigid body against the paper's plant, in the
/// 12 Euler quantities: the same translational dynamics at any attitude;
/// the same rotational dynamics at a level attitude up to the Euler
/// kinematics the paper leaves out (it integrates the body-rate equations
/// as if they were the Euler angles'), which at φ = θ = 0 are
/// φ̈ − ṗ = q r, θ̈ − q̇ = −p r, ψ̈ − ṙ = p q.
#[test]
fn the_paper_airframe_differs_from_the_paper_plant_by_the_euler_kinematics() {
    use crate::model::{dynamics, Disturbance};
    let a = paper();
    let (v, rp) = (VehicleParams::default(), RotorParams::default());
    let w = [700.0, 760.0, 720.0, 790.0];
    let u = wrench_from_rotor_squares(&rp, &w.map(|x| x * x));
    let euler_rate = |s: &RigidState| {
        let d = derivative(&a, s, &w, &Vector3::zeros(), &Disturbance::default());
        let h = 1e-6;
        let (ahead, behind) = (euler_state(&s.plus(h, &d)), euler_state(&s.plus(-h, &d)));
        (ahead - behind) / (2.0 * h)
    };
    let mut s = RigidState::at_rest(Vector3::new(1.0, 2.0, 3.0), 0.0);
    s.vel = Vector3::new(0.5, -0.3, 0.2);
    s.rotors = w;
    let (sy, cy) = (0.35f64).sin_cos(); // yawed, level
    s.q = [cy, 0.0, 0.0, sy];
    for omega in [Vector3::zeros(), Vector3::new(0.3, -0.5, 0.7)] {
        s.omega = omega;
        let got = euler_rate(&s);
        let want = dynamics(&euler_state(&s), &u, &v, &Disturbance::default());
        let (p, q, r) = (omega[0], omega[1], omega[2]);
        let kinematic = [q * r, -p * r, p * q];
        for i in 0..12 {
            let extra = if i >= idx::PHID {
                kinematic[i - idx::PHID]
            } else {
                0.0
            };
            assert!(
                (got[i] - want[i] - extra).abs() < 1e-5,
                "{i}: {} {} {extra}",
                got[i],
                want[i]
            );
        }
    }
    // Tilted, the translational part still agrees.
    s.q = [0.98, 0.1, -0.15, 0.05];
    s = s.normalized();
    let (got, want) = (
        euler_rate(&s),
        dynamics(&euler_state(&s), &u, &v, &Disturbance::default()),
    );
    for i in [idx::XD, idx::YD, idx::ZD] {
        assert!(
            (got[i] - want[i]).abs() < 1e-6,
            "{i}: {} {}",
            got[i],
            want[i]
        );
    }
}

#[test]
fn the_allocation_inverts_the_wrench() {
    use crate::mixer::rotor_squares_from_wrench;
    let u = Input::new(20.0, 0.05, -0.03, 0.002);
    let inv = paper().allocation_inverse().unwrap();
    let w = rotor_speed_commands(&inv, &u);
    let want = rotor_squares_from_wrench(&RotorParams::default(), &u);
    for (w, want) in w.iter().zip(want) {
        assert!((w * w - want).abs() < 1e-9 * want, "{w} {want}");
    }
    // The X airframes: the commanded speeds give the wrench back.
    for a in [crazyflie(), hummingbird()] {
        let hover = a.mass * a.gravity;
        let u = Input::new(
            1.1 * hover,
            0.02 * hover * 0.05,
            -0.01 * hover * 0.05,
            1e-4 * hover * 0.05,
        );
        let w = rotor_speed_commands(&a.allocation_inverse().unwrap(), &u);
        let (f, m) = body_wrench(&a, &Vector3::zeros(), &w, &Vector3::zeros());
        for (got, want) in [f[2], m[0], m[1], m[2]].iter().zip(u.iter()) {
            assert!((got - want).abs() < 1e-12 * hover, "{got} {want}");
        }
    }
    // A wrench the rotors cannot make: the negative squares are zero speeds.
    let w = rotor_speed_commands(&inv, &Input::new(1.0, 5.0, 0.0, 0.0));
    assert_eq!(w[1], 0.0);
}

#[test]
fn from_euler_inverts_euler_state() {
    let e = State::from_column_slice(&[
        1.0, -2.0, 3.0, 0.3, -0.2, 2.5, 0.4, 0.5, -0.6, 0.7, -0.8, 0.9,
    ]);
    let s: RigidState = from_euler(&e, 500.0);
    let back = euler_state(&s);
    for i in 0..12 {
        assert!((back[i] - e[i]).abs() < 1e-14, "{i}: {} {}", back[i], e[i]);
    }
    assert_eq!(s.rotors, [500.0; 4]);
}

/// Sub-steps: the fewest that keep each at most `max_substep` long (a
/// period a hair over a whole multiple, from rounding, needs no extra
/// one), at least one.
#[test]
fn substeps_keep_each_within_the_longest() {
    assert_eq!(substeps_for(0.01, 0.001), 10);
    assert_eq!(substeps_for(0.01, 0.003), 4);
    assert_eq!(substeps_for(0.01 + 1e-15, 0.001), 10);
    assert_eq!(substeps_for(0.002, 0.01), 1);
    assert_eq!(substeps_for(0.0105, 0.001), 11);
}

/// An airframe with no motor time constant has no motor lag (the speeds
/// follow the command at once) rather than a division by zero.
#[test]
fn no_motor_time_constant_means_no_motor_lag() {
    let a = hummingbird().with_tau_m(0.0);
    assert!(!a.motor_lag() && !a.cast::<f32>().motor_lag());
    assert!(hummingbird().cast::<f64>().motor_lag());
    assert!(a.with_tau_m(0.02).motor_lag());
}
