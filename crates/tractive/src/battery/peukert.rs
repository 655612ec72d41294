//! Peukert's law: the capacity a lead-acid cell delivers falls as the discharge current rises.
//!
//! Peukert's law (W. Peukert, 1897) in its usual form, `t = H·(C/(I·H))^k`, says a cell rated `C`
//! Ah at the `H`-hour rate (reference current `I_ref = C/H`) lasts `t` at a constant current `I`.
//! Equivalently, discharging at `I` uses up the rated capacity as fast as the *effective current*
//!
//! ```text
//! I_eff = I·(I/I_ref)^(k − 1)          for I > 0 (discharge), per cell
//! I_eff = I                           for I ≤ 0 (charge: no rate effect)
//! ```
//!
//! does at the reference rate, so the coulomb counter integrates `I_eff` against the rated
//! capacity: `d(it)/dt = I_eff/3600` (Ah), `SOC = 1 − it/C`. At a constant current this gives
//! exactly Peukert's run time, `t = C/I_eff = H·(C/(I·H))^k`.
//!
//! Assumptions and range: `k ≥ 1` (lead-acid is typically 1.1–1.3); `k = 1` is plain coulomb
//! counting. Below `I_ref` the law gives `I_eff < I`, i.e. more than the rated capacity, as
//! Peukert's law does; it says nothing about recovery at rest or temperature, and neither does
//! this. The rate effect changes only the charge counted, not the instantaneous voltage, so the
//! power→current solve stays in closed form (see `solve.rs`). Neither source document (000, 003)
//! uses Peukert's law; it is an option of the vehicle file.

use crate::params::{ParamError, at_least, positive};

use super::config::CellConfig;

/// Peukert's rate correction of the counted discharge current, per cell.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Peukert {
    /// `k ≥ 1`.
    exponent: f64,
    /// `I_ref > 0`, A per cell (unused when `k = 1`).
    reference_current_a: f64,
}

impl Peukert {
    /// No rate effect (`k = 1`).
    pub(crate) const NONE: Self = Self { exponent: 1.0, reference_current_a: 1.0 };

    /// Reads `battery.cell.peukert_exponent` and `battery.cell.peukert_reference_current_a`.
    pub(crate) fn from_config(cell: &CellConfig) -> Result<Self, ParamError> {
        let k = match cell.peukert_exponent {
            None => return Ok(Self::NONE),
            Some(k) => at_least("battery.cell.peukert_exponent", k, 1.0)?,
        };
        let reference = cell.peukert_reference_current_a;
        if k == 1.0 {
            if let Some(i) = reference {
                positive("battery.cell.peukert_reference_current_a", i)?;
            }
            return Ok(Self::NONE);
        }
        let i_ref = reference.ok_or_else(|| {
            ParamError::invalid(
                "battery.cell.peukert_reference_current_a",
                "is required when battery.cell.peukert_exponent > 1: the cell current at which the rated capacity holds (e.g. C/20)",
            )
        })?;
        let i_ref = positive("battery.cell.peukert_reference_current_a", i_ref)?;
        Ok(Self { exponent: k, reference_current_a: i_ref })
    }

    /// The exponent `k`.
    pub(crate) fn exponent(&self) -> f64 {
        self.exponent
    }

    /// The current counted against the rated capacity for a cell current `i_cell` (discharge
    /// positive): `i·(i/I_ref)^(k−1)` on discharge, `i` on charge.
    #[inline]
    pub(crate) fn effective_current_a(&self, i_cell: f64) -> f64 {
        if i_cell > 0.0 && self.exponent != 1.0 {
            i_cell * (i_cell / self.reference_current_a).powf(self.exponent - 1.0)
        } else {
            i_cell
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cell(k: Option<f64>, i_ref: Option<f64>) -> CellConfig {
        CellConfig {
            capacity_ah: Some(44.0),
            resistance_ohm: Some(0.0),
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
            peukert_exponent: k,
            peukert_reference_current_a: i_ref,
            ocv: None,
        }
    }

    #[test]
    fn effective_current_follows_peukert() {
        let p = Peukert::from_config(&cell(Some(1.2), Some(2.2))).unwrap();
        assert_eq!(p.effective_current_a(2.2), 2.2);
        let i = 22.0;
        assert!((p.effective_current_a(i) - i * 10f64.powf(0.2)).abs() < 1e-12);
        assert!(p.effective_current_a(1.0) < 1.0);
        assert_eq!(p.effective_current_a(-5.0), -5.0);
        assert_eq!(p.effective_current_a(0.0), 0.0);
        // Peukert run time t = H·(C/(I·H))^k with C = 44 Ah, H = 20 h.
        let t_h = 44.0 / p.effective_current_a(i);
        assert!((t_h - 20.0 * (44.0 / (i * 20.0)).powf(1.2)).abs() < 1e-12);
    }

    #[test]
    fn bad_keys_are_named() {
        assert_eq!(Peukert::from_config(&cell(None, None)).unwrap(), Peukert::NONE);
        assert_eq!(Peukert::from_config(&cell(Some(1.0), Some(2.2))).unwrap(), Peukert::NONE);
        let e = Peukert::from_config(&cell(Some(0.9), Some(2.2))).unwrap_err();
        assert_eq!(e.field(), "battery.cell.peukert_exponent");
        let e = Peukert::from_config(&cell(Some(1.2), None)).unwrap_err();
        assert_eq!(e.field(), "battery.cell.peukert_reference_current_a");
        let e = Peukert::from_config(&cell(Some(1.2), Some(-1.0))).unwrap_err();
        assert_eq!(e.field(), "battery.cell.peukert_reference_current_a");
        let e = Peukert::from_config(&cell(Some(f64::NAN), Some(2.2))).unwrap_err();
        assert!(matches!(e, ParamError::NotFinite { .. }));
    }
}
