//! The 16 signals of the paper's figures, named as the published CSV files
//! and as the run CSV's columns: the one list the static figures, the
//! comparison with the published curves and the report page's charts
//! (`page::flights::CHARTS`) read.

use hsmc_core::idx;
use hsmc_sim::LogRow;

/// One figure's signal.
#[derive(Clone, Copy)]
pub struct Signal {
    /// File key as in the published data (`xuav` → `{scenario}_xuav.csv`).
    pub key: &'static str,
    /// The run CSV's column of the value, and of its reference.
    pub column: &'static str,
    pub reference_column: Option<&'static str>,
    pub title: &'static str,
    /// Axis label with unit.
    pub axis: &'static str,
    pub value: fn(&LogRow) -> f64,
    /// The reference drawn with it, if any.
    pub reference: Option<fn(&LogRow) -> f64>,
}

macro_rules! state_signal {
    ($key:literal, $column:literal, $title:literal, $axis:literal, $field:ident, $i:expr, $r:expr) => {
        state_signal!($key, $column, None, $title, $axis, $field, $i, $r)
    };
    ($key:literal, $column:literal, $refcol:expr, $title:literal, $axis:literal, $field:ident, $i:expr, $r:expr) => {
        Signal {
            key: $key,
            column: $column,
            reference_column: $refcol,
            title: $title,
            axis: $axis,
            value: |r| r.$field[$i],
            reference: $r,
        }
    };
}

/// The paper's 16 figures per scenario, in its order.
pub const SIGNALS: [Signal; 16] = [
    state_signal!(
        "xuav",
        "x",
        Some("x_ref"),
        "x tracking",
        "x (m)",
        x,
        idx::X,
        Some(|r| r.reference.pos[0])
    ),
    state_signal!(
        "yuav",
        "y",
        Some("y_ref"),
        "y tracking",
        "y (m)",
        x,
        idx::Y,
        Some(|r| r.reference.pos[1])
    ),
    state_signal!(
        "zuav",
        "z",
        Some("z_ref"),
        "z tracking",
        "z (m)",
        x,
        idx::Z,
        Some(|r| r.reference.pos[2])
    ),
    state_signal!(
        "xhuav",
        "x_hat",
        "estimated x",
        "x̂ (m)",
        x_hat,
        idx::X,
        None
    ),
    state_signal!(
        "yhuav",
        "y_hat",
        "estimated y",
        "ŷ (m)",
        x_hat,
        idx::Y,
        None
    ),
    state_signal!(
        "zhuav",
        "z_hat",
        "estimated z",
        "ẑ (m)",
        x_hat,
        idx::Z,
        None
    ),
    state_signal!("phiuav", "phi", "roll", "φ (rad)", x, idx::PHI, None),
    state_signal!("thetauav", "theta", "pitch", "θ (rad)", x, idx::THETA, None),
    state_signal!(
        "psiuav",
        "psi",
        Some("psi_ref"),
        "yaw",
        "ψ (rad)",
        x,
        idx::PSI,
        Some(|r| r.reference.pos[3])
    ),
    state_signal!(
        "phihuav",
        "phi_hat",
        "estimated roll",
        "φ̂ (rad)",
        x_hat,
        idx::PHI,
        None
    ),
    state_signal!(
        "thetahuav",
        "theta_hat",
        "estimated pitch",
        "θ̂ (rad)",
        x_hat,
        idx::THETA,
        None
    ),
    state_signal!(
        "psihuav",
        "psi_hat",
        "estimated yaw",
        "ψ̂ (rad)",
        x_hat,
        idx::PSI,
        None
    ),
    state_signal!("fzuav", "fz", "total thrust Fz", "Fz (N)", u, 0, None),
    state_signal!("c1uav", "c1", "roll torque C1", "C1 (N·m)", u, 1, None),
    state_signal!("c2uav", "c2", "pitch torque C2", "C2 (N·m)", u, 2, None),
    state_signal!("c3uav", "c3", "yaw torque C3", "C3 (N·m)", u, 3, None),
];

/// The signals `hsmc reproduce` checks.
pub const REPRODUCED: [&str; 5] = ["xuav", "yuav", "zuav", "psiuav", "fzuav"];

pub fn by_key(key: &str) -> Option<&'static Signal> {
    SIGNALS.iter().find(|s| s.key == key)
}
