//! Thevenin equivalent-circuit cell with one or two RC branches: an SOC-dependent open-circuit
//! voltage, a series resistance `R0` and `n` parallel RC pairs in series — the first- and
//! second-order RC ("Thevenin", "dual polarisation") models of the equivalent-circuit
//! literature (e.g. G. L. Plett, *Battery Management Systems*, vol. I, ch. 2). None of the
//! project's source documents has RC dynamics — 003 (eq. 7) and 000 (eq. 19–20) are static — so
//! this is the dynamic extension of the Rint cell of `rint.rs`, whose OCV table, `R0`
//! (`resistance_ohm`), capacity and Peukert keys it reuses.
//!
//! ```text
//! V     = OCV(SOC) − R0·I − Σ_k v_k                      (I > 0 discharging, per cell)
//! dv_k/dt = I/C_k − v_k/(R_k·C_k)        k = 1 … n,  τ_k = R_k·C_k
//! dSOC/dt = −I_eff/(3600·C_Ah)           (I_eff: Peukert-weighted on discharge, else I)
//! ```
//!
//! Power balance (per cell), from `v_k·I = d/dt(½C_k v_k²) + v_k²/R_k`:
//! `OCV·I = V·I + R0·I² + Σ v_k²/R_k + d/dt Σ ½C_k·v_k²` (chemical = terminal + series loss +
//! polarisation loss + rate of energy held in the RC capacitors).
//!
//! Step response at constant current from rest: `v_k(t) = I·R_k·(1 − e^{−t/τ_k})`. Steady state
//! at constant current: `v_k = I·R_k`, so `V = OCV − (R0 + ΣR_k)·I` — a Rint cell with
//! `R = R0 + ΣR_k`, which is what the quasi-static mode uses
//! ([`TheveninCell::quasi_static_resistance_ohm`]).
//!
//! Assumptions: isothermal; `R0`, `R_k`, `C_k` constant (not functions of SOC, current or
//! temperature); no hysteresis; the same parameters charging and discharging; linear RC
//! diffusion approximation, valid for time scales from about `τ_1/10` up to hours.
//!
//! Keys (`[battery.cell]`, `battery.model = "thevenin_1rc" | "thevenin_2rc"`):
//! `rc1_resistance_ohm`, `rc1_capacitance_f` (both models), `rc2_resistance_ohm`,
//! `rc2_capacitance_f` (`thevenin_2rc` only), next to the Rint keys `capacity_ah`,
//! `resistance_ohm` (= R0), `[battery.cell.ocv]` and the optional Peukert keys
//! ([`TheveninCell::from_cell_keys`]).

use super::{StorePowerBalance, StoreState};
use crate::battery::config::{BatteryModel, CellConfig, required};
use crate::battery::peukert::Peukert;
use crate::battery::rint::RintCell;
use crate::params::{ParamError, positive};
use crate::units::C_PER_AH;

/// One RC branch: a resistance in parallel with a capacitance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RcBranch {
    /// R_k, Ω, > 0.
    pub resistance_ohm: f64,
    /// C_k, F, > 0.
    pub capacitance_f: f64,
}

impl RcBranch {
    /// Validates branch `k` (1 or 2); errors name `battery.cell.rc{k}_resistance_ohm` and
    /// `battery.cell.rc{k}_capacitance_f`.
    pub fn new(k: usize, resistance_ohm: f64, capacitance_f: f64) -> Result<Self, ParamError> {
        Ok(Self {
            resistance_ohm: positive(&format!("battery.cell.rc{k}_resistance_ohm"), resistance_ohm)?,
            capacitance_f: positive(&format!("battery.cell.rc{k}_capacitance_f"), capacitance_f)?,
        })
    }

    /// τ_k = R_k·C_k, s.
    pub fn time_constant_s(&self) -> f64 {
        self.resistance_ohm * self.capacitance_f
    }
}

/// `thevenin_1rc` or `thevenin_2rc` for 1 or 2 RC branches.
fn model_of_order(order: usize) -> Result<BatteryModel, ParamError> {
    match order {
        1 => Ok(BatteryModel::Thevenin1Rc),
        2 => Ok(BatteryModel::Thevenin2Rc),
        _ => Err(ParamError::invalid(
            "battery.cell",
            format!("a Thevenin cell has 1 or 2 RC branches, got {order}"),
        )),
    }
}

/// A Thevenin cell with one or two RC branches, validated.
#[derive(Debug, Clone, PartialEq)]
pub struct TheveninCell {
    rint: RintCell,
    peukert: Peukert,
    branches: [RcBranch; 2],
    order: usize,
}

impl TheveninCell {
    /// Validates `[battery.cell]` (capacity, `resistance_ohm` = R0, the OCV table, Peukert keys)
    /// and takes one or two RC branches (from [`RcBranch::new`]).
    pub fn from_config(cell: &CellConfig, branches: &[RcBranch]) -> Result<Self, ParamError> {
        let order = branches.len();
        let model = model_of_order(order)?;
        let rint = RintCell::from_config(cell, model)?;
        let peukert = Peukert::from_config(cell)?;
        let mut b = [RcBranch { resistance_ohm: 1.0, capacitance_f: 1.0 }; 2];
        b[..order].copy_from_slice(branches);
        Ok(Self { rint, peukert, branches: b, order })
    }

