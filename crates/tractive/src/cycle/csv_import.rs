//! Reading drive cycles (and the columns of grade profiles) from CSV files whose header names the
//! unit of each column.
//!
//! A header is matched case-insensitively with surrounding whitespace trimmed; a unit in
//! brackets or parentheses is the same as a suffix (`time [s]` = `time (s)` = `time_s`,
//! `speed (km/h)` = `speed_km/h`). Both styles of the reference files are read: `time_s,speed_kmh`
//! (GTR 15 / R83 tables) and FASTSim's `time_seconds,speed_meters_per_second,grade` (EPA
//! schedules). Columns that name no known quantity are ignored; a column that names a known
//! quantity with an unknown unit (`speed_furlongs`) is an error. Blank lines and lines starting
//! with `#` are skipped. A UTF-8 byte-order mark and CRLF line endings are accepted. A row with
//! more fields than the header is an error (a decimal comma, `12,5`, splits a number in two; the
//! message says so). Every error names the file, the 1-based line and the column.

use std::f64::consts::FRAC_PI_4;
use std::io::Read;
use std::path::Path;

use super::{CycleError, DriveCycle};
use crate::units::{KMH_PER_MPS, MPS_PER_MPH};

/// How a value in a column's unit becomes SI.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Convert {
    /// Multiply by the factor.
    Scale(f64),
    /// Multiply by the factor, then take the arctangent (a grade given as rise/run or %).
    AtanOfScaled(f64),
}

impl Convert {
    fn apply(self, x: f64) -> f64 {
        match self {
            Self::Scale(k) => x * k,
            Self::AtanOfScaled(k) => (x * k).atan(),
        }
    }
}

/// What every value of a column must satisfy.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Check {
    /// Finite only.
    Finite,
    /// Strictly increasing from row to row.
    Increasing,
    /// `>= 0`.
    NonNegative,
    /// A road grade: `|θ| < π/4` after conversion.
    Grade,
}

/// A quantity a column can hold: the header names that select it and their units.
#[derive(Debug)]
pub(crate) struct Quantity {
    /// The quantity in words, for messages (`time`).
    pub what: &'static str,
    /// A header equal to this or starting with it plus `_` belongs to this quantity.
    pub prefix: &'static str,
    /// Accepted normalised header names and their conversion to SI.
    pub names: &'static [(&'static str, Convert)],
    /// The accepted names as shown in messages.
    pub allowed: &'static str,
    /// The check on every value.
    pub check: Check,
}

/// Time, s.
pub(crate) const TIME: Quantity = Quantity {
    what: "time",
    prefix: "time",
    names: &[
        ("time_s", Convert::Scale(1.0)),
        ("time_sec", Convert::Scale(1.0)),
        ("time_seconds", Convert::Scale(1.0)),
        ("cycsecs", Convert::Scale(1.0)),
    ],
    allowed: "time_s, time_seconds, time [s]",
    check: Check::Increasing,
};

/// Speed, m/s.
pub(crate) const SPEED: Quantity = Quantity {
    what: "speed",
    prefix: "speed",
    names: &[
        ("speed_mps", Convert::Scale(1.0)),
        ("speed_m/s", Convert::Scale(1.0)),
        ("speed_meters_per_second", Convert::Scale(1.0)),
        ("cycmps", Convert::Scale(1.0)),
        ("speed_kmh", Convert::Scale(1.0 / KMH_PER_MPS)),
        ("speed_kph", Convert::Scale(1.0 / KMH_PER_MPS)),
        ("speed_km/h", Convert::Scale(1.0 / KMH_PER_MPS)),
        ("speed_mph", Convert::Scale(MPS_PER_MPH)),
    ],
    allowed: "speed_mps, speed_kmh, speed_mph",
    check: Check::NonNegative,
};

