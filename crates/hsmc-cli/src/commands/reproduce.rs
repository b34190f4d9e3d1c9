//! `hsmc reproduce`.

use super::*;
use crate::args::*;
use crate::exit::EXIT_DEVIATES;
use hsmc_report::{noise_recovery, reproduce};
use hsmc_sim::output::noise::write_noise_csv_to;

pub(crate) fn cmd_reproduce(a: &ReproduceArgs) -> Result<u8> {
    if !a.scenario.in_paper() {
        return Err(usage(format!(
            "--scenario {}: the paper has no published curves of it (setpoint, trajectory or square)",
            a.scenario.name()
        )));
    }
    let cfg = load_config(Preset::Paper, a.config.as_deref())?;
    let dir = reference_dir(a.reference_dir.as_deref())?;
    let mut set = output_set(a.config.as_deref(), &cfg, &[]);
    if let Some(d) = &dir {
        set.input("--reference-dir", d);
    }
    let name = a.scenario.name();
    if let Some(d) = &a.out_dir {
        own_out_dir(&mut set, d)?;
        let mut files: Vec<String> = ControllerKind::paper()
            .map(|k| format!("{name}_{}.csv", k.name()))
            .collect();
        for f in [
            "deviations.json",
            "deviations_replayed.json",
            "published_noise.csv",
        ] {
            files.push(format!("{name}_{f}"));
        }
        for f in files {
            declare(&mut set, &[("--out-dir", &d.join(f))])?;
        }
    }
    let runs = run_all(
        &cfg,
        ControllerKind::paper(),
        &ReferenceSource::Scenario(a.scenario),
        &reproduce::SPREAD_SEEDS,
    )?;
    let mut code = 0;
    for (_, rs) in &runs {
        code = code.max(report_divergence(&rs[0]));
    }
    if let Some(d) = &a.out_dir {
        for (k, rs) in &runs {
            let csv = d.join(format!("{name}_{}.csv", k.name()));
            stage_run(&mut set, &rs[0], Some(&csv), None)?;
        }
    }
    let Some(dir) = dir else {
        set.commit().map_err(set_error)?;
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
        set.commit().map_err(set_error)?;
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
        stage_json_pretty(&mut set, &d.join(format!("{name}_deviations.json")), &devs)?;
    }
    replayed_comparison(&mut set, &cfg, &dir, a)?;
    set.commit().map_err(set_error)?;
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
fn replayed_comparison(
    set: &mut OutputSet,
    cfg: &Config,
    dir: &Path,
    a: &ReproduceArgs,
) -> Result<()> {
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
        let name = a.scenario.name();
        stage_json_pretty(
            set,
            &d.join(format!("{name}_deviations_replayed.json")),
            &devs,
        )?;
        set.write(&d.join(format!("{name}_published_noise.csv")), |w| {
            write_noise_csv_to(w, cfg.simulation.ts, &noise.samples)
        })
        .map_err(set_error)?;
    }
    Ok(())
}
