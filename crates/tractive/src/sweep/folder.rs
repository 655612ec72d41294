//! A sweep's folder: `_sweep.json` (the [`SweepHeader`], written first), numbered Parquet parts
//! `part-00000.parquet`, … (one row per run, one row group per part), and `_manifest.json`,
//! rewritten after each part (its number of parts done, their files and run ranges, and at the
//! end `"complete": true`). Every file is written beside its place and renamed into it
//! ([`crate::output::write_atomically`]), so the folder holds whole files only.
//!
//! Resuming: a folder whose `_sweep.json` equals this sweep's header resumes after the parts the
//! manifest lists; a part file written but not yet in the manifest (the process stopped between
//! the two renames) and any temporary file are removed and that part is run again. The rows are
//! then those of an uninterrupted sweep, none repeated, none lost. A folder of another sweep, or
//! with files no sweep writes, is refused.
//!
//! The names starting with `_` keep pyarrow's and pandas' dataset readers
//! (`pandas.read_parquet(DIR)`) to the parts.
//!
//! Columns: `run` (UInt64), the swept keys (Float64, named by their dotted keys), every summary
//! figure ([`super::columns::SUMMARY_COLUMNS`]; null in a failed run's row), `error` (null in a
//! good run's row). The header is in each part's file metadata as `tractive.sweep`.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use arrow_array::builder::{Float64Builder, StringBuilder, UInt64Builder};
use arrow_array::{ArrayRef, RecordBatch};
use arrow_schema::{DataType, Field, Schema};
use parquet::arrow::ArrowWriter;
use parquet::basic::{Compression, ZstdLevel};
use parquet::file::metadata::KeyValue;
use parquet::file::properties::WriterProperties;
use serde::{Deserialize, Serialize};

use super::SweepError;
use super::columns::{Cell, Kind, SUMMARY_COLUMNS};
use super::runner::{SweepHeader, SweepReport, SweepRow};
use super::sink::SweepSink;
use crate::output::write_atomically;

/// The header's file name.
pub const HEADER_FILE: &str = "_sweep.json";
/// The manifest's file name.
pub const MANIFEST_FILE: &str = "_manifest.json";

/// The name of part `p`.
pub fn part_file(p: usize) -> String {
    format!("part-{p:05}.parquet")
}

/// One written part, as the manifest lists it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PartEntry {
    /// Its file name.
    pub file: String,
    /// Its rows.
    pub rows: u64,
    /// The first and last run index in it.
    pub runs: [u64; 2],
    /// Of its rows, the failed runs.
    pub failed: u64,
}

/// `_manifest.json`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Manifest {
    /// Parts written, in order.
    pub parts: Vec<PartEntry>,
    /// Parts the shard has.
    pub parts_total: usize,
    /// Rows written.
    pub rows: u64,
    /// Failed runs among them.
    pub failed: u64,
    /// Every part written.
    pub complete: bool,
}

/// Writes a sweep into a folder (see the module header).
#[derive(Debug)]
pub struct ParquetSink {
    dir: PathBuf,
    schema: Option<Arc<Schema>>,
    header_json: String,
    manifest: Manifest,
}

fn io(path: &Path, e: impl std::fmt::Display) -> SweepError {
    SweepError::Write(format!("{}: {e}", path.display()))
}

/// Whether `name` is a temporary file of an atomic write (`.x.PID.tmp`).
fn temporary(name: &str) -> bool {
    name.starts_with('.') && name.ends_with(".tmp")
}

fn write_json<T: Serialize>(path: &Path, value: &T) -> Result<(), SweepError> {
    let text = serde_json::to_string_pretty(value).map_err(|e| io(path, e))?;
    write_atomically(path, |w| {
        use std::io::Write;
        writeln!(w, "{text}").map_err(|e| e.to_string())
    })
    .map_err(|e| SweepError::Write(e.to_string()))
}

impl ParquetSink {
    /// A sink writing into `dir` (created if missing; checked in [`SweepSink::begin`]).
    pub fn new(dir: impl Into<PathBuf>) -> Self {
        Self { dir: dir.into(), schema: None, header_json: String::new(), manifest: Manifest::default() }
    }

    /// The manifest as written so far.
    pub fn manifest(&self) -> &Manifest {
        &self.manifest
    }

    fn folder_error(&self, message: String) -> SweepError {
        SweepError::Folder { dir: self.dir.display().to_string(), message }
    }

