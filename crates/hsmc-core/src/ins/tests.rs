use super::filter::{propagate, skew, Cov, ProcessNoise, CLIPPED_ACCEL_SIGMA};
use super::*;
use crate::quat::rotation;
use crate::quat::{quat_exp, quat_log, quat_mul, wrap_pi, yaw_of};
use approx::assert_relative_eq;
use nalgebra::{Matrix3, SMatrix};

pub(super) const G: f64 = 9.81;

pub(super) fn config(horizon: f64) -> InsConfig {
    InsConfig {
        noise: ProcessNoise {
            gyro: 1e-3,
            accel: 2e-2,
            gyro_bias: 1e-4,
            accel_bias: 1e-3,
        },
        initial_sigma: [0.1, 0.1, 0.05, 0.01, 0.1],
        gravity: G,
        horizon,
        predict_period: 0.0,
        gates: Gates::all(1e3),
        no_aid_sigma: 0.0,
        no_aid_timeout: 1.0,
        declination: 0.0,
        mag_heading_only: false,
        imu: ImuLimits::NONE,
    }
}

fn hover(t: f64) -> ImuSample {
    ImuSample {
        t,
        gyro: [0.0; 3],
        accel: [0.0, 0.0, G],
        clipped: [false; 3],
    }
}

/// A covariance with every entry set (a product of random-ish factors).
fn full_cov() -> Cov {
    let a = SMatrix::<f64, 15, 15>::from_fn(|i, j| ((i * 7 + j * 3) % 11) as f64 * 0.1 - 0.4);
    a * a.transpose() + Cov::identity()
}

/// The block-by-block propagation equals the dense Φ P Φᵀ + Q built from
/// the error dynamics of `filter.rs`.
#[test]
fn block_propagation_equals_the_dense_product() {
    let q = quat_exp(&Vector3::new(0.3, -0.2, 1.0));
    let omega = Vector3::new(0.5, -1.0, 0.2);
    let f = Vector3::new(1.0, 2.0, 9.0);
    let dt = 0.002;
    let n = config(0.0).noise;
    let mut p = full_cov();
    let before = p;
    propagate(&mut p, &q, &omega, &f, dt, &n, &[false; 3]);
    let r = rotation(&q);
    let mut phi = Cov::identity();
    let put = |phi: &mut Cov, i: usize, j: usize, m: Matrix3<f64>| {
        phi.fixed_view_mut::<3, 3>(i, j).copy_from(&m)
    };
    put(&mut phi, 0, 3, Matrix3::identity() * dt);
    put(&mut phi, 3, 6, -(r * skew(&f)) * dt);
    put(&mut phi, 3, 12, -r * dt);
    put(
        &mut phi,
        6,
        6,
        rotation(&quat_exp(&(omega * dt))).transpose(),
    );
    put(&mut phi, 6, 9, -Matrix3::identity() * dt);
    let mut dense = phi * before * phi.transpose();
    for (o, d) in [
        (3, n.accel),
        (6, n.gyro),
        (9, n.gyro_bias),
        (12, n.accel_bias),
    ] {
        for i in 0..3 {
            dense[(o + i, o + i)] += d * d * dt;
        }
    }
    assert_relative_eq!(p, dense, epsilon = 1e-12);
    // A clipped body z axis: its velocity-change variance becomes
    // (4.9 m/s² dt)², turned into the world by the attitude.
    let mut clipped = before;
    propagate(&mut clipped, &q, &omega, &f, dt, &n, &[false, false, true]);
    let extra = (CLIPPED_ACCEL_SIGMA * dt).powi(2) - n.accel * n.accel * dt;
    let ez = r.column(2).into_owned();
    let want = p.fixed_view::<3, 3>(3, 3) + ez * ez.transpose() * extra;
    assert_relative_eq!(
        clipped.fixed_view::<3, 3>(3, 3).into_owned(),
        want,
        epsilon = 1e-15
    );
    assert!(extra > 100.0 * n.accel * n.accel * dt, "{extra}");
    clipped
        .fixed_view_mut::<3, 3>(3, 3)
        .copy_from(&p.fixed_view::<3, 3>(3, 3));
    assert_eq!(clipped, p, "nothing else changes");
}

