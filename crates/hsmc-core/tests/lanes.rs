//! The core instantiated with a 4-lane SIMD type: four closed loops (RK4
//! plant, structured EKF, every controller, actuator limits) in lockstep,
//! each lane bit-identical to the scalar f64 loop from its own start.
//! Run with `cargo test -p hsmc-core --features simd --test lanes`.

use hsmc_core::controllers::{AnyController, Controller, ControllerGains, ControllerKind};
use hsmc_core::ekf::{Ekf, EkfConfig, MeasurementModel};
use hsmc_core::mixer::apply_actuators;
use hsmc_core::model::{integrate, Disturbance};
use hsmc_core::params::{RotorParams, VehicleParams};
use hsmc_core::reference::{Reference, Scenario};
use hsmc_core::{Input, Real, State};
use simba::simd::WideF64x4;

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
            let x0 = State::<WideF64x4>::from_fn(|i, _| {
                WideF64x4::from([0, 1, 2, 3].map(|l| start(l)[i]))
            });
            let lanes = fly(kind, pose, x0);
            for lane in 0..4 {
                let scalar = fly::<f64>(kind, pose, start(lane));
                for (k, (v, s)) in lanes.iter().zip(&scalar).enumerate() {
                    for i in 0..12 {
                        let got = <[f64; 4]>::from(v[i])[lane];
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
