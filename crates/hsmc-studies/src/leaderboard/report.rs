//! The leaderboard's markdown tables and the whole document (no I/O: the
//! CLI writes them).

use super::stats::BOOTSTRAP_RESAMPLES;
use super::{Cell, Condition, Gains};
use crate::floor::SetpointFloor;
use crate::published::{best_published, published_rmse, target_rmse};
use hsmc_core::controllers::ControllerKind;
use hsmc_core::reference::Scenario;
use serde::{Deserialize, Serialize};

fn label(c: &Cell) -> String {
    let kind = ControllerKind::from_name(&c.controller)
        .map(|k| k.label())
        .unwrap_or("?");
    format!("{kind} ({})", c.gains.name())
}

fn pct(v: f64) -> String {
    if v.is_finite() {
        format!("{:.0} %", 100.0 * v)
    } else {
        "-".into()
    }
}

fn est(e: &super::stats::Estimate, digits: usize) -> String {
    if e.mean.is_finite() {
        format!("{:.d$} [{:.d$}, {:.d$}]", e.mean, e.lo, e.hi, d = digits)
    } else {
        "-".into()
    }
}

fn num(v: f64, digits: usize) -> String {
    if v.is_finite() {
        format!("{v:.digits$}")
    } else {
        "-".into()
    }
}

/// The cells of one scenario and condition, best rank first.
pub fn group<'a>(cells: &'a [Cell], scenario: &str, condition: &str) -> Vec<&'a Cell> {
    let mut g: Vec<&Cell> = cells
        .iter()
        .filter(|c| c.scenario == scenario && c.condition == condition)
        .collect();
    g.sort_by(|a, b| {
        (a.rank == 0)
            .cmp(&(b.rank == 0))
            .then(a.rank.cmp(&b.rank))
            .then(a.position_rmse.mean.total_cmp(&b.position_rmse.mean))
    });
    g
}

/// The table of one scenario and condition: every entry with its rank,
/// position RMSE and per-axis RMSE with 95 % intervals and the rest; on the
/// set point the physical floor below it.
pub fn condition_table(
    cells: &[Cell],
    scenario: Scenario,
    condition: &str,
    floor: Option<&SetpointFloor>,
) -> String {
    let mut out = String::from(
        "| rank | controller (gains) | position RMSE (m) [95 % CI] | RMSE x (m) | RMSE y (m) | RMSE z (m) | RMSE psi (rad) | diverged | max overshoot (%) | Σ|ΔFz|/T (N/s) | max Fz (N) | thrust at a limit |\n|---|---|---|---|---|---|---|---|---|---|---|---|",
    );
    for c in group(cells, scenario.name(), condition) {
        if let Some(why) = &c.not_applicable {
            out += &format!("\n| - | {} | n/a: {why} | | | | | | | | | |", label(c));
            continue;
        }
        let rank = if c.rank > 0 {
            c.rank.to_string()
        } else {
            "-".into()
        };
        out += &format!(
            "\n| {rank} | {} | {} | {} | {} | {} | {} | {} of {} | {} | {} | {} | {} |",
            label(c),
            est(&c.position_rmse, 3),
            est(&c.rmse[0], 3),
            est(&c.rmse[1], 3),
            est(&c.rmse[2], 3),
            est(&c.rmse[3], 4),
            c.diverged,
            c.runs,
            c.overshoot.map_or("-".into(), |v| num(v, 1)),
            num(c.fz_variation, 1),
            num(c.fz_max, 1),
            pct(c.limit_share),
        );
    }
    if let Some(f) = floor {
        out += &floor_rows(f);
    }
    out
}

/// The floor rows under a set-point table.
pub fn floor_rows(f: &SetpointFloor) -> String {
    format!(
        "\n| | physical floor (lower bound, thrust shared; per axis each axis alone) | {:.3} | {:.3} | {:.3} | {:.3} | | | | | | |\n| | straight-line minimum-time manoeuvre ({:.2} s, rest to rest; none arrives before {:.2} s) | {:.3} | {:.3} | {:.3} | {:.3} | | | | | | |",
        f.position,
        f.axis[0],
        f.axis[1],
        f.axis[2],
        f.manoeuvre_time,
        f.reach_time,
        f.manoeuvre_position,
        f.manoeuvre_axis[0],
        f.manoeuvre_axis[1],
        f.manoeuvre_axis[2],
    )
}

