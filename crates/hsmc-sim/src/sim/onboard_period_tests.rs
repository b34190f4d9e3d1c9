//! What each period of the onboard estimator reports: its status and the
//! mean NIS of what it fused.

use super::onboard_tests::{config, fly};
use hsmc_core::estimator::UpdateStatus;

/// What a period reports: updated when it fused a measurement, predicted
/// when none came, rejected when the gate refused one; its NIS is the mean
/// over the period's fused components (what the running sum gained over
/// what the count gained).
#[test]
fn each_period_reports_what_it_fused() {
    for (extra, fused_status, every) in [
        // Motion capture at 100 Hz: a fix each 10 ms period.
        ("", UpdateStatus::Updated, 1),
        // At 50 Hz: a fix every other period.
        ("[sensors.mocap]\nrate = 50.0\n", UpdateStatus::Updated, 2),
        // A gate of a thousandth of σ refuses every fix.
        (
            "[estimator.gates]\nposition = 1e-3\nattitude = 1e-3\n",
            UpdateStatus::Rejected,
            1,
        ),
    ] {
        let cfg = config("mocap", extra);
        let mut statuses = Vec::new();
        let mut last = (0.0, 0u32);
        fly(&cfg, 4, 1.0, |o, _, r| {
            statuses.push(r.status);
            let (sum, count) = (o.nis_total.sum, o.nis_total.count);
            let want = if count > last.1 {
                (sum - last.0) / (count - last.1) as f64
            } else {
                0.0
            };
            assert!(
                (r.nis - want).abs() <= 1e-12 * want.max(1.0),
                "{extra}: nis {} want {want}",
                r.nis
            );
            last = (sum, count);
        });
        let first = statuses
            .iter()
            .position(|s| *s != UpdateStatus::Predicted)
            .unwrap();
        assert!(first <= 3, "{extra}: first fusion in period {first}");
        for (k, s) in statuses.iter().enumerate().skip(first) {
            let want = if (k - first) % every == 0 {
                fused_status
            } else {
                UpdateStatus::Predicted
            };
            assert_eq!(*s, want, "{extra}: period {k}");
        }
    }
}
