//! User references: a waypoint list (from the configuration) or a CSV file,
//! with analytic derivatives of the chosen interpolation.

use crate::config::{CustomReferenceConfig, Interpolation};
use hsmc_core::reference::{RefSample, Reference, Scenario};
use std::path::Path;

/// Waypoints `[t, x, y, z, psi]` joined by an [`Interpolation`].
#[derive(Clone, Debug, PartialEq)]
pub struct Waypoints {
    points: Vec<[f64; 5]>,
    interpolation: Interpolation,
}

#[derive(Debug, thiserror::Error)]
pub enum ReferenceError {
    #[error("reference: {0}")]
    Invalid(String),
    #[error("reference file {file}: {msg}")]
    File { file: String, msg: String },
}

impl Waypoints {
    pub fn new(
        points: Vec<[f64; 5]>,
        interpolation: Interpolation,
    ) -> Result<Self, ReferenceError> {
        if points.is_empty() {
            return Err(ReferenceError::Invalid(
                "custom_reference.waypoints is empty and no file is given".into(),
            ));
        }
        for (i, w) in points.iter().enumerate() {
            if w.iter().any(|v| !v.is_finite()) {
                return Err(ReferenceError::Invalid(format!(
                    "waypoint {i} is not finite"
                )));
            }
            if i > 0 && w[0] <= points[i - 1][0] {
                return Err(ReferenceError::Invalid(format!(
                    "waypoint {i}: times must increase"
                )));
            }
        }
        Ok(Self {
            points,
            interpolation,
        })
    }

    /// Reads `t,x,y,z[,psi]` with a header line; joined linearly unless
    /// another interpolation is asked for.
    pub fn from_csv(path: &Path, interpolation: Interpolation) -> Result<Self, ReferenceError> {
        let file = path.display().to_string();
        let err = |msg: String| ReferenceError::File {
            file: file.clone(),
            msg,
        };
        let bytes = crate::files::read_capped(path).map_err(|e| err(e.to_string()))?;
        let mut rdr = csv::ReaderBuilder::new()
            .trim(csv::Trim::All)
            .from_reader(bytes.as_slice());
        let headers = rdr.headers().map_err(|e| err(e.to_string()))?.clone();
        let col = |name: &str| headers.iter().position(|h| h == name);
        let need = |name: &str| {
            col(name).ok_or_else(|| {
                err(format!(
                    "missing column '{name}' (need t,x,y,z and optionally psi)"
                ))
            })
        };
        let (ct, cx, cy, cz) = (need("t")?, need("x")?, need("y")?, need("z")?);
        let cpsi = col("psi");
        let mut points = Vec::new();
        for (row, rec) in rdr.records().enumerate() {
            let line = row + 2;
            let rec = rec.map_err(|e| err(format!("line {line}: {e}")))?;
            let get = |c: usize, name: &str| -> Result<f64, ReferenceError> {
                let s = rec
                    .get(c)
                    .ok_or_else(|| err(format!("line {line}: column '{name}' missing")))?;
                s.parse::<f64>()
                    .ok()
                    .filter(|v| v.is_finite())
                    .ok_or_else(|| {
                        err(format!(
                            "line {line}: column '{name}' is not a finite number ({s:?})"
                        ))
                    })
            };
            let psi = match cpsi {
                Some(c) => get(c, "psi")?,
                None => 0.0,
            };
            points.push([
                get(ct, "t")?,
                get(cx, "x")?,
                get(cy, "y")?,
                get(cz, "z")?,
                psi,
            ]);
        }
        if points.is_empty() {
            return Err(err(
                "no waypoints: the file has a header but no rows (need rows t,x,y,z[,psi])".into(),
            ));
        }
        Self::new(points, interpolation)
            .map_err(|e| err(e.to_string().trim_start_matches("reference: ").to_string()))
    }

    /// Last waypoint time.
    pub fn end_time(&self) -> f64 {
        self.points[self.points.len() - 1][0]
    }
}

/// Minimum-jerk blend sigma(tau) = 10 tau³ - 15 tau⁴ + 6 tau⁵ and its derivatives.
fn min_jerk(tau: f64) -> [f64; 4] {
    let (t2, t3) = (tau * tau, tau * tau * tau);
    [
        10.0 * t3 - 15.0 * t3 * tau + 6.0 * t3 * t2,
        30.0 * t2 - 60.0 * t3 + 30.0 * t2 * t2,
        60.0 * tau - 180.0 * t2 + 120.0 * t3,
        60.0 - 360.0 * tau + 360.0 * t2,
    ]
}

impl Reference for Waypoints {
    fn sample(&self, t: f64) -> RefSample {
        let pts = &self.points;
        let pos_of = |w: &[f64; 5]| [w[1], w[2], w[3], w[4]];
        if t <= pts[0][0] || pts.len() == 1 {
            return RefSample::hold(pos_of(&pts[0]));
        }
        // Index of the segment [k, k+1] containing t.
        let k = pts.partition_point(|w| w[0] <= t) - 1;
        if k + 1 >= pts.len() {
            return RefSample::hold(pos_of(&pts[pts.len() - 1]));
        }
        let (a, b) = (&pts[k], &pts[k + 1]);
        match self.interpolation {
            Interpolation::Hold => RefSample::hold(pos_of(a)),
            Interpolation::Linear => {
                let dt = b[0] - a[0];
                let f = (t - a[0]) / dt;
                let mut r = RefSample::default();
                for i in 0..4 {
                    r.pos[i] = a[i + 1] + f * (b[i + 1] - a[i + 1]);
                    r.vel[i] = (b[i + 1] - a[i + 1]) / dt;
                }
                r
            }
            Interpolation::Smooth => {
                let dt = b[0] - a[0];
                let s = min_jerk((t - a[0]) / dt);
                let mut r = RefSample::default();
                for i in 0..4 {
                    let d = b[i + 1] - a[i + 1];
                    r.pos[i] = a[i + 1] + d * s[0];
                    r.vel[i] = d * s[1] / dt;
                    r.acc[i] = d * s[2] / (dt * dt);
                    r.jerk[i] = d * s[3] / (dt * dt * dt);
                }
                r
            }
        }
    }
}

