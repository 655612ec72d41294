//! A time series written as the rows arrive: a [`Recorder`] that streams CSV rows and Parquet
//! row groups of [`ROWS_PER_GROUP`] rows to their files, so a run's memory does not grow with its
//! length (a 10-million-row run held every row twice, 4.6 GB, before). The files are the same
//! as [`super::csv::write_csv`] and [`super::parquet::write_parquet_file`] write from a whole
//! [`crate::sim::TimeSeries`]; the summary JSON reaches the Parquet metadata at [`SeriesWriter::finish`].
//!
//! The files are written in place: give paths inside a staging folder that is renamed into place
//! when whole (the CLI's `outputs.rs`), or remove them on error.

use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use super::WriteError;
use crate::sim::{Recorder, Signal, StepRecord};

/// Rows per Parquet row group (and per CSV flush): 65 536 rows of 34 columns are 18 MB.
pub const ROWS_PER_GROUP: usize = 65_536;

/// Which files to stream, by path.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct StreamTargets {
    /// The CSV file, if any.
    pub csv: Option<PathBuf>,
    /// The Parquet file, if any.
    pub parquet: Option<PathBuf>,
}

/// Streams every recorded row to CSV and/or Parquet. A write error stops the writing and is
/// returned by [`Self::finish`] (a [`Recorder`] cannot fail mid-run).
pub struct SeriesWriter {
    signals: Vec<&'static Signal>,
    csv: Option<(PathBuf, ::csv::Writer<BufWriter<File>>)>,
    #[cfg(feature = "parquet")]
    parquet: Option<super::parquet::GroupWriter>,
    /// Parquet columns of the row group being filled.
    buffer: Vec<Vec<f64>>,
    error: Option<WriteError>,
    rows: usize,
    rows_per_group: usize,
    cell: String,
}

impl std::fmt::Debug for SeriesWriter {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "SeriesWriter({} rows, {} signals)", self.rows, self.signals.len())
    }
}

