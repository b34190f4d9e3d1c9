//! `hsmc run`.

use super::*;
use crate::args::*;
use hsmc_sim::output::read_noise_csv;
use hsmc_sim::runner::{run_spec, spec_for};

pub(crate) fn cmd_run(a: &RunArgs) -> Result<u8> {
    let cfg = load_config(a.common.preset, a.common.config.as_deref())?;
    let reference = reference_for(a.common.scenario, &cfg)?;
    let noise = match &a.noise_file {
        Some(f) => Some(
            read_noise_csv(f).map_err(|e| usage(format!("--noise-file {}: {e}", f.display())))?,
        ),
        None => None,
    };
    let r = match (&a.perturb, &noise) {
        (None, Some(n)) => {
            let resolved = cfg.resolve(a.controller, reference.name()).map_err(usage)?;
            run_spec(
                &spec_for(&resolved, &reference, a.controller)
                    .seed(0)
                    .noise_replay(Some(n)),
            )
        }
        (None, None) => run(&cfg, &reference, a.controller, a.common.seed).map_err(usage)?,
        (Some(p), _) => {
            let resolved = cfg.resolve(a.controller, reference.name()).map_err(usage)?;
            let plant = p.plant(&resolved.vehicle, a.common.seed);
            run_spec(
                &spec_for(&resolved, &reference, a.controller)
                    .seed(a.common.seed)
                    .plant(Some(plant)),
            )
        }
    };
    write_outputs(&r, a.out.as_deref(), a.metrics.as_deref())?;
    out!("{TABLE_HEAD}\n{}", table_row(&r));
    Ok(report_divergence(&r))
}
