//! The TOML parser's messages in the file's words: the dotted key at fault and the kinds in
//! words ("body.curb_mass_kg: expected a number, found the string \"heavy\"") instead of serde's
//! Rust type names ("invalid type: string \"heavy\", expected f64").
//!
//! The key comes from the parser's span, looked up in a light scan of the text ([`entries`]):
//! the table headers and the `key = value` lines with their byte ranges. Inside a tagged enum
//! (`[motor]` with `model = "…"`) serde reports only the table; the key is then the one in that
//! table (or its sub-tables) whose value is the one the message quotes.

/// One `key = value` in the text.
#[derive(Debug, Clone, PartialEq)]
struct Entry {
    /// Dotted path, table included (`body.curb_mass_kg`).
    path: String,
    /// 1-based line of the key.
    line: usize,
    /// Byte range from the key to the end of the value.
    start: usize,
    value_start: usize,
    end: usize,
    /// The end of the value's last line, its comment included.
    line_end: usize,
}

impl Entry {
    /// The value's text; empty where the scan found none (`key =` at the end of a line, where
    /// the value's end falls before its start).
    fn value<'a>(&self, text: &'a str) -> &'a str {
        text.get(self.value_start..self.end).unwrap_or("")
    }
}

/// One `[table]` or `[[array]]` header.
#[derive(Debug, Clone, PartialEq)]
struct Header {
    path: String,
    line: usize,
    start: usize,
}

fn unquote(segment: &str) -> String {
    segment.trim().trim_matches('"').trim_matches('\'').to_owned()
}

fn dotted(key: &str) -> Vec<String> {
    key.split('.').map(unquote).collect()
}

/// The headers and entries of `text`, in order. Strings, comments and multi-line arrays and
/// inline tables are followed; anything malformed just ends an entry early.
fn entries(text: &str) -> (Vec<Header>, Vec<Entry>) {
    let (mut headers, mut entries) = (Vec::new(), Vec::new());
    let mut table: Vec<String> = Vec::new();
    let mut offset = 0;
    let mut open: Option<(Entry, i32)> = None;
    for (i, raw) in text.split_inclusive('\n').enumerate() {
        let line_start = offset;
        offset += raw.len();
        let (body_start, mut depth) = match open.take() {
            Some((e, d)) => {
                open = Some((e, d));
                (0, d)
            }
            None => {
                let trimmed = raw.trim_start();
                let indent = raw.len() - trimmed.len();
                if trimmed.starts_with('[') {
                    let inner = trimmed.trim_start_matches('[');
                    let name = inner.split(']').next().unwrap_or("");
                    table = dotted(name);
                    headers.push(Header { path: table.join("."), line: i + 1, start: line_start + indent });
                    continue;
                }
                let Some(eq) = trimmed.find('=').filter(|_| !trimmed.starts_with('#')) else { continue };
                let mut path = table.clone();
                path.extend(dotted(&trimmed[..eq]));
                let value_start = line_start
                    + indent
                    + eq
                    + 1
                    + (trimmed[eq + 1..].len() - trimmed[eq + 1..].trim_start().len());
                let e = Entry {
                    path: path.join("."),
                    line: i + 1,
                    start: line_start + indent,
                    value_start,
                    end: 0,
                    line_end: 0,
                };
                open = Some((e, 0));
                (indent + eq + 1, 0)
            }
        };
        // Follow brackets and strings to the end of this line's part of the value.
        let mut chars = raw[body_start..].char_indices().peekable();
        let mut value_end = line_start + raw.trim_end().len();
        while let Some((j, c)) = chars.next() {
            match c {
                '#' => {
                    value_end = line_start + body_start + raw[body_start..body_start + j].trim_end().len();
                    break;
                }
                '"' | '\'' => {
                    let mut escaped = false;
                    for (_, d) in chars.by_ref() {
                        if c == '"' && d == '\\' && !escaped {
                            escaped = true;
                            continue;
                        }
                        if d == c && !escaped {
                            break;
                        }
                        escaped = false;
                    }
                }
                '[' | '{' => depth += 1,
                ']' | '}' => depth -= 1,
                _ => {}
            }
        }
        if let Some((mut e, _)) = open.take() {
            e.end = value_end;
            e.line_end = line_start + raw.trim_end_matches(['\n', '\r']).len();
            if depth > 0 {
                open = Some((e, depth));
            } else {
                entries.push(e);
            }
        }
    }
    if let Some((mut e, _)) = open {
        e.end = text.len();
        e.line_end = text.len();
        entries.push(e);
    }
    (headers, entries)
}

