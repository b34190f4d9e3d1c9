//! The core instantiated with a 4-lane SIMD type: four closed loops (RK4
//! plant, structured EKF, every controller, actuator limits) in lockstep,
//! each lane bit-identical to the scalar f64 loop from its own start.
//! Run with `cargo test -p hsmc-core --features simd --test lanes`.

use hsmc_core::controllers::{AnyController, Controller, ControllerGains, ControllerKind};
use hsmc_core::ekf::{Ekf, EkfConfig, MeasurementModel};
use hsmc_core::mixer::apply_actuators;
use hsmc_core::model::{integrate, Disturbance};
use hsmc_core::params::{RotorParams, VehicleParams};
use hsmc_core::real::Lanes;
use hsmc_core::real::{F64x4, F64x8};
use hsmc_core::reference::{Reference, Scenario};
use hsmc_core::{Input, Real, State};

const STEPS: usize = 600;

/// One closed loop in `T`; the trace of the true state, one per step.
fn fly<T: Real>(kind: ControllerKind, pose: bool, x0: State<T>) -> Vec<State<T>> {
    let p = VehicleParams::default().cast::<T>();
    let rotors = RotorParams::default().cast::<T>();
    let ts = T::lit(0.01);
    let cfg = EkfConfig {
        measurement: if pose {
            MeasurementModel::Pose
        } else {
            MeasurementModel::Full
        },
        ..EkfConfig::default()
    };
    let mut ekf = Ekf::new(p, &cfg, x0);
    let mut c = AnyController::new(kind, &ControllerGains::default(), &p, ts);
    let mut x = x0;
    let mut applied: Option<Input<T>> = None;
    let mut trace = Vec::with_capacity(STEPS);
    for k in 0..STEPS {
        let r = Scenario::Square.sample(k as f64 * 0.01).cast::<T>();
        if let Some(u) = applied {
            ekf.predict(&u, ts);
        }
        ekf.update(&x).expect("finite measurement");
        let out = c.update(&ekf.x, &r);
        let act = apply_actuators(&p, &rotors, &out.u);
        x = integrate(&x, &act.u, &p, &Disturbance::default(), ts, 10);
        applied = Some(act.u);
        trace.push(x);
    }
    trace
}

fn start(lane: usize) -> State {
    let mut x = State::zeros();
    x[0] = 0.3 * lane as f64;
    x[1] = -0.2 * lane as f64;
    x[5] = 0.1 * lane as f64;
    x
}

#[test]
fn every_lane_equals_its_scalar_run_bit_for_bit() {
    for kind in ControllerKind::ALL {
        for pose in [false, true] {
            let x0 = State::<F64x4>::from_fn(|i, _| F64x4::from([0, 1, 2, 3].map(|l| start(l)[i])));
            let lanes = fly(kind, pose, x0);
            for lane in 0..4 {
                let scalar = fly::<f64>(kind, pose, start(lane));
                for (k, (v, s)) in lanes.iter().zip(&scalar).enumerate() {
                    for i in 0..12 {
                        let got = v[i].lane(lane);
                        assert_eq!(
                            got.to_bits(),
                            s[i].to_bits(),
                            "{} pose={pose} lane {lane} step {k} state {i}: {got} vs {}",
                            kind.name(),
                            s[i]
                        );
                    }
                }
            }
        }
    }
}

/// The lanes' sine and cosine (libm's kernel polynomial in lane arithmetic
/// near zero, libm per lane elsewhere) give libm's bits in every lane:
/// tiny, kernel-range, reduced, boundary and non-finite arguments.
#[test]
fn lane_trigonometry_is_libm_bit_for_bit() {
    let pio4 = f64::from_bits(0x3fe9_21fb_5444_2d18);
    let mut xs = vec![
        0.0,
        -0.0,
        1e-300,
        1e-9,
        1.4e-8,
        1.5e-8,
        pio4,
        f64::from_bits(0x3fe9_21fb_ffff_ffff),
        f64::from_bits(0x3fe9_21fc_0000_0000),
        1.0,
        3.0,
        -7.5,
        1e6,
        1e300,
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
    ];
    let mut s = 0x9e37_79b9_7f4a_7c15u64;
    for _ in 0..4000 {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        xs.push((s >> 11) as f64 / (1u64 << 53) as f64 * 4.0 - 2.0);
    }
    trig_matches_libm::<F64x4>(&xs);
    trig_matches_libm::<F64x8>(&xs);
}

/// Each lane of `L`'s sin, cos, sincos and sqrt against libm, `xs` taken
/// `L::WIDTH` at a time.
fn trig_matches_libm<L: Lanes>(xs: &[f64]) {
    let same = |a: f64, b: f64| a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan());
    for c in xs.chunks(L::WIDTH) {
        let v = L::from_lanes(|l| c[l % c.len()]);
        let (sn, cs) = v.sin_cos();
        for l in 0..L::WIDTH {
            let x = c[l % c.len()];
            let w = L::WIDTH;
            assert!(same(v.sin().lane(l), libm::sin(x)), "sin {x:e} ({w} lanes)");
            assert!(same(v.cos().lane(l), libm::cos(x)), "cos {x:e} ({w} lanes)");
            let (a, b) = libm::sincos(x);
            assert!(
                same(sn.lane(l), a) && same(cs.lane(l), b),
                "sincos {x:e} ({w} lanes)"
            );
            assert!(
                same(v.sqrt().lane(l), libm::sqrt(x)),
                "sqrt {x:e} ({w} lanes)"
            );
        }
    }
}

/// `all_lanes` and `any_lane` reduce every mask of four and of eight lanes
/// as the per-lane definition does.
#[test]
fn mask_reductions_agree_with_every_lane() {
    fn check<L: Lanes>() {
        for bits in 0u32..1 << L::WIDTH {
            let set = |l: usize| bits & (1 << l) != 0;
            let v = L::from_lanes(|l| if set(l) { 1.0 } else { -1.0 });
            let m = v.simd_gt(L::zero());
            let lanes: Vec<bool> = (0..L::WIDTH).map(set).collect();
            assert_eq!(L::all_lanes(m), lanes.iter().all(|&b| b), "{bits:b}");
            assert_eq!(L::any_lane(m), lanes.iter().any(|&b| b), "{bits:b}");
        }
    }
    check::<F64x4>();
    check::<F64x8>();
}
