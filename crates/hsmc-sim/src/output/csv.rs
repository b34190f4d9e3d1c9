//! The per-step CSV log: one row per control step (README "CSV log").

use super::write_atomic;
use crate::sim::LogRow;
use hsmc_core::idx;
use std::io::Write;
use std::path::Path;

/// CSV column names, in order, with the plant's own `plant` columns
/// ([`crate::sim::log_columns`]) last.
pub fn csv_header_for(plant: &[&str]) -> Vec<String> {
    let mut h = csv_header();
    h.extend(plant.iter().map(|s| s.to_string()));
    h
}

/// CSV column names of the paper plant's log, in order.
pub fn csv_header() -> Vec<String> {
    let mut h = vec!["t".to_string()];
    h.extend(idx::NAMES.iter().map(|s| s.to_string()));
    h.extend(idx::NAMES.iter().map(|s| format!("{s}_hat")));
    for s in ["x_ref", "y_ref", "z_ref", "psi_ref", "phi_ref", "theta_ref"] {
        h.push(s.into());
    }
    for s in [
        "fz_cmd", "c1_cmd", "c2_cmd", "c3_cmd", "fz", "c1", "c2", "c3", "w1", "w2", "w3", "w4",
    ] {
        h.push(s.into());
    }
    for s in [
        "thrust_clamped",
        "rotor_saturated",
        "s_top",
        "lyapunov",
        "s1",
        "s2",
        "s3",
        "s4",
        "s5",
        "nis",
        "ekf_update",
    ] {
        h.push(s.into());
    }
    h
}

fn push_f(line: &mut String, v: f64) {
    use std::fmt::Write as _;
    line.push(',');
    let _ = write!(line, "{v}");
}

fn push_opt(line: &mut String, v: Option<f64>) {
    match v {
        Some(v) => push_f(line, v),
        None => line.push(','),
    }
}

/// One CSV line (without newline) for `row`.
pub fn csv_line(row: &LogRow, line: &mut String) {
    use std::fmt::Write as _;
    line.clear();
    let _ = write!(line, "{}", row.t);
    for v in row.x.iter().chain(row.x_hat.iter()) {
        push_f(line, *v);
    }
    for v in row.reference.pos {
        push_f(line, v);
    }
    push_f(line, row.attitude_ref[0]);
    push_f(line, row.attitude_ref[1]);
    for v in row.u_cmd.iter().chain(row.u.iter()) {
        push_f(line, *v);
    }
    for v in row.w {
        push_f(line, v);
    }
    line.push_str(if row.thrust_clamped { ",1" } else { ",0" });
    line.push_str(if row.rotor_saturated { ",1" } else { ",0" });
    push_opt(line, row.s_top);
    push_opt(line, row.lyapunov);
    for i in 0..5 {
        push_opt(line, (i < row.n_surfaces).then(|| row.surfaces[i]));
    }
    push_f(line, row.nis);
    let _ = write!(line, ",{}", row.ekf_status.code());
    for v in row.plant.values() {
        push_f(line, *v);
    }
}

/// The values of [`csv_line`] as numbers, one per [`csv_header_for`]
/// column of the row's plant (NaN for an empty cell): what `hsmc.run`
/// returns to Python.
pub fn csv_values(row: &LogRow, out: &mut Vec<f64>) {
    out.clear();
    out.push(row.t);
    out.extend(row.x.iter().chain(row.x_hat.iter()));
    out.extend(row.reference.pos);
    out.extend(&row.attitude_ref[..2]);
    out.extend(row.u_cmd.iter().chain(row.u.iter()));
    out.extend(row.w);
    out.push(f64::from(u8::from(row.thrust_clamped)));
    out.push(f64::from(u8::from(row.rotor_saturated)));
    out.push(row.s_top.unwrap_or(f64::NAN));
    out.push(row.lyapunov.unwrap_or(f64::NAN));
    for i in 0..5 {
        out.push(if i < row.n_surfaces {
            row.surfaces[i]
        } else {
            f64::NAN
        });
    }
    out.push(row.nis);
    out.push(f64::from(row.ekf_status.code()));
    out.extend(row.plant.values());
}

/// Writes the whole log as CSV (atomically: [`write_atomic`]).
pub fn write_csv(path: &Path, rows: &[LogRow]) -> std::io::Result<()> {
    write_atomic(path, |f| write_csv_to(f, rows))
}

/// Writes the whole log as CSV to `f`.
pub fn write_csv_to(f: &mut dyn Write, rows: &[LogRow]) -> std::io::Result<()> {
    let plant = rows.first().map_or(&[][..], |r| r.plant.columns());
    writeln!(f, "{}", csv_header_for(plant).join(","))?;
    let mut line = String::with_capacity(1024);
    for r in rows {
        csv_line(r, &mut line);
        writeln!(f, "{line}")?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use hsmc_core::controllers::ControllerKind;

    /// The numbers are the text's, to the last digit (Rust prints the
    /// shortest string that reads back to the same f64).
    #[test]
    fn values_are_the_lines_numbers() {
        let cfg = crate::config::presets::Preset::Default.config();
        let r = crate::user_reference::ReferenceSource::Scenario(
            hsmc_core::reference::Scenario::Square,
        );
        for kind in [ControllerKind::Pid, ControllerKind::Chsmc] {
            let spec = crate::sim::RunSpec::new(&cfg, kind, &r, 0.5).seed(3);
            let rows = crate::runner::run_spec(&spec, crate::runner::Log::Keep).rows;
            let (mut line, mut values) = (String::new(), Vec::new());
            for row in &rows {
                csv_line(row, &mut line);
                csv_values(row, &mut values);
                let parsed: Vec<f64> = line
                    .split(',')
                    .map(|c| {
                        if c.is_empty() {
                            f64::NAN
                        } else {
                            c.parse().unwrap()
                        }
                    })
                    .collect();
                assert_eq!(parsed.len(), csv_header().len());
                for (a, b) in parsed.iter().zip(&values) {
                    assert!(
                        a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan()),
                        "{a} {b}"
                    );
                }
            }
        }
    }

    #[test]
    fn header_has_the_columns_other_tools_rely_on() {
        let h = csv_header();
        for c in [
            "t", "x", "y", "z", "phi", "theta", "psi", "xd", "yd", "zd", "phid", "thetad", "psid",
            "x_hat", "psid_hat", "x_ref", "y_ref", "z_ref", "psi_ref", "fz", "c1", "c2", "c3",
            "s_top",
        ] {
            assert!(h.iter().any(|s| s == c), "missing column {c}");
        }
        let unique: std::collections::BTreeSet<_> = h.iter().collect();
        assert_eq!(unique.len(), h.len());
    }
}