/// Road grade, rad. The bare `grade` (FASTSim) is rise over run.
pub(crate) const GRADE: Quantity = Quantity {
    what: "grade",
    prefix: "grade",
    names: &[
        ("grade", Convert::AtanOfScaled(1.0)),
        ("grade_fraction", Convert::AtanOfScaled(1.0)),
        ("cycgrade", Convert::AtanOfScaled(1.0)),
        ("grade_pct", Convert::AtanOfScaled(0.01)),
        ("grade_percent", Convert::AtanOfScaled(0.01)),
        ("grade_%", Convert::AtanOfScaled(0.01)),
        ("grade_rad", Convert::Scale(1.0)),
        ("grade_deg", Convert::Scale(std::f64::consts::PI / 180.0)),
    ],
    allowed: "grade (rise/run), grade_pct, grade_rad, grade_deg",
    check: Check::Grade,
};

/// Distance along the road, m.
pub(crate) const DISTANCE: Quantity = Quantity {
    what: "distance",
    prefix: "distance",
    names: &[("distance_m", Convert::Scale(1.0)), ("distance_km", Convert::Scale(1000.0))],
    allowed: "distance_m, distance_km",
    check: Check::Increasing,
};

/// Elevation, m.
pub(crate) const ELEVATION: Quantity = Quantity {
    what: "elevation",
    prefix: "elevation",
    names: &[("elevation_m", Convert::Scale(1.0))],
    allowed: "elevation_m",
    check: Check::Finite,
};

/// Where a quantity was found in the header.
#[derive(Debug, Clone)]
pub(crate) struct Column {
    /// 0-based index in the record.
    pub index: usize,
    /// The header text as written (trimmed).
    pub header: String,
    convert: Convert,
}

/// The columns read from a file, in SI, one entry per requested quantity.
#[derive(Debug)]
pub(crate) struct Columns {
    /// The file label, for errors.
    pub file: String,
    /// The line of the header.
    pub header_line: u64,
    /// The last line read.
    pub last_line: u64,
    /// Number of data rows.
    pub rows: usize,
    /// Per requested quantity: where it was found, and its values in SI.
    pub found: Vec<Option<(Column, Vec<f64>)>>,
}

impl Columns {
    /// Takes the values of quantity `k`, or fails with [`CycleError::MissingColumn`].
    pub fn require(&mut self, k: usize, q: &Quantity) -> Result<Vec<f64>, CycleError> {
        match self.found.get_mut(k).and_then(Option::take) {
            Some((_, v)) => Ok(v),
            None => Err(CycleError::MissingColumn {
                file: self.file.clone(),
                line: self.header_line,
                quantity: q.what,
                allowed: q.allowed,
            }),
        }
    }

    /// Takes the values of quantity `k` if the file has that column.
    pub fn optional(&mut self, k: usize) -> Option<(Column, Vec<f64>)> {
        self.found.get_mut(k).and_then(Option::take)
    }

    /// Fails with [`CycleError::TooFewRows`] below `needed` data rows.
    pub fn need_rows(&self, needed: usize) -> Result<(), CycleError> {
        if self.rows < needed {
            return Err(CycleError::TooFewRows {
                file: self.file.clone(),
                line: self.last_line,
                rows: self.rows,
                needed,
            });
        }
        Ok(())
    }
}

/// Lower case, brackets and parentheses turned into an `_unit` suffix, runs of whitespace and
/// underscores collapsed to one `_`.
fn normalise(header: &str) -> String {
    let h = header.trim().to_lowercase();
    let h: String = h
        .chars()
        .filter(|c| !matches!(c, ']' | ')'))
        .map(|c| if matches!(c, '[' | '(') { ' ' } else { c })
        .collect();
    h.split(|c: char| c.is_whitespace() || c == '_').filter(|p| !p.is_empty()).collect::<Vec<_>>().join("_")
}

