//! Time series as CSV: one header row of signal names (units in the names), one row per sample.

use std::io::Write;
use std::path::Path;

use super::{WriteError, write_atomically};
use crate::sim::TimeSeries;

/// Writes the series to `w` as CSV.
pub fn write_csv<W: Write>(series: &TimeSeries, w: W) -> Result<(), String> {
    let cols: Vec<_> = series.columns().map(|(s, c)| (s.name, c)).collect();
    write_columns_csv(&cols, w)
}

/// Writes named columns of equal length to `w` as CSV.
pub fn write_columns_csv<W: Write>(columns: &[(&str, &[f64])], w: W) -> Result<(), String> {
    let mut wr = ::csv::Writer::from_writer(w);
    wr.write_record(columns.iter().map(|(name, _)| *name)).map_err(|e| e.to_string())?;
    let len = columns.first().map_or(0, |(_, c)| c.len());
    let mut row = Vec::with_capacity(columns.len());
    for i in 0..len {
        row.clear();
        row.extend(columns.iter().map(|(_, c)| format!("{}", c[i])));
        wr.write_record(&row).map_err(|e| e.to_string())?;
    }
    wr.flush().map_err(|e| e.to_string())
}

/// Writes the series to a CSV file atomically.
pub fn write_csv_file(series: &TimeSeries, path: &Path) -> Result<(), WriteError> {
    write_atomically(path, |w| write_csv(series, w))
}