/// In hover (specific force g up, no rotation) the strapdown holds still;
/// in free fall (no specific force) it falls as ½ g t².
#[test]
fn strapdown_holds_in_hover_and_falls_without_specific_force() {
    let mut nav = Nav::default();
    for _ in 0..500 {
        nav.propagate(&Vector3::zeros(), &Vector3::new(0.0, 0.0, G), 0.002, G);
    }
    assert!(nav.p.norm() < 1e-12 && nav.v.norm() < 1e-12);
    let mut nav = Nav::default();
    for _ in 0..500 {
        nav.propagate(&Vector3::zeros(), &Vector3::zeros(), 0.002, G);
    }
    assert_relative_eq!(nav.p.z, -0.5 * G, epsilon = 1e-9);
    assert_relative_eq!(nav.v.z, -G, epsilon = 1e-9);
}

/// A constant rate turns the attitude by exactly ω t.
#[test]
fn strapdown_turns_by_the_rate() {
    let mut nav = Nav::default();
    let omega = Vector3::new(0.1, 0.2, -0.3);
    for _ in 0..1000 {
        nav.propagate(&omega, &Vector3::new(0.0, 0.0, G), 0.001, G);
    }
    assert_relative_eq!(quat_log(&nav.q), omega, epsilon = 1e-9);
}

#[test]
fn quaternion_log_inverts_exp_and_yaw_wraps() {
    let r = Vector3::new(0.4, -1.1, 2.0);
    assert_relative_eq!(quat_log(&quat_exp(&r)), r, epsilon = 1e-12);
    assert_relative_eq!(
        wrap_pi(3.0 * core::f64::consts::PI + 0.1),
        -core::f64::consts::PI + 0.1,
        epsilon = 1e-12
    );
    assert_relative_eq!(wrap_pi(-0.2), -0.2);
    let q = quat_exp(&Vector3::new(0.0, 0.0, 0.7));
    assert_relative_eq!(yaw_of(&rotation(&q)), 0.7, epsilon = 1e-12);
}

/// The heading row of `fuse` is the derivative of the yaw of R̂ Exp(δθ):
/// a heading measurement off by δψ moves the yaw by δψ's fused share, in
/// the right direction, on a tilted vehicle.
#[test]
fn heading_fusion_turns_the_yaw_toward_the_field() {
    let mut cfg = config(0.0);
    cfg.initial_sigma[2] = 0.5;
    let tilt = quat_mul(
        &quat_exp(&Vector3::new(0.0, 0.0, 0.4)),
        &quat_exp(&Vector3::new(0.2, -0.15, 0.0)),
    );
    let mut ins: Ins = Ins::new(
        cfg,
        Nav {
            q: tilt,
            ..Nav::default()
        },
        0.0,
    );
    // The true yaw is 0.1 rad more: the field in the true body frame.
    let truth = quat_mul(&quat_exp(&Vector3::new(0.0, 0.0, 0.1)), &tilt);
    let m = rotation(&truth).transpose() * Vector3::new(0.2, 0.0, -0.4);
    // The heading residual of the field seen in the estimated frame.
    let residual = |q: &[f64; 4]| {
        let w = rotation(q) * m;
        wrap_pi(-libm::atan2(w.y, w.x))
    };
    assert!(residual(&ins.output().q) > 0.05);
    let before = yaw_of(&rotation(&ins.output().q));
    ins.push_aiding(&Aiding {
        t: 0.0,
        aid: Aid::Magnetometer {
            m: m.into(),
            sigma: 1e-3,
        },
    })
    .unwrap();
    let after = yaw_of(&rotation(&ins.output().q));
    let left = residual(&ins.output().q);
    assert!(left.abs() < 5e-3, "the fix took out the residual ({left})");
    // The tilt is as uncertain as the yaw, so the fix turns both; the
    // yaw turns toward the truth.
    assert!(after - before > 0.01, "yaw turned {}", after - before);
}