/// The lines of `bytes` with their 1-based numbers, without the line ending (`\n` or `\r\n`),
/// skipping blank lines and lines whose first non-blank character is `#`. A line that is not
/// UTF-8 is an error.
fn content_lines<'a>(
    file: &'a str,
    bytes: &'a [u8],
) -> impl Iterator<Item = Result<(u64, &'a str), CycleError>> + 'a {
    let bytes = bytes.strip_prefix("\u{feff}".as_bytes()).unwrap_or(bytes);
    bytes.split(|&b| b == b'\n').zip(1u64..).filter_map(move |(raw, line)| {
        let raw = raw.strip_suffix(b"\r").unwrap_or(raw);
        match std::str::from_utf8(raw) {
            Ok(text) => {
                let t = text.trim();
                (!t.is_empty() && !t.starts_with('#')).then_some(Ok((line, text)))
            }
            Err(e) => Some(Err(CycleError::Csv {
                file: file.to_owned(),
                line,
                message: format!("not valid UTF-8 after byte {} of the line", e.valid_up_to()),
            })),
        }
    })
}

/// Splits one line into trimmed fields with the CSV quoting rules (a field may be quoted,
/// `""` inside quotes is a quote).
fn split_fields(file: &str, line: u64, text: &str) -> Result<csv::StringRecord, CycleError> {
    // Unquoted lines (nearly all) split directly: building a csv reader per line costs ~0.1 ms.
    if !text.contains('"') {
        return Ok(text.split(',').map(str::trim).collect());
    }
    let mut rdr = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes());
    let mut record = csv::StringRecord::new();
    match rdr.read_record(&mut record) {
        Ok(_) => Ok(record),
        Err(e) => Err(CycleError::Csv { file: file.to_owned(), line, message: e.to_string() }),
    }
}

/// The allowed range of a checked column, in the column's unit, for messages.
fn grade_allowed(header_normalised: &str) -> &'static str {
    match header_normalised {
        "grade_pct" | "grade_percent" | "grade_%" => "-100 < grade < 100 (%)",
        "grade_rad" => "|grade| < 0.7854 (π/4 rad)",
        "grade_deg" => "-45 < grade < 45 (°)",
        _ => "-1 < grade < 1 (rise/run)",
    }
}

/// Reads the columns for `quantities` from CSV text. `file` labels errors.
pub(crate) fn read_columns<R: Read>(
    file: &str,
    mut reader: R,
    quantities: &[&Quantity],
) -> Result<Columns, CycleError> {
    let mut bytes = Vec::new();
    reader
        .read_to_end(&mut bytes)
        .map_err(|e| CycleError::Io { file: file.to_owned(), message: e.to_string() })?;
    let mut lines = content_lines(file, &bytes);
    let Some(first) = lines.next() else {
        return Err(CycleError::EmptyFile { file: file.to_owned(), line: 1 });
    };
    let (header_line, header_text) = first?;
    let header = split_fields(file, header_line, header_text)?;

    let mut columns: Vec<Option<Column>> = vec![None; quantities.len()];
    for (index, raw) in header.iter().enumerate() {
        let name = normalise(raw);
        let header = raw.to_owned();
        let Some(k) = quantities.iter().position(|q| {
            name == q.prefix
                || name.starts_with(&format!("{}_", q.prefix))
                || q.names.iter().any(|(n, _)| *n == name)
        }) else {
            continue;
        };
        let q = quantities[k];
        let Some(&(_, convert)) = q.names.iter().find(|(n, _)| *n == name) else {
            return Err(CycleError::UnknownUnit {
                file: file.to_owned(),
                line: header_line,
                column: index + 1,
                header,
                allowed: q.allowed,
            });
        };
        if let Some(first) = &columns[k] {
            return Err(CycleError::BadHeader {
                file: file.to_owned(),
                line: header_line,
                column: index + 1,
                header,
                message: format!(
                    "a second {} column; the first is column {} (`{}`)",
                    q.what,
                    first.index + 1,
                    first.header
                ),
            });
        }
        columns[k] = Some(Column { index, header, convert });
    }

    let mut values: Vec<Vec<f64>> = vec![Vec::new(); quantities.len()];
    // Previous raw value and its line, per quantity (for the increasing check).
    let mut previous: Vec<Option<(f64, u64)>> = vec![None; quantities.len()];
    let mut rows = 0;
    let mut last_line = header_line;
    for item in lines {
        let (line, text) = item?;
        last_line = line;
        let record = split_fields(file, line, text)?;
        let fields: Vec<&str> = record.iter().collect();
        if crate::error::counted_fields(&fields) > header.len() {
            let names: Vec<&str> = header.iter().collect();
            let (column, message) = crate::error::extra_fields(&fields, &names);
            let column = column.map(|c| (c + 1, names[c].to_owned()));
            return Err(CycleError::ExtraFields { file: file.to_owned(), line, column, message });
        }
        rows += 1;
        for (k, col) in columns.iter().enumerate() {
            let Some(col) = col else { continue };
            let q = quantities[k];
            let field = record.get(col.index).unwrap_or("");
            if field.is_empty() {
                return Err(CycleError::MissingValue {
                    file: file.to_owned(),
                    line,
                    column: col.index + 1,
                    header: col.header.clone(),
                });
            }
            let raw = match field.parse::<f64>() {
                Ok(x) if x.is_finite() => x,
                _ => {
                    return Err(CycleError::NotANumber {
                        file: file.to_owned(),
                        line,
                        column: col.index + 1,
                        header: col.header.clone(),
                        value: field.to_owned(),
                    });
                }
            };
            let si = col.convert.apply(raw) + 0.0; // `+ 0.0` turns −0 into 0
            let out_of_range = |allowed| CycleError::OutOfRange {
                file: file.to_owned(),
                line,
                column: col.index + 1,
                header: col.header.clone(),
                value: raw,
                allowed,
            };
            match q.check {
                Check::Finite => {}
                Check::NonNegative if raw < 0.0 => return Err(out_of_range(">= 0")),
                Check::NonNegative => {}
                Check::Grade if si.abs() >= FRAC_PI_4 => {
                    return Err(out_of_range(grade_allowed(&normalise(&col.header))));
                }
                Check::Grade => {}
                Check::Increasing => {
                    if let Some((prev, prev_line)) = previous[k]
                        && raw <= prev
                    {
                        return Err(CycleError::NotIncreasing {
                            file: file.to_owned(),
                            line,
                            column: col.index + 1,
                            header: col.header.clone(),
                            value: raw,
                            previous: prev,
                            previous_line: prev_line,
                        });
                    }
                    previous[k] = Some((raw, line));
                }
            }
            if !si.is_finite() {
                return Err(out_of_range("a value whose SI conversion is finite"));
            }
            values[k].push(si);
        }
    }

    let found = columns.into_iter().zip(values).map(|(c, v)| c.map(|c| (c, v))).collect();
    Ok(Columns { file: file.to_owned(), header_line, last_line, rows, found })
}

