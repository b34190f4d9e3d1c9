//! Values of the IMU EKF pinned by hand or by an independent computation:
//! the levelling, the bias correction, the measurement innovations' signs
//! and NIS, the order buffered measurements fuse in, the pseudo-
//! measurement's timeout, the covariance reset and the down-sampler.

use super::filter::{reset, skew, Cov};
use super::*;
use crate::quat::quat_log;
use crate::quat::rotation;
use approx::assert_relative_eq;
use nalgebra::{Matrix3, SMatrix};

use super::tests::{config, G};

pub(super) fn sample(t: f64, gyro: [f64; 3], accel: [f64; 3]) -> ImuSample {
    ImuSample {
        t,
        gyro,
        accel,
        clipped: [false; 3],
    }
}

fn hover(t: f64) -> ImuSample {
    sample(t, [0.0; 3], [0.0, 0.0, G])
}

fn fix(t: f64, p: [f64; 3], sigma: f64) -> Aiding {
    Aiding {
        t,
        aid: Aid::Position {
            p,
            sigma: [sigma; 3],
        },
    }
}

/// Roll and pitch from a resting accelerometer, yaw from the field: the
/// reading of a body at (0.2, −0.3, 0.7) rad gives those angles back.
#[test]
fn alignment_gives_back_the_attitude_of_the_readings() {
    let r = rotation(
        &Nav::from_euler(&{
            let mut e = crate::State::zeros();
            e[crate::idx::PHI] = 0.2;
            e[crate::idx::THETA] = -0.3;
            e[crate::idx::PSI] = 0.7;
            e
        })
        .q,
    );
    let accel = r.transpose() * Vector3::new(0.0, 0.0, G);
    let mag = r.transpose() * Vector3::new(0.21, 0.0, -0.43);
    let ins: Ins = Ins::aligned(config(0.0), &accel.into(), Some(&mag.into()), 0.0);
    let x = ins.estimate();
    assert_relative_eq!(x[crate::idx::PHI], 0.2, epsilon = 1e-12);
    assert_relative_eq!(x[crate::idx::THETA], -0.3, epsilon = 1e-12);
    assert_relative_eq!(x[crate::idx::PSI], 0.7, epsilon = 1e-12);
    let level: Ins = Ins::aligned(config(0.0), &accel.into(), None, 0.0);
    assert_relative_eq!(level.estimate()[crate::idx::THETA], -0.3, epsilon = 1e-12);
    assert_eq!(level.estimate()[crate::idx::PSI], 0.0);
}

/// The estimated biases come off the readings: a gyro and accelerometer
/// reading exactly their biases at rest leave the output still.
#[test]
fn the_estimated_biases_are_taken_off_the_readings() {
    let nav = Nav {
        bg: Vector3::new(0.01, -0.02, 0.03),
        ba: Vector3::new(0.1, -0.05, 0.2),
        ..Nav::default()
    };
    let mut ins: Ins = Ins::new(config(0.0), nav, 0.0);
    for k in 1..=500 {
        let s = sample(k as f64 * 0.002, [0.01, -0.02, 0.03], [0.1, -0.05, G + 0.2]);
        ins.push_imu(&s).unwrap();
    }
    let out = ins.output();
    assert!(out.p.norm() < 1e-12 && out.v.norm() < 1e-12, "{out:?}");
    assert!(quat_log(&out.q).norm() < 1e-12, "{:?}", out.q);
}

