//! Energy stores for the dynamic (causal) mode: cells whose terminal voltage has states of its
//! own beyond the state of charge, packed `s` in series × `p` in parallel like [`super::Pack`].
//!
//! ```text
//! Thevenin n-RC (thevenin.rs, n = 1, 2):   V = OCV(SOC) − R0·I − Σ v_k
//!     dv_k/dt = I/C_k − v_k/(R_k·C_k)      dSOC/dt = −I_eff/(3600·C_Ah)
//! Supercapacitor (supercap.rs):           V = Q/C − ESR·I
//!     dQ/dt = −I − (Q/C)/R_leak            SOC = Q/(C·V_rated)   (a charge fraction)
//! pack:  V_pack = s·V_cell(I_pack/p),  all cells identical, one state for all
//! ```
//!
//! Components follow ADR 0004: validated parameters, a plain-data state ([`StoreState`]: SOC and
//! up to two RC voltages, the same struct for every store so the simulation packs it the same
//! way), and pure functions — [`DynamicPack::derivatives`], [`DynamicPack::terminal_voltage_v`],
//! [`DynamicPack::outputs`] with the power balance by mechanism ([`StorePowerBalance`]),
//! [`DynamicPack::steady_state`], and the terminal-power solve [`DynamicPack::solve_power`].
//!
//! At a fixed state every store is affine in current, `V_pack = a − b·I` with
//! `a = s·(OCV − Σv_k)` (or `s·Q/C`) and `b = s·R0/p` (or `s·ESR/p`), so the power solve is the
//! same closed-form quadratic as the quasi-static pack's (`solve.rs`, reused): the demand is met
//! exactly below the limits — cells empty, voltage floor `min_voltage_v`, current limit, the peak
//! `a²/(4b)` of P(I) — and limited to the nearest feasible power and flagged
//! ([`super::BatteryLimit`]) beyond them. The RC voltages lower `a` after a discharge pulse, so
//! the deliverable power recovers as they relax.
//!
//! In a returned [`super::PowerSolution`], `open_circuit_voltage_v` is `a` (the source behind the
//! series resistance) and `loss_w` the series-resistance loss only; the polarisation loss and the
//! energy held in the RC capacitors are in [`DynamicPack::outputs`].
//!
//! From the vehicle file: `battery.model = "thevenin_1rc" | "thevenin_2rc" | "supercapacitor"`
//! selects a store; [`super::dynamic_store`] validates the `[battery]` table into a
//! [`DynamicPack`] ([`Store::from_config`] for the cell, the pack keys checked by the same
//! function as the quasi-static pack's). The quasi-static mode runs the same parameters as Rint
//! equivalents (see [`super::Pack`]): a Thevenin cell at steady state is a Rint cell with
//! `R = R0 + ΣR_k`; a supercapacitor is one with `OCV = SOC·V_rated` and `R = ESR`.
//!
//! Sign conventions as `docs/conventions.md`: discharge current and power out of the pack positive.

mod supercap;
mod thevenin;

pub use supercap::SupercapCell;
pub use thevenin::{RcBranch, TheveninCell};

use super::config::{BatteryConfig, BatteryModel};
use super::limits::PackLimits;
use super::peukert::Peukert;
use super::rint::RintCell;
use super::solve::Affine;
use super::{BatteryLimit, PowerSolution};
use crate::params::ParamError;
use crate::units::{C_PER_AH, J_PER_WH};

/// The state of one cell of a dynamic store (every cell of a pack is in it).
///
/// `soc`: Thevenin — `1 − (extracted charge)/C`, coulomb counted; supercapacitor — the charge
/// fraction `Q/(C·V_rated)`. Neither is clamped. `rc*_voltage_v`: the voltage across each RC
/// branch of a Thevenin cell, V (discharge makes it positive); unused entries stay 0.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct StoreState {
    /// State of charge (see the type's documentation).
    pub soc: f64,
    /// Voltage across the first RC branch, V.
    pub rc1_voltage_v: f64,
    /// Voltage across the second RC branch, V.
    pub rc2_voltage_v: f64,
}