/// A measurement fused on the horizon when it was taken leaves the same
/// delayed state as a filter without a horizon given it on time.
#[test]
fn late_measurement_is_fused_at_its_time() {
    let fix = Aiding {
        t: 0.1,
        aid: Aid::Position {
            p: [0.3, -0.2, 0.1],
            sigma: [0.05; 3],
        },
    };
    let mut on_time: Ins = Ins::new(config(0.0), Nav::default(), 0.0);
    let mut delayed: Ins = Ins::new(config(0.05), Nav::default(), 0.0);
    let mut snapshot = None;
    for k in 1..=100 {
        let s = hover(k as f64 * 0.002);
        on_time.push_imu(&s).unwrap();
        delayed.push_imu(&s).unwrap();
        if k == 50 {
            on_time.push_aiding(&fix).unwrap();
            let (n, p, _) = on_time.delayed();
            snapshot = Some((*n, *p));
        }
        if k == 60 {
            // Arrives 20 ms late: buffered until the horizon reaches 0.1 s.
            delayed.push_aiding(&fix).unwrap();
        }
        if k == 75 {
            let (n, p, t) = delayed.delayed();
            let (n0, p0) = snapshot.unwrap();
            assert_relative_eq!(t, 0.1, epsilon = 1e-12);
            assert_relative_eq!(n.p, n0.p, epsilon = 1e-12);
            assert_relative_eq!(*p, p0, epsilon = 1e-12);
        }
    }
    // Both outputs are at 0.2 s with the fix fused at 0.1 s.
    assert_relative_eq!(delayed.output().p, on_time.output().p, epsilon = 1e-9);
    assert_relative_eq!(delayed.output().v, on_time.output().v, epsilon = 1e-9);
    assert!(delayed.output().p.x > 0.1, "the fix moved the estimate");
    assert_eq!(delayed.stats().fused[AidKind::Position as usize], 3);
}

#[test]
fn refuses_what_it_cannot_use_and_counts_it() {
    let mut ins: Ins<4, 2> = Ins::new(config(0.01), Nav::default(), 0.0);
    assert_eq!(ins.push_imu(&hover(0.0)), Err(Refusal::OutOfOrder));
    ins.push_imu(&hover(0.002)).unwrap();
    assert_eq!(ins.push_imu(&hover(0.001)), Err(Refusal::OutOfOrder));
    let mut bad = hover(0.004);
    bad.gyro[1] = f64::NAN;
    assert_eq!(ins.push_imu(&bad), Err(Refusal::NotFinite));
    assert_eq!(ins.stats().imu_refused, 3);
    for k in 2..=10 {
        ins.push_imu(&hover(k as f64 * 0.002)).unwrap();
    }
    let (_, _, td) = ins.delayed();
    assert!(td > 0.005);
    let h = |t: f64| Aiding {
        t,
        aid: Aid::Height { z: 0.0, sigma: 0.1 },
    };
    assert_eq!(ins.push_aiding(&h(0.001)), Err(Refusal::TooLate));
    assert_eq!(ins.stats().late, 1);
    ins.push_aiding(&h(0.03)).unwrap();
    ins.push_aiding(&h(0.025)).unwrap();
    assert_eq!(ins.push_aiding(&h(0.04)), Err(Refusal::BufferFull));
    let nan = Aiding {
        t: 0.03,
        aid: Aid::Height {
            z: f64::NAN,
            sigma: 0.1,
        },
    };
    assert_eq!(ins.push_aiding(&nan), Err(Refusal::NotFinite));
    assert_eq!(ins.stats().refused, 2);
}

