//! The file's scalars as dotted names (`body.curb_mass_kg`, `battery.cell.capacity_ah`): the FMU's
//! parameters. [`scalars`] lists them with their values as written; [`with_overrides`] writes
//! changed values back into the TOML text, which the library then validates as it validates any
//! file — so a parameter out of range is refused with the library's own message, naming the key.
//!
//! Numbers (an integer stays an integer), booleans and strings are parameters, and so is every
//! element of an array, by its index from 0 as the library's errors name it
//! (`motor.flux.coefficients_v_s_per_rad[2]`, a map's `motor.efficiency_map.efficiency[3][5]`,
//! an array of tables' `x[0].field`). Keys with a dot inside their own name (quoted keys) and
//! dates are left as written.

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
        if key.contains('.') || key.contains('[') || key.is_empty() {
            continue;
        }
        let name = if prefix.is_empty() { key.clone() } else { format!("{prefix}.{key}") };
        walk_value(value, name, out);
    }
}

fn walk_value(value: &Value, name: String, out: &mut Vec<(String, Scalar)>) {
    let scalar = match value {
        Value::Table(t) => return walk(t, &name, out),
        Value::Array(a) => {
            for (i, v) in a.iter().enumerate() {
                walk_value(v, format!("{name}[{i}]"), out);
            }
            return;
        }
        Value::Float(x) => Scalar::Real(*x),
        Value::Integer(i) => match i32::try_from(*i) {
            Ok(i) => Scalar::Integer(i),
            Err(_) => Scalar::Real(*i as f64),
        },
        Value::Boolean(b) => Scalar::Boolean(*b),
        Value::String(s) => Scalar::String(s.clone()),
        Value::Datetime(_) => return,
    };
    out.push((name, scalar));
}

/// One step of a parameter's name: a key, or an array index.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Step<'a> {
    Key(&'a str),
    Index(usize),
}

/// `a.b[2][0].c` → `a`, `b`, 2, 0, `c`.
fn steps(name: &str) -> Result<Vec<Step<'_>>, String> {
    let bad = || format!("`{name}` is not a key of the file");
    let mut out = Vec::new();
    for part in name.split('.') {
        let (key, mut rest) = part.split_at(part.find('[').unwrap_or(part.len()));
        if key.is_empty() {
            return Err(bad());
        }
        out.push(Step::Key(key));
        while let Some(r) = rest.strip_prefix('[') {
            let close = r.find(']').ok_or_else(bad)?;
            out.push(Step::Index(r[..close].parse().map_err(|_| bad())?));
            rest = &r[close + 1..];
        }
        if !rest.is_empty() {
            return Err(bad());
        }
    }
    Ok(out)
}

/// The name without its array indices (`a.b_v[2]` → `a.b_v`), for its unit.
pub fn without_indices(name: &str) -> String {
    let mut out = String::with_capacity(name.len());
    let mut depth = 0;
    for c in name.chars() {
        match c {
            '[' => depth += 1,
            ']' => depth -= 1,
            _ if depth == 0 => out.push(c),
            _ => {}
        }
    }
    out
}

/// `text` with each `(dotted name, value)` written in place of the value the file gives.
pub fn with_overrides(text: &str, overrides: &[(&str, &Scalar)]) -> Result<String, String> {
    if overrides.is_empty() {
        return Ok(text.to_owned());
    }
    let table: Table = text.parse().map_err(|e: toml::de::Error| e.to_string())?;
    let mut root = Value::Table(table);
    for (name, value) in overrides {
        let v = match value {
            Scalar::Real(x) if x.is_finite() => Value::Float(*x),
            Scalar::Real(x) => return Err(format!("`{name}` = {x}: a parameter must be a finite number")),
            Scalar::Integer(i) => Value::Integer(i64::from(*i)),
            Scalar::Boolean(b) => Value::Boolean(*b),
            Scalar::String(s) => Value::String(s.clone()),
        };
        let mut at = &mut root;
        for step in steps(name)? {
            at = match (step, at) {
                (Step::Key(k), Value::Table(t)) => t.get_mut(k),
                (Step::Index(i), Value::Array(a)) => a.get_mut(i),
                _ => None,
            }
            .ok_or_else(|| format!("`{name}` is not a key of the file"))?;
        }
        *at = v;
    }
    let Value::Table(table) = root else { unreachable!("the root stays a table") };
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
                ("body.list[0]".into(), Scalar::Real(1.0)),
                ("body.list[1]".into(), Scalar::Real(2.0)),
                ("body.mass_kg".into(), Scalar::Real(1.5)),
                ("n".into(), Scalar::Integer(3)),
                ("name".into(), Scalar::String("a".into())),
            ]
        );
        let t = with_overrides(
            text,
            &[
                ("body.mass_kg", &Scalar::Real(2.25)),
                ("n", &Scalar::Integer(4)),
                ("body.list[1]", &Scalar::Real(5.0)),
            ],
        )
        .unwrap();
        let s2 = scalars(&t).unwrap();
        assert!(s2.contains(&("body.mass_kg".into(), Scalar::Real(2.25))));
        assert!(s2.contains(&("n".into(), Scalar::Integer(4))));
        assert!(s2.contains(&("body.list[1]".into(), Scalar::Real(5.0))));
        assert!(s2.contains(&("body.list[0]".into(), Scalar::Real(1.0))));
        // Nested arrays and arrays of tables.
        let text = "m = [[1.0, 2.0], [3.0, 4.0]]\n[[p]]\nx_v = 1.0\n[[p]]\nx_v = 2.0\n";
        let s = scalars(text).unwrap();
        assert!(s.contains(&("m[1][0]".into(), Scalar::Real(3.0))), "{s:?}");
        assert!(s.contains(&("p[1].x_v".into(), Scalar::Real(2.0))), "{s:?}");
        let t = with_overrides(text, &[("m[1][0]", &Scalar::Real(9.0)), ("p[1].x_v", &Scalar::Real(7.0))])
            .unwrap();
        let s = scalars(&t).unwrap();
        assert!(
            s.contains(&("m[1][0]".into(), Scalar::Real(9.0)))
                && s.contains(&("p[1].x_v".into(), Scalar::Real(7.0)))
        );
        assert_eq!(without_indices("p[1].x_v[0][2]"), "p.x_v");
        assert!(with_overrides(text, &[("nope.x", &Scalar::Real(1.0))]).is_err());
        assert!(with_overrides(text, &[("body.list[2]", &Scalar::Real(1.0))]).is_err(), "past the end");
        assert!(with_overrides(text, &[("body.list[x]", &Scalar::Real(1.0))]).is_err());
        assert!(with_overrides(text, &[("body.mass_kg[0]", &Scalar::Real(1.0))]).is_err(), "not an array");
        assert!(with_overrides(text, &[("body.mass_kg", &Scalar::Real(f64::NAN))]).is_err());
    }
}