impl StoreState {
    /// At rest at `soc` (RC branches discharged).
    pub fn at_rest(soc: f64) -> Self {
        Self { soc, rc1_voltage_v: 0.0, rc2_voltage_v: 0.0 }
    }

    /// Writes the first `out.len()` (≤ 3) components in the order soc, rc1, rc2.
    pub fn write(&self, out: &mut [f64]) {
        for (o, v) in out.iter_mut().zip([self.soc, self.rc1_voltage_v, self.rc2_voltage_v]) {
            *o = v;
        }
    }

    /// Reads up to three components in the order soc, rc1, rc2; missing ones are 0.
    pub fn read(y: &[f64]) -> Self {
        let g = |i: usize| y.get(i).copied().unwrap_or(0.0);
        Self { soc: g(0), rc1_voltage_v: g(1), rc2_voltage_v: g(2) }
    }
}

/// Where a store's power goes, W (per cell or per pack). `chemical_input_w = terminal_output_w +
/// losses + electric_stored_rate_w`.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct StorePowerBalance {
    /// `OCV·I`, W: the power the cell chemistry converts (0 for a capacitor).
    pub chemical_input_w: f64,
    /// `V·I` at the terminals, W (discharge positive).
    pub terminal_output_w: f64,
    /// `R0·I²` or `ESR·I²`, W.
    pub series_loss_w: f64,
    /// `Σ v_k²/R_k` in the RC branches' resistors, W.
    pub polarization_loss_w: f64,
    /// `V_oc²/R_leak`, W (supercapacitor self-discharge).
    pub leakage_loss_w: f64,
    /// `d/dt` of the energy in the capacitances — `Σ ½C_k·v_k²` (RC branches) or `½C·V_oc²`
    /// (supercapacitor) — W; negative while they give energy up.
    pub electric_stored_rate_w: f64,
}

impl StorePowerBalance {
    /// The sum of the losses, W (≥ 0).
    pub fn losses_w(&self) -> f64 {
        self.series_loss_w + self.polarization_loss_w + self.leakage_loss_w
    }

    /// `input − output − losses − stored rate`, W: zero to rounding.
    pub fn residual_w(&self) -> f64 {
        self.chemical_input_w - self.terminal_output_w - self.losses_w() - self.electric_stored_rate_w
    }

    /// Every entry multiplied by `k` (cell → pack: `k = s·p`).
    pub fn scaled(&self, k: f64) -> Self {
        Self {
            chemical_input_w: k * self.chemical_input_w,
            terminal_output_w: k * self.terminal_output_w,
            series_loss_w: k * self.series_loss_w,
            polarization_loss_w: k * self.polarization_loss_w,
            leakage_loss_w: k * self.leakage_loss_w,
            electric_stored_rate_w: k * self.electric_stored_rate_w,
        }
    }
}

/// What a pack gives at a state and current.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct StoreOutputs {
    /// Pack terminal current, A (discharge positive).
    pub current_a: f64,
    /// Pack terminal voltage, V.
    pub voltage_v: f64,
    /// Pack open-circuit voltage: `s·OCV(SOC)` (Thevenin) or `s·Q/C` (supercapacitor), V.
    pub open_circuit_voltage_v: f64,
    /// The pack's power balance.
    pub power_balance: StorePowerBalance,
}

/// The cell model of a dynamic pack.
#[derive(Debug, Clone, PartialEq)]
pub enum Store {
    /// Thevenin cell with one or two RC branches (`battery.model = "thevenin_1rc" | "thevenin_2rc"`).
    Thevenin(TheveninCell),
    /// Supercapacitor (`battery.model = "supercapacitor"`).
    Supercap(SupercapCell),
}

