//! Errors that reach a user: a file that cannot be read or a value that is not allowed, located
//! by file, line and key.

use std::fmt;

use thiserror::Error;

use crate::params::ParamError;

mod words;

/// Where in an input file a problem is.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Location {
    /// The file (path, or `preset NAME`).
    pub source: String,
    /// 1-based line, where known.
    pub line: Option<usize>,
    /// 1-based column, where known.
    pub column: Option<usize>,
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.source)?;
        if let Some(l) = self.line {
            write!(f, ":{l}")?;
            if let Some(c) = self.column {
                write!(f, ":{c}")?;
            }
        }
        Ok(())
    }
}

/// A vehicle file that could not be loaded.
#[derive(Debug, Error)]
pub enum LoadError {
    /// The file could not be read.
    #[error("{path}: cannot read: {message}")]
    Io {
        /// The path.
        path: String,
        /// The OS error.
        message: String,
    },
    /// The file is empty.
    #[error(
        "{file}: the file is empty; a vehicle file needs at least `name`, [body], [road_load], [driveline], [brakes], [motor], [converter], [battery] and [regen]"
    )]
    Empty {
        /// The file.
        file: String,
    },
    /// The TOML is malformed, or a key is unknown, missing or of the wrong type.
    #[error("{at}: {message}")]
    Syntax {
        /// Where.
        at: Location,
        /// The parser's message.
        message: String,
    },
    /// A value is outside its allowed range.
    #[error("{at}: {error}")]
    Param {
        /// Where (the line of the key, where it could be found).
        at: Location,
        /// What is wrong.
        error: ParamError,
    },
    /// No preset of that name.
    #[error("no vehicle preset `{name}`; presets: {available}")]
    UnknownPreset {
        /// The name asked for.
        name: String,
        /// The names there are.
        available: String,
    },
}

/// Reads a whole input file. The error (without the path) says so when the path is a folder,
/// instead of the operating system's "Is a directory".
pub fn read_input(path: &std::path::Path) -> Result<Vec<u8>, String> {
    if path.is_dir() {
        return Err("is a folder, not a file".into());
    }
    std::fs::read(path).map_err(|e| e.to_string())
}

/// Reads a whole input file as text. The error (without the path) names a folder, and a file
/// that is not UTF-8 text (a binary file) with the byte where it stops being text and what was
/// `expected` (`a CSV such as …`), instead of the operating system's or Rust's words.
pub fn read_input_text(path: &std::path::Path, expected: &str) -> Result<String, String> {
    String::from_utf8(read_input(path)?).map_err(|e| {
        format!(
            "not UTF-8 text (a binary file?) at byte {}; {expected} is expected",
            e.utf8_error().valid_up_to()
        )
    })
}

/// Reads a TOML input file as text: a folder, a missing file or a file that is not UTF-8 text (a
/// binary file) is a [`LoadError::Io`] naming the path.
pub fn read_toml_text(path: &std::path::Path) -> Result<String, LoadError> {
    let shown = path.display().to_string();
    let bytes = read_input(path).map_err(|message| LoadError::Io { path: shown.clone(), message })?;
    String::from_utf8(bytes).map_err(|e| LoadError::Io {
        path: shown,
        message: format!(
            "not UTF-8 text (a binary file?) at byte {}; a TOML text file is expected",
            e.utf8_error().valid_up_to()
        ),
    })
}

/// Whether TOML text holds nothing but whitespace (and a byte-order mark).
pub fn is_blank(text: &str) -> bool {
    text.trim_start_matches('\u{feff}').trim().is_empty()
}

/// The fields of a CSV row that count against the header's columns: all but trailing empty ones
/// (`0,0,` from a spreadsheet that pads rows is two fields).
pub(crate) fn counted_fields(fields: &[&str]) -> usize {
    fields.iter().rposition(|f| !f.trim().is_empty()).map_or(0, |i| i + 1)
}

/// For a CSV row split at commas into more `fields` than the header's `headers`: the message
/// naming the row's problem, and the 0-based column it is in when that is clear. A number
/// written with a decimal comma (`12,5`) splits into two fields; where exactly one pair of
/// neighbouring fields reads as such a number, that column is named.
pub(crate) fn extra_fields(fields: &[&str], headers: &[&str]) -> (Option<usize>, String) {
    let unquoted = |s: &str| s.trim().trim_matches('"').trim().to_owned();
    let whole = |s: &str| {
        let s = s.strip_prefix(['-', '+']).unwrap_or(s);
        !s.is_empty() && s.bytes().all(|b| b.is_ascii_digit())
    };
    let digits = |s: &str| !s.is_empty() && s.bytes().all(|b| b.is_ascii_digit());
    let fields = &fields[..counted_fields(fields)];
    let f: Vec<String> = fields.iter().map(|s| unquoted(s)).collect();
    // A quoted `"12,5"` split by a reader that takes no quotes: its opening and closing quotes
    // mark the pair; else every pair of a whole number and digits is a candidate.
    let (opens, closes) = (|s: &str| s.trim().starts_with('"'), |s: &str| s.trim().ends_with('"'));
    let quoted: Vec<usize> = (0..f.len().saturating_sub(1))
        .filter(|&i| opens(fields[i]) && !closes(fields[i]) && closes(fields[i + 1]) && !opens(fields[i + 1]))
        .collect();
    let pairs: Vec<usize> = if quoted.is_empty() {
        (0..f.len().saturating_sub(1)).filter(|&i| whole(&f[i]) && digits(&f[i + 1])).collect()
    } else {
        quoted
    };
    let counted =
        format!("the row has {} fields where the header has {} columns", fields.len(), headers.len());
    match pairs.as_slice() {
        [i] if *i < headers.len() => (
            Some(*i),
            format!(
                "`{a},{b}` looks like a decimal comma: {counted}; write decimals with a decimal point (`{a}.{b}`)",
                a = f[*i],
                b = f[*i + 1]
            ),
        ),
        _ => {
            let names = headers.iter().map(|h| format!("`{}`", h.trim())).collect::<Vec<_>>().join(", ");
            (
                None,
                format!(
                    "{counted} ({names}): a decimal comma (`12,5`)? Write decimals with a decimal point (`12.5`)"
                ),
            )
        }
    }
}