    /// Validates `[battery.cell]` for `thevenin_1rc` (`order` 1) or `thevenin_2rc` (`order` 2):
    /// the Rint keys and the branches' `rc1_*` (and `rc2_*`) keys. Errors name the dotted key.
    pub fn from_cell_keys(cell: &CellConfig, order: usize) -> Result<Self, ParamError> {
        let model = model_of_order(order)?;
        let keys = [
            ("rc1_resistance_ohm", cell.rc1_resistance_ohm, "rc1_capacitance_f", cell.rc1_capacitance_f),
            ("rc2_resistance_ohm", cell.rc2_resistance_ohm, "rc2_capacitance_f", cell.rc2_capacitance_f),
        ];
        let mut branches = [RcBranch { resistance_ohm: 1.0, capacitance_f: 1.0 }; 2];
        for (k, (r_key, r, c_key, c)) in keys.into_iter().enumerate().take(order) {
            branches[k] = RcBranch::new(k + 1, required(r_key, r, model)?, required(c_key, c, model)?)?;
        }
        Self::from_config(cell, &branches[..order])
    }

    /// The quasi-static equivalent: the Rint cell with `R = R0 + ΣR_k` (this cell's steady state
    /// under constant current), the same OCV table and capacity.
    pub(crate) fn quasi_static_cell(&self) -> RintCell {
        self.rint.with_resistance(self.quasi_static_resistance_ohm())
    }

    /// Peukert's rate correction of the counted charge.
    pub(crate) fn peukert(&self) -> Peukert {
        self.peukert
    }

    /// Number of RC branches, 1 or 2.
    pub fn order(&self) -> usize {
        self.order
    }

    /// The RC branches.
    pub fn branches(&self) -> &[RcBranch] {
        &self.branches[..self.order]
    }

    /// Rated capacity, Ah.
    pub fn capacity_ah(&self) -> f64 {
        self.rint.capacity_ah
    }

    /// R0, Ω.
    pub fn series_resistance_ohm(&self) -> f64 {
        self.rint.resistance_ohm
    }

    /// `R0 + ΣR_k`, Ω: the resistance seen at steady state.
    pub fn quasi_static_resistance_ohm(&self) -> f64 {
        self.rint.resistance_ohm + self.branches().iter().map(|b| b.resistance_ohm).sum::<f64>()
    }

    /// Rated (open-circuit) energy between SOC 0 and 1, Wh.
    pub fn nominal_energy_wh(&self) -> f64 {
        self.rint.nominal_energy_wh()
    }

    /// `OCV(SOC)`, V, clamped to the table.
    #[inline]
    pub fn open_circuit_voltage_v(&self, soc: f64) -> f64 {
        self.rint.open_circuit_voltage_v(soc)
    }

    /// The RC voltages of `s` that this cell uses, `[v1, v2]` (v2 = 0 for one branch).
    #[inline]
    fn rc(&self, s: &StoreState) -> [f64; 2] {
        [s.rc1_voltage_v, if self.order == 2 { s.rc2_voltage_v } else { 0.0 }]
    }

    /// `Σ v_k`, V.
    #[inline]
    pub fn polarization_voltage_v(&self, s: &StoreState) -> f64 {
        let [v1, v2] = self.rc(s);
        v1 + v2
    }

    /// Terminal voltage at cell current `i` (discharge positive), V.
    #[inline]
    pub fn terminal_voltage_v(&self, s: &StoreState, i: f64) -> f64 {
        self.open_circuit_voltage_v(s.soc) - self.rint.resistance_ohm * i - self.polarization_voltage_v(s)
    }

    /// The cell at state `s` as `V = a − b·i`: `(OCV − Σv_k, R0)`.
    #[inline]
    pub fn thevenin(&self, s: &StoreState) -> (f64, f64) {
        (self.open_circuit_voltage_v(s.soc) - self.polarization_voltage_v(s), self.rint.resistance_ohm)
    }

    /// `d/dt` of the state at cell current `i`; unused RC entries have zero derivative.
    #[inline]
    pub fn derivatives(&self, s: &StoreState, i: f64) -> StoreState {
        let [v1, v2] = self.rc(s);
        let dv = |b: &RcBranch, v: f64| (i - v / b.resistance_ohm) / b.capacitance_f;
        StoreState {
            soc: -self.peukert.effective_current_a(i) / (C_PER_AH * self.rint.capacity_ah),
            rc1_voltage_v: dv(&self.branches[0], v1),
            rc2_voltage_v: if self.order == 2 { dv(&self.branches[1], v2) } else { 0.0 },
        }
    }