/// The sign of each innovation and the NIS by hand. From σ_p = σ_v = 0.1:
/// a position fix 0.2 m off with σ 0.1 has S = 0.01 + 0.01 and NIS
/// 0.04 / 0.02 = 2 per component, and moves the estimate half-way; a
/// velocity fix of +1 m/s, a height fix 0.2 m above, each toward itself.
#[test]
fn fixes_pull_toward_themselves_with_the_nis_by_hand() {
    let mut ins: Ins = Ins::new(config(0.0), Nav::default(), 0.0);
    ins.push_aiding(&fix(0.0, [0.2, -0.2, 0.2], 0.1)).unwrap();
    let n = ins.take_nis();
    assert_eq!(n.count, 3);
    assert_relative_eq!(n.sum, 6.0, max_relative = 1e-12);
    assert_relative_eq!(
        ins.stats().nis[AidKind::Position as usize],
        6.0,
        max_relative = 1e-12
    );
    assert_relative_eq!(
        ins.output().p,
        Vector3::new(0.1, -0.1, 0.1),
        epsilon = 1e-12
    );
    assert_eq!(ins.take_nis().count, 0, "taken once");

    let mut ins: Ins = Ins::new(config(0.0), Nav::default(), 0.0);
    let vel = Aiding {
        t: 0.0,
        aid: Aid::Velocity {
            v: [1.0, 0.0, 0.0],
            sigma: [0.1; 3],
        },
    };
    ins.push_aiding(&vel).unwrap();
    assert_relative_eq!(ins.output().v.x, 0.5, epsilon = 1e-12);
    let height = Aiding {
        t: 0.0,
        aid: Aid::Height { z: 0.2, sigma: 0.1 },
    };
    ins.push_aiding(&height).unwrap();
    assert_relative_eq!(ins.output().p.z, 0.1, epsilon = 1e-12);
    assert_eq!(ins.stats().fused[AidKind::Height as usize], 1);
    assert_relative_eq!(
        ins.stats().nis[AidKind::Height as usize],
        2.0,
        max_relative = 1e-12
    );
}

/// Measurements fused at once by `push_aidings` move the output at once,
/// as the same one through `push_aiding` does.
#[test]
fn push_aidings_carries_the_output_forward_at_once() {
    let mut a: Ins = Ins::new(config(0.0), Nav::default(), 0.0);
    for k in 1..=5 {
        a.push_imu(&hover(k as f64 * 0.002)).unwrap();
    }
    let mut b = a.clone();
    let f = fix(0.01, [0.2, 0.0, 0.0], 0.1);
    assert_eq!(a.push_aidings([&f]), 0);
    b.push_aiding(&f).unwrap();
    assert!(a.output().p.x > 0.05, "{:?}", a.output().p);
    assert_eq!(a.output(), b.output());
}

/// Buffered measurements fuse in the order they were taken, not the order
/// they came: the estimate is the same, bit for bit, as when they come in
/// order; equal times keep the order they came in.
#[test]
fn buffered_measurements_fuse_in_the_order_they_were_taken() {
    let fly = |order: &[Aiding]| {
        let mut ins: Ins = Ins::new(config(0.05), Nav::default(), 0.0);
        for k in 1..=50 {
            ins.push_imu(&hover(k as f64 * 0.002)).unwrap();
        }
        for a in order {
            ins.push_aiding(a).unwrap();
        }
        for k in 51..=100 {
            ins.push_imu(&hover(k as f64 * 0.002)).unwrap();
        }
        *ins.delayed().0
    };
    let (a, b, c) = (
        fix(0.06, [0.3, 0.0, 0.0], 0.1),
        fix(0.07, [0.0, -0.2, 0.1], 0.05),
        fix(0.08, [0.1, 0.1, -0.3], 0.2),
    );
    let in_order = fly(&[a, b, c]);
    assert_eq!(fly(&[c, a, b]), in_order);
    assert_eq!(fly(&[b, c, a]), in_order);
    assert_ne!(fly(&[a, b]), in_order, "each fix counts");
    // Two taken at once: the order they came in.
    let d = fix(0.07, [0.5, 0.5, 0.5], 0.05);
    assert_eq!(fly(&[b, d, a]), fly(&[a, b, d]));
    assert_ne!(fly(&[a, d, b]), fly(&[a, b, d]));
}

