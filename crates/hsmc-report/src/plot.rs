//! Figures with plotters (PNG or SVG), in Rust: one signal with every
//! controller overlaid (and the published curves dashed), and the 3D path.

use crate::published::PublishedCurves;
use crate::signals::Signal;
use hsmc_core::controllers::ControllerKind;
use hsmc_core::idx;
use hsmc_sim::LogRow;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;
use std::sync::Once;

/// Output format of a figure.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    Png,
    Svg,
}

impl Format {
    pub fn ext(self) -> &'static str {
        match self {
            Format::Png => "png",
            Format::Svg => "svg",
        }
    }
}

const SIZE: (u32, u32) = (1100, 620);
const LEGEND_WIDTH: u32 = 230;
pub(crate) const FONT: &str = "sans-serif";

/// The embedded DejaVu Sans (assets/, Bitstream Vera licence), so figures
/// render the same on any machine without system fonts.
pub(crate) fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        let bytes: &'static [u8] = include_bytes!("../assets/DejaVuSans.ttf");
        // A failure here would only mean missing text; the font is known good.
        let _ = plotters::style::register_font(FONT, FontStyle::Normal, bytes);
    });
}

/// The points a path holds: each point that two consecutive samples share,
/// once per stay (a set point, the square's corners).
pub fn held_points(path: impl IntoIterator<Item = [f64; 3]>) -> Vec<[f64; 3]> {
    let mut held: Vec<[f64; 3]> = Vec::new();
    let mut prev: Option<[f64; 3]> = None;
    for p in path {
        if prev == Some(p) && held.last() != Some(&p) {
            held.push(p);
        }
        prev = Some(p);
    }
    held
}

/// Line colour of a controller (the same in every figure).
pub fn color_of(kind: ControllerKind) -> RGBColor {
    let [r, g, b] = kind.colour();
    RGBColor(r, g, b)
}

#[derive(Debug, thiserror::Error)]
#[error("figure {file}: {msg}")]
pub struct PlotError {
    pub file: String,
    pub msg: String,
}

/// One run to draw.
pub struct Series<'a> {
    pub kind: ControllerKind,
    pub rows: &'a [LogRow],
    /// What it flew (the legend names it).
    pub world: &'a hsmc_sim::config::World,
}

impl<'a> Series<'a> {
    /// The first run of each controller (the others are noise-spread seeds).
    pub fn first_of(runs: &'a [(ControllerKind, Vec<hsmc_sim::runner::RunResult>)]) -> Vec<Self> {
        runs.iter()
            .map(|(k, r)| Series {
                kind: *k,
                rows: &r[0].rows,
                world: &r[0].world,
            })
            .collect()
    }
}

fn range_of<'a>(values: impl Iterator<Item = &'a f64>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for &v in values {
        if v.is_finite() {
            lo = lo.min(v);
            hi = hi.max(v);
        }
    }
    if !lo.is_finite() {
        return (-1.0, 1.0);
    }
    let span = (hi - lo).max(1e-9 * hi.abs().max(1.0)).max(1e-6);
    (lo - 0.05 * span, hi + 0.05 * span)
}

/// A drawing call's failure, before the figure's file is known.
#[derive(Debug)]
struct DrawFailed(String);

impl DrawFailed {
    fn in_file(self, file: String) -> PlotError {
        PlotError { file, msg: self.0 }
    }
}

type Res<T> = Result<T, DrawFailed>;

/// Line width for a series: 1 px for chattering signals, because plotters
/// joins thick polylines with unclipped miters that spike far outside the
/// axes on sharp zig-zags; 2 px otherwise.
fn width_for(values: &[f64], span: f64) -> u32 {
    let travel: f64 = values.windows(2).map(|w| (w[1] - w[0]).abs()).sum();
    if travel > 20.0 * span.max(1e-12) {
        1
    } else {
        2
    }
}

