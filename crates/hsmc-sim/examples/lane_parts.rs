//! Where SIMD lanes gain and where they cannot: each stage of a control
//! step (the plant's ten RK4 sub-steps, the EKF prediction and update, the
//! AHSMC law) timed for eight runs one at a time and for the same eight runs
//! in lanes (two calls of four in AVX2, one call of eight in AVX-512).
//!
//! ```sh
//! cargo run --release -p hsmc-sim --example lane_parts
//! ```
//!
//! The scalar code is compiled for AVX2 as the simulator's scalar loop is,
//! so its 12×12 covariance work is already four-wide across rows: there the
//! lanes can at most double the throughput of four-wide code, while the
//! plant and the control law, which the scalar code cannot vectorize, gain
//! more. Minimum of seven rounds per figure (the machine's speed drifts).

use hsmc_core::controllers::{AnyController, Controller, ControllerGains, ControllerKind};
use hsmc_core::ekf::{Ekf, EkfConfig};
use hsmc_core::model::{integrate_with, Disturbance, Integrator};
use hsmc_core::params::VehicleParams;
use hsmc_core::real::{pack, F64x4, F64x8, Lanes, Real};
use hsmc_core::reference::RefSample;
use hsmc_core::{idx, Input, State};
use std::hint::black_box;
use std::time::Instant;

const STAGES: [&str; 4] = ["plant (10 RK4)", "EKF predict", "EKF update", "AHSMC law"];
const REPS: usize = 20_000;

/// Run `l`'s state: near hover, small angles and rates (the plant's carried
/// trigonometry stays on its series path, as in flight).
fn state(l: usize) -> State {
    let mut x = State::from_fn(|i, _| 0.01 * (i as f64 + 1.0) * (1.0 + 0.1 * l as f64));
    x[idx::PHID] = 0.3 + 0.01 * l as f64;
    x[idx::THETAD] = -0.2;
    x[idx::PSID] = 0.1;
    x
}

/// Seconds for `REPS` runs of `$body`, written in place: a closure would be
/// a function of its own, compiled without the caller's AVX features.
macro_rules! timed {
    ($i:ident => $body:block) => {{
        let t = Instant::now();
        for $i in 0..REPS {
            $body
        }
        t.elapsed().as_secs_f64()
    }};
}

/// Seconds for `REPS` calls of each stage, from state `x0`.
#[inline(always)]
fn stages<T: Real>(x0: State<T>) -> [f64; 4] {
    let p = VehicleParams::default();
    let pt = p.cast::<T>();
    let u = Input::<T>::new(T::lit(p.hover_thrust()), T::zero(), T::zero(), T::zero());
    let d = Disturbance::<T>::default();
    let ts = T::lit(0.01);
    let mut x = x0;
    // Restarted every 200 periods so that the angles stay small.
    let plant = timed!(i => {
        if i % 200 == 0 {
            x = x0;
        }
        x = black_box(integrate_with(Integrator::Rk4, &x, &u, &pt, &d, ts, 10));
    });
    let cfg = EkfConfig::default();
    let mut e = Ekf::new(pt, &cfg, x0);
    let predict = timed!(i => {
        if i % 200 == 0 {
            e = Ekf::new(pt, &cfg, x0);
        }
        e.predict(&u, ts);
        black_box(&mut e);
    });
    let update = timed!(_i => {
        let ok = black_box(e.update(&x0)).is_ok();
        assert!(ok, "the update failed");
    });
    let mut c =
        AnyController::<T>::new(ControllerKind::Ahsmc, &ControllerGains::default(), &pt, ts);
    let r = RefSample {
        pos: [1.0, 1.0, 1.0, 0.0],
        vel: [0.0; 4],
        acc: [0.0; 4],
        jerk: [0.0; 4],
    }
    .cast::<T>();
    let law = timed!(_i => {
        black_box(c.update(black_box(&x0), &r));
    });
    [plant, predict, update, law]
}

fn lanes_from<L: Lanes>(first: usize) -> State<L> {
    pack(|l| state(first + l))
}

fn sum(a: [f64; 4], b: [f64; 4]) -> [f64; 4] {
    [0, 1, 2, 3].map(|i| a[i] + b[i])
}

#[target_feature(enable = "avx,avx2")]
unsafe fn one_at_a_time() -> [f64; 4] {
    (0..8).fold([0.0; 4], |s, l| sum(s, stages::<f64>(state(l))))
}

#[target_feature(enable = "avx,avx2")]
unsafe fn four_lanes() -> [f64; 4] {
    sum(
        stages::<F64x4>(lanes_from(0)),
        stages::<F64x4>(lanes_from(4)),
    )
}

#[target_feature(enable = "avx,avx2,avx512f,avx512dq,avx512vl")]
unsafe fn eight_lanes() -> [f64; 4] {
    stages::<F64x8>(lanes_from(0))
}

fn main() {
    if !is_x86_feature_detected!("avx2") {
        println!("this CPU has no AVX2: the simulator runs no lanes here");
        return;
    }
    let avx512 = is_x86_feature_detected!("avx512f")
        && is_x86_feature_detected!("avx512dq")
        && is_x86_feature_detected!("avx512vl");
    let min = |a: [f64; 4], b: [f64; 4]| [0, 1, 2, 3].map(|i| a[i].min(b[i]));
    let (mut s, mut x4, mut x8) = ([f64::MAX; 4], [f64::MAX; 4], [f64::MAX; 4]);
    for _ in 0..7 {
        // SAFETY: the features each function enables were detected above.
        unsafe {
            s = min(s, one_at_a_time());
            x4 = min(x4, four_lanes());
            if avx512 {
                x8 = min(x8, eight_lanes());
            }
        }
    }
    let ns = |v: f64| v / REPS as f64 * 1e9;
    println!("| stage, 8 runs | one at a time | 4 lanes (2 calls) | 8 lanes (1 call) |");
    println!("|---|---|---|---|");
    for (i, name) in STAGES.iter().enumerate() {
        let eight = if avx512 {
            format!("{:.0} ns (×{:.2})", ns(x8[i]), s[i] / x8[i])
        } else {
            "no AVX-512".to_string()
        };
        println!(
            "| {name} | {:.0} ns | {:.0} ns (×{:.2}) | {eight} |",
            ns(s[i]),
            ns(x4[i]),
            s[i] / x4[i]
        );
    }
}