impl Store {
    /// The cell of a `[battery]` table whose model is dynamic (`thevenin_1rc`, `thevenin_2rc`,
    /// `supercapacitor`), validated; `None` for `rint` and `shepherd`, which have no states
    /// beyond the SOC. Checks the model keys first ([`BatteryConfig::check_model_keys`]); errors
    /// name the dotted key.
    pub fn from_config(cfg: &BatteryConfig) -> Result<Option<Self>, ParamError> {
        cfg.check_model_keys()?;
        Ok(Some(match cfg.model {
            BatteryModel::Rint | BatteryModel::Shepherd | BatteryModel::RoundTripEfficiency => {
                return Ok(None);
            }
            BatteryModel::Thevenin1Rc => Self::Thevenin(TheveninCell::from_cell_keys(&cfg.cell, 1)?),
            BatteryModel::Thevenin2Rc => Self::Thevenin(TheveninCell::from_cell_keys(&cfg.cell, 2)?),
            BatteryModel::Supercapacitor => Self::Supercap(SupercapCell::from_cell_keys(&cfg.cell)?),
        }))
    }

    /// The quasi-static mode's cell for this store, with the same parameters: Thevenin — Rint
    /// with `R = R0 + ΣR_k`, the same OCV table, capacity and Peukert law; supercapacitor — Rint
    /// with `OCV = SOC·V_rated`, `R = ESR`, capacity `C·V_rated/3600` Ah and no Peukert law.
    pub(crate) fn quasi_static_cell(&self) -> Result<(RintCell, Peukert), ParamError> {
        match self {
            Self::Thevenin(c) => Ok((c.quasi_static_cell(), c.peukert())),
            Self::Supercap(c) => Ok((c.quasi_static_cell()?, Peukert::NONE)),
        }
    }

    /// Continuous states used: 1 + RC branches (Thevenin), 1 (supercapacitor).
    pub fn state_len(&self) -> usize {
        match self {
            Self::Thevenin(c) => 1 + c.order(),
            Self::Supercap(_) => 1,
        }
    }
}

/// A validated dynamic pack. `Clone + Send + Sync`; every per-step method is allocation-free.
#[derive(Debug, Clone, PartialEq)]
pub struct DynamicPack {
    store: Store,
    limits: PackLimits,
}

impl DynamicPack {
    /// A pack of `store` cells laid out and limited by the `[battery]` table's pack keys
    /// (`cells_in_series`, `strings_in_parallel`, `soc_*`, `max_*_current_a`, `min_voltage_v`),
    /// validated as [`super::Pack::from_config`] does (the same function). `cfg.model` and
    /// `cfg.cell` are not read: the caller has built `store` from them (or use
    /// [`super::dynamic_store`], which does both). Errors name the dotted key.
    pub fn from_config(cfg: &BatteryConfig, store: Store) -> Result<Self, ParamError> {
        Self::from_parts(PackLimits::from_config(cfg)?, store)
    }

    /// A pack from validated pack keys and a cell; checks the voltage floor against the pack's
    /// open-circuit voltage at `soc_max`.
    pub(crate) fn from_parts(limits: PackLimits, store: Store) -> Result<Self, ParamError> {
        let pack = Self { store, limits };
        limits.check_floor(pack.open_circuit_voltage_v(&StoreState::at_rest(limits.soc_max)))?;
        Ok(pack)
    }

    /// The cell model.
    pub fn store(&self) -> &Store {
        &self.store
    }

    /// Continuous states used (see [`Store::state_len`]); [`StoreState::write`] and
    /// [`StoreState::read`] pack them into a flat vector.
    pub fn state_len(&self) -> usize {
        self.store.state_len()
    }

    /// The state at the start of a run, at rest: `soc`, or `soc_initial` (default `soc_max`).
    pub fn initial_state(&self, soc: Option<f64>) -> Result<StoreState, ParamError> {
        Ok(StoreState::at_rest(self.limits.start_soc(soc)?))
    }

