//! Decimation for display: which samples of a long series to draw.
//!
//! Every kept point is an original sample (the functions return indices, never new values), so a
//! plot's numbers stay the run's numbers; the full data stays in the CSV/Parquet files.
//!
//! - Lines ([`m4_indices`]): the x range is cut into `buckets` equal columns (about one per
//!   pixel) and each column keeps its first, last, lowest and highest sample ("M4", Jugel et al.,
//!   *M4: A Visualization-Oriented Time Series Data Aggregation*, VLDB 2014). A polyline through
//!   these points draws the same pixels as the full series at that width, so peaks survive.
//! - Several series on one x ([`union_indices`]): the union of each series' M4 indices, so every
//!   series keeps its own extremes in every column.
//! - Scatter ([`grid_indices`]): the plane is cut into a `cols × rows` grid and each occupied cell
//!   keeps its first sample.

/// Indices of the M4 decimation of `y` over `x` into `buckets` columns, ascending. Returns every
/// index when `y` has no more than `4·buckets` samples. Buckets follow `x` when it is
/// non-decreasing and finite, else the sample index. Non-finite `y` values are never chosen as
/// extremes (but a bucket's first and last samples are kept whatever they are).
pub fn m4_indices(x: &[f64], y: &[f64], buckets: usize) -> Vec<usize> {
    let n = x.len().min(y.len());
    let buckets = buckets.max(1);
    if n <= 4 * buckets {
        return (0..n).collect();
    }
    let by_x = x[..n].windows(2).all(|w| w[0] <= w[1]) && x[0].is_finite() && x[n - 1].is_finite();
    let (x0, span) = if by_x { (x[0], x[n - 1] - x[0]) } else { (0.0, (n - 1) as f64) };
    let bucket_of = |i: usize| -> usize { bucket_of(if by_x { x[i] } else { i as f64 }, x0, span, buckets) };
    let mut out = Vec::with_capacity(4 * buckets);
    let mut start = 0;
    while start < n {
        let b = bucket_of(start);
        let mut end = start + 1;
        while end < n && bucket_of(end) == b {
            end += 1;
        }
        let (mut lo, mut hi) = (None::<usize>, None::<usize>);
        for i in start..end {
            if !y[i].is_finite() {
                continue;
            }
            if lo.is_none_or(|j| y[i] < y[j]) {
                lo = Some(i);
            }
            if hi.is_none_or(|j| y[i] > y[j]) {
                hi = Some(i);
            }
        }
        let mut keep = [Some(start), lo, hi, Some(end - 1)];
        keep.sort_unstable();
        let mut last = None;
        for i in keep.into_iter().flatten() {
            if last != Some(i) {
                out.push(i);
                last = Some(i);
            }
        }
        start = end;
    }
    out
}

/// The column of `x` among `buckets` equal columns over `[x0, x0 + span]` (the last one closed;
/// anything outside clamped to the first or last; 0 when `span` is not positive) — the bucketing
/// of [`m4_indices`], shared with [`crate::recorder::DisplayRecorder`] so both cut alike.
pub fn bucket_of(x: f64, x0: f64, span: f64, buckets: usize) -> usize {
    if span > 0.0 {
        (((x - x0) / span) * buckets as f64).floor().clamp(0.0, (buckets - 1) as f64) as usize
    } else {
        0
    }
}

/// The union of the M4 indices of each of `ys` over the shared `x`, ascending.
pub fn union_indices(x: &[f64], ys: &[&[f64]], buckets: usize) -> Vec<usize> {
    let mut all: Vec<usize> = ys.iter().flat_map(|y| m4_indices(x, y, buckets)).collect();
    all.sort_unstable();
    all.dedup();
    all
}

