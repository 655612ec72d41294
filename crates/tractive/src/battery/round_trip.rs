//! Round-trip-efficiency store: FASTSim's `ReversibleEnergyStorage` form, an energy store whose
//! losses are a constant round-trip efficiency `η_rt`, split evenly between the two directions.
//!
//! ```text
//! discharge   P_terminal = √η_rt · P_internal      charge   P_internal = √η_rt · P_terminal
//! ```
//!
//! Written as a cell of the pack (`s × p` of them): a constant internal voltage `V_n`
//! (`nominal_voltage_v`) and a capacity `Q` (`capacity_ah`), so the stored energy is
//! `s·p·Q·V_n` and the SOC counts charge as for the other models (`Pack::advance`). The terminal
//! voltage is `V_n·√η_rt` on discharge and `V_n/√η_rt` on charge, so `P_internal = V_n·I`,
//! `P_terminal = V·I` and the loss `(V_n − V)·I ≥ 0` both ways; a full discharge–charge cycle
//! returns `η_rt` of the energy. The pack's power limits are its current limits times these
//! voltages (`max_discharge_current_a·V_n·√η_rt`, `max_charge_current_a·V_n/√η_rt`), with the
//! charge taper (`limits.rs`) if given.
//!
//! `η_rt` is a constant (`round_trip_efficiency`) or a table over SOC
//! (`[battery.cell.round_trip_efficiency_table]`, linear between breakpoints, clamped outside:
//! FASTSim 3's `eta_interp` over SOC alone), read at the step's start SOC.
//!
//! Not modelled: any dependence of η on rate or temperature (FASTSim 3's grid over them too),
//! voltage sag. Quasi-static mode only: the dynamic mode's DC bus needs a voltage law in
//! current, which this model does not have; `sim::dynamic::vehicle_plant` refuses it by name.

use super::config::{BatteryModel, CellConfig, missing_key};
use crate::params::{self, ParamError};
use crate::table::Table1;

/// One round-trip-efficiency cell.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct RoundTripCell {
    /// `Q`, Ah.
    pub(crate) capacity_ah: f64,
    /// `V_n`, V: the internal (open-circuit) voltage.
    pub(crate) nominal_voltage_v: f64,
    /// `η_rt` over SOC (a constant: one value).
    efficiency: Table1,
}

impl RoundTripCell {
    /// Validates the cell keys of `model = "round_trip_efficiency"`.
    pub(crate) fn from_config(c: &CellConfig) -> Result<Self, ParamError> {
        let m = BatteryModel::RoundTripEfficiency;
        let q = params::positive(
            "battery.cell.capacity_ah",
            c.capacity_ah.ok_or_else(|| missing_key("capacity_ah", m))?,
        )?;
        let v = params::positive(
            "battery.cell.nominal_voltage_v",
            c.nominal_voltage_v.ok_or_else(|| missing_key("nominal_voltage_v", m))?,
        )?;
        let efficiency = match (c.round_trip_efficiency, &c.round_trip_efficiency_table) {
            (Some(eta), None) => {
                Table1::constant(params::fraction_open_closed("battery.cell.round_trip_efficiency", eta)?)
            }
            (None, Some(t)) => {
                let key = "battery.cell.round_trip_efficiency_table";
                for (i, &z) in t.soc.iter().enumerate() {
                    params::unit_interval(&format!("{key}.soc[{i}]"), z)?;
                }
                for (i, &eta) in t.efficiency.iter().enumerate() {
                    params::fraction_open_closed(&format!("{key}.efficiency[{i}]"), eta)?;
                }
                Table1::new(key, t.soc.clone(), t.efficiency.clone())?
            }
            (Some(_), Some(_)) => {
                return Err(ParamError::invalid(
                    "battery.cell.round_trip_efficiency_table",
                    "give round_trip_efficiency (a constant) or [battery.cell.round_trip_efficiency_table] (over SOC), not both",
                ));
            }
            (None, None) => return Err(missing_key("round_trip_efficiency", m)),
        };
        Ok(Self { capacity_ah: q, nominal_voltage_v: v, efficiency })
    }

    /// The terminal voltage at `soc` for a current of sign `charging` (any magnitude), V.
    #[inline]
    pub(crate) fn terminal_voltage_v(&self, soc: f64, charging: bool) -> f64 {
        let r = self.efficiency.eval(soc).sqrt();
        if charging { self.nominal_voltage_v / r } else { self.nominal_voltage_v * r }
    }

    /// The cell as `V = a − b·I` for one direction at `soc`: `(V(direction), 0)`.
    #[inline]
    pub(crate) fn thevenin(&self, soc: f64, charging: bool) -> (f64, f64) {
        (self.terminal_voltage_v(soc, charging), 0.0)
    }

    /// Rated energy of one cell, Wh.
    pub(crate) fn nominal_energy_wh(&self) -> f64 {
        self.capacity_ah * self.nominal_voltage_v
    }
}
