//! What can go wrong in a fit: a test file that cannot be used (named by file, line and column),
//! an option out of range, or an optimiser that did not converge (with its reason).

use thiserror::Error;

/// A fit that could not be made.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum FitError {
    /// The file could not be read.
    #[error("{file}: cannot read: {message}")]
    Io {
        /// The file.
        file: String,
        /// The OS error.
        message: String,
    },
    /// The CSV is malformed (ragged row, no header).
    #[error("{file}:{line}: {message}")]
    Csv {
        /// The file.
        file: String,
        /// 1-based line.
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// A column the routine needs is not in the file.
    #[error("{file}: no column for {quantity} ({expected}); the header has {available}")]
    MissingColumn {
        /// The file.
        file: String,
        /// The quantity, e.g. `armature current`.
        quantity: String,
        /// Accepted column names, e.g. `armature_current_a`.
        expected: String,
        /// The header as read.
        available: String,
    },
    /// A header name whose unit suffix is not one we know.
    #[error("{file}:1: column {column} `{name}`: unknown unit `{unit}`; allowed suffixes: {allowed}")]
    UnknownUnit {
        /// The file.
        file: String,
        /// 1-based column.
        column: usize,
        /// The header name.
        name: String,
        /// The suffix found after the last `_`.
        unit: String,
        /// The suffixes we read.
        allowed: String,
    },
    /// A cell that is not a finite number.
    #[error("{file}:{line}: column `{column}`: `{value}` is not a finite number")]
    BadValue {
        /// The file.
        file: String,
        /// 1-based line.
        line: usize,
        /// The column name.
        column: String,
        /// The cell as written.
        value: String,
    },
    /// Too few usable points for the fit.
    #[error("{file}: {what}: {found} usable points, at least {needed} needed")]
    TooFewPoints {
        /// The file.
        file: String,
        /// Which points (e.g. `steady segments with current`).
        what: String,
        /// How many there are.
        found: usize,
        /// How many the fit needs.
        needed: usize,
    },
    /// A column that does not vary, so the fit has nothing to go on.
    #[error("{file}: column `{column}` is constant ({value}); the fit needs it to vary")]
    ConstantSignal {
        /// The file.
        file: String,
        /// The column name.
        column: String,
        /// Its value.
        value: f64,
    },
    /// The time column does not strictly increase.
    #[error(
        "{file}:{line}: `time_s` = {time} does not exceed the previous row's {previous}; time must strictly increase"
    )]
    NonMonotonicTime {
        /// The file.
        file: String,
        /// 1-based line.
        line: usize,
        /// This row's time, s.
        time: f64,
        /// The previous row's time, s.
        previous: f64,
    },
    /// An option or a given parameter outside its range.
    #[error("{key} = {value}: {message}")]
    Invalid {
        /// The option or parameter key.
        key: String,
        /// Its value.
        value: f64,
        /// The allowed range, or why it cannot be used.
        message: String,
    },
    /// The optimiser stopped without converging.
    #[error("{file}: the {routine} fit did not converge: {reason}")]
    NotConverged {
        /// The file.
        file: String,
        /// The routine (e.g. `inductance`).
        routine: String,
        /// Why it stopped (the optimiser's termination, or a non-physical result).
        reason: String,
    },
}

impl FitError {
    /// `Invalid` for a key and value.
    pub fn invalid(key: &str, value: f64, message: impl Into<String>) -> Self {
        Self::Invalid { key: key.to_owned(), value, message: message.into() }
    }
}

/// Checks that a given parameter is finite and within `[min, max]`.
pub fn within(key: &str, value: f64, min: f64, max: f64) -> Result<f64, FitError> {
    if value.is_finite() && value >= min && value <= max {
        Ok(value)
    } else {
        Err(FitError::invalid(key, value, format!("allowed {min} to {max}")))
    }
}
