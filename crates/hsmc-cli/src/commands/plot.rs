//! `hsmc plot`.

use super::*;
use crate::args::*;

pub(crate) fn cmd_plot(a: &PlotArgs) -> Result<u8> {
    let cfg = load_config(a.preset, a.config.as_deref())?;
    let runs = run_all(&cfg, a.scenario, &[a.seed])?;
    std::fs::create_dir_all(&a.out_dir)
        .with_context(|| format!("cannot create --out-dir {}", a.out_dir.display()))?;
    let dir = reference_dir(a.reference_dir.as_deref())?;
    if dir.is_none() {
        out!("{NO_PUBLISHED_CURVES}; figures without them");
    }
    let n = write_figures(
        &a.out_dir,
        a.scenario,
        a.preset.name(),
        &runs,
        dir.as_deref(),
        a.format,
    )?;
    out!("wrote {n} figures to {}", a.out_dir.display());
    Ok(runs
        .iter()
        .map(|(_, r)| report_divergence(&r[0]))
        .max()
        .unwrap_or(0))
}
