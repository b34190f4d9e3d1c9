//! `hsmc config`.

use super::*;
use crate::args::*;

pub(crate) fn cmd_config(a: &ConfigArgs) -> Result<u8> {
    let cfg = load_config(a.preset, a.config.as_deref())?;
    let names: Vec<&str> = a.fault.iter().map(String::as_str).collect();
    let (cfg, perturb) =
        hsmc_studies::suite::with_rows(&cfg, &names).map_err(|e| usage(format!("--fault: {e}")))?;
    if let Some(p) = perturb {
        // The one setting of a row that is not a key: stated, not dropped.
        err!(
            "note: --fault mismatch also perturbs the plant per seed: add --perturb {} to `hsmc run`",
            p.spec()
        );
    }
    if a.print {
        out!("{}", cfg.to_toml().trim_end());
    } else {
        out!("configuration is valid; use --print to show it");
    }
    Ok(0)
}