/// What no sensor produces is refused and counted per kind, and the
/// estimate stays finite: a reading beyond the IMU's full scale, a sample
/// far in the future (costing only itself), one too soon; σ ≤ 0, a
/// quaternion of zeros or 1e-300, a magnetometer reading of zero or
/// straight down. A real gap costs one sample and is a resync.
#[test]
fn refuses_what_no_sensor_produces() {
    let mut cfg = config(0.0);
    cfg.imu = ImuLimits {
        gyro_range: 34.9,
        accel_range: 156.9,
        period: 0.002,
    };
    let mut ins: Ins = Ins::new(cfg, Nav::default(), 0.0);
    ins.push_imu(&hover(0.002)).unwrap();
    let mut huge = hover(0.004);
    huge.gyro[0] = 1e308;
    assert_eq!(ins.push_imu(&huge), Err(Refusal::OutOfRange));
    let mut hard = hover(0.004);
    hard.accel[2] = -157.0;
    assert_eq!(ins.push_imu(&hard), Err(Refusal::OutOfRange));
    let mut full = hover(0.004);
    full.gyro[2] = 34.9;
    ins.push_imu(&full).unwrap();
    assert_eq!(ins.push_imu(&hover(1e300)), Err(Refusal::BadTiming));
    ins.push_imu(&hover(0.006)).unwrap();
    assert_eq!(ins.push_imu(&hover(0.0065)), Err(Refusal::BadTiming));
    ins.push_imu(&hover(0.008)).unwrap();
    // A gap of 1 s: the first sample after it is refused, the next taken.
    assert_eq!(ins.push_imu(&hover(1.008)), Err(Refusal::BadTiming));
    ins.push_imu(&hover(1.010)).unwrap();
    let st = *ins.stats();
    assert_eq!(
        (
            st.imu_out_of_range,
            st.imu_timing,
            st.imu_resyncs,
            st.imu_refused
        ),
        (2, 3, 1, 5)
    );
    assert!(ins.output().is_finite());
    let att = |q: [f64; 4], sigma: f64| Aiding {
        t: 1.01,
        aid: Aid::Attitude { q, sigma },
    };
    let mag = |m: [f64; 3]| Aiding {
        t: 1.01,
        aid: Aid::Magnetometer { m, sigma: 0.05 },
    };
    let pos = |sigma: [f64; 3]| Aiding {
        t: 1.01,
        aid: Aid::Position { p: [0.0; 3], sigma },
    };
    for a in [
        att([0.0; 4], 0.1),
        att([1e-300, 0.0, 0.0, 0.0], 0.1),
        att([1.0, 0.0, 0.0, 0.0], -0.1),
        mag([0.0; 3]),
        mag([0.0, 0.0, -0.43]),
        pos([0.1, 0.0, 0.1]),
        pos([0.1, -1.0, 0.1]),
        Aiding {
            t: 1e300,
            aid: Aid::Height { z: 0.0, sigma: 0.1 },
        },
    ] {
        assert_eq!(ins.push_aiding(&a), Err(Refusal::Implausible), "{a:?}");
    }
    let st = *ins.stats();
    assert_eq!(st.implausible[AidKind::Attitude as usize], 3);
    assert_eq!(st.implausible[AidKind::Heading as usize], 2);
    assert_eq!(st.implausible[AidKind::Position as usize], 2);
    assert_eq!(st.implausible[AidKind::Height as usize], 1);
    ins.push_aiding(&att([1.0, 0.0, 0.0, 0.0], 0.1)).unwrap();
    ins.push_aiding(&mag([0.2, 0.0, -0.4])).unwrap();
    assert!(ins.output().is_finite());
}

/// A measurement's component fails its gate when ν² > gate² S, and the
/// state is then left as it was.
#[test]
fn gate_rejects_the_component_beyond_it() {
    let mut cfg = config(0.0);
    cfg.gates.position = 3.0;
    // S = 0.1² + 0.05² per axis: 3σ = 0.335 m.
    let mut ins: Ins = Ins::new(cfg, Nav::default(), 0.0);
    ins.push_aiding(&Aiding {
        t: 0.0,
        aid: Aid::Position {
            p: [0.3, 0.34, 0.0],
            sigma: [0.05; 3],
        },
    })
    .unwrap();
    let p = ins.output().p;
    assert!(p.x > 0.2, "0.3 m is inside 3σ: fused");
    assert_eq!(p.y, 0.0, "0.34 m is outside 3σ: rejected");
    assert_eq!(ins.stats().rejected[AidKind::Position as usize], 1);
    assert_eq!(ins.stats().fused[AidKind::Position as usize], 2);
}

