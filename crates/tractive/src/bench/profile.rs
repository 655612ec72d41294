//! A bench's input profile: a CSV whose header names each column by the plant input it drives,
//! with the unit in the name (`time_s`, `armature_voltage_v`, `load_torque_nm`, …). Each row's
//! values hold until the next row (zero-order hold), as a data logger's samples or a signal
//! generator's steps do. Column names are read in any case. Blank lines and lines starting with
//! `#` are skipped; a UTF-8 byte-order mark and CRLF line endings are accepted. A row with more
//! fields than the header is an error (a decimal comma, `12,5`, splits a number in two; the
//! message says so). Every error names the file, the 1-based line and the column.

use std::path::Path;

use thiserror::Error;

/// A column a profile may hold.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BenchInput {
    /// `armature_voltage_v`: a separately excited or PM DC machine's armature supply, V.
    ArmatureVoltage,
    /// `field_voltage_v`: a separately excited machine's field supply, V.
    FieldVoltage,
    /// `voltage_v`: a series or shunt machine's one supply, V.
    Voltage,
    /// `d_voltage_v`: a PMSM's d-axis voltage, V.
    DVoltage,
    /// `q_voltage_v`: a PMSM's q-axis voltage, V.
    QVoltage,
    /// `load_torque_nm`: the load's torque on the shaft, opposing positive speed, N·m.
    LoadTorque,
    /// `speed_radps`: the shaft speed imposed by a dynamometer in speed mode, rad/s.
    Speed,
    /// `torque_ref_nm`: the controller's torque reference, N·m.
    TorqueRef,
    /// `armature_current_ref_a`: a DC machine's armature (series: winding) current reference
    /// through the controller's current loop, A.
    ArmatureCurrentRef,
    /// `field_current_ref_a`: a separately excited machine's field current reference through the
    /// controller's field loop, A (absent: the controller's rated field current).
    FieldCurrentRef,
    /// `d_current_ref_a`: a PMSM's d-axis current reference (peak phase), A (absent: 0).
    DCurrentRef,
    /// `q_current_ref_a`: a PMSM's q-axis current reference (peak phase), A.
    QCurrentRef,
}

impl BenchInput {
    /// Every input column, as named in a header.
    pub const ALL: [(&'static str, BenchInput); 12] = [
        ("armature_voltage_v", BenchInput::ArmatureVoltage),
        ("field_voltage_v", BenchInput::FieldVoltage),
        ("voltage_v", BenchInput::Voltage),
        ("d_voltage_v", BenchInput::DVoltage),
        ("q_voltage_v", BenchInput::QVoltage),
        ("load_torque_nm", BenchInput::LoadTorque),
        ("speed_radps", BenchInput::Speed),
        ("torque_ref_nm", BenchInput::TorqueRef),
        ("armature_current_ref_a", BenchInput::ArmatureCurrentRef),
        ("field_current_ref_a", BenchInput::FieldCurrentRef),
        ("d_current_ref_a", BenchInput::DCurrentRef),
        ("q_current_ref_a", BenchInput::QCurrentRef),
    ];

    /// The column name.
    pub fn name(self) -> &'static str {
        Self::ALL.iter().find(|(_, i)| *i == self).map_or("", |(n, _)| n)
    }

    /// Whether it is a current reference through the controller's current loops.
    pub fn is_current_ref(self) -> bool {
        matches!(
            self,
            BenchInput::ArmatureCurrentRef
                | BenchInput::FieldCurrentRef
                | BenchInput::DCurrentRef
                | BenchInput::QCurrentRef
        )
    }

    /// Whether it feeds the machine's terminals directly.
    pub fn is_voltage(self) -> bool {
        matches!(
            self,
            BenchInput::ArmatureVoltage
                | BenchInput::FieldVoltage
                | BenchInput::Voltage
                | BenchInput::DVoltage
                | BenchInput::QVoltage
        )
    }
}

/// A profile that cannot be used, located by file, line and column.
#[derive(Debug, Clone, PartialEq, Error)]
#[error("{file}{}: {message}", at(*.line, .column.as_deref()))]
pub struct ProfileError {
    /// The file.
    pub file: String,
    /// 1-based line, where known.
    pub line: Option<usize>,
    /// The column, where known.
    pub column: Option<String>,
    /// What is wrong.
    pub message: String,
}

fn at(line: Option<usize>, column: Option<&str>) -> String {
    match (line, column) {
        (Some(l), Some(c)) => format!(":{l}, column `{c}`"),
        (Some(l), None) => format!(":{l}"),
        (None, Some(c)) => format!(", column `{c}`"),
        (None, None) => String::new(),
    }
}

/// A validated profile: strictly increasing times and finite values.
#[derive(Debug, Clone, PartialEq)]
pub struct Profile {
    /// The file it came from.
    pub source: String,
    /// Row times, s.
    pub time_s: Vec<f64>,
    /// The input columns, in header order.
    pub columns: Vec<(BenchInput, Vec<f64>)>,
}

