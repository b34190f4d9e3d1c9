//! One fault-suite batch as `hsmc faults` and the Python module write it:
//! its printed table, its CSV and JSON, and the [`FaultsContext`] a shard
//! carries so that merged shards write what one run writes.

use crate::error::StudyError;
use crate::shard::ShardRow;
use crate::suite::SuiteCell;
use crate::suite_table::{legend, markdown_table};
use hsmc_core::controllers::ControllerKind;
use hsmc_core::reference::Scenario;
use hsmc_sim::config::Config;
use hsmc_sim::montecarlo::config_digest;
use hsmc_sim::user_reference::ReferenceSource;
use serde::{Deserialize, Serialize};

/// What the fault suite's tables are written with, and what tells its
/// batch from another.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FaultsContext {
    pub scenario: String,
    pub runs: usize,
    pub seed: u64,
    pub controllers: Vec<String>,
    /// The printed table's first line.
    pub heading: String,
    /// The printed line of the set point's physical floor, if any.
    pub floor: Option<String>,
    /// The heat map's title.
    pub title: String,
    /// [`config_digest`] of the configuration flown.
    pub digest: String,
    /// The suite's rows, in order.
    pub rows: Vec<String>,
}

/// The context of the suite `rows` over `controllers` on `scenario`.
pub fn faults_context(
    cfg: &Config,
    scenario: Scenario,
    preset: &str,
    controllers: &[ControllerKind],
    rows: &[&str],
    (runs, seed): (usize, u64),
) -> FaultsContext {
    let last = seed.wrapping_add(runs as u64).wrapping_sub(1);
    let reference = ReferenceSource::Scenario(scenario);
    FaultsContext {
        scenario: scenario.name().to_string(),
        runs,
        seed,
        controllers: controllers.iter().map(|k| k.name().to_string()).collect(),
        heading: format!(
            "Fault suite on {} ({} s, preset {}, seeds {}..{}; {}), % of seeds: {}",
            scenario.name(),
            cfg.simulation.durations.of(scenario),
            preset,
            seed,
            last,
            cfg.world(),
            legend(),
        ),
        floor: crate::floor::configured_floor(cfg, &reference).map(|f| {
            format!(
                "Physical floor of the set point (docs/tuning.md): position RMSE >= {:.4} m (x, y >= {:.4} m, z >= {:.4} m each alone)",
                f.position, f.axis[0], f.axis[2]
            )
        }),
        title: format!(
            "Fault suite, scenario {} ({} seeds; {})",
            scenario.name(),
            runs,
            cfg.world()
        ),
        digest: config_digest(cfg),
        rows: rows.iter().map(|r| r.to_string()).collect(),
    }
}

/// The fault suite's name in shard files.
pub const STUDY: &str = "faults";

impl FaultsContext {
    /// Shard `part` of `total` cells, of its flown `cells` (from
    /// [`suite_cells`](crate::suite::suite_cells)).
    pub fn shard(
        &self,
        part: (usize, usize),
        total: usize,
        cells: &[(usize, SuiteCell)],
    ) -> Result<crate::shard::Shard, serde_json::Error> {
        Ok(crate::shard::Shard {
            study: STUDY.into(),
            batch: serde_json::to_value(self)?,
            shard: part.0,
            of: part.1,
            cells: total,
            rows: cells
                .iter()
                .map(|(index, c)| crate::shard::ShardRow {
                    index: *index,
                    record: record(c),
                    note: None,
                })
                .collect(),
        })
    }

    /// What `hsmc faults` prints: the heading, the table, the floor.
    pub fn printout(&self, cells: &[SuiteCell]) -> String {
        let kinds: Vec<ControllerKind> = self
            .controllers
            .iter()
            .filter_map(|n| ControllerKind::ALL.into_iter().find(|k| k.name() == n))
            .collect();
        let mut s = format!("{}\n\n{}", self.heading, markdown_table(cells, &kinds));
        if let Some(f) = &self.floor {
            s += &format!("\n\n{f}");
        }
        s
    }

