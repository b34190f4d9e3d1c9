//! The flight-loop API takes any input without panicking: arbitrary finite
//! and non-finite measurements, references and periods. A non-finite
//! measurement channel is skipped and counted, never fused; the estimate,
//! its covariance and the command stay finite.

use hsmc_core::controllers::ControllerKind;
use hsmc_core::flight::{FlightConfig, FlightController, Measurement, UpdateStatus};
use hsmc_core::nalgebra::SimdValue;
use hsmc_core::reference::RefSample;
use hsmc_core::{Real, State};
use proptest::prelude::*;

/// Finite values of every magnitude, and the three non-finite ones.
fn any_value() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => -20.0..20.0f64,
        1 => proptest::num::f64::NORMAL | proptest::num::f64::ZERO | proptest::num::f64::SUBNORMAL,
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(f64::NEG_INFINITY),
    ]
}

type Step = (Vec<f64>, u16, Vec<f64>, f64);

fn steps() -> impl Strategy<Value = Vec<Step>> {
    proptest::collection::vec(
        (
            proptest::collection::vec(any_value(), 12),
            any::<u16>(),
            proptest::collection::vec(any_value(), 12),
            prop_oneof![3 => Just(0.01), 1 => any_value()],
        ),
        1..40,
    )
}

fn check<T: Real + SimdValue<SimdBool = bool>>(
    kind: usize,
    steps: &[Step],
) -> Result<(), TestCaseError> {
    let cfg = FlightConfig {
        controller: ControllerKind::ALL[kind],
        ..FlightConfig::default()
    };
    let mut fc = FlightController::<T>::new(&cfg).unwrap();
    let finite = |v: &[T]| v.iter().all(|x| x.to_f64().is_finite());
    let mut skipped = 0;
    for (y, mask, r, dt) in steps {
        let values = State::<T>::from_fn(|i, _| T::lit(y[i]));
        let m = Measurement {
            values,
            channels: *mask,
        };
        let mut reference = RefSample::<T>::default();
        for i in 0..4 {
            reference.pos[i] = T::lit(r[i]);
            reference.vel[i] = T::lit(r[4 + i]);
            reference.acc[i] = T::lit(r[8 + i]);
        }
        let cmd = fc.step(&m, &reference, T::lit(*dt));
        // Counted in the float type: a huge f64 can round to f32 infinity.
        let bad = (0..12)
            .filter(|&i| mask & (1 << i) != 0 && !values[i].to_f64().is_finite())
            .count();
        skipped += bad as u64;
        prop_assert_eq!(fc.counters().skipped_channels, skipped);
        prop_assert!(bad == 0 || cmd.measurement_rejected);
        if bad == 12 {
            prop_assert_ne!(fc.update_status(), UpdateStatus::Updated);
        }
        prop_assert!(finite(fc.estimate().as_slice()), "{:?}", fc.estimate());
        prop_assert!(finite(fc.ekf().p.as_slice()));
        prop_assert!(finite(&[cmd.fz]) && finite(&cmd.torque) && finite(&cmd.rotor_speed));
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    #[test]
    fn any_input_is_taken_in_f64(kind in 0usize..5, s in steps()) {
        check::<f64>(kind, &s)?;
    }

    #[test]
    fn any_input_is_taken_in_f32(kind in 0usize..5, s in steps()) {
        check::<f32>(kind, &s)?;
    }
}

/// A NaN channel is skipped and the rest fused: the estimate moves exactly
/// as if that channel had not arrived.
#[test]
fn a_nan_channel_is_the_same_as_a_missing_one() {
    let mut a = FlightController::<f64>::new(&FlightConfig::default()).unwrap();
    let mut b = a.clone();
    let mut y = State::from_element(0.5);
    let r = RefSample::hold([1.0, 1.0, 1.0, 0.0]);
    let without_z = Measurement {
        values: y,
        channels: 0x0fff & !(1 << 2),
    };
    a.step(&without_z, &r, 0.01);
    y[2] = f64::NAN;
    let cmd = b.step(&Measurement::full(y), &r, 0.01);
    assert!(cmd.measurement_rejected);
    assert_eq!(b.counters().skipped_channels, 1);
    assert_eq!(a.estimate(), b.estimate());
    assert_eq!(a.ekf().p, b.ekf().p);
}

/// A non-finite reference is replaced by the last finite one: the
/// controller then flies exactly as if that reference had been sent again
/// (not towards zero), for every controller, and the step is counted.
#[test]
fn a_non_finite_reference_holds_the_last_finite_one() {
    for kind in ControllerKind::ALL {
        let cfg = FlightConfig {
            controller: kind,
            ..FlightConfig::default()
        };
        let mut a = FlightController::<f64>::new(&cfg).unwrap();
        let mut b = a.clone();
        let y = Measurement::full(State::from_element(0.01));
        let r = RefSample {
            vel: [0.2, -0.1, 0.3, 0.0],
            ..RefSample::hold([3.0, -2.0, 5.0, 0.4])
        };
        a.step(&y, &r, 0.01);
        b.step(&y, &r, 0.01);
        // Each of the four fields alone, then two at once.
        let mut broken_samples = Vec::new();
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            for field in 0..4 {
                let mut broken = r;
                [
                    &mut broken.pos,
                    &mut broken.vel,
                    &mut broken.acc,
                    &mut broken.jerk,
                ][field][1] = bad;
                broken_samples.push(broken);
            }
            let mut broken = r;
            broken.pos[1] = bad;
            broken.acc[3] = bad;
            broken_samples.push(broken);
        }
        for broken in &broken_samples {
            let want = a.step(&y, &r, 0.01);
            let got = b.step(&y, broken, 0.01);
            assert_eq!(got, want, "{kind:?}, reference {broken:?}");
            assert_eq!(b.output(), a.output(), "{kind:?}");
        }
        assert_eq!(b.counters().invalid_reference, 15);
        assert_eq!(a.counters().invalid_reference, 0);
    }
}

