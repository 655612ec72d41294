//! Open-loop driver: throttle and brake replayed from a recorded CSV file, linear between samples
//! and held at the first and last values outside the record — for measured driving such as 000's
//! go-kart runs, where the pedals (not a speed trace) are what was logged.
//!
//! Format (like drive-cycle CSV, `docs/cycles.md`): a header naming each column's unit, matched
//! case-insensitively, a unit in brackets or parentheses being the same as a suffix
//! (`throttle [%]` = `throttle_pct`). Columns: time (`time_s`, `time_seconds`, `time [s]`;
//! strictly increasing), throttle (`throttle` or `throttle_fraction` in [0, 1]; `throttle_pct`,
//! `throttle_percent`, `throttle [%]` in [0, 100]) and, optionally, brake (same units; 0 when
//! absent). Other columns are ignored; blank lines and `#` comments are skipped; fields are split
//! at commas and may be quoted, without commas inside; a row with more fields than the header is
//! an error (a decimal comma, `12,5`, splits a number in two; the message says so). A UTF-8
//! byte-order mark and CRLF line endings are accepted. At least two rows. Errors name the file,
//! the 1-based line and the column. Pedals are passed on as recorded, both may be above 0.

use std::io::Read;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use thiserror::Error;

use super::DriverOutput;
use crate::numeric::interp::{Segment, fraction, lerp, segment};

/// `[driver]` with `model = "open_loop"`.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct OpenLoopConfig {
    /// The CSV file, relative to the vehicle (or run) file.
    pub file: PathBuf,
}

/// A pedal file that cannot be used.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum PedalTraceError {
    /// The file could not be opened or read.
    #[error("{file}: cannot read the file: {message}")]
    Io {
        /// The file.
        file: String,
        /// The operating system's message.
        message: String,
    },
    /// Something wrong with a line as a whole: empty file, missing column, too few rows, not UTF-8.
    #[error("{file}:{line}: {message}")]
    Line {
        /// The file.
        file: String,
        /// 1-based line.
        line: u64,
        /// What is wrong and what is expected.
        message: String,
    },
    /// A header or value in one column.
    #[error("{file}:{line}, column {column} (`{header}`): {message}")]
    Field {
        /// The file.
        file: String,
        /// 1-based line.
        line: u64,
        /// 1-based column.
        column: usize,
        /// The column's header text.
        header: String,
        /// What is wrong and what is allowed.
        message: String,
    },
}

/// Validated pedal record.
#[derive(Debug, Clone, PartialEq)]
pub struct OpenLoop {
    time_s: Vec<f64>,
    throttle: Vec<f64>,
    brake: Vec<f64>,
}

/// Which quantity a header names, and the factor to a [0, 1] fraction (0 for time).
fn classify(normalised: &str) -> Option<(usize, Option<f64>)> {
    let unit = |rest: &str| match rest {
        "" | "_fraction" => Some(1.0),
        "_pct" | "_percent" | "_%" => Some(0.01),
        _ => None,
    };
    match normalised {
        "time_s" | "time_sec" | "time_seconds" => Some((0, Some(1.0))),
        "time" => Some((0, None)),
        h if h.starts_with("time_") => Some((0, None)),
        h => ["throttle", "brake"].iter().zip(1..).find_map(|(name, k)| {
            h.strip_prefix(name).filter(|r| r.is_empty() || r.starts_with('_')).map(|r| (k, unit(r)))
        }),
    }
}

/// Lower case, brackets and parentheses turned into an `_unit` suffix, runs of whitespace and
/// underscores collapsed to one `_` (as for drive cycles).
fn normalise(header: &str) -> String {
    let h: String = header
        .trim()
        .to_lowercase()
        .chars()
        .filter(|c| !matches!(c, ']' | ')'))
        .map(|c| if matches!(c, '[' | '(') { ' ' } else { c })
        .collect();
    h.split(|c: char| c.is_whitespace() || c == '_').filter(|p| !p.is_empty()).collect::<Vec<_>>().join("_")
}

fn field(text: &str) -> &str {
    let t = text.trim();
    t.strip_prefix('"').and_then(|t| t.strip_suffix('"')).map_or(t, str::trim)
}

const ALLOWED: [&str; 3] = [
    "time_s, time_seconds, time [s]",
    "throttle (0–1), throttle_pct, throttle [%]",
    "brake (0–1), brake_pct, brake [%]",
];

