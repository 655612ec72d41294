//! A vehicle file's numbers by their dotted keys, as the error messages name them
//! (`body.curb_mass_kg`, `battery.cells_in_series`, `auxiliary[0].power_w`,
//! `motor.map.efficiency[2][3]`): read, and set with the vehicle validated again — so a varied
//! key is checked exactly as if it had been written in the file, with the same errors. Used by
//! `tractive sweep` (`sweep/runner.rs`) and `tractive optimize` (`optimize/mod.rs`).
//!
//! A key whose value in the file is a TOML integer (`cells_in_series`, `strings_in_parallel`,
//! `pole_pairs`) is **discrete** ([`KeyKind::Integer`]): a value with a fraction is rounded or
//! refused, as the caller chooses ([`Integers`]).
//!
//! **Two ways to the same vehicle.** The reference is the file's own path: the whole file as a
//! TOML tree, the numbers replaced, the tree read back into a [`VehicleConfig`] and validated by
//! [`Vehicle::from_config`] (serde, every component, every plausible range). The fast path gives
//! the same vehicle for a fraction of the work: only the sections holding the keys are written
//! as trees and read back (`sections.rs`), [`Vehicle::with_sections`] rebuilds only the
//! components that read them, and only the changed numbers are checked against their plausible
//! ranges (every other number passed when the template's vehicle was built). Where the fast path
//! meets an error — a section that does not read back, a component's check, a plausible range —
//! the reference path runs instead, so an error's text is always the file's. Tests hold the two
//! equal, vehicle for vehicle, for every numeric key of every preset.

use super::dotted::{self, Segment};
use super::sections::{Sections, section_tree, set_section};
use super::{Vehicle, VehicleConfig, config_tree};
use crate::params::ParamError;
use crate::params::plausible::{self, Plausible, walk_numbers};

/// Whether a key takes real or whole values.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum KeyKind {
    /// A real number.
    Real,
    /// An integer.
    Integer,
}

/// What a value with a fraction does to an integer key.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Integers {
    /// Rounded to the nearest whole number (an optimiser's continuous variable).
    Round,
    /// Refused: [`SetError::WholeNumber`] (a sweep's value is taken as given).
    Refuse,
}

/// Why a vehicle with the given values cannot be built.
#[derive(Debug, Clone, PartialEq)]
pub enum SetError {
    /// An integer key was given a value with a fraction (or beyond ±9·10¹⁵) under
    /// [`Integers::Refuse`].
    WholeNumber {
        /// The key.
        key: String,
        /// The value given.
        value: f64,
    },
    /// The edited file does not read back as a vehicle file (e.g. a negative count): the TOML
    /// reader's message.
    File(String),
    /// The edited file reads but does not validate.
    Invalid(ParamError),
}

impl std::fmt::Display for SetError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::WholeNumber { key, value } => {
                write!(f, "`{key}` = {}: the key takes a whole number", crate::params::Number(*value))
            }
            Self::File(m) => f.write_str(m.trim()),
            Self::Invalid(e) => e.fmt(f),
        }
    }
}

/// `a.b[2][3].c` as segments ([`dotted::parse`]); an error naming the key when it is not a
/// dotted key.
fn segments(key: &str) -> Result<Vec<Segment>, ParamError> {
    dotted::parse(key).map_err(|_| {
        ParamError::invalid(key, "not a dotted key (e.g. `driveline.gear_ratio`, `auxiliary[0].power_w`)")
    })
}

/// The value at `path` in `tree`; an error naming `key` and the step that is missing.
fn lookup_mut<'a>(
    tree: &'a mut toml::Value,
    key: &str,
    path: &[Segment],
) -> Result<&'a mut toml::Value, ParamError> {
    let mut v = tree;
    let mut last = "";
    for s in path {
        v = match s {
            Segment::Name(n) => {
                last = n;
                v.get_mut(n.as_str()).ok_or_else(|| {
                    ParamError::invalid(key, format!("no key `{n}` in the vehicle file here"))
                })?
            }
            Segment::Index(i) => v
                .get_mut(*i)
                .ok_or_else(|| ParamError::invalid(key, format!("`{last}` has no entry [{i}]")))?,
        };
    }
    Ok(v)
}

