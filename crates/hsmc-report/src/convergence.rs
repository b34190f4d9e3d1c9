//! The tuning convergence figure: every evaluation's cost and the best so
//! far, against the evaluation count.

use crate::plot::{register_font, PlotError, FONT};
use plotters::prelude::*;
use std::path::Path;

pub fn write_convergence(path: &Path, title: &str, history: &[f64]) -> Result<(), PlotError> {
    register_font();
    let err = |e: String| PlotError {
        file: path.display().to_string(),
        msg: e,
    };
    let finite: Vec<f64> = history.iter().copied().filter(|v| v.is_finite()).collect();
    let (lo, hi) = finite
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    let (lo, hi) = if lo.is_finite() {
        (lo.max(1e-9), hi.max(lo * 1.01))
    } else {
        (1e-3, 1.0)
    };
    let root = BitMapBackend::new(path, (900, 520)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(e.to_string()))?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, (FONT, 20))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(
            0usize..history.len().max(1),
            (lo * 0.9..hi * 1.1).log_scale(),
        )
        .map_err(|e| err(e.to_string()))?;
    chart
        .configure_mesh()
        .x_desc("evaluation")
        .y_desc("cost (log)")
        .label_style((FONT, 14))
        .draw()
        .map_err(|e| err(e.to_string()))?;
    chart
        .draw_series(
            history
                .iter()
                .enumerate()
                .filter(|(_, v)| v.is_finite())
                .map(|(i, &v)| {
                    Circle::new((i + 1, v.max(lo)), 2, RGBColor(120, 120, 200).filled())
                }),
        )
        .map_err(|e| err(e.to_string()))?
        .label("each candidate")
        .legend(|(x, y)| Circle::new((x + 10, y), 3, RGBColor(120, 120, 200).filled()));
    let mut best = f64::INFINITY;
    let line: Vec<(usize, f64)> = history
        .iter()
        .enumerate()
        .map(|(i, &v)| {
            best = best.min(v);
            (i + 1, best.max(lo))
        })
        .collect();
    chart
        .draw_series(LineSeries::new(line, RGBColor(200, 40, 40).stroke_width(2)))
        .map_err(|e| err(e.to_string()))?
        .label("best so far")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], RGBColor(200, 40, 40)));
    chart
        .configure_series_labels()
        .label_font((FONT, 14))
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()
        .map_err(|e| err(e.to_string()))?;
    root.present().map_err(|e| err(e.to_string()))
}
