//! `hsmc bench`.

use super::*;
use crate::args::*;

pub(crate) fn cmd_bench(a: &BenchArgs) -> Result<u8> {
    let r = hsmc_studies::bench::run_all();
    if a.json {
        out!("{}", serde_json::to_string_pretty(&r)?);
        return Ok(0);
    }
    out!("| measurement | value |\n|---|---|");
    for (k, v) in &r.ns_per_control_step {
        out!("| control step {k} | {v:.0} ns |");
    }
    out!(
        "| plant period (RK4, sub-steps) | {:.0} ns |",
        r.ns_per_plant_period
    );
    for (k, v) in &r.ms_per_scenario {
        let base = r
            .ms_per_scenario_baseline
            .get(k)
            .copied()
            .unwrap_or(f64::NAN);
        out!("| scenario {k} (AHSMC, logged) | {v:.2} ms (baseline SSE2 loop {base:.2} ms) |");
    }
    out!(
        "| Monte Carlo scenario 3, {} threads, {} lanes | {:.0} runs/s (one run at a time {:.0} runs/s, x{:.2}) |",
        r.threads,
        r.montecarlo_lanes,
        r.runs_per_second_montecarlo,
        r.runs_per_second_montecarlo_scalar,
        r.runs_per_second_montecarlo / r.runs_per_second_montecarlo_scalar
    );
    Ok(0)
}