impl OpenLoop {
    /// Reads the file of `[driver]`, relative to `base_dir`.
    pub fn from_config(c: &OpenLoopConfig, base_dir: &Path) -> Result<Self, PedalTraceError> {
        Self::from_csv_path(&base_dir.join(&c.file))
    }

    /// Reads a pedal file.
    pub fn from_csv_path(path: &Path) -> Result<Self, PedalTraceError> {
        let file = path.display().to_string();
        let bytes = crate::error::read_input(path)
            .map_err(|message| PedalTraceError::Io { file: file.clone(), message })?;
        Self::from_csv_reader(&file, bytes.as_slice())
    }

    /// Reads pedal CSV text; `file` labels errors. Format: the module documentation.
    pub fn from_csv_reader<R: Read>(file: &str, mut reader: R) -> Result<Self, PedalTraceError> {
        let mut bytes = Vec::new();
        reader
            .read_to_end(&mut bytes)
            .map_err(|e| PedalTraceError::Io { file: file.to_owned(), message: e.to_string() })?;
        let text = String::from_utf8(bytes).map_err(|e| PedalTraceError::Io {
            file: file.to_owned(),
            message: format!(
                "not UTF-8 text (a binary file?) at byte {}; a CSV such as `time_s,throttle,brake` is expected",
                e.utf8_error().valid_up_to()
            ),
        })?;
        let text = text.strip_prefix('\u{feff}').unwrap_or(&text);
        let line_err = |line, message: String| PedalTraceError::Line { file: file.to_owned(), line, message };
        let mut lines =
            text.split('\n').zip(1u64..).map(|(l, n)| (n, l.strip_suffix('\r').unwrap_or(l))).filter(
                |(_, l)| {
                    let t = l.trim();
                    !t.is_empty() && !t.starts_with('#')
                },
            );
        let Some((header_line, header)) = lines.next() else {
            return Err(line_err(
                1,
                "the file is empty; expected a header such as `time_s,throttle,brake`".into(),
            ));
        };
        // Per quantity (time, throttle, brake): column index, header text, factor.
        let mut cols: [Option<(usize, String, f64)>; 3] = [None, None, None];
        let header_names: Vec<&str> = header.split(',').map(field).collect();
        for (index, raw) in header.split(',').enumerate() {
            let raw = field(raw);
            let Some((k, factor)) = classify(&normalise(raw)) else { continue };
            let err = |message: String| PedalTraceError::Field {
                file: file.to_owned(),
                line: header_line,
                column: index + 1,
                header: raw.to_owned(),
                message,
            };
            let Some(factor) = factor else {
                return Err(err(format!("unknown unit; allowed: {}", ALLOWED[k])));
            };
            if let Some((first, h, _)) = &cols[k] {
                return Err(err(format!("a second such column; the first is column {} (`{h}`)", first + 1)));
            }
            cols[k] = Some((index, raw.to_owned(), factor));
        }
        for k in 0..2 {
            if cols[k].is_none() {
                return Err(line_err(
                    header_line,
                    format!("the header has no such column; allowed: {}", ALLOWED[k]),
                ));
            }
        }

        let mut values: [Vec<f64>; 3] = [Vec::new(), Vec::new(), Vec::new()];
        let mut last_line = header_line;
        for (line, text) in lines {
            last_line = line;
            let fields: Vec<&str> = text.split(',').map(field).collect();
            if crate::error::counted_fields(&fields) > header_names.len() {
                let (column, message) = crate::error::extra_fields(&fields, &header_names);
                return Err(match column {
                    Some(c) => PedalTraceError::Field {
                        file: file.to_owned(),
                        line,
                        column: c + 1,
                        header: header_names[c].to_owned(),
                        message,
                    },
                    None => line_err(line, message),
                });
            }
            for (k, col) in cols.iter().enumerate() {
                let Some((index, header, factor)) = col else { continue };
                let err = |message: String| PedalTraceError::Field {
                    file: file.to_owned(),
                    line,
                    column: index + 1,
                    header: header.clone(),
                    message,
                };
                let raw = fields.get(*index).copied().unwrap_or("");
                let x = match raw.parse::<f64>() {
                    Ok(x) if x.is_finite() => x,
                    _ if raw.is_empty() => return Err(err("missing value".into())),
                    _ => {
                        let hint = crate::error::decimal_comma_hint(raw);
                        return Err(err(format!("`{raw}` is not a number{hint}")));
                    }
                };
                if k == 0 {
                    if let Some(&prev) = values[0].last()
                        && x <= prev
                    {
                        return Err(err(format!("time {x} s does not increase (previous {prev} s)")));
                    }
                } else if !(0.0..=1.0).contains(&(x * factor)) {
                    let range = if *factor == 1.0 { "[0, 1]" } else { "[0, 100] %" };
                    return Err(err(format!("{x} is out of range; allowed: {range}")));
                }
                values[k].push(x * factor);
            }
        }
        if values[0].len() < 2 {
            return Err(line_err(last_line, format!("{} data row(s); at least 2 needed", values[0].len())));
        }
        let [time_s, throttle, mut brake] = values;
        if cols[2].is_none() {
            brake = vec![0.0; time_s.len()];
        }
        Ok(Self { time_s, throttle, brake })
    }