fn draw_signal<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    title: &str,
    signal: &Signal,
    runs: &[Series<'_>],
    published: Option<&PublishedCurves>,
) -> Res<()> {
    let e = |x: DrawingAreaErrorKind<DB::ErrorType>| DrawFailed(x.to_string());
    root.fill(&WHITE).map_err(e)?;
    let (plot_area, legend_area) = root.split_horizontally(SIZE.0 - LEGEND_WIDTH);
    let t_end = runs
        .iter()
        .filter_map(|r| r.rows.last().map(|x| x.t))
        .fold(0.0, f64::max);
    let t_end = published.map_or(t_end, |p| t_end.max(*p.t.last().unwrap_or(&0.0)));
    let mut all: Vec<f64> = Vec::new();
    for r in runs {
        all.extend(r.rows.iter().map(signal.value));
        if let Some(f) = signal.reference {
            all.extend(r.rows.iter().map(f));
        }
    }
    if let Some(p) = published {
        for c in p.methods.values() {
            all.extend(c);
        }
    }
    let (lo, hi) = range_of(all.iter());
    let mut chart = ChartBuilder::on(&plot_area)
        .caption(title, (FONT, 26))
        .margin(12)
        .x_label_area_size(55)
        .y_label_area_size(95)
        .build_cartesian_2d(0.0..t_end.max(1e-3), lo..hi)
        .map_err(e)?;
    chart
        .configure_mesh()
        .x_desc("t (s)")
        .y_desc(signal.axis)
        .label_style((FONT, 17))
        .axis_desc_style((FONT, 20))
        .y_label_formatter(&|v| format_tick(*v, hi - lo))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(e)?;
    let mut legend: Vec<(String, RGBColor, bool)> = Vec::new();
    if let (Some(f), Some(first)) = (signal.reference, runs.first()) {
        chart
            .draw_series(LineSeries::new(
                first.rows.iter().map(|r| (r.t, f(r))),
                BLACK.stroke_width(2),
            ))
            .map_err(e)?;
        legend.push(("reference".into(), BLACK, false));
    }
    // Chattering series first, so the smooth ones stay visible on top.
    let mut order: Vec<(f64, usize, Vec<f64>)> = runs
        .iter()
        .enumerate()
        .map(|(i, r)| {
            let vals: Vec<f64> = r.rows.iter().map(signal.value).collect();
            let travel: f64 = vals.windows(2).map(|w| (w[1] - w[0]).abs()).sum();
            (travel, i, vals)
        })
        .collect();
    order.sort_by(|a, b| b.0.total_cmp(&a.0));
    for (_, i, vals) in order {
        let r = &runs[i];
        let w = width_for(&vals, hi - lo);
        chart
            .draw_series(LineSeries::new(
                r.rows.iter().map(|x| x.t).zip(vals),
                color_of(r.kind).stroke_width(w),
            ))
            .map_err(e)?;
    }
    for r in runs {
        legend.push((r.kind.label().to_string(), color_of(r.kind), false));
    }
    if let Some(p) = published {
        for r in runs {
            if let Some(col) = p.methods.get(r.kind.label()) {
                // Darker than the run's colour: on top of a run that
                // reproduces it, the dashes still show.
                let RGBColor(cr, cg, cb) = color_of(r.kind);
                let c = RGBColor(cr / 2, cg / 2, cb / 2);
                let w = width_for(col, hi - lo);
                let pts: Vec<(f64, f64)> = p.t.iter().copied().zip(col.iter().copied()).collect();
                chart
                    .draw_series(DashedLineSeries::new(pts, 7, 5, c.stroke_width(w)))
                    .map_err(e)?;
            }
        }
        legend.push(("published (dashed)".into(), RGBColor(90, 90, 90), true));
    }
    draw_legend(&legend_area, &legend, runs.first().map(|r| r.world)).map_err(e)?;
    root.present().map_err(e)?;
    Ok(())
}

fn format_tick(v: f64, span: f64) -> String {
    // A tick at zero must not print as "-0.00".
    let v = if v.abs() < 1e-9 * span { 0.0 } else { v };
    if span < 1e-3 || v.abs() >= 1e4 {
        format!("{v:.1e}")
    } else if span < 0.1 {
        format!("{v:.4}")
    } else if span < 10.0 {
        format!("{v:.2}")
    } else {
        format!("{v:.0}")
    }
}

