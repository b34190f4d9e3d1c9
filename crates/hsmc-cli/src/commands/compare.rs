//! `hsmc compare`.

use super::*;
use crate::args::*;

pub(crate) fn cmd_compare(a: &CompareArgs) -> Result<u8> {
    let (cfg, reference, perturb) = load_common(&a.common, None)?;
    if perturb.is_some() {
        return Err(usage(
            "--fault mismatch: its plant differs per seed; fly it with `hsmc run` or `hsmc montecarlo`",
        ));
    }
    hsmc_sim::runner::check_logged(&cfg, &reference).map_err(usage)?;
    let mut set = output_set(a.common.config.as_deref(), &cfg, &[]);
    let files = |d: &Path, kind: ControllerKind| {
        let stem = format!("{}_{}", reference.name(), kind.name());
        (
            d.join(format!("{stem}.csv")),
            d.join(format!("{stem}.json")),
        )
    };
    let kinds = a.common.preset.controllers(cfg.vehicle.airframe);
    if let Some(d) = &a.out_dir {
        own_out_dir(&mut set, d)?;
        for &kind in &kinds {
            let (csv, json) = files(d, kind);
            declare(&mut set, &[("--out-dir", &csv), ("--out-dir", &json)])?;
        }
    }
    out!(
        "Scenario {} ({} s, seed {}, preset {}; {}), {} controllers:\n",
        reference.name(),
        hsmc_sim::runner::duration_of(&cfg, &reference),
        a.common.seed,
        a.common.preset,
        cfg.world(),
        if kinds.len() == ControllerKind::ALL.len() {
            "all"
        } else if a.common.preset == Preset::Paper {
            "the paper's"
        } else {
            "the paper vehicle's"
        }
    );
    out!("{TABLE_HEAD}");
    let mut code = 0;
    for &kind in &kinds {
        let r = run(&cfg, &reference, kind, a.common.seed).map_err(usage)?;
        if let Some(d) = &a.out_dir {
            let (csv, json) = files(d, kind);
            stage_run(&mut set, &r, Some(&csv), Some(&json))?;
        }
        out!("{}", table_row(&r));
        code = code.max(report_divergence(&r));
    }
    set.commit().map_err(set_error)?;
    if let Some(row) = hsmc_studies::floor::floor_row(&cfg, &reference) {
        out!("{row}");
    }
    Ok(code)
}
