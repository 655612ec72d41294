//! Where a sweep's rows go. The runner hands a sink one part at a time, in order; a sink that
//! already holds the first parts of the same sweep (an interrupted run) says so in
//! [`SweepSink::begin`] and the runner starts after them.

use super::SweepError;
use super::runner::{SweepHeader, SweepReport, SweepRow};

#[cfg(feature = "parquet")]
pub use super::folder::ParquetSink;

/// A receiver of a sweep's rows, part by part.
pub trait SweepSink {
    /// Called once before any run; returns how many parts of this sweep the sink already holds
    /// (parts `0..n` are skipped).
    fn begin(&mut self, header: &SweepHeader) -> Result<usize, SweepError>;
    /// Part `part`'s rows, in run order.
    fn write_part(&mut self, part: usize, rows: &[SweepRow]) -> Result<(), SweepError>;
    /// After the last part.
    fn finish(&mut self, report: &SweepReport) -> Result<(), SweepError>;
}

/// Keeps every row in memory (for a binding that returns a table, and for tests).
#[derive(Debug, Clone, Default)]
pub struct MemorySink {
    /// The header the sweep began with.
    pub header: Option<SweepHeader>,
    /// Every row, in run order.
    pub rows: Vec<SweepRow>,
}

impl SweepSink for MemorySink {
    fn begin(&mut self, header: &SweepHeader) -> Result<usize, SweepError> {
        self.header = Some(header.clone());
        Ok(0)
    }

    fn write_part(&mut self, _part: usize, rows: &[SweepRow]) -> Result<(), SweepError> {
        self.rows.extend_from_slice(rows);
        Ok(())
    }

    fn finish(&mut self, _report: &SweepReport) -> Result<(), SweepError> {
        Ok(())
    }
}
