//! Drive cycles: a vehicle speed trace and road grade sampled in time.
//!
//! A [`DriveCycle`] holds time (s), speed (m/s) and grade (rad), validated on construction, so
//! everything downstream can index it without checks. Cycles come from
//!
//! - the built-in standard cycles ([`DriveCycle::builtin`], listed by [`DriveCycle::builtins`]):
//!   NEDC generated from the segment tables of UN ECE R83 Annex 4a (`nedc.rs`), the WLTC classes
//!   from UN GTR 15 Annex 1 and the EPA UDDS and HWFET schedules, embedded from
//!   `data/cycles/` (`builtin.rs`);
//! - CSV files whose header names the unit of each column (`csv_import.rs`);
//! - transforms of another cycle: scaled speed, repetition, resampling, a distance-indexed grade
//!   profile (`transform.rs`, `grade.rs`).
//!
//! [`CycleStats`] (`stats.rs`) summarises a trace: distance by the trapezoid rule, acceleration as
//! the forward difference between samples. Formats and definitions: `docs/cycles.md`.

mod builtin;
mod csv_import;
mod cursor;
mod euv_route;
mod grade;
mod nedc;
mod stats;
mod transform;

pub use builtin::BuiltinCycle;
pub use cursor::Cursor;
pub use grade::GradeProfile;
pub use stats::{CycleStats, IDLE_SPEED_MPS};

use std::f64::consts::FRAC_PI_4;
use std::path::Path;
use thiserror::Error;

/// A speed trace (and road grade) sampled in time. SI inside.
///
/// Invariants, checked by [`DriveCycle::new`]: at least two samples; time, speed and grade of
/// equal length and finite; time strictly increasing; speed `>= 0`; `|grade| < π/4`. Between
/// samples the trace is linear.
#[derive(Debug, Clone, PartialEq)]
pub struct DriveCycle {
    name: String,
    time_s: Vec<f64>,
    speed_mps: Vec<f64>,
    grade_rad: Vec<f64>,
}

