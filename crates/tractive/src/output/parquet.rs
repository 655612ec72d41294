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
use crate::sim::TimeSeries;

/// Writes the series to a Parquet file atomically; `summary_json` goes into the file metadata.
pub fn write_parquet_file(
    series: &TimeSeries,
    summary_json: Option<&str>,
    path: &Path,
) -> Result<(), WriteError> {
    let cols: Vec<_> = series.columns().map(|(s, c)| (s.name, s.unit, s.description, c)).collect();
    write_columns_parquet_file(&cols, summary_json, path)
}

/// Writes named columns `(name, unit, description, values)` to a Parquet file atomically;
/// `summary_json` goes into the file metadata.
pub fn write_columns_parquet_file(
    columns: &[(&str, &str, &str, &[f64])],
    summary_json: Option<&str>,
    path: &Path,
) -> Result<(), WriteError> {
    write_atomically(path, |w| {
        let fields: Vec<Field> = columns
            .iter()
            .map(|(name, unit, description, _)| {
                Field::new(*name, DataType::Float64, false).with_metadata(HashMap::from([
                    ("unit".to_owned(), (*unit).to_owned()),
                    ("description".to_owned(), (*description).to_owned()),
                ]))
            })
            .collect();
        let schema = Arc::new(Schema::new(fields));
        let arrays: Vec<ArrayRef> =
            columns.iter().map(|(_, _, _, c)| Arc::new(Float64Array::from(c.to_vec())) as ArrayRef).collect();
        let batch = RecordBatch::try_new(schema.clone(), arrays).map_err(|e| e.to_string())?;
        let props = WriterProperties::builder()
            .set_compression(Compression::ZSTD(ZstdLevel::default()))
            .set_key_value_metadata(
                summary_json.map(|s| vec![KeyValue::new("tractive.summary".to_owned(), s.to_owned())]),
            )
            .build();
        let mut writer = ArrowWriter::try_new(w, schema, Some(props)).map_err(|e| e.to_string())?;
        writer.write(&batch).map_err(|e| e.to_string())?;
        writer.close().map_err(|e| e.to_string())?;
        Ok(())
    })
}
