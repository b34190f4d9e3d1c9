//! The fault suite's markdown: one table per scenario (faults ×
//! controllers) and the legend of its cells.

use crate::suite::{
    SuiteCell, HELD_FACTOR, HELD_FINAL_SLACK, HELD_SLACK, LOST_FACTOR, LOST_FINAL, LOST_SLACK,
};
use hsmc_core::controllers::ControllerKind;

/// `H100 D0 L0 X0`: the percentages of seeds held, degraded, lost, diverged.
fn cell_text(c: &SuiteCell) -> String {
    if let Some(why) = &c.not_applicable {
        return format!("n/a ({why})");
    }
    let p = |v: f64| (100.0 * v).round() as i64;
    let mut s = format!(
        "H{} D{} L{} X{}",
        p(c.held),
        p(c.degraded),
        p(c.lost),
        p(c.diverged)
    );
    if let Some(t) = c.median_divergence_time {
        s += &format!(" (div. {t:.1} s)");
    }
    s
}

/// The markdown table of one scenario: faults × controllers.
pub fn markdown_table(cells: &[SuiteCell], controllers: &[ControllerKind]) -> String {
    let mut out = String::from("| fault | severity |");
    for k in controllers {
        out += &format!(" {} |", k.label());
    }
    out += "\n|---|---|";
    out += &"---|".repeat(controllers.len());
    let mut faults: Vec<&str> = Vec::new();
    for c in cells {
        if !faults.contains(&c.fault.as_str()) {
            faults.push(&c.fault);
        }
    }
    for f in faults {
        let row: Vec<&SuiteCell> = cells.iter().filter(|c| c.fault == f).collect();
        out += &format!("\n| {f} | {} |", row[0].severity);
        for k in controllers {
            match row.iter().find(|c| c.controller == k.name()) {
                Some(c) => out += &format!(" {} |", cell_text(c)),
                None => out += " |",
            }
        }
    }
    out += "\n| fault-free position RMSE (median, m) | |";
    for k in controllers {
        let v = cells
            .iter()
            .find(|c| c.controller == k.name() && c.fault == "dropout")
            .map_or(f64::NAN, |c| c.median_rmse_fault_free);
        out += &format!(" {v:.3} |");
    }
    out
}

/// What the letters of a table cell mean, with the thresholds of
/// [`crate::suite::classify`].
pub fn legend() -> String {
    format!("H held (position RMSE <= {HELD_FACTOR} x fault-free + {HELD_SLACK} m and final error <= {HELD_FACTOR} x fault-free + {HELD_FINAL_SLACK} m), D degraded (RMSE <= {LOST_FACTOR} x + {LOST_SLACK} m, final error <= {LOST_FINAL} m), L lost (worse), X diverged or lost track")
}
