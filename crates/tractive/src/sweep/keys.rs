//! Swept keys: the vehicle file as a TOML tree, a number replaced by its dotted key, and the
//! vehicle built from the edited tree through the same validation a file goes through — so a bad
//! value is that run's error, with the message a file with that value would get.
//!
//! A key is any number of the vehicle's file, named as its errors name it (`body.curb_mass_kg`,
//! `battery.cells_in_series`, `auxiliary[0].power_w`, `motor.map.efficiency[2][3]`). A key the
//! file does not hold is refused before any run, with the keys it does hold.

use std::path::PathBuf;

use super::SweepError;
use crate::params::plausible::walk_numbers;
use crate::vehicle::{Vehicle, VehicleConfig};

/// One step of a dotted key: a table key or an array index.
#[derive(Debug, Clone, PartialEq, Eq)]
enum Segment {
    Name(String),
    Index(usize),
}

/// `a.b[2][3].c` as segments (`None`: not a well-formed key).
fn segments(key: &str) -> Option<Vec<Segment>> {
    let mut out = Vec::new();
    for part in key.split('.') {
        let (name, mut rest) = part.split_once('[').map_or((part, ""), |(n, r)| (n, r));
        if name.is_empty() {
            return None;
        }
        out.push(Segment::Name(name.to_owned()));
        while !rest.is_empty() {
            let (index, after) = rest.split_once(']')?;
            out.push(Segment::Index(index.parse().ok()?));
            rest = after.strip_prefix('[').unwrap_or(after);
            if !after.is_empty() && !after.starts_with('[') {
                return None;
            }
        }
    }
    Some(out)
}

fn lookup_mut<'a>(tree: &'a mut toml::Value, path: &[Segment]) -> Option<&'a mut toml::Value> {
    path.iter().try_fold(tree, |v, s| match s {
        Segment::Name(n) => v.as_table_mut()?.get_mut(n),
        Segment::Index(i) => v.as_array_mut()?.get_mut(*i),
    })
}

#[derive(Debug, Clone)]
struct Slot {
    key: String,
    path: Vec<Segment>,
    integer: bool,
}

/// A vehicle file ready to take swept values.
#[derive(Debug, Clone)]
pub struct Template {
    tree: toml::Value,
    base_dir: Option<PathBuf>,
    slots: Vec<Slot>,
}

/// The numeric keys of `tree`, array indices written `[i]`, `[j]`, … once per array (for an
/// error message: a map's hundreds of cells in one line).
pub fn key_patterns(tree: &toml::Value) -> Vec<String> {
    let mut seen: Vec<String> = Vec::new();
    walk_numbers(tree, &mut String::new(), &mut |path, _| {
        let mut pattern = String::with_capacity(path.len());
        let mut depth = 0;
        let mut in_index = false;
        for c in path.chars() {
            match c {
                '[' => {
                    in_index = true;
                    pattern.push('[');
                    pattern.push(['i', 'j', 'k', 'l'][depth.min(3)]);
                    depth += 1;
                }
                ']' => {
                    in_index = false;
                    pattern.push(']');
                }
                _ if in_index => {}
                _ => pattern.push(c),
            }
        }
        if !seen.contains(&pattern) {
            seen.push(pattern);
        }
    });
    seen
}

impl Template {
    /// `vehicle`'s file as a tree, with `keys` checked: each must name a number the file holds.
    pub fn new(vehicle: &Vehicle, keys: &[String]) -> Result<Self, SweepError> {
        let tree = toml::Value::try_from(&vehicle.config)
            .map_err(|e| SweepError::Design(format!("the vehicle cannot be written as TOML: {e}")))?;
        let mut t = Self { tree, base_dir: vehicle.base_dir.clone(), slots: Vec::with_capacity(keys.len()) };
        for key in keys {
            let found = segments(key).and_then(|p| {
                let v = lookup_mut(&mut t.tree, &p)?;
                match v {
                    toml::Value::Integer(_) => Some((p, true)),
                    toml::Value::Float(_) => Some((p, false)),
                    _ => None,
                }
            });
            let Some((path, integer)) = found else {
                return Err(SweepError::UnknownKey {
                    key: key.clone(),
                    vehicle: vehicle.name.clone(),
                    allowed: key_patterns(&t.tree).join(", "),
                });
            };
            t.slots.push(Slot { key: key.clone(), path, integer });
        }
        Ok(t)
    }