    /// Recorded times, s.
    pub fn time_s(&self) -> &[f64] {
        &self.time_s
    }

    /// The pedals at time `t_s`, linear between samples, held outside the record.
    #[inline]
    pub fn at(&self, t_s: f64) -> DriverOutput {
        let t = &self.time_s;
        let i = match segment(t, t_s) {
            Segment::Below => return DriverOutput { throttle: self.throttle[0], brake: self.brake[0] },
            Segment::Above => {
                let n = t.len() - 1;
                return DriverOutput { throttle: self.throttle[n], brake: self.brake[n] };
            }
            Segment::Inside(i) => i,
        };
        let w = fraction(t_s, t[i], t[i + 1]);
        let at = |v: &[f64]| lerp(v[i], v[i + 1], w);
        DriverOutput { throttle: at(&self.throttle), brake: at(&self.brake) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn read(text: &str) -> Result<OpenLoop, PedalTraceError> {
        OpenLoop::from_csv_reader("p.csv", text.as_bytes())
    }

    #[test]
    fn headers_name_the_unit() {
        let d = read("# logged\ntime [s], Throttle [%], brake\n0, 0, 0\n2, 50, 0.5\n").unwrap();
        let o = d.at(1.0);
        assert!((o.throttle - 0.25).abs() < 1e-15 && (o.brake - 0.25).abs() < 1e-15, "{o:?}");
        assert_eq!(d.at(-1.0), DriverOutput::default());
        assert_eq!(d.at(9.0), DriverOutput { throttle: 0.5, brake: 0.5 });
        let d = read("\"time_s\",throttle_fraction,speed_kmh\r\n0,0.1,0\r\n1,0.3,5\r\n").unwrap();
        assert_eq!(d.at(0.5).brake, 0.0);
        assert!((d.at(0.5).throttle - 0.2).abs() < 1e-15);
    }

    #[test]
    fn errors_name_file_line_and_column() {
        let e = read("time_s,throttle_pct\n0,0\n\n1,120\n").unwrap_err();
        assert_eq!(
            e.to_string(),
            "p.csv:4, column 2 (`throttle_pct`): 120 is out of range; allowed: [0, 100] %"
        );
        let e = read("time_s,throttle\n0,0\n0,0.5\n").unwrap_err();
        assert!(e.to_string().starts_with("p.csv:3, column 1 (`time_s`): time 0 s does not increase"), "{e}");
        let e = read("time_s,throttle_volts\n0,0\n").unwrap_err();
        assert!(e.to_string().starts_with("p.csv:1, column 2 (`throttle_volts`): unknown unit"), "{e}");
        let e = read("time_s,brake\n0,0\n1,0\n").unwrap_err();
        assert!(
            e.to_string().starts_with("p.csv:1: the header has no such column; allowed: throttle"),
            "{e}"
        );
        let e = read("time_s,throttle\n0,x\n").unwrap_err();
        assert_eq!(e.to_string(), "p.csv:2, column 2 (`throttle`): `x` is not a number");
        let e = read("time_s,throttle\n0,0.1\n").unwrap_err();
        assert_eq!(e.to_string(), "p.csv:2: 1 data row(s); at least 2 needed");
        let e = OpenLoop::from_csv_path(Path::new("/nonexistent/p.csv")).unwrap_err();
        assert!(matches!(e, PedalTraceError::Io { .. }), "{e}");
    }
}
