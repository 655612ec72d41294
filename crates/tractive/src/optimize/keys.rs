//! A vehicle file's numeric key, named by its dotted path as the error messages name it
//! (`driveline.gear_ratio`, `battery.strings_in_parallel`, `auxiliary[0].power_w`), read and set
//! on the file's TOML tree, and the file validated again — so a varied key is checked exactly as
//! if it had been written in the file, with the same errors.
//!
//! A key whose value in the file is a TOML integer (`cells_in_series`, `strings_in_parallel`,
//! `pole_pairs`) is **discrete**: a value set on it is rounded to the nearest integer.

use std::path::Path;

use crate::params::ParamError;
use crate::vehicle::{Vehicle, VehicleConfig};

/// Whether a key takes real or whole values.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum KeyKind {
    /// A real number.
    Real,
    /// An integer (values are rounded).
    Integer,
}

/// The segments of a dotted key with array indices: `auxiliary[0].power_w` →
/// `[("auxiliary", Some(0)), ("power_w", None)]`.
fn segments(key: &str) -> Result<Vec<(String, Option<usize>)>, ParamError> {
    let bad =
        || ParamError::invalid(key, "not a dotted key (e.g. `driveline.gear_ratio`, `auxiliary[0].power_w`)");
    if key.trim().is_empty() {
        return Err(bad());
    }
    key.split('.')
        .map(|s| match s.split_once('[') {
            Some((name, rest)) => {
                let idx = rest.strip_suffix(']').and_then(|i| i.parse().ok()).ok_or_else(bad)?;
                Ok((name.to_owned(), Some(idx)))
            }
            None if !s.is_empty() => Ok((s.to_owned(), None)),
            None => Err(bad()),
        })
        .collect()
}

fn walk<'a>(tree: &'a mut toml::Value, key: &str) -> Result<&'a mut toml::Value, ParamError> {
    let mut v = tree;
    for (name, idx) in segments(key)? {
        v = v
            .get_mut(&name)
            .ok_or_else(|| ParamError::invalid(key, format!("no key `{name}` in the vehicle file here")))?;
        if let Some(i) = idx {
            v = v
                .get_mut(i)
                .ok_or_else(|| ParamError::invalid(key, format!("`{name}` has no entry [{i}]")))?;
        }
    }
    Ok(v)
}

fn tree_of(c: &VehicleConfig) -> Result<toml::Value, ParamError> {
    toml::Value::try_from(c)
        .map_err(|e| ParamError::invalid("name", format!("the file cannot be re-read as TOML: {e}")))
}

/// The kind and current value of `key` in `c`; an error when the key is absent or not a number.
pub fn read_key(c: &VehicleConfig, key: &str) -> Result<(KeyKind, f64), ParamError> {
    let mut tree = tree_of(c)?;
    match walk(&mut tree, key)? {
        toml::Value::Integer(i) => Ok((KeyKind::Integer, *i as f64)),
        toml::Value::Float(x) => Ok((KeyKind::Real, *x)),
        other => Err(ParamError::invalid(key, format!("is a {}, not a number", other.type_str()))),
    }
}

/// `c` with each `(key, value)` set (an integer key rounded), validated again into a vehicle.
pub fn with_values(
    c: &VehicleConfig,
    base_dir: Option<&Path>,
    values: &[(&str, f64)],
) -> Result<Vehicle, ParamError> {
    let mut tree = tree_of(c)?;
    for &(key, value) in values {
        if !value.is_finite() {
            return Err(ParamError::NotFinite { field: key.to_owned() });
        }
        let slot = walk(&mut tree, key)?;
        *slot = match slot {
            toml::Value::Integer(_) => toml::Value::Integer(value.round() as i64),
            toml::Value::Float(_) => toml::Value::Float(value),
            other => {
                return Err(ParamError::invalid(key, format!("is a {}, not a number", other.type_str())));
            }
        };
    }
    let cfg: VehicleConfig =
        tree.try_into().map_err(|e: toml::de::Error| ParamError::invalid("name", e.to_string()))?;
    Vehicle::from_config(&cfg, base_dir)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_are_read_set_and_rounded() {
        let v = Vehicle::load("muev").unwrap();
        assert_eq!(read_key(&v.config, "driveline.gear_ratio").unwrap(), (KeyKind::Real, 4.0));
        assert_eq!(read_key(&v.config, "battery.strings_in_parallel").unwrap(), (KeyKind::Integer, 1.0));
        assert_eq!(
            read_key(&v.config, "motor.armature_resistance.current_a[1]").unwrap(),
            (KeyKind::Real, 30.0)
        );
        let w = with_values(
            &v.config,
            None,
            &[("driveline.gear_ratio", 5.5), ("battery.strings_in_parallel", 2.6)],
        )
        .unwrap();
        assert_eq!((w.driveline.gear_ratio, w.battery.parallel()), (5.5, 3));
        // Unknown keys, non-numbers, bad indices and out-of-range values are errors on the key.
        assert_eq!(read_key(&v.config, "driveline.gear").unwrap_err().field(), "driveline.gear");
        assert_eq!(read_key(&v.config, "motor").unwrap_err().field(), "motor");
        assert_eq!(read_key(&v.config, "auxiliary[0].power_w").unwrap_err().field(), "auxiliary[0].power_w");
        assert_eq!(read_key(&v.config, "a..b").unwrap_err().field(), "a..b");
        let e = with_values(&v.config, None, &[("driveline.gear_ratio", -1.0)]).unwrap_err();
        assert_eq!(e.field(), "driveline.gear_ratio");
    }
}
