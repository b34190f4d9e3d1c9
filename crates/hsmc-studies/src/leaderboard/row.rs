//! A leaderboard cell as its CSV row, and back: the table `hsmc
//! leaderboard` writes and the form a cell travels in between shards.

use super::stats::Estimate;
use super::{Cell, Gains};

/// Columns of the leaderboard CSV (one row per [`Cell`]; intervals as
/// `_lo`, `_hi` columns).
pub const CSV_HEADER: [&str; 31] = [
    "scenario",
    "condition",
    "controller",
    "gains",
    "runs",
    "diverged",
    "divergence",
    "divergence_lo",
    "divergence_hi",
    "position_rmse",
    "position_rmse_lo",
    "position_rmse_hi",
    "rmse_x",
    "rmse_x_lo",
    "rmse_x_hi",
    "rmse_y",
    "rmse_y_lo",
    "rmse_y_hi",
    "rmse_z",
    "rmse_z_lo",
    "rmse_z_hi",
    "rmse_psi",
    "rmse_psi_lo",
    "rmse_psi_hi",
    "overshoot",
    "amplitude_x",
    "amplitude_y",
    "fz_variation",
    "fz_max",
    "limit_share",
    "rank",
];

impl Cell {
    /// The CSV row of [`CSV_HEADER`] (the reason of a cell that could not
    /// run is in the JSON).
    pub fn csv_record(&self) -> Vec<String> {
        let mut v = vec![
            self.scenario.clone(),
            self.condition.clone(),
            self.controller.clone(),
            self.gains.name().to_string(),
            self.runs.to_string(),
            self.diverged.to_string(),
        ];
        let mut est = |e: &Estimate| {
            v.extend([e.mean, e.lo, e.hi].map(|x| x.to_string()));
        };
        est(&self.divergence);
        est(&self.position_rmse);
        for e in &self.rmse {
            est(e);
        }
        v.push(self.overshoot.map_or(String::new(), |x| x.to_string()));
        v.extend(
            [
                self.amplitude[0],
                self.amplitude[1],
                self.fz_variation,
                self.fz_max,
                self.limit_share,
            ]
            .map(|x| x.to_string()),
        );
        v.push(self.rank.to_string());
        v
    }

    /// The cell of a CSV row of [`Cell::csv_record`] and the reason it
    /// could not run (which the CSV leaves out).
    pub fn from_record(
        r: &[String],
        not_applicable: Option<String>,
    ) -> Result<Cell, crate::error::StudyError> {
        use crate::error::StudyError::Row;
        if r.len() != CSV_HEADER.len() {
            return Err(Row(format!(
                "a leaderboard row has {} fields, not {}",
                r.len(),
                CSV_HEADER.len()
            )));
        }
        let num = |i: usize| crate::shard::parse_f64(&r[i], CSV_HEADER[i]);
        let count = |i: usize| {
            r[i].parse::<usize>()
                .map_err(|_| Row(format!("{}: '{}' is not a count", CSV_HEADER[i], r[i])))
        };
        let est = |i: usize| -> Result<Estimate, crate::error::StudyError> {
            Ok(Estimate {
                mean: num(i)?,
                lo: num(i + 1)?,
                hi: num(i + 2)?,
            })
        };
        let gains = [Gains::Paper, Gains::Tuned, Gains::PublishedModel]
            .into_iter()
            .find(|g| g.name() == r[3])
            .ok_or_else(|| {
                Row(format!(
                    "gains: '{}' is not paper, tuned or published model",
                    r[3]
                ))
            })?;
        Ok(Cell {
            scenario: r[0].clone(),
            condition: r[1].clone(),
            controller: r[2].clone(),
            gains,
            runs: count(4)?,
            diverged: count(5)?,
            divergence: est(6)?,
            position_rmse: est(9)?,
            rmse: [est(12)?, est(15)?, est(18)?, est(21)?],
            overshoot: if r[24].is_empty() {
                None
            } else {
                Some(num(24)?)
            },
            amplitude: [num(25)?, num(26)?],
            fz_variation: num(27)?,
            fz_max: num(28)?,
            limit_share: num(29)?,
            rank: count(30)?,
            not_applicable,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::super::{cell, standard_conditions, RunScore};
    use super::*;
    use hsmc_core::controllers::ControllerKind;
    use hsmc_core::reference::Scenario;

    /// A cell's CSV row parses back to the same cell, bit for bit: NaN
    /// intervals, an overshoot or none, the reason it could not run.
    #[test]
    fn a_cell_survives_its_csv_row() {
        let condition = &standard_conditions()[0];
        let scores = [RunScore {
            rmse: [0.1 + 0.2, 1e-300, 3.0, 0.25],
            overshoot: Some(12.5),
            amplitude: [0.97, f64::NAN],
            fz_variation: 1.0 / 3.0,
            fz_max: 31.0,
            limit_share: 0.0,
            ..Default::default()
        }];
        let mut c = cell(
            Scenario::Square,
            condition,
            ControllerKind::Chsmc,
            Gains::Tuned,
            &scores,
            7,
        );
        c.rank = 3;
        for overshoot in [Some(12.5), None, Some(f64::NAN)] {
            for note in [None, Some("no such fault here".to_string())] {
                c.overshoot = overshoot;
                c.not_applicable = note.clone();
                let back = Cell::from_record(&c.csv_record(), note).unwrap();
                assert_eq!(format!("{back:?}"), format!("{c:?}"));
                assert_eq!(back.csv_record(), c.csv_record());
            }
        }
        let mut short = c.csv_record();
        short.pop();
        assert!(Cell::from_record(&short, None).is_err());
        let mut bad = c.csv_record();
        bad[3] = "lucky".into();
        assert!(Cell::from_record(&bad, None)
            .unwrap_err()
            .to_string()
            .contains("gains"));
    }
}
