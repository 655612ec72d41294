//! Test data files: a CSV whose header names every column as `quantity_unit`
//! (`time_s,armature_voltage_v,armature_current_a`), read into SI columns; and steady-segment
//! detection for the tests that hold an input constant.
//!
//! Units are converted here, at the edge: `_rpm` → rad/s (·π/30), `_kmh` → m/s (÷3.6),
//! `_ms` → s (÷1000), `_mh` → H (÷1000); every other suffix is already SI (`_pct` is a plain
//! number, per cent). A header name without a known suffix is refused, naming the column.
//! A `time_s` column, where present, must strictly increase.

use std::ops::Range;
use std::path::Path;

use super::error::FitError;

/// A physical dimension, to ask for "a speed" whatever its unit on disk.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Dimension {
    /// s.
    Time,
    /// V.
    Voltage,
    /// A.
    Current,
    /// rad/s.
    AngularSpeed,
    /// m/s.
    Speed,
    /// N·m.
    Torque,
    /// N.
    Force,
    /// Ω.
    Resistance,
    /// Per cent, or a plain number.
    Ratio,
}

/// `(suffix, dimension, factor to SI)`.
const UNITS: &[(&str, Dimension, f64)] = &[
    ("s", Dimension::Time, 1.0),
    ("ms", Dimension::Time, 1e-3),
    ("v", Dimension::Voltage, 1.0),
    ("a", Dimension::Current, 1.0),
    ("radps", Dimension::AngularSpeed, 1.0),
    ("rpm", Dimension::AngularSpeed, std::f64::consts::PI / 30.0),
    ("mps", Dimension::Speed, 1.0),
    ("kmh", Dimension::Speed, 1.0 / 3.6),
    ("nm", Dimension::Torque, 1.0),
    ("n", Dimension::Force, 1.0),
    ("ohm", Dimension::Resistance, 1.0),
    ("pct", Dimension::Ratio, 1.0),
    ("ratio", Dimension::Ratio, 1.0),
];

/// One column, in SI.
#[derive(Debug, Clone, PartialEq)]
pub struct Column {
    /// The header name as written (`speed_rpm`).
    pub name: String,
    /// The quantity: the name without its unit suffix (`speed`).
    pub quantity: String,
    /// Its dimension.
    pub dimension: Dimension,
    /// The values, SI.
    pub values: Vec<f64>,
}

/// A test file, read and checked.
#[derive(Debug, Clone, PartialEq)]
pub struct TestData {
    /// The file, as named in errors.
    pub file: String,
    /// The columns in header order.
    pub columns: Vec<Column>,
}

impl TestData {
    /// Reads a test file.
    pub fn from_path(path: &Path) -> Result<Self, FitError> {
        let file = path.display().to_string();
        let text =
            crate::error::read_input_text(path, "a CSV with a header such as `time_s,armature_current_a`")
                .map_err(|message| FitError::Io { file: file.clone(), message })?;
        Self::from_csv_str(&text, &file)
    }

    /// Parses CSV text; `file` names it in errors. Lines starting with `#` are comments; a
    /// byte-order mark and CRLF line ends are read as any other file's.
    pub fn from_csv_str(text: &str, file: &str) -> Result<Self, FitError> {
        let mut lines = text.trim_start_matches('\u{feff}').lines().enumerate().filter(|(_, l)| {
            let t = l.trim();
            !t.is_empty() && !t.starts_with('#')
        });
        let Some((header_line, header)) = lines.next() else {
            return Err(FitError::Csv {
                file: file.to_owned(),
                line: 1,
                message: "no header; the first line names the columns, e.g. `time_s,armature_current_a`"
                    .into(),
            });
        };
        let allowed = UNITS.iter().map(|u| format!("_{}", u.0)).collect::<Vec<_>>().join(", ");
        let mut columns = Vec::new();
        for (k, raw) in header.split(',').enumerate() {
            let name = raw.trim().to_owned();
            let (quantity, unit) = name.rsplit_once('_').unwrap_or(("", name.as_str()));
            let Some(&(_, dimension, _)) = UNITS.iter().find(|u| u.0 == unit) else {
                return Err(FitError::UnknownUnit {
                    file: file.to_owned(),
                    column: k + 1,
                    name: name.clone(),
                    unit: unit.to_owned(),
                    allowed,
                });
            };
            if quantity.is_empty() {
                return Err(FitError::Csv {
                    file: file.to_owned(),
                    line: header_line + 1,
                    message: format!("column {} `{name}` has a unit but no quantity", k + 1),
                });
            }
            if columns.iter().any(|c: &Column| c.name == name) {
                return Err(FitError::Csv {
                    file: file.to_owned(),
                    line: header_line + 1,
                    message: format!("column `{name}` appears twice"),
                });
            }
            columns.push(Column { quantity: quantity.to_owned(), name, dimension, values: Vec::new() });
        }
        let factors: Vec<f64> = columns
            .iter()
            .map(|c| UNITS.iter().find(|u| c.name.ends_with(&format!("_{}", u.0)) && u.1 == c.dimension))
            .map(|u| u.map_or(1.0, |u| u.2))
            .collect();
        for (n, line) in lines {
            let cells: Vec<&str> = line.split(',').collect();
            if cells.len() != columns.len() {
                let names: Vec<&str> = columns.iter().map(|c| c.name.as_str()).collect();
                let message = if cells.len() > columns.len() {
                    // A decimal comma (`12,5`) splits a number in two: say so.
                    crate::error::extra_fields(&cells, &names).1
                } else {
                    format!("{} cells, the header names {}", cells.len(), columns.len())
                };
                return Err(FitError::Csv { file: file.to_owned(), line: n + 1, message });
            }
            for ((c, cell), f) in columns.iter_mut().zip(&cells).zip(&factors) {
                let v: f64 = cell.trim().parse().ok().filter(|v: &f64| v.is_finite()).ok_or_else(|| {
                    FitError::BadValue {
                        file: file.to_owned(),
                        line: n + 1,
                        column: c.name.clone(),
                        value: cell.trim().to_owned(),
                    }
                })?;
                c.values.push(v * f);
            }
        }
        let data = Self { file: file.to_owned(), columns };
        data.check_time(text)?;
        Ok(data)
    }

