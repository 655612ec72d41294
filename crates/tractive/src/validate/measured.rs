//! A measured CSV for a replay: `time_s` first, then one column per measured signal named
//! `<quantity>_<unit>` (`armature_voltage_v`, `speed_radps`, `speed_mps`, …, the names `tractive
//! bench` and `tractive run` write), or a dimensionless name (`soc`, `throttle`, `brake`, a
//! converter's `armature_duty`, …). Units are converted to SI at this edge: `_rpm` becomes
//! `_radps`, `_kmh` `_mps`, `_kw` `_w`, `_ma` `_a`, `_ms` (time only) `_s`. Blank lines and
//! lines starting with `#` are skipped. Times strictly increasing, every value finite, at least
//! [`MIN_SAMPLES`] rows. Every error names the file, the 1-based line and the column.

use std::path::Path;

use super::ValidateError;
use super::metrics::MIN_SAMPLES;

/// Units a column name may end in (SI, as the simulators write them), with the SI suffix and the
/// factor to it.
const UNITS: [(&str, &str, f64); 17] = [
    ("s", "s", 1.0),
    ("v", "v", 1.0),
    ("a", "a", 1.0),
    ("ma", "a", 1e-3),
    ("nm", "nm", 1.0),
    ("n", "n", 1.0),
    ("radps", "radps", 1.0),
    ("rpm", "radps", std::f64::consts::PI / 30.0),
    ("radps2", "radps2", 1.0),
    ("mps", "mps", 1.0),
    ("mps2", "mps2", 1.0),
    ("kmh", "mps", 1.0 / 3.6),
    ("w", "w", 1.0),
    ("kw", "w", 1e3),
    ("m", "m", 1.0),
    ("rad", "rad", 1.0),
    ("kwh", "kwh", 1.0),
];

/// Dimensionless columns (no unit suffix).
const DIMENSIONLESS: [&str; 13] = [
    "soc",
    "throttle",
    "brake",
    "duty",
    "duty_1",
    "duty_2",
    "armature_duty",
    "field_duty",
    "d_modulation",
    "q_modulation",
    "limits",
    "motor_duty",
    "motor_armature_duty",
];

/// A measured record: the time base and the columns, SI, in file order.
#[derive(Debug, Clone, PartialEq)]
pub struct Measured {
    /// The file it came from.
    pub source: String,
    /// Sample times, s, strictly increasing.
    pub time_s: Vec<f64>,
    /// `(name with its SI unit suffix, values)`.
    pub columns: Vec<(String, Vec<f64>)>,
}

/// The column name with its unit made SI, and the factor to SI; `None` when its suffix is no
/// unit this reader knows.
fn si_name(name: &str) -> Option<(String, f64)> {
    if DIMENSIONLESS.contains(&name) || name.ends_with("_duty") || name.ends_with("_soc") {
        return Some((name.to_owned(), 1.0));
    }
    let (stem, unit) = name.rsplit_once('_')?;
    let (_, si, factor) = UNITS.iter().find(|(u, _, _)| *u == unit)?;
    Some((format!("{stem}_{si}"), *factor))
}

impl Measured {
    /// Reads a measured CSV.
    pub fn from_path(path: &Path) -> Result<Self, ValidateError> {
        let file = path.display().to_string();
        let text = crate::error::read_input_text(path, "a CSV with a header such as `time_s,speed_mps`")
            .map_err(|e| ValidateError::input(&file, None, None, format!("cannot read: {e}")))?;
        Self::from_csv_str(&text, &file)
    }

