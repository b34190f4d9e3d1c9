//! Measures the stack one `FlightController::step` needs and the bytes of
//! its state. A child process (this test binary again) first uses up a
//! known amount of a thread's stack (a recursion of frames whose size is
//! measured from their addresses), then calls the step; it overflows and
//! aborts when too little is left. The largest amount that can be used up
//! before a step, against the largest before an empty call, is the step's
//! stack use, to one frame.

use hsmc_core::flight::{FlightConfig, FlightController, Measurement};
use hsmc_core::reference::RefSample;
use hsmc_core::State;
use std::hint::black_box;
use std::process::Command;

const THREAD_STACK: usize = 256 * 1024;
const CHILD: &str = "HSMC_STACK_CHILD";

#[inline(never)]
fn consume(levels: usize, at_bottom: &mut dyn FnMut(), frame: &mut [usize; 2]) {
    let buf = [0u8; 512];
    black_box(&buf);
    let here = &buf as *const _ as usize;
    if frame[0] == 0 {
        frame[0] = here;
    } else if frame[1] == 0 {
        frame[1] = here;
    }
    if levels == 0 {
        at_bottom();
    } else {
        consume(levels - 1, at_bottom, frame);
    }
    black_box(&buf);
}

/// Runs in the child: `what` is "f32", "f64" or "none".
fn child(what: &str, levels: usize) {
    let mut f32c = FlightController::<f32>::new(&FlightConfig::default()).unwrap();
    let mut f64c = FlightController::<f64>::new(&FlightConfig::default()).unwrap();
    let what = what.to_string();
    let h = std::thread::Builder::new()
        .stack_size(THREAD_STACK)
        .spawn(move || {
            let mut frame = [0usize; 2];
            let mut step = || match what.as_str() {
                "f32" => {
                    let y = Measurement::full(State::<f32>::from_element(0.1));
                    let r = RefSample::hold([1.0, 1.0, 1.0, 0.0]).cast::<f32>();
                    black_box(f32c.step(black_box(&y), &r, 0.01));
                }
                "f64" => {
                    let y = Measurement::full(State::<f64>::from_element(0.1));
                    let r = RefSample::hold([1.0, 1.0, 1.0, 0.0]);
                    black_box(f64c.step(black_box(&y), &r, 0.01));
                }
                _ => {}
            };
            // Two steps: the first has no prediction yet.
            step();
            consume(levels, &mut step, &mut frame);
            println!("frame {}", frame[0].abs_diff(frame[1]));
        })
        .unwrap();
    h.join().unwrap();
}

/// (fits, frame bytes) of one child run.
fn probe(what: &str, levels: usize) -> (bool, usize) {
    let exe = std::env::current_exe().unwrap();
    let o = Command::new(exe)
        .args([
            "--exact",
            "stack_child",
            "--nocapture",
            "--test-threads",
            "1",
        ])
        .env(CHILD, format!("{what}:{levels}"))
        .output()
        .unwrap();
    let out = String::from_utf8_lossy(&o.stdout);
    let frame = out
        .lines()
        .find_map(|l| l.split("frame ").nth(1).and_then(|v| v.trim().parse().ok()))
        .unwrap_or(0);
    (o.status.success() && frame > 0, frame)
}

/// The most levels of [`consume`] before `what` still fits.
fn max_levels(what: &str) -> (usize, usize) {
    let (mut lo, mut hi) = (1usize, THREAD_STACK / 512);
    let (ok, mut frame) = probe(what, lo);
    assert!(ok, "{what} must fit in {THREAD_STACK} bytes");
    while hi - lo > 1 {
        let mid = (lo + hi) / 2;
        match probe(what, mid) {
            (true, f) => {
                lo = mid;
                frame = f;
            }
            (false, _) => hi = mid,
        }
    }
    (lo, frame)
}

#[test]
fn stack_child() {
    if let Ok(v) = std::env::var(CHILD) {
        let (what, levels) = v.split_once(':').unwrap();
        child(what, levels.parse().unwrap());
    }
}

#[test]
fn one_step_needs_a_few_kilobytes_of_stack() {
    let (base, frame) = max_levels("none");
    for what in ["f32", "f64"] {
        let (levels, _) = max_levels(what);
        let bytes = (base - levels) * frame;
        eprintln!("{what}: one step uses {bytes} B of stack (to {frame} B)");
        // Measured 9.3 KiB (f32) and 18.0 KiB (f64) on x86-64, release: the
        // sequential update works on a 12×12 copy of P, the propagation on
        // two more, and the step keeps two copies of (x, P) to undo a
        // non-finite prediction or update. The bound catches a doubling.
        let bound = if what == "f32" { 20 } else { 40 } * 1024;
        assert!(bytes <= bound, "{what}: {bytes} B");
        assert!(bytes >= 1024, "{what}: {bytes} B is implausibly little");
    }
}

#[test]
fn controller_state_bytes() {
    let f32b = std::mem::size_of::<FlightController<f32>>();
    let f64b = std::mem::size_of::<FlightController<f64>>();
    eprintln!("FlightController state: f32 {f32b} B, f64 {f64b} B");
    // The covariance dominates: 2 × 144 floats (P and Q).
    assert!(f32b < f64b && f32b <= 4096, "f32 {f32b} B");
    assert!(f64b <= 8192, "f64 {f64b} B");
}
