//! `hsmc report`.

use super::*;
use crate::args::*;

pub(crate) fn cmd_report(a: &ReportArgs) -> Result<u8> {
    let dir = reference_dir(a.reference_dir.as_deref())?;
    if dir.is_none() {
        out!("{NO_PUBLISHED_CURVES}; report without them");
    }
    std::fs::create_dir_all(&a.out_dir)
        .with_context(|| format!("cannot create --out-dir {}", a.out_dir.display()))?;
    let mut set = OutputSet::new();
    for f in ["report.html", "ablation.md"] {
        declare(&mut set, &[("--out-dir", &a.out_dir.join(f))])?;
    }
    let path = hsmc_report::report::write_report(&mut set, &a.out_dir, dir.as_deref(), a.seed)
        .map_err(|e| match e {
            hsmc_report::ReportError::Output(e) => set_error(e),
            e => anyhow::anyhow!(e),
        })?;
    set.commit().map_err(set_error)?;
    out!("wrote {}", path.display());
    Ok(0)
}