#[test]
fn a_bad_configuration_is_refused_by_name() {
    let mut cfg = FlightConfig {
        ts: 0.0,
        ..FlightConfig::default()
    };
    let e = FlightController::<f32>::new(&cfg).unwrap_err().to_string();
    assert!(e.starts_with("ts:"), "{e}");
    cfg.ts = 0.01;
    cfg.ekf.r[3] = f64::NAN;
    let e = FlightController::<f32>::new(&cfg).unwrap_err().to_string();
    assert!(e.starts_with("ekf.r:"), "{e}");
    cfg.ekf.r[3] = 1e-6;
    cfg.gains.ahsmc.c1 = -1.0;
    let e = FlightController::<f32>::new(&cfg).unwrap_err().to_string();
    assert!(e.starts_with("controllers.ahsmc.c1:"), "{e}");
}

/// `reset` gives back what `new` built: estimate, covariance, outputs,
/// counters, and the same next command.
#[test]
fn reset_is_new() {
    let cfg = FlightConfig {
        controller: ControllerKind::Pid,
        ..FlightConfig::default()
    };
    let fresh = FlightController::<f64>::new(&cfg).unwrap();
    let mut used = fresh.clone();
    let r = RefSample::hold([1.0, -1.0, 2.0, 0.3]);
    for k in 0..50 {
        let y = State::from_element(0.01 * k as f64);
        used.step(&Measurement::full(y), &r, 0.01);
    }
    used.reset();
    assert_eq!(used.estimate(), fresh.estimate());
    assert_eq!(used.ekf().p, fresh.ekf().p);
    assert_eq!(used.counters(), fresh.counters());
    assert_eq!(used.actuators().u, fresh.actuators().u);
    assert_eq!(used.actuators().w, fresh.actuators().w);
    assert_eq!(used.output().u, fresh.output().u);
    let mut again = fresh.clone();
    let y = Measurement::full(State::from_element(0.2));
    assert_eq!(used.step(&y, &r, 0.01), again.step(&y, &r, 0.01));
}

/// A period that is not finite or not in (0, 1] s skips the prediction and
/// is counted; a step without any channel is prediction only, a full one
/// is fused.
#[test]
fn bad_periods_skip_the_prediction_and_the_status_says_what_was_fused() {
    let mut fc = FlightController::<f64>::new(&FlightConfig::default()).unwrap();
    let none = Measurement {
        values: State::zeros(),
        channels: 0,
    };
    let r = RefSample::hold([1.0, -1.0, 2.0, 0.3]);
    fc.step(&none, &r, 0.01);
    assert_eq!(fc.update_status(), UpdateStatus::Predicted);
    let p = fc.ekf().p;
    for dt in [f64::NAN, 0.0, -0.01, 2.0, f64::INFINITY] {
        fc.step(&none, &r, dt);
        assert_eq!(fc.ekf().p, p, "dt = {dt} predicted");
        assert_eq!(fc.update_status(), UpdateStatus::Predicted);
    }
    assert_eq!(fc.counters().invalid_dt, 5);
    fc.step(&none, &r, 0.01);
    assert!(fc.ekf().p[(0, 0)] > p[(0, 0)], "a valid period predicts");
    let cmd = fc.step(&Measurement::full(State::zeros()), &r, 0.01);
    assert_eq!(fc.update_status(), UpdateStatus::Updated);
    assert!(!cmd.measurement_rejected);
    assert_eq!(fc.counters().invalid_dt, 5);
    assert_eq!(fc.counters().steps, 8);
}

/// `saturated` is set when either limit acts: a height error of some
/// hundred metres asks for a thrust inside [fz_min, fz_max] (50 N) whose
/// rotor speeds pass w_max (1000 rad/s); holding the hover asks for neither.
#[test]
fn saturated_means_either_limit() {
    let y = Measurement::full(State::zeros());
    let first_step = |z: f64| {
        let mut fc = FlightController::<f64>::new(&FlightConfig::default()).unwrap();
        let cmd = fc.step(&y, &RefSample::hold([0.0, 0.0, z, 0.0]), 0.01);
        (cmd, *fc.actuators())
    };
    let (cmd, act) = first_step(0.0);
    assert!(!act.rotor_saturated && !act.thrust_clamped && !cmd.saturated);
    let rotors_only = (1..100)
        .map(|k| first_step(10.0 * k as f64))
        .find(|(_, act)| act.rotor_saturated && !act.thrust_clamped)
        .expect("a height whose thrust saturates only the rotors");
    assert!(rotors_only.0.saturated);
    let (cmd, act) = first_step(5000.0);
    assert!(act.thrust_clamped && cmd.saturated, "{act:?}");
}
