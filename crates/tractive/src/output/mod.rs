//! Writing results: time series as CSV or Parquet, the summary as JSON. Every file is written to a
//! temporary file in the target folder and renamed into place, so a failed or interrupted run
//! leaves no partial file behind.

pub mod atomic;
pub mod csv;
#[cfg(feature = "parquet")]
pub mod parquet;
pub mod stream;

pub use atomic::write_atomically;
pub use stream::{SeriesWriter, StreamTargets};

/// A result file could not be written.
#[derive(Debug, thiserror::Error)]
#[error("{path}: {message}")]
pub struct WriteError {
    /// The file.
    pub path: String,
    /// What went wrong.
    pub message: String,
}
