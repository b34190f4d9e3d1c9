//! The leaderboard figure: a panel per condition (rows) and scenario
//! (columns) with the position RMSE of each controller with the paper's
//! gains (grey) and tuned (blue), its 95 % bootstrap interval as an error
//! bar.

use crate::plot::{register_font, PlotError, FONT};
use hsmc_core::controllers::ControllerKind;
use hsmc_studies::leaderboard::{Cell, Gains};
use plotters::prelude::*;
use std::path::Path;

/// `setpoint_floor`: the bound on the set point's position RMSE, drawn as
/// a red line on its nominal panel.
pub fn write_leaderboard_figure(
    path: &Path,
    title: &str,
    cells: &[Cell],
    setpoint_floor: Option<f64>,
) -> Result<(), PlotError> {
    register_font();
    let err = |e: String| PlotError {
        file: path.display().to_string(),
        msg: e,
    };
    let mut scenarios: Vec<&str> = Vec::new();
    let mut conditions: Vec<&str> = Vec::new();
    for c in cells {
        if !scenarios.contains(&c.scenario.as_str()) {
            scenarios.push(&c.scenario);
        }
        if !conditions.contains(&c.condition.as_str()) {
            conditions.push(&c.condition);
        }
    }
    // The x axis: one slot per controller the cells hold, in table order.
    let kinds: Vec<ControllerKind> = ControllerKind::ALL
        .into_iter()
        .filter(|k| cells.iter().any(|c| c.controller == k.name()))
        .collect();
    let slots = kinds.len().max(1);
    let x_max = slots as f64 - 0.5;
    let panels = scenarios.len().max(1);
    let rows = conditions.len().max(1);
    // Wide enough for the title with one panel (about 11 px a character
    // at 20 px).
    let width = (420 * panels as u32 + 40).max(11 * title.chars().count() as u32 + 40);
    let root = BitMapBackend::new(path, (width, 480 * rows as u32 + 40)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(e.to_string()))?;
    let root = root
        .titled(title, (FONT, 20))
        .map_err(|e| err(e.to_string()))?;
    let grid: Vec<(&str, &str)> = conditions
        .iter()
        .flat_map(|&c| scenarios.iter().map(move |&s| (c, s)))
        .collect();
    for (area, (condition, scenario)) in root.split_evenly((rows, panels)).iter().zip(&grid) {
        let here: Vec<&Cell> = cells
            .iter()
            .filter(|c| {
                c.condition == *condition && c.scenario == *scenario && c.not_applicable.is_none()
            })
            .collect();
        let hi = here
            .iter()
            .map(|c| c.position_rmse.hi)
            .filter(|v| v.is_finite())
            .fold(0.0, f64::max)
            * 1.4;
        let mut chart = ChartBuilder::on(area)
            .caption(format!("{scenario}, {condition}"), (FONT, 18))
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(-0.5f64..x_max, 0.0..hi.max(1e-3))
            .map_err(|e| err(e.to_string()))?;
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_labels(slots)
            .x_label_formatter(&|x| {
                let i = x.round() as usize;
                kinds
                    .get(i)
                    .map_or(String::new(), |k| k.short_label().to_string())
            })
            .y_desc("position RMSE (m)")
            .label_style((FONT, 13))
            .draw()
            .map_err(|e| err(e.to_string()))?;
        for (gains, dx, colour) in [
            (Gains::Paper, -0.18, RGBColor(150, 150, 150)),
            (Gains::Tuned, 0.18, RGBColor(40, 90, 200)),
        ] {
            let pts: Vec<(f64, &Cell)> = here
                .iter()
                .filter(|c| c.gains == gains)
                .filter_map(|c| {
                    let i = kinds.iter().position(|k| k.name() == c.controller)?;
                    Some((i as f64 + dx, *c))
                })
                .collect();
            chart
                .draw_series(pts.iter().map(|(x, c)| {
                    Rectangle::new(
                        [(x - 0.15, 0.0), (x + 0.15, c.position_rmse.mean)],
                        colour.filled(),
                    )
                }))
                .map_err(|e| err(e.to_string()))?
                .label(gains.name())
                .legend(move |(x, y)| {
                    Rectangle::new([(x, y - 5), (x + 12, y + 5)], colour.filled())
                });
            // The 95 % interval: a vertical bar with caps.
            chart
                .draw_series(pts.iter().flat_map(|(x, c)| {
                    let (lo, hi) = (c.position_rmse.lo, c.position_rmse.hi);
                    [
                        PathElement::new(vec![(*x, lo), (*x, hi)], BLACK),
                        PathElement::new(vec![(x - 0.07, lo), (x + 0.07, lo)], BLACK),
                        PathElement::new(vec![(x - 0.07, hi), (x + 0.07, hi)], BLACK),
                    ]
                }))
                .map_err(|e| err(e.to_string()))?;
        }
        if let (Some(f), "setpoint", "nominal") = (setpoint_floor, *scenario, *condition) {
            chart
                .draw_series(LineSeries::new(
                    [(-0.5, f), (x_max, f)],
                    RGBColor(200, 40, 40).stroke_width(2),
                ))
                .map_err(|e| err(e.to_string()))?
                .label("physical floor")
                .legend(|(x, y)| {
                    PathElement::new(vec![(x, y), (x + 12, y)], RGBColor(200, 40, 40))
                });
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .label_font((FONT, 13))
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .draw()
            .map_err(|e| err(e.to_string()))?;
    }
    root.present().map_err(|e| err(e.to_string()))
}
