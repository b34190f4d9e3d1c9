//! Heading from the magnetometer (PX4's `EKF2_MAG_TYPE` heading): the
//! azimuth of the field levelled by the estimate, h(x) = atan2(w_y, w_x)
//! with w = R(q̂ ⊗ Exp(δθ)) m.

use super::Rows;
use crate::ins::filter::{self, block, Err15};
use crate::ins::nav::Nav;
use crate::quat::wrap_pi;
use crate::real::ScalarReal;
use nalgebra::Vector3;

/// ν = declination − atan2(w_y, w_x) with w = R̂ m; no row when the field
/// has no horizontal part. The row is the exact derivative along
/// R = R̂ Exp(δθ): w moves by −R̂[m]× δθ, so a tilt error moves the heading
/// too (the field's vertical part tips into the horizontal), evaluated at
/// the prediction: the field at the declination, with the measurement's
/// own horizontal and vertical size. `heading_only` keeps the world-z part
/// of the body-frame error only (PX4's heading fusion), so that a
/// disturbed field cannot tilt the estimate.
pub(super) fn rows<T: ScalarReal>(
    nav: &Nav<T>,
    m: &[T; 3],
    sigma: T,
    declination: T,
    heading_only: bool,
) -> Rows<T> {
    let r = nav.rotation();
    let mb = Vector3::from(*m);
    let w = r * mb;
    let n = w.x * w.x + w.y * w.y;
    if n <= T::zero() {
        return Rows::none();
    }
    let nu = wrap_pi(declination - w.y.atan2(w.x));
    let (sd, cd) = declination.sin_cos();
    let hm = n.sqrt();
    let wp = Vector3::new(hm * cd, hm * sd, w.z);
    let daz = Vector3::new(-wp.y / n, wp.x / n, T::zero());
    let row = if heading_only {
        // e_zᵀ R̂: the world-z part of the body-frame error.
        r.row(2).into_owned()
    } else {
        -(daz.transpose() * r * filter::skew(&(r.transpose() * wp)))
    };
    let mut h = Err15::zeros();
    for i in 0..3 {
        h[block::TH + i] = row[i];
    }
    Rows::one(h, nu, sigma)
}
