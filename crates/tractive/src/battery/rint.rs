//! Rint cell model: an SOC-dependent open-circuit voltage in series with a constant resistance
//! (003, Vidal-Bravo et al., eq. 7; the "basic battery model" of its Figure 2):
//!
//! ```text
//! V(t) = V_OC(z(t)) − I(t)·R_int                  (003 eq. 7, I > 0 discharging)
//! z(t) = z(t₀) − (1/(3600·C))·∫ I dt              (003 eq. 2 and 6, discharge-positive I)
//! ```
//!
//! `V_OC(z)` is a table (`[battery.cell.ocv]`), linear between breakpoints and clamped outside
//! them. The current for a terminal power `P` follows from `R·I² − V_OC·I + P = 0` (see
//! `solve.rs`); the most power is `V_OC²/(4R)` at `I = V_OC/(2R)`.
//!
//! Assumptions: isothermal, no hysteresis between charge and discharge OCV, no diffusion (RC)
//! dynamics, the same `R` charging and discharging, no gassing limit on charge. Valid for the
//! SOC range the OCV table covers and for quasi-static steps much longer than the cell's RC time
//! constants (seconds).
//!
//! Note on 003: eq. 6 is printed `z(t) = z(t₀) + (1/C_x)·∫I_B dt` (charge-positive) while eq. 7
//! subtracts `I_B·R_int` (discharge-positive); the document is inconsistent, and this module
//! uses discharge-positive throughout. 003 gives no OCV curve (the PSIM library supplies one).

use crate::params::{ParamError, non_negative, positive, unit_interval};
use crate::table::Table1;

use super::config::{BatteryModel, CellConfig, missing_key, required};

/// One Rint cell, validated.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct RintCell {
    /// Rated capacity, Ah.
    pub(crate) capacity_ah: f64,
    /// Series resistance, Ω.
    pub(crate) resistance_ohm: f64,
    /// Open-circuit voltage against SOC, V.
    ocv: Table1,
    /// `∫₀¹ V_OC(z) dz`, V: the open-circuit energy per Ah between empty and full.
    mean_ocv_v: f64,
}

impl RintCell {
    /// Validates `[battery.cell]` for a model built on the Rint cell (`rint`, and the
    /// `thevenin_*` models, whose R0, OCV table and capacity these are); errors name the dotted
    /// key and, for a missing key, `model`.
    pub(crate) fn from_config(cell: &CellConfig, model: BatteryModel) -> Result<Self, ParamError> {
        let capacity_ah =
            positive("battery.cell.capacity_ah", required("capacity_ah", cell.capacity_ah, model)?)?;
        let resistance_ohm = non_negative(
            "battery.cell.resistance_ohm",
            required("resistance_ohm", cell.resistance_ohm, model)?,
        )?;
        let ocv = cell.ocv.as_ref().ok_or_else(|| missing_key("ocv", model))?;
        for (i, &z) in ocv.soc.iter().enumerate() {
            unit_interval(&format!("battery.cell.ocv.soc[{i}]"), z)?;
        }
        for (i, &v) in ocv.voltage_v.iter().enumerate() {
            positive(&format!("battery.cell.ocv.voltage_v[{i}]"), v)?;
        }
        let ocv = Table1::new("battery.cell.ocv", ocv.soc.clone(), ocv.voltage_v.clone())?;
        Ok(Self::from_parts(capacity_ah, resistance_ohm, ocv))
    }

    /// A cell from already validated parts: `capacity_ah > 0`, `resistance_ohm ≥ 0` and an OCV
    /// table over SOC breakpoints within `[0, 1]`. The voltages are not checked, so a generated
    /// table may start at 0 V (the supercapacitor's `OCV = SOC·V_rated`).
    pub(crate) fn from_parts(capacity_ah: f64, resistance_ohm: f64, ocv: Table1) -> Self {
        let mean_ocv_v = mean_over_unit_interval(&ocv);
        Self { capacity_ah, resistance_ohm, ocv, mean_ocv_v }
    }

    /// The same cell with another series resistance, Ω (validated by the caller).
    pub(crate) fn with_resistance(&self, resistance_ohm: f64) -> Self {
        Self { resistance_ohm, ..self.clone() }
    }

    /// `V_OC(z)`, V, clamped to the table.
    #[inline]
    pub(crate) fn open_circuit_voltage_v(&self, soc: f64) -> f64 {
        self.ocv.eval_scan(soc)
    }

