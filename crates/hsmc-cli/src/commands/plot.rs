//! `hsmc plot`.

use super::*;
use crate::args::*;
use hsmc_report::plot::scenario_figure_files;

pub(crate) fn cmd_plot(a: &PlotArgs) -> Result<u8> {
    let cfg = load_config(a.preset, a.config.as_deref())?;
    let reference = hsmc_sim::arguments::setup(
        &cfg,
        hsmc_sim::arguments::PlantChoice::default(),
        &[],
        Some(a.scenario),
        None,
        None,
    )
    .map_err(|e| usage(format!("--scenario custom: {e}")))?
    .reference
    .expect("a scenario was named");
    let name = reference.name();
    let mut set = output_set(a.config.as_deref(), &cfg, &[]);
    if let Some(d) = &a.reference_dir {
        set.input("--reference-dir", d);
    }
    own_out_dir(&mut set, &a.out_dir)?;
    for f in scenario_figure_files("", name, a.format) {
        declare(&mut set, &[("--out-dir", &a.out_dir.join(f))])?;
    }
    let dir = reference_dir(a.reference_dir.as_deref())?;
    if let (Some(flag), Some(d)) = (&a.reference_dir, &dir) {
        // As `reproduce`: a folder given that holds none of the curves.
        if !hsmc_report::published::has_curves(d, name) {
            return Err(usage(format!(
                "--reference-dir {}: no published curves for scenario {} (files {}_<signal>uav.csv)",
                flag.display(),
                name,
                name
            )));
        }
    }
    // As `compare`: the paper preset flies the paper's five.
    let kinds = a.preset.controllers(cfg.vehicle.airframe);
    let runs = run_all(&cfg, kinds.into_iter(), &reference, &[a.seed])?;
    if dir.is_none() {
        out!("{NO_PUBLISHED_CURVES}; figures without them");
    }
    let n = write_figures(
        &mut set,
        &a.out_dir,
        name,
        a.preset.name(),
        &runs,
        dir.as_deref(),
        a.format,
    )?;
    set.commit().map_err(set_error)?;
    out!("wrote {n} figures to {}", a.out_dir.display());
    Ok(runs
        .iter()
        .map(|(_, r)| report_divergence(&r[0]))
        .max()
        .unwrap_or(0))
}