/// The tuned entries against the published RMSE of the same method: the
/// issue's target (x, y at least 20 % below, z and psi no worse), per
/// scenario, with the ratio to the published value and the verdict.
pub fn target_table(cells: &[Cell], scenarios: &[Scenario], floor: &SetpointFloor) -> String {
    let mut out = String::from(
        "| scenario | controller | | RMSE x (m) | RMSE y (m) | RMSE z (m) | RMSE psi (rad) | target met |\n|---|---|---|---|---|---|---|---|",
    );
    for &s in scenarios {
        for kind in ControllerKind::paper() {
            let Some(c) = cells.iter().find(|c| {
                c.scenario == s.name()
                    && c.condition == "nominal"
                    && c.gains == Gains::Tuned
                    && c.controller == kind.name()
            }) else {
                continue;
            };
            let (Some(p), Some(t)) = (published_rmse(s, kind), target_rmse(s, kind)) else {
                continue; // not one of the paper's methods
            };
            let met = target_met(c, s, kind);
            out += &format!(
                "\n| {} | {} | published | {:.4} | {:.4} | {:.4} | {:.4} | |",
                s.name(),
                kind.label(),
                p[0],
                p[1],
                p[2],
                p[3]
            );
            let ratio = |a: usize| {
                format!(
                    "{:.4} ({:.2}×{})",
                    c.rmse[a].mean,
                    c.rmse[a].mean / p[a],
                    if c.rmse[a].hi <= t[a] { "" } else { " ✗" }
                )
            };
            out += &format!(
                "\n| | | tuned, mean (× published) | {} | {} | {} | {} | {} |",
                ratio(0),
                ratio(1),
                ratio(2),
                ratio(3),
                if met { "yes" } else { "no" }
            );
        }
        if let Some(b) = best_published(s) {
            out += &format!(
                "\n| {} | best of the five published | | {:.4} | {:.4} | {:.4} | {:.4} | |",
                s.name(),
                b[0],
                b[1],
                b[2],
                b[3]
            );
        }
        if s == Scenario::Setpoint {
            out += &format!(
                "\n| setpoint | physical floor (per axis) | | {:.3} | {:.3} | {:.3} | - | |",
                floor.axis[0], floor.axis[1], floor.axis[2]
            );
        }
    }
    out
}

/// The target for `c` (tuned, nominal): the upper end of each
/// axis's 95 % interval within the target, no run diverged and the thrust
/// within its limit.
pub fn target_met(c: &Cell, s: Scenario, kind: ControllerKind) -> bool {
    let Some(t) = target_rmse(s, kind) else {
        return false; // no published target
    };
    c.diverged == 0 && (0..4).all(|a| c.rmse[a].hi <= t[a]) && c.fz_max <= 50.0 + 1e-9
}

/// One line per scenario and gains: in how many conditions the best HSMC
/// is ahead of, tied with or behind the best baseline (ahead: it beats it
/// with 95 % confidence by the rank rule).
pub fn hsmc_vs_baselines(cells: &[Cell], scenarios: &[Scenario], conditions: &[&str]) -> String {
    let mut out = String::from(
        "| scenario | gains | best HSMC ahead | tied | behind | conditions where behind |\n|---|---|---|---|---|---|",
    );
    for &s in scenarios {
        for gains in [Gains::Paper, Gains::Tuned] {
            let (mut ahead, mut tied, mut behind) = (0, 0, Vec::new());
            for &cond in conditions {
                let g: Vec<&Cell> = group(cells, s.name(), cond)
                    .into_iter()
                    .filter(|c| c.gains == gains && c.rank > 0)
                    .collect();
                let is_hsmc = |c: &&&Cell| {
                    ControllerKind::from_name(&c.controller).is_some_and(|k| k.is_hsmc())
                };
                let (Some(h), Some(b)) = (
                    g.iter().find(|c| is_hsmc(c)),
                    g.iter().find(|c| !is_hsmc(c)),
                ) else {
                    continue;
                };
                if h.standing().beats(&b.standing()) {
                    ahead += 1;
                } else if b.standing().beats(&h.standing()) {
                    behind.push(cond);
                } else {
                    tied += 1;
                }
            }
            out += &format!(
                "\n| {} | {} | {ahead} | {tied} | {} | {} |",
                s.name(),
                gains.name(),
                behind.len(),
                behind.join(", ")
            );
        }
    }
    out
}