    /// Line numbers (1-based) of the data rows, for errors.
    fn data_lines(text: &str) -> Vec<usize> {
        text.lines()
            .enumerate()
            .filter(|(_, l)| {
                let t = l.trim();
                !t.is_empty() && !t.starts_with('#')
            })
            .skip(1)
            .map(|(n, _)| n + 1)
            .collect()
    }

    fn check_time(&self, text: &str) -> Result<(), FitError> {
        let Some(t) = self.find("time", Dimension::Time) else { return Ok(()) };
        if let Some(k) = t.windows(2).position(|w| w[1] <= w[0]) {
            let lines = Self::data_lines(text);
            return Err(FitError::NonMonotonicTime {
                file: self.file.clone(),
                line: lines.get(k + 1).copied().unwrap_or(k + 3),
                time: t[k + 1],
                previous: t[k],
            });
        }
        Ok(())
    }

    /// Number of data rows.
    pub fn rows(&self) -> usize {
        self.columns.first().map_or(0, |c| c.values.len())
    }

    /// The column of `quantity` in `dimension`, SI, if present.
    pub fn find(&self, quantity: &str, dimension: Dimension) -> Option<&[f64]> {
        self.columns
            .iter()
            .find(|c| c.quantity == quantity && c.dimension == dimension)
            .map(|c| c.values.as_slice())
    }

    /// The column of `quantity`, or an error naming the accepted names.
    pub fn require(&self, quantity: &str, dimension: Dimension) -> Result<&[f64], FitError> {
        self.find(quantity, dimension).ok_or_else(|| FitError::MissingColumn {
            file: self.file.clone(),
            quantity: quantity.replace('_', " "),
            expected: UNITS
                .iter()
                .filter(|u| u.1 == dimension)
                .map(|u| format!("{quantity}_{}", u.0))
                .collect::<Vec<_>>()
                .join(" or "),
            available: self.columns.iter().map(|c| c.name.as_str()).collect::<Vec<_>>().join(","),
        })
    }

    /// The header name of `quantity` (for messages), if present.
    pub fn name_of(&self, quantity: &str, dimension: Dimension) -> String {
        self.columns
            .iter()
            .find(|c| c.quantity == quantity && c.dimension == dimension)
            .map_or_else(|| quantity.to_owned(), |c| c.name.clone())
    }

    /// Fails unless the file has at least `needed` rows.
    pub fn need_rows(&self, needed: usize, what: &str) -> Result<(), FitError> {
        if self.rows() < needed {
            return Err(FitError::TooFewPoints {
                file: self.file.clone(),
                what: what.to_owned(),
                found: self.rows(),
                needed,
            });
        }
        Ok(())
    }

    /// Fails if `values` (the column of `quantity`) does not vary beyond rounding.
    pub fn need_varying(&self, quantity: &str, dimension: Dimension, values: &[f64]) -> Result<(), FitError> {
        let (lo, hi) = min_max(values);
        let scale = lo.abs().max(hi.abs());
        if hi - lo <= 1e-12 * scale.max(1e-300) || hi == lo {
            return Err(FitError::ConstantSignal {
                file: self.file.clone(),
                column: self.name_of(quantity, dimension),
                value: lo,
            });
        }
        Ok(())
    }
}

/// `(min, max)` of a non-empty slice (`(∞, −∞)` when empty).
pub fn min_max(values: &[f64]) -> (f64, f64) {
    values.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| (a.min(v), b.max(v)))
}