/// An attitude fix rotates the estimate toward it (the residual's sign),
/// and a velocity fix moves the velocity.
#[test]
fn attitude_and_velocity_fixes_pull_toward_the_measurement() {
    let mut ins: Ins = Ins::new(config(0.0), Nav::default(), 0.0);
    let target = Vector3::new(0.05, -0.03, 0.02);
    ins.push_aiding(&Aiding {
        t: 0.0,
        aid: Aid::Attitude {
            q: quat_exp(&target),
            sigma: 1e-4,
        },
    })
    .unwrap();
    assert_relative_eq!(quat_log(&ins.output().q), target, epsilon = 1e-5);
    ins.push_aiding(&Aiding {
        t: 0.0,
        aid: Aid::Velocity {
            v: [1.0, 0.0, -1.0],
            sigma: [1e-4; 3],
        },
    })
    .unwrap();
    assert_relative_eq!(ins.output().v, Vector3::new(1.0, 0.0, -1.0), epsilon = 1e-5);
}

/// Without aiding for the timeout, the pseudo-measurement holds the
/// position where it was, against an accelerometer bias that pushes it.
#[test]
fn no_aid_pseudo_measurement_holds_the_position() {
    let mut cfg = config(0.0);
    cfg.no_aid_sigma = 0.5;
    let mut free: Ins = Ins::new(config(0.0), Nav::default(), 0.0);
    let mut held: Ins = Ins::new(cfg, Nav::default(), 0.0);
    for k in 1..=5000 {
        let mut s = hover(k as f64 * 0.002);
        s.accel[0] = 0.05;
        free.push_imu(&s).unwrap();
        held.push_imu(&s).unwrap();
    }
    assert!(free.output().p.x > 2.0, "drifts {}", free.output().p.x);
    assert!(
        held.output().p.x.abs() < 0.5,
        "held at {}",
        held.output().p.x
    );
    assert!(held.stats().fused[AidKind::FakePosition as usize] > 1000);
}

/// The ideal IMU reads g up in hover, nothing in free fall, and ω² r
/// toward the axis (with the angular acceleration's ω̇ × r) at a lever arm.
#[test]
fn ideal_imu_in_hover_free_fall_and_at_a_lever_arm() {
    use super::imu::ideal_imu;
    use crate::rigid_body::RigidState;
    let s = RigidState::at_rest(Vector3::zeros(), 0.0);
    let mut d = s;
    d.vel = Vector3::zeros();
    d.omega = Vector3::zeros();
    let (_, f) = ideal_imu(&s, &d, G, &Vector3::zeros());
    assert_relative_eq!(f, Vector3::new(0.0, 0.0, G));
    // Free fall: v̇ = −g e_z, tilted, and the reading is zero.
    let mut tilted = s;
    tilted.q = quat_exp(&Vector3::new(0.3, 0.2, 0.0));
    d.vel = Vector3::new(0.0, 0.0, -G);
    let (_, f) = ideal_imu(&tilted, &d, G, &Vector3::zeros());
    assert!(f.norm() < 1e-12);
    // Spinning about z at ω, 0.1 m out along x: ω² r toward the axis.
    let mut spin = s;
    spin.omega = Vector3::new(0.0, 0.0, 3.0);
    let mut d = spin;
    d.vel = Vector3::new(0.0, 0.0, -G);
    d.omega = Vector3::new(0.0, 0.0, 2.0);
    let r = Vector3::new(0.1, 0.0, 0.0);
    let (w, f) = ideal_imu(&spin, &d, G, &r);
    assert_eq!(w, spin.omega);
    assert_relative_eq!(f, Vector3::new(-9.0 * 0.1, 2.0 * 0.1, 0.0), epsilon = 1e-12);
}
