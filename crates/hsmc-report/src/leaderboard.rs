//! The leaderboard figure: a panel per condition (rows) and scenario
//! (columns) with the position RMSE of each controller with the paper's
//! gains (grey) and tuned (blue), its 95 % bootstrap interval as an error
//! bar, and the runs that diverged marked in red (a hatched bar where none
//! finished). At most [`MAX_PANELS`] panels a page: more conditions go to
//! further pages.

use crate::plot::{register_font, PlotError, FONT};
use hsmc_core::controllers::ControllerKind;
use hsmc_studies::leaderboard::{Cell, Gains};
use plotters::prelude::*;
use std::path::Path;

/// Most panels on one page of the figure.
pub const MAX_PANELS: usize = 12;

/// The conditions of `cells` in order, split into the figure's pages
/// (each page holds every scenario of its conditions).
pub fn pages(cells: &[Cell]) -> Vec<Vec<String>> {
    let mut scenarios: Vec<&str> = Vec::new();
    let mut conditions: Vec<String> = Vec::new();
    for c in cells {
        if !scenarios.contains(&c.scenario.as_str()) {
            scenarios.push(&c.scenario);
        }
        if !conditions.contains(&c.condition) {
            conditions.push(c.condition.clone());
        }
    }
    conditions
        .chunks(conditions_per_page(scenarios.len()))
        .map(<[String]>::to_vec)
        .collect()
}

/// The conditions one page holds: a row of `scenarios` panels each.
fn conditions_per_page(scenarios: usize) -> usize {
    (MAX_PANELS / scenarios.max(1)).max(1)
}

/// The number of pages of `conditions` conditions on `scenarios`
/// scenarios (as [`pages`] splits them), before any cell is flown.
pub fn page_count(scenarios: usize, conditions: usize) -> usize {
    conditions.div_ceil(conditions_per_page(scenarios)).max(1)
}

/// Page `i` (0-based) of the figure `stem.png`: `stem.png`, then
/// `stem-2.png`, `stem-3.png`, ...
pub fn page_path(dir: &Path, stem: &str, i: usize) -> std::path::PathBuf {
    match i {
        0 => dir.join(format!("{stem}.png")),
        _ => dir.join(format!("{stem}-{}.png", i + 1)),
    }
}

/// Writes page `i` (0-based, of [`pages`]) of the figure to `path`; its
/// title says which page it is.
pub fn write_leaderboard_page(
    path: &Path,
    title: &str,
    cells: &[Cell],
    setpoint_floor: Option<f64>,
    i: usize,
) -> Result<(), PlotError> {
    let pages = pages(cells);
    let conditions = pages.get(i).map(Vec::as_slice).unwrap_or_default();
    let on_page: Vec<Cell> = cells
        .iter()
        .filter(|c| conditions.contains(&c.condition))
        .cloned()
        .collect();
    let title = match pages.len() {
        1 => title.to_string(),
        n => format!("{title}, page {} of {n}", i + 1),
    };
    write_leaderboard_figure(path, &title, &on_page, setpoint_floor)
}

/// One page: `setpoint_floor` is the bound on the set point's position
/// RMSE, drawn as a red line on its nominal panel.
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
    // at 20 px), and 60 px a controller so that ten labels do not run
    // into each other.
    let panel_width = (60 * slots as u32).max(420);
    let width = (panel_width * panels as u32 + 40).max(11 * title.chars().count() as u32 + 40);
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
        let lost: usize = here.iter().map(|c| c.diverged).sum();
        let caption = match lost {
            0 => format!("{scenario}, {condition}"),
            n => format!("{scenario}, {condition} (red: runs diverged, {n} in all)"),
        };
        let mut chart = ChartBuilder::on(area)
            .caption(caption, (FONT, 18))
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
        // The tuned bar's count of diverged runs goes a line above the
        // paper bar's: side by side they would overlap.
        for (gains, dx, colour, line) in [
            (Gains::Paper, -0.18, RGBColor(150, 150, 150), 1.0),
            (Gains::Tuned, 0.18, RGBColor(40, 90, 200), 2.0),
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
            // Runs that diverged or lost track: a hatched red bar to the
            // top where none finished (its RMSE is not a number, and an
            // empty slot would read as zero), the count above the bar
            // where some did.
            let top = hi.max(1e-3);
            let red = RGBColor(200, 40, 40);
            for (x, c) in pts.iter().filter(|(_, c)| c.diverged > 0) {
                let none_finished = !c.position_rmse.mean.is_finite();
                let at = if none_finished {
                    chart
                        .draw_series(std::iter::once(Rectangle::new(
                            [(x - 0.15, 0.0), (x + 0.15, top * 0.6)],
                            red.stroke_width(2),
                        )))
                        .map_err(|e| err(e.to_string()))?;
                    chart
                        .draw_series((1..10).map(|k| {
                            let y = top * 0.6 * k as f64 / 10.0;
                            PathElement::new(
                                vec![(x - 0.15, y - top * 0.06), (x + 0.15, y + top * 0.02)],
                                red,
                            )
                        }))
                        .map_err(|e| err(e.to_string()))?;
                    top * 0.6
                } else {
                    c.position_rmse.hi.max(c.position_rmse.mean)
                };
                chart
                    .draw_series(std::iter::once(Text::new(
                        format!("{}/{}", c.diverged, c.runs),
                        (x - 0.17, at + top * 0.065 * line),
                        (FONT, 14).into_font().color(&red),
                    )))
                    .map_err(|e| err(e.to_string()))?;
            }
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
