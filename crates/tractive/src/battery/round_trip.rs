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
//! Not modelled: any dependence of η on SOC, rate or temperature (FASTSim 3's table over them),
//! voltage sag. Quasi-static mode only: the dynamic mode's DC bus needs a voltage law in
//! current, which this model does not have; `sim::dynamic::vehicle_plant` refuses it by name.

use super::config::{BatteryModel, CellConfig, required};
use crate::params::{self, ParamError};

/// One round-trip-efficiency cell.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct RoundTripCell {
    /// `Q`, Ah.
    pub(crate) capacity_ah: f64,
    /// `V_n`, V: the internal (open-circuit) voltage.
    pub(crate) nominal_voltage_v: f64,
    /// `√η_rt`.
    sqrt_efficiency: f64,
}

impl RoundTripCell {
    /// Validates the cell keys of `model = "round_trip_efficiency"`.
    pub(crate) fn from_config(c: &CellConfig) -> Result<Self, ParamError> {
        let m = BatteryModel::RoundTripEfficiency;
        let q = params::positive("battery.cell.capacity_ah", required("capacity_ah", c.capacity_ah, m)?)?;
        let v = params::positive(
            "battery.cell.nominal_voltage_v",
            required("nominal_voltage_v", c.nominal_voltage_v, m)?,
        )?;
        let eta = params::fraction_open_closed(
            "battery.cell.round_trip_efficiency",
            required("round_trip_efficiency", c.round_trip_efficiency, m)?,
        )?;
        Ok(Self { capacity_ah: q, nominal_voltage_v: v, sqrt_efficiency: eta.sqrt() })
    }

    /// The terminal voltage for a current of sign `charging` (any magnitude), V.
    #[inline]
    pub(crate) fn terminal_voltage_v(&self, charging: bool) -> f64 {
        if charging {
            self.nominal_voltage_v / self.sqrt_efficiency
        } else {
            self.nominal_voltage_v * self.sqrt_efficiency
        }
    }

    /// The cell as `V = a − b·I` for one direction: `(V(direction), 0)`.
    #[inline]
    pub(crate) fn thevenin(&self, charging: bool) -> (f64, f64) {
        (self.terminal_voltage_v(charging), 0.0)
    }

    /// Rated energy of one cell, Wh.
    pub(crate) fn nominal_energy_wh(&self) -> f64 {
        self.capacity_ah * self.nominal_voltage_v
    }
}