/// The legend, and under it the world of the runs (airframe, plant,
/// sensors, estimator, gains), one item a line.
fn draw_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    items: &[(String, RGBColor, bool)],
    world: Option<&hsmc_sim::config::World>,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let x0 = 10;
    let mut y = 60;
    for (label, color, dashed) in items {
        if *dashed {
            for k in 0..3 {
                area.draw(&PathElement::new(
                    vec![(x0 + 12 * k, y), (x0 + 12 * k + 7, y)],
                    color.stroke_width(3),
                ))?;
            }
        } else {
            area.draw(&PathElement::new(
                vec![(x0, y), (x0 + 32, y)],
                color.stroke_width(3),
            ))?;
        }
        area.draw(&Text::new(
            label.clone(),
            (x0 + 42, y - 9),
            (FONT, 17).into_font().color(&BLACK),
        ))?;
        y += 30;
    }
    if let Some(w) = world {
        y += 10;
        let gains = match w.gains.as_str() {
            "paper" => "paper gains".to_string(),
            _ => "tuned gains".to_string(),
        };
        for line in [
            format!("airframe {}", w.airframe),
            format!("{} plant", w.plant),
            format!("{} sensors", w.sensors),
            w.estimator.clone(),
            gains,
        ] {
            area.draw(&Text::new(
                line,
                (x0, y),
                (FONT, 15).into_font().color(&RGBColor(80, 80, 80)),
            ))?;
            y += 22;
        }
    }
    Ok(())
}