/// The kind and value of the number at `path`; an error when it is not a number.
fn number_at(tree: &mut toml::Value, key: &str, path: &[Segment]) -> Result<(KeyKind, f64), ParamError> {
    match lookup_mut(tree, key, path)? {
        toml::Value::Integer(i) => Ok((KeyKind::Integer, *i as f64)),
        toml::Value::Float(x) => Ok((KeyKind::Real, *x)),
        other => Err(ParamError::invalid(key, format!("is a {}, not a number", other.type_str()))),
    }
}

/// The kind and current value of `key` in `c`; an error when the key is absent or not a number.
pub fn read_key(c: &VehicleConfig, key: &str) -> Result<(KeyKind, f64), ParamError> {
    number_at(&mut config_tree(c)?, key, &segments(key)?)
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

/// [`key_patterns`] of a vehicle file (empty if it cannot be written as a tree).
pub fn key_patterns_of(c: &VehicleConfig) -> Vec<String> {
    config_tree(c).map(|t| key_patterns(&t)).unwrap_or_default()
}

/// One key of a [`Template`].
#[derive(Debug, Clone)]
struct Slot {
    key: String,
    path: Vec<Segment>,
    kind: KeyKind,
    /// Index into [`Template::sections`].
    section: usize,
    rule: Option<&'static Plausible>,
}

/// A section holding at least one key, as its tree.
#[derive(Debug, Clone)]
struct SectionTree {
    name: String,
    bit: Sections,
    tree: toml::Value,
}

/// A validated vehicle ready to take values for some of its keys.
#[derive(Debug, Clone)]
pub struct Template {
    vehicle: Vehicle,
    /// The whole file as a tree (the reference path).
    tree: toml::Value,
    slots: Vec<Slot>,
    sections: Vec<SectionTree>,
    /// Whether the fast path may run: the vehicle's own numbers all within their plausible
    /// ranges (always, for a vehicle from [`Vehicle::from_config`]).
    fast: bool,
}

impl Template {
    /// `vehicle` (as [`Vehicle::from_config`] built it from its `config`) with `keys` checked:
    /// each must name a number its file holds (the error's field is the first key that does not,
    /// and its message says why).
    pub fn new(vehicle: &Vehicle, keys: &[String]) -> Result<Self, ParamError> {
        let mut tree = config_tree(&vehicle.config)?;
        let mut slots = Vec::with_capacity(keys.len());
        let mut sections: Vec<SectionTree> = Vec::new();
        for key in keys {
            let path = segments(key)?;
            let (kind, _) = number_at(&mut tree, key, &path)?;
            let Some(Segment::Name(top)) = path.first() else {
                return Err(ParamError::invalid(key.as_str(), "not a key of a section"));
            };
            let section = match sections.iter().position(|s| &s.name == top) {
                Some(i) => i,
                None => {
                    let (bit, tree) = Sections::named(top)
                        .zip(section_tree(&vehicle.config, top))
                        .ok_or_else(|| ParamError::invalid(key.as_str(), "not a key of a section"))?;
                    sections.push(SectionTree { name: top.clone(), bit, tree });
                    sections.len() - 1
                }
            };
            slots.push(Slot { key: key.clone(), path, kind, section, rule: plausible::rule_for(key) });
        }
        let fast = plausible::check_vehicle_tree(&tree).is_ok();
        Ok(Self { vehicle: vehicle.clone(), tree, slots, sections, fast })
    }

    /// The kind of key `k` (in the order given to [`Template::new`]).
    pub fn kind(&self, k: usize) -> KeyKind {
        self.slots[k].kind
    }

    /// The vehicle with `values` (one per key, in order) in place of the file's, validated as a
    /// file with those values would be; the error is the one such a file would get.
    pub fn vehicle(&self, values: &[f64], integers: Integers) -> Result<Vehicle, SetError> {
        let numbers = self.numbers(values, integers)?;
        if self.fast
            && let Some(v) = self.fast_vehicle(&numbers)
        {
            return Ok(v);
        }
        self.reference_vehicle(&numbers)
    }

    /// Each value as the TOML number its key takes.
    fn numbers(&self, values: &[f64], integers: Integers) -> Result<Vec<toml::Value>, SetError> {
        self.slots
            .iter()
            .zip(values)
            .map(|(slot, &v)| match slot.kind {
                KeyKind::Real => Ok(toml::Value::Float(v)),
                KeyKind::Integer => match integers {
                    Integers::Round => Ok(toml::Value::Integer(v.round() as i64)),
                    Integers::Refuse if v.fract() != 0.0 || v.abs() > 9.0e15 => {
                        Err(SetError::WholeNumber { key: slot.key.clone(), value: v })
                    }
                    Integers::Refuse => Ok(toml::Value::Integer(v as i64)),
                },
            })
            .collect()
    }

    /// The reference path: the whole file's tree edited, read back and validated.
    fn reference_vehicle(&self, numbers: &[toml::Value]) -> Result<Vehicle, SetError> {
        let mut tree = self.tree.clone();
        for (slot, n) in self.slots.iter().zip(numbers) {
            // Every slot's path was found in this tree by `new`.
            if let Ok(x) = lookup_mut(&mut tree, &slot.key, &slot.path) {
                *x = n.clone();
            }
        }
        let config: VehicleConfig =
            tree.try_into().map_err(|e: toml::de::Error| SetError::File(e.to_string()))?;
        Vehicle::from_config(&config, self.vehicle.base_dir.as_deref()).map_err(SetError::Invalid)
    }

    /// The fast path (module doc); `None` where it meets an error, for the reference path to
    /// give it in the file's words.
    fn fast_vehicle(&self, numbers: &[toml::Value]) -> Option<Vehicle> {
        let mut config = self.vehicle.config.clone();
        let mut changed = Sections::NONE;
        for (i, s) in self.sections.iter().enumerate() {
            let mut tree = s.tree.clone();
            for (slot, n) in self.slots.iter().zip(numbers).filter(|(slot, _)| slot.section == i) {
                *lookup_mut(&mut tree, &slot.key, &slot.path[1..]).ok()? = n.clone();
            }
            set_section(&mut config, &s.name, tree).ok()?;
            changed = changed | s.bit;
        }
        let vehicle = self.vehicle.with_sections(&config, changed).ok()?;
        for (slot, n) in self.slots.iter().zip(numbers) {
            let v = match n {
                toml::Value::Integer(i) => *i as f64,
                toml::Value::Float(x) => *x,
                _ => return None,
            };
            if let Some(rule) = slot.rule {
                plausible::check(&slot.key, v, rule).ok()?;
            }
        }
        Some(vehicle)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_key_that_is_not_dotted_is_refused_under_its_own_name() {
        // The grammar itself is dotted.rs's (tested there); here, that its refusal names the key.
        for bad in ["", "a..b", "a[x]", "a[1", "a[1]b", "[1]"] {
            assert_eq!(segments(bad).unwrap_err().field(), bad, "{bad}");
        }
    }

    #[test]
    fn keys_are_read_and_refused_by_name() {
        let v = Vehicle::load("muev").unwrap();
        assert_eq!(read_key(&v.config, "driveline.gear_ratio").unwrap(), (KeyKind::Real, 4.0));
        assert_eq!(read_key(&v.config, "battery.strings_in_parallel").unwrap(), (KeyKind::Integer, 1.0));
        assert_eq!(
            read_key(&v.config, "motor.armature_resistance.current_a[1]").unwrap(),
            (KeyKind::Real, 30.0)
        );
        // Unknown keys, non-numbers, bad indices are errors on the key.
        for (key, says) in [
            ("driveline.gear", "no key `gear`"),
            ("motor", "is a table, not a number"),
            ("auxiliary[0].power_w", "no key `auxiliary`"),
            ("motor.armature_resistance.current_a[99]", "`current_a` has no entry [99]"),
            ("a..b", "not a dotted key"),
        ] {
            let e = read_key(&v.config, key).unwrap_err();
            assert_eq!(e.field(), key);
            assert!(e.to_string().contains(says), "{key}: {e}");
        }
        assert!(Template::new(&v, &["motor.model".into()]).is_err(), "a string is not a number to set");
    }

    #[test]
    fn integer_keys_are_rounded_or_refused() {
        let v = Vehicle::load("bmw-i3").unwrap();
        let t = Template::new(&v, &["battery.cells_in_series".into()]).unwrap();
        assert_eq!(t.kind(0), KeyKind::Integer);
        assert_eq!(
            t.vehicle(&[90.5], Integers::Refuse).unwrap_err().to_string(),
            "`battery.cells_in_series` = 90.5: the key takes a whole number"
        );
        assert_eq!(t.vehicle(&[90.0], Integers::Refuse).unwrap().battery.series(), 90);
        assert_eq!(t.vehicle(&[90.5], Integers::Round).unwrap().battery.series(), 91);
        let m = Vehicle::load("muev").unwrap();
        let t = Template::new(&m, &["driveline.gear_ratio".into(), "battery.strings_in_parallel".into()])
            .unwrap();
        let w = t.vehicle(&[5.5, 2.6], Integers::Round).unwrap();
        assert_eq!((w.driveline.gear_ratio, w.battery.parallel()), (5.5, 3));
        let e = t.vehicle(&[-1.0, 1.0], Integers::Round).unwrap_err();
        assert!(matches!(&e, SetError::Invalid(p) if p.field() == "driveline.gear_ratio"), "{e}");
    }

    #[test]
    fn the_untouched_file_gives_the_same_vehicle() {
        let v = Vehicle::load("bmw-i3").unwrap();
        let t = Template::new(&v, &["body.curb_mass_kg".into()]).unwrap();
        let again = t.vehicle(&[1195.0], Integers::Refuse).unwrap();
        assert_eq!(format!("{again:?}"), format!("{v:?}"));
        let heavier = t.vehicle(&[1500.0], Integers::Refuse).unwrap();
        assert_eq!(heavier.body.mass_kg, 1600.0, "curb 1500 kg + payload 100 kg");
    }

    /// The fast path against the reference, vehicle for vehicle (every field, by its `Debug`
    /// text, which writes each number exactly) and error for error: every preset, every numeric
    /// key (the first cell of each array), at values inside and outside the ranges.
    #[test]
    fn the_fast_path_gives_the_reference_vehicle_for_every_key_of_every_preset() {
        let mut compared = 0;
        for p in crate::presets::VEHICLES {
            let v = Vehicle::load(p.name).unwrap();
            let tree = config_tree(&v.config).unwrap();
            let mut keys: Vec<(String, f64)> = Vec::new();
            walk_numbers(&tree, &mut String::new(), &mut |path, x| {
                let first_cells = path.split('[').skip(1).all(|s| s.starts_with("0]"));
                if first_cells {
                    keys.push((path.to_owned(), x));
                }
            });
            for (key, x) in keys {
                let t = Template::new(&v, std::slice::from_ref(&key)).unwrap();
                for value in [x, x * 1.1 + 0.5, x * 0.5, -x - 1.0, 1e12, 0.0] {
                    let value = if t.kind(0) == KeyKind::Integer { value.round() } else { value };
                    let numbers = t.numbers(&[value], Integers::Refuse).unwrap();
                    let reference = t.reference_vehicle(&numbers);
                    let got = t.vehicle(&[value], Integers::Refuse);
                    match (&reference, &got) {
                        (Ok(a), Ok(b)) => {
                            assert_eq!(format!("{a:?}"), format!("{b:?}"), "{} {key} = {value}", p.name)
                        }
                        (Err(a), Err(b)) => assert_eq!(a, b, "{} {key} = {value}", p.name),
                        _ => panic!("{} {key} = {value}: {reference:?} but {got:?}", p.name),
                    }
                    if t.fast_vehicle(&numbers).is_some() {
                        compared += 1;
                    }
                }
            }
        }
        assert!(compared > 500, "the fast path ran {compared} times");
    }
}
