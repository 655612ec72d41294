//! Small interpolation tables: 1-D `y(x)` and 2-D `z(x, y)`, linear between breakpoints and
//! clamped at the ends.
//!
//! Written here rather than taken from `ninterp` because the hot loop looks up a handful of small
//! tables per step and must not allocate or go through `ndarray` views; see
//! `docs/adr/0002-interpolation.md`. Axes are validated strictly increasing on construction, so a
//! lookup cannot fail.

use crate::numeric::interp::{Segment, fraction, lerp, segment};
use crate::params::ParamError;

/// A strictly increasing axis with a bucket index for constant-time lookup: the range is cut
/// into `4·n` equal buckets, each remembering the segment its left edge falls in, so a lookup is
/// one multiply plus, on average, less than one step of linear search.
#[derive(Debug, Clone, PartialEq)]
struct Axis {
    xs: Vec<f64>,
    /// `xs[0]` and `xs[n − 1]` (no bounds check in a lookup).
    x0: f64,
    x_last: f64,
    inv_bucket_width: f64,
    bucket_segment: Vec<u32>,
    /// `bucket_segment.len() − 1`.
    last_bucket: usize,
}

impl Axis {
    fn new(field: &str, xs: Vec<f64>) -> Result<Self, ParamError> {
        check_axis(field, &xs)?;
        let n = xs.len();
        if n < 2 {
            return Ok(Self::single(xs[0]));
        }
        let buckets = 4 * n;
        let (x0, x1) = (xs[0], xs[n - 1]);
        let width = (x1 - x0) / buckets as f64;
        let bucket_segment = (0..buckets)
            .map(|b| {
                let left = x0 + b as f64 * width;
                let i = match segment(&xs, left) {
                    Segment::Below => 0,
                    Segment::Inside(i) => i,
                    Segment::Above => n - 2,
                };
                i as u32
            })
            .collect();
        Ok(Self {
            x0,
            x_last: x1,
            inv_bucket_width: 1.0 / width,
            bucket_segment,
            last_bucket: buckets - 1,
            xs,
        })
    }

    /// The axis of one point.
    fn single(x0: f64) -> Self {
        Self { xs: vec![x0], x0, x_last: x0, inv_bucket_width: 0.0, bucket_segment: vec![0], last_bucket: 0 }
    }

    /// Segment `i` and fraction `f` in `[0, 1)` with `x ≈ xs[i] + f·(xs[i+1] − xs[i])`, clamped:
    /// below the axis `(0, 0)`, above it `(n − 1, 0)`; NaN clamps to the first point.
    #[inline]
    fn locate(&self, x: f64) -> (usize, f64) {
        // Below the axis or NaN; a one-point axis lands in the next test.
        if x <= self.x0 || x.is_nan() {
            return (0, 0.0);
        }
        if x >= self.x_last {
            return (self.xs.len() - 1, 0.0);
        }
        let i = self.segment(x);
        (i, fraction(x, self.xs[i], self.xs[i + 1]))
    }

    /// The segment `i` with `xs[i] ≤ x < xs[i + 1]`, for `xs[0] < x < xs[n − 1]`.
    #[inline]
    fn segment(&self, x: f64) -> usize {
        let xs = &self.xs;
        // `x` is inside the axis, so the bucket number is finite, ≥ 0 and (a table has fewer than
        // 2³⁰ points) below 2³²: the narrower conversion gives the same number for fewer
        // instructions than a saturating one to `usize`.
        let b = (((x - self.x0) * self.inv_bucket_width) as u32 as usize).min(self.last_bucket);
        let mut i = self.bucket_segment[b] as usize;
        while xs[i + 1] <= x {
            i += 1;
        }
        i
    }
}

/// The longest table [`Table1::eval_scan`] scans, points.
pub const SCAN_MAX_POINTS: usize = 32;

/// A 1-D table `y(x)`, piecewise linear, clamped outside `[x_0, x_n]`. Its lookup keeps a form of
/// its own rather than `numeric::interp::lerp`: `y[i] + slope[i]·(x − x[i])` with the slope stored
/// per segment, one multiply where the shared form divides (tables are read several times a step).
#[derive(Debug, Clone, PartialEq)]
pub struct Table1 {
    x: Axis,
    y: Vec<f64>,
    /// Slope of each segment, `(y[i+1] − y[i])/(x[i+1] − x[i])` (one multiply per lookup).
    slope: Vec<f64>,
}

impl Table1 {
    /// Builds a table after checking that `x` is finite and strictly increasing, that `x` and `y`
    /// have the same length (at least one point), and that `y` is finite. `field` names the table
    /// in errors (e.g. `battery.cell.ocv`).
    pub fn new(field: &str, x: Vec<f64>, y: Vec<f64>) -> Result<Self, ParamError> {
        if x.is_empty() {
            return Err(ParamError::invalid(field, "the table has no points"));
        }
        if x.len() != y.len() {
            return Err(ParamError::invalid(
                field,
                format!("{} breakpoints but {} values", x.len(), y.len()),
            ));
        }
        for (i, v) in y.iter().enumerate() {
            if !v.is_finite() {
                return Err(ParamError::NotFinite { field: format!("{field}[{i}]") });
            }
        }
        let slope = x.windows(2).zip(y.windows(2)).map(|(x, y)| (y[1] - y[0]) / (x[1] - x[0])).collect();
        Ok(Self { x: Axis::new(field, x)?, y, slope })
    }