/// Indices of the first sample in each occupied cell of a `cols × rows` grid over the points'
/// bounding box, ascending. Points with a non-finite coordinate are dropped. Returns every finite
/// point when there are no more than `cols·rows / 32` of them (few enough to draw each).
pub fn grid_indices(x: &[f64], y: &[f64], cols: usize, rows: usize) -> Vec<usize> {
    let n = x.len().min(y.len());
    let finite: Vec<usize> = (0..n).filter(|&i| x[i].is_finite() && y[i].is_finite()).collect();
    let (cols, rows) = (cols.max(1), rows.max(1));
    if finite.len() <= cols * rows / 32 {
        return finite;
    }
    let range = |v: &[f64]| {
        finite.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &i| (lo.min(v[i]), hi.max(v[i])))
    };
    let ((x0, x1), (y0, y1)) = (range(x), range(y));
    let cell = |v: f64, lo: f64, hi: f64, k: usize| -> usize {
        if hi > lo {
            (((v - lo) / (hi - lo)) * k as f64).floor().clamp(0.0, (k - 1) as f64) as usize
        } else {
            0
        }
    };
    let mut seen = vec![false; cols * rows];
    let mut out = Vec::new();
    for i in finite {
        let c = cell(y[i], y0, y1, rows) * cols + cell(x[i], x0, x1, cols);
        if !seen[c] {
            seen[c] = true;
            out.push(i);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn short_series_are_kept_whole() {
        let x: Vec<f64> = (0..40).map(f64::from).collect();
        assert_eq!(m4_indices(&x, &x, 10), (0..40).collect::<Vec<_>>());
    }

    #[test]
    fn m4_keeps_first_last_min_max_of_every_bucket() {
        // 1000 samples into 10 buckets of 100: a spike up at 150 and down at 420.
        let x: Vec<f64> = (0..1000).map(f64::from).collect();
        let mut y = vec![0.0; 1000];
        y[150] = 5.0;
        y[420] = -3.0;
        let idx = m4_indices(&x, &y, 10);
        assert!(idx.windows(2).all(|w| w[0] < w[1]));
        for b in 0..10 {
            let lo = b * 100;
            assert!(idx.contains(&lo) && idx.contains(&(lo + 99)), "bucket {b}");
        }
        assert!(idx.contains(&150) && idx.contains(&420));
        // Flat buckets keep first and last only (min = max = first), spiky ones one more.
        assert_eq!(idx.len(), 10 * 2 + 2);
    }

    #[test]
    fn buckets_follow_x_not_the_index() {
        // Dense samples in [0, 1), sparse ones in [1, 10]: the dense part falls in one bucket.
        let mut x: Vec<f64> = (0..900).map(|i| f64::from(i) / 900.0).collect();
        x.extend((0..100).map(|i| 1.0 + 9.0 * f64::from(i) / 99.0));
        let y: Vec<f64> = (0..1000).map(|i| f64::from(i % 7)).collect();
        let idx = m4_indices(&x, &y, 10);
        let first_bucket = idx.iter().filter(|&&i| x[i] < 1.0).count();
        assert!(first_bucket <= 4, "{first_bucket}");
    }

    #[test]
    fn union_keeps_each_series_extremes() {
        let x: Vec<f64> = (0..1000).map(f64::from).collect();
        let mut a = vec![0.0; 1000];
        let mut b = vec![0.0; 1000];
        a[333] = 1.0;
        b[777] = -1.0;
        let idx = union_indices(&x, &[&a, &b], 10);
        assert!(idx.contains(&333) && idx.contains(&777));
    }

    #[test]
    fn grid_keeps_one_point_per_occupied_cell() {
        // 10 000 points on a 100 × 100 lattice into a 10 × 10 grid: 100 cells, one point each.
        let x: Vec<f64> = (0..10_000).map(|i| f64::from(i % 100)).collect();
        let y: Vec<f64> = (0..10_000).map(|i| f64::from(i / 100)).collect();
        assert_eq!(grid_indices(&x[..3], &y[..3], 10, 10), vec![0, 1, 2]);
        let idx = grid_indices(&x, &y, 10, 10);
        assert_eq!(idx.len(), 100);
        assert_eq!(idx[0], 0);
        let mut cells: Vec<(usize, usize)> =
            idx.iter().map(|&i| ((x[i] / 10.0).min(9.0) as usize, (y[i] / 10.0).min(9.0) as usize)).collect();
        cells.sort_unstable();
        cells.dedup();
        assert_eq!(cells.len(), 100);
    }
}