    #[inline]
    fn cell_current(&self, pack_current_a: f64) -> f64 {
        self.limits.cell_current_a(pack_current_a)
    }

    /// The time derivative of the state at pack current `current_a` (discharge positive).
    #[inline]
    pub fn derivatives(&self, s: &StoreState, current_a: f64) -> StoreState {
        let i = self.cell_current(current_a);
        match &self.store {
            Store::Thevenin(c) => c.derivatives(s, i),
            Store::Supercap(c) => c.derivatives(s, i),
        }
    }

    /// Pack open-circuit voltage, V (see [`StoreOutputs::open_circuit_voltage_v`]).
    #[inline]
    pub fn open_circuit_voltage_v(&self, s: &StoreState) -> f64 {
        let cell = match &self.store {
            Store::Thevenin(c) => c.open_circuit_voltage_v(s.soc),
            Store::Supercap(c) => c.open_circuit_voltage_v(s.soc),
        };
        self.limits.pack_voltage_v(cell)
    }

    /// Pack terminal voltage at pack current `current_a`, V. No limits are applied.
    #[inline]
    pub fn terminal_voltage_v(&self, s: &StoreState, current_a: f64) -> f64 {
        let i = self.cell_current(current_a);
        let cell = match &self.store {
            Store::Thevenin(c) => c.terminal_voltage_v(s, i),
            Store::Supercap(c) => c.terminal_voltage_v(s, i),
        };
        self.limits.pack_voltage_v(cell)
    }

    /// Voltages, currents and the power balance of the whole pack at pack current `current_a`.
    pub fn outputs(&self, s: &StoreState, current_a: f64) -> StoreOutputs {
        let i = self.cell_current(current_a);
        let cells = self.limits.cells();
        let balance = match &self.store {
            Store::Thevenin(c) => c.power_balance(s, i),
            Store::Supercap(c) => c.power_balance(s, i),
        };
        StoreOutputs {
            current_a,
            voltage_v: self.terminal_voltage_v(s, current_a),
            open_circuit_voltage_v: self.open_circuit_voltage_v(s),
            power_balance: balance.scaled(cells),
        }
    }

    /// The state at `soc` after a constant pack current `current_a` has flowed long enough for
    /// the RC branches to settle (`v_k = R_k·I_cell`); for a supercapacitor, the state at `soc`
    /// (its charge has no equilibrium under current except [`SupercapCell::holding_current_a`]).
    pub fn steady_state(&self, soc: f64, current_a: f64) -> StoreState {
        let i = self.cell_current(current_a);
        match &self.store {
            Store::Thevenin(c) => c.steady_state(soc, i),
            Store::Supercap(_) => StoreState::at_rest(soc),
        }
    }

    /// The pack at state `s` as `V = a − b·I` with its limits.
    #[inline]
    fn affine(&self, s: &StoreState) -> Affine {
        let cell = match &self.store {
            Store::Thevenin(c) => c.thevenin(s),
            Store::Supercap(c) => c.thevenin(s),
        };
        self.limits.affine(cell, s.soc > 0.0, s.soc)
    }

    /// Turns a terminal power demand (discharge positive) into current and voltage at state `s`,
    /// in closed form; a demand beyond the limits is limited to the nearest feasible power and
    /// flagged (as [`super::Pack::solve_power`]).
    #[inline]
    pub fn solve_power(&self, s: &StoreState, power_w: f64) -> PowerSolution {
        self.affine(s).solve(power_w)
    }

    /// The most terminal power the pack can deliver at `s`, W (≥ 0), and what limits it.
    pub fn max_discharge_power_w(&self, s: &StoreState) -> (f64, BatteryLimit) {
        let (_, p, limit) = self.affine(s).discharge_capability();
        (p, limit)
    }

