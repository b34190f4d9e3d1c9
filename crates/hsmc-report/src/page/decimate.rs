//! Decimation that keeps every series' extrema: a chart never needs more
//! than about two points per screen column, so a long log is cut into
//! buckets and each bucket keeps, for every series, the sample where it is
//! lowest and the one where it is highest. Every kept point is an original
//! sample (time and values exactly as logged), so a peak, a spike or a
//! chattering band looks the same as in the full log, and a hover readout
//! reads a value the CSV has at that time.

/// Buckets per chart: a chart of the report's two-column grid is at most
/// about 740 pixels wide, so 800 buckets give every pixel column its own.
pub const BUCKETS: usize = 800;

/// Fewer buckets are used where many chattering series would keep more
/// than this many samples (each series still keeps its extrema in every
/// bucket, then a few pixels wide).
pub const MAX_KEPT: usize = 2 * BUCKETS;

/// [`keep_extrema`] with the bucket count halved (down to 100) until at
/// most [`MAX_KEPT`] samples are kept.
pub fn keep_extrema_capped(len: usize, series: &[&[f64]]) -> Vec<usize> {
    let mut buckets = BUCKETS;
    loop {
        let k = keep_extrema(len, series, buckets);
        if k.len() <= MAX_KEPT || buckets <= 100 {
            return k;
        }
        buckets /= 2;
    }
}

/// The sample indices to keep of `len` samples shared by `series` (each of
/// length `len`): all of them when `len <= 2 * buckets`; otherwise the first
/// and last sample, and in each of `buckets` equal buckets the index of each
/// series' minimum and maximum (NaN ignored), sorted and without repeats.
pub fn keep_extrema(len: usize, series: &[&[f64]], buckets: usize) -> Vec<usize> {
    if len <= 2 * buckets || buckets == 0 {
        return (0..len).collect();
    }
    let mut keep = vec![false; len];
    keep[0] = true;
    keep[len - 1] = true;
    for b in 0..buckets {
        let (lo, hi) = (b * len / buckets, (b + 1) * len / buckets);
        for s in series {
            let (mut imin, mut imax) = (None::<usize>, None::<usize>);
            for i in lo..hi {
                let v = s[i];
                if v.is_nan() {
                    continue;
                }
                if imin.is_none_or(|j| v < s[j]) {
                    imin = Some(i);
                }
                if imax.is_none_or(|j| v > s[j]) {
                    imax = Some(i);
                }
            }
            for i in [imin, imax].into_iter().flatten() {
                keep[i] = true;
            }
        }
    }
    keep.iter()
        .enumerate()
        .filter_map(|(i, &k)| k.then_some(i))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn short_logs_are_kept_whole() {
        let s = [0.0; 10];
        assert_eq!(keep_extrema(10, &[&s], 5), (0..10).collect::<Vec<_>>());
    }

    #[test]
    fn every_bucket_keeps_each_series_peak_and_trough() {
        // A ramp with one spike up and one spike down: both must survive,
        // and the monotone ramp keeps only its bucket ends.
        let n = 1000;
        let mut a: Vec<f64> = (0..n).map(|i| i as f64).collect();
        a[333] = 5000.0;
        a[777] = -5000.0;
        let b: Vec<f64> = (0..n).map(|i| -(i as f64)).collect();
        let k = keep_extrema(n, &[&a, &b], 10);
        assert!(k.contains(&333) && k.contains(&777));
        assert!(k.contains(&0) && k.contains(&(n - 1)));
        assert!(k.windows(2).all(|w| w[0] < w[1]));
        // 10 buckets × (first, last) for the ramps, plus the two spikes.
        assert!(k.len() <= 22, "{} kept", k.len());
        let max_kept = k.iter().map(|&i| a[i]).fold(f64::MIN, f64::max);
        let min_kept = k.iter().map(|&i| a[i]).fold(f64::MAX, f64::min);
        assert_eq!((max_kept, min_kept), (5000.0, -5000.0));
    }

    #[test]
    fn chattering_series_get_fewer_wider_buckets() {
        // Six independent zig-zags: every sample is some series' extremum
        // at full resolution, so only wider buckets keep the cap.
        let n = 6000;
        let s: Vec<Vec<f64>> = (0..6)
            .map(|k| {
                (0..n)
                    .map(|i| (((i * 7 + k * 13) % 11) as f64).sin())
                    .collect()
            })
            .collect();
        let refs: Vec<&[f64]> = s.iter().map(Vec::as_slice).collect();
        let k = keep_extrema_capped(n, &refs);
        assert!(k.len() <= MAX_KEPT && k.len() > MAX_KEPT / 4, "{}", k.len());
        for series in &s {
            let max = k.iter().map(|&i| series[i]).fold(f64::MIN, f64::max);
            let true_max = series.iter().copied().fold(f64::MIN, f64::max);
            assert_eq!(max, true_max);
        }
    }

    #[test]
    fn nan_samples_do_not_hide_the_others() {
        let n = 100;
        let mut a = vec![f64::NAN; n];
        a[42] = 1.0;
        let k = keep_extrema(n, &[&a], 4);
        assert!(k.contains(&42));
    }
}
