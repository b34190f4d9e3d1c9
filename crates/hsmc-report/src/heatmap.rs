//! The fault-suite heat map: faults × controllers, each cell a bar split
//! into the shares of seeds held, degraded, lost and diverged, in
//! Okabe and Ito's colour-blind-safe palette (blue, sky blue, orange,
//! black: each outcome its own colour), labelled with the percentages.

use crate::plot::{register_font, PlotError, FONT};
use hsmc_studies::suite::SuiteCell;
use plotters::prelude::*;
use std::path::Path;

/// The outcomes in order, with their colours (Okabe & Ito, "Color
/// Universal Design", 2008).
const OUTCOMES: [(&str, RGBColor); 4] = [
    ("held", RGBColor(0, 114, 178)),
    ("degraded", RGBColor(86, 180, 233)),
    ("lost", RGBColor(230, 159, 0)),
    ("diverged", RGBColor(0, 0, 0)),
];

/// Height of a cell's bar (px); its label is below.
const BAR: i32 = 18;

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
    let (cw, ch, left, top) = (130i32, 40i32, 150i32, 70i32);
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
            let shares = c
                .filter(|c| c.not_applicable.is_none())
                .map(|c| [c.held, c.degraded, c.lost, c.diverged]);
            let label = match shares {
                Some([h, d, l, x]) => format!(
                    "H{:.0} D{:.0} L{:.0} X{:.0}",
                    100.0 * h,
                    100.0 * d,
                    100.0 * l,
                    100.0 * x
                ),
                None => "n/a".to_string(),
            };
            // The bar: each outcome's share of the cell's width.
            let width = (cw - 2) as f64;
            let mut x0 = x as f64;
            for (k, share) in shares.unwrap_or([0.0; 4]).iter().enumerate() {
                let x1 = x0 + width * share.clamp(0.0, 1.0);
                if x1 > x0 {
                    root.draw(&Rectangle::new(
                        [(x0.round() as i32, y), (x1.round() as i32, y + BAR)],
                        OUTCOMES[k].1.filled(),
                    ))
                    .map_err(|e| err(e.to_string()))?;
                }
                x0 = x1;
            }
            if shares.is_none() {
                root.draw(&Rectangle::new(
                    [(x, y), (x + cw - 2, y + BAR)],
                    RGBColor(200, 200, 200).filled(),
                ))
                .map_err(|e| err(e.to_string()))?;
            }
            text(&label, x + 6, y + BAR + 4, 13)?;
        }
    }
    let legend_y = top + ch * faults.len() as i32 + 16;
    let mut lx = 10;
    for (name, colour) in OUTCOMES {
        root.draw(&Rectangle::new(
            [(lx, legend_y), (lx + 14, legend_y + 14)],
            colour.filled(),
        ))
        .map_err(|e| err(e.to_string()))?;
        text(name, lx + 18, legend_y, 13)?;
        lx += 100;
    }
    text(
        "bar: share of seeds held (H), degraded (D), lost (L), diverged (X), in %",
        lx + 10,
        legend_y,
        13,
    )?;
    root.present().map_err(|e| err(e.to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cell(fault: &str, shares: [f64; 4]) -> SuiteCell {
        SuiteCell {
            scenario: "setpoint".into(),
            fault: fault.into(),
            severity: String::new(),
            controller: "ahsmc".into(),
            seeds: 4,
            held: shares[0],
            degraded: shares[1],
            lost: shares[2],
            diverged: shares[3],
            median_divergence_time: None,
            median_rmse: 1.0,
            median_rmse_fault_free: 1.0,
            median_final_error: 0.0,
            median_final_error_fault_free: 0.0,
            not_applicable: None,
        }
    }

    /// Each outcome has its own colour (lost and diverged differ), and a
    /// mixed cell's bar is split by the shares.
    #[test]
    fn each_outcome_has_its_colour_and_its_share_of_the_bar() {
        let cells: Vec<SuiteCell> = (0..4)
            .map(|k| {
                let mut s = [0.0; 4];
                s[k] = 1.0;
                cell(OUTCOMES[k].0, s)
            })
            .chain([cell("mixed", [0.5, 0.0, 0.0, 0.5])])
            .collect();
        let dir = std::env::temp_dir().join(format!("hsmc-heatmap-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("h.png");
        write_fault_heatmap(&path, "t", &cells).unwrap();
        let img = image::open(&path).unwrap().to_rgb8();
        std::fs::remove_dir_all(&dir).ok();
        let at = |x: i32, row: i32| {
            let p = img.get_pixel(x as u32, (70 + 40 * row + BAR / 2) as u32);
            RGBColor(p[0], p[1], p[2])
        };
        for (k, (name, colour)) in OUTCOMES.iter().enumerate() {
            assert_eq!(at(150 + 64, k as i32), *colour, "{name}");
        }
        assert_ne!(OUTCOMES[2].1, OUTCOMES[3].1);
        assert_eq!(at(150 + 30, 4), OUTCOMES[0].1, "the held half");
        assert_eq!(at(150 + 100, 4), OUTCOMES[3].1, "the diverged half");
    }
}