    /// A table holding one constant value.
    pub fn constant(value: f64) -> Self {
        Self { x: Axis::single(0.0), y: vec![value], slope: Vec::new() }
    }

    /// The breakpoints.
    pub fn x(&self) -> &[f64] {
        &self.x.xs
    }

    /// The values at the breakpoints.
    pub fn y(&self) -> &[f64] {
        &self.y
    }

    /// Interpolates `y` at `x`, clamping outside the table.
    #[inline(always)]
    pub fn eval(&self, x: f64) -> f64 {
        let xs = &self.x.xs;
        let n = xs.len();
        // NaN too gives the first value, as `locate` does.
        if x <= xs[0] || x.is_nan() {
            return self.y[0];
        }
        if x >= xs[n - 1] {
            return self.y[n - 1];
        }
        let i = self.x.segment(x);
        self.y[i] + self.slope[i] * (x - xs[i])
    }

    /// As [`Self::eval`], bit for bit (the same segment, the same formula), with the segment found
    /// by a scan of comparisons instead of the bucket index: for a short table whose argument
    /// moves little from call to call, such as the OCV over the SOC. The scan's branches are
    /// predicted, so the loads of the segment do not wait for `x`; the bucket index is computed
    /// from `x` and its load must. The SOC is the one quantity a quasi-static run carries from
    /// step to step (SOC → OCV → current → SOC), so that wait is on the run's critical path.
    /// Tables longer than [`SCAN_MAX_POINTS`] take [`Self::eval`].
    #[inline(always)]
    pub fn eval_scan(&self, x: f64) -> f64 {
        let xs = &self.x.xs;
        let n = xs.len();
        if n > SCAN_MAX_POINTS {
            return self.eval(x);
        }
        if x <= xs[0] || x.is_nan() {
            return self.y[0];
        }
        if x >= xs[n - 1] {
            return self.y[n - 1];
        }
        // xs[0] < x < xs[n − 1]: the segment i with xs[i] ≤ x < xs[i + 1], from the top (a
        // discharge moves down the table).
        let mut i = n - 2;
        while xs[i] > x {
            i -= 1;
        }
        self.y[i] + self.slope[i] * (x - xs[i])
    }

    /// The smallest and largest value in the table.
    pub fn value_range(&self) -> (f64, f64) {
        self.y.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| (lo.min(v), hi.max(v)))
    }
}

/// A 2-D table `z(x, y)` on a rectangular grid, bilinear, clamped outside the grid.
/// `z` is stored row-major: one row per `x` breakpoint, one column per `y` breakpoint.
#[derive(Debug, Clone, PartialEq)]
pub struct Table2 {
    x: Axis,
    y: Axis,
    z: Vec<f64>,
}

impl Table2 {
    /// Builds a grid table after checking both axes and that `z` has `x.len()` rows of
    /// `y.len()` finite values.
    pub fn new(field: &str, x: Vec<f64>, y: Vec<f64>, z: Vec<Vec<f64>>) -> Result<Self, ParamError> {
        if x.is_empty() || y.is_empty() {
            return Err(ParamError::invalid(field, "the table has an empty axis"));
        }
        let x_axis = Axis::new(&format!("{field} (first axis)"), x.clone())?;
        let y_axis = Axis::new(&format!("{field} (second axis)"), y.clone())?;
        if z.len() != x.len() {
            return Err(ParamError::invalid(
                field,
                format!("{} rows of values for {} first-axis breakpoints", z.len(), x.len()),
            ));
        }
        let mut flat = Vec::with_capacity(x.len() * y.len());
        for (i, row) in z.iter().enumerate() {
            if row.len() != y.len() {
                return Err(ParamError::invalid(
                    field,
                    format!("row {i} has {} values, the second axis {}", row.len(), y.len()),
                ));
            }
            for (j, v) in row.iter().enumerate() {
                if !v.is_finite() {
                    return Err(ParamError::NotFinite { field: format!("{field}[{i}][{j}]") });
                }
                flat.push(*v);
            }
        }
        Ok(Self { x: x_axis, y: y_axis, z: flat })
    }

    /// First-axis breakpoints.
    pub fn x(&self) -> &[f64] {
        &self.x.xs
    }

    /// Second-axis breakpoints.
    pub fn y(&self) -> &[f64] {
        &self.y.xs
    }

    /// The value at grid point `(i, j)`.
    pub fn at(&self, i: usize, j: usize) -> f64 {
        self.z[i * self.y.xs.len() + j]
    }

