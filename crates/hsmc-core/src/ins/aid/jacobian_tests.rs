//! Each measurement model's rows against a central finite difference of
//! its innovation over the error state: ν(x̂ ⊞ δx) = ν(x̂) − H δx, with δx
//! injected as the filter injects it ([`Nav::inject`]). The measurements
//! agree with the state (ν ≈ 0), where the filter's linearisation is
//! exact; the heading is also checked at a large innovation.

use super::{Aid, Rows};
use crate::ins::filter::Err15;
use crate::ins::nav::Nav;
use crate::quat::{from_euler_angles, rotation};
use nalgebra::Vector3;

/// A tilted, turned, moving vehicle with biases.
fn nav() -> Nav {
    Nav {
        p: Vector3::new(1.0, -2.0, 3.0),
        v: Vector3::new(0.4, 0.2, -0.3),
        q: from_euler_angles(0.3, -0.2, 1.1),
        bg: Vector3::new(0.01, -0.02, 0.005),
        ba: Vector3::new(0.1, 0.05, -0.08),
    }
}

fn rows(aid: &Aid, nav: &Nav, declination: f64, heading_only: bool) -> Rows<f64> {
    aid.rows(nav, declination, heading_only)
}

/// Every row of `aid` at `nav` equals −∂ν/∂δx by central differences
/// (step 1e-6) to `tol`; the number of rows is `n`.
fn check(aid: &Aid, nav: &Nav, declination: f64, heading_only: bool, n: usize, tol: f64) {
    let at = rows(aid, nav, declination, heading_only);
    assert_eq!(at.len, n, "{aid:?}");
    let eps = 1e-6;
    for (k, (h, _, _)) in at.as_slice().iter().enumerate() {
        for i in 0..15 {
            let nu = |s: f64| {
                let mut dx = Err15::zeros();
                dx[i] = s * eps;
                let mut x = *nav;
                x.inject(&dx);
                rows(aid, &x, declination, heading_only).rows[k].1
            };
            let fd = -(nu(1.0) - nu(-1.0)) / (2.0 * eps);
            assert!(
                (h[i] - fd).abs() < tol,
                "{aid:?} row {k}, state {i}: H = {} against {fd}",
                h[i]
            );
        }
    }
}

#[test]
fn position_velocity_and_height_rows_are_their_jacobians() {
    let x = nav();
    let p = [1.0, -2.0, 3.0];
    let v = [0.4, 0.2, -0.3];
    check(
        &Aid::Position { p, sigma: [0.1; 3] },
        &x,
        0.0,
        false,
        3,
        1e-8,
    );
    check(
        &Aid::Velocity { v, sigma: [0.1; 3] },
        &x,
        0.0,
        false,
        3,
        1e-8,
    );
    check(&Aid::Height { z: 3.0, sigma: 0.5 }, &x, 0.0, false, 1, 1e-8);
    check(
        &Aid::Horizontal {
            p: [1.0, -2.0],
            sigma: 0.5,
        },
        &x,
        0.0,
        false,
        2,
        1e-8,
    );
    // The horizontal fix's rows are the position's x and y rows, its
    // innovations the fix's offsets, and the height is left alone.
    let fix = |p: [f64; 3]| rows(&Aid::Position { p, sigma: [0.3; 3] }, &x, 0.0, false);
    let flat = rows(
        &Aid::Horizontal {
            p: [1.5, -2.25],
            sigma: 0.3,
        },
        &x,
        0.0,
        false,
    );
    let full = fix([1.5, -2.25, 9.0]);
    for k in 0..2 {
        assert_eq!(flat.rows[k].0, full.rows[k].0);
        assert_eq!(flat.rows[k].2, 0.3);
    }
    assert_eq!((flat.rows[0].1, flat.rows[1].1), (0.5, -0.25));
    let r = rows(
        &Aid::Position {
            p: [2.0, -2.0, 3.5],
            sigma: [0.1, 0.2, 0.3],
        },
        &x,
        0.0,
        false,
    );
    assert_eq!(
        r.rows.map(|(_, nu, s)| (nu, s)),
        [(1.0, 0.1), (0.0, 0.2), (0.5, 0.3)]
    );
}

#[test]
fn the_attitude_rows_are_its_jacobian_near_the_estimate() {
    let x = nav();
    check(
        &Aid::Attitude {
            q: x.q,
            sigma: 0.01,
        },
        &x,
        0.0,
        false,
        3,
        1e-8,
    );
    // A measurement 0.01 rad off: the rows are −I and the innovation is
    // the body-frame rotation vector.
    let off = crate::quat::quat_mul(&x.q, &crate::quat::quat_exp(&Vector3::new(0.01, 0.0, 0.0)));
    let r = rows(
        &Aid::Attitude {
            q: off,
            sigma: 0.01,
        },
        &x,
        0.0,
        false,
    );
    assert!((r.rows[0].1 - 0.01).abs() < 1e-15 && r.rows[1].1.abs() < 1e-15);
}

/// The body-frame field of a world field at declination `d` and
/// inclination 60° down, seen from `nav`.
fn field(nav: &Nav, d: f64) -> [f64; 3] {
    let (s, c) = libm::sincos(d);
    let (h, z) = (0.5, -0.5 * 3f64.sqrt());
    let w = Vector3::new(h * c, h * s, z);
    (rotation(&nav.q).transpose() * w).into()
}

#[test]
fn the_heading_row_is_its_jacobian_tilt_included() {
    let x = nav();
    for d in [0.0, 0.2, -2.5] {
        let m = field(&x, d);
        check(&Aid::Magnetometer { m, sigma: 0.05 }, &x, d, false, 1, 1e-7);
    }
    // Heading only: the row is the world-z part of the body-frame error,
    // e_zᵀ R̂, whatever the field's inclination.
    let m = field(&x, 0.2);
    let only = rows(&Aid::Magnetometer { m, sigma: 0.05 }, &x, 0.2, true);
    let r = rotation(&x.q);
    for i in 0..15 {
        let want = if (6..9).contains(&i) {
            r[(2, i - 6)]
        } else {
            0.0
        };
        assert_eq!(only.rows[0].0[i], want, "state {i}");
    }
}

#[test]
fn the_heading_innovation_is_the_wrapped_azimuth_error() {
    let x = nav();
    // The field points 0.3 rad off the declination: ν = −0.3, wrapped.
    let m = field(&x, 0.3);
    let r = rows(&Aid::Magnetometer { m, sigma: 0.05 }, &x, 0.0, false);
    assert!((r.rows[0].1 + 0.3).abs() < 1e-12, "{}", r.rows[0].1);
    let m = field(&x, 3.0);
    let r = rows(&Aid::Magnetometer { m, sigma: 0.05 }, &x, -3.0, false);
    assert!((r.rows[0].1 - (2.0 * core::f64::consts::PI - 6.0)).abs() < 1e-12);
    // A vertical field has no heading: no row (a yaw-only attitude keeps
    // it exactly vertical).
    let turned = Nav {
        q: from_euler_angles(0.0, 0.0, 0.7),
        ..nav()
    };
    let down = Aid::Magnetometer {
        m: [0.0, 0.0, -1.0],
        sigma: 0.05,
    };
    assert_eq!(rows(&down, &turned, 0.0, false).len, 0);
}