/// The keys whose values name a variant of a closed set (a model, a chopper topology, an Alltrax
/// band rule): read in any case.
const NAME_KEYS: [&str; 3] = ["model", "topology", "band_selection"];

/// `text` with the string value of every [`NAME_KEYS`] key (`model = "Series_DC"`, on its own
/// line) in ASCII lower case, or `None` if there is nothing to change. Lower-casing ASCII keeps
/// every byte offset, so the parser's spans and lines still point into the text as written.
pub(super) fn fold_names(text: &str) -> Option<String> {
    let (_, entries) = entries(text);
    let mut bytes: Option<Vec<u8>> = None;
    for e in &entries {
        let key = e.path.rsplit('.').next().unwrap_or("");
        if !NAME_KEYS.contains(&key) {
            continue;
        }
        let value = e.value(text).trim_end();
        let Some(quote) = value.chars().next().filter(|c| matches!(c, '"' | '\'')) else { continue };
        let inner = &value[1..];
        let Some(close) = inner.find(quote) else { continue };
        let inner = &inner[..close];
        if inner.contains('\\') || !inner.bytes().any(|b| b.is_ascii_uppercase()) {
            continue;
        }
        let start = e.value_start + 1;
        let b = bytes.get_or_insert_with(|| text.as_bytes().to_vec());
        b[start..start + inner.len()].make_ascii_lowercase();
    }
    // ASCII lower-casing of whole characters keeps the text UTF-8.
    bytes.map(|b| String::from_utf8(b).unwrap_or_else(|_| text.to_owned()))
}

/// At a comma at byte `offset` between digits (`12,5`): the digits before and after it.
fn decimal_comma_at(text: &str, offset: usize) -> Option<(&str, &str)> {
    let (before, after) = (text.get(..offset)?, text.get(offset..)?.strip_prefix(',')?);
    let start = before.trim_end_matches(|c: char| c.is_ascii_digit()).len();
    let end = after.find(|c: char| !c.is_ascii_digit()).unwrap_or(after.len());
    let (whole, fraction) = (&before[start..], &after[..end]);
    (!whole.is_empty() && !fraction.is_empty()).then_some((whole, fraction))
}

/// The quoted string that starts at byte `offset`, without its quotes.
fn quoted_at(text: &str, offset: usize) -> Option<&str> {
    let rest = text.get(offset..)?;
    let quote = rest.chars().next().filter(|c| matches!(c, '"' | '\''))?;
    let inner = &rest[1..];
    inner.find(quote).map(|end| &inner[..end])
}

/// The element indices of an array value at `offset` (`[3]`, `[3][2]`), counted from the
/// value's start.
fn indices(text: &str, value_start: usize, offset: usize) -> String {
    let mut stack: Vec<usize> = Vec::new();
    let mut in_string: Option<char> = None;
    for c in text.get(value_start..offset.min(text.len())).unwrap_or("").chars() {
        match (in_string, c) {
            (Some(q), _) if c == q => in_string = None,
            (Some(_), _) => {}
            (None, '"' | '\'') => in_string = Some(c),
            (None, '[') => stack.push(0),
            (None, ']') => {
                stack.pop();
            }
            (None, ',') => {
                if let Some(n) = stack.last_mut() {
                    *n += 1;
                }
            }
            _ => {}
        }
    }
    stack.iter().map(|n| format!("[{n}]")).collect()
}

/// What serde's "expected …" names, in words.
fn expected_words(e: &str) -> String {
    let e = e.trim();
    match e {
        "f64" | "f32" => "a number".into(),
        "u8" | "u16" | "u32" | "u64" | "u128" | "usize" => "a non-negative whole number".into(),
        "i8" | "i16" | "i32" | "i64" | "i128" | "isize" => "a whole number".into(),
        "a boolean" | "bool" => "true or false".into(),
        "a string" | "a borrowed string" | "string" | "char" => "a string in quotes".into(),
        "a sequence" | "sequence" => "an array".into(),
        "a map" | "map" => "a table".into(),
        "variant identifier" => "a name in quotes".into(),
        _ if e.starts_with("struct ") || e.starts_with("a map") => "a table".into(),
        _ if e.starts_with("a sequence") || e.starts_with("an array") => "an array".into(),
        _ => e.to_owned(),
    }
}

