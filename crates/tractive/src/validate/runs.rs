//! Two run folders compared signal by signal (issue 10, item 5; 003 §5 compares its PSIM and
//! Simulink models by the SNR of i_a, ω_m and τ_e): the reference's `timeseries.csv` is the
//! signal, the candidate's is resampled onto the reference's times (linear, held at the ends)
//! and every column both have is compared with [`super::Metrics`]. A column only one folder has,
//! or one constant in the reference (NRMSE and R² are undefined there: a grade of zero, an
//! unused brake), is listed under `skipped` with the reason, not compared.

use std::collections::BTreeMap;
use std::path::Path;

use super::measured::Measured;
use super::metrics::{Metrics, MetricsError, resample};
use super::{Trace, ValidateError, Validation};

/// A run folder's time series (`timeseries.csv`, as `tractive run --out` and `tractive bench
/// --out` write it).
#[derive(Debug, Clone, PartialEq)]
pub struct RunFolder {
    /// The folder.
    pub source: String,
    /// Row times, s.
    pub time_s: Vec<f64>,
    /// The other columns, in file order.
    pub columns: Vec<(String, Vec<f64>)>,
}

impl RunFolder {
    /// Reads `DIR/timeseries.csv` (run folders store SI columns: no unit conversion).
    pub fn from_dir(dir: &Path) -> Result<Self, ValidateError> {
        let path = dir.join("timeseries.csv");
        if !path.is_file() {
            return Err(ValidateError::input(
                &dir.display().to_string(),
                None,
                None,
                "no timeseries.csv: give a folder written by `tractive run --out` or `tractive bench --out` (with --format csv or both)",
            ));
        }
        let text = std::fs::read_to_string(&path).map_err(|e| {
            ValidateError::input(&path.display().to_string(), None, None, format!("cannot read: {e}"))
        })?;
        Self::from_csv_str(&text, &path.display().to_string())
    }

    /// Parses a run's CSV text; `file` names it in errors.
    pub fn from_csv_str(text: &str, file: &str) -> Result<Self, ValidateError> {
        let mut rdr =
            csv::ReaderBuilder::new().trim(csv::Trim::All).comment(Some(b'#')).from_reader(text.as_bytes());
        let headers: Vec<String> = rdr
            .headers()
            .map_err(|e| ValidateError::input(file, Some(1), None, e.to_string()))?
            .iter()
            .map(str::to_owned)
            .collect();
        if headers.first().map(String::as_str) != Some("time_s") {
            return Err(ValidateError::input(
                file,
                Some(1),
                headers.first().map(String::as_str),
                "the first column must be `time_s`",
            ));
        }
        let mut cols: Vec<Vec<f64>> = vec![Vec::new(); headers.len()];
        for (k, rec) in rdr.records().enumerate() {
            let line = k + 2;
            let rec = rec.map_err(|e| ValidateError::input(file, Some(line), None, e.to_string()))?;
            for (j, cell) in rec.iter().enumerate() {
                let v: f64 = cell.parse().ok().filter(|v: &f64| v.is_finite()).ok_or_else(|| {
                    ValidateError::input(
                        file,
                        Some(line),
                        Some(&headers[j]),
                        format!("`{cell}` is not a finite number"),
                    )
                })?;
                if j == 0 && cols[0].last().is_some_and(|p| v <= *p) {
                    return Err(ValidateError::input(
                        file,
                        Some(line),
                        Some("time_s"),
                        "times must be strictly increasing",
                    ));
                }
                cols[j].push(v);
            }
        }
        if cols[0].len() < super::metrics::MIN_SAMPLES {
            return Err(ValidateError::input(
                file,
                None,
                None,
                format!("{} rows: too few points", cols[0].len()),
            ));
        }
        let mut it = headers.into_iter().zip(cols);
        let (_, time_s) = it.next().expect("time_s");
        Ok(Self { source: file.to_owned(), time_s, columns: it.collect() })
    }

    fn column(&self, name: &str) -> Option<&[f64]> {
        self.columns.iter().find(|(n, _)| n == name).map(|(_, v)| v.as_slice())
    }
}

/// Compares `candidate` against `reference`, column by column (see the module header).
/// `only` restricts the comparison to the named columns (each must be in both, and not
/// constant in the reference).
pub fn compare_runs(
    reference: &RunFolder,
    candidate: &RunFolder,
    only: &[String],
) -> Result<Validation, ValidateError> {
    let mut traces = Vec::new();
    let mut skipped = BTreeMap::new();
    for name in only {
        for f in [reference, candidate] {
            if f.column(name).is_none() {
                return Err(ValidateError::input(&f.source, None, Some(name), "missing column"));
            }
        }
    }
    for (name, y) in &reference.columns {
        if !only.is_empty() && !only.contains(name) {
            continue;
        }
        let Some(c) = candidate.column(name) else {
            skipped.insert(name.clone(), "not in the candidate".to_owned());
            continue;
        };
        let s = resample(&candidate.time_s, c, &reference.time_s);
        match Metrics::of(y, &s) {
            Ok(metrics) => {
                traces.push(Trace { name: name.clone(), measured: y.clone(), simulated: s, metrics })
            }
            Err(MetricsError::Constant { value }) if only.is_empty() => {
                skipped.insert(name.clone(), format!("constant in the reference ({value})"));
            }
            Err(e) => return Err(ValidateError::input(&reference.source, None, Some(name), e.to_string())),
        }
    }
    for (name, _) in &candidate.columns {
        if reference.column(name).is_none() && (only.is_empty() || only.contains(name)) {
            skipped.insert(name.clone(), "not in the reference".to_owned());
        }
    }
    Ok(Validation {
        kind: "runs",
        model: reference.source.clone(),
        input: candidate.source.clone(),
        inputs: Vec::new(),
        signals: traces.iter().map(|t| (t.name.clone(), t.metrics)).collect(),
        skipped,
        time_s: reference.time_s.clone(),
        traces,
    })
}

impl From<Measured> for RunFolder {
    fn from(m: Measured) -> Self {
        Self { source: m.source, time_s: m.time_s, columns: m.columns }
    }
}
