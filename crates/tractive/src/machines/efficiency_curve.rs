//! Efficiency-curve machine: FASTSim's compact form, the efficiency as a curve over the fraction
//! of peak power (FASTSim's `ElectricMachine`: `pwr_out_frac_interp`, `eff_interp`,
//! `pwr_out_max_watts`).
//!
//! ```text
//! f   = |T·ω| / P_peak                          (P_peak = motor.max_power_w)
//! P_e = T·ω / η_m(f)    motoring (T·ω > 0)
//! P_e = T·ω · η_g(f)    generating (T·ω < 0)   η_g = the regen curve, or η_m when none is given
//! ```
//!
//! `η(f)` is piecewise linear in the table and held at its end values outside it. Like the 2-D
//! map it lumps every loss (copper, iron, friction) and has no loss without shaft power
//! (`P_e = 0` at `T·ω = 0`); unlike the map it does not tell a high-torque, low-speed point from
//! a low-torque, high-speed one of the same power. The torque, power and speed limits are those
//! of the [`super::Envelope`], as for the other efficiency models; the dynamic mode runs it
//! through the same [`super::Machine::electrical_power_w`] (`drive.rs`, `Map` drive).

use serde::{Deserialize, Serialize};

use crate::params::ParamError;
use crate::table::Table1;

/// An efficiency curve as written: `power_fraction` and `efficiency`, equally long.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct CurveConfig {
    /// Fractions of peak power, strictly increasing within [0, 1].
    pub power_fraction: Vec<f64>,
    /// Efficiency at each fraction, each in (0, 1].
    pub efficiency: Vec<f64>,
}

/// A validated efficiency curve `η(f)`.
#[derive(Debug, Clone, PartialEq)]
pub struct EfficiencyCurve {
    table: Table1,
}

impl EfficiencyCurve {
    /// Validates a curve; `field` is its dotted name (`motor` or `motor.regen`).
    pub fn from_config(field: &str, c: &CurveConfig) -> Result<Self, ParamError> {
        for (i, f) in c.power_fraction.iter().enumerate() {
            if !(0.0..=1.0).contains(f) {
                return Err(ParamError::OutOfRange {
                    field: format!("{field}.power_fraction[{i}]"),
                    value: *f,
                    allowed: "[0, 1]".to_owned(),
                });
            }
        }
        for (i, e) in c.efficiency.iter().enumerate() {
            if !(*e > 0.0 && *e <= 1.0) {
                return Err(ParamError::OutOfRange {
                    field: format!("{field}.efficiency[{i}]"),
                    value: *e,
                    allowed: "(0, 1]".to_owned(),
                });
            }
        }
        let table =
            Table1::new(&format!("{field}.power_fraction"), c.power_fraction.clone(), c.efficiency.clone())?;
        Ok(Self { table })
    }

    /// `η` at the fraction `f` of peak power (held at the ends outside the table).
    #[inline]
    pub fn efficiency(&self, power_fraction: f64) -> f64 {
        self.table.eval(power_fraction)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn curve(f: Vec<f64>, e: Vec<f64>) -> Result<EfficiencyCurve, ParamError> {
        EfficiencyCurve::from_config("motor", &CurveConfig { power_fraction: f, efficiency: e })
    }

    #[test]
    fn interpolates_linearly_and_holds_the_ends() {
        let c = curve(vec![0.0, 0.5, 1.0], vec![0.8, 0.9, 0.95]).unwrap();
        assert!((c.efficiency(0.25) - 0.85).abs() < 1e-15);
        assert!((c.efficiency(0.75) - 0.925).abs() < 1e-15);
        assert_eq!(c.efficiency(1.5), 0.95);
    }

    #[test]
    fn bad_curves_are_named_by_key_and_index() {
        let field = |r: Result<EfficiencyCurve, ParamError>| r.unwrap_err().field().to_owned();
        assert_eq!(field(curve(vec![0.0, 1.2], vec![0.8, 0.9])), "motor.power_fraction[1]");
        assert_eq!(field(curve(vec![0.0, 1.0], vec![0.0, 0.9])), "motor.efficiency[0]");
        assert_eq!(field(curve(vec![0.0, 1.0], vec![0.8, 1.1])), "motor.efficiency[1]");
        assert!(field(curve(vec![0.5, 0.2], vec![0.8, 0.9])).starts_with("motor.power_fraction"));
        assert!(curve(vec![0.0, 1.0], vec![0.9]).is_err());
    }
}
