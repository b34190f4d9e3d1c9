//! The two ways to fly one run: [`run`] from a configuration (resolved
//! and checked here) and [`run_spec`] from a [`RunSpec`], with the log kept
//! or streamed ([`Log`]); both compute the metrics. Batches go through
//! [`crate::batch`].

use crate::config::{Config, ConfigError};
use crate::metrics::{self, Metrics};
use crate::sim::{simulate, Divergence, LogRow, RunSpec};
use crate::user_reference::ReferenceSource;
use hsmc_core::controllers::ControllerKind;

/// A finished (or stopped) run.
pub struct RunResult {
    pub controller: ControllerKind,
    pub reference: String,
    pub seed: u64,
    pub duration: f64,
    pub rows: Vec<LogRow>,
    pub divergence: Option<Divergence>,
    pub metrics: Option<Metrics>,
    /// The airframe, plant, sensors, estimator and gains it flew.
    pub world: crate::config::World,
}

/// Simulated duration for a reference under a configuration.
pub fn duration_of(cfg: &Config, reference: &ReferenceSource) -> f64 {
    match reference {
        ReferenceSource::Scenario(s) => cfg.simulation.durations.of(*s),
        ReferenceSource::Custom(w) => {
            if cfg.custom_reference.duration > 0.0 {
                cfg.custom_reference.duration
            } else {
                w.end_time() + 10.0
            }
        }
    }
}

/// Runs `kind` on `reference` with `seed`, after resolving the
/// configuration's per-scenario and per-controller settings.
pub fn run(
    cfg: &Config,
    reference: &ReferenceSource,
    kind: ControllerKind,
    seed: u64,
) -> Result<RunResult, ConfigError> {
    let resolved = cfg.resolve(kind, reference.name())?;
    check_logged(&resolved, reference)?;
    Ok(run_spec(
        &spec_for(&resolved, reference, kind).seed(seed),
        Log::Keep,
    ))
}

/// `cfg` with `reference` flown for `duration` seconds (the field of
/// [`duration_field`]), checked as the configuration's own value is.
pub fn with_duration(
    mut cfg: Config,
    reference: &ReferenceSource,
    duration: f64,
) -> Result<Config, ConfigError> {
    let field = duration_field(reference);
    if !(duration.is_finite() && duration > 0.0) {
        return Err(crate::config::invalid(
            &field,
            format!("must be > 0 and finite (got {duration})"),
        ));
    }
    match reference {
        ReferenceSource::Scenario(s) => *cfg.simulation.durations.of_mut(*s) = duration,
        ReferenceSource::Custom(_) => cfg.custom_reference.duration = duration,
    }
    crate::config::check_steps(&field, duration, &cfg)?;
    Ok(cfg)
}

/// The configuration field that sets a reference's duration.
pub fn duration_field(reference: &ReferenceSource) -> String {
    match reference {
        ReferenceSource::Scenario(s) => {
            format!("simulation.durations.{}", crate::config::Durations::key(*s))
        }
        ReferenceSource::Custom(_) => "custom_reference.duration".into(),
    }
}

/// The run of `reference` under `cfg` fits the caps of a run whose log is
/// kept in memory ([`MAX_LOGGED_STEPS`]) and of any run ([`crate::config::MAX_STEPS`]).
pub fn check_logged(cfg: &Config, reference: &ReferenceSource) -> Result<(), ConfigError> {
    let (duration, ts) = (duration_of(cfg, reference), cfg.simulation.ts);
    crate::config::check_steps(&duration_field(reference), duration, cfg)?;
    let steps = duration / ts;
    if steps > MAX_LOGGED_STEPS {
        return Err(crate::config::invalid(
            &duration_field(reference),
            format!(
                "{:.3e} steps: a run kept in memory (compare, plot, reproduce, report) is capped at {MAX_LOGGED_STEPS:e} steps; `hsmc run` and `hsmc montecarlo` stream and take up to {:e}",
                steps,
                crate::config::MAX_STEPS
            ),
        ));
    }
    Ok(())
}