/// How steady segments are found.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SteadyOptions {
    /// Half-window, samples: sample `k` is steady when the means of the `window` samples before
    /// and after it differ by less than `tolerance_fraction` of the signal's range.
    pub window: usize,
    /// Allowed change between the two windows, fraction of the signal's range.
    pub tolerance_fraction: f64,
    /// Shortest segment kept, samples.
    pub min_length: usize,
}

impl Default for SteadyOptions {
    fn default() -> Self {
        Self { window: 10, tolerance_fraction: 0.02, min_length: 20 }
    }
}

/// The steady segments of a signal: runs of samples where the signal neither steps nor ramps
/// (see [`SteadyOptions`]). A segment never touches a step: the `window` samples on either side
/// of a change are excluded. Empty when the signal is constant (no range to compare with).
pub fn steady_segments(values: &[f64], opts: &SteadyOptions) -> Vec<Range<usize>> {
    let n = values.len();
    let w = opts.window.max(1);
    let (lo, hi) = min_max(values);
    if n < 2 * w + 1 || hi <= lo {
        return Vec::new();
    }
    let tol = opts.tolerance_fraction * (hi - lo);
    // Prefix sums: the window means in O(1) each.
    let mut prefix = Vec::with_capacity(n + 1);
    prefix.push(0.0);
    for v in values {
        prefix.push(prefix.last().copied().unwrap_or(0.0) + v);
    }
    let mean = |a: usize, b: usize| (prefix[b] - prefix[a]) / (b - a) as f64;
    let mut steady = vec![false; n];
    for (k, s) in steady.iter_mut().enumerate().take(n - w).skip(w) {
        *s = (mean(k + 1, k + 1 + w) - mean(k - w, k)).abs() < tol;
    }
    let mut out = Vec::new();
    let mut start = None;
    for (k, &s) in steady.iter().chain(std::iter::once(&false)).enumerate() {
        match (s, start) {
            (true, None) => start = Some(k),
            (false, Some(a)) => {
                if k - a >= opts.min_length {
                    out.push(a..k);
                }
                start = None;
            }
            _ => {}
        }
    }
    out
}

/// The segments where every one of `signals` is steady (intersection of [`steady_segments`]).
pub fn steady_in_all(signals: &[&[f64]], opts: &SteadyOptions) -> Vec<Range<usize>> {
    let Some(n) = signals.first().map(|s| s.len()) else { return Vec::new() };
    let mut mask = vec![true; n];
    for s in signals {
        let mut m = vec![false; n];
        for r in steady_segments(s, opts) {
            m[r].fill(true);
        }
        for (a, b) in mask.iter_mut().zip(m) {
            *a &= b;
        }
    }
    let mut out = Vec::new();
    let mut start = None;
    for (k, &s) in mask.iter().chain(std::iter::once(&false)).enumerate() {
        match (s, start) {
            (true, None) => start = Some(k),
            (false, Some(a)) => {
                if k - a >= opts.min_length {
                    out.push(a..k);
                }
                start = None;
            }
            _ => {}
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn units_convert_at_the_edge() {
        let d = TestData::from_csv_str("time_ms,speed_rpm\n0,0\n1,30\n", "t.csv").unwrap();
        assert_eq!(d.require("time", Dimension::Time).unwrap(), &[0.0, 1e-3]);
        assert!(
            (d.require("speed", Dimension::AngularSpeed).unwrap()[1] - std::f64::consts::PI).abs() < 1e-12
        );
    }

    #[test]
    fn unknown_unit_names_the_column() {
        let e = TestData::from_csv_str("time_s,speed_furlong\n0,0\n", "t.csv").unwrap_err();
        let m = e.to_string();
        assert!(m.contains("t.csv:1: column 2 `speed_furlong`: unknown unit `furlong`"), "{m}");
    }

    #[test]
    fn time_going_back_names_the_line() {
        let e = TestData::from_csv_str("time_s,x_v\n0,1\n1,2\n0.5,3\n", "t.csv").unwrap_err();
        assert!(e.to_string().starts_with("t.csv:4: `time_s` = 0.5"), "{e}");
    }

    #[test]
    fn bad_cell_names_line_and_column() {
        let e = TestData::from_csv_str("time_s,x_v\n0,1\n1,abc\n", "t.csv").unwrap_err();
        assert_eq!(e.to_string(), "t.csv:3: column `x_v`: `abc` is not a finite number");
    }

    #[test]
    fn a_step_splits_steady_segments_and_is_excluded() {
        let mut x = vec![0.0; 100];
        x.extend(vec![1.0; 100]);
        let s = steady_segments(&x, &SteadyOptions::default());
        assert_eq!(s.len(), 2);
        assert!(s[0].end <= 100 && s[1].start >= 100, "{s:?}");
        // A ramp of 1 % of the range per sample is not steady (windows 10 apart differ by 10 %).
        let ramp: Vec<f64> = (0..100).map(|k| k as f64 * 0.01).collect();
        assert!(steady_segments(&ramp, &SteadyOptions::default()).is_empty());
    }
}