/// The constant-position pseudo-measurement starts once no position has
/// been fused for the timeout, not before; fixes keep it off.
#[test]
fn the_pseudo_measurement_waits_for_its_timeout() {
    let mut cfg = config(0.0);
    cfg.no_aid_sigma = 10.0;
    cfg.no_aid_timeout = 1.0;
    let mut ins: Ins = Ins::new(cfg, Nav::default(), 0.0);
    let fake = |i: &Ins| i.stats().fused[AidKind::FakePosition as usize];
    for k in 1..=495 {
        ins.push_imu(&hover(k as f64 * 0.002)).unwrap();
    }
    assert_eq!(fake(&ins), 0, "at 0.99 s");
    for k in 496..=510 {
        ins.push_imu(&hover(k as f64 * 0.002)).unwrap();
    }
    assert!(fake(&ins) > 0, "at 1.02 s");
    let mut fixed: Ins = Ins::new(cfg, Nav::default(), 0.0);
    for k in 1..=1500 {
        let t = k as f64 * 0.002;
        fixed.push_imu(&hover(t)).unwrap();
        if k % 50 == 0 {
            fixed.push_aiding(&fix(t, [0.0; 3], 0.1)).unwrap();
        }
    }
    assert_eq!(fake(&fixed), 0);
}

/// A measurement with any non-finite value or σ is refused, each kind.
#[test]
fn any_non_finite_part_of_a_measurement_is_refused() {
    let nan = f64::NAN;
    let bad = [
        Aid::Position {
            p: [0.0, nan, 0.0],
            sigma: [0.1; 3],
        },
        Aid::Position {
            p: [0.0; 3],
            sigma: [0.1, 0.1, nan],
        },
        Aid::Velocity {
            v: [nan, 0.0, 0.0],
            sigma: [0.1; 3],
        },
        Aid::Velocity {
            v: [0.0; 3],
            sigma: [nan, 0.1, 0.1],
        },
        Aid::Attitude {
            q: [1.0, 0.0, nan, 0.0],
            sigma: 0.1,
        },
        Aid::Attitude {
            q: [1.0, 0.0, 0.0, 0.0],
            sigma: nan,
        },
        Aid::Height { z: nan, sigma: 0.1 },
        Aid::Height { z: 0.0, sigma: nan },
        Aid::Magnetometer {
            m: [0.2, nan, -0.4],
            sigma: 0.1,
        },
        Aid::Magnetometer {
            m: [0.2, 0.0, -0.4],
            sigma: nan,
        },
    ];
    for aid in bad {
        let mut ins: Ins = Ins::new(config(0.0), Nav::default(), 0.0);
        assert_eq!(
            ins.push_aiding(&Aiding { t: 0.0, aid }),
            Err(Refusal::NotFinite),
            "{aid:?}"
        );
        assert_eq!(ins.stats().refused, 1);
    }
}

/// The covariance reset by hand: the attitude rows and columns become
/// G P Gᵀ with G = I − [½ δθ]×, the attitude block G P_θθ Gᵀ, the rest
/// untouched.
#[test]
fn the_reset_rotates_the_attitude_rows_and_columns() {
    let a = SMatrix::<f64, 15, 15>::from_fn(|i, j| ((i * 7 + j * 3) % 11) as f64 * 0.1 - 0.4);
    let p0: Cov = a * a.transpose() + Cov::identity();
    let dth = Vector3::new(0.1, -0.2, 0.3);
    let mut p = p0;
    reset(&mut p, &dth);
    let g = Matrix3::identity() - skew(&(dth * 0.5));
    let mut big = Cov::identity();
    big.fixed_view_mut::<3, 3>(6, 6).copy_from(&g);
    let want = big * p0 * big.transpose();
    assert_relative_eq!(p, want, epsilon = 1e-12);
    assert_ne!(p, p0);
}