    /// The output files' stem, `faults_{scenario}`.
    pub fn stem(&self) -> String {
        format!("faults_{}", self.scenario)
    }
}

/// The fault-suite CSV of `cells`, as `hsmc faults` writes it.
pub fn csv_text(cells: &[SuiteCell]) -> String {
    let mut wr = csv::Writer::from_writer(Vec::new());
    for c in cells {
        wr.serialize(c).expect("a cell serialises");
    }
    String::from_utf8(wr.into_inner().expect("a CSV in memory cannot fail"))
        .expect("the fields are UTF-8")
}

/// The cells of a fault-suite CSV ([`csv_text`]'s format), read by its
/// column names; an error names the line.
pub fn read_csv(bytes: &[u8]) -> Result<Vec<SuiteCell>, crate::error::StudyError> {
    let row = |e: String| crate::error::StudyError::Row(e);
    let mut rdr = csv::Reader::from_reader(bytes);
    let headers = rdr.headers().map_err(|e| row(e.to_string()))?.clone();
    rdr.records()
        .enumerate()
        .map(|(n, rec)| {
            let line = n + 2;
            rec.and_then(|r| r.deserialize(Some(&headers)))
                .map_err(|e| row(format!("line {line}: {e}")))
        })
        .collect()
}

/// A cell's CSV fields (no header).
pub fn record(c: &SuiteCell) -> Vec<String> {
    let mut wr = csv::WriterBuilder::new()
        .has_headers(false)
        .from_writer(Vec::new());
    wr.serialize(c).expect("a cell serialises");
    let bytes = wr.into_inner().expect("a CSV in memory cannot fail");
    let mut rd = csv::ReaderBuilder::new()
        .has_headers(false)
        .from_reader(bytes.as_slice());
    rd.records()
        .next()
        .and_then(Result::ok)
        .map(|r| r.iter().map(str::to_string).collect())
        .unwrap_or_default()
}

/// The cell of [`record`]'s fields.
pub fn from_record(fields: &[String]) -> Result<SuiteCell, crate::error::StudyError> {
    csv::StringRecord::from(fields.to_vec())
        .deserialize(None)
        .map_err(|e| crate::error::StudyError::Row(format!("a fault-suite row: {e}")))
}

/// The fault suite's merge ([`crate::merged::MERGING`]): its context, and
/// its cells, each checked against the cell its index names.
pub(crate) fn merge_rows(
    batch: serde_json::Value,
    rows: Vec<ShardRow>,
) -> Result<(FaultsContext, Vec<SuiteCell>), StudyError> {
    let ctx: FaultsContext = serde_json::from_value(batch)
        .map_err(|e| StudyError::Row(format!("fault-suite shard: {e}")))?;
    let want = ctx.rows.len() * ctx.controllers.len();
    if rows.len() != want {
        return Err(StudyError::Shards(format!(
            "{} cells, but the suite of {} rows and {} controllers has {want}",
            rows.len(),
            ctx.rows.len(),
            ctx.controllers.len()
        )));
    }
    let mut cells = Vec::with_capacity(rows.len());
    for r in rows {
        let c = from_record(&r.record).map_err(|e| StudyError::cell(r.index, e.to_string()))?;
        check_cell(&ctx, r.index, &c)?;
        cells.push(c);
    }
    Ok((ctx, cells))
}

