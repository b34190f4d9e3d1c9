//! Position (motion capture, GPS): h(x) = p.

use super::Rows;
use crate::ins::filter::block;
use crate::ins::nav::Nav;
use nalgebra::Vector3;

/// ν = p_m − p̂ per axis; the rows pick δp.
pub(in crate::ins) fn rows(nav: &Nav, p: &[f64; 3], sigma: &[f64; 3]) -> Rows {
    let nu = Vector3::from(*p) - nav.p;
    Rows::axes(block::P, &nu, sigma)
}
