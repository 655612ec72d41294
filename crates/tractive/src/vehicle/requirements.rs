//! `[requirements]`: what the vehicle must achieve — top speed, range on a cycle to a cut-off
//! SOC, acceleration times and gradeability — and the payload it must achieve it with.
//!
//! Requirements are not inputs to the simulation: `tractive run` ignores them, and every
//! simulated figure is the same with or without the table. `tractive perf` checks them
//! (`perf/requirements.rs`) and `tractive optimize` holds them as constraints
//! (`optimize/`), both with the vehicle carrying `payload_kg` (when given) in place of
//! `[body] payload_mass_kg`.
//!
//! Keys (all optional; units in the names):
//! - `payload_kg` (and `passengers`, a count for the record: with it `payload_kg` is required
//!   and must lie within 30–150 kg a person);
//! - `top_speed_kmh_min`;
//! - `range_km_min` with `range_cycle` (a built-in cycle name) and `range_soc_cutoff`
//!   (default: the battery's `soc_min`);
//! - `[[requirements.acceleration]]`: `from_kmh`, `to_kmh`, `time_s_max`;
//! - `[[requirements.gradeability]]`: `speed_kmh`, `grade_pct_min` (grade as `100·tan θ`).

use serde::{Deserialize, Serialize};

use crate::params::{self, ParamError};
use crate::units::{kmh_to_mps, mps_to_kmh};

/// `[requirements]` in the vehicle file.
#[derive(Debug, Clone, PartialEq, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RequirementsConfig {
    /// Occupants the requirements hold with (a count for the record; `payload_kg` is the mass).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub passengers: Option<u32>,
    /// Payload (occupants and cargo) the requirements hold with, kg; replaces
    /// `body.payload_mass_kg` for the checks.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub payload_kg: Option<f64>,
    /// Least top speed on the flat, km/h.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub top_speed_kmh_min: Option<f64>,
    /// Least range on `range_cycle` to `range_soc_cutoff`, km.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub range_km_min: Option<f64>,
    /// The built-in cycle the range is driven on (repeated).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub range_cycle: Option<String>,
    /// The SOC at which the range ends (default: the battery's `soc_min`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub range_soc_cutoff: Option<f64>,
    /// `[[requirements.acceleration]]`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub acceleration: Vec<AccelerationConfig>,
    /// `[[requirements.gradeability]]`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub gradeability: Vec<GradeabilityConfig>,
}

/// `[[requirements.acceleration]]`: from one speed to another within a time, full throttle, flat.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct AccelerationConfig {
    /// Start speed, km/h (0: from standstill).
    pub from_kmh: f64,
    /// End speed, km/h.
    pub to_kmh: f64,
    /// Most time allowed, s.
    pub time_s_max: f64,
}

/// `[[requirements.gradeability]]`: the least grade held at a steady speed.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct GradeabilityConfig {
    /// Steady speed, km/h (0: start-off on the grade, against static friction).
    pub speed_kmh: f64,
    /// Least grade, percent (`100·tan θ`).
    pub grade_pct_min: f64,
}

/// Validated requirements, SI units.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Requirements {
    /// Occupants, for the record.
    pub passengers: Option<u32>,
    /// Payload the checks use, kg.
    pub payload_kg: Option<f64>,
    /// Least top speed, m/s.
    pub top_speed_mps_min: Option<f64>,
    /// Range requirement.
    pub range: Option<RangeRequirement>,
    /// Acceleration requirements.
    pub acceleration: Vec<AccelerationRequirement>,
    /// Gradeability requirements.
    pub gradeability: Vec<GradeabilityRequirement>,
}

/// Least range on a cycle to a cut-off SOC.
#[derive(Debug, Clone, PartialEq)]
pub struct RangeRequirement {
    /// Least range, m.
    pub range_m_min: f64,
    /// Built-in cycle name.
    pub cycle: String,
    /// Cut-off SOC (`None`: the battery's `soc_min`).
    pub soc_cutoff: Option<f64>,
}