    /// Terminal voltage at cell current `i_cell` (discharge positive), 003 eq. 7.
    #[inline]
    pub(crate) fn terminal_voltage_v(&self, soc: f64, i_cell: f64) -> f64 {
        self.open_circuit_voltage_v(soc) - self.resistance_ohm * i_cell
    }

    /// The cell as `V = a − b·i`: `(V_OC(z), R)`.
    #[inline]
    pub(crate) fn thevenin(&self, soc: f64) -> (f64, f64) {
        (self.open_circuit_voltage_v(soc), self.resistance_ohm)
    }

    /// The rated (open-circuit) energy between SOC 0 and 1, Wh: `C·∫₀¹ V_OC dz`.
    pub(crate) fn nominal_energy_wh(&self) -> f64 {
        self.capacity_ah * self.mean_ocv_v
    }
}

/// `∫₀¹ y(z) dz` of a piecewise-linear table clamped outside its breakpoints (all within [0, 1]).
fn mean_over_unit_interval(t: &Table1) -> f64 {
    let (x, y) = (t.x(), t.y());
    let n = x.len();
    let mut sum = y[0] * x[0] + y[n - 1] * (1.0 - x[n - 1]);
    for i in 1..n {
        sum += 0.5 * (y[i] + y[i - 1]) * (x[i] - x[i - 1]);
    }
    sum
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::battery::config::OcvConfig;

    fn cell(soc: Vec<f64>, v: Vec<f64>) -> CellConfig {
        CellConfig {
            capacity_ah: Some(44.0),
            resistance_ohm: Some(0.01),
            e0_v: None,
            polarization_ohm: None,
            rc1_resistance_ohm: None,
            rc1_capacitance_f: None,
            rc2_resistance_ohm: None,
            rc2_capacitance_f: None,
            capacitance_f: None,
            rated_voltage_v: None,
            leakage_resistance_ohm: None,
            nominal_voltage_v: None,
            round_trip_efficiency: None,
            round_trip_efficiency_table: None,
            peukert_exponent: None,
            peukert_reference_current_a: None,
            ocv: Some(OcvConfig { soc, voltage_v: v }),
        }
    }

    #[test]
    fn voltage_is_ocv_minus_ir() {
        let c = RintCell::from_config(&cell(vec![0.0, 0.5, 1.0], vec![11.6, 12.2, 12.7]), BatteryModel::Rint)
            .unwrap();
        assert_eq!(c.open_circuit_voltage_v(0.5), 12.2);
        assert!((c.open_circuit_voltage_v(0.75) - 12.45).abs() < 1e-12);
        assert!((c.terminal_voltage_v(1.0, 100.0) - 11.7).abs() < 1e-12);
        assert!((c.terminal_voltage_v(1.0, -100.0) - 13.7).abs() < 1e-12);
        assert_eq!(c.open_circuit_voltage_v(-0.1), 11.6);
        // ∫ = 0.5·(11.6 + 12.2)/2 + 0.5·(12.2 + 12.7)/2 = 12.175 V.
        assert!((c.nominal_energy_wh() - 44.0 * 12.175).abs() < 1e-9);
    }

    #[test]
    fn clamped_ends_count_in_the_energy() {
        let c = RintCell::from_config(&cell(vec![0.2, 0.8], vec![10.0, 12.0]), BatteryModel::Rint).unwrap();
        // 0.2·10 + 0.6·11 + 0.2·12 = 11.0 V mean.
        assert!((c.nominal_energy_wh() - 44.0 * 11.0).abs() < 1e-9);
    }

    #[test]
    fn bad_tables_name_the_entry() {
        let e =
            RintCell::from_config(&cell(vec![0.0, 1.5], vec![11.0, 12.0]), BatteryModel::Rint).unwrap_err();
        assert_eq!(e.field(), "battery.cell.ocv.soc[1]");
        let e =
            RintCell::from_config(&cell(vec![0.0, 1.0], vec![11.0, -1.0]), BatteryModel::Rint).unwrap_err();
        assert_eq!(e.field(), "battery.cell.ocv.voltage_v[1]");
        let e =
            RintCell::from_config(&cell(vec![0.5, 0.5], vec![11.0, 12.0]), BatteryModel::Rint).unwrap_err();
        assert_eq!(e.field(), "battery.cell.ocv");
        let e = RintCell::from_config(&cell(vec![0.0, 1.0], vec![11.0]), BatteryModel::Rint).unwrap_err();
        assert_eq!(e.field(), "battery.cell.ocv");
        let e = RintCell::from_config(&cell(vec![f64::NAN], vec![11.0]), BatteryModel::Rint).unwrap_err();
        assert!(matches!(e, ParamError::NotFinite { .. }));
    }
}
