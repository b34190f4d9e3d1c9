//! Height (barometer): h(x) = p_z.

use super::Rows;
use crate::ins::filter::{block, unit};
use crate::ins::nav::Nav;

/// ν = z_m − ẑ; the row picks δp_z.
pub(super) fn rows(nav: &Nav, z: f64, sigma: f64) -> Rows {
    Rows::one(unit(block::P + 2), z - nav.p.z, sigma)
}
