//! Height (barometer): h(x) = p_z.

use super::Rows;
use crate::ins::filter::{block, unit};
use crate::ins::nav::Nav;
use crate::real::ScalarReal;

/// ν = z_m − ẑ; the row picks δp_z.
pub(super) fn rows<T: ScalarReal>(nav: &Nav<T>, z: T, sigma: T) -> Rows<T> {
    Rows::one(unit(block::P + 2), z - nav.p.z, sigma)
}
