//! The airframe table's example entry (feature `example-airframe`): what
//! a new airframe costs is this file and its line in the table.

use super::hummingbird;
use crate::rigid_body::Airframe;

/// The payload (kg), a point mass at the centre of mass: the inertia
/// about the centre does not change.
const PAYLOAD: f64 = 0.15;

/// RotorPy's Hummingbird carrying [`PAYLOAD`] at its centre.
pub(super) fn hummingbird_payload() -> Airframe {
    let base = hummingbird();
    Airframe {
        mass: base.mass + PAYLOAD,
        ..base
    }
}
