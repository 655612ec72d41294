//! The file's scalars as dotted names (`body.curb_mass_kg`, `battery.cell.capacity_ah`): the FMU's
//! parameters. [`scalars`] lists them with their values as written; [`with_overrides`] writes
//! changed values back into the TOML text, which the library then validates as it validates any
//! file — so a parameter out of range is refused with the library's own message, naming the key.
//!
//! Only scalars outside arrays are parameters: numbers (an integer stays an integer), booleans
//! and strings. Array elements (tables of a map, a resistance curve) and keys with a dot inside
//! their own name are left as written.

use toml::{Table, Value};

/// A scalar value of the file (the FMU parameter's type follows it).
#[derive(Debug, Clone, PartialEq)]
pub enum Scalar {
    /// A float (FMI Real / Float64).
    Real(f64),
    /// An integer in the 32-bit range (FMI Integer / Int32).
    Integer(i32),
    /// A boolean.
    Boolean(bool),
    /// A string.
    String(String),
}

/// Every scalar of `text` by dotted name, tables in key order (the order is the same every time).
pub fn scalars(text: &str) -> Result<Vec<(String, Scalar)>, String> {
    let table: Table = text.parse().map_err(|e: toml::de::Error| e.to_string())?;
    let mut out = Vec::new();
    walk(&table, "", &mut out);
    Ok(out)
}

fn walk(table: &Table, prefix: &str, out: &mut Vec<(String, Scalar)>) {
    for (key, value) in table {
        if key.contains('.') || key.is_empty() {
            continue;
        }
        let name = if prefix.is_empty() { key.clone() } else { format!("{prefix}.{key}") };
        let scalar = match value {
            Value::Table(t) => {
                walk(t, &name, out);
                continue;
            }
            Value::Float(x) => Scalar::Real(*x),
            Value::Integer(i) => match i32::try_from(*i) {
                Ok(i) => Scalar::Integer(i),
                Err(_) => Scalar::Real(*i as f64),
            },
            Value::Boolean(b) => Scalar::Boolean(*b),
            Value::String(s) => Scalar::String(s.clone()),
            Value::Array(_) | Value::Datetime(_) => continue,
        };
        out.push((name, scalar));
    }
}

/// `text` with each `(dotted name, value)` written in place of the value the file gives.
pub fn with_overrides(text: &str, overrides: &[(&str, &Scalar)]) -> Result<String, String> {
    if overrides.is_empty() {
        return Ok(text.to_owned());
    }
    let mut table: Table = text.parse().map_err(|e: toml::de::Error| e.to_string())?;
    for (name, value) in overrides {
        let mut parts: Vec<&str> = name.split('.').collect();
        let last = parts.pop().ok_or_else(|| format!("empty parameter name `{name}`"))?;
        let mut t = &mut table;
        for p in parts {
            t = match t.get_mut(p) {
                Some(Value::Table(inner)) => inner,
                _ => return Err(format!("`{name}` is not a key of the file")),
            };
        }
        let v = match value {
            Scalar::Real(x) if x.is_finite() => Value::Float(*x),
            Scalar::Real(x) => return Err(format!("`{name}` = {x}: a parameter must be a finite number")),
            Scalar::Integer(i) => Value::Integer(i64::from(*i)),
            Scalar::Boolean(b) => Value::Boolean(*b),
            Scalar::String(s) => Value::String(s.clone()),
        };
        t.insert(last.to_owned(), v);
    }
    toml::to_string(&table).map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn flattens_scalars_and_writes_them_back() {
        let text = "name = \"a\"\nn = 3\n[body]\nmass_kg = 1.5\nlist = [1.0, 2.0]\n[body.inner]\non = true\n";
        let s = scalars(text).unwrap();
        assert_eq!(
            s,
            vec![
                ("body.inner.on".into(), Scalar::Boolean(true)),
                ("body.mass_kg".into(), Scalar::Real(1.5)),
                ("n".into(), Scalar::Integer(3)),
                ("name".into(), Scalar::String("a".into())),
            ]
        );
        let t = with_overrides(text, &[("body.mass_kg", &Scalar::Real(2.25)), ("n", &Scalar::Integer(4))])
            .unwrap();
        let s2 = scalars(&t).unwrap();
        assert!(s2.contains(&("body.mass_kg".into(), Scalar::Real(2.25))));
        assert!(s2.contains(&("n".into(), Scalar::Integer(4))));
        assert!(with_overrides(text, &[("nope.x", &Scalar::Real(1.0))]).is_err());
        assert!(with_overrides(text, &[("body.mass_kg", &Scalar::Real(f64::NAN))]).is_err());
    }
}