/// Anything wrong with a drive cycle, a grade profile or the file they were read from.
///
/// Errors about a file name the file (`file`), the 1-based line in it (`line`) and, where one
/// column is at fault, its 1-based position (`column`) and header text (`header`); the message
/// says what is allowed. (The file field is called `file` rather than `source`, which `thiserror`
/// reserves for the underlying error.)
#[derive(Debug, Clone, PartialEq, Error)]
pub enum CycleError {
    /// The name is neither a built-in cycle nor (for [`DriveCycle::load`]) a file.
    #[error("unknown drive cycle `{name}`; built-in cycles: {known} (or give the path of a CSV file)")]
    UnknownCycle {
        /// The name asked for.
        name: String,
        /// The built-in names, comma-separated.
        known: String,
    },
    /// Arrays handed to [`DriveCycle::new`] break an invariant.
    #[error("drive cycle `{cycle}`: {message}")]
    InvalidTrace {
        /// Name of the cycle.
        cycle: String,
        /// What is wrong, naming the sample index.
        message: String,
    },
    /// An argument of a transform (scale factor, repeat count, time step) is out of range.
    #[error("drive cycle `{cycle}`: {argument} = {value} is out of range; allowed: {allowed}")]
    InvalidArgument {
        /// Name of the cycle being transformed.
        cycle: String,
        /// The argument, e.g. `factor`.
        argument: &'static str,
        /// The value given, formatted.
        value: String,
        /// The allowed range in words.
        allowed: String,
    },
    /// Arrays handed to [`GradeProfile::from_grade`] or [`GradeProfile::from_elevation`] are
    /// inconsistent.
    #[error("grade profile: {message}")]
    InvalidGradeProfile {
        /// What is wrong.
        message: String,
    },
    /// The file could not be opened or read.
    #[error("{file}: cannot read the file: {message}")]
    Io {
        /// The file.
        file: String,
        /// The operating system's message.
        message: String,
    },
    /// The file has no header line (it is empty, or holds only blank and `#` comment lines).
    #[error("{file}:{line}: the file is empty; expected a header line such as `time_s,speed_kmh`")]
    EmptyFile {
        /// The file.
        file: String,
        /// The line where the header was expected.
        line: u64,
    },
    /// The CSV is malformed at the byte level (e.g. not UTF-8, an unclosed quote).
    #[error("{file}:{line}: malformed CSV: {message}")]
    Csv {
        /// The file.
        file: String,
        /// The line.
        line: u64,
        /// The CSV reader's message.
        message: String,
    },
    /// A required column is not in the header.
    #[error("{file}:{line}: the header has no {quantity} column; allowed: {allowed}")]
    MissingColumn {
        /// The file.
        file: String,
        /// The header line.
        line: u64,
        /// The quantity, e.g. `time`.
        quantity: &'static str,
        /// The accepted header names.
        allowed: &'static str,
    },
    /// A header names a known quantity (`speed_…`) with a unit that is not understood.
    #[error("{file}:{line}, column {column} (`{header}`): unknown unit; allowed: {allowed}")]
    UnknownUnit {
        /// The file.
        file: String,
        /// The header line.
        line: u64,
        /// 1-based column.
        column: usize,
        /// The header text.
        header: String,
        /// The accepted header names.
        allowed: &'static str,
    },
    /// Two columns for the same quantity, or columns that exclude each other.
    #[error("{file}:{line}, column {column} (`{header}`): {message}")]
    BadHeader {
        /// The file.
        file: String,
        /// The header line.
        line: u64,
        /// 1-based column.
        column: usize,
        /// The header text.
        header: String,
        /// What is wrong.
        message: String,
    },
    /// A data row has no value (empty field or short row) in a column that is read.
    #[error("{file}:{line}, column {column} (`{header}`): missing value; every data row needs a number here")]
    MissingValue {
        /// The file.
        file: String,
        /// The line of the row.
        line: u64,
        /// 1-based column.
        column: usize,
        /// The header text.
        header: String,
    },
    /// A field is not a number, or is NaN or infinite (a decimal comma, `"12,5"`, is pointed out).
    #[error(
        "{file}:{line}, column {column} (`{header}`): `{value}` is not a finite number{}",
        crate::error::decimal_comma_hint(.value)
    )]
    NotANumber {
        /// The file.
        file: String,
        /// The line of the row.
        line: u64,
        /// 1-based column.
        column: usize,
        /// The header text.
        header: String,
        /// The field as written.
        value: String,
    },
    /// Time (or distance, in a grade profile) does not increase strictly from row to row.
    #[error(
        "{file}:{line}, column {column} (`{header}`): {value} is not greater than {previous} on line {previous_line}; values must be strictly increasing"
    )]
    NotIncreasing {
        /// The file.
        file: String,
        /// The line of the offending row.
        line: u64,
        /// 1-based column.
        column: usize,
        /// The header text.
        header: String,
        /// The value on `line`, in the column's unit.
        value: f64,
        /// The value on the previous data row.
        previous: f64,
        /// The line of the previous data row.
        previous_line: u64,
    },
    /// A value is outside its range (negative speed, grade of 45° or more).
    #[error("{file}:{line}, column {column} (`{header}`): {value} is out of range; allowed: {allowed}")]
    OutOfRange {
        /// The file.
        file: String,
        /// The line of the row.
        line: u64,
        /// 1-based column.
        column: usize,
        /// The header text.
        header: String,
        /// The value, in the column's unit.
        value: f64,
        /// The allowed range, in the column's unit.
        allowed: &'static str,
    },
    /// A data row with more fields than the header has columns: most often a number written with
    /// a decimal comma (`12,5`), which the message points out (with its column where that is
    /// clear).
    #[error("{file}:{line}{}: {message}", column.as_ref().map_or(String::new(), |(c, h)| format!(", column {c} (`{h}`)")))]
    ExtraFields {
        /// The file.
        file: String,
        /// The line of the row.
        line: u64,
        /// 1-based column and its header, where the decimal comma is clear.
        column: Option<(usize, String)>,
        /// What is wrong and how to write it.
        message: String,
    },
    /// Fewer data rows than needed (two for a cycle, one for a grade profile).
    #[error("{file}:{line}: {rows} data row(s); at least {needed} needed")]
    TooFewRows {
        /// The file.
        file: String,
        /// The last line read.
        line: u64,
        /// Data rows found.
        rows: usize,
        /// Data rows needed.
        needed: usize,
    },
}