impl SeriesWriter {
    /// Creates the files of `targets` for `signals` (their columns, in order) and writes the CSV
    /// header.
    pub fn create(signals: &[&'static Signal], targets: &StreamTargets) -> Result<Self, WriteError> {
        let err = |p: &Path, e: String| WriteError { path: p.display().to_string(), message: e };
        let csv = match &targets.csv {
            Some(p) => {
                let file = File::create(p).map_err(|e| err(p, e.to_string()))?;
                let mut w = ::csv::Writer::from_writer(BufWriter::new(file));
                w.write_record(signals.iter().map(|s| s.name)).map_err(|e| err(p, e.to_string()))?;
                Some((p.clone(), w))
            }
            None => None,
        };
        #[cfg(feature = "parquet")]
        let parquet = match &targets.parquet {
            Some(p) => Some(super::parquet::GroupWriter::create(p, signals)?),
            None => None,
        };
        #[cfg(not(feature = "parquet"))]
        if let Some(p) = &targets.parquet {
            return Err(err(p, "this build has no Parquet output (feature `parquet`)".into()));
        }
        let buffer = if targets.parquet.is_some() {
            signals.iter().map(|_| Vec::with_capacity(ROWS_PER_GROUP)).collect()
        } else {
            Vec::new()
        };
        Ok(Self {
            signals: signals.to_vec(),
            csv,
            #[cfg(feature = "parquet")]
            parquet,
            buffer,
            error: None,
            rows: 0,
            rows_per_group: ROWS_PER_GROUP,
            cell: String::new(),
        })
    }

    /// The same writing Parquet row groups of `rows` rows (at least 1; default [`ROWS_PER_GROUP`]).
    pub fn with_rows_per_group(mut self, rows: usize) -> Self {
        self.rows_per_group = rows.clamp(1, ROWS_PER_GROUP);
        self
    }

    /// Rows recorded so far.
    pub fn rows(&self) -> usize {
        self.rows
    }

    fn write_row(&mut self, step: &StepRecord) -> Result<(), WriteError> {
        if let Some((path, w)) = &mut self.csv {
            let mut record = ::csv::ByteRecord::new();
            for s in &self.signals {
                use std::fmt::Write as _;
                self.cell.clear();
                let _ = write!(self.cell, "{}", s.value(step));
                record.push_field(self.cell.as_bytes());
            }
            w.write_byte_record(&record)
                .map_err(|e| WriteError { path: path.display().to_string(), message: e.to_string() })?;
        }
        if !self.buffer.is_empty() {
            for (col, s) in self.buffer.iter_mut().zip(&self.signals) {
                col.push(s.value(step));
            }
            if self.buffer[0].len() >= self.rows_per_group {
                self.flush_group()?;
            }
        }
        Ok(())
    }

    fn flush_group(&mut self) -> Result<(), WriteError> {
        #[cfg(feature = "parquet")]
        if let Some(p) = &mut self.parquet {
            p.write_group(&self.buffer)?;
        }
        for c in &mut self.buffer {
            c.clear();
        }
        Ok(())
    }

    /// Writes what is left, `summary_json` into the Parquet metadata, and closes the files;
    /// returns the rows written, or the first error.
    pub fn finish(mut self, summary_json: Option<&str>) -> Result<usize, WriteError> {
        if let Some(e) = self.error.take() {
            return Err(e);
        }
        if !self.buffer.is_empty() && !self.buffer[0].is_empty() {
            self.flush_group()?;
        }
        if let Some((path, w)) = self.csv.take() {
            let err = |e: String| WriteError { path: path.display().to_string(), message: e };
            let buf = w.into_inner().map_err(|e| err(e.to_string()))?;
            let file = buf.into_inner().map_err(|e| err(e.to_string()))?;
            file.sync_all().map_err(|e| err(e.to_string()))?;
        }
        #[cfg(feature = "parquet")]
        if let Some(p) = self.parquet.take() {
            p.close(summary_json)?;
        }
        #[cfg(not(feature = "parquet"))]
        let _ = summary_json;
        Ok(self.rows)
    }
}

impl Recorder for SeriesWriter {
    fn record(&mut self, step: &StepRecord) {
        if self.error.is_some() {
            return;
        }
        match self.write_row(step) {
            Ok(()) => self.rows += 1,
            Err(e) => self.error = Some(e),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::{QuasiStatic, SIGNALS, TimeSeries};

    /// Streamed files equal the whole-series writers' byte for byte (CSV) and value for value
    /// (Parquet), across several row groups.
    #[test]
    fn streamed_files_equal_the_whole_series_files() {
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path();
        let v = crate::vehicle::Vehicle::load("bmw-i3").unwrap();
        let cycle = crate::cycle::DriveCycle::load("udds").unwrap().repeated(3).unwrap();
        let signals: Vec<&'static Signal> = SIGNALS.iter().collect();
        let targets = StreamTargets { csv: Some(d.join("s.csv")), parquet: Some(d.join("s.parquet")) };
        let mut sink = SeriesWriter::create(&signals, &targets).unwrap().with_rows_per_group(1000);
        let mut ts = TimeSeries::with_capacity(cycle.len());
        QuasiStatic::new(v, None).unwrap().run(&cycle, &mut (&mut sink, &mut ts));
        assert_eq!(sink.finish(Some("{\"k\": 1}")).unwrap(), ts.len());
        crate::output::csv::write_csv_file(&ts, &d.join("w.csv")).unwrap();
        assert!(std::fs::read(d.join("s.csv")).unwrap() == std::fs::read(d.join("w.csv")).unwrap());
        #[cfg(feature = "parquet")]
        {
            use parquet::file::reader::{FileReader, SerializedFileReader};
            use parquet::record::RowAccessor;
            let r = SerializedFileReader::new(File::open(d.join("s.parquet")).unwrap()).unwrap();
            let meta = r.metadata();
            assert_eq!(meta.file_metadata().num_rows() as usize, ts.len());
            assert_eq!(meta.num_row_groups(), ts.len().div_ceil(1000), "row groups streamed");
            let kv = meta.file_metadata().key_value_metadata().unwrap();
            assert!(
                kv.iter().any(|k| k.key == "tractive.summary" && k.value.as_deref() == Some("{\"k\": 1}"))
            );
            let soc = ts.column("soc").unwrap();
            let at = signals.iter().position(|s| s.name == "soc").unwrap();
            let mut got = Vec::new();
            for row in r.get_row_iter(None).unwrap() {
                got.push(row.unwrap().get_double(at).unwrap());
            }
            assert_eq!(got, soc);
        }
    }
}
