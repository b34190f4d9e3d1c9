//! The batch runner: many runs, side by side in SIMD lanes and in parallel
//! over the cores, each folded row by row into what its study keeps
//! (Monte Carlo, the fault suite, tuning and the leaderboard supply only
//! the fold). It owns the seed order, the lane width, the padding of a last
//! short group (in [`crate::sim::lanes`]) and the parallelism.

use crate::sim::lanes::{simulate_batch, width as lane_width};
use crate::sim::{Divergence, LogRow, RunSpec};
use hsmc_core::reference::Reference;
#[cfg(feature = "parallel")]
use rayon::prelude::*;

/// The groups' iterator: over the cores with the `parallel` feature (rayon),
/// else on this thread (a build that steps one plant, like the C interface,
/// leaves rayon out).
macro_rules! over_groups {
    ($groups:expr) => {{
        #[cfg(feature = "parallel")]
        let it = $groups.par_iter();
        #[cfg(not(feature = "parallel"))]
        let it = $groups.iter();
        it
    }};
}

/// Set to stop every batch at its next group (a binding's Ctrl-C): the
/// groups not started yet are skipped, so the outputs are incomplete and
/// the caller, which asked for the stop, discards them.
static CANCEL: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// Stops every running batch at its next group ([`CANCEL`]).
pub fn cancel() {
    CANCEL.store(true, std::sync::atomic::Ordering::Relaxed);
}

/// Lets batches run again after [`cancel`].
pub fn clear_cancel() {
    CANCEL.store(false, std::sync::atomic::Ordering::Relaxed);
}

/// Whether [`cancel`] was called and not cleared.
pub fn cancelled() -> bool {
    CANCEL.load(std::sync::atomic::Ordering::Relaxed)
}

/// What a study keeps of one run, folded row by row.
pub trait RunFold {
    type Out;
    fn push(&mut self, row: &LogRow);
    /// The run's result once it ended (an error if it diverged).
    fn finish(self, result: Result<(), Divergence>) -> Self::Out;
}

/// Runs `specs` (which share their configuration, controller, reference and
/// duration) side by side in lanes on this thread, run `i` folded by
/// `folds[i]`; the outputs in the order of `specs`.
pub fn fold_group<R: Reference, F: RunFold>(
    specs: &[RunSpec<'_, R>],
    mut folds: Vec<F>,
) -> Vec<F::Out> {
    let results = simulate_batch(specs, &mut |i, row| folds[i].push(row));
    folds
        .into_iter()
        .zip(results)
        .map(|(f, res)| f.finish(res))
        .collect()
}

/// One batch: `runs` runs that share their configuration, controller,
/// reference and duration; run `i` is `spec(i)`, folded by `fold(i)`.
pub struct Batch<S, G> {
    pub runs: usize,
    pub spec: S,
    pub fold: G,
}

/// The groups of every batch: (batch, first run, end), each at most the lane
/// width, in batch and run order.
fn groups<S, G>(batches: &[Batch<S, G>]) -> Vec<(usize, usize, usize)> {
    let w = lane_width().max(1);
    let mut out = Vec::new();
    for (b, batch) in batches.iter().enumerate() {
        let mut start = 0;
        while start < batch.runs {
            let end = (start + w).min(batch.runs);
            out.push((b, start, end));
            start = end;
        }
    }
    out
}

fn run_group<'a, R, S, G, F>(batch: &Batch<S, G>, start: usize, end: usize) -> Vec<F::Out>
where
    R: Reference + 'a,
    S: Fn(usize) -> RunSpec<'a, R>,
    G: Fn(usize) -> F,
    F: RunFold,
{
    let specs: Vec<RunSpec<'a, R>> = (start..end).map(&batch.spec).collect();
    let folds: Vec<F> = (start..end).map(&batch.fold).collect();
    fold_group(&specs, folds)
}

/// Runs every batch, all their groups in parallel over the cores; `tick`
/// after each run. The outputs per batch, in run order (the same whatever
/// the lane width or the number of threads).
pub fn run_all<'a, R, S, G, F>(
    batches: &[Batch<S, G>],
    tick: &(dyn Fn() + Sync),
) -> Vec<Vec<F::Out>>
where
    R: Reference + Sync + 'a,
    S: Fn(usize) -> RunSpec<'a, R> + Sync,
    G: Fn(usize) -> F + Sync,
    F: RunFold,
    F::Out: Send,
{
    let groups = groups(batches);
    let outs: Vec<Vec<F::Out>> = over_groups!(groups)
        .map(|&(b, start, end)| {
            if cancelled() {
                return Vec::new();
            }
            let out = run_group(&batches[b], start, end);
            (start..end).for_each(|_| tick());
            out
        })
        .collect();
    let mut per: Vec<Vec<F::Out>> = batches.iter().map(|_| Vec::new()).collect();
    for (&(b, _, _), out) in groups.iter().zip(outs) {
        per[b].extend(out);
    }
    per
}

/// [`run_all`] for one batch.
pub fn run<'a, R, S, G, F>(batch: Batch<S, G>, tick: &(dyn Fn() + Sync)) -> Vec<F::Out>
where
    R: Reference + Sync + 'a,
    S: Fn(usize) -> RunSpec<'a, R> + Sync,
    G: Fn(usize) -> F + Sync,
    F: RunFold,
    F::Out: Send,
{
    run_all(std::slice::from_ref(&batch), tick)
        .pop()
        .unwrap_or_default()
}

/// Runs one batch with its groups in parallel, handing each run's output
/// to `sink` with its index as its group finishes (in completion order,
/// from the worker threads): for outputs streamed to a file.
pub fn stream<'a, R, S, G, F>(batch: Batch<S, G>, sink: &(dyn Fn(usize, F::Out) + Sync))
where
    R: Reference + Sync + 'a,
    S: Fn(usize) -> RunSpec<'a, R> + Sync,
    G: Fn(usize) -> F + Sync,
    F: RunFold,
{
    let batches = std::slice::from_ref(&batch);
    let groups = groups(batches);
    over_groups!(groups).for_each(|&(_, start, end)| {
        if cancelled() {
            return;
        }
        for (i, o) in (start..end).zip(run_group(&batch, start, end)) {
            sink(i, o);
        }
    });
}
