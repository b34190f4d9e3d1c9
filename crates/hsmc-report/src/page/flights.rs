//! The flights tab's views: per scenario (and preset), one chart per signal
//! with every controller overlaid, the reference and the published curves,
//! and the 3D path.

use super::decimate::{keep_extrema, keep_extrema_capped};
use super::{f32_base64, Controller};
use crate::published::PublishedCurves;
use crate::signals::SIGNALS;
use crate::ReportError;
use hsmc_sim::LogRow;
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::Path;

/// One run's log by CSV column name (the columns of `hsmc run`'s CSV).
pub struct RunTable {
    pub controller: Controller,
    pub columns: BTreeMap<String, Vec<f64>>,
}

impl RunTable {
    /// From a run in memory: the same columns and values as its CSV.
    pub fn from_rows(controller: Controller, rows: &[LogRow]) -> Self {
        let plant = rows.first().map_or(&[][..], |r| r.plant.columns());
        let header = hsmc_sim::output::csv_header_for(plant);
        let mut cols = vec![Vec::with_capacity(rows.len()); header.len()];
        let mut vals = Vec::new();
        for r in rows {
            hsmc_sim::output::csv_values(r, &mut vals);
            for (c, v) in cols.iter_mut().zip(&vals) {
                c.push(*v);
            }
        }
        Self {
            controller,
            columns: header.into_iter().zip(cols).collect(),
        }
    }

    /// From a run's CSV (an empty cell reads as NaN).
    pub fn from_csv(controller: Controller, path: &Path) -> Result<Self, ReportError> {
        let bytes = hsmc_sim::files::read_capped(path).map_err(|e| ReportError::Input {
            path: path.to_path_buf(),
            msg: e.to_string(),
        })?;
        let bad = |msg: String| ReportError::Input {
            path: path.to_path_buf(),
            msg,
        };
        let mut rdr = csv::Reader::from_reader(bytes.as_slice());
        let header: Vec<String> = rdr
            .headers()
            .map_err(|e| bad(e.to_string()))?
            .iter()
            .map(str::to_string)
            .collect();
        if header.first().map(String::as_str) != Some("t") {
            return Err(bad("first column must be t".into()));
        }
        let mut cols = vec![Vec::new(); header.len()];
        for (n, rec) in rdr.records().enumerate() {
            let rec = rec.map_err(|e| bad(format!("line {}: {e}", n + 2)))?;
            for (i, c) in cols.iter_mut().enumerate() {
                let cell = rec.get(i).unwrap_or("").trim();
                c.push(if cell.is_empty() {
                    f64::NAN
                } else {
                    cell.parse().map_err(|_| {
                        bad(format!(
                            "line {}: column {} is not a number",
                            n + 2,
                            header[i]
                        ))
                    })?
                });
            }
        }
        Ok(Self {
            controller,
            columns: header.into_iter().zip(cols).collect(),
        })
    }

    pub fn col(&self, name: &str) -> Option<&[f64]> {
        self.columns.get(name).map(Vec::as_slice)
    }

    fn t(&self) -> &[f64] {
        self.col("t").unwrap_or(&[])
    }
}

/// One chart: a CSV column per controller, with its reference column and
/// the published figure of the same signal, if any.
#[derive(Clone, Copy)]
pub struct ChartSpec {
    pub column: &'static str,
    pub title: &'static str,
    /// Axis label with unit.
    pub unit: &'static str,
    pub reference: Option<&'static str>,
    /// Key of the published figure (`{scenario}_{key}.csv`).
    pub published: Option<&'static str>,
}

const fn chart(
    column: &'static str,
    title: &'static str,
    unit: &'static str,
    reference: Option<&'static str>,
    published: Option<&'static str>,
) -> ChartSpec {
    ChartSpec {
        column,
        title,
        unit,
        reference,
        published,
    }
}