/// Per entry on one scenario's nominal cells: overshoot (step scenarios)
/// or the x/y amplitude ratio (trajectory), and the thrust's variation (the
/// paper's remarks on PID overshoot, SO-SMC amplitude and switching).
pub fn shape_table(cells: &[Cell], scenario: Scenario) -> String {
    let circle = !scenario.is_stepwise();
    let mut out = String::from(if circle {
        "| controller (gains) | x amplitude (flown / reference peak-to-peak, 2nd half) | y amplitude | Σ|ΔFz|/T (N/s) |\n|---|---|---|---|"
    } else {
        "| controller (gains) | largest overshoot of x, y, z (% of the step) | Σ|ΔFz|/T (N/s) |\n|---|---|---|"
    });
    for c in group(cells, scenario.name(), "nominal") {
        let shape = if circle {
            format!("{} | {}", num(c.amplitude[0], 3), num(c.amplitude[1], 3))
        } else {
            c.overshoot.map_or("-".into(), |v| num(v, 2))
        };
        out += &format!("\n| {} | {shape} | {} |", label(c), num(c.fz_variation, 1));
    }
    out
}

/// Scenario × entry × condition: `rank · position RMSE (divergence %)`.
pub fn conditions_matrix(cells: &[Cell], scenario: Scenario, conditions: &[&str]) -> String {
    let mut out = String::from("| controller (gains) |");
    for c in conditions {
        out += &format!(" {c} |");
    }
    out += "\n|---|";
    out += &"---|".repeat(conditions.len());
    let rows: Vec<&Cell> = group(cells, scenario.name(), "nominal");
    let mut entries: Vec<(String, Gains)> = rows
        .iter()
        .filter(|c| c.gains != Gains::PublishedModel)
        .map(|c| (c.controller.clone(), c.gains))
        .collect();
    entries.sort_by_key(|(k, g)| (*g != Gains::Paper, k.clone()));
    for (k, g) in entries {
        let first = cells
            .iter()
            .find(|c| c.controller == k && c.gains == g)
            .map(label)
            .unwrap_or_default();
        out += &format!("\n| {first} |");
        for &cond in conditions {
            match cells.iter().find(|c| {
                c.scenario == scenario.name()
                    && c.condition == cond
                    && c.controller == k
                    && c.gains == g
            }) {
                Some(c) if c.not_applicable.is_none() => {
                    out += &format!(
                        " {} · {} ({}) |",
                        c.rank,
                        num(c.position_rmse.mean, 3),
                        pct(c.divergence.mean)
                    )
                }
                _ => out += " n/a |",
            }
        }
    }
    out
}

/// What the terminal shows: the title, then per scenario one table of the
/// entries ranked on the first condition (the nominal one where flown),
/// with their means and 95 % intervals and, over several conditions, the
/// range of their ranks. The document holds the rest.
pub fn summary(
    cells: &[Cell],
    conditions: &[ConditionLabel],
    scenarios: &[Scenario],
    title: &str,
) -> String {
    let names: Vec<&str> = conditions.iter().map(|c| c.name.as_str()).collect();
    let Some(first) = names.iter().find(|n| **n == "nominal").or(names.first()) else {
        return title.to_string();
    };
    let mut out = format!("{title}\n");
    let several = names.len() > 1;
    for &s in scenarios {
        out += &format!(
            "\n{} — {first}:\n\n| rank | controller (gains) | position RMSE (m) [95 % CI] | diverged |",
            s.name()
        );
        if several {
            out += &format!(
                " ranks over the {} conditions: best–worst (median) |",
                names.len()
            );
        }
        out += if several {
            "\n|---|---|---|---|---|"
        } else {
            "\n|---|---|---|---|"
        };
        for c in group(cells, s.name(), first) {
            let rank = if c.rank > 0 {
                c.rank.to_string()
            } else {
                "-".into()
            };
            let rmse = match &c.not_applicable {
                Some(why) => format!("n/a: {why}"),
                None => est(&c.position_rmse, 3),
            };
            out += &format!(
                "\n| {rank} | {} | {rmse} | {} of {} |",
                label(c),
                c.diverged,
                c.runs
            );
            if several {
                let mut ranks: Vec<usize> = cells
                    .iter()
                    .filter(|o| {
                        o.scenario == c.scenario
                            && o.controller == c.controller
                            && o.gains == c.gains
                            && o.rank > 0
                    })
                    .map(|o| o.rank)
                    .collect();
                ranks.sort_unstable();
                out += &match (ranks.first(), ranks.last()) {
                    (Some(lo), Some(hi)) => format!(" {lo}–{hi} ({}) |", ranks[ranks.len() / 2]),
                    _ => " - |".to_string(),
                };
            }
        }
        out += "\n";
    }
    out
}