/// Opens `path` for reading, mapping the failure to [`CycleError::Io`].
pub(crate) fn open(path: &Path) -> Result<std::fs::File, CycleError> {
    let io = |message: String| CycleError::Io { file: path.display().to_string(), message };
    if path.is_dir() {
        return Err(io("is a folder, not a file".into()));
    }
    std::fs::File::open(path).map_err(|e| io(e.to_string()))
}

impl DriveCycle {
    /// Reads a cycle from a CSV file; the cycle is named after the file stem.
    /// Format: `docs/cycles.md` and [`DriveCycle::from_csv_reader`].
    pub fn from_csv_path(path: &Path) -> Result<Self, CycleError> {
        let file = open(path)?;
        let name =
            path.file_stem().map_or_else(|| path.display().to_string(), |s| s.to_string_lossy().into_owned());
        Self::from_csv_reader(&name, &path.display().to_string(), file)
    }

    /// Reads a cycle named `name` from CSV text; `source` labels errors (normally the path).
    ///
    /// Required columns: time (`time_s`, `time_seconds`, `time [s]`) and speed (`speed_mps`,
    /// `speed_meters_per_second`, `speed_kmh`, `speed_kph`, `speed_mph`). Optional: grade
    /// (`grade` = rise/run as in FASTSim, `grade_pct`, `grade_rad`, `grade_deg`; zero if absent).
    /// Time must increase strictly, speed be `>= 0`, grade under 45°; at least two data rows.
    pub fn from_csv_reader<R: Read>(name: &str, source: &str, reader: R) -> Result<Self, CycleError> {
        let mut cols = read_columns(source, reader, &[&TIME, &SPEED, &GRADE])?;
        let time = cols.require(0, &TIME)?;
        let speed = cols.require(1, &SPEED)?;
        cols.need_rows(2)?;
        let grade = cols.optional(2).map_or_else(|| vec![0.0; time.len()], |(_, g)| g);
        Self::new(name, time, speed, grade)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn read(text: &str) -> Result<DriveCycle, CycleError> {
        DriveCycle::from_csv_reader("t", "t.csv", text.as_bytes())
    }

    #[test]
    fn headers_are_normalised() {
        assert_eq!(normalise(" Time [s] "), "time_s");
        assert_eq!(normalise("speed (km/h)"), "speed_km/h");
        assert_eq!(normalise("SPEED__KMH"), "speed_kmh");
        assert_eq!(normalise("grade"), "grade");
    }

    #[test]
    fn units_are_read_from_the_header() {
        let kmh = read("time_s,speed_kmh\n0,0\n1,36\n").unwrap();
        assert!((kmh.speed_mps()[1] - 10.0).abs() < 1e-12);
        let mph = read("Time (s), Speed_MPH\n0,0\n1,10\n").unwrap();
        assert!((mph.speed_mps()[1] - 4.4704).abs() < 1e-12);
        let fastsim = read("time_seconds,speed_meters_per_second,grade\n0,0,0\n1,5,0.02\n").unwrap();
        assert_eq!(fastsim.speed_mps()[1], 5.0);
        assert!((fastsim.grade_rad()[1] - 0.02_f64.atan()).abs() < 1e-15);
        let pct = read("time_s,speed_mps,grade_pct,road_type\n0,0,2,x\n1,1,-2,y\n").unwrap();
        assert!((pct.grade_rad()[1] + 0.02_f64.atan()).abs() < 1e-15);
        let deg = read("time_s,speed_mps,grade_deg\n0,0,1\n1,1,1\n").unwrap();
        assert!((deg.grade_rad()[0] - 1f64.to_radians()).abs() < 1e-15);
    }

    #[test]
    fn comments_blank_lines_and_crlf_are_accepted() {
        let c = read("# exported by hand\r\ntime_s,speed_kmh\r\n0,0\r\n\r\n1,3.6\r\n# end\r\n").unwrap();
        assert_eq!(c.len(), 2);
        assert_eq!(c.time_s(), &[0.0, 1.0]);
        let bom = read("\u{feff}time_s,speed_kmh\r\n0,0\r\n1,3.6\r\n").unwrap();
        assert_eq!(bom.speed_mps(), &[0.0, 1.0]);
        let quoted = read("\"time_s\",\"speed_kmh\"\n\"0\",0\n1,\" 3.6 \"\n").unwrap();
        assert_eq!(quoted.speed_mps(), &[0.0, 1.0]);
    }

    #[test]
    fn crlf_line_numbers_are_exact() {
        let e = read("time_s,speed_kmh\r\n0,0\r\n\r\n\r\n1,-1\r\n").unwrap_err();
        assert!(e.to_string().starts_with("t.csv:5, column 2"), "{e}");
    }

    #[test]
    fn line_numbers_count_comments_and_blank_lines() {
        let e = read("# c\ntime_s,speed_kmh\n0,0\n\n1,x\n").unwrap_err();
        assert!(e.to_string().starts_with("t.csv:5, column 2 (`speed_kmh`)"), "{e}");
    }

    #[test]
    fn duplicate_and_too_few_rows_are_errors() {
        let e = read("time_s,speed_kmh,speed_mps\n0,0,0\n").unwrap_err();
        assert!(e.to_string().contains("column 3 (`speed_mps`): a second speed column"), "{e}");
        let e = read("time_s,speed_kmh\n0,0\n").unwrap_err();
        assert!(matches!(e, CycleError::TooFewRows { rows: 1, needed: 2, .. }), "{e}");
    }

    #[test]
    fn grade_of_45_degrees_or_more_is_out_of_range() {
        let e = read("time_s,speed_kmh,grade_pct\n0,0,0\n1,0,100\n").unwrap_err();
        assert!(e.to_string().contains("t.csv:3, column 3 (`grade_pct`): 100 is out of range"), "{e}");
    }

    #[test]
    fn bad_utf8_is_a_csv_error_with_a_line() {
        let e =
            DriveCycle::from_csv_reader("t", "t.csv", &b"time_s,speed_kmh\n0,0\n1,\xff\n"[..]).unwrap_err();
        assert!(matches!(e, CycleError::Csv { line: 3, .. }), "{e}");
    }
}
