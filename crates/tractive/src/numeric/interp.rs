//! Linear interpolation: the fraction of a segment a point lies at, the value that far between
//! two ends, and the segment of a strictly increasing axis a point falls in.
//!
//! `lerp(a, b, f) = a + f·(b − a)` is exact at `f = 0` (returns `a`) and, for `f` in `[0, 1]`,
//! lies between `a` and `b` to rounding; `fraction(x, x₀, x₁) = (x − x₀)/(x₁ − x₀)` is 0 at `x₀`
//! and 1 at `x₁`. [`segment`] is a binary search (`O(log n)`); callers that step forwards in time
//! keep their own cursor and call it only when they leave the segment they were in.

/// `a + f·(b − a)`: `a` at `f = 0`, `b` at `f = 1` (to rounding), linear between.
#[inline(always)]
pub(crate) fn lerp(a: f64, b: f64, f: f64) -> f64 {
    a + f * (b - a)
}

/// The fraction `(x − x₀)/(x₁ − x₀)` of the segment `[x₀, x₁]` (`x₀ ≠ x₁`) at which `x` lies.
#[inline(always)]
pub(crate) fn fraction(x: f64, x0: f64, x1: f64) -> f64 {
    (x - x0) / (x1 - x0)
}

/// Where `x` lies on a strictly increasing axis `xs`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Segment {
    /// `x < xs[0]` (or NaN).
    Below,
    /// `xs[i] ≤ x < xs[i + 1]`.
    Inside(usize),
    /// `x ≥ xs[n − 1]`.
    Above,
}

/// The segment of `xs` (strictly increasing, non-empty) that holds `x`, by binary search.
#[inline]
pub(crate) fn segment(xs: &[f64], x: f64) -> Segment {
    match xs.partition_point(|&v| v <= x) {
        0 => Segment::Below,
        k if k == xs.len() => Segment::Above,
        k => Segment::Inside(k - 1),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lerp_and_fraction_by_hand() {
        assert_eq!(lerp(2.0, 6.0, 0.0), 2.0);
        assert_eq!(lerp(2.0, 6.0, 0.25), 3.0);
        assert_eq!(lerp(2.0, 6.0, 1.0), 6.0);
        assert_eq!(lerp(-1.0, 1.0, 0.75), 0.5);
        assert_eq!(fraction(1.5, 1.0, 3.0), 0.25);
        assert_eq!(fraction(3.0, 1.0, 3.0), 1.0);
        // y = 10 + 4·(x − 1) on [1, 3], at x = 2.5: 16.
        assert_eq!(lerp(10.0, 18.0, fraction(2.5, 1.0, 3.0)), 16.0);
    }

    #[test]
    fn segments_of_an_axis() {
        let xs = [0.0, 1.0, 2.5, 4.0];
        assert_eq!(segment(&xs, -0.1), Segment::Below);
        assert_eq!(segment(&xs, f64::NAN), Segment::Below);
        assert_eq!(segment(&xs, 0.0), Segment::Inside(0));
        assert_eq!(segment(&xs, 0.99), Segment::Inside(0));
        assert_eq!(segment(&xs, 1.0), Segment::Inside(1));
        assert_eq!(segment(&xs, 3.9), Segment::Inside(2));
        assert_eq!(segment(&xs, 4.0), Segment::Above);
        assert_eq!(segment(&[1.0], 1.0), Segment::Above);
        assert_eq!(segment(&[1.0], 0.5), Segment::Below);
    }
}
