//! `hsmc run`.

use super::*;
use crate::args::*;
use hsmc_sim::config::check_steps;
use hsmc_sim::output::read_noise_csv;
use hsmc_sim::output::{csv_header_for, csv_line};
use hsmc_sim::runner::{duration_field, run_spec, spec_for, Log};

pub(crate) fn cmd_run(a: &RunArgs) -> Result<u8> {
    let (cfg, reference, perturb) = load_common(&a.common, a.perturb)?;
    let mut extra: Vec<(&str, &Path)> = Vec::new();
    if let Some(n) = &a.noise_file {
        extra.push(("--noise-file", n));
    }
    let mut set = output_set(a.common.config.as_deref(), &cfg, &extra);
    let mut outputs: Vec<(&str, &Path)> = Vec::new();
    if let Some(o) = &a.out {
        outputs.push(("--out", o));
    }
    if let Some(m) = &a.metrics {
        outputs.push(("--metrics", m));
    }
    declare(&mut set, &outputs)?;
    let resolved = cfg.resolve(a.controller, reference.name()).map_err(usage)?;
    let ts = resolved.simulation.ts;
    let noise = match &a.noise_file {
        Some(f) => Some(
            read_noise_csv(f, ts)
                .map_err(|e| usage(format!("--noise-file {}: {e}", f.display())))?,
        ),
        None => None,
    };
    // A replayed run takes no seed of its own (0, as `hsmc reproduce`);
    // --perturb and --noise-file exclude each other.
    let seed = if noise.is_some() { 0 } else { a.common.seed };
    let plant = perturb.map(|p| p.plant(&resolved.plant_vehicle(), seed));
    let spec = spec_for(&resolved, &reference, a.controller)
        .seed(seed)
        .plant(plant)
        .noise_replay(noise.as_deref());
    check_steps(&duration_field(&reference), spec.duration, &resolved).map_err(usage)?;
    // The log streams to --out (through a temporary file renamed when the
    // run ends): memory does not grow with the duration.
    let r = match &a.out {
        None => run_spec(&spec, Log::Stream(&mut |_| {})),
        Some(path) => {
            let mut result = None;
            set.write(path, |w| {
                let plant = hsmc_sim::sim::log_columns(resolved.plant.model);
                writeln!(w, "{}", csv_header_for(plant).join(","))?;
                let mut line = String::with_capacity(1024);
                let mut failed: Option<std::io::Error> = None;
                let r = run_spec(
                    &spec,
                    Log::Stream(&mut |row| {
                        if failed.is_none() {
                            csv_line(row, &mut line);
                            if let Err(e) = writeln!(w, "{line}") {
                                failed = Some(e);
                            }
                        }
                    }),
                );
                result = Some(r);
                failed.map_or(Ok(()), Err)
            })
            .map_err(set_error)?;
            result.expect("the run happened inside the write")
        }
    };
    stage_run(&mut set, &r, None, a.metrics.as_deref())?;
    set.commit().map_err(set_error)?;
    out!(
        "Scenario {} ({} s, seed {}, preset {}; {}):\n",
        reference.name(),
        spec.duration,
        a.common.seed,
        a.common.preset,
        r.world
    );
    out!("{TABLE_HEAD}\n{}", table_row(&r));
    if let Some(row) = hsmc_studies::floor::floor_row(&cfg, &reference) {
        out!("{row}");
    }
    Ok(report_divergence(&r))
}
