//! Shepherd cell model in the SimPowerSystems lead-acid form used by 000 (Bradley MUEV Phase II,
//! §III.D, eq. 19–20):
//!
//! ```text
//! E = E₀ − K·Q/(Q − it)·i − K·Q/(Q − it)·it − R·i                 (000 eq. 19, plus R·i)
//! E = 36 − 0.04·44/(44 − it)·i − 0.04·44/(44 − it)·it            (000 eq. 20, R = 0)
//! it = ∫ i dt / 3600   (extracted charge, Ah)        SOC = 1 − it/Q
//! ```
//!
//! `E₀` constant voltage (V), `K` polarisation constant, `Q` maximum capacity (Ah), `i` the cell
//! current (A, discharge positive), `it` the extracted charge (Ah), `R` an optional series
//! resistance (0 in 000). 000 prints K's unit as Ah⁻¹; dimensionally `K·Q/(Q − it)·i` is a
//! voltage only if `K` is in V/A (Ω), which is how the file names it (`polarization_ohm`); in the
//! second term the same number acts as V/Ah.
//!
//! For a fixed `it` the voltage is affine in the current, `E = a − b·i` with
//! `a = E₀ − K·Q/(Q − it)·it` (the open-circuit voltage) and `b = K·Q/(Q − it) + R` (a
//! polarisation resistance that grows as the cell empties), so `P = E·i` is quadratic in `i` and
//! the power→current solve has a closed form (`solve.rs`).
//!
//! Assumptions and range, as in 000: the "low frequency current dynamics" (SimPowerSystems'
//! filtered current i*) are neglected, so `i* = i`; no exponential zone (lead-acid), no
//! temperature, no self-discharge, no hysteresis. 000 gives the discharge curve only. On charge
//! (`i < 0`) this module uses the same expression: the polarisation resistance then raises the
//! terminal voltage above `a`, which keeps the losses `b·i² ≥ 0`; SimPowerSystems' own charge
//! branch (`K·Q/(it + 0.1·Q)` in the current term) is not used.
//!
//! Guard at empty: the open-circuit voltage `a(it)` falls monotonically and reaches zero at
//! `it* = E₀·Q/(E₀ + K·Q)` (000's numbers: 41.95 Ah, SOC 4.66 %), before `Q − it` does; beyond
//! that the equation means nothing (and at `it = Q` it divides by zero). So `it` is clamped to
//! `it*` inside the voltage: `a` stays ≥ 0 and `Q − it ≥ K·Q²/(E₀ + K·Q) > 0`, and the pack
//! reports [`super::BatteryLimit::Depleted`] for any discharge there (and at SOC ≤ 0). With
//! `K = 0` the polarisation terms vanish and no clamp is needed.

use crate::params::{ParamError, non_negative, positive};

use super::config::{BatteryModel, CellConfig, required};

/// One Shepherd cell (or module), validated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct ShepherdCell {
    /// `Q`, Ah.
    pub(crate) capacity_ah: f64,
    /// `E₀`, V.
    pub(crate) e0_v: f64,
    /// `K`, Ω.
    pub(crate) polarization_ohm: f64,
    /// `R`, Ω.
    pub(crate) resistance_ohm: f64,
}

impl ShepherdCell {
    /// Validates `[battery.cell]` for the shepherd model (the model keys are already checked).
    pub(crate) fn from_config(cell: &CellConfig) -> Result<Self, ParamError> {
        let need = |key: &str, v: Option<f64>| required(key, v, BatteryModel::Shepherd);
        Ok(Self {
            capacity_ah: positive("battery.cell.capacity_ah", need("capacity_ah", cell.capacity_ah)?)?,
            e0_v: positive("battery.cell.e0_v", need("e0_v", cell.e0_v)?)?,
            polarization_ohm: non_negative(
                "battery.cell.polarization_ohm",
                need("polarization_ohm", cell.polarization_ohm)?,
            )?,
            resistance_ohm: non_negative("battery.cell.resistance_ohm", cell.resistance_ohm.unwrap_or(0.0))?,
        })
    }

    /// `(K·Q/(Q − it), it)` with `it` clamped to `it*`, where the open-circuit voltage is zero.
    #[inline]
    fn polarization(&self, extracted_ah: f64) -> (f64, f64) {
        let (q, k) = (self.capacity_ah, self.polarization_ohm);
        if k == 0.0 {
            return (0.0, extracted_ah);
        }
        let it = extracted_ah.min(self.e0_v * q / (self.e0_v + k * q));
        (k * q / (q - it), it)
    }

    /// `E` at zero current: `E₀ − K·Q/(Q − it)·it`, V.
    #[inline]
    pub(crate) fn open_circuit_voltage_v(&self, extracted_ah: f64) -> f64 {
        self.thevenin(extracted_ah).0
    }