    /// The parts an earlier run of the same sweep left, after removing what it left half done.
    fn resume(&mut self, header: &SweepHeader) -> Result<usize, SweepError> {
        let path = self.dir.join(HEADER_FILE);
        let text = std::fs::read_to_string(&path).map_err(|e| io(&path, e))?;
        let theirs: serde_json::Value = serde_json::from_str(&text).map_err(|e| {
            self.folder_error(format!("{HEADER_FILE} cannot be read ({e}); give a new folder"))
        })?;
        let ours = serde_json::to_value(header).map_err(|e| io(&path, e))?;
        if theirs != ours {
            let differs: Vec<String> = ours
                .as_object()
                .into_iter()
                .flatten()
                .filter(|(k, v)| theirs.get(k.as_str()) != Some(v))
                .map(|(k, _)| format!("`{k}`"))
                .collect();
            let differs = if differs.is_empty() { "its header".to_owned() } else { differs.join(", ") };
            return Err(self.folder_error(format!(
                "holds another sweep ({HEADER_FILE} differs in {differs}); resume it with its own \
                 arguments, or give a new folder"
            )));
        }
        let mpath = self.dir.join(MANIFEST_FILE);
        if mpath.exists() {
            let text = std::fs::read_to_string(&mpath).map_err(|e| io(&mpath, e))?;
            self.manifest = serde_json::from_str(&text).map_err(|e| {
                self.folder_error(format!("{MANIFEST_FILE} cannot be read ({e}); give a new folder"))
            })?;
        }
        for (p, entry) in self.manifest.parts.iter().enumerate() {
            if entry.file != part_file(p) || !self.dir.join(&entry.file).is_file() {
                return Err(self.folder_error(format!(
                    "{MANIFEST_FILE} lists {} as part {p}, which is not there; give a new folder",
                    entry.file
                )));
            }
        }
        let done = self.manifest.parts.len();
        let listed: Vec<String> = (0..done).map(part_file).collect();
        for entry in std::fs::read_dir(&self.dir).map_err(|e| io(&self.dir, e))? {
            let entry = entry.map_err(|e| io(&self.dir, e))?;
            let name = entry.file_name().to_string_lossy().into_owned();
            let stale = temporary(&name) || (name.starts_with("part-") && !listed.contains(&name));
            if stale {
                std::fs::remove_file(entry.path()).map_err(|e| io(&entry.path(), e))?;
            }
        }
        Ok(done)
    }

    fn write_manifest(&self) -> Result<(), SweepError> {
        write_json(&self.dir.join(MANIFEST_FILE), &self.manifest)
    }

    fn batch(&self, rows: &[SweepRow]) -> Result<RecordBatch, SweepError> {
        let schema = self.schema.clone().ok_or_else(|| SweepError::Write("the sink was not begun".into()))?;
        let keys = schema.fields().len() - SUMMARY_COLUMNS.len() - 2;
        let mut arrays: Vec<ArrayRef> = Vec::with_capacity(schema.fields().len());
        let mut run = UInt64Builder::with_capacity(rows.len());
        rows.iter().for_each(|r| run.append_value(r.run));
        arrays.push(Arc::new(run.finish()));
        for k in 0..keys {
            let mut b = Float64Builder::with_capacity(rows.len());
            rows.iter().for_each(|r| b.append_value(r.inputs[k]));
            arrays.push(Arc::new(b.finish()));
        }
        for col in SUMMARY_COLUMNS {
            fn cell<'a>(col: &super::columns::Column, r: &'a SweepRow) -> Option<Cell<'a>> {
                r.result.as_ref().ok().map(|s| (col.get)(s))
            }
            let array: ArrayRef = match col.kind {
                Kind::Number => {
                    let mut b = Float64Builder::with_capacity(rows.len());
                    for r in rows {
                        b.append_option(match cell(col, r) {
                            Some(Cell::Number(x)) => x,
                            _ => None,
                        });
                    }
                    Arc::new(b.finish())
                }
                Kind::Count => {
                    let mut b = UInt64Builder::with_capacity(rows.len());
                    for r in rows {
                        b.append_option(match cell(col, r) {
                            Some(Cell::Count(x)) => x,
                            _ => None,
                        });
                    }
                    Arc::new(b.finish())
                }
                Kind::Text => {
                    let mut b = StringBuilder::new();
                    for r in rows {
                        b.append_option(match cell(col, r) {
                            Some(Cell::Text(x)) => x,
                            _ => None,
                        });
                    }
                    Arc::new(b.finish())
                }
            };
            arrays.push(array);
        }
        let mut error = StringBuilder::new();
        rows.iter().for_each(|r| error.append_option(r.result.as_ref().err()));
        arrays.push(Arc::new(error.finish()));
        RecordBatch::try_new(schema, arrays).map_err(|e| SweepError::Write(e.to_string()))
    }
}

