//! `hsmc report`.

use super::*;
use crate::args::*;

pub(crate) fn cmd_report(a: &ReportArgs) -> Result<u8> {
    let dir = reference_dir(a.reference_dir.as_deref())?;
    if dir.is_none() {
        out!("{NO_PUBLISHED_CURVES}; report without them");
    }
    for d in a.from.iter().chain(&a.include) {
        if !d.is_dir() {
            return Err(usage(format!(
                "--from/--include {}: not a folder",
                d.display()
            )));
        }
    }
    let mut set = OutputSet::new();
    for d in &a.from {
        set.input("--from", d);
    }
    for d in &a.include {
        set.input("--include", d);
    }
    if let Some(d) = &dir {
        set.input("--reference-dir", d);
    }
    own_out_dir(&mut set, &a.out_dir)?;
    if !a.from.is_empty() {
        let path = a.out_dir.join("report.html");
        declare(&mut set, &[("--out-dir", &path)])?;
        let page = hsmc_report::report::page_from_dirs(&a.from, dir.as_deref())
            .map_err(|e| usage(format!("--from {e}")))?;
        let html = page.render();
        set.write(&path, |w| w.write_all(html.as_bytes()))
            .map_err(set_error)?;
        set.commit().map_err(set_error)?;
        out!("wrote {} ({} kB)", path.display(), html.len() / 1000);
        return Ok(0);
    }
    for f in ["report.html", "ablation.md"] {
        declare(&mut set, &[("--out-dir", &a.out_dir.join(f))])?;
    }
    let path =
        hsmc_report::report::write_report(&mut set, &a.out_dir, dir.as_deref(), a.seed, &a.include)
            .map_err(|e| match e {
                hsmc_report::ReportError::Output(e) => set_error(e),
                e @ hsmc_report::ReportError::Input { .. } => usage(format!("--include {e}")),
                e => anyhow::anyhow!(e),
            })?;
    set.commit().map_err(set_error)?;
    out!("wrote {}", path.display());
    Ok(0)
}
