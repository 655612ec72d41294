//! Reading a sampled signal (a cycle's speed or grade) at non-decreasing times in O(1) per
//! query: the cursor remembers its segment and moves forward, where a table look-up would search
//! again. Linear between samples, held beyond the ends, as [`crate::table::Table1`].

use crate::numeric::interp::{fraction, lerp};

/// A forward-moving reader of `y(t)` sampled at strictly increasing `t`.
#[derive(Debug, Clone)]
pub struct Cursor<'a> {
    t: &'a [f64],
    y: &'a [f64],
    segment: usize,
}

impl<'a> Cursor<'a> {
    /// A cursor at the start of `(t, y)`: equal, non-empty lengths, `t` strictly increasing (as a
    /// validated [`super::DriveCycle`]'s columns are).
    pub fn new(t: &'a [f64], y: &'a [f64]) -> Self {
        debug_assert!(!t.is_empty() && t.len() == y.len());
        Self { t, y, segment: 0 }
    }

    /// A cursor on `(t, y)` that resumes at `segment` (from [`Self::segment`]): a reader that
    /// cannot keep the borrow between calls (a co-simulation slave owning its cycle).
    pub fn resume(t: &'a [f64], y: &'a [f64], segment: usize) -> Self {
        debug_assert!(!t.is_empty() && t.len() == y.len());
        Self { t, y, segment }
    }

    /// The segment the last read fell in.
    pub fn segment(&self) -> usize {
        self.segment
    }

    /// `y` at time `x`, linear between samples and held beyond the ends. Cheapest when `x` does
    /// not decrease from one call to the next; a step back restarts the search from the start.
    #[inline]
    pub fn at(&mut self, x: f64) -> f64 {
        let (t, i) = (self.t, self.segment);
        // Still inside the segment of the last call: the usual case in a simulation loop.
        if let (Some(&t0), Some(&t1)) = (t.get(i), t.get(i + 1))
            && t0 <= x
            && x < t1
        {
            return self.interpolate(i, x);
        }
        self.seek(x)
    }

    #[inline(always)]
    fn interpolate(&self, i: usize, x: f64) -> f64 {
        let (t, y) = (self.t, self.y);
        lerp(y[i], y[i + 1], fraction(x, t[i], t[i + 1]))
    }

    fn seek(&mut self, x: f64) -> f64 {
        let (t, y) = (self.t, self.y);
        let n = t.len();
        if x <= t[0] || x.is_nan() {
            return y[0];
        }
        if x >= t[n - 1] {
            return y[n - 1];
        }
        let mut i = self.segment.min(n - 2);
        if x < t[i] {
            i = 0;
        }
        while t[i + 1] <= x {
            i += 1;
        }
        self.segment = i;
        self.interpolate(i, x)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::table::Table1;

    #[test]
    fn reads_what_the_table_reads_forwards_and_backwards() {
        let t = [0.0, 1.0, 2.5, 4.0, 10.0];
        let y = [0.0, 2.0, 2.0, -1.0, 3.0];
        let table = Table1::new("y", t.to_vec(), y.to_vec()).unwrap();
        let mut c = Cursor::new(&t, &y);
        let forward: Vec<f64> = (-10..=120).map(|k| f64::from(k) * 0.1).collect();
        for &x in forward.iter().chain(forward.iter().rev()) {
            assert!((c.at(x) - table.eval(x)).abs() < 1e-14, "at {x}: {} vs {}", c.at(x), table.eval(x));
        }
        assert_eq!(c.at(f64::NAN), 0.0);
        let one = Cursor::new(&[5.0], &[7.0]).at(6.0);
        assert_eq!(one, 7.0);
    }
}