/// The paper's 16 figures ([`SIGNALS`], in its order), then the top
/// sliding surface, its Lyapunov value and the EKF's normalised innovation
/// squared.
pub const CHARTS: [ChartSpec; SIGNALS.len() + 3] = {
    let mut charts = [chart("", "", "", None, None); SIGNALS.len() + 3];
    let mut i = 0;
    while i < SIGNALS.len() {
        let s = &SIGNALS[i];
        charts[i] = chart(s.column, s.title, s.axis, s.reference_column, Some(s.key));
        i += 1;
    }
    charts[i] = chart(
        "s_top",
        "top sliding surface (HSMCs)",
        "s (m/s)",
        None,
        None,
    );
    charts[i + 1] = chart(
        "lyapunov",
        "Lyapunov value V = s²/2 (HSMCs)",
        "V (m²/s²)",
        None,
        None,
    );
    charts[i + 2] = chart(
        "nis",
        "EKF normalised innovation squared",
        "NIS (–)",
        None,
        None,
    );
    charts
};

/// One view of the flights tab.
#[derive(Serialize, Debug)]
pub struct View {
    pub id: String,
    pub title: String,
    /// HTML above the charts (metric tables, the floor).
    pub html: String,
    pub charts: Vec<Chart>,
    pub path: Option<Path3>,
}

#[derive(Serialize, Debug)]
pub struct Chart {
    pub column: String,
    pub title: String,
    pub unit: String,
    /// Samples in the log and samples kept (module decimate).
    pub samples: usize,
    pub kept: usize,
    /// Time (s), base64 f32.
    pub t: String,
    pub lines: Vec<Line>,
}

/// One line of a chart: a controller's run, its published curve, or the
/// reference (no controller).
#[derive(Serialize, Debug)]
pub struct Line {
    pub controller: Option<String>,
    /// "run", "published" or "reference".
    pub role: &'static str,
    pub y: String,
}

/// The path in 3D: each controller's, the reference, and the points the
/// reference holds (`plot::held_points`, as the PNG path marks them).
#[derive(Serialize, Debug)]
pub struct Path3 {
    pub lines: Vec<PathLine>,
    pub held: Vec<[f64; 3]>,
}

#[derive(Serialize, Debug)]
pub struct PathLine {
    pub controller: Option<String>,
    pub x: String,
    pub y: String,
    pub z: String,
}

/// `values` (logged at `from`) on the time grid `grid`: as they are where
/// the grids agree (a shorter run is padded with NaN), linearly
/// interpolated otherwise, NaN outside the values' span.
fn on_grid(grid: &[f64], from: &[f64], values: &[f64]) -> Vec<f64> {
    let n = from.len().min(values.len());
    let same = grid
        .iter()
        .zip(&from[..n])
        .all(|(a, b)| (a - b).abs() <= 1e-9 * a.abs().max(1.0));
    if same {
        let mut v = values[..n].to_vec();
        v.resize(grid.len(), f64::NAN);
        return v;
    }
    let mut j = 0;
    grid.iter()
        .map(|&t| {
            if n < 2 || t < from[0] || t > from[n - 1] {
                return if n == 1 && t == from[0] {
                    values[0]
                } else {
                    f64::NAN
                };
            }
            while j + 2 < n && from[j + 1] < t {
                j += 1;
            }
            let w = (t - from[j]) / (from[j + 1] - from[j]);
            values[j] + w * (values[j + 1] - values[j])
        })
        .collect()
}

/// The longest run's time column: the view's grid.
fn grid_of(runs: &[RunTable]) -> Vec<f64> {
    runs.iter()
        .map(RunTable::t)
        .max_by_key(|t| t.len())
        .unwrap_or(&[])
        .to_vec()
}

fn all_nan(v: &[f64]) -> bool {
    v.iter().all(|x| x.is_nan())
}

