//! Model validation: a model replayed against measurements, and two runs against each other,
//! signal by signal (issue 10, items 4–5).
//!
//! - [`metrics`]: NRMSE (002 eq. 24), RMSE, largest and mean error, SNR (003 §5), R²;
//! - [`measured`]: the measured CSV (`time_s` and signals by name with their units, made SI);
//! - [`replay`]: the measured inputs through the model — a machine alone on a bench (its
//!   voltages, load torque, torque or current references, zero-order hold) or a vehicle (its
//!   pedals replayed open-loop, or its speed trace followed by the driver), or a vehicle on a
//!   roller rig (its speed trace followed on the rig) — and every measured
//!   output compared with the simulated one on the measured time base;
//! - [`runs`]: two run folders (`tractive run --out`, `tractive bench --out`) compared column by
//!   column with the same metrics.

pub mod measured;
pub mod metrics;
pub mod replay;
pub mod runs;

use std::collections::BTreeMap;

use serde::Serialize;
use thiserror::Error;

pub use measured::Measured;
pub use metrics::{Metrics, MetricsError, resample};
pub use replay::{Model, replay};
pub use runs::{RunFolder, compare_runs};

/// Why a validation cannot be done. Every variant is bad input (the CLI exits 2).
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ValidateError {
    /// A file that cannot be used, located by line and column where known.
    #[error("{file}{}: {message}", at(*.line, .column.as_deref()))]
    Input {
        /// The file.
        file: String,
        /// 1-based line.
        line: Option<usize>,
        /// The column.
        column: Option<String>,
        /// What is wrong.
        message: String,
    },
    /// The model refused the replay (a bad model file, an input it does not take).
    #[error("{0}")]
    Model(String),
}

impl ValidateError {
    /// A file error.
    pub fn input(file: &str, line: Option<usize>, column: Option<&str>, message: impl Into<String>) -> Self {
        Self::Input {
            file: file.to_owned(),
            line,
            column: column.map(str::to_owned),
            message: message.into(),
        }
    }
}

fn at(line: Option<usize>, column: Option<&str>) -> String {
    match (line, column) {
        (Some(l), Some(c)) => format!(":{l}, column `{c}`"),
        (Some(l), None) => format!(":{l}"),
        (None, Some(c)) => format!(", column `{c}`"),
        (None, None) => String::new(),
    }
}

/// One compared signal: its metrics and both traces on the comparison's time base (for plots).
#[derive(Debug, Clone, PartialEq)]
pub struct Trace {
    /// Column name.
    pub name: String,
    /// The measured (reference) values.
    pub measured: Vec<f64>,
    /// The simulated (candidate) values, resampled onto the measured time base.
    pub simulated: Vec<f64>,
    /// Their metrics.
    pub metrics: Metrics,
}

/// A validation's result (`validate --json`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Validation {
    /// What was replayed or compared (`machine`, `vehicle`, `runs`).
    pub kind: &'static str,
    /// The model (or the reference folder).
    pub model: String,
    /// The measured file (or the candidate folder).
    pub input: String,
    /// The columns that drove the model (empty for run against run).
    pub inputs: Vec<String>,
    /// Per signal, by column name.
    pub signals: BTreeMap<String, Metrics>,
    /// Columns present but not compared, with why.
    pub skipped: BTreeMap<String, String>,
    /// The time base, s.
    #[serde(skip)]
    pub time_s: Vec<f64>,
    /// The traces, in column order.
    #[serde(skip)]
    pub traces: Vec<Trace>,
}

impl Validation {
    /// Compares `measured`'s output columns (`outputs`: `(measured name, simulated name)`) with
    /// the simulation's `(time, columns)`, resampled onto the measured times. A constant measured
    /// signal is an error naming its column.
    fn compare(
        kind: &'static str,
        model: String,
        measured: &Measured,
        inputs: Vec<String>,
        outputs: &[(String, String)],
        sim_time_s: &[f64],
        sim: &dyn Fn(&str) -> Option<Vec<f64>>,
    ) -> Result<Self, ValidateError> {
        let mut traces = Vec::new();
        for (name, sim_name) in outputs {
            let y = measured.column(name).expect("outputs are the measured file's columns");
            let s = sim(sim_name).expect("outputs are matched to simulated columns");
            let s = resample(sim_time_s, &s, &measured.time_s);
            let metrics = Metrics::of(y, &s)
                .map_err(|e| ValidateError::input(&measured.source, None, Some(name), e.to_string()))?;
            traces.push(Trace { name: name.clone(), measured: y.to_vec(), simulated: s, metrics });
        }
        Ok(Self {
            kind,
            model,
            input: measured.source.clone(),
            inputs,
            signals: traces.iter().map(|t| (t.name.clone(), t.metrics)).collect(),
            skipped: BTreeMap::new(),
            time_s: measured.time_s.clone(),
            traces,
        })
    }
}
