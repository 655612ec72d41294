//! Time series as Parquet (ZSTD): one `Float64` column per signal, its unit and description in
//! the field metadata (`unit`, `description`), the run's summary JSON in the file metadata
//! (`tractive.summary`). pandas, polars and pyarrow read it directly.

use std::collections::HashMap;
use std::path::Path;
use std::sync::Arc;

use arrow_array::{ArrayRef, Float64Array, RecordBatch};
use arrow_schema::{DataType, Field, Schema};
use parquet::arrow::ArrowWriter;
use parquet::basic::{Compression, ZstdLevel};
use parquet::file::metadata::KeyValue;
use parquet::file::properties::WriterProperties;

use super::{WriteError, write_atomically};
use crate::sim::{Signal, TimeSeries};

/// Writes the series to a Parquet file atomically; `summary_json` goes into the file metadata.
pub fn write_parquet_file(
    series: &TimeSeries,
    summary_json: Option<&str>,
    path: &Path,
) -> Result<(), WriteError> {
    let cols: Vec<_> = series.columns().map(|(s, c)| (s.name, s.unit, s.description, c)).collect();
    write_columns_parquet_file(&cols, summary_json, path)
}

/// The schema of `(name, unit, description)` columns: `Float64`, unit and description in the
/// field metadata.
fn schema<'a>(columns: impl Iterator<Item = (&'a str, &'a str, &'a str)>) -> Arc<Schema> {
    let fields: Vec<Field> = columns
        .map(|(name, unit, description)| {
            Field::new(name, DataType::Float64, false).with_metadata(HashMap::from([
                ("unit".to_owned(), unit.to_owned()),
                ("description".to_owned(), description.to_owned()),
            ]))
        })
        .collect();
    Arc::new(Schema::new(fields))
}

fn properties(summary_json: Option<&str>, rows_per_group: usize) -> WriterProperties {
    WriterProperties::builder()
        .set_compression(Compression::ZSTD(ZstdLevel::default()))
        .set_max_row_group_row_count(Some(rows_per_group))
        .set_key_value_metadata(
            summary_json.map(|s| vec![KeyValue::new("tractive.summary".to_owned(), s.to_owned())]),
        )
        .build()
}

/// A Parquet file written one row group at a time ([`super::stream::SeriesWriter`]): memory
/// holds one group, not the run.
pub struct GroupWriter {
    path: String,
    schema: Arc<Schema>,
    writer: ArrowWriter<std::io::BufWriter<std::fs::File>>,
}

impl GroupWriter {
    /// Creates `path` for `signals`' columns.
    pub fn create(path: &Path, signals: &[&'static Signal]) -> Result<Self, WriteError> {
        let cols: Vec<_> = signals.iter().map(|s| (s.name, s.unit, s.description)).collect();
        Self::create_columns(path, &cols)
    }

    /// Creates `path` for named columns `(name, unit, description)` (the co-simulation log).
    pub fn create_columns(path: &Path, columns: &[(&str, &str, &str)]) -> Result<Self, WriteError> {
        let shown = path.display().to_string();
        let err = |e: String| WriteError { path: shown.clone(), message: e };
        let file = std::fs::File::create(path).map_err(|e| err(e.to_string()))?;
        let schema = schema(columns.iter().copied());
        let props = properties(None, super::stream::ROWS_PER_GROUP);
        let writer = ArrowWriter::try_new(std::io::BufWriter::new(file), schema.clone(), Some(props))
            .map_err(|e| err(e.to_string()))?;
        Ok(Self { path: shown, schema, writer })
    }

    fn err(&self, e: impl std::fmt::Display) -> WriteError {
        WriteError { path: self.path.clone(), message: e.to_string() }
    }

    /// Writes one row group, a column per signal.
    pub fn write_group(&mut self, columns: &[Vec<f64>]) -> Result<(), WriteError> {
        let arrays: Vec<ArrayRef> =
            columns.iter().map(|c| Arc::new(Float64Array::from(c.clone())) as ArrayRef).collect();
        let batch = RecordBatch::try_new(self.schema.clone(), arrays).map_err(|e| self.err(e))?;
        self.writer.write(&batch).map_err(|e| self.err(e))?;
        self.writer.flush().map_err(|e| self.err(e))
    }

    /// Puts `summary_json` in the file metadata and closes the file (synced).
    pub fn close(mut self, summary_json: Option<&str>) -> Result<(), WriteError> {
        if let Some(s) = summary_json {
            self.writer.append_key_value_metadata(KeyValue::new("tractive.summary".to_owned(), s.to_owned()));
        }
        let path = self.path.clone();
        let err = |e: String| WriteError { path: path.clone(), message: e };
        let buf = self.writer.into_inner().map_err(|e| err(e.to_string()))?;
        let file = buf.into_inner().map_err(|e| err(e.to_string()))?;
        file.sync_all().map_err(|e| err(e.to_string()))
    }
}

/// Writes named columns `(name, unit, description, values)` to a Parquet file atomically;
/// `summary_json` goes into the file metadata.
pub fn write_columns_parquet_file(
    columns: &[(&str, &str, &str, &[f64])],
    summary_json: Option<&str>,
    path: &Path,
) -> Result<(), WriteError> {
    write_atomically(path, |w| {
        let schema = schema(columns.iter().map(|(n, u, d, _)| (*n, *u, *d)));
        let arrays: Vec<ArrayRef> =
            columns.iter().map(|(_, _, _, c)| Arc::new(Float64Array::from(c.to_vec())) as ArrayRef).collect();
        let batch = RecordBatch::try_new(schema.clone(), arrays).map_err(|e| e.to_string())?;
        let props = properties(summary_json, 1024 * 1024);
        let mut writer = ArrowWriter::try_new(w, schema, Some(props)).map_err(|e| e.to_string())?;
        writer.write(&batch).map_err(|e| e.to_string())?;
        writer.close().map_err(|e| e.to_string())?;
        Ok(())
    })
}
