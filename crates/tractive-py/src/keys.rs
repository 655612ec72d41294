//! Dotted keys on a vehicle file's TOML tree, as the library's errors name them:
//! `body.curb_mass_kg`, `auxiliary[0].power_w`, `motor.flux.coefficients_v_s_per_rad[2]` —
//! read ([`get`]), replaced ([`set`]) and listed ([`leaves`]).
//!
//! The sweep and the optimiser keep their own (numbers only, on their hot path); this one takes
//! any TOML value, as a Python override may be a string, a table or an array.

use toml::Value;

/// One step of a dotted key.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Seg {
    /// A table's key.
    Key(String),
    /// An array's index.
    Index(usize),
}

/// The steps of `key`, or why it is not a dotted key.
pub fn parse(key: &str) -> Result<Vec<Seg>, String> {
    let mut out = Vec::new();
    for part in key.split('.') {
        let (name, mut rest) = match part.find('[') {
            Some(i) => (&part[..i], &part[i..]),
            None => (part, ""),
        };
        if name.is_empty() {
            return Err(format!("`{key}`: an empty name between dots"));
        }
        out.push(Seg::Key(name.to_owned()));
        while !rest.is_empty() {
            let close = rest.find(']').filter(|_| rest.starts_with('['));
            let Some(close) = close else {
                return Err(format!("`{key}`: expected `[index]` after `{name}`"));
            };
            let i: usize = rest[1..close]
                .trim()
                .parse()
                .map_err(|_| format!("`{key}`: `{}` is not an index", &rest[..=close]))?;
            out.push(Seg::Index(i));
            rest = &rest[close + 1..];
        }
    }
    Ok(out)
}

/// The value at `segs`, if there is one.
pub fn get<'a>(tree: &'a Value, segs: &[Seg]) -> Option<&'a Value> {
    segs.iter().try_fold(tree, |v, s| match (s, v) {
        (Seg::Key(k), Value::Table(t)) => t.get(k),
        (Seg::Index(i), Value::Array(a)) => a.get(*i),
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

/// Puts `value` at `segs` (`key` names it in errors), creating missing tables on the way; an
/// index must exist.
pub fn set(tree: &mut Value, key: &str, segs: &[Seg], value: Value) -> Result<(), String> {
    let Some((last, path)) = segs.split_last() else {
        return Err("an empty key".into());
    };
    let mut at = tree;
    let mut walked = String::new();
    for s in path {
        at = match (s, at) {
            (Seg::Key(k), Value::Table(t)) => {
                walked.push_str(if walked.is_empty() { "" } else { "." });
                walked.push_str(k);
                t.entry(k.clone()).or_insert_with(|| Value::Table(toml::Table::new()))
            }
            (Seg::Index(i), Value::Array(a)) => {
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
        (Seg::Key(k), Value::Table(t)) => {
            let v = like(t.get(k), value);
            t.insert(k.clone(), v);
            Ok(())
        }
        (Seg::Index(i), Value::Array(a)) => {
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