/// What serde's "invalid type: …" found, in words, and the literal to look for in the text.
fn found_words(u: &str) -> (String, Option<String>) {
    let u = u.trim();
    let literal = |p: &str| u.strip_prefix(p).map(|v| v.trim().trim_matches('`').to_owned());
    if let Some(s) = u.strip_prefix("string ") {
        return (format!("the string {s}"), Some(s.to_owned()));
    }
    if let Some(v) = literal("floating point") {
        return (format!("the number {v}"), Some(v));
    }
    if let Some(v) = literal("integer") {
        return (format!("the whole number {v}"), Some(v));
    }
    if let Some(v) = literal("boolean") {
        return (v.clone(), Some(v));
    }
    match u {
        "sequence" => ("an array".into(), Some("[".into())),
        "map" => ("a table or a date".into(), None),
        _ => (u.to_owned(), None),
    }
}

/// A located key: its dotted path and, when found by value rather than by the span, its line.
struct Key {
    path: String,
    line: Option<usize>,
}

/// The key at byte `offset`: the entry whose key or value holds it (with array indices), or the
/// table whose header is there.
fn key_at(text: &str, offset: usize) -> Option<(Key, Option<&'static str>)> {
    let (headers, entries) = entries(text);
    if let Some(e) = entries.iter().find(|e| (e.start..=e.line_end.max(e.start)).contains(&offset)) {
        let idx = if offset >= e.value_start { indices(text, e.value_start, offset) } else { String::new() };
        return Some((Key { path: format!("{}{idx}", e.path), line: None }, None));
    }
    let h = headers.iter().rev().find(|h| h.start <= offset)?;
    Some((Key { path: h.path.clone(), line: None }, Some("table")))
}

/// In the table `table` and its sub-tables, the first key for which `pred` holds.
fn find_in_table(text: &str, table: &str, pred: impl Fn(&Entry, &str) -> bool) -> Option<Key> {
    let (_, entries) = entries(text);
    let inside = |p: &str| table.is_empty() || p.starts_with(&format!("{table}."));
    entries
        .iter()
        .filter(|e| inside(&e.path))
        .find(|e| pred(e, e.value(text).trim()))
        .map(|e| Key { path: e.path.clone(), line: Some(e.line) })
}

/// In the table `table` and its sub-tables, the first key whose value is `literal`, or an array
/// with `literal` as an element (then with its index).
fn find_value(text: &str, table: &str, literal: &str) -> Option<Key> {
    let (_, entries) = entries(text);
    let inside = |p: &str| table.is_empty() || p.starts_with(&format!("{table}."));
    for e in entries.iter().filter(|e| inside(&e.path)) {
        let value = e.value(text);
        if value.trim() == literal || (literal == "[" && value.trim_start().starts_with('[')) {
            return Some(Key { path: e.path.clone(), line: Some(e.line) });
        }
        if !value.trim_start().starts_with('[') {
            continue;
        }
        // An element: the literal between separators.
        let sep = |c: Option<char>| c.is_none_or(|c| matches!(c, '[' | ']' | ',') || c.is_whitespace());
        let mut from = 0;
        while let Some(i) = value[from..].find(literal) {
            let at = from + i;
            let (before, after) =
                (value[..at].chars().next_back(), value[at + literal.len()..].chars().next());
            if sep(before) && sep(after) {
                let idx = indices(text, e.value_start, e.value_start + at);
                let line = e.line + value[..at].matches('\n').count();
                return Some(Key { path: format!("{}{idx}", e.path), line: Some(line) });
            }
            from = at + literal.len();
        }
    }
    None
}

