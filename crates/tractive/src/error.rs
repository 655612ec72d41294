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
/// names the text in errors (a path, or `preset NAME`).
pub fn load_toml<T, V>(
    text: &str,
    source: &str,
    validate: impl FnOnce(&T) -> Result<V, ParamError>,
) -> Result<V, LoadError>
where
    T: serde::de::DeserializeOwned,
{
    let config: T = toml::from_str(text).map_err(|e| {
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
