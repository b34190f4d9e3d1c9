//! The numbers of a leaderboard cell a table shows, by their place in
//! `leaderboard.json`: what the report's page draws its table from.

use serde::Serialize;

/// A number of a [`super::Cell`] as `leaderboard.json` holds it: its path in the
/// cell's JSON (names and array indices, dot-separated), the heading
/// (with the unit) and the digits shown. The report's page draws its
/// leaderboard table from [`CELL_COLUMNS`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct CellColumn {
    pub path: &'static str,
    pub head: &'static str,
    pub digits: usize,
}

/// The numbers of a cell a table shows, in order.
pub const CELL_COLUMNS: [CellColumn; 12] = {
    const fn c(path: &'static str, head: &'static str, digits: usize) -> CellColumn {
        CellColumn { path, head, digits }
    }
    [
        c("rank", "rank", 0),
        c("runs", "runs", 0),
        c("diverged", "diverged", 0),
        c("position_rmse.mean", "position RMSE (m)", 3),
        c("position_rmse.lo", "low (m)", 3),
        c("position_rmse.hi", "high (m)", 3),
        c("rmse.0.mean", "RMSE x (m)", 3),
        c("rmse.1.mean", "RMSE y (m)", 3),
        c("rmse.2.mean", "RMSE z (m)", 3),
        c("rmse.3.mean", "RMSE ψ (rad)", 3),
        c("overshoot", "overshoot (%)", 2),
        c("limit_share", "time at a limit (share)", 3),
    ]
};
