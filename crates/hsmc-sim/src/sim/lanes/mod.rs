//! Several runs of one configuration in lockstep, one per SIMD lane: the
//! plant, the EKF and the controller compute in a lane type (four f64 runs
//! in AVX2); noise, faults, wind, the divergence checks and the log rows
//! stay per lane in f64. It is the loop [`super::simulate`] runs, at a
//! wider lane type.
//!
//! Each lane's rows are bit-identical to the scalar run of its spec (tested
//! for every controller, both presets and both measurement models). The
//! lanes of a group share the configuration, the controller and the
//! reference; seeds, plants and recorded noise may differ.
//!
//! A group stops at the first divergence of any lane, or at a filter error
//! it cannot assign to one lane: the lanes that diverged report their
//! divergence, and every other lane is finished by the scalar loop from its
//! start, its rows already handed over skipped (they are the same rows), so
//! a divergence is reported exactly as the scalar run reports it.

use super::divergence::Divergence;
use super::run::{run, LoopEstimator, Stages, Stop};
use super::{simulate, LogRow, RunSpec};
use hsmc_core::real::{F64x4, F64x8, Lanes};
use hsmc_core::reference::Reference;
use std::sync::atomic::{AtomicBool, Ordering};
#[cfg(target_arch = "x86_64")]
use {
    super::plant::{PlantInput, SimPlant},
    hsmc_core::controllers::{AnyController, ControlOutput, Controller},
    hsmc_core::estimator::FilterStep,
    hsmc_core::reference::RefSample,
    hsmc_core::{Input, State},
};

static ENABLED: AtomicBool = AtomicBool::new(true);

/// Turns the lanes off (`--no-simd`) or back on, for the whole process.
pub fn set_enabled(on: bool) {
    ENABLED.store(on, Ordering::Relaxed);
}

/// Whether batches may use lanes (the default).
pub fn enabled() -> bool {
    ENABLED.load(Ordering::Relaxed)
}

/// The lane widths this CPU runs, narrowest first: 4 (f64 in AVX2) and 8
/// (f64 in AVX-512), detected at run time; empty without AVX2.
pub fn widths() -> Vec<usize> {
    let mut w = Vec::new();
    #[cfg(target_arch = "x86_64")]
    {
        if std::is_x86_feature_detected!("avx2") {
            w.push(F64x4::WIDTH);
            if std::is_x86_feature_detected!("avx512f")
                && std::is_x86_feature_detected!("avx512dq")
                && std::is_x86_feature_detected!("avx512vl")
            {
                w.push(F64x8::WIDTH);
            }
        }
    }
    w
}

/// How many runs a batch puts side by side: the widest of [`widths`] (8
/// with AVX-512, 4 with AVX2), or 1 (the scalar loop) without them or
/// with the lanes turned off.
pub fn width() -> usize {
    if !enabled() {
        return 1;
    }
    widths().last().copied().unwrap_or(1)
}

