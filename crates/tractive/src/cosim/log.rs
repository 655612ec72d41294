//! The log of a co-simulation: every exchanged signal at every exchange, one row per exchange
//! (`time_s`, then one column per connected output, named `slave.signal`). [`MemoryLog`] keeps
//! the rows (tests, small runs); [`ParquetLog`] streams row groups of
//! [`crate::output::stream::ROWS_PER_GROUP`] rows to a Parquet file, so memory stays bounded
//! however long the run.

use crate::output::WriteError;

/// A column of the log: the signal's `slave.signal` name and unit.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LogColumn {
    /// `slave.signal` (or `time_s`).
    pub name: String,
    /// Unit text.
    pub unit: String,
}

/// Where the master writes each exchange's values.
pub trait ExchangeLog {
    /// Called once before the first row with the columns (`time_s` first).
    fn begin(&mut self, columns: &[LogColumn]) -> Result<(), WriteError>;
    /// One row: the exchange time, s, and the exchanged values in column order (after `time_s`).
    fn record(&mut self, time_s: f64, values: &[f64]) -> Result<(), WriteError>;
    /// Called once after the last row.
    fn finish(&mut self) -> Result<(), WriteError>;
}

/// No log.
impl ExchangeLog for () {
    fn begin(&mut self, _: &[LogColumn]) -> Result<(), WriteError> {
        Ok(())
    }
    fn record(&mut self, _: f64, _: &[f64]) -> Result<(), WriteError> {
        Ok(())
    }
    fn finish(&mut self) -> Result<(), WriteError> {
        Ok(())
    }
}

/// Every row in memory (`rows[k][0]` is the time).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct MemoryLog {
    /// The columns, `time_s` first.
    pub columns: Vec<LogColumn>,
    /// The rows, `time_s` first.
    pub rows: Vec<Vec<f64>>,
}

impl MemoryLog {
    /// The column `name`'s values, if logged.
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let k = self.columns.iter().position(|c| c.name == name)?;
        Some(self.rows.iter().map(|r| r[k]).collect())
    }
}

impl ExchangeLog for MemoryLog {
    fn begin(&mut self, columns: &[LogColumn]) -> Result<(), WriteError> {
        self.columns = columns.to_vec();
        Ok(())
    }
    fn record(&mut self, time_s: f64, values: &[f64]) -> Result<(), WriteError> {
        let mut row = Vec::with_capacity(values.len() + 1);
        row.push(time_s);
        row.extend_from_slice(values);
        self.rows.push(row);
        Ok(())
    }
    fn finish(&mut self) -> Result<(), WriteError> {
        Ok(())
    }
}

/// The log streamed to a Parquet file, one row group at a time.
#[cfg(feature = "parquet")]
pub struct ParquetLog {
    path: std::path::PathBuf,
    writer: Option<crate::output::parquet::GroupWriter>,
    buffer: Vec<Vec<f64>>,
}

#[cfg(feature = "parquet")]
impl std::fmt::Debug for ParquetLog {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "ParquetLog({})", self.path.display())
    }
}

#[cfg(feature = "parquet")]
impl ParquetLog {
    /// A log to be written to `path` (created at [`ExchangeLog::begin`]).
    pub fn new(path: impl Into<std::path::PathBuf>) -> Self {
        Self { path: path.into(), writer: None, buffer: Vec::new() }
    }

    fn flush(&mut self) -> Result<(), WriteError> {
        if self.buffer.first().is_some_and(|c| !c.is_empty()) {
            if let Some(w) = &mut self.writer {
                w.write_group(&self.buffer)?;
            }
            self.buffer.iter_mut().for_each(Vec::clear);
        }
        Ok(())
    }
}

#[cfg(feature = "parquet")]
impl ExchangeLog for ParquetLog {
    fn begin(&mut self, columns: &[LogColumn]) -> Result<(), WriteError> {
        let cols: Vec<(&str, &str, &str)> =
            columns.iter().map(|c| (c.name.as_str(), c.unit.as_str(), "exchanged signal")).collect();
        self.writer = Some(crate::output::parquet::GroupWriter::create_columns(&self.path, &cols)?);
        let rows = crate::output::stream::ROWS_PER_GROUP;
        self.buffer = columns.iter().map(|_| Vec::with_capacity(rows)).collect();
        Ok(())
    }
    fn record(&mut self, time_s: f64, values: &[f64]) -> Result<(), WriteError> {
        self.buffer[0].push(time_s);
        for (c, v) in self.buffer[1..].iter_mut().zip(values) {
            c.push(*v);
        }
        if self.buffer[0].len() >= crate::output::stream::ROWS_PER_GROUP {
            self.flush()?;
        }
        Ok(())
    }
    fn finish(&mut self) -> Result<(), WriteError> {
        self.flush()?;
        match self.writer.take() {
            Some(w) => w.close(None),
            None => Ok(()),
        }
    }
}
