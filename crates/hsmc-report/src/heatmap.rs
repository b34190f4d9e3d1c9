//! The fault-suite heat map: faults × controllers, each cell coloured by
//! the share of seeds that held (green) down to lost or diverged (red),
//! labelled with the percentages of seeds held, degraded, lost, diverged.

use crate::plot::{register_font, PlotError, FONT};
use hsmc_studies::suite::SuiteCell;
use plotters::prelude::*;
use std::path::Path;

/// Score of a cell in [0, 1]: held counts 1, degraded 0.5.
fn score(c: &SuiteCell) -> f64 {
    c.held + 0.5 * c.degraded
}

fn colour(s: f64) -> RGBColor {
    // Red (0) through yellow (0.5) to green (1).
    let s = s.clamp(0.0, 1.0);
    let (r, g) = if s < 0.5 {
        (220.0, 60.0 + 340.0 * s)
    } else {
        (220.0 - 340.0 * (s - 0.5), 230.0)
    };
    RGBColor(r as u8, g as u8, 70)
}

/// Writes the heat map of one scenario's cells as PNG.
pub fn write_fault_heatmap(path: &Path, title: &str, cells: &[SuiteCell]) -> Result<(), PlotError> {
    register_font();
    let err = |e: String| PlotError {
        file: path.display().to_string(),
        msg: e,
    };
    let mut faults: Vec<&str> = Vec::new();
    let mut ctrls: Vec<&str> = Vec::new();
    for c in cells {
        if !faults.contains(&c.fault.as_str()) {
            faults.push(&c.fault);
        }
        if !ctrls.contains(&c.controller.as_str()) {
            ctrls.push(&c.controller);
        }
    }
    let (cw, ch, left, top) = (130i32, 34i32, 150i32, 70i32);
    let size = (
        (left + cw * ctrls.len() as i32 + 20) as u32,
        (top + ch * faults.len() as i32 + 50) as u32,
    );
    let root = BitMapBackend::new(path, size).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(e.to_string()))?;
    let text = |s: &str, x: i32, y: i32, size: i32| {
        root.draw(&Text::new(
            s.to_string(),
            (x, y),
            (FONT, size).into_font().color(&BLACK),
        ))
        .map_err(|e| err(e.to_string()))
    };
    text(title, 10, 12, 20)?;
    for (j, k) in ctrls.iter().enumerate() {
        text(k, left + cw * j as i32 + 10, top - 24, 16)?;
    }
    for (i, f) in faults.iter().enumerate() {
        let y = top + ch * i as i32;
        text(f, 10, y + 9, 15)?;
        for (j, k) in ctrls.iter().enumerate() {
            let x = left + cw * j as i32;
            let c = cells.iter().find(|c| c.fault == *f && c.controller == *k);
            let (fill, label) = match c {
                Some(c) if c.not_applicable.is_none() => (
                    colour(score(c)),
                    format!(
                        "H{:.0} D{:.0} L{:.0} X{:.0}",
                        100.0 * c.held,
                        100.0 * c.degraded,
                        100.0 * c.lost,
                        100.0 * c.diverged
                    ),
                ),
                _ => (RGBColor(200, 200, 200), "n/a".to_string()),
            };
            root.draw(&Rectangle::new(
                [(x, y), (x + cw - 2, y + ch - 2)],
                fill.filled(),
            ))
            .map_err(|e| err(e.to_string()))?;
            text(&label, x + 6, y + 10, 13)?;
        }
    }
    text(
        "% of seeds held (H), degraded (D), lost (L), diverged (X); colour: H + D/2 (green 100 %, red 0 %)",
        10,
        top + ch * faults.len() as i32 + 16,
        13,
    )?;
    root.present().map_err(|e| err(e.to_string()))
}
