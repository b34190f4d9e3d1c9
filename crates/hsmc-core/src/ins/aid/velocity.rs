//! Velocity (GPS): h(x) = v.

use super::Rows;
use crate::ins::filter::block;
use crate::ins::nav::Nav;
use nalgebra::Vector3;

/// ν = v_m − v̂ per axis; the rows pick δv.
pub(super) fn rows(nav: &Nav, v: &[f64; 3], sigma: &[f64; 3]) -> Rows {
    let nu = Vector3::from(*v) - nav.v;
    Rows::axes(block::V, &nu, sigma)
}