/// [`simulate_batch_width`] at [`width`].
pub fn simulate_batch<R: Reference>(
    specs: &[RunSpec<'_, R>],
    sink: &mut dyn FnMut(usize, &LogRow),
) -> Vec<Result<(), Divergence>> {
    simulate_batch_width(specs, width(), sink)
}

/// Runs `specs` (which share their configuration, controller, reference
/// and duration) and hands each one's rows to `sink` with the spec's index,
/// as [`simulate`] would; returns each run's result. Groups of `width`
/// specs run in lanes (`width` is lowered to one this CPU has; 1 is the
/// scalar loop). A last group with fewer specs runs in the narrowest lanes
/// it fills more than half of, padded with copies of its last spec (their
/// rows dropped), or run by run if it fills none. Specs the lanes cannot
/// take (NEES asked for) run the scalar loop.
pub fn simulate_batch_width<R: Reference>(
    specs: &[RunSpec<'_, R>],
    width: usize,
    sink: &mut dyn FnMut(usize, &LogRow),
) -> Vec<Result<(), Divergence>> {
    let mut have = widths();
    have.retain(|&w| w <= width);
    if specs.iter().any(|s| s.nees) {
        have.clear();
    }
    let w = have.last().copied().unwrap_or(1);
    let mut out = Vec::with_capacity(specs.len());
    for (g, group) in specs.chunks(w).enumerate() {
        let first = g * w;
        let n = group.len();
        // The narrowest lanes more than half filled; none: run by run.
        match have.iter().copied().find(|&lw| n <= lw && n > lw / 2) {
            None => {
                for (i, s) in group.iter().enumerate() {
                    out.push(simulate(s, &mut |r| sink(first + i, r)));
                }
            }
            Some(lw) => {
                let pad: Vec<&RunSpec<'_, R>> = (0..lw).map(|l| &group[l.min(n - 1)]).collect();
                // A padding lane repeats the group's last spec; its rows are dropped.
                let mut lane_sink = |l: usize, r: &LogRow| {
                    if l < n {
                        sink(first + l, r)
                    }
                };
                let mut res = run_group(&pad, &mut lane_sink);
                res.truncate(n);
                out.extend(res);
            }
        }
    }
    out
}

/// One group of 4 or 8 specs in AVX2 or AVX-512 lanes (only called with a
/// width that [`widths`] detected).
fn run_group<R: Reference>(
    specs: &[&RunSpec<'_, R>],
    sink: &mut dyn FnMut(usize, &LogRow),
) -> Vec<Result<(), Divergence>> {
    #[cfg(target_arch = "x86_64")]
    {
        if specs.len() == F64x8::WIDTH {
            // SAFETY: [`widths`] offers 8 only after detecting AVX-512 F/DQ/VL.
            return unsafe { lanes_avx512(specs, sink) };
        }
        // SAFETY: [`widths`] offers 4 only after detecting AVX2.
        unsafe { lanes_avx2(specs, sink) }
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        lanes_body::<R, F64x4, super::run::Inlined>(specs, sink)
    }
}

// The loop compiled for each instruction set: the lane arithmetic inlined
// into these copies becomes AVX2 or AVX-512 vector code. Each heavy stage
// is a function of its own with the same instruction set (see
// [`Stages`]).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx,avx2")]
fn lanes_avx2<R: Reference>(
    specs: &[&RunSpec<'_, R>],
    sink: &mut dyn FnMut(usize, &LogRow),
) -> Vec<Result<(), Divergence>> {
    lanes_body::<R, F64x4, Avx2Stage>(specs, sink)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx,avx2,avx512f,avx512dq,avx512vl")]
fn lanes_avx512<R: Reference>(
    specs: &[&RunSpec<'_, R>],
    sink: &mut dyn FnMut(usize, &LogRow),
) -> Vec<Result<(), Divergence>> {
    lanes_body::<R, F64x8, Avx512Stage>(specs, sink)
}

/// The [`Stages`] of a lanes loop, each a function of its own compiled for
/// `$features` (the loop's own), called only from that loop.
#[cfg(target_arch = "x86_64")]
macro_rules! stages_for {
    ($name:ident, $lanes:ty, $features:literal) => {
        struct $name;

        impl Stages<$lanes> for $name {
            #[inline(always)]
            fn before_control<F: FilterStep<$lanes>>(
                est: &mut LoopEstimator<$lanes>,
                step: &mut F,
            ) -> Result<State<$lanes>, F::Error> {
                #[inline(never)]
                #[target_feature(enable = $features)]
                fn stage<F: FilterStep<$lanes>>(
                    est: &mut LoopEstimator<$lanes>,
                    step: &mut F,
                ) -> Result<State<$lanes>, F::Error> {
                    est.before_control(step)
                }
                // SAFETY: only the loop compiled for these features calls
                // it, after detecting them.
                unsafe { stage(est, step) }
            }

            #[inline(always)]
            fn after_control<F: FilterStep<$lanes>>(
                est: &mut LoopEstimator<$lanes>,
                u: &Input<$lanes>,
                step: &mut F,
            ) -> Result<(), F::Error> {
                #[inline(never)]
                #[target_feature(enable = $features)]
                fn stage<F: FilterStep<$lanes>>(
                    est: &mut LoopEstimator<$lanes>,
                    u: &Input<$lanes>,
                    step: &mut F,
                ) -> Result<(), F::Error> {
                    est.after_control(u, step)
                }
                // SAFETY: as above.
                unsafe { stage(est, u, step) }
            }

            #[inline(always)]
            fn control(
                c: &mut AnyController<$lanes>,
                x: &State<$lanes>,
                r: &RefSample<$lanes>,
            ) -> ControlOutput<$lanes> {
                #[inline(never)]
                #[target_feature(enable = $features)]
                fn stage(
                    c: &mut AnyController<$lanes>,
                    x: &State<$lanes>,
                    r: &RefSample<$lanes>,
                ) -> ControlOutput<$lanes> {
                    c.update(x, r)
                }
                // SAFETY: as above.
                unsafe { stage(c, x, r) }
            }

            #[inline(always)]
            fn advance(plant: &mut SimPlant<$lanes>, a: &PlantInput<'_, $lanes>) -> State<$lanes> {
                #[inline(never)]
                #[target_feature(enable = $features)]
                fn stage(
                    plant: &mut SimPlant<$lanes>,
                    a: &PlantInput<'_, $lanes>,
                ) -> State<$lanes> {
                    plant.advance(a)
                }
                // SAFETY: as above.
                unsafe { stage(plant, a) }
            }
        }
    };
}

#[cfg(target_arch = "x86_64")]
stages_for!(Avx2Stage, F64x4, "avx,avx2");
#[cfg(target_arch = "x86_64")]
stages_for!(Avx512Stage, F64x8, "avx,avx2,avx512f,avx512dq,avx512vl");

/// One group in lanes of `L`; a group that stops early is finished run
/// by run (see the module's documentation).
#[inline(always)]
fn lanes_body<R: Reference, L: Lanes, S: Stages<L>>(
    specs: &[&RunSpec<'_, R>],
    sink: &mut dyn FnMut(usize, &LogRow),
) -> Vec<Result<(), Divergence>> {
    let lanes = L::WIDTH;
    let mut delivered = vec![0usize; lanes];
    let stop = {
        let mut deliver = |l: usize, row: &LogRow| {
            delivered[l] += 1;
            sink(l, row);
        };
        run::<R, L, S>(specs, &mut deliver)
    };
    let mut out: Vec<Result<(), Divergence>> = vec![Ok(()); lanes];
    let diverged = match stop {
        Ok(()) => return out,
        Err(Stop::Diverged(d)) => d,
        Err(Stop::Filter(..)) => Vec::new(),
    };
    for (l, d) in diverged.iter() {
        out[*l] = Err(d.clone());
    }
    // The others again by the scalar loop, skipping the rows they gave.
    for l in 0..lanes {
        if diverged.iter().any(|(d, _)| *d == l) {
            continue;
        }
        let mut seen = 0usize;
        let skip = delivered[l];
        out[l] = simulate(specs[l], &mut |r| {
            if seen >= skip {
                sink(l, r);
            }
            seen += 1;
        });
    }
    out
}
