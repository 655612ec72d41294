//! Dotted keys on a vehicle file's TOML tree, spelt as the error messages name them:
//! `body.curb_mass_kg`, `auxiliary[0].power_w`, `motor.map.efficiency[2][3]`. One grammar for
//! every user: parsed ([`parse`]), read ([`get`]), replaced with any TOML value ([`set`]) and
//! listed ([`leaves`]). The numeric keys of sweeps and the optimiser ([`super::keys`]) and the
//! Python package's item access (`crates/tractive-py/src/vehicle.rs`) both stand on it.

use toml::Value;

/// One step of a dotted key: a table's key or an array's index.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Segment {
    /// A table's key.
    Name(String),
    /// An array's index.
    Index(usize),
}

/// The steps of `key` (`a.b[2][3].c`), or why it is not a dotted key, naming it.
pub fn parse(key: &str) -> Result<Vec<Segment>, String> {
    let mut out = Vec::new();
    for part in key.split('.') {
        let (name, mut rest) = part.split_at(part.find('[').unwrap_or(part.len()));
        if name.is_empty() {
            return Err(format!("`{key}`: an empty name where a key's name should be"));
        }
        out.push(Segment::Name(name.to_owned()));
        while !rest.is_empty() {
            let close = rest.find(']').filter(|_| rest.starts_with('['));
            let Some(close) = close else {
                return Err(format!("`{key}`: expected `[index]` after `{name}`"));
            };
            let i: usize = rest[1..close]
                .trim()
                .parse()
                .map_err(|_| format!("`{key}`: `{}` is not an index", &rest[..=close]))?;
            out.push(Segment::Index(i));
            rest = &rest[close + 1..];
        }
    }
    Ok(out)
}

/// The value at `path`, if there is one.
pub fn get<'a>(tree: &'a Value, path: &[Segment]) -> Option<&'a Value> {
    path.iter().try_fold(tree, |v, s| match (s, v) {
        (Segment::Name(k), Value::Table(t)) => t.get(k),
        (Segment::Index(i), Value::Array(a)) => a.get(*i),
        _ => None,
    })
}

/// `value` as the value it replaces takes it: a whole float given for an integer key becomes
/// the integer, an integer given for a float key the float.
fn like(old: Option<&Value>, value: Value) -> Value {
    match (old, value) {
        (Some(Value::Integer(_)), Value::Float(x)) if x.fract() == 0.0 && x.abs() < 9.0e15 => {
            Value::Integer(x as i64)
        }
        (Some(Value::Float(_)), Value::Integer(n)) => Value::Float(n as f64),
        (_, v) => v,
    }
}

/// Puts `value` at `path` (`key` names it in errors), creating missing tables on the way; an
/// array index must exist.
pub fn set(tree: &mut Value, key: &str, path: &[Segment], value: Value) -> Result<(), String> {
    let Some((last, path)) = path.split_last() else {
        return Err("an empty key".into());
    };
    let mut at = tree;
    let mut walked = String::new();
    for s in path {
        at = match (s, at) {
            (Segment::Name(k), Value::Table(t)) => {
                walked.push_str(if walked.is_empty() { "" } else { "." });
                walked.push_str(k);
                t.entry(k.clone()).or_insert_with(|| Value::Table(toml::Table::new()))
            }
            (Segment::Index(i), Value::Array(a)) => {
                let n = a.len();
                walked.push_str(&format!("[{i}]"));
                a.get_mut(*i).ok_or_else(|| {
                    format!("`{key}`: `{walked}` is out of range; the array has {n} entries")
                })?
            }
            (_, other) => {
                return Err(format!(
                    "`{key}`: `{walked}` is a {}, not a table or an array",
                    other.type_str()
                ));
            }
        };
    }
    match (last, at) {
        (Segment::Name(k), Value::Table(t)) => {
            let v = like(t.get(k), value);
            t.insert(k.clone(), v);
            Ok(())
        }
        (Segment::Index(i), Value::Array(a)) => {
            let n = a.len();
            let slot = a
                .get_mut(*i)
                .ok_or_else(|| format!("`{key}`: index {i} is out of range; the array has {n} entries"))?;
            *slot = like(Some(slot), value);
            Ok(())
        }
        (_, other) => Err(format!("`{key}`: `{walked}` is a {}, not a table or an array", other.type_str())),
    }
}

/// Every leaf's dotted key: scalars, and arrays of scalars as one key (their entries are
/// `key[i]`); arrays of tables are walked entry by entry.
pub fn leaves(tree: &Value) -> Vec<String> {
    fn walk(v: &Value, prefix: &str, out: &mut Vec<String>) {
        match v {
            Value::Table(t) => {
                for (k, x) in t {
                    let p = if prefix.is_empty() { k.clone() } else { format!("{prefix}.{k}") };
                    walk(x, &p, out);
                }
            }
            Value::Array(a) if !a.is_empty() && a.iter().all(Value::is_table) => {
                for (i, x) in a.iter().enumerate() {
                    walk(x, &format!("{prefix}[{i}]"), out);
                }
            }
            _ => out.push(prefix.to_owned()),
        }
    }
    let mut out = Vec::new();
    walk(tree, "", &mut out);
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use Segment::{Index, Name};

    #[test]
    fn keys_parse_into_names_and_indices() {
        assert_eq!(parse("body.curb_mass_kg").unwrap(), [Name("body".into()), Name("curb_mass_kg".into())]);
        assert_eq!(
            parse("motor.map.efficiency[2][3]").unwrap(),
            [Name("motor".into()), Name("map".into()), Name("efficiency".into()), Index(2), Index(3)]
        );
        assert_eq!(
            parse("auxiliary[ 0 ].power_w").unwrap(),
            [Name("auxiliary".into()), Index(0), Name("power_w".into())]
        );
        for bad in ["", "a..b", "a[x]", "a[1", "a[1]b", "[1]", "a.", "a[-1]"] {
            let e = parse(bad).unwrap_err();
            assert!(e.starts_with(&format!("`{bad}`")), "{bad}: {e}");
        }
    }

    #[test]
    fn set_replaces_keeps_the_kind_and_creates_tables() {
        let mut t: Value = toml::from_str("a = 1\nb = 2.5\nc = [1.0, 2.0]\n[[aux]]\np = 3.0\n").unwrap();
        for (k, v) in [("a", Value::Float(4.0)), ("b", Value::Integer(3)), ("c[1]", Value::Integer(7))] {
            set(&mut t, k, &parse(k).unwrap(), v).unwrap();
        }
        set(&mut t, "new.deep", &parse("new.deep").unwrap(), Value::String("x".into())).unwrap();
        assert_eq!(get(&t, &parse("a").unwrap()), Some(&Value::Integer(4)));
        assert_eq!(get(&t, &parse("b").unwrap()), Some(&Value::Float(3.0)));
        assert_eq!(get(&t, &parse("c[1]").unwrap()), Some(&Value::Float(7.0)));
        assert_eq!(get(&t, &parse("new.deep").unwrap()).and_then(Value::as_str), Some("x"));
        let e = set(&mut t, "c[5]", &parse("c[5]").unwrap(), Value::Float(1.0)).unwrap_err();
        assert!(e.contains("index 5 is out of range; the array has 2 entries"), "{e}");
        let e = set(&mut t, "a.x", &parse("a.x").unwrap(), Value::Float(1.0)).unwrap_err();
        assert!(e.contains("`a` is a integer, not a table or an array"), "{e}");
        assert_eq!(leaves(&t), ["a", "aux[0].p", "b", "c", "new.deep"]);
    }
}