/// Most steps of a run whose log is kept in memory ([`run`]): 1e6 rows of
/// about 700 bytes, 0.7 GB.
pub const MAX_LOGGED_STEPS: f64 = 1e6;

/// The spec of a run of `kind` on `reference` for the reference's duration
/// under `cfg` (already resolved); set the rest with [`RunSpec`]'s setters.
pub fn spec_for<'a>(
    cfg: &'a Config,
    reference: &'a ReferenceSource,
    kind: ControllerKind,
) -> RunSpec<'a, ReferenceSource> {
    RunSpec::new(cfg, kind, reference, duration_of(cfg, reference))
}

/// Where the rows of a run go.
pub enum Log<'s> {
    /// Kept in the result's `rows`: a run of at most [`MAX_LOGGED_STEPS`]
    /// ([`check_logged`]).
    Keep,
    /// Handed to the sink as they are simulated, so memory does not depend
    /// on the run's length (`hsmc run`); the result's `rows` stays empty.
    Stream(&'s mut dyn FnMut(&LogRow)),
}

/// Simulates `spec` and computes its metrics, the rows kept or streamed
/// (`log`). `spec.config` must be resolved ([`Config::resolve`]). Both
/// logs give the same metrics (tested).
pub fn run_spec(spec: &RunSpec<'_, ReferenceSource>, log: Log<'_>) -> RunResult {
    let ts = spec.config.simulation.ts;
    let (rows, res, metrics) = match log {
        Log::Keep => {
            let steps = (spec.duration / ts).round() as usize + 1;
            let mut rows = Vec::with_capacity(steps);
            let res = simulate(spec, &mut |r| rows.push(*r));
            let metrics = metrics::compute(&rows, ts);
            (rows, res, metrics)
        }
        Log::Stream(sink) => {
            let mut acc = metrics::MetricsAccumulator::new(ts);
            let res = simulate(spec, &mut |r| {
                acc.push(r);
                sink(r);
            });
            (Vec::new(), res, acc.finish())
        }
    };
    RunResult {
        controller: spec.controller,
        reference: spec.reference.name().to_string(),
        seed: spec.seed,
        duration: spec.duration,
        rows,
        divergence: res.err(),
        metrics,
        world: spec.config.world(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use hsmc_core::reference::Scenario;

    #[test]
    fn with_duration_sets_the_field_of_the_reference_and_checks_it() {
        let base = Config::default();
        for s in [Scenario::Setpoint, Scenario::Trajectory, Scenario::Square] {
            let r = ReferenceSource::Scenario(s);
            let c = with_duration(base.clone(), &r, 3.25).unwrap();
            assert_eq!(duration_of(&c, &r), 3.25);
            assert_eq!(c.simulation.durations.of(s), 3.25);
            let others: Vec<f64> = [Scenario::Setpoint, Scenario::Trajectory, Scenario::Square]
                .iter()
                .filter(|&&o| o != s)
                .map(|&o| c.simulation.durations.of(o))
                .collect();
            let want: Vec<f64> = [Scenario::Setpoint, Scenario::Trajectory, Scenario::Square]
                .iter()
                .filter(|&&o| o != s)
                .map(|&o| base.simulation.durations.of(o))
                .collect();
            assert_eq!(others, want, "only {} changes", s.name());
        }
        let sq = ReferenceSource::Scenario(Scenario::Square);
        for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            let e = with_duration(base.clone(), &sq, bad)
                .unwrap_err()
                .to_string();
            assert!(e.contains("simulation.durations.square"), "{e}");
        }
        let e = with_duration(base.clone(), &sq, 1e12)
            .unwrap_err()
            .to_string();
        assert!(e.contains("simulation.durations.square"), "{e}");
    }
}
