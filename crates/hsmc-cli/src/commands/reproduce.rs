//! `hsmc reproduce`.

use super::*;
use crate::args::*;
use crate::exit::EXIT_DEVIATES;
use hsmc_report::{noise_recovery, reproduce};
use hsmc_sim::output::write_noise_csv;

pub(crate) fn cmd_reproduce(a: &ReproduceArgs) -> Result<u8> {
    let cfg = load_config(Preset::Paper, a.config.as_deref())?;
    let dir = reference_dir(a.reference_dir.as_deref())?;
    let runs = run_all(&cfg, a.scenario, &reproduce::SPREAD_SEEDS)?;
    let mut code = 0;
    for (_, rs) in &runs {
        code = code.max(report_divergence(&rs[0]));
    }
    if let Some(d) = &a.out_dir {
        std::fs::create_dir_all(d)
            .with_context(|| format!("cannot create --out-dir {}", d.display()))?;
        for (k, rs) in &runs {
            write_outputs(
                &rs[0],
                Some(&d.join(format!("{}_{}.csv", a.scenario.name(), k.name()))),
                None,
            )?;
        }
    }
    let Some(dir) = dir else {
        out!("{NO_PUBLISHED_CURVES}; runs done, nothing compared");
        return Ok(code);
    };
    let devs = reproduce::compare(&dir, a.scenario.name(), &runs).map_err(usage)?;
    if devs.is_empty() && a.reference_dir.is_some() {
        return Err(usage(format!(
            "--reference-dir {}: no published curves for scenario {} (files {}_<signal>uav.csv)",
            dir.display(),
            a.scenario.name(),
            a.scenario.name()
        )));
    }
    if devs.is_empty() {
        out!(
            "no published curves for scenario {} in {}",
            a.scenario.name(),
            dir.display()
        );
        return Ok(code);
    }
    out!(
        "Paper preset vs published curves ({}), scenario {}; tolerance = {} x noise spread (seeds {:?}) + floor:\n",
        dir.display(),
        a.scenario.name(),
        reproduce::NOISE_FACTOR,
        reproduce::SPREAD_SEEDS
    );
    out!("{}", reproduce::table(&devs).trim_end());
    if let Some(d) = &a.out_dir {
        write_json(
            &d.join(format!("{}_deviations.json", a.scenario.name())),
            &devs,
        )?;
    }
    replayed_comparison(&cfg, &dir, a)?;
    let bad = devs.iter().filter(|d| !d.pass).count();
    if bad > 0 {
        err!(
            "error: {bad} of {} curves deviate from the published ones beyond their tolerance",
            devs.len()
        );
        code = code.max(EXIT_DEVIATES);
    }
    Ok(code)
}

/// The same comparison with the published runs' own noise, recovered from
/// their HSMC curves: what is left is the model, not the noise.
fn replayed_comparison(cfg: &Config, dir: &Path, a: &ReproduceArgs) -> Result<()> {
    let src = ReferenceSource::Scenario(a.scenario);
    let Some((noise, runs)) = noise_recovery::replayed_runs(dir, &src, cfg).map_err(usage)? else {
        out!("\n(no HSMC position and estimated-position curves: the published noise cannot be recovered)");
        return Ok(());
    };
    let devs = reproduce::compare(dir, a.scenario.name(), &runs).map_err(usage)?;
    out!(
        "\nWith the published noise recovered from the {} curves ({} samples; its re-simulated position estimation errors within {:.1e} m RMS of the published ones); not part of the exit code:\n",
        noise_recovery::SOURCES
            .iter()
            .map(|k| k.label())
            .collect::<Vec<_>>()
            .join(", "),
        noise.samples.len(),
        noise.residual
    );
    out!("{}", reproduce::replay_table(&devs).trim_end());
    if let Some(d) = &a.out_dir {
        write_json(
            &d.join(format!("{}_deviations_replayed.json", a.scenario.name())),
            &devs,
        )?;
        write_noise_csv(
            &d.join(format!("{}_published_noise.csv", a.scenario.name())),
            cfg.simulation.ts,
            &noise.samples,
        )?;
    }
    Ok(())
}