/// The parser's message for the error at byte `offset` (if known), in the file's words; and the
/// line of the key when it was found elsewhere than at the span.
pub(super) fn describe(text: &str, offset: Option<usize>, message: &str) -> (String, Option<usize>) {
    let located = offset.and_then(|o| key_at(text, o));
    let at_table = located.as_ref().is_some_and(|(_, t)| t.is_some());
    let mut key = located.map(|(k, _)| k);
    let table = || key.as_ref().map_or(String::new(), |k| k.path.clone());
    let name = |k: &Option<Key>| k.as_ref().map_or("the file".to_owned(), |k| k.path.clone());

    let type_error =
        message.strip_prefix("invalid type: ").or_else(|| message.strip_prefix("invalid value: "));
    if let Some(rest) = type_error
        && let Some((found, expected)) = rest.rsplit_once(", expected ")
    {
        let (found, literal) = found_words(found);
        if at_table && let Some(lit) = literal {
            let t = table();
            key = find_value(text, &t, &lit).or(key);
        }
        let m = format!("{}: expected {}, found {found}", name(&key), expected_words(expected));
        return (m, key.and_then(|k| k.line));
    }
    if let Some(rest) = message.strip_prefix("unknown field `")
        && let Some((field, allowed)) = rest.split_once('`')
    {
        if at_table {
            let t = table();
            let last = |e: &Entry| e.path.rsplit('.').next() == Some(field);
            key = find_in_table(text, &t, |e, _| last(e))
                .or(key.map(|k| Key { path: format!("{}.{field}", k.path), line: None }));
        }
        let allowed = allowed.trim_start_matches(',').trim();
        let allowed = allowed
            .strip_prefix("expected one of ")
            .map_or(allowed.to_owned(), |a| format!("allowed keys: {a}"));
        let allowed =
            if allowed == "there are no fields" { "the table takes no keys".to_owned() } else { allowed };
        return (format!("{}: unknown key; {allowed}", name(&key)), key.and_then(|k| k.line));
    }
    if let Some(rest) = message.strip_prefix("missing field `") {
        let field = rest.trim_end_matches('`');
        return (format!("{}: missing key `{field}`", name(&key)), None);
    }
    if let Some(rest) = message.strip_prefix("unknown variant `")
        && let Some((v, allowed)) = rest.split_once('`')
    {
        let allowed = allowed.trim_start_matches(',').trim().replacen("expected one of", "allowed:", 1);
        // Names are read lower-cased (`fold_names`): show the value as written.
        let written =
            offset.and_then(|o| quoted_at(text, o)).filter(|w| w.eq_ignore_ascii_case(v)).unwrap_or(v);
        return (format!("{}: unknown value `{written}`; {allowed}", name(&key)), None);
    }
    if message == "duplicate key" {
        let m = if at_table {
            format!("[{}]: the table is defined twice", table())
        } else {
            format!("{}: the key is set twice", name(&key))
        };
        return (m, None);
    }
    if let Some(rest) = message.strip_prefix("cannot extend value of type ") {
        let kind = rest.trim_end_matches(" with a dotted key");
        let kind = match kind {
            "float" | "integer" => "a number",
            "string" => "a string",
            "boolean" => "true or false",
            "array" => "an array",
            other => other,
        };
        let dotted = name(&key);
        let value = dotted.rsplit_once('.').map_or(dotted.as_str(), |(v, _)| v);
        return (format!("{value}: is {kind}, so the dotted key {dotted} cannot add a key to it"), None);
    }
    if message.starts_with("string values must be quoted")
        && let (Some(k), Some(o)) = (&key, offset)
    {
        let rest = text[o.min(text.len())..].lines().next().unwrap_or("").trim();
        let m = if rest.is_empty() || rest.starts_with('#') {
            "the value is missing"
        } else {
            "a string value must be in quotes (\"…\")"
        };
        return (format!("{}: {m}", k.path), None);
    }
    if message.starts_with("unexpected key or value")
        && let (Some(k), Some(o)) = (&key, offset)
        && let Some((whole, fraction)) = decimal_comma_at(text, o)
    {
        let m = format!(
            "{}: `{whole},{fraction}` looks like a decimal comma; write decimals with a decimal point (`{whole}.{fraction}`)",
            k.path
        );
        return (m, None);
    }
    match key {
        Some(k) if !at_table => (format!("{}: {message}", k.path), None),
        _ => (message.to_owned(), None),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at(text: &str, needle: &str, message: &str) -> (String, Option<usize>) {
        describe(text, Some(text.find(needle).unwrap()), message)
    }

    #[test]
    fn type_errors_name_the_key_and_the_kinds_in_words() {
        let t = "name = \"x\"\n[body]\ncurb_mass_kg = \"heavy\"  # a comment\n[battery]\ncells = 96.5\n";
        let m = at(t, "\"heavy\"", "invalid type: string \"heavy\", expected f64");
        assert_eq!(m.0, "body.curb_mass_kg: expected a number, found the string \"heavy\"");
        let m = at(t, "96.5", "invalid type: floating point `96.5`, expected u32");
        assert_eq!(m.0, "battery.cells: expected a non-negative whole number, found the number 96.5");
    }

    #[test]
    fn array_elements_carry_their_index_across_lines() {
        let t = "[cell.ocv]\nsoc = [0.0,\n  0.5, \"a\", # x, y\n  1.0]\n[m]\neff = [[1, 2], [3, \"b\"]]\n";
        assert_eq!(
            at(t, "\"a\"", "invalid type: string \"a\", expected f64").0,
            "cell.ocv.soc[2]: expected a number, found the string \"a\""
        );
        assert_eq!(
            at(t, "\"b\"", "invalid type: string \"b\", expected f64").0,
            "m.eff[1][1]: expected a number, found the string \"b\""
        );
    }

    #[test]
    fn inside_a_tagged_table_the_key_is_found_by_its_value() {
        let t = "[motor]\nmodel = \"dc\"\nr_ohm = 1.35\n\n[motor.flux]\nk = true\nwarp = 3\n";
        let m = describe(t, Some(0), "invalid type: boolean `true`, expected f64");
        assert_eq!(m, ("motor.flux.k: expected a number, found true".into(), Some(6)));
        let m = describe(t, Some(0), "unknown field `warp`, expected one of `k`, `kmax`");
        assert_eq!(m, ("motor.flux.warp: unknown key; allowed keys: `k`, `kmax`".into(), Some(7)));
        let t = "[motor]\nmodel = \"dc\"\n[motor.flux]\nc = [0.1,\n  -0.2, \"a\"]\n";
        let m = describe(t, Some(0), "invalid type: string \"a\", expected f64");
        assert_eq!(m, ("motor.flux.c[2]: expected a number, found the string \"a\"".into(), Some(5)));
    }

    #[test]
    fn names_are_folded_in_place_and_a_key_without_a_value_is_no_panic() {
        let t =
            "[motor]\nmodel = \"Series_DC\" # Was\nfile = \"Maps/A.csv\"\n[c]\ntopology = 'Two_Quadrant'\n";
        let folded = fold_names(t).unwrap();
        assert_eq!(folded, t.replace("Series_DC", "series_dc").replace("Two_Quadrant", "two_quadrant"));
        assert_eq!(fold_names("[motor]\nmodel = \"pmsm\"\n"), None);
        // Found by fuzzing (docs/fuzzing.md): `model =` then a comment made the value's end fall
        // before its start, and slicing the text panicked.
        assert_eq!(fold_names("[motor]\nmodel = # no value\n"), None);
        let t = "[motor]\nmodel = # no value\nx = 1\n";
        let _ = describe(t, Some(0), "invalid type: integer `1`, expected f64");
        let _ = describe(t, Some(0), "unknown field `y`, expected one of `x`");
    }

    #[test]
    fn a_decimal_comma_is_named_as_one() {
        let t = "[body]\ncurb_mass_kg = 12,5\n";
        let m = describe(t, Some(t.find(',').unwrap()), "unexpected key or value, expected newline, `#`");
        assert_eq!(
            m.0,
            "body.curb_mass_kg: `12,5` looks like a decimal comma; write decimals with a decimal point (`12.5`)"
        );
        let t = "[body]\nx = [1, 2]\ny = 1,\n";
        let m = describe(t, Some(t.rfind(',').unwrap()), "unexpected key or value, expected newline, `#`");
        assert_eq!(m.0, "body.y: unexpected key or value, expected newline, `#`");
    }

    #[test]
    fn duplicate_and_dotted_keys_and_missing_ones() {
        let t = "[body]\nmass = 1.0\nmass = 2.0\n";
        assert_eq!(at(t, "mass = 2", "duplicate key").0, "body.mass: the key is set twice");
        let t = "[body]\nmass = 1.0\nmass.x = 2.0\n";
        assert_eq!(
            at(t, "mass.x", "cannot extend value of type float with a dotted key").0,
            "body.mass: is a number, so the dotted key body.mass.x cannot add a key to it"
        );
        let t = "[body]\nmass = 1.0\n[body]\n";
        assert_eq!(
            describe(t, Some(t.rfind('[').unwrap() + 1), "duplicate key").0,
            "[body]: the table is defined twice"
        );
        assert_eq!(describe(t, Some(0), "missing field `payload_kg`").0, "body: missing key `payload_kg`");
        assert_eq!(describe("", None, "missing field `name`").0, "the file: missing key `name`");
        let t = "[body]\nmass =   # kg\nname = heavy\n";
        let m = "string values must be quoted, expected literal string";
        assert_eq!(describe(t, Some(t.find('#').unwrap()), m).0, "body.mass: the value is missing");
        assert_eq!(
            describe(t, Some(t.find("heavy").unwrap()), m).0,
            "body.name: a string value must be in quotes (\"…\")"
        );
    }
}