/// Writes one signal's figure to `path`.
pub fn plot_signal(
    path: &Path,
    format: Format,
    title: &str,
    signal: &Signal,
    runs: &[Series<'_>],
    published: Option<&PublishedCurves>,
) -> Result<(), PlotError> {
    register_font();
    let file = path.display().to_string();
    let res = match format {
        Format::Png => draw_signal(
            BitMapBackend::new(path, SIZE).into_drawing_area(),
            title,
            signal,
            runs,
            published,
        ),
        Format::Svg => draw_signal(
            SVGBackend::new(path, SIZE).into_drawing_area(),
            title,
            signal,
            runs,
            published,
        ),
    };
    res.map_err(|d| d.in_file(file))
}

/// Most points of one 3D path: with every 0.01 s step, each segment is
/// shorter than a pixel and the rasterised line breaks up; a few hundred
/// points per path keep it one continuous stroke.
const PATH_POINTS: usize = 600;

/// The rows a 3D path is drawn through: every k-th, and the last.
fn path_points(rows: &[LogRow]) -> impl Iterator<Item = &LogRow> {
    let k = rows.len().div_ceil(PATH_POINTS).max(1);
    rows.iter()
        .step_by(k)
        .chain(rows.last().filter(|_| !(rows.len() - 1).is_multiple_of(k)))
}

fn draw_3d<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    title: &str,
    runs: &[Series<'_>],
) -> Res<()> {
    let e = |x: DrawingAreaErrorKind<DB::ErrorType>| DrawFailed(x.to_string());
    root.fill(&WHITE).map_err(e)?;
    let (plot_area, legend_area) = root.split_horizontally(SIZE.0 - LEGEND_WIDTH);
    let get = |i: usize| {
        runs.iter()
            .flat_map(move |r| r.rows.iter().map(move |x| x.x[i]))
    };
    let rx = range_of(get(idx::X).collect::<Vec<_>>().iter());
    let ry = range_of(get(idx::Y).collect::<Vec<_>>().iter());
    let rz = range_of(get(idx::Z).collect::<Vec<_>>().iter());
    let mut chart = ChartBuilder::on(&plot_area)
        .caption(format!("{title}; x, y, z in m, z up"), (FONT, 24))
        .margin(20)
        .build_cartesian_3d(rx.0..rx.1, rz.0..rz.1, ry.0..ry.1)
        .map_err(e)?;
    chart.with_projection(|mut p| {
        p.yaw = 0.6;
        p.pitch = 0.35;
        p.scale = 0.85;
        p.into_matrix()
    });
    // The axes named in their tick labels (plotters' 3D axes take no
    // description); the chart's second axis is z (up), its third y.
    chart
        .configure_axes()
        .label_style((FONT, 15))
        .light_grid_style(RGBColor(230, 230, 230))
        .max_light_lines(4)
        .x_formatter(&|v| format!("x {v:.1}"))
        .y_formatter(&|v| format!("z {v:.1}"))
        .z_formatter(&|v| format!("y {v:.1}"))
        .draw()
        .map_err(e)?;
    let mut legend = Vec::new();
    if let Some(first) = runs.first() {
        let pos = |r: &LogRow| (r.reference.pos[0], r.reference.pos[2], r.reference.pos[1]);
        chart
            .draw_series(LineSeries::new(
                path_points(first.rows).map(pos),
                BLACK.stroke_width(2),
            ))
            .map_err(e)?;
        // Every point the reference holds (a set point, the square's
        // corners) as a dot: a line of no length would not show.
        let held = held_points(first.rows.iter().map(|r| {
            let (x, y, z) = pos(r);
            [x, y, z]
        }));
        chart
            .draw_series(
                held.into_iter()
                    .map(|[x, y, z]| Circle::new((x, y, z), 5, BLACK.filled())),
            )
            .map_err(e)?;
        legend.push(("reference (dot: held)".to_string(), BLACK, false));
    }
    for r in runs {
        let c = color_of(r.kind);
        chart
            .draw_series(LineSeries::new(
                path_points(r.rows).map(|x| (x.x[idx::X], x.x[idx::Z], x.x[idx::Y])),
                c.stroke_width(3),
            ))
            .map_err(e)?;
        legend.push((r.kind.label().to_string(), c, false));
    }
    draw_legend(&legend_area, &legend, runs.first().map(|r| r.world)).map_err(e)?;
    root.present().map_err(e)?;
    Ok(())
}

/// Writes the 3D trajectory figure.
pub fn plot_trajectory_3d(
    path: &Path,
    format: Format,
    title: &str,
    runs: &[Series<'_>],
) -> Result<(), PlotError> {
    register_font();
    let file = path.display().to_string();
    let res = match format {
        Format::Png => draw_3d(
            BitMapBackend::new(path, SIZE).into_drawing_area(),
            title,
            runs,
        ),
        Format::Svg => draw_3d(SVGBackend::new(path, SIZE).into_drawing_area(), title, runs),
    };
    res.map_err(|d| d.in_file(file))
}

/// One written figure: its file name (in the output folder) and title.
pub struct Figure {
    pub file: String,
    pub title: String,
}

/// The files [`write_scenario_figures`] writes, in its order.
pub fn scenario_figure_files(prefix: &str, scenario: &str, format: Format) -> Vec<String> {
    crate::signals::SIGNALS
        .iter()
        .map(|s| s.key)
        .chain(["3d"])
        .map(|k| format!("{prefix}{scenario}_{k}.{}", format.ext()))
        .collect()
}

/// Writes the paper's 16 figures and the 3D path of one scenario into
/// `out` through `set` (they replace the old ones when it commits), files
/// named as [`scenario_figure_files`]; the published curves of `published`
/// (if any) are overlaid dashed.
#[allow(clippy::too_many_arguments)]
pub fn write_scenario_figures(
    set: &mut hsmc_sim::output::OutputSet,
    out: &Path,
    prefix: &str,
    scenario: &str,
    preset: &str,
    runs: &[Series<'_>],
    published: Option<&Path>,
    format: Format,
) -> Result<Vec<Figure>, crate::ReportError> {
    let mut figs = Vec::new();
    for sig in &crate::signals::SIGNALS {
        let pubc = match published {
            Some(d) => PublishedCurves::load(d, scenario, sig.key)?,
            None => None,
        };
        let file = format!("{prefix}{scenario}_{}.{}", sig.key, format.ext());
        let title = format!("{scenario}: {} ({preset} preset)", sig.title);
        set.write_path(&out.join(&file), |p| {
            plot_signal(p, format, &title, sig, runs, pubc.as_ref())
        })?;
        figs.push(Figure { file, title });
    }
    let file = format!("{prefix}{scenario}_3d.{}", format.ext());
    let title = format!("{scenario}: 3D path ({preset} preset)");
    set.write_path(&out.join(&file), |p| {
        plot_trajectory_3d(p, format, &title, runs)
    })?;
    figs.push(Figure { file, title });
    Ok(figs)
}