/// Builds one chart (`None` if no run logs the column).
fn chart_of(
    spec: &ChartSpec,
    grid: &[f64],
    runs: &[RunTable],
    published: Option<&PublishedCurves>,
) -> Option<Chart> {
    let mut lines: Vec<(Option<String>, &'static str, Vec<f64>)> = Vec::new();
    if let Some(rc) = spec.reference {
        if let Some(r) = runs.iter().find(|r| r.col(rc).is_some()) {
            lines.push((None, "reference", on_grid(grid, r.t(), r.col(rc)?)));
        }
    }
    for r in runs {
        if let Some(v) = r.col(spec.column) {
            let v = on_grid(grid, r.t(), v);
            if !all_nan(&v) {
                lines.push((Some(r.controller.name.clone()), "run", v));
            }
        }
    }
    if !lines.iter().any(|l| l.1 == "run") {
        return None;
    }
    if let Some(p) = published {
        for r in runs {
            if let Some(v) = p.methods.get(&r.controller.label) {
                lines.push((
                    Some(r.controller.name.clone()),
                    "published",
                    on_grid(grid, &p.t, v),
                ));
            }
        }
    }
    let series: Vec<&[f64]> = lines.iter().map(|l| l.2.as_slice()).collect();
    let keep = keep_extrema_capped(grid.len(), &series);
    let pick = |v: &[f64]| f32_base64(keep.iter().map(|&i| v[i]));
    Some(Chart {
        column: spec.column.into(),
        title: spec.title.into(),
        unit: spec.unit.into(),
        samples: grid.len(),
        kept: keep.len(),
        t: pick(grid),
        lines: lines
            .iter()
            .map(|(c, role, v)| Line {
                controller: c.clone(),
                role,
                y: pick(v),
            })
            .collect(),
    })
}

/// Buckets per path line: the 3D canvas is 900 pixels wide.
const PATH_BUCKETS: usize = 500;

fn path_of(grid: &[f64], runs: &[RunTable]) -> Option<Path3> {
    let xyz = |r: &RunTable, names: [&str; 3]| -> Option<[Vec<f64>; 3]> {
        let g = |n: &str| r.col(n).map(|v| on_grid(grid, r.t(), v));
        Some([g(names[0])?, g(names[1])?, g(names[2])?])
    };
    let mut lines = Vec::new();
    if let Some(r) = runs.first() {
        if let Some(p) = xyz(r, ["x_ref", "y_ref", "z_ref"]) {
            lines.push((None, p));
        }
    }
    for r in runs {
        if let Some(p) = xyz(r, ["x", "y", "z"]) {
            lines.push((Some(r.controller.name.clone()), p));
        }
    }
    if lines.is_empty() {
        return None;
    }
    let held = match lines.first() {
        Some((None, [rx, ry, rz])) => {
            crate::plot::held_points((0..rx.len()).map(|i| [rx[i], ry[i], rz[i]]))
        }
        _ => Vec::new(),
    };
    // Each line on its own (the path has no readout to align): its x, y
    // and z extrema in each of PATH_BUCKETS buckets.
    Some(Path3 {
        lines: lines
            .iter()
            .map(|(c, [x, y, z])| {
                let keep = keep_extrema(grid.len(), &[x, y, z], PATH_BUCKETS);
                let pick = |v: &[f64]| f32_base64(keep.iter().map(|&i| v[i]));
                PathLine {
                    controller: c.clone(),
                    x: pick(x),
                    y: pick(y),
                    z: pick(z),
                }
            })
            .collect(),
        held,
    })
}

/// One view over `runs` (one per controller, same scenario), with the
/// published curves of `published = (dir, scenario)` where they exist.
pub fn view(
    id: &str,
    title: &str,
    html: String,
    runs: &[RunTable],
    published: Option<(&Path, &str)>,
) -> Result<View, ReportError> {
    let grid = grid_of(runs);
    let mut charts = Vec::new();
    for spec in &CHARTS {
        let curves = match (published, spec.published) {
            (Some((dir, scenario)), Some(key)) => PublishedCurves::load(dir, scenario, key)?,
            _ => None,
        };
        if let Some(c) = chart_of(spec, &grid, runs, curves.as_ref()) {
            charts.push(c);
        }
    }
    Ok(View {
        id: id.into(),
        title: title.into(),
        html,
        charts,
        path: path_of(&grid, runs),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use hsmc_core::controllers::ControllerKind;
    use hsmc_core::reference::Scenario;
    use hsmc_sim::user_reference::ReferenceSource;

    #[test]
    fn charts_read_the_columns_the_figures_draw() {
        let cfg = hsmc_sim::Config::default();
        let src = ReferenceSource::Scenario(Scenario::Setpoint);
        let r = hsmc_sim::runner::run(&cfg, &src, ControllerKind::Ahsmc, 1).unwrap();
        let t = RunTable::from_rows(Controller::of(ControllerKind::Ahsmc), &r.rows);
        for (spec, sig) in CHARTS.iter().zip(SIGNALS.iter()) {
            assert_eq!(spec.published, Some(sig.key));
            let col = t.col(spec.column).unwrap();
            for (k, row) in r.rows.iter().enumerate().step_by(97) {
                assert_eq!(col[k], (sig.value)(row), "{}", spec.column);
                if let (Some(rc), Some(rf)) = (spec.reference, sig.reference) {
                    assert_eq!(t.col(rc).unwrap()[k], rf(row), "{rc}");
                }
            }
        }
        let k = 200;
        assert_eq!(t.col("lyapunov").unwrap()[k], r.rows[k].lyapunov.unwrap());
        assert_eq!(t.col("s_top").unwrap()[k], r.rows[k].s_top.unwrap());
        assert_eq!(t.col("nis").unwrap()[k], r.rows[k].nis);
    }

    #[test]
    fn other_grids_are_interpolated_and_shorter_runs_padded() {
        let grid = [0.0, 0.5, 1.0, 1.5];
        assert_eq!(on_grid(&grid, &[0.0, 0.5], &[3.0, 4.0])[..2], [3.0, 4.0]);
        assert!(on_grid(&grid, &[0.0, 0.5], &[3.0, 4.0])[3].is_nan());
        let v = on_grid(&grid, &[0.0, 1.0, 2.0], &[0.0, 10.0, 0.0]);
        assert_eq!(v, vec![0.0, 5.0, 10.0, 5.0]);
    }

    #[test]
    fn a_set_point_holds_its_target() {
        let grid: Vec<f64> = (0..300).map(|i| i as f64 * 0.01).collect();
        let mut cols = BTreeMap::new();
        cols.insert("t".to_string(), grid.clone());
        for (n, v) in [("x_ref", 1.0), ("y_ref", 2.0), ("z_ref", 3.0)] {
            cols.insert(n.to_string(), vec![v; 300]);
        }
        for n in ["x", "y", "z"] {
            cols.insert(n.to_string(), vec![0.0; 300]);
        }
        let r = RunTable {
            controller: Controller::of(ControllerKind::Pid),
            columns: cols,
        };
        let p = path_of(&grid, &[r]).unwrap();
        assert_eq!(p.held, vec![[1.0, 2.0, 3.0]]);
        assert_eq!(p.lines.len(), 2);
    }

    /// A run on another grid is interpolated linearly onto the view's, NaN
    /// outside its span; a run of one sample gives its value at its own
    /// time only; a run on the same grid is taken as it is, padded with NaN.
    #[test]
    fn runs_are_put_on_the_views_grid_by_hand() {
        let grid = [0.0, 0.5, 1.0, 1.5, 2.0, 2.5];
        let got = on_grid(&grid, &[0.0, 1.0, 2.0], &[0.0, 10.0, 40.0]);
        let want = [0.0, 5.0, 10.0, 25.0, 40.0, f64::NAN];
        for (g, w) in got.iter().zip(want) {
            assert!(g == &w || (g.is_nan() && w.is_nan()), "{got:?}");
        }
        let late = on_grid(&grid, &[0.75, 1.75], &[1.0, 3.0]);
        assert!(
            late[0].is_nan() && late[1].is_nan() && late[5].is_nan(),
            "{late:?}"
        );
        assert_eq!((late[2], late[3]), (1.5, 2.5));
        assert!(late[4].is_nan(), "{late:?}");
        let one = on_grid(&grid, &[1.0], &[7.0]);
        assert_eq!(one[2], 7.0);
        assert!(one.iter().enumerate().all(|(k, v)| k == 2 || v.is_nan()));
        let same = on_grid(&grid[..4], &grid[..3], &[1.0, 2.0, 3.0]);
        assert_eq!(&same[..3], &[1.0, 2.0, 3.0]);
        assert!(same[3].is_nan());
    }
}