/// A hint for a field that is not a number but would be with a decimal point instead of its one
/// comma (`"12,5"`, quoted): `; a decimal comma? …`, or nothing.
pub(crate) fn decimal_comma_hint(field: &str) -> String {
    let point = field.trim().replacen(',', ".", 1);
    if field.matches(',').count() == 1 && point.parse::<f64>().is_ok_and(f64::is_finite) {
        format!("; a decimal comma? Write decimals with a decimal point (`{point}`)")
    } else {
        String::new()
    }
}

/// Converts a byte offset into a 1-based (line, column).
pub fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let offset = offset.min(text.len());
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let column = before.rfind('\n').map_or(offset, |p| offset - p - 1) + 1;
    (line, column)
}

/// Finds the line that defines the dotted key `field` (e.g. `battery.cell.capacity_ah`,
/// `auxiliary[1].power_w`) in TOML text, falling back to the nearest enclosing table or key
/// that can be found. Array indices refer to `[[array]]` tables.
pub fn find_key_line(text: &str, field: &str) -> Option<usize> {
    let segments: Vec<String> =
        field.split('.').map(|s| s.split('[').next().unwrap_or(s).trim().to_owned()).collect();
    let array_index = |seg: &str| -> usize {
        field
            .split('.')
            .find(|s| s.starts_with(seg) && s.contains('['))
            .and_then(|s| s[s.find('[')? + 1..s.find(']')?].parse().ok())
            .unwrap_or(0)
    };
    for n in (1..=segments.len()).rev() {
        let (table, key) = (&segments[..n - 1], &segments[n - 1]);
        let mut header: Vec<String> = Vec::new();
        let mut seen: std::collections::HashMap<String, usize> = std::collections::HashMap::new();
        let mut in_wanted_array_entry = true;
        for (i, raw) in text.lines().enumerate() {
            let line = raw.split('#').next().unwrap_or("").trim();
            if let Some(h) = line.strip_prefix("[[").and_then(|l| l.strip_suffix("]]")) {
                header = h.split('.').map(|s| s.trim().to_owned()).collect();
                let count = seen.entry(h.trim().to_owned()).or_insert(0);
                in_wanted_array_entry = *count == array_index(&header[0]);
                *count += 1;
                if header == segments[..n] && in_wanted_array_entry {
                    return Some(i + 1);
                }
                continue;
            }
            if let Some(h) = line.strip_prefix('[').and_then(|l| l.strip_suffix(']')) {
                header = h.split('.').map(|s| s.trim().to_owned()).collect();
                in_wanted_array_entry = true;
                if header == segments[..n] {
                    return Some(i + 1);
                }
                continue;
            }
            if header == table
                && in_wanted_array_entry
                && let Some((k, _)) = line.split_once('=')
                && k.trim().trim_matches('"') == key
            {
                return Some(i + 1);
            }
        }
    }
    None
}

/// Parses TOML text into `T` (unknown keys, wrong types and syntax errors located by line and
/// column, and told in the file's words: the dotted key and the kinds, `words.rs`), then validates it with `validate`, locating its error by the key's line. `source`
/// names the text in errors (a path, or `preset NAME`). The values of `model`, `topology` and
/// `band_selection` are names read in any case (`model = "Series_DC"` is `series_dc`).
pub fn load_toml<T, V>(
    text: &str,
    source: &str,
    validate: impl FnOnce(&T) -> Result<V, ParamError>,
) -> Result<V, LoadError>
where
    T: serde::de::DeserializeOwned,
{
    // Model names in any case (`model = "Series_DC"`): parse a copy with them lower-cased, same
    // byte offsets, and locate and word errors in the text as written.
    let folded = words::fold_names(text);
    let config: T = toml::from_str(folded.as_deref().unwrap_or(text)).map_err(|e| {
        let (message, key_line) = words::describe(text, e.span().map(|s| s.start), e.message().trim());
        let (line, column) = match (key_line, e.span()) {
            (Some(l), _) => (Some(l), None),
            (None, Some(s)) => {
                let (l, c) = line_column(text, s.start);
                (Some(l), Some(c))
            }
            (None, None) => (None, None),
        };
        LoadError::Syntax { at: Location { source: source.to_owned(), line, column }, message }
    })?;
    validate(&config).map_err(|error| LoadError::Param {
        at: Location { source: source.to_owned(), line: find_key_line(text, error.field()), column: None },
        error,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_keys_tables_and_array_entries() {
        let t = "name = \"x\"\n[battery]\nmodel = \"rint\"\n[battery.cell]\ncapacity_ah = 4\n[[auxiliary]]\nname = \"a\"\npower_w = 1\n[[auxiliary]]\nname = \"b\"\npower_w = -1\n";
        assert_eq!(find_key_line(t, "battery.cell.capacity_ah"), Some(5));
        assert_eq!(find_key_line(t, "battery.cell.resistance_ohm"), Some(4));
        assert_eq!(find_key_line(t, "auxiliary[1].power_w"), Some(11));
        assert_eq!(find_key_line(t, "auxiliary[0].power_w"), Some(8));
        assert_eq!(find_key_line(t, "name"), Some(1));
        assert_eq!(line_column("ab\ncd", 4), (2, 2));
    }
}