/// A condition as the document names it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ConditionLabel {
    pub name: String,
    pub severity: String,
}

impl ConditionLabel {
    pub fn of(c: &Condition) -> ConditionLabel {
        ConditionLabel {
            name: c.name.to_string(),
            severity: c.severity.to_string(),
        }
    }
}

/// The whole leaderboard as markdown.
/// `runs` seeds from `seed` on; `tuned` names where the tuned gains came
/// from.
pub fn document(
    cells: &[Cell],
    conditions: &[ConditionLabel],
    scenarios: &[Scenario],
    (runs, seed): (usize, u64),
    tuned: &str,
    floor: &SetpointFloor,
    vehicle: Option<(&str, &str)>,
) -> String {
    let names: Vec<&str> = conditions.iter().map(|c| c.name.as_str()).collect();
    let (flags, note) = vehicle.unwrap_or(("", ""));
    // Two entries (paper and tuned gains) per controller ranked.
    let mut ranked: Vec<&str> = cells
        .iter()
        .filter(|c| c.gains != Gains::PublishedModel)
        .map(|c| c.controller.as_str())
        .collect();
    ranked.sort_unstable();
    ranked.dedup();
    let entries = match 2 * ranked.len() {
        10 => "ten".to_string(),
        12 => "twelve".to_string(),
        n => n.to_string(),
    };
    let last = seed + runs as u64 - 1;
    let scen: Vec<&str> = scenarios.iter().map(|s| s.name()).collect();
    let mut d = format!(
        "# Leaderboard\n\n`hsmc leaderboard --runs {} --seed {} --scenarios {} --conditions {}{flags}` (tuned gains: {tuned}).\n\nEvery controller with the paper's gains (default preset) and with its tuned gains, seeds {}..{} (the tuning trained on 0..9). Per cell: the mean over the runs that finished with a 95 % percentile-bootstrap interval ({BOOTSTRAP_RESAMPLES} resamples), the runs that diverged or lost track, and a rank among the {entries} entries of the scenario and condition: 1 + the number of entries that beat it, where A beats B if A's divergence share is lower with disjoint 95 % Wilson intervals or, the divergence intervals overlapping, A's position-RMSE interval lies wholly below B's (overlapping intervals tie).\n",
        runs,
        seed,
        scen.join(","),
        names.join(","),
        seed,
        last
    );
    if vehicle.is_some() {
        d += &format!("\nNot the paper's vehicle on its plant: no published RMSE to hold the entries to. {note}\n");
    } else if scenarios.contains(&Scenario::Setpoint) || scenarios.len() > 1 {
        d += "\n## Tuned against published RMSE\n\nTarget per method: RMSE x and y at most 0.8 × the published value, z and psi at most 1.0 ×, the upper end of the 95 % interval counted; no run diverged; Fz within its 50 N limit. Published: scenario 1 from the published curves, 2 and 3 from the paper preset's re-simulation (seeds 100..199). ✗ marks an axis whose interval reaches past the target.\n\n";
        d += &target_table(cells, scenarios, floor);
        d += "\n";
    }
    for &s in scenarios {
        for cond in ["nominal", "pose_only", "mismatch"] {
            if let Some(c) = conditions.iter().find(|c| c.name == cond) {
                d += &format!("\n## {} — {} ({})\n\n", s.name(), c.name, c.severity);
                let f = (s == Scenario::Setpoint).then_some(floor);
                d += &condition_table(cells, s, cond, f);
                d += "\n";
            }
        }
    }
    d += "\n## Best HSMC against the best baseline, per condition\n\n";
    d += &hsmc_vs_baselines(cells, scenarios, &names);
    d += "\n";
    if names.contains(&"nominal") {
        for &s in scenarios {
            d += &format!("\n## Shape of the response, {} (nominal)\n\n", s.name());
            d += &shape_table(cells, s);
            d += "\n";
        }
    }
    for &s in scenarios {
        d += &format!(
            "\n## Every condition, {}: rank · mean position RMSE (m) (share diverged)\n\n",
            s.name()
        );
        d += &conditions_matrix(cells, s, &names);
        d += "\n";
    }
    d += "\n## Conditions\n\n| condition | severity |\n|---|---|";
    for c in conditions {
        d += &format!("\n| {} | {} |", c.name, c.severity);
    }
    d + "\n"
}

