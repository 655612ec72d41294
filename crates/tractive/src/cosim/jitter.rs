//! Timing statistics of a wall-clock run: how late each exchange started behind its release time
//! (the jitter), and how long each exchange took. Samples go into a fixed histogram of 1 µs bins
//! up to 10 ms (allocated once, so recording in the loop never allocates); the mean and the
//! maximum are exact, the percentiles are the upper edges of their bins (to 1 µs).

/// Width of a histogram bin, s.
pub const BIN_S: f64 = 1e-6;
/// Bins up to 10 ms; later samples count in the overflow (and still in the mean and maximum).
pub const BINS: usize = 10_000;

/// A histogram of durations with exact count, mean and maximum.
#[derive(Debug, Clone, PartialEq)]
pub struct Histogram {
    counts: Vec<u64>,
    overflow: u64,
    samples: u64,
    sum_s: f64,
    max_s: f64,
}

impl Default for Histogram {
    fn default() -> Self {
        Self { counts: vec![0; BINS], overflow: 0, samples: 0, sum_s: 0.0, max_s: 0.0 }
    }
}

impl Histogram {
    /// Counts one duration `d_s`, s (negative values count as 0).
    #[inline]
    pub fn record(&mut self, d_s: f64) {
        let d = d_s.max(0.0);
        let bin = (d / BIN_S) as usize;
        match self.counts.get_mut(bin) {
            Some(c) => *c += 1,
            None => self.overflow += 1,
        }
        self.samples += 1;
        self.sum_s += d;
        self.max_s = self.max_s.max(d);
    }

    /// The statistics so far.
    pub fn stats(&self) -> TimingStats {
        let mean_s = if self.samples > 0 { self.sum_s / self.samples as f64 } else { 0.0 };
        TimingStats {
            samples: self.samples,
            mean_s,
            p50_s: self.quantile(0.50),
            p99_s: self.quantile(0.99),
            max_s: self.max_s,
            overflow: self.overflow,
        }
    }

    /// The smallest bin's upper edge below which at least `q` of the samples lie, s (the maximum
    /// when that lies in the overflow; 0 with no samples).
    pub fn quantile(&self, q: f64) -> f64 {
        if self.samples == 0 {
            return 0.0;
        }
        let need = (q * self.samples as f64).ceil().max(1.0) as u64;
        let mut seen = 0;
        for (i, c) in self.counts.iter().enumerate() {
            seen += c;
            if seen >= need {
                return ((i + 1) as f64 * BIN_S).min(self.max_s.max(BIN_S * i as f64));
            }
        }
        self.max_s
    }

    /// The counts in bins of `width_s` (a whole number of 1 µs bins, at least one) from 0 to the
    /// maximum, then the overflow: for a plot or a report.
    pub fn coarse(&self, width_s: f64) -> Vec<u64> {
        let per = ((width_s / BIN_S).round() as usize).max(1);
        let last = ((self.max_s / BIN_S) as usize).min(BINS - 1);
        let mut out: Vec<u64> = self.counts[..=last].chunks(per).map(|c| c.iter().sum()).collect();
        out.push(self.overflow);
        out
    }
}

/// Summary statistics of a duration, s.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct TimingStats {
    /// Samples counted.
    pub samples: u64,
    /// Mean, s.
    pub mean_s: f64,
    /// Median (to the bin's upper edge), s.
    pub p50_s: f64,
    /// 99th percentile (to the bin's upper edge), s.
    pub p99_s: f64,
    /// Maximum, s.
    pub max_s: f64,
    /// Samples beyond the histogram's 10 ms.
    pub overflow: u64,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percentiles_of_a_known_set() {
        let mut h = Histogram::default();
        // 0.5 µs … 99.5 µs, one each: p50 is the 50th sample (49.5 µs → bin 50 µs).
        for i in 0..100 {
            h.record((i as f64 + 0.5) * 1e-6);
        }
        let s = h.stats();
        assert_eq!(s.samples, 100);
        assert!((s.mean_s - 50e-6).abs() < 1e-12);
        assert!((s.p50_s - 50e-6).abs() < 1e-12, "{}", s.p50_s);
        assert!((s.p99_s - 99e-6).abs() < 1e-12, "{}", s.p99_s);
        assert!((s.max_s - 99.5e-6).abs() < 1e-15);
        assert_eq!(h.coarse(10e-6), vec![10; 10].into_iter().chain([0]).collect::<Vec<_>>());
    }

    #[test]
    fn overflow_counts_and_max_is_exact() {
        let mut h = Histogram::default();
        h.record(0.5);
        h.record(-1.0);
        let s = h.stats();
        assert_eq!((s.samples, s.overflow), (2, 1));
        assert_eq!(s.max_s, 0.5);
        assert_eq!(s.p99_s, 0.5);
    }
}