/// The reference a run follows: a paper scenario or a user reference.
#[derive(Clone, Debug, PartialEq)]
pub enum ReferenceSource {
    Scenario(Scenario),
    Custom(Waypoints),
}

impl ReferenceSource {
    /// Builds the custom reference described by the configuration.
    pub fn custom(cfg: &CustomReferenceConfig) -> Result<Self, ReferenceError> {
        let w = if cfg.file.is_empty() {
            Waypoints::new(cfg.waypoints.clone(), cfg.interpolation)?
        } else {
            Waypoints::from_csv(Path::new(&cfg.file), cfg.interpolation)?
        };
        Ok(ReferenceSource::Custom(w))
    }

    pub fn name(&self) -> &'static str {
        match self {
            ReferenceSource::Scenario(s) => s.name(),
            ReferenceSource::Custom(_) => "custom",
        }
    }
}

impl Reference for ReferenceSource {
    fn sample(&self, t: f64) -> RefSample {
        match self {
            ReferenceSource::Scenario(s) => s.sample(t),
            ReferenceSource::Custom(w) => w.sample(t),
        }
    }

    fn gusts(&self) -> &'static [hsmc_core::reference::Gust] {
        match self {
            ReferenceSource::Scenario(s) => s.gusts(),
            ReferenceSource::Custom(_) => &[],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pts() -> Vec<[f64; 5]> {
        vec![
            [0.0, 0.0, 0.0, 0.0, 0.0],
            [2.0, 2.0, -2.0, 1.0, 0.5],
            [4.0, 2.0, 0.0, 1.0, 0.5],
        ]
    }

    #[test]
    fn hold_linear_and_smooth_interpolate_between_waypoints() {
        let h = Waypoints::new(pts(), Interpolation::Hold).unwrap();
        assert_eq!(h.sample(1.0).pos, [0.0; 4]);
        assert_eq!(h.sample(2.5).pos, [2.0, -2.0, 1.0, 0.5]);
        let l = Waypoints::new(pts(), Interpolation::Linear).unwrap();
        assert_eq!(l.sample(1.0).pos, [1.0, -1.0, 0.5, 0.25]);
        assert_eq!(l.sample(1.0).vel, [1.0, -1.0, 0.5, 0.25]);
        let s = Waypoints::new(pts(), Interpolation::Smooth).unwrap();
        assert!((s.sample(1.0).pos[0] - 1.0).abs() < 1e-12);
        assert_eq!(s.sample(10.0).pos, [2.0, 0.0, 1.0, 0.5]);
        let e = 1e-6;
        for &t in &[0.3, 1.1, 2.7] {
            let (a, b, c) = (s.sample(t - e), s.sample(t), s.sample(t + e));
            for i in 0..4 {
                assert!(((c.pos[i] - a.pos[i]) / (2.0 * e) - b.vel[i]).abs() < 1e-5);
                assert!(((c.vel[i] - a.vel[i]) / (2.0 * e) - b.acc[i]).abs() < 1e-4);
                assert!(((c.acc[i] - a.acc[i]) / (2.0 * e) - b.jerk[i]).abs() < 1e-3);
            }
        }
    }

    #[test]
    fn rejects_bad_waypoints() {
        assert!(Waypoints::new(vec![], Interpolation::Hold).is_err());
        let mut p = pts();
        p[2][0] = 1.0;
        assert!(Waypoints::new(p, Interpolation::Hold).is_err());
    }

    #[test]
    fn csv_reference_reads_and_reports_bad_lines() {
        let dir = std::env::temp_dir().join(format!("hsmc-ref-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let good = dir.join("good.csv");
        std::fs::write(&good, "t,x,y,z\n0,0,0,0\n5,1,2,3\n").unwrap();
        let w = Waypoints::from_csv(&good, Interpolation::Linear).unwrap();
        assert_eq!(w.sample(2.5).pos, [0.5, 1.0, 1.5, 0.0]);
        let bad = dir.join("bad.csv");
        std::fs::write(&bad, "t,x,y,z\n0,0,0,0\n5,1,oops,3\n").unwrap();
        let e = Waypoints::from_csv(&bad, Interpolation::Linear)
            .unwrap_err()
            .to_string();
        assert!(e.contains("line 3") && e.contains("'y'"), "{e}");
        let missing = dir.join("missing.csv");
        std::fs::write(&missing, "t,x,z\n0,0,0\n").unwrap();
        let e = Waypoints::from_csv(&missing, Interpolation::Linear)
            .unwrap_err()
            .to_string();
        assert!(e.contains("missing column 'y'"), "{e}");
    }
}