impl Profile {
    /// Reads a profile file.
    pub fn from_path(path: &Path) -> Result<Self, ProfileError> {
        let file = path.display().to_string();
        let bytes = crate::error::read_input(path).map_err(|e| ProfileError {
            file: file.clone(),
            line: None,
            column: None,
            message: format!("cannot read: {e}"),
        })?;
        let text = String::from_utf8(bytes).map_err(|e| ProfileError {
            file: file.clone(),
            line: None,
            column: None,
            message: format!(
                "not UTF-8 text (a binary file?) at byte {}; a CSV with a header such as `time_s,armature_voltage_v` is expected",
                e.utf8_error().valid_up_to()
            ),
        })?;
        Self::from_csv_str(&text, &file)
    }

    /// Parses CSV text; `file` names it in errors.
    pub fn from_csv_str(text: &str, file: &str) -> Result<Self, ProfileError> {
        let err = |line: Option<usize>, column: Option<&str>, message: String| ProfileError {
            file: file.to_owned(),
            line,
            column: column.map(str::to_owned),
            message,
        };
        let mut lines = text
            .trim_start_matches('\u{feff}')
            .lines()
            .enumerate()
            .map(|(i, l)| (i + 1, l.trim_end_matches('\r')))
            .filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'));
        let (header_line, header) = lines.next().ok_or_else(|| {
            err(None, None, "the file is empty: a header `time_s,<inputs>` and rows are expected".into())
        })?;
        let names: Vec<String> = header.split(',').map(|h| h.trim().to_ascii_lowercase()).collect();
        if names.first().map(String::as_str) != Some("time_s") {
            return Err(err(
                Some(header_line),
                names.first().map(String::as_str),
                "the first column must be `time_s`".into(),
            ));
        }
        let allowed = BenchInput::ALL.iter().map(|(n, _)| *n).collect::<Vec<_>>().join(", ");
        let mut kinds = Vec::new();
        for name in &names[1..] {
            let kind = BenchInput::ALL.iter().find(|(n, _)| n == name).map(|(_, k)| *k).ok_or_else(|| {
                err(
                    Some(header_line),
                    Some(name),
                    format!("unknown column; the inputs are: time_s, {allowed}"),
                )
            })?;
            if kinds.contains(&kind) {
                return Err(err(Some(header_line), Some(name), "the column appears twice".into()));
            }
            kinds.push(kind);
        }
        if kinds.is_empty() {
            return Err(err(
                Some(header_line),
                None,
                format!("no input column; give at least one of: {allowed}"),
            ));
        }
        let mut time_s: Vec<f64> = Vec::new();
        let mut values: Vec<Vec<f64>> = vec![Vec::new(); kinds.len()];
        for (line, row) in lines {
            let cells: Vec<&str> = row.split(',').map(str::trim).collect();
            let counted = crate::error::counted_fields(&cells);
            if counted > names.len() {
                let header: Vec<&str> = names.iter().map(String::as_str).collect();
                let (column, message) = crate::error::extra_fields(&cells, &header);
                return Err(err(Some(line), column.map(|c| header[c]), message));
            }
            let cells = &cells[..counted.max(cells.len().min(names.len()))];
            if cells.len() != names.len() {
                return Err(err(
                    Some(line),
                    None,
                    format!("{} values where the header has {} columns", cells.len(), names.len()),
                ));
            }
            for (j, cell) in cells.iter().enumerate() {
                let v: f64 = cell.parse().map_err(|_| {
                    let hint = crate::error::decimal_comma_hint(cell);
                    err(Some(line), Some(&names[j]), format!("`{cell}` is not a number{hint}"))
                })?;
                if !v.is_finite() {
                    return Err(err(Some(line), Some(&names[j]), format!("`{cell}` is not a finite number")));
                }
                if j == 0 {
                    if let Some(&prev) = time_s.last()
                        && v <= prev
                    {
                        return Err(err(
                            Some(line),
                            Some("time_s"),
                            format!(
                                "{v} is not greater than the previous row's {prev}; times must be strictly increasing"
                            ),
                        ));
                    }
                    time_s.push(v);
                } else {
                    values[j - 1].push(v);
                }
            }
        }
        if time_s.len() < 2 {
            return Err(err(None, None, "at least two rows are needed (a start and an end time)".into()));
        }
        Ok(Self { source: file.to_owned(), time_s, columns: kinds.into_iter().zip(values).collect() })
    }

    /// The column of an input, if the profile has it.
    pub fn column(&self, input: BenchInput) -> Option<&[f64]> {
        self.columns.iter().find(|(k, _)| *k == input).map(|(_, v)| v.as_slice())
    }

    /// The shortest interval between two rows, s.
    pub fn min_interval_s(&self) -> f64 {
        self.time_s.windows(2).map(|w| w[1] - w[0]).fold(f64::INFINITY, f64::min)
    }

    /// The row in force at time `t` (zero-order hold), from a cursor that only moves forward.
    #[inline]
    pub fn row_at(&self, t: f64, cursor: &mut usize) -> usize {
        while *cursor + 1 < self.time_s.len() && self.time_s[*cursor + 1] <= t + 1e-12 {
            *cursor += 1;
        }
        *cursor
    }
}
