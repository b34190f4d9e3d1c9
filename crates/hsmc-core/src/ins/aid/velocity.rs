//! Velocity (GPS): h(x) = v.

use super::Rows;
use crate::ins::filter::block;
use crate::ins::nav::Nav;
use crate::real::ScalarReal;
use nalgebra::Vector3;

/// ν = v_m − v̂ per axis; the rows pick δv.
pub(super) fn rows<T: ScalarReal>(nav: &Nav<T>, v: &[T; 3], sigma: &[T; 3]) -> Rows<T> {
    let nu = Vector3::from(*v) - nav.v;
    Rows::axes(block::V, &nu, sigma)
}