impl DriveCycle {
    /// Builds a cycle after checking the invariants: at least two samples, equal lengths, all
    /// values finite, time strictly increasing, speed `>= 0`, `|grade| < π/4`.
    pub fn new(
        name: impl Into<String>,
        time_s: Vec<f64>,
        speed_mps: Vec<f64>,
        grade_rad: Vec<f64>,
    ) -> Result<Self, CycleError> {
        let name = name.into();
        if let Err(message) = check_trace(&time_s, &speed_mps, &grade_rad) {
            return Err(CycleError::InvalidTrace { cycle: name, message });
        }
        Ok(Self { name, time_s, speed_mps, grade_rad })
    }

    /// A cycle on level road: [`DriveCycle::new`] with zero grade.
    pub fn flat(name: impl Into<String>, time_s: Vec<f64>, speed_mps: Vec<f64>) -> Result<Self, CycleError> {
        let grade = vec![0.0; time_s.len()];
        Self::new(name, time_s, speed_mps, grade)
    }

    /// A built-in cycle if `name_or_path` is one of [`DriveCycle::builtins`] (case-insensitive),
    /// else the CSV file at that path. A name that is neither a built-in nor an existing file,
    /// and does not look like a path (no `/`, `\` or `.`), gives [`CycleError::UnknownCycle`].
    pub fn load(name_or_path: &str) -> Result<Self, CycleError> {
        if builtin::find(name_or_path).is_some() {
            return Self::builtin(name_or_path);
        }
        let path = Path::new(name_or_path);
        let looks_like_path = name_or_path.contains(['/', '\\', '.']);
        if !path.exists() && !looks_like_path {
            return Err(builtin::unknown(name_or_path));
        }
        Self::from_csv_path(path)
    }

    /// The same trace under another name.
    pub fn with_name(mut self, name: impl Into<String>) -> Self {
        self.name = name.into();
        self
    }

    /// The cycle's name (built-in key, file stem, or a derived name after a transform).
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Sample times, s, strictly increasing (not necessarily from 0).
    pub fn time_s(&self) -> &[f64] {
        &self.time_s
    }

    /// Speed at each sample, m/s, `>= 0`.
    pub fn speed_mps(&self) -> &[f64] {
        &self.speed_mps
    }

    /// Road grade at each sample, rad, positive uphill, `|θ| < π/4`.
    pub fn grade_rad(&self) -> &[f64] {
        &self.grade_rad
    }

    /// Number of samples (at least 2).
    pub fn len(&self) -> usize {
        self.time_s.len()
    }

    /// Always `false`: a cycle has at least two samples.
    pub fn is_empty(&self) -> bool {
        self.time_s.is_empty()
    }

    /// Last time minus first time, s.
    pub fn duration_s(&self) -> f64 {
        match (self.time_s.first(), self.time_s.last()) {
            (Some(a), Some(b)) => b - a,
            _ => 0.0,
        }
    }

    /// Distance travelled from the first sample to each sample, m (trapezoid rule; starts at 0).
    pub fn cumulative_distance_m(&self) -> Vec<f64> {
        stats::cumulative_distance(&self.time_s, &self.speed_mps)
    }
}

