//! The markdown comparison table `hsmc run` and `hsmc compare` print.

use crate::runner::RunResult;

fn fmt_opt(v: Option<f64>, digits: usize) -> String {
    v.map_or("-".into(), |v| format!("{v:.digits$}"))
}

/// Header of the comparison table, one row per run ([`table_row`]).
pub const TABLE_HEAD: &str = "| controller | RMSE x (m) | RMSE y (m) | RMSE z (m) | RMSE psi (rad) | max final error (m) | overshoot z (%) | settling z (s) | ∫Fz² (N²s) | status |\n|---|---|---|---|---|---|---|---|---|---|";

/// One markdown row of the comparison table.
pub fn table_row(r: &RunResult) -> String {
    let status = match &r.divergence {
        None => "ok",
        Some(d) if matches!(d.kind, crate::sim::DivergenceKind::Lost { .. }) => "lost",
        Some(_) => "diverged",
    };
    match &r.metrics {
        None => format!(
            "| {} | - | - | - | - | - | - | - | - | {status} |",
            r.controller.label()
        ),
        Some(m) => {
            let fin =
                m.x.final_error
                    .abs()
                    .max(m.y.final_error.abs())
                    .max(m.z.final_error.abs());
            format!(
                "| {} | {:.4} | {:.4} | {:.4} | {:.4} | {:.4} | {} | {} | {:.0} | {status} |",
                r.controller.label(),
                m.x.rmse,
                m.y.rmse,
                m.z.rmse,
                m.psi.rmse,
                fin,
                fmt_opt(m.z.overshoot, 2),
                fmt_opt(m.z.settling_time, 2),
                m.control_effort.fz
            )
        }
    }
}