    /// Parses CSV text; `file` names it in errors.
    pub fn from_csv_str(text: &str, file: &str) -> Result<Self, ValidateError> {
        let err = |line: Option<usize>, column: Option<&str>, message: String| {
            ValidateError::input(file, line, column, message)
        };
        let mut lines = text
            .trim_start_matches('\u{feff}')
            .lines()
            .enumerate()
            .map(|(i, l)| (i + 1, l.trim_end_matches('\r')))
            .filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'));
        let (header_line, header) = lines.next().ok_or_else(|| {
            err(None, None, "the file is empty: a header `time_s,<signals>` and rows are expected".into())
        })?;
        let raw: Vec<String> = header.split(',').map(|h| h.trim().to_ascii_lowercase()).collect();
        let time_factor = match raw[0].as_str() {
            "time_s" => 1.0,
            "time_ms" => 1e-3,
            other => {
                return Err(err(
                    Some(header_line),
                    Some(other),
                    "the first column must be the time, `time_s` (or `time_ms`)".into(),
                ));
            }
        };
        let known = UNITS.iter().map(|(u, _, _)| format!("_{u}")).collect::<Vec<_>>().join(", ");
        let mut names: Vec<(String, f64)> = Vec::new();
        for name in &raw[1..] {
            let (si, factor) = si_name(name).ok_or_else(|| {
                let unit = name.rsplit_once('_').map_or(name.as_str(), |(_, u)| u);
                err(
                    Some(header_line),
                    Some(name),
                    format!(
                        "unknown unit `{unit}`: name a column `<quantity>_<unit>` with the unit one of {known}, or a dimensionless signal ({})",
                        DIMENSIONLESS.join(", ")
                    ),
                )
            })?;
            if si == "time_s" {
                return Err(err(Some(header_line), Some(name), "a second time column".into()));
            }
            if names.iter().any(|(n, _)| *n == si) {
                return Err(err(
                    Some(header_line),
                    Some(name),
                    format!("the column appears twice (as `{si}`)"),
                ));
            }
            names.push((si, factor));
        }
        if names.is_empty() {
            return Err(err(Some(header_line), None, "no signal column after `time_s`".into()));
        }
        let mut time_s: Vec<f64> = Vec::new();
        let mut values: Vec<Vec<f64>> = vec![Vec::new(); names.len()];
        for (line, row) in lines {
            let cells: Vec<&str> = row.split(',').map(str::trim).collect();
            if cells.len() > raw.len() {
                // A decimal comma (`12,5`) splits a number in two: say so, and where.
                let names: Vec<&str> = raw.iter().map(String::as_str).collect();
                let (column, message) = crate::error::extra_fields(&cells, &names);
                return Err(err(Some(line), column.map(|c| names[c]), message));
            }
            if cells.len() != raw.len() {
                return Err(err(
                    Some(line),
                    None,
                    format!("{} values where the header has {} columns", cells.len(), raw.len()),
                ));
            }
            for (j, cell) in cells.iter().enumerate() {
                let v: f64 = cell
                    .parse()
                    .map_err(|_| err(Some(line), Some(&raw[j]), format!("`{cell}` is not a number")))?;
                if !v.is_finite() {
                    return Err(err(Some(line), Some(&raw[j]), format!("{v} is not a finite number")));
                }
                if j == 0 {
                    let t = v * time_factor;
                    if let Some(&prev) = time_s.last()
                        && t <= prev
                    {
                        return Err(err(
                            Some(line),
                            Some(&raw[0]),
                            format!(
                                "time {t} s is not after the previous row's {prev} s: times must be strictly increasing"
                            ),
                        ));
                    }
                    time_s.push(t);
                } else {
                    values[j - 1].push(v * names[j - 1].1);
                }
            }
        }
        if time_s.len() < MIN_SAMPLES {
            return Err(err(
                None,
                None,
                format!("{} rows: too few points, at least {MIN_SAMPLES} are needed", time_s.len()),
            ));
        }
        Ok(Self {
            source: file.to_owned(),
            time_s,
            columns: names.into_iter().map(|(n, _)| n).zip(values).collect(),
        })
    }

    /// A column by its SI name.
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        self.columns.iter().find(|(n, _)| n == name).map(|(_, v)| v.as_slice())
    }

    /// The sampling interval, s: the mean interval when the rows are uniformly spaced (every
    /// interval within 10⁻⁹ of it, relative: a logger's fixed rate, free of the rounding of the
    /// printed times), else the shortest.
    pub fn sample_interval_s(&self) -> f64 {
        let n = self.time_s.len();
        let mean = (self.time_s[n - 1] - self.time_s[0]) / (n - 1) as f64;
        if self.time_s.windows(2).all(|w| ((w[1] - w[0]) - mean).abs() <= 1e-9 * mean) {
            mean
        } else {
            self.min_interval_s()
        }
    }

    /// The shortest interval between two rows, s.
    pub fn min_interval_s(&self) -> f64 {
        self.time_s.windows(2).map(|w| w[1] - w[0]).fold(f64::INFINITY, f64::min)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn units_are_made_si_at_the_edge() {
        let m = Measured::from_csv_str(
            "time_ms,speed_rpm,speed_kmh,soc\n0,0,0,1\n1000,30,36,0.9\n2000,60,72,0.8\n",
            "m.csv",
        )
        .unwrap();
        assert_eq!(m.time_s, vec![0.0, 1.0, 2.0]);
        assert!((m.column("speed_radps").unwrap()[2] - 2.0 * std::f64::consts::PI).abs() < 1e-12);
        assert!((m.column("speed_mps").unwrap()[1] - 10.0).abs() < 1e-12);
    }

    #[test]
    fn bad_files_name_the_line_and_column() {
        let e = Measured::from_csv_str("time_s,current_furlong\n0,1\n1,2\n2,3\n", "m.csv").unwrap_err();
        assert!(e.to_string().contains("unknown unit `furlong`") && e.to_string().contains("m.csv:1"), "{e}");
        let e = Measured::from_csv_str("time_s,armature_current_a\n0,1\n1,2\n0.5,3\n", "m.csv").unwrap_err();
        assert!(e.to_string().contains("m.csv:4") && e.to_string().contains("strictly increasing"), "{e}");
        let e = Measured::from_csv_str("time_s,armature_current_a\n0,1\n1,2\n", "m.csv").unwrap_err();
        assert!(e.to_string().contains("too few points"), "{e}");
    }
}
