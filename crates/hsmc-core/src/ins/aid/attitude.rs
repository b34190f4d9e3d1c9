//! Attitude (motion capture): the rotation from the estimate to the
//! measurement, h(x) = q̂ ⊗ Exp(δθ).

use super::Rows;
use crate::ins::filter::block;
use crate::ins::nav::Nav;
use crate::quat::{quat_conj, quat_log, quat_mul};
use crate::real::ScalarReal;

/// ν = Log(q̂⁻¹ ⊗ q_m), the body-frame rotation vector the estimate is off
/// by; the rows pick δθ (exact as ν → 0, where the filter fuses it).
pub(super) fn rows<T: ScalarReal>(nav: &Nav<T>, q: &[T; 4], sigma: T) -> Rows<T> {
    let nu = quat_log(&quat_mul(&quat_conj(&nav.q), q));
    Rows::axes(block::TH, &nu, &[sigma; 3])
}
