//! The pack keys of the `[battery]` table — layout (`cells_in_series`, `strings_in_parallel`),
//! SOC window (`soc_min`, `soc_max`, `soc_initial`), current limits (`max_discharge_current_a`,
//! `max_charge_current_a`) and the voltage floor (`min_voltage_v`) — validated once for both the
//! quasi-static [`super::Pack`] and the dynamic [`super::dynamic::DynamicPack`].
//!
//! ```text
//! V_pack = s·V_cell,   I_cell = I_pack/p,   R_pack = s·R_cell/p      (all cells identical)
//! ```
//!
//! Whatever the cell model, at a fixed state the cell is `V = a − b·I`; [`PackLimits::affine`]
//! scales it to the pack and attaches the limits the power solve (`solve.rs`) honours.
//!
//! **Charge taper** (`[battery.charge_taper]`, optional; FASTSim-style): a charge-power limit
//! that is full below `taper_start_soc` and falls linearly to zero at `soc_max`,
//!
//! ```text
//! P_chg,max(z) = P_max·clamp((z_max − z)/(z_max − z_start), 0, 1)
//! ```
//!
//! applied as the charge current at which the pack takes that power, `J·(a + b·J) = P`,
//! `J = 2P/(a + √(a² + 4bP))`, whenever it is below `max_charge_current_a` (flagged
//! [`BatteryLimit::ChargePower`]). Both modes read it through the same affine pack: the
//! quasi-static step backs regeneration off to it, the dynamic VCU holds the drive's charge-power
//! limit at it.

use serde::{Deserialize, Serialize};

use super::BatteryLimit;
use super::config::BatteryConfig;
use super::solve::Affine;
use crate::params::{ParamError, positive, within};

/// `[battery.charge_taper]`.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ChargeTaperConfig {
    /// Pack terminal charge-power limit below `taper_start_soc` (magnitude), W, > 0.
    pub max_charge_power_w: f64,
    /// The SOC where the taper starts, in `[soc_min, soc_max)`.
    pub taper_start_soc: f64,
}

/// The validated charge taper.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct ChargeTaper {
    max_charge_power_w: f64,
    start_soc: f64,
}

impl ChargeTaper {
    /// The charge-power limit at SOC `soc` for a ceiling `soc_max`, W (≥ 0).
    #[inline]
    fn power_limit_w(&self, soc: f64, soc_max: f64) -> f64 {
        self.max_charge_power_w * ((soc_max - soc) / (soc_max - self.start_soc)).clamp(0.0, 1.0)
    }
}

/// The validated pack keys of `[battery]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct PackLimits {
    /// `s`, cells in series, ≥ 1.
    pub(crate) series: u32,
    /// `p`, strings in parallel, ≥ 1.
    pub(crate) parallel: u32,
    /// The usable SOC floor, in `[0, 1)`.
    pub(crate) soc_min: f64,
    /// The usable SOC ceiling, in `(soc_min, 1]`.
    pub(crate) soc_max: f64,
    /// The SOC a run starts at unless told otherwise, in `[soc_min, soc_max]`.
    pub(crate) soc_initial: f64,
    /// Pack discharge current limit, A, > 0.
    pub(crate) max_discharge_current_a: f64,
    /// Pack charge current limit (magnitude), A, > 0.
    pub(crate) max_charge_current_a: f64,
    /// Pack terminal voltage floor, V, > 0, if any.
    pub(crate) min_voltage_v: Option<f64>,
    /// The SOC taper of the charge power, if any.
    pub(crate) charge_taper: Option<ChargeTaper>,
}