#[cfg(test)]
mod tests {
    use super::super::stats::Estimate;
    use super::*;

    fn cell(condition: &str, controller: &str, rank: usize, rmse: (f64, f64)) -> Cell {
        let zero = Estimate {
            mean: 0.0,
            lo: 0.0,
            hi: 0.0,
        };
        let position_rmse = Estimate {
            mean: (rmse.0 + rmse.1) / 2.0,
            lo: rmse.0,
            hi: rmse.1,
        };
        Cell {
            scenario: "setpoint".into(),
            condition: condition.into(),
            controller: controller.into(),
            gains: Gains::Paper,
            runs: 10,
            diverged: 0,
            divergence: zero,
            position_rmse,
            rmse: [position_rmse; 4],
            overshoot: None,
            amplitude: [1.0; 2],
            fz_variation: 0.0,
            fz_max: 20.0,
            limit_share: 0.0,
            rank,
            not_applicable: None,
        }
    }

    /// Every column the page shows is a number (or null: no overshoot) of
    /// the cell's JSON, at the path the column names.
    #[test]
    fn every_cell_column_is_a_number_of_the_json() {
        let mut c = cell("nominal", "ahsmc", 2, (1.0, 2.0));
        c.overshoot = Some(4.5);
        c.rmse[3].mean = 0.25;
        let json = serde_json::to_value(&c).unwrap();
        let mut seen = Vec::new();
        for col in super::super::CELL_COLUMNS {
            let mut v = &json;
            for part in col.path.split('.') {
                v = match part.parse::<usize>() {
                    Ok(i) => &v[i],
                    Err(_) => &v[part],
                };
            }
            seen.push(v.as_f64().unwrap_or_else(|| panic!("{}: {v}", col.path)));
        }
        assert_eq!(
            seen,
            [2.0, 10.0, 0.0, 1.5, 1.0, 2.0, 1.5, 1.5, 1.5, 0.25, 4.5, 0.0]
        );
    }

    /// Ahead where the best HSMC's interval lies below the best baseline's,
    /// tied where they overlap, behind where it lies above.
    #[test]
    fn hsmc_against_the_baselines_counts_ahead_tied_and_behind() {
        let cells = [
            cell("a", "ahsmc", 1, (1.0, 2.0)),
            cell("a", "pid", 2, (3.0, 4.0)),
            cell("b", "pid", 1, (2.0, 4.0)),
            cell("b", "ihsmc", 1, (1.0, 3.0)),
            cell("c", "sosmc", 1, (1.0, 2.0)),
            cell("c", "chsmc", 2, (5.0, 6.0)),
            cell("d", "chsmc", 1, (1.0, 2.0)),
            cell("d", "ahsmc", 1, (1.5, 2.5)),
        ];
        let table = hsmc_vs_baselines(&cells, &[Scenario::Setpoint], &["a", "b", "c", "d"]);
        let row = table.lines().nth(2).unwrap();
        // d has no baseline: not counted.
        assert_eq!(row, "| setpoint | paper | 1 | 1 | 1 | c |");
        let tuned = table.lines().nth(3).unwrap();
        assert_eq!(tuned, "| setpoint | tuned | 0 | 0 | 0 |  |");
        // An HSMC that could not run (rank 0) is not the best HSMC.
        let mut na = cell("e", "ahsmc", 0, (f64::NAN, f64::NAN));
        na.not_applicable = Some("pose-only".into());
        let with_na = [cell("e", "pid", 1, (1.0, 2.0)), na];
        let table = hsmc_vs_baselines(&with_na, &[Scenario::Setpoint], &["e"]);
        assert_eq!(
            table.lines().nth(2).unwrap(),
            "| setpoint | paper | 0 | 0 | 0 |  |"
        );
    }

    /// A cell that could not run reads n/a, the others rank · RMSE (divergence).
    #[test]
    fn conditions_matrix_marks_cells_that_could_not_run() {
        let mut na = cell("pose_only", "ahsmc", 0, (f64::NAN, f64::NAN));
        na.not_applicable = Some("pose-only".into());
        let cells = [cell("nominal", "ahsmc", 1, (1.0, 2.0)), na];
        let m = conditions_matrix(&cells, Scenario::Setpoint, &["nominal", "pose_only"]);
        assert_eq!(
            m.lines().nth(2).unwrap(),
            "| AHSMC-EKF (paper) | 1 · 1.500 (0 %) | n/a |"
        );
    }
}