    /// Whether swept key `k` is a whole number in the file (`battery.cells_in_series`).
    pub fn is_integer(&self, k: usize) -> bool {
        self.slots[k].integer
    }

    /// The vehicle with `values` (one per key, in order) in place of the file's, validated as a
    /// file is; the error is the message such a file would get.
    pub fn vehicle(&self, values: &[f64]) -> Result<Vehicle, String> {
        let mut tree = self.tree.clone();
        for (slot, &v) in self.slots.iter().zip(values) {
            let new = if slot.integer {
                if v.fract() != 0.0 || v.abs() > 9.0e15 {
                    return Err(format!(
                        "`{}` = {}: the key takes a whole number",
                        slot.key,
                        crate::params::Number(v)
                    ));
                }
                toml::Value::Integer(v as i64)
            } else {
                toml::Value::Float(v)
            };
            // Every slot's path was found in this tree by `new`.
            if let Some(x) = lookup_mut(&mut tree, &slot.path) {
                *x = new;
            }
        }
        let config: VehicleConfig = tree.try_into().map_err(|e: toml::de::Error| {
            let m = e.to_string();
            m.trim().to_owned()
        })?;
        Vehicle::from_config(&config, self.base_dir.as_deref()).map_err(|e| e.to_string())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_parse_into_names_and_indices() {
        use Segment::{Index, Name};
        assert_eq!(
            segments("body.curb_mass_kg").unwrap(),
            [Name("body".into()), Name("curb_mass_kg".into())]
        );
        assert_eq!(
            segments("motor.map.efficiency[2][3]").unwrap(),
            [Name("motor".into()), Name("map".into()), Name("efficiency".into()), Index(2), Index(3)]
        );
        assert_eq!(
            segments("auxiliary[0].power_w").unwrap(),
            [Name("auxiliary".into()), Index(0), Name("power_w".into())]
        );
        for bad in ["", "a..b", "a[x]", "a[1", "a[1]b", "[1]"] {
            assert!(segments(bad).is_none(), "{bad}");
        }
    }

    #[test]
    fn the_untouched_tree_gives_the_same_vehicle() {
        let v = Vehicle::load("bmw-i3").unwrap();
        let t = Template::new(&v, &["body.curb_mass_kg".into()]).unwrap();
        let again = t.vehicle(&[1195.0]).unwrap();
        assert_eq!(again.config, v.config);
        let heavier = t.vehicle(&[1500.0]).unwrap();
        assert_eq!(heavier.body.mass_kg, 1600.0, "curb 1500 kg + payload 100 kg");
    }

    #[test]
    fn unknown_keys_name_the_keys_there_are() {
        let v = Vehicle::load("bmw-i3").unwrap();
        let e = Template::new(&v, &["body.mass_kg".into()]).unwrap_err().to_string();
        assert!(e.contains("`body.mass_kg`"), "{e}");
        assert!(e.contains("body.curb_mass_kg") && e.contains("motor.map.efficiency[i][j]"), "{e}");
        // A string key is not a number to sweep.
        assert!(Template::new(&v, &["motor.model".into()]).is_err());
        let t = Template::new(&v, &["battery.cells_in_series".into()]).unwrap();
        assert!(t.is_integer(0));
        assert_eq!(
            t.vehicle(&[90.5]).unwrap_err(),
            "`battery.cells_in_series` = 90.5: the key takes a whole number"
        );
        assert_eq!(t.vehicle(&[90.0]).unwrap().battery.series(), 90);
    }
}