    /// Terminal voltage, 000 eq. 19 plus `R·i`, at cell current `i_cell` (discharge positive).
    #[inline]
    pub(crate) fn terminal_voltage_v(&self, extracted_ah: f64, i_cell: f64) -> f64 {
        let (kf, it) = self.polarization(extracted_ah);
        self.e0_v - kf * i_cell - kf * it - self.resistance_ohm * i_cell
    }

    /// The cell as `E = a − b·i`: `(E₀ − K·f·it, K·f + R)` with `f = Q/(Q − it)`.
    #[inline]
    pub(crate) fn thevenin(&self, extracted_ah: f64) -> (f64, f64) {
        let (kf, it) = self.polarization(extracted_ah);
        (self.e0_v - kf * it, kf + self.resistance_ohm)
    }

    /// Rated energy, Wh: `Q·E₀` (003 eq. 1 with `E₀` as the rated voltage). The open-circuit
    /// curve cannot be integrated to `it = Q`: it diverges there.
    pub(crate) fn nominal_energy_wh(&self) -> f64 {
        self.capacity_ah * self.e0_v
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// 000 eq. 20 for the whole 36 V pack.
    fn muev() -> ShepherdCell {
        ShepherdCell { capacity_ah: 44.0, e0_v: 36.0, polarization_ohm: 0.04, resistance_ohm: 0.0 }
    }

    fn eq20(i: f64, it: f64) -> f64 {
        36.0 - 0.04 * 44.0 / (44.0 - it) * i - 0.04 * 44.0 / (44.0 - it) * it
    }

    #[test]
    fn reproduces_eq_20() {
        let c = muev();
        assert!((c.terminal_voltage_v(0.0, 10.0) - 35.6).abs() < 1e-12);
        assert!((c.terminal_voltage_v(22.0, 100.0) - 26.24).abs() < 1e-12);
        for (i, it) in [(0.0, 0.0), (50.0, 11.0), (300.0, 33.0), (-40.0, 5.0), (1.0, 41.9)] {
            assert!((c.terminal_voltage_v(it, i) - eq20(i, it)).abs() < 1e-12, "i = {i}, it = {it}");
            let (a, b) = c.thevenin(it);
            assert!((a - b * i - eq20(i, it)).abs() < 1e-12);
        }
        assert_eq!(c.open_circuit_voltage_v(0.0), 36.0);
    }

    #[test]
    fn stays_finite_at_and_beyond_empty() {
        let c = muev();
        let it_zero: f64 = 36.0 * 44.0 / (36.0 + 0.04 * 44.0);
        assert!((it_zero - 41.949_152_542_372_88).abs() < 1e-9);
        assert!(c.open_circuit_voltage_v(it_zero).abs() < 1e-12);
        assert!(c.open_circuit_voltage_v(0.999 * it_zero) > 0.0);
        for it in [it_zero, 44.0, 45.0, 1e9, f64::MAX, f64::INFINITY] {
            let v = c.terminal_voltage_v(it, 100.0);
            assert!(v.is_finite(), "it = {it}: {v}");
            assert!(c.open_circuit_voltage_v(it).abs() < 1e-12);
            let (_, b) = c.thevenin(it);
            assert!((b - (36.0 + 0.04 * 44.0) / 44.0).abs() < 1e-12, "{b}");
        }
        let ideal = ShepherdCell { polarization_ohm: 0.0, ..c };
        assert_eq!(ideal.terminal_voltage_v(44.0, 10.0), 36.0);
        // Overcharged (it < 0): the depletion factor is below 1, nothing diverges.
        assert!(c.terminal_voltage_v(-10.0, -50.0) > 36.0);
    }

    #[test]
    fn resistance_defaults_to_zero_and_keys_are_named() {
        let mut cfg = CellConfig {
            capacity_ah: Some(44.0),
            resistance_ohm: None,
            e0_v: Some(12.0),
            polarization_ohm: Some(0.04 / 3.0),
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
            ocv: None,
        };
        assert_eq!(ShepherdCell::from_config(&cfg).unwrap().resistance_ohm, 0.0);
        cfg.polarization_ohm = Some(-1.0);
        assert_eq!(ShepherdCell::from_config(&cfg).unwrap_err().field(), "battery.cell.polarization_ohm");
        cfg.polarization_ohm = Some(0.01);
        cfg.e0_v = Some(f64::NAN);
        assert_eq!(ShepherdCell::from_config(&cfg).unwrap_err().field(), "battery.cell.e0_v");
        cfg.e0_v = Some(12.0);
        cfg.capacity_ah = None;
        let e = ShepherdCell::from_config(&cfg).unwrap_err();
        assert_eq!(e.to_string(), "`battery.cell.capacity_ah`: is required for battery model \"shepherd\"");
    }
}