/// The table's schema for `keys`.
fn schema(keys: &[String]) -> Arc<Schema> {
    let meta = |d: &str| HashMap::from([("description".to_owned(), d.to_owned())]);
    let mut fields =
        vec![Field::new("run", DataType::UInt64, false).with_metadata(meta("the run's index in the sweep"))];
    fields.extend(
        keys.iter()
            .map(|k| Field::new(k, DataType::Float64, false).with_metadata(meta("swept vehicle-file key"))),
    );
    fields.extend(SUMMARY_COLUMNS.iter().map(|c| {
        let t = match c.kind {
            Kind::Number => DataType::Float64,
            Kind::Count => DataType::UInt64,
            Kind::Text => DataType::Utf8,
        };
        Field::new(c.name, t, true).with_metadata(meta("summary.json key (docs/summary.md)"))
    }));
    fields.push(
        Field::new("error", DataType::Utf8, true)
            .with_metadata(meta("why the run failed (null: it did not)")),
    );
    Arc::new(Schema::new(fields))
}

impl SweepSink for ParquetSink {
    fn begin(&mut self, header: &SweepHeader) -> Result<usize, SweepError> {
        let dir = self.dir.clone();
        if dir.exists() && !dir.is_dir() {
            return Err(self.folder_error("is a file, not a folder".into()));
        }
        self.schema = Some(schema(&header.keys));
        self.header_json = serde_json::to_string(header).map_err(|e| io(&dir, e))?;
        self.manifest = Manifest { parts_total: header.parts(), ..Manifest::default() };
        let done = if dir.join(HEADER_FILE).exists() {
            self.resume(header)?
        } else {
            if dir.is_dir() {
                let mut entries = std::fs::read_dir(&dir).map_err(|e| io(&dir, e))?;
                if let Some(e) = entries.next() {
                    let name = e.map_err(|e| io(&dir, e))?.file_name().to_string_lossy().into_owned();
                    return Err(self.folder_error(format!(
                        "holds `{name}` and no {HEADER_FILE}: not a sweep's folder; give a new or empty folder"
                    )));
                }
            }
            std::fs::create_dir_all(&dir).map_err(|e| io(&dir, e))?;
            write_json(&dir.join(HEADER_FILE), header)?;
            0
        };
        self.manifest.parts_total = header.parts();
        self.write_manifest()?;
        Ok(done)
    }

    fn write_part(&mut self, part: usize, rows: &[SweepRow]) -> Result<(), SweepError> {
        if part != self.manifest.parts.len() {
            return Err(SweepError::Write(format!(
                "part {part} given, part {} expected next",
                self.manifest.parts.len()
            )));
        }
        let batch = self.batch(rows)?;
        let file = part_file(part);
        let path = self.dir.join(&file);
        let props = WriterProperties::builder()
            .set_compression(Compression::ZSTD(ZstdLevel::default()))
            .set_max_row_group_row_count(Some(rows.len().max(1)))
            .set_key_value_metadata(Some(vec![KeyValue::new(
                "tractive.sweep".to_owned(),
                self.header_json.clone(),
            )]))
            .build();
        write_atomically(&path, |w| {
            let mut writer =
                ArrowWriter::try_new(w, batch.schema(), Some(props)).map_err(|e| e.to_string())?;
            writer.write(&batch).map_err(|e| e.to_string())?;
            writer.close().map(|_| ()).map_err(|e| e.to_string())
        })
        .map_err(|e| SweepError::Write(e.to_string()))?;
        let failed = rows.iter().filter(|r| r.result.is_err()).count() as u64;
        self.manifest.parts.push(PartEntry {
            file,
            rows: rows.len() as u64,
            runs: [rows.first().map_or(0, |r| r.run), rows.last().map_or(0, |r| r.run)],
            failed,
        });
        self.manifest.rows += rows.len() as u64;
        self.manifest.failed += failed;
        self.write_manifest()
    }

    fn finish(&mut self, _report: &SweepReport) -> Result<(), SweepError> {
        self.manifest.complete = self.manifest.parts.len() == self.manifest.parts_total;
        self.write_manifest()
    }
}

/// Reads a sweep folder's parts that its manifest lists, in order: one record batch per part.
pub fn read_folder(dir: &Path) -> Result<Vec<RecordBatch>, SweepError> {
    let mpath = dir.join(MANIFEST_FILE);
    let text = std::fs::read_to_string(&mpath).map_err(|e| io(&mpath, e))?;
    let manifest: Manifest = serde_json::from_str(&text).map_err(|e| io(&mpath, e))?;
    let mut out = Vec::with_capacity(manifest.parts.len());
    for entry in &manifest.parts {
        let path = dir.join(&entry.file);
        let file = std::fs::File::open(&path).map_err(|e| io(&path, e))?;
        let reader = parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder::try_new(file)
            .and_then(|b| b.with_batch_size(entry.rows.max(1) as usize).build())
            .map_err(|e| io(&path, e))?;
        for batch in reader {
            out.push(batch.map_err(|e| io(&path, e))?);
        }
    }
    Ok(out)
}