    /// The power balance at cell current `i`, W.
    pub fn power_balance(&self, s: &StoreState, i: f64) -> StorePowerBalance {
        let rc = self.rc(s);
        let (mut pol, mut stored) = (0.0, 0.0);
        for (b, &v) in self.branches().iter().zip(&rc) {
            let loss = v * v / b.resistance_ohm;
            pol += loss;
            // d/dt ½C v² = C·v·dv/dt = v·(I − v/R).
            stored += v * i - loss;
        }
        let r0 = self.rint.resistance_ohm;
        StorePowerBalance {
            chemical_input_w: self.open_circuit_voltage_v(s.soc) * i,
            terminal_output_w: self.terminal_voltage_v(s, i) * i,
            series_loss_w: r0 * i * i,
            polarization_loss_w: pol,
            leakage_loss_w: 0.0,
            electric_stored_rate_w: stored,
        }
    }

    /// Energy held in the RC capacitors, `Σ ½C_k·v_k²`, J.
    pub fn stored_energy_j(&self, s: &StoreState) -> f64 {
        let rc = self.rc(s);
        self.branches().iter().zip(&rc).map(|(b, &v)| 0.5 * b.capacitance_f * v * v).sum()
    }

    /// The settled state at `soc` under constant cell current `i`: `v_k = R_k·i`.
    pub fn steady_state(&self, soc: f64, i: f64) -> StoreState {
        let r = |k: usize| if k < self.order { self.branches[k].resistance_ohm * i } else { 0.0 };
        StoreState { soc, rc1_voltage_v: r(0), rc2_voltage_v: r(1) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::battery::config::OcvConfig;

    fn cell() -> CellConfig {
        CellConfig {
            capacity_ah: Some(44.0),
            resistance_ohm: Some(0.01),
            e0_v: None,
            polarization_ohm: None,
            rc1_resistance_ohm: Some(0.005),
            rc1_capacitance_f: Some(2000.0),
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
            ocv: Some(OcvConfig { soc: vec![0.0, 1.0], voltage_v: vec![11.6, 12.8] }),
        }
    }

    #[test]
    fn branches_validate_by_key() {
        assert_eq!(RcBranch::new(2, 0.0, 1.0).unwrap_err().field(), "battery.cell.rc2_resistance_ohm");
        assert_eq!(RcBranch::new(1, 1.0, -1.0).unwrap_err().field(), "battery.cell.rc1_capacitance_f");
        let b = RcBranch::new(1, 0.005, 2000.0).unwrap();
        assert_eq!(b.time_constant_s(), 10.0);
        assert_eq!(TheveninCell::from_config(&cell(), &[]).unwrap_err().field(), "battery.cell");
        assert_eq!(TheveninCell::from_config(&cell(), &[b, b, b]).unwrap_err().field(), "battery.cell");
        assert_eq!(TheveninCell::from_cell_keys(&cell(), 3).unwrap_err().field(), "battery.cell");
    }

    #[test]
    fn one_branch_ignores_the_second_voltage() {
        let b = RcBranch::new(1, 0.005, 2000.0).unwrap();
        let c = TheveninCell::from_config(&cell(), &[b]).unwrap();
        let s = StoreState { soc: 0.5, rc1_voltage_v: 0.1, rc2_voltage_v: 7.0 };
        assert!((c.terminal_voltage_v(&s, 10.0) - (12.2 - 0.1 - 0.1)).abs() < 1e-12);
        assert_eq!(c.derivatives(&s, 10.0).rc2_voltage_v, 0.0);
        assert!((c.quasi_static_resistance_ohm() - 0.015).abs() < 1e-15);
        assert_eq!(TheveninCell::from_cell_keys(&cell(), 1).unwrap(), c);
    }

    #[test]
    fn cell_keys_are_read_and_named() {
        let mut cfg = cell();
        let e = TheveninCell::from_cell_keys(&cfg, 2).unwrap_err();
        assert_eq!(
            e.to_string(),
            "`battery.cell.rc2_resistance_ohm`: is required for battery model \"thevenin_2rc\""
        );
        cfg.rc2_resistance_ohm = Some(0.002);
        cfg.rc2_capacitance_f = Some(-1.0);
        let e = TheveninCell::from_cell_keys(&cfg, 2).unwrap_err();
        assert_eq!(e.field(), "battery.cell.rc2_capacitance_f");
        cfg.rc2_capacitance_f = Some(50_000.0);
        let c = TheveninCell::from_cell_keys(&cfg, 2).unwrap();
        assert_eq!(c.branches()[1].time_constant_s(), 100.0);
        let q = c.quasi_static_cell();
        assert!((q.resistance_ohm - 0.017).abs() < 1e-15);
        assert_eq!((q.capacity_ah, q.open_circuit_voltage_v(0.5)), (44.0, 12.2));
        cfg.ocv = None;
        let e = TheveninCell::from_cell_keys(&cfg, 2).unwrap_err();
        assert_eq!(e.to_string(), "`battery.cell.ocv`: is required for battery model \"thevenin_2rc\"");
    }
}