/// The invariant check behind [`DriveCycle::new`]; the message names the offending index.
fn check_trace(time_s: &[f64], speed_mps: &[f64], grade_rad: &[f64]) -> Result<(), String> {
    let n = time_s.len();
    if n < 2 {
        return Err(format!("{n} sample(s); at least 2 needed"));
    }
    if speed_mps.len() != n || grade_rad.len() != n {
        return Err(format!(
            "{n} times, {} speeds and {} grades; the lengths must be equal",
            speed_mps.len(),
            grade_rad.len()
        ));
    }
    for (i, ((&t, &v), &g)) in time_s.iter().zip(speed_mps).zip(grade_rad).enumerate() {
        if !t.is_finite() {
            return Err(format!("time_s[{i}] = {t} is not finite"));
        }
        if !v.is_finite() {
            return Err(format!("speed_mps[{i}] = {v} is not finite"));
        }
        if !g.is_finite() {
            return Err(format!("grade_rad[{i}] = {g} is not finite"));
        }
        if v < 0.0 {
            return Err(format!("speed_mps[{i}] = {v} is out of range; allowed: >= 0"));
        }
        if g.abs() >= FRAC_PI_4 {
            return Err(format!("grade_rad[{i}] = {g} is out of range; allowed: |grade| < π/4"));
        }
        if i > 0 && t <= time_s[i - 1] {
            return Err(format!(
                "time_s[{i}] = {t} does not follow time_s[{}] = {}; time must be strictly increasing",
                i - 1,
                time_s[i - 1]
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn new_checks_every_invariant() {
        let ok = DriveCycle::flat("c", vec![0.0, 1.0], vec![0.0, 1.0]).unwrap();
        assert_eq!(ok.len(), 2);
        assert!(!ok.is_empty());
        assert_eq!(ok.duration_s(), 1.0);

        let bad = [
            (vec![0.0], vec![0.0], vec![0.0], "at least 2"),
            (vec![0.0, 1.0], vec![0.0], vec![0.0, 0.0], "lengths"),
            (vec![0.0, f64::NAN], vec![0.0, 0.0], vec![0.0, 0.0], "time_s[1]"),
            (vec![0.0, 1.0], vec![0.0, f64::INFINITY], vec![0.0, 0.0], "speed_mps[1]"),
            (vec![0.0, 0.0], vec![0.0, 0.0], vec![0.0, 0.0], "strictly increasing"),
            (vec![0.0, 1.0], vec![0.0, -1.0], vec![0.0, 0.0], ">= 0"),
            (vec![0.0, 1.0], vec![0.0, 0.0], vec![0.0, FRAC_PI_4], "π/4"),
        ];
        for (t, v, g, want) in bad {
            let e = DriveCycle::new("c", t, v, g).unwrap_err();
            assert!(e.to_string().contains(want), "{e} lacks {want}");
            assert!(e.to_string().contains("`c`"), "{e}");
        }
    }

    #[test]
    fn load_tells_unknown_names_from_paths() {
        assert_eq!(DriveCycle::load("UDDS").unwrap().name(), "udds");
        let e = DriveCycle::load("ftp75").unwrap_err();
        assert!(matches!(e, CycleError::UnknownCycle { .. }), "{e}");
        assert!(e.to_string().contains("wltc3b"), "{e}");
        let e = DriveCycle::load("no/such/file.csv").unwrap_err();
        assert!(matches!(e, CycleError::Io { .. }), "{e}");
        assert!(e.to_string().contains("no/such/file.csv"), "{e}");
    }

    #[test]
    fn cumulative_distance_is_trapezoidal() {
        let c = DriveCycle::flat("c", vec![0.0, 1.0, 3.0], vec![0.0, 2.0, 2.0]).unwrap();
        assert_eq!(c.cumulative_distance_m(), vec![0.0, 1.0, 5.0]);
    }
}
