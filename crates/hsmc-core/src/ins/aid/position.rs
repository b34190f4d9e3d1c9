//! Position (motion capture, GPS): h(x) = p.

use super::Rows;
use crate::ins::filter::block;
use crate::ins::nav::Nav;
use crate::real::ScalarReal;
use nalgebra::Vector3;

/// ν = p_m − p̂ per axis; the rows pick δp.
pub(in crate::ins) fn rows<T: ScalarReal>(nav: &Nav<T>, p: &[T; 3], sigma: &[T; 3]) -> Rows<T> {
    let nu = Vector3::from(*p) - nav.p;
    Rows::axes(block::P, &nu, sigma)
}

/// The x and y rows of [`rows`]: a fix whose height is not fused.
pub(in crate::ins) fn horizontal_rows<T: ScalarReal>(
    nav: &Nav<T>,
    p: &[T; 2],
    sigma: T,
) -> Rows<T> {
    let nu = Vector3::new(p[0] - nav.p.x, p[1] - nav.p.y, T::zero());
    Rows::first_axes(block::P, &nu, &[sigma; 3], 2)
}