/// Only a late sample starts a resync: a sample too soon is refused and
/// forgotten, so a later one beyond the gap limit from the last taken
/// sample is refused too (it is 3.9 periods after the too-soon one, which
/// would count as a step had that one been kept).
#[test]
fn a_sample_too_soon_starts_no_resync() {
    let mut cfg = config(0.0);
    cfg.imu = ImuLimits {
        gyro_range: 0.0,
        accel_range: 0.0,
        period: 0.002,
    };
    let mut ins: Ins = Ins::new(cfg, Nav::default(), 0.0);
    ins.push_imu(&hover(0.002)).unwrap();
    assert_eq!(
        ins.push_imu(&hover(0.002 + 0.0006)),
        Err(Refusal::BadTiming)
    );
    assert_eq!(
        ins.push_imu(&hover(0.002 + 0.0084)),
        Err(Refusal::BadTiming)
    );
    assert_eq!(ins.stats().imu_resyncs, 0);
    // The late one does: the next sample a period after it is taken.
    ins.push_imu(&hover(0.002 + 0.0084 + 0.002)).unwrap();
    assert_eq!(ins.stats().imu_resyncs, 1);
    assert_eq!(ins.stats().imu_timing, 2);
}

/// A magnetometer reading is refused within 3° of the vertical and taken
/// beyond, whatever the field's unit (0.45 gauss or 45 µT).
#[test]
fn a_field_near_vertical_is_refused_in_any_unit() {
    for n in [0.45, 45.0] {
        for (deg, taken) in [(2.0, false), (4.0, true), (60.0, true)] {
            let a: f64 = f64::to_radians(deg);
            let m = [n * a.sin(), 0.0, -n * a.cos()];
            let mut ins: Ins = Ins::new(config(0.0), Nav::default(), 0.0);
            let got = ins.push_aiding(&Aiding {
                t: 0.0,
                aid: Aid::Magnetometer { m, sigma: 0.05 },
            });
            assert_eq!(got.is_ok(), taken, "{n} at {deg}°: {got:?}");
        }
    }
}

/// The gyro bias is estimated with its sign: a still body whose gyro reads
/// 0.02 rad/s on z, held by attitude fixes, learns b_g,z → 0.02.
#[test]
fn a_gyro_bias_is_learnt_with_its_sign() {
    let mut ins: Ins = Ins::new(config(0.0), Nav::default(), 0.0);
    for k in 1..=5000 {
        let t = k as f64 * 0.002;
        ins.push_imu(&sample(t, [0.0, 0.0, 0.02], [0.0, 0.0, G]))
            .unwrap();
        if k % 5 == 0 {
            let att = Aiding {
                t,
                aid: Aid::Attitude {
                    q: [1.0, 0.0, 0.0, 0.0],
                    sigma: 0.002,
                },
            };
            ins.push_aiding(&att).unwrap();
        }
    }
    let bg = ins.output().bg;
    assert!((bg.z - 0.02).abs() < 2e-3 && bg.x.abs() < 1e-3, "{bg:?}");
}

/// A σ of zero is no sensor's, for every kind; a measurement taken exactly
/// 1 s after the newest sample is still taken (more than 1 s is not).
#[test]
fn zero_sigma_is_implausible_and_one_second_ahead_is_taken() {
    let zero = [
        Aid::Position {
            p: [0.0; 3],
            sigma: [0.1, 0.0, 0.1],
        },
        Aid::Velocity {
            v: [0.0; 3],
            sigma: [0.0, 0.1, 0.1],
        },
        Aid::Attitude {
            q: [1.0, 0.0, 0.0, 0.0],
            sigma: 0.0,
        },
        Aid::Height { z: 0.0, sigma: 0.0 },
        Aid::Magnetometer {
            m: [0.2, 0.0, -0.4],
            sigma: 0.0,
        },
    ];
    for aid in zero {
        let mut ins: Ins = Ins::new(config(0.0), Nav::default(), 0.0);
        assert_eq!(
            ins.push_aiding(&Aiding { t: 0.0, aid }),
            Err(Refusal::Implausible),
            "{aid:?}"
        );
    }
    let mut ins: Ins = Ins::new(config(0.5), Nav::default(), 0.0);
    ins.push_imu(&hover(0.25)).unwrap();
    assert_eq!(ins.push_aiding(&fix(1.25, [0.0; 3], 0.1)), Ok(()));
    assert_eq!(
        ins.push_aiding(&fix(1.25 + 1e-9, [0.0; 3], 0.1)),
        Err(Refusal::Implausible)
    );
}