fn check_cell(ctx: &FaultsContext, i: usize, c: &SuiteCell) -> Result<(), StudyError> {
    let n = ctx.controllers.len();
    let (fault, controller) = (&ctx.rows[i / n], &ctx.controllers[i % n]);
    if c.scenario != ctx.scenario || &c.fault != fault || &c.controller != controller {
        return Err(StudyError::cell(
            i,
            format!(
                "the row of {} / {} / {}, where the batch has {} / {fault} / {controller}",
                c.scenario, c.fault, c.controller, ctx.scenario
            ),
        ));
    }
    if c.not_applicable.is_some() {
        return Ok(());
    }
    if c.seeds != ctx.runs {
        return Err(StudyError::cell(
            i,
            format!("{} seeds, where the batch flies {}", c.seeds, ctx.runs),
        ));
    }
    let shares = [c.held, c.degraded, c.lost, c.diverged];
    if shares.iter().any(|s| !(0.0..=1.0).contains(s))
        || (shares.iter().sum::<f64>() - 1.0).abs() > 1e-9
    {
        return Err(StudyError::cell(
            i,
            format!("shares held, degraded, lost, diverged {shares:?}: not fractions summing to 1"),
        ));
    }
    if c.median_divergence_time.is_some_and(|t| !t.is_finite()) {
        return Err(StudyError::cell(
            i,
            "a median divergence time that is not finite".into(),
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cell() -> SuiteCell {
        SuiteCell {
            scenario: "setpoint".into(),
            fault: "wind".into(),
            severity: "5 m/s, with \"quotes\", commas".into(),
            controller: "ahsmc".into(),
            seeds: 3,
            held: 2.0 / 3.0,
            degraded: 1.0 / 3.0,
            lost: 0.0,
            diverged: 0.0,
            median_divergence_time: None,
            median_rmse: 0.1 + 0.2,
            median_rmse_fault_free: f64::NAN,
            median_final_error: f64::INFINITY,
            median_final_error_fault_free: 1e-300,
            not_applicable: None,
        }
    }

    /// A cell's row parses back to the same bits: NaN, infinity, None and
    /// quoted text included.
    #[test]
    fn a_cell_survives_its_row_bit_for_bit() {
        let mut c = cell();
        let back = from_record(&record(&c)).unwrap();
        assert_eq!(format!("{back:?}"), format!("{c:?}"));
        assert_eq!(back.median_rmse.to_bits(), (0.1f64 + 0.2).to_bits());
        assert!(back.median_rmse_fault_free.is_nan());
        c.median_divergence_time = Some(1.25);
        c.not_applicable = Some("needs the IMU EKF".into());
        let back = from_record(&record(&c)).unwrap();
        assert_eq!(back.median_divergence_time, Some(1.25));
        assert_eq!(back.not_applicable.as_deref(), Some("needs the IMU EKF"));
        assert!(from_record(&["x".to_string()]).is_err());
    }

    /// What the writer writes, the reader reads back, bit for bit; a
    /// short row is refused by its line.
    #[test]
    fn the_csv_reads_back_what_it_wrote() {
        let mut c = cell();
        c.not_applicable = Some("needs the IMU EKF".into());
        let text = csv_text(&[cell(), c.clone()]);
        let back = read_csv(text.as_bytes()).unwrap();
        assert_eq!(format!("{back:?}"), format!("{:?}", [cell(), c]));
        let e = read_csv(b"scenario,fault\nsetpoint,wind\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("line 2"), "{e}");
    }

    /// The printout is the heading, a blank line, the table, a blank line
    /// and the floor, as `hsmc faults` prints it.
    #[test]
    fn the_printout_is_heading_table_and_floor() {
        let ctx = FaultsContext {
            scenario: "setpoint".into(),
            runs: 3,
            seed: 1,
            controllers: vec!["ahsmc".into()],
            heading: "HEADING".into(),
            floor: Some("FLOOR".into()),
            title: String::new(),
            digest: String::new(),
            rows: vec!["wind".into()],
        };
        let table = markdown_table(&[cell()], &[ControllerKind::Ahsmc]);
        assert_eq!(
            ctx.printout(&[cell()]),
            format!("HEADING\n\n{table}\n\nFLOOR")
        );
        let bare = FaultsContext { floor: None, ..ctx };
        assert_eq!(bare.printout(&[cell()]), format!("HEADING\n\n{table}"));
    }
}
