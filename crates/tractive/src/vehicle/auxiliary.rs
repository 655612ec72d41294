//! Auxiliary loads on the battery bus: heating, air conditioning, lights, radio (000 §III), each
//! a constant power or a time schedule (linear between points, held outside).

use serde::{Deserialize, Serialize};

use crate::params::{self, ParamError};
use crate::table::Table1;

/// One `[[auxiliary]]` entry.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct AuxiliaryConfig {
    /// What the load is.
    pub name: String,
    /// Constant power, W.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub power_w: Option<f64>,
    /// Scheduled power.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub schedule: Option<ScheduleConfig>,
}

/// `schedule = { time_s = [...], power_w = [...] }`.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ScheduleConfig {
    /// Times, s, strictly increasing.
    pub time_s: Vec<f64>,
    /// Power at each time, W ≥ 0.
    pub power_w: Vec<f64>,
}

/// All auxiliary loads, validated.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Auxiliaries {
    constant_w: f64,
    scheduled: Vec<Table1>,
    names: Vec<String>,
}

impl Auxiliaries {
    /// No auxiliary load (a bench supply, a laboratory bus).
    pub fn none() -> Self {
        Self { constant_w: 0.0, scheduled: Vec::new(), names: Vec::new() }
    }

    /// Validates the `[[auxiliary]]` list.
    pub fn from_config(list: &[AuxiliaryConfig]) -> Result<Self, ParamError> {
        let mut a = Self::default();
        for (i, c) in list.iter().enumerate() {
            let field = format!("auxiliary[{i}]");
            match (&c.power_w, &c.schedule) {
                (Some(p), None) => a.constant_w += params::non_negative(&format!("{field}.power_w"), *p)?,
                (None, Some(s)) => {
                    let f = format!("{field}.schedule");
                    let t = Table1::new(&f, s.time_s.clone(), s.power_w.clone())?;
                    if t.value_range().0 < 0.0 {
                        return Err(ParamError::invalid(format!("{f}.power_w"), "powers must be >= 0"));
                    }
                    a.scheduled.push(t);
                }
                _ => {
                    return Err(ParamError::invalid(
                        field,
                        format!("`{}`: give exactly one of `power_w` or `schedule`", c.name),
                    ));
                }
            }
            a.names.push(c.name.clone());
        }
        Ok(a)
    }

    /// Total auxiliary power at time `t`, W.
    #[inline]
    pub fn power_w(&self, time_s: f64) -> f64 {
        self.constant_w + self.scheduled.iter().map(|t| t.eval(time_s)).sum::<f64>()
    }

    /// The loads' names.
    pub fn names(&self) -> &[String] {
        &self.names
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn constant_and_scheduled_loads_add() {
        let a = Auxiliaries::from_config(&[
            AuxiliaryConfig { name: "lights".into(), power_w: Some(60.0), schedule: None },
            AuxiliaryConfig {
                name: "heater".into(),
                power_w: None,
                schedule: Some(ScheduleConfig { time_s: vec![0.0, 100.0], power_w: vec![1000.0, 0.0] }),
            },
        ])
        .unwrap();
        assert_eq!(a.power_w(50.0), 560.0);
        assert_eq!(a.power_w(500.0), 60.0);
        let e =
            Auxiliaries::from_config(&[AuxiliaryConfig { name: "x".into(), power_w: None, schedule: None }])
                .unwrap_err();
        assert_eq!(e.field(), "auxiliary[0]");
    }
}
