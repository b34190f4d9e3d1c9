//! The airframes' nominal parameters, their X mixer and the yaw-first
//! desaturation of the real airframes.

/// The nominal parameters give the airframe back bit for bit, and the X
/// mixer is the airframe's own allocation.
#[test]
fn nominal_parameters_rebuild_the_airframe_and_its_mixer() {
    use super::airframes::{configured, nominal, of};
    use crate::mixer::{rotor_squares_from_wrench, wrench_from_rotor_squares};
    use crate::params::AirframeName;
    for name in [AirframeName::Crazyflie, AirframeName::Hummingbird] {
        let (v, r) = nominal(name);
        assert_eq!(configured(name, &v, &r), of(name), "{name:?}");
        let a = of(name);
        assert_eq!(v.fz_max, 4.0 * a.k_eta * a.omega_max * a.omega_max);
        let m = a.allocation();
        // Roll, pitch and yaw all non-zero (-0.3, 0.1, 0.9 of 1e6).
        let w2 = [1.1e6, 0.8e6, 1.3e6, 0.7e6].map(|x| x * (a.omega_max / 2500.0).powi(2));
        let u = wrench_from_rotor_squares(&r, &w2);
        let want = m * nalgebra::Vector4::from(w2);
        for i in 0..4 {
            assert!(
                // The closed form sums in another order than the product.
                (u[i] - want[i]).abs() <= 1e-14 * want.abs().max(),
                "{name:?} row {i}: {} vs {}",
                u[i],
                want[i]
            );
        }
        let back = rotor_squares_from_wrench(&r, &u);
        for i in 0..4 {
            assert!(
                (back[i] - w2[i]).abs() <= 1e-9 * w2[i],
                "{name:?}: {back:?}"
            );
        }
    }
    let (v, _) = nominal(AirframeName::Crazyflie);
    assert!((v.fz_max - 0.575).abs() < 1e-12, "{}", v.fz_max);
    assert_eq!(v.airframe, AirframeName::Crazyflie);
}

/// A yaw demand beyond the rotors: yaw-first keeps Fz, C1 and C2 and
/// applies the largest yaw torque the rotors allow (the two rotors
/// spinning the other way reach 0 rad/s: C3 = 4 k_m · hover square);
/// the plain clamp changes the thrust.
#[test]
fn yaw_first_keeps_thrust_roll_and_pitch() {
    use super::airframes::nominal;
    use crate::mixer::{apply_actuators, rotor_squares_from_wrench};
    use crate::params::{AirframeName, Desaturation};
    use crate::Input;
    let (v, mut r) = nominal(AirframeName::Hummingbird);
    assert_eq!(r.desaturation, Desaturation::YawFirst);
    let fz = v.mass * v.gravity;
    let cmd = Input::new(fz, 0.01, -0.02, 0.5);
    let out = apply_actuators(&v, &r, &cmd);
    assert!(out.rotor_saturated);
    assert!((out.u[0] - fz).abs() < 1e-12, "{:?}", out.u);
    assert!((out.u[1] - 0.01).abs() < 1e-12 && (out.u[2] + 0.02).abs() < 1e-12);
    // The squares of rotors 2 and 4 (yaw sign −) hit 0.
    let base = rotor_squares_from_wrench(&r, &Input::new(fz, 0.01, -0.02, 0.0));
    let y_max = base[1].min(base[3]);
    let want = 4.0 * r.kd * y_max;
    assert!(
        (out.u[3] - want).abs() < 1e-12 * want,
        "{} vs {want}",
        out.u[3]
    );
    assert!(
        out.w.iter().all(|w| *w >= 0.0 && *w <= r.w_max),
        "{:?}",
        out.w
    );
    r.desaturation = Desaturation::Clamp;
    let clamped = apply_actuators(&v, &r, &cmd);
    assert!((clamped.u[0] - fz).abs() > 0.1, "{:?}", clamped.u);
    // Inside the limits both leave the command alone.
    let small = Input::new(fz, 0.01, -0.02, 0.01);
    for d in [Desaturation::Clamp, Desaturation::YawFirst] {
        r.desaturation = d;
        assert_eq!(apply_actuators(&v, &r, &small).u, small);
    }
}

/// The real airframes' thrust range by hand from RotorPy's values (k_η and
/// the speed range: Crazyflie 2.3e-8 N/(rad/s)², 0..2500 rad/s; Hummingbird
/// 5.57e-6, 0..1500): 4 k_η ω² at each end.
#[test]
fn the_thrust_range_is_four_rotors_at_each_speed_limit() {
    use super::airframes::nominal;
    use crate::params::AirframeName;
    let (cf, _) = nominal(AirframeName::Crazyflie);
    assert_eq!(cf.fz_min, 0.0);
    assert!((cf.fz_max - 0.575).abs() < 1e-12, "{}", cf.fz_max);
    let (hb, _) = nominal(AirframeName::Hummingbird);
    assert_eq!(hb.fz_min, 0.0);
    assert!((hb.fz_max - 50.13).abs() < 1e-9, "{}", hb.fz_max);
}

/// The paper's vehicle as a rigid body has none of the real airframes'
/// aerodynamics or motor lag, term by term.
#[test]
fn the_paper_rigid_body_has_no_aerodynamics_and_no_motor_lag() {
    use super::airframes::paper_plus;
    use crate::params::{RotorParams, VehicleParams};
    let a = paper_plus(&VehicleParams::default(), &RotorParams::default());
    assert_eq!([a.k_d, a.k_z, a.k_h, a.k_flap, a.tau_m], [0.0; 5]);
    assert_eq!(a.c_d, nalgebra::Vector3::zeros());
    assert!(!a.motor_lag && !a.aero);
}
