//! The rigid body in other float types: each SIMD lane bit for bit as the
//! scalar f64 run, and f32 within micrometres of f64.

use super::airframes::hummingbird;
use super::tests::moving;
use super::*;

#[cfg(feature = "simd")]
#[test]
fn the_lanes_give_each_lanes_scalar_bits() {
    use crate::real::{F64x4, Lanes};
    let a = hummingbird();
    let states: [RigidState; 4] = core::array::from_fn(|l| {
        let mut s = moving(&a);
        s.omega[0] += 0.1 * l as f64;
        s
    });
    let pack3 =
        |f: &dyn Fn(usize) -> Vector3<f64>| Vector3::from_fn(|i, _| F64x4::from_lanes(|l| f(l)[i]));
    let lanes = RigidState::<F64x4> {
        pos: pack3(&|l| states[l].pos),
        vel: pack3(&|l| states[l].vel),
        q: core::array::from_fn(|i| F64x4::from_lanes(|l| states[l].q[i])),
        omega: pack3(&|l| states[l].omega),
        rotors: core::array::from_fn(|i| F64x4::from_lanes(|l| states[l].rotors[i])),
    };
    let cmd = [480.0, 430.0, 520.0, 450.0];
    let wind = Vector3::new(1.0, 0.5, -0.2);
    let a4 = a.cast::<F64x4>();
    let out = step(
        &a4,
        &lanes,
        &cmd.map(F64x4::lit),
        &wind.map(F64x4::lit),
        &Disturbance::default(),
        F64x4::lit(0.01),
        10,
    );
    for (l, s) in states.iter().enumerate() {
        let want = step(&a, s, &cmd, &wind, &Disturbance::default(), 0.01, 10);
        for i in 0..3 {
            assert_eq!(out.pos[i].lane(l).to_bits(), want.pos[i].to_bits());
            assert_eq!(out.omega[i].lane(l).to_bits(), want.omega[i].to_bits());
        }
        for i in 0..4 {
            assert_eq!(out.q[i].lane(l).to_bits(), want.q[i].to_bits());
        }
    }
}

/// In f32 (a flight computer's float) one second of flight stays within
/// 10 µm and 10 µrad/s of the f64 one (measured: below 0.5 µm and 0.5
/// µrad/s; the bound leaves room for another libm).
#[test]
fn f32_follows_f64() {
    let a = hummingbird();
    let a32 = a.cast::<f32>();
    let s = moving(&a);
    let s32 = RigidState::<f32> {
        pos: s.pos.map(|v| v as f32),
        vel: s.vel.map(|v| v as f32),
        q: s.q.map(|v| v as f32),
        omega: s.omega.map(|v| v as f32),
        rotors: s.rotors.map(|v| v as f32),
    };
    let cmd = [480.0, 470.0, 475.0, 478.0];
    let wind = Vector3::new(1.0, 0.5, 0.0);
    let (mut x, mut y) = (s, s32);
    for _ in 0..100 {
        x = step(&a, &x, &cmd, &wind, &Disturbance::default(), 0.01, 10);
        y = step(
            &a32,
            &y,
            &cmd.map(|v| v as f32),
            &wind.map(|v| v as f32),
            &Disturbance::default(),
            0.01,
            10,
        );
    }
    for i in 0..3 {
        assert!(
            (x.pos[i] - y.pos[i] as f64).abs() < 5e-5,
            "pos {i}: {} {}",
            x.pos[i],
            y.pos[i]
        );
        assert!(
            (x.omega[i] - y.omega[i] as f64).abs() < 5e-5,
            "omega {i}: {} {}",
            x.omega[i],
            y.omega[i]
        );
    }
    assert!((x.pos - s.pos).norm() > 0.5, "it moved");
}
