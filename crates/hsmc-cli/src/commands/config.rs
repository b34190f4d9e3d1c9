//! `hsmc config`.

use super::*;
use crate::args::*;

pub(crate) fn cmd_config(a: &ConfigArgs) -> Result<u8> {
    let cfg = load_config(a.preset, a.config.as_deref())?;
    if a.print {
        out!("{}", cfg.to_toml().trim_end());
    } else {
        out!("configuration is valid; use --print to show it");
    }
    Ok(0)
}