    /// Iterates over all grid values.
    pub fn values(&self) -> impl Iterator<Item = f64> + '_ {
        self.z.iter().copied()
    }

    /// Bilinear interpolation at `(x, y)`, clamped to the grid.
    #[inline]
    pub fn eval(&self, x: f64, y: f64) -> f64 {
        let (i, fx) = self.x.locate(x);
        let (j, fy) = self.y.locate(y);
        let n = self.y.xs.len();
        // The cell's corners from its first: one column on (`dj`) and one row on (`di`), or none
        // where the point is on a breakpoint (fraction 0).
        let k = i * n + j;
        let dj = usize::from(fy != 0.0);
        let di = if fx == 0.0 { 0 } else { n };
        let q = &self.z[k..=k + di + dj];
        lerp(lerp(q[0], q[dj], fy), lerp(q[di], q[di + dj], fy), fx)
    }
}

fn check_axis(field: &str, x: &[f64]) -> Result<(), ParamError> {
    for (i, v) in x.iter().enumerate() {
        if !v.is_finite() {
            return Err(ParamError::NotFinite { field: format!("{field}[{i}]") });
        }
    }
    if let Some(i) = x.windows(2).position(|w| w[1] <= w[0]) {
        return Err(ParamError::invalid(
            field,
            format!(
                "breakpoints must be strictly increasing, but [{i}] = {} is followed by {}",
                x[i],
                x[i + 1]
            ),
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_d_interpolates_and_clamps() {
        let t = Table1::new("t", vec![0.0, 1.0, 3.0], vec![10.0, 20.0, 0.0]).unwrap();
        assert_eq!(t.eval(-1.0), 10.0);
        assert_eq!(t.eval(0.5), 15.0);
        assert_eq!(t.eval(2.0), 10.0);
        assert_eq!(t.eval(3.0), 0.0);
        assert_eq!(t.eval(9.0), 0.0);
    }

    #[test]
    fn long_axis_uses_binary_search_with_the_same_answer() {
        let x: Vec<f64> = (0..100).map(f64::from).collect();
        let y: Vec<f64> = x.iter().map(|v| v * v).collect();
        let t = Table1::new("t", x, y).unwrap();
        assert!((t.eval(10.5) - 110.5).abs() < 1e-12);
        assert_eq!(t.eval(99.0), 9801.0);
    }

    #[test]
    fn bucket_lookup_agrees_with_a_plain_search_on_uneven_axes() {
        let x = vec![0.0, 0.05, 0.1, 0.2, 0.3, 0.31, 0.32, 0.7, 0.9, 1.0];
        let y: Vec<f64> = x.iter().map(|v: &f64| v.sin() * 7.0 + v * v).collect();
        let t = Table1::new("t", x.clone(), y.clone()).unwrap();
        for k in 0..=10_000 {
            let q = -0.1 + 1.2 * f64::from(k) / 10_000.0;
            let i = x.partition_point(|&b| b <= q).clamp(1, x.len() - 1) - 1;
            let expected = if q <= 0.0 {
                y[0]
            } else if q >= 1.0 {
                y[9]
            } else {
                y[i] + (q - x[i]) / (x[i + 1] - x[i]) * (y[i + 1] - y[i])
            };
            assert!((t.eval(q) - expected).abs() < 1e-12, "at {q}");
        }
    }

    #[test]
    fn the_scan_finds_the_bucket_lookups_value_bit_for_bit() {
        let x = vec![0.0, 0.05, 0.1, 0.2, 0.3, 0.31, 0.32, 0.7, 0.9, 1.0];
        let y: Vec<f64> = x.iter().map(|v: &f64| v.sin() * 7.0 + v * v).collect();
        let t = Table1::new("t", x, y).unwrap();
        for k in 0..=20_000 {
            let q = -0.1 + 1.2 * f64::from(k) / 20_000.0;
            assert_eq!(t.eval_scan(q).to_bits(), t.eval(q).to_bits(), "at {q}");
        }
        for q in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 0.05, 0.3100000000000001] {
            assert_eq!(t.eval_scan(q).to_bits(), t.eval(q).to_bits(), "at {q}");
        }
        assert_eq!(Table1::constant(3.0).eval_scan(0.5), 3.0);
    }

    #[test]
    fn two_d_is_bilinear() {
        let t =
            Table2::new("m", vec![0.0, 2.0], vec![0.0, 1.0], vec![vec![0.0, 1.0], vec![2.0, 3.0]]).unwrap();
        // z = x + y on this grid is reproduced exactly by bilinear interpolation.
        for (x, y) in [(0.5, 0.25), (1.0, 0.5), (1.9, 0.9)] {
            assert!((t.eval(x, y) - (x + y)).abs() < 1e-12);
        }
        assert_eq!(t.eval(5.0, 5.0), 3.0);
    }

    #[test]
    fn bad_axes_are_rejected_with_the_field_name() {
        let e = Table1::new("battery.cell.ocv", vec![0.0, 0.0], vec![1.0, 2.0]).unwrap_err();
        assert!(e.to_string().contains("battery.cell.ocv"), "{e}");
        let e = Table1::new("t", vec![0.0, f64::NAN], vec![1.0, 2.0]).unwrap_err();
        assert!(matches!(e, ParamError::NotFinite { .. }));
        assert!(Table2::new("m", vec![0.0], vec![0.0, 1.0], vec![vec![1.0]]).is_err());
    }
}