    /// The `(discharge, charge)` current the pack can carry at `s`, A (both ≥ 0): the discharge
    /// current at [`Self::max_discharge_power_w`] and the charge current limit.
    pub fn max_currents_a(&self, s: &StoreState) -> (f64, f64) {
        let a = self.affine(s);
        (a.discharge_capability().0, a.max_charge_current_a)
    }

    /// The most terminal power the pack can take in at `s` (magnitude), W (≥ 0).
    pub fn max_charge_power_w(&self, s: &StoreState) -> f64 {
        self.affine(s).charge_capability_w()
    }

    /// For the quasi-static mode: the pack resistance at steady state, `s·(R0 + ΣR_k)/p`
    /// (Thevenin) or `s·ESR/p` (supercapacitor), Ω.
    pub fn quasi_static_resistance_ohm(&self) -> f64 {
        let r = match &self.store {
            Store::Thevenin(c) => c.quasi_static_resistance_ohm(),
            Store::Supercap(c) => c.series_resistance_ohm(),
        };
        f64::from(self.limits.series) * r / f64::from(self.limits.parallel)
    }

    /// Pack rated energy, J: Thevenin — cells × `C_Ah·∫₀¹OCV dSOC`; supercapacitor — cells ×
    /// `½·C·V_rated²` (the energy between SOC 0 and 1).
    pub fn nominal_energy_j(&self) -> f64 {
        let cell_j = match &self.store {
            Store::Thevenin(c) => c.nominal_energy_wh() * J_PER_WH,
            Store::Supercap(c) => c.rated_energy_j(),
        };
        cell_j * self.limits.cells()
    }

    /// Cells in series.
    pub fn series(&self) -> u32 {
        self.limits.series
    }

    /// Strings in parallel.
    pub fn parallel(&self) -> u32 {
        self.limits.parallel
    }

    /// The usable SOC floor.
    pub fn soc_min(&self) -> f64 {
        self.limits.soc_min
    }

    /// The usable SOC ceiling.
    pub fn soc_max(&self) -> f64 {
        self.limits.soc_max
    }

    /// The SOC a run starts at unless told otherwise.
    pub fn soc_initial(&self) -> f64 {
        self.limits.soc_initial
    }

    /// Pack rated capacity, Ah: Thevenin — cell capacity × strings in parallel; supercapacitor —
    /// `C·V_rated/3600` × strings in parallel.
    pub fn capacity_ah(&self) -> f64 {
        let cell = match &self.store {
            Store::Thevenin(c) => c.capacity_ah(),
            Store::Supercap(c) => c.rated_charge_c() / C_PER_AH,
        };
        cell * f64::from(self.limits.parallel)
    }

    /// Pack discharge current limit, A.
    pub fn max_discharge_current_a(&self) -> f64 {
        self.limits.max_discharge_current_a
    }

    /// Pack charge current limit (magnitude), A.
    pub fn max_charge_current_a(&self) -> f64 {
        self.limits.max_charge_current_a
    }

    /// Pack terminal voltage floor, V, if any.
    pub fn min_voltage_v(&self) -> Option<f64> {
        self.limits.min_voltage_v
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn state_packs_and_unpacks() {
        let s = StoreState { soc: 0.8, rc1_voltage_v: 0.1, rc2_voltage_v: -0.2 };
        let mut y = [0.0; 2];
        s.write(&mut y);
        assert_eq!(y, [0.8, 0.1]);
        assert_eq!(StoreState::read(&y), StoreState { soc: 0.8, rc1_voltage_v: 0.1, rc2_voltage_v: 0.0 });
        let mut y = [0.0; 3];
        s.write(&mut y);
        assert_eq!(StoreState::read(&y), s);
    }

    #[test]
    fn pack_is_send_sync() {
        fn assert_send_sync<T: Send + Sync + Clone>() {}
        assert_send_sync::<DynamicPack>();
        assert_send_sync::<StoreState>();
    }
}