/// From `from_mps` to `to_mps` within `time_s_max`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AccelerationRequirement {
    /// Start speed, m/s.
    pub from_mps: f64,
    /// End speed, m/s.
    pub to_mps: f64,
    /// Most time, s.
    pub time_s_max: f64,
}

/// At least `grade_min` (fraction, `tan θ`) at `speed_mps`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GradeabilityRequirement {
    /// Speed, m/s.
    pub speed_mps: f64,
    /// Least grade as a fraction (`tan θ`).
    pub grade_min: f64,
}

impl AccelerationRequirement {
    /// The `from`–`to` label in km/h, e.g. `0–50 km/h`.
    pub fn label(&self) -> String {
        format!(
            "{}–{} km/h",
            crate::params::Number(mps_to_kmh(self.from_mps)),
            crate::params::Number(mps_to_kmh(self.to_mps))
        )
    }
}

impl Requirements {
    /// Validates `[requirements]`; errors name `requirements.…` keys.
    pub fn from_config(c: &RequirementsConfig) -> Result<Self, ParamError> {
        let payload_kg =
            c.payload_kg.map(|p| params::within("requirements.payload_kg", p, 0.0, 40_000.0)).transpose()?;
        if let Some(n) = c.passengers {
            let Some(p) = payload_kg else {
                return Err(ParamError::invalid(
                    "requirements.passengers",
                    "give the payload they weigh as `requirements.payload_kg` (no passenger mass is assumed)",
                ));
            };
            params::within("requirements.passengers", f64::from(n), 1.0, 200.0)?;
            if p < 30.0 * f64::from(n) || p > 150.0 * f64::from(n) {
                return Err(ParamError::invalid(
                    "requirements.payload_kg",
                    format!("{p} kg for {n} passengers is outside 30–150 kg a person"),
                ));
            }
        }
        let top_speed_mps_min = c
            .top_speed_kmh_min
            .map(|v| params::within("requirements.top_speed_kmh_min", v, 1.0, 500.0).map(kmh_to_mps))
            .transpose()?;
        let range = match (&c.range_km_min, &c.range_cycle) {
            (None, None) => {
                if c.range_soc_cutoff.is_some() {
                    return Err(ParamError::invalid(
                        "requirements.range_soc_cutoff",
                        "belongs to a range requirement: give `range_km_min` and `range_cycle` too",
                    ));
                }
                None
            }
            (Some(_), None) => {
                return Err(ParamError::invalid(
                    "requirements.range_km_min",
                    "needs `range_cycle`, the built-in cycle the range is driven on (e.g. \"udds\")",
                ));
            }
            (None, Some(_)) => {
                return Err(ParamError::invalid(
                    "requirements.range_cycle",
                    "needs `range_km_min`, the least range on it",
                ));
            }
            (Some(km), Some(cycle)) => {
                let km = params::within("requirements.range_km_min", *km, 0.1, 100_000.0)?;
                let cycle = crate::cycle::DriveCycle::builtins()
                    .iter()
                    .find(|b| b.name.eq_ignore_ascii_case(cycle.trim()))
                    .map(|b| b.name.to_owned())
                    .ok_or_else(|| {
                        ParamError::invalid(
                            "requirements.range_cycle",
                            format!(
                                "unknown built-in cycle \"{cycle}\"; known: {}",
                                crate::cycle::DriveCycle::builtins()
                                    .iter()
                                    .map(|b| b.name)
                                    .collect::<Vec<_>>()
                                    .join(", ")
                            ),
                        )
                    })?;
                let soc_cutoff = c
                    .range_soc_cutoff
                    .map(|s| params::within("requirements.range_soc_cutoff", s, 0.0, 0.99))
                    .transpose()?;
                Some(RangeRequirement { range_m_min: km * 1000.0, cycle, soc_cutoff })
            }
        };
        let acceleration = c
            .acceleration
            .iter()
            .enumerate()
            .map(|(i, a)| {
                let key = |k: &str| format!("requirements.acceleration[{i}].{k}");
                let from = params::within(&key("from_kmh"), a.from_kmh, 0.0, 500.0)?;
                let to = params::within(&key("to_kmh"), a.to_kmh, 1.0, 500.0)?;
                if to <= from {
                    return Err(ParamError::invalid(
                        key("to_kmh"),
                        format!("{to} km/h must exceed from_kmh = {from}"),
                    ));
                }
                let t = params::within(&key("time_s_max"), a.time_s_max, 0.1, 3600.0)?;
                Ok(AccelerationRequirement {
                    from_mps: kmh_to_mps(from),
                    to_mps: kmh_to_mps(to),
                    time_s_max: t,
                })
            })
            .collect::<Result<Vec<_>, _>>()?;
        let gradeability = c
            .gradeability
            .iter()
            .enumerate()
            .map(|(i, g)| {
                let key = |k: &str| format!("requirements.gradeability[{i}].{k}");
                let v = params::within(&key("speed_kmh"), g.speed_kmh, 0.0, 500.0)?;
                let pct = params::within(&key("grade_pct_min"), g.grade_pct_min, 0.0, 100.0)?;
                Ok(GradeabilityRequirement { speed_mps: kmh_to_mps(v), grade_min: pct / 100.0 })
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Self {
            passengers: c.passengers,
            payload_kg,
            top_speed_mps_min,
            range,
            acceleration,
            gradeability,
        })
    }

    /// How many checks the requirements make (top speed, range, each acceleration and grade).
    pub fn count(&self) -> usize {
        usize::from(self.top_speed_mps_min.is_some())
            + usize::from(self.range.is_some())
            + self.acceleration.len()
            + self.gradeability.len()
    }

    /// Whether no requirement is stated (a payload alone is none).
    pub fn is_empty(&self) -> bool {
        self.top_speed_mps_min.is_none()
            && self.range.is_none()
            && self.acceleration.is_empty()
            && self.gradeability.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<Requirements, ParamError> {
        Requirements::from_config(&toml::from_str::<RequirementsConfig>(text).unwrap())
    }

    #[test]
    fn a_full_table_converts_to_si() {
        let r = parse(
            "passengers = 2\npayload_kg = 150\ntop_speed_kmh_min = 88.5\nrange_km_min = 80.5\n\
             range_cycle = \"UDDS\"\n[[acceleration]]\nfrom_kmh = 0\nto_kmh = 36\ntime_s_max = 10\n\
             [[gradeability]]\nspeed_kmh = 18\ngrade_pct_min = 10\n",
        )
        .unwrap();
        assert!((r.top_speed_mps_min.unwrap() - 88.5 / 3.6).abs() < 1e-12);
        let range = r.range.unwrap();
        assert_eq!((range.cycle.as_str(), range.range_m_min, range.soc_cutoff), ("udds", 80_500.0, None));
        assert!((r.acceleration[0].to_mps - 10.0).abs() < 1e-12);
        assert!(
            (r.gradeability[0].grade_min - 0.1).abs() < 1e-15
                && (r.gradeability[0].speed_mps - 5.0).abs() < 1e-12
        );
    }

    #[test]
    fn bad_tables_name_their_key() {
        let field = |t: &str| parse(t).unwrap_err().field().to_owned();
        assert_eq!(field("range_km_min = 80"), "requirements.range_km_min");
        assert_eq!(field("range_cycle = \"udds\""), "requirements.range_cycle");
        assert_eq!(field("range_km_min = 80\nrange_cycle = \"nope\""), "requirements.range_cycle");
        assert_eq!(field("passengers = 2"), "requirements.passengers");
        assert_eq!(field("passengers = 2\npayload_kg = 900"), "requirements.payload_kg");
        assert_eq!(field("top_speed_kmh_min = -1"), "requirements.top_speed_kmh_min");
        assert_eq!(
            field("[[acceleration]]\nfrom_kmh = 50\nto_kmh = 20\ntime_s_max = 5"),
            "requirements.acceleration[0].to_kmh"
        );
        assert_eq!(
            field("[[gradeability]]\nspeed_kmh = 10\ngrade_pct_min = 300"),
            "requirements.gradeability[0].grade_pct_min"
        );
        assert!(
            toml::from_str::<RequirementsConfig>("top_speed_kmh = 3").is_err(),
            "unknown keys are refused"
        );
    }
}
