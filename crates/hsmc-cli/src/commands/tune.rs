//! `hsmc tune`.

use super::*;
use crate::args::*;
use hsmc_report::convergence::write_convergence;
use hsmc_studies::tune::{self, TuneRequest};

pub(crate) fn cmd_tune(a: &TuneArgs) -> Result<u8> {
    check_runs_jobs(1, 1, a.jobs)?;
    if a.budget < 10 || a.budget > 100_000 {
        return Err(usage(format!(
            "--budget must be in 10..=100000 (got {})",
            a.budget
        )));
    }
    let figure = a.out.as_ref().map(|p| p.with_extension("png"));
    // Every evaluation's cost, for `hsmc report --from`.
    let history_csv = a
        .out
        .as_ref()
        .map(|p| p.with_extension(hsmc_report::page::from_dir::CONVERGENCE_EXT));
    let base = load_plant(
        a.preset,
        a.airframe,
        a.gains,
        a.plant,
        None,
        a.config.as_deref(),
    )?;
    let mut set = output_set(a.config.as_deref(), &base, &[]);
    if let (Some(out), Some(fig)) = (&a.out, &figure) {
        // Checked before a long search (an existing file is left as it is
        // until the new one replaces it).
        declare(&mut set, &[("--out", out), ("--out (figure)", fig)])?;
    }
    if let Some(h) = &history_csv {
        declare(&mut set, &[("--out (convergence)", h)])?;
    }
    let seeds: Vec<u64> = (a.seeds.0..=a.seeds.1).collect();
    let scenarios = &a.scenarios.0;
    let (bar, pool) = progress_and_pool(a.budget as u64, a.jobs)?;
    let start = std::time::Instant::now();
    let req = TuneRequest {
        base: &base,
        kind: a.controller,
        scenarios,
        seeds: &seeds,
        objective: a.objective,
        budget: a.budget,
        seed: a.seed,
    };
    let r = pool
        .install(|| {
            tune::tune(&req, &|n, cost| {
                bar.set_position(n as u64);
                bar.set_message(format!("cost {cost:.4}"));
            })
        })
        .map_err(usage)?;
    bar.finish_and_clear();
    let secs = start.elapsed().as_secs_f64();
    let names: Vec<&str> = scenarios.iter().map(|s| s.name()).collect();
    let mut vehicle = String::new();
    if let Some(af) = a.airframe {
        vehicle.push_str(&format!(" --airframe {}", af.name()));
    }
    if let Some(p) = a.plant {
        vehicle.push_str(&format!(" --plant {}", p.name()));
    }
    if let Some(c) = &a.config {
        vehicle.push_str(&format!(" --config {}", c.display()));
    }
    let command = tune::text::tune_command(
        a.controller,
        scenarios,
        a.objective,
        a.budget,
        (a.seeds.0, a.seeds.1),
        a.seed,
        &a.preset.to_string(),
        &vehicle,
    );
    let summary = tune::text::summary;
    out!(
        "{} tuned with CMA-ES: {} evaluations of {} runs ({} × seeds {}..{}), {:.1} s\n",
        a.controller.label(),
        r.history.len(),
        r.before.runs,
        names.join(", "),
        a.seeds.0,
        a.seeds.1,
        secs
    );
    out!("| gain | paper | tuned | search range |\n|---|---|---|---|");
    for (g, v) in r.space.iter().zip(&r.best) {
        use hsmc_sim::error::{fixed, short_number};
        out!(
            "| {} | {} | {} | {} .. {} |",
            g.label(),
            short_number(g.initial),
            fixed(*v, 6),
            fixed(g.lower(), 4),
            fixed(g.upper(), 4)
        );
    }
    out!(
        "\n{}\n{}",
        summary("before", &r.before),
        summary("after", &r.after)
    );
    if let (Some(out), Some(fig)) = (&a.out, &figure) {
        let text = tune::text::tuned_toml(&base, a.controller, &a.preset.to_string(), &command, &r)
            .context("cannot write the tuned gains as TOML")?;
        set.write(out, |w| w.write_all(text.as_bytes()))
            .map_err(set_error)?;
        let title = format!(
            "{} tuning, {} objective",
            a.controller.label(),
            a.objective.name()
        );
        set.write_path(fig, |p| write_convergence(p, &title, &r.history))
            .map_err(set_error)?;
        if let Some(h) = &history_csv {
            set.write(h, |w| {
                w.write_all(tune::text::convergence_csv(&r.history).as_bytes())
            })
            .map_err(set_error)?;
        }
        set.commit().map_err(set_error)?;
        out!("\nwrote {} and {}", out.display(), fig.display());
    }
    Ok(0)
}