/// The navigation solution of an Euler state keeps its position and
/// velocity.
#[test]
fn from_euler_keeps_position_and_velocity() {
    let mut e = crate::State::zeros();
    for (i, v) in [(0, 1.0), (1, -2.0), (2, 3.0), (6, 0.4), (7, -0.5), (8, 0.6)] {
        e[i] = v;
    }
    let n = Nav::from_euler(&e);
    assert_eq!(
        (n.p, n.v),
        (Vector3::new(1.0, -2.0, 3.0), Vector3::new(0.4, -0.5, 0.6))
    );
}

/// The accelerometer bias is learnt with its sign: a still body whose
/// accelerometer reads 0.3 m/s² too much on z, held by position fixes,
/// learns b_a,z → 0.3.
#[test]
fn an_accelerometer_bias_is_learnt_with_its_sign() {
    let mut ins: Ins = Ins::new(config(0.0), Nav::default(), 0.0);
    for k in 1..=5000 {
        let t = k as f64 * 0.002;
        ins.push_imu(&sample(t, [0.0; 3], [0.0, 0.0, G + 0.3]))
            .unwrap();
        if k % 5 == 0 {
            ins.push_aiding(&fix(t, [0.0; 3], 0.01)).unwrap();
        }
    }
    let ba = ins.output().ba;
    assert!((ba.z - 0.3).abs() < 0.03 && ba.x.abs() < 0.01, "{ba:?}");
}

/// After a fusion the output is the delayed state carried through the
/// buffered samples in the order they came (a turning body, so the order
/// shows), and with a buffer shorter than the horizon a fix fused on the
/// early run moves the output at once.
#[test]
fn the_output_is_the_delayed_state_through_the_buffer_in_order() {
    let turning = |k: usize| {
        let t = k as f64 * 0.002;
        sample(
            t,
            [0.5 * (k as f64 * 0.3).sin(), 0.2, -0.4 + 0.01 * k as f64],
            [0.3, -0.2, G],
        )
    };
    let mut ins: Ins = Ins::new(config(0.02), Nav::default(), 0.0);
    for k in 1..=30 {
        ins.push_imu(&turning(k)).unwrap();
    }
    // Taken at 41 ms: buffered now (the horizon is at 40 ms), fused by the
    // next sample (42 ms).
    ins.push_aiding(&fix(0.041, [0.01, 0.0, 0.0], 0.1)).unwrap();
    assert_eq!(ins.stats().fused[AidKind::Position as usize], 0);
    ins.push_imu(&turning(31)).unwrap();
    assert_eq!(ins.stats().fused[AidKind::Position as usize], 3);
    let (nav, _, t) = ins.delayed();
    let mut want = *nav;
    let first = (t / 0.002).round() as usize + 1;
    for k in first..=31 {
        let s = turning(k);
        let w = Vector3::from(s.gyro) - want.bg;
        let f = Vector3::from(s.accel) - want.ba;
        want.propagate(&w, &f, 0.002, G);
    }
    assert!(first < 31, "samples buffered");
    assert_relative_eq!(ins.output().p, want.p, epsilon = 1e-12);
    assert_relative_eq!(
        quat_log(&ins.output().q),
        quat_log(&want.q),
        epsilon = 1e-12
    );

    let run = |with_fix: bool| {
        let mut ins: Ins<4, 32> = Ins::new(config(0.05), Nav::default(), 0.0);
        for k in 1..=4 {
            ins.push_imu(&hover(k as f64 * 0.002)).unwrap();
        }
        if with_fix {
            ins.push_aiding(&fix(0.003, [0.2, 0.0, 0.0], 0.1)).unwrap();
        }
        for k in 5..=6 {
            ins.push_imu(&hover(k as f64 * 0.002)).unwrap();
        }
        ins.output().p.x
    };
    assert!(
        run(true) > run(false) + 0.05,
        "{} vs {}",
        run(true),
        run(false)
    );
}