impl PackLimits {
    /// Validates the pack keys of `cfg` (`cfg.model` and `cfg.cell` are not read). Errors name
    /// the dotted key and the allowed range.
    pub(crate) fn from_config(cfg: &BatteryConfig) -> Result<Self, ParamError> {
        let count = |field: &str, n: u32| {
            if n >= 1 {
                Ok(n)
            } else {
                Err(ParamError::OutOfRange {
                    field: field.to_owned(),
                    value: f64::from(n),
                    allowed: ">= 1".to_owned(),
                })
            }
        };
        let series = count("battery.cells_in_series", cfg.cells_in_series)?;
        let parallel = count("battery.strings_in_parallel", cfg.strings_in_parallel)?;
        let soc_min = within("battery.soc_min", cfg.soc_min, 0.0, 1.0)?;
        if soc_min >= 1.0 {
            return Err(ParamError::OutOfRange {
                field: "battery.soc_min".to_owned(),
                value: soc_min,
                allowed: "[0, 1)".to_owned(),
            });
        }
        let soc_max = within("battery.soc_max", cfg.soc_max, 0.0, 1.0)?;
        if soc_max <= soc_min {
            return Err(ParamError::OutOfRange {
                field: "battery.soc_max".to_owned(),
                value: soc_max,
                allowed: format!("(soc_min = {soc_min}, 1]"),
            });
        }
        let soc_initial = match cfg.soc_initial {
            Some(z) => within("battery.soc_initial", z, soc_min, soc_max)?,
            None => soc_max,
        };
        Ok(Self {
            series,
            parallel,
            soc_min,
            soc_max,
            soc_initial,
            max_discharge_current_a: positive(
                "battery.max_discharge_current_a",
                cfg.max_discharge_current_a,
            )?,
            max_charge_current_a: positive("battery.max_charge_current_a", cfg.max_charge_current_a)?,
            min_voltage_v: cfg.min_voltage_v.map(|v| positive("battery.min_voltage_v", v)).transpose()?,
            charge_taper: match &cfg.charge_taper {
                Some(t) => {
                    let p = positive("battery.charge_taper.max_charge_power_w", t.max_charge_power_w)?;
                    let z =
                        within("battery.charge_taper.taper_start_soc", t.taper_start_soc, soc_min, soc_max)?;
                    if z >= soc_max {
                        return Err(ParamError::OutOfRange {
                            field: "battery.charge_taper.taper_start_soc".to_owned(),
                            value: z,
                            allowed: format!("[soc_min = {soc_min}, soc_max = {soc_max})"),
                        });
                    }
                    Some(ChargeTaper { max_charge_power_w: p, start_soc: z })
                }
                None => None,
            },
        })
    }

    /// Rejects a voltage floor at or above the pack's open-circuit voltage at `soc_max`
    /// (`full_ocv_v`, V): such a pack could never discharge.
    pub(crate) fn check_floor(&self, full_ocv_v: f64) -> Result<(), ParamError> {
        match self.min_voltage_v {
            Some(v_min) if v_min >= full_ocv_v => Err(ParamError::invalid(
                "battery.min_voltage_v",
                format!(
                    "= {v_min} V is not below the pack's open-circuit voltage at soc_max ({full_ocv_v} V): the pack could never discharge"
                ),
            )),
            _ => Ok(()),
        }
    }

    /// The SOC a run starts at: `soc`, which must lie in `[soc_min, soc_max]`, or `soc_initial`.
    pub(crate) fn start_soc(&self, soc: Option<f64>) -> Result<f64, ParamError> {
        match soc {
            Some(z) => within("battery.soc_initial", z, self.soc_min, self.soc_max),
            None => Ok(self.soc_initial),
        }
    }

    /// The cell current for a pack current (discharge positive), A.
    #[inline]
    pub(crate) fn cell_current_a(&self, pack_current_a: f64) -> f64 {
        // x/1 is x exactly: one string skips the division (on the SOC's step-to-step chain).
        if self.parallel == 1 { pack_current_a } else { pack_current_a / f64::from(self.parallel) }
    }

    /// A pack voltage from a cell voltage, V.
    #[inline]
    pub(crate) fn pack_voltage_v(&self, cell_v: f64) -> f64 {
        f64::from(self.series) * cell_v
    }

    /// Cells in the pack, `s·p`.
    #[inline]
    pub(crate) fn cells(&self) -> f64 {
        f64::from(self.series) * f64::from(self.parallel)
    }

    /// The pack as `V = a − b·I` from one cell's `(a, b)` (V, Ω), with the limits at SOC `soc`;
    /// no discharge unless `can_discharge`.
    #[inline]
    pub(crate) fn affine(&self, (a, b): (f64, f64), can_discharge: bool, soc: f64) -> Affine {
        let (ocv, r) = (self.pack_voltage_v(a), f64::from(self.series) * b / f64::from(self.parallel));
        let (mut j_max, mut charge_limit) = (self.max_charge_current_a, BatteryLimit::ChargeCurrent);
        if let Some(t) = &self.charge_taper {
            let p = t.power_limit_w(soc, self.soc_max);
            let root = (ocv * ocv + 4.0 * r * p).sqrt();
            // The current at which the pack takes `p`: J·(a + b·J) = p (no cancellation either way).
            let j = if p <= 0.0 {
                0.0
            } else if ocv > 0.0 {
                2.0 * p / (ocv + root)
            } else if r > 0.0 {
                (root - ocv) / (2.0 * r)
            } else {
                0.0
            };
            if j < j_max {
                (j_max, charge_limit) = (j, BatteryLimit::ChargePower);
            }
        }
        Affine {
            ocv_v: ocv,
            resistance_ohm: r,
            max_discharge_current_a: self.max_discharge_current_a,
            max_charge_current_a: j_max,
            charge_limit,
            min_voltage_v: self.min_voltage_v.unwrap_or(f64::NEG_INFINITY),
            can_discharge,
        }
    }
}
