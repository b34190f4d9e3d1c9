//! The fault suite's markdown: one table per scenario (faults ×
//! controllers) and the legend of its cells.

use crate::suite::{
    SuiteCell, HELD_FACTOR, HELD_FINAL_SLACK, HELD_SLACK, LOST_FACTOR, LOST_FINAL, LOST_SLACK,
};
use hsmc_core::controllers::ControllerKind;

/// `H100 D0 L0 X0`: the percentages of seeds held, degraded, lost, diverged.
fn cell_text(c: &SuiteCell) -> String {
    if let Some(why) = &c.not_applicable {
        return format!("n/a ({why})");
    }
    let p = |v: f64| (100.0 * v).round() as i64;
    let mut s = format!(
        "H{} D{} L{} X{}",
        p(c.held),
        p(c.degraded),
        p(c.lost),
        p(c.diverged)
    );
    if let Some(t) = c.median_divergence_time {
        s += &format!(" (div. {t:.1} s)");
    }
    s
}

/// The markdown table of one scenario: faults × controllers.
pub fn markdown_table(cells: &[SuiteCell], controllers: &[ControllerKind]) -> String {
    let mut out = String::from("| fault | severity |");
    for k in controllers {
        out += &format!(" {} |", k.label());
    }
    out += "\n|---|---|";
    out += &"---|".repeat(controllers.len());
    let mut faults: Vec<&str> = Vec::new();
    for c in cells {
        if !faults.contains(&c.fault.as_str()) {
            faults.push(&c.fault);
        }
    }
    for f in faults {
        let row: Vec<&SuiteCell> = cells.iter().filter(|c| c.fault == f).collect();
        out += &format!("\n| {f} | {} |", row[0].severity);
        for k in controllers {
            match row.iter().find(|c| c.controller == k.name()) {
                Some(c) => out += &format!(" {} |", cell_text(c)),
                None => out += " |",
            }
        }
    }
    out += "\n| fault-free position RMSE (median, m) | |";
    for k in controllers {
        // Every row flies the same fault-free runs but for its own plant
        // draws; the dropout row's (or, in a suite without it, the first
        // row's) stand for them.
        let mine = || cells.iter().filter(|c| c.controller == k.name());
        let v = mine()
            .find(|c| c.fault == "dropout")
            .or_else(|| mine().find(|c| c.not_applicable.is_none()))
            .map_or(f64::NAN, |c| c.median_rmse_fault_free);
        out += &format!(" {v:.3} |");
    }
    out
}

/// What the letters of a table cell mean, with the thresholds of
/// [`crate::suite::classify`].
pub fn legend() -> String {
    format!("H held (position RMSE <= {HELD_FACTOR} x fault-free + {HELD_SLACK} m and final error <= {HELD_FACTOR} x fault-free + {HELD_FINAL_SLACK} m), D degraded (RMSE <= {LOST_FACTOR} x + {LOST_SLACK} m, final error <= {LOST_FINAL} m), L lost (worse), X diverged or lost track")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::suite::{run_suite, standard_suite};
    use hsmc_sim::config::Config;
    use hsmc_sim::user_reference::ReferenceSource;

    /// On the IMU EKF the suite swaps the paper measurement's faults for the
    /// onboard sensors' own, every row validates, and the table's fault-free
    /// line is filled without a dropout row.
    #[test]
    fn the_imu_ekf_flies_its_own_sensor_faults() {
        use hsmc_sim::arguments::{setup, PlantChoice};
        use hsmc_sim::config::{PlantModel, SensorSuite};
        let on = |suite| {
            let choice = PlantChoice {
                sensors: Some(suite),
                airframe: Some(hsmc_core::params::AirframeName::Hummingbird),
                ..PlantChoice::model(PlantModel::RigidBody)
            };
            setup(&Config::default(), choice, &[], None, None, None)
                .unwrap()
                .cfg
        };
        for (suite, own) in [
            (SensorSuite::Mocap, "mocap_dropout"),
            (SensorSuite::Gps, "gps_glitch"),
        ] {
            let cfg = on(suite);
            let rows = hsmc_sim::fault_suite::suite_for(&cfg);
            let names: Vec<&str> = rows.iter().map(|e| e.name).collect();
            assert_eq!(
                names,
                [
                    "wind",
                    "gust",
                    "turbulence",
                    "torque_in_bound",
                    "torque_3x_bound",
                    "rotor_loss_1",
                    "rotor_loss_10",
                    "motor_lag",
                    "mismatch",
                    "gyro_bias",
                    "accel_saturation",
                    own
                ]
            );
            for e in &rows {
                e.configs(&cfg)
                    .0
                    .validate()
                    .unwrap_or_else(|err| panic!("{}: {err}", e.name));
            }
            let kinds = [ControllerKind::Ahsmc];
            let cells = run_suite(
                &cfg,
                &ReferenceSource::Scenario(hsmc_core::reference::Scenario::Setpoint),
                &kinds,
                &rows[9..],
                1,
                1,
                &|| {},
            )
            .unwrap();
            let table = markdown_table(&cells, &kinds);
            let free = table.lines().last().unwrap();
            let v: f64 = free.split('|').nth(3).unwrap().trim().parse().unwrap();
            assert!(
                (v - cells[0].median_rmse_fault_free).abs() < 5e-4,
                "printed to 3 decimals: {table}"
            );
            assert!(v.is_finite() && v > 0.5, "{table}");
        }
        // The paper's measurement keeps the standard suite.
        assert_eq!(
            hsmc_sim::fault_suite::suite_for(&Config::default()).len(),
            standard_suite().len()
        );
    }
}
