//! The traction battery: a pack of `s` cells in series times `p` identical strings in parallel,
//! each cell one of five models (`battery.model`), and what the quasi-static simulation asks of
//! it every step.
//!
//! ```text
//! V_pack = s·V_cell(I_pack/p)      I_cell = I_pack/p                  (discharge positive)
//! Rint      V_cell = V_OC(SOC) − R·I_cell                          003 eq. 7 (rint.rs)
//! Shepherd  V_cell = E₀ − K·Q/(Q − it)·(I_cell + it) − R·I_cell    000 eq. 19–20 (shepherd.rs)
//! d(it)/dt = I_eff/3600 (Ah),   SOC = 1 − it/C                     coulomb counting
//! I_eff = I_cell·(I_cell/I_ref)^(k−1) on discharge, else I_cell    Peukert (peukert.rs)
//! ```
//!
//! **Quasi-static equivalents of the dynamic stores.** `thevenin_1rc`, `thevenin_2rc` and
//! `supercapacitor` are dynamic-mode models ([`dynamic`], built by [`dynamic_store`]); a [`Pack`]
//! made from them is their steady state, as a Rint cell with the same parameters:
//!
//! ```text
//! thevenin_nrc     V_cell = V_OC(SOC) − (R0 + Σ_k R_k)·I_cell    (v_k = R_k·I after the RC
//!                  same OCV table, capacity and Peukert law       transients, dynamic/thevenin.rs)
//! supercapacitor   V_cell = SOC·V_rated − ESR·I_cell             (V_OC = Q/C, dynamic/supercap.rs)
//!                  C_Ah = C·V_rated/3600, no Peukert, no leakage
//! ```
//!
//! so a quasi-static step (seconds) misses only the RC transients (`τ_k = R_k·C_k`) and the
//! supercapacitor's self-discharge; [`Pack::model`] still reports the configured model.
//!
//! At a fixed state both models are `V_pack = a − b·I` (a Thevenin source: `a` the open-circuit
//! voltage, `b` the pack resistance, `s·R/p`), so a terminal power demand turns into a current in
//! closed form (`solve.rs`); the losses `(a − V)·I = b·I²` are never negative. Limits, in the
//! order [`Pack::solve_power`] applies them on discharge: cells empty (SOC ≤ 0), the voltage
//! floor `min_voltage_v`, the current limit, the peak of the P(I) curve; on charge the current
//! limit. A demand beyond them is limited to the nearest feasible power and flagged with a
//! [`BatteryLimit`]; nothing returns NaN.
//!
//! The state ([`PackState`]) is the SOC and the (Peukert-weighted) charge extracted per cell.
//! [`Pack::advance`] integrates it by forward Euler, which is exact for the constant current of a
//! quasi-static step. The SOC is not clamped: it may fall below `soc_min` (the simulation decides
//! what that means) and, by at most one step, below 0, where [`PackState::is_depleted`] says so
//! and the pack delivers nothing more.
//!
//! RC (diffusion) transients and supercapacitors are in [`dynamic`] (the dynamic mode's stores).
//! Not modelled: temperature, hysteresis, self-discharge, ageing,
//! cell-to-cell imbalance (all cells are identical and share current equally), a charge voltage
//! limit (the file has no key for one).
//!
//! The vehicle file's `[battery]` table is [`BatteryConfig`]; [`Pack::from_config`] (and
//! [`dynamic_store`]) validates it and names every bad key by its dotted path
//! (`battery.cell.capacity_ah`).

mod config;
pub mod dynamic;
mod limits;
mod peukert;
mod rint;
mod round_trip;
mod shepherd;
mod solve;

pub use config::{BatteryConfig, BatteryModel, CellConfig, OcvConfig, RoundTripTableConfig};
pub use limits::ChargeTaperConfig;

use crate::numeric::root::find_root_checked;
use crate::params::ParamError;
use crate::units::{C_PER_AH, J_PER_WH};
use dynamic::{DynamicPack, Store};
use limits::PackLimits;
use peukert::Peukert;
use rint::RintCell;
use round_trip::RoundTripCell;
use shepherd::ShepherdCell;
use solve::Affine;

/// One cell of a quasi-static model (the dynamic stores become Rint cells).
#[derive(Debug, Clone, PartialEq)]
enum Cell {
    Rint(RintCell),
    Shepherd(ShepherdCell),
    RoundTrip(RoundTripCell),
}

/// A validated battery pack. `Clone + Send + Sync`; every per-step method is allocation-free.
#[derive(Debug, Clone, PartialEq)]
pub struct Pack {
    model: BatteryModel,
    cell: Cell,
    limits: PackLimits,
    peukert: Peukert,
    cell_capacity_ah: f64,
    nominal_energy_j: f64,
}

/// The state of a pack between steps.
///
/// `soc = 1 − extracted_ah/C` always holds for states made by [`Pack::initial_state`],
/// [`Pack::state_at_soc`] and [`Pack::advance`]; Rint reads `soc`, Shepherd reads `extracted_ah`.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PackState {
    /// State of charge, 1 full, 0 empty (may go below `soc_min`, and below 0 by one step).
    pub soc: f64,
    /// Charge taken out of each cell since full, Ah (Shepherd's `it`); with Peukert's law the
    /// rate-weighted charge, i.e. the charge at the reference rate that used as much capacity.
    pub extracted_ah: f64,
}

impl PackState {
    /// Whether the cells are empty (`soc ≤ 0`): the pack delivers no more power.
    pub fn is_depleted(&self) -> bool {
        self.soc.is_nan() || self.soc <= 0.0
    }
}

/// What the pack does for one terminal power demand.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PowerSolution {
    /// Pack terminal current, A (discharge positive).
    pub current_a: f64,
    /// Pack terminal voltage, V.
    pub voltage_v: f64,
    /// Terminal power delivered, `V·I`, W: the demand unless `limit` is set.
    pub power_w: f64,
    /// Pack open-circuit voltage at this state, V.
    pub open_circuit_voltage_v: f64,
    /// Internal dissipation `(OCV − V)·I ≥ 0`, W; `OCV·I = power_w + loss_w`.
    pub loss_w: f64,
    /// Why the demand could not be met in full, if it could not.
    pub limit: Option<BatteryLimit>,
}

/// A pack at one state (from [`Pack::at`]): what [`Pack::solve_power`],
/// [`Pack::max_charge_power_w`] and [`Pack::max_discharge_power_w`] answer at that state, bit for
/// bit, without looking the open-circuit voltage up again for each demand. Plain data.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PackAt {
    discharge: Affine,
    charge: Affine,
    /// A round-trip store's internal voltage `V_n` (its affine `a` is the terminal voltage).
    round_trip_ocv_v: Option<f64>,
}

impl PackAt {
    /// As [`Pack::solve_power`] at this state.
    #[inline]
    pub fn solve_power(&self, power_w: f64) -> PowerSolution {
        let mut sol = if power_w < 0.0 { &self.charge } else { &self.discharge }.solve(power_w);
        if let Some(ocv) = self.round_trip_ocv_v {
            sol.open_circuit_voltage_v = ocv;
            sol.loss_w = (ocv - sol.voltage_v) * sol.current_a;
        }
        sol
    }

    /// As [`Pack::max_charge_power_w`] at this state, W.
    #[inline]
    pub fn max_charge_power_w(&self) -> f64 {
        self.charge.charge_capability_w()
    }

    /// As [`Pack::max_discharge_power_w`] at this state, W.
    #[inline]
    pub fn max_discharge_power_w(&self) -> f64 {
        self.discharge.discharge_capability().1
    }
}

/// The limit that stopped a power demand.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BatteryLimit {
    /// `max_discharge_current_a`.
    DischargeCurrent,
    /// `[battery.charge_taper]`: the charge-power limit at this SOC.
    ChargePower,
    /// `max_charge_current_a` (or, far past empty, no positive charging voltage).
    ChargeCurrent,
    /// `min_voltage_v`: more current would pull the terminal voltage below the floor.
    MinVoltage,
    /// The peak of the P(I) curve, `a²/(4b)`: more current would deliver less power.
    MaxPower,
    /// The cells are empty (SOC ≤ 0, or a Shepherd open-circuit voltage ≤ 0).
    Depleted,
    /// The demand was NaN; the pack was left at zero current.
    InvalidDemand,
}

impl BatteryLimit {
    /// A short name for reports.
    pub fn name(self) -> &'static str {
        match self {
            Self::DischargeCurrent => "discharge current",
            Self::ChargeCurrent => "charge current",
            Self::ChargePower => "charge power (SOC taper)",
            Self::MinVoltage => "minimum voltage",
            Self::MaxPower => "maximum power",
            Self::Depleted => "depleted",
            Self::InvalidDemand => "invalid demand",
        }
    }
}

impl Pack {
    /// Validates a `[battery]` table. Errors name the dotted key. `thevenin_1rc`, `thevenin_2rc`
    /// and `supercapacitor` become their quasi-static Rint equivalents (module documentation).
    pub fn from_config(cfg: &BatteryConfig) -> Result<Pack, ParamError> {
        // The model keys (checked by `Store::from_config`), the cell, then the pack keys, in the
        // same order as `dynamic_store`.
        let (cell, peukert) = match Store::from_config(cfg)? {
            Some(store) => {
                let (c, peukert) = store.quasi_static_cell()?;
                (Cell::Rint(c), peukert)
            }
            None if cfg.model == BatteryModel::RoundTripEfficiency => {
                (Cell::RoundTrip(RoundTripCell::from_config(&cfg.cell)?), Peukert::NONE)
            }
            None if cfg.model == BatteryModel::Shepherd => {
                (Cell::Shepherd(ShepherdCell::from_config(&cfg.cell)?), Peukert::from_config(&cfg.cell)?)
            }
            None => {
                (Cell::Rint(RintCell::from_config(&cfg.cell, cfg.model)?), Peukert::from_config(&cfg.cell)?)
            }
        };
        let limits = PackLimits::from_config(cfg)?;
        let (cell_capacity_ah, cell_energy_wh) = match &cell {
            Cell::Rint(c) => (c.capacity_ah, c.nominal_energy_wh()),
            Cell::Shepherd(c) => (c.capacity_ah, c.nominal_energy_wh()),
            Cell::RoundTrip(c) => (c.capacity_ah, c.nominal_energy_wh()),
        };
        let pack = Pack {
            model: cfg.model,
            cell,
            limits,
            peukert,
            cell_capacity_ah,
            nominal_energy_j: cell_energy_wh * limits.cells() * J_PER_WH,
        };
        limits.check_floor(pack.open_circuit_voltage_v(&pack.state_at_soc(limits.soc_max)))?;
        Ok(pack)
    }

    /// The state at the start of a run: `soc`, or `soc_initial` (default `soc_max`) when `None`.
    /// `soc` must lie in `[soc_min, soc_max]`.
    pub fn initial_state(&self, soc: Option<f64>) -> Result<PackState, ParamError> {
        Ok(self.state_at_soc(self.limits.start_soc(soc)?))
    }

    /// The state at any SOC, unchecked (`extracted_ah = (1 − soc)·C`).
    pub fn state_at_soc(&self, soc: f64) -> PackState {
        PackState { soc, extracted_ah: (1.0 - soc) * self.cell_capacity_ah }
    }

    /// The pack at state `s` as a Thevenin source with its limits (for a round-trip store, its
    /// discharge side: [`Self::affine_for`]).
    #[inline]
    fn affine(&self, s: &PackState) -> Affine {
        self.affine_for(s, false)
    }

    /// As [`Self::affine`], for a current of sign `charging`: the round-trip store's terminal
    /// voltage differs by direction (`round_trip.rs`), the other models' does not.
    #[inline]
    fn affine_for(&self, s: &PackState, charging: bool) -> Affine {
        let cell = match &self.cell {
            Cell::Rint(c) => c.thevenin(s.soc),
            Cell::Shepherd(c) => c.thevenin(s.extracted_ah),
            Cell::RoundTrip(c) => c.thevenin(s.soc, charging),
        };
        self.limits.affine(cell, !s.is_depleted(), s.soc)
    }

    /// Pack open-circuit voltage (at zero current), V.
    #[inline]
    pub fn open_circuit_voltage_v(&self, s: &PackState) -> f64 {
        let cell = match &self.cell {
            Cell::Rint(c) => c.open_circuit_voltage_v(s.soc),
            Cell::Shepherd(c) => c.open_circuit_voltage_v(s.extracted_ah),
            Cell::RoundTrip(c) => c.nominal_voltage_v,
        };
        self.limits.pack_voltage_v(cell)
    }

    /// Pack terminal voltage at pack current `current_a` (discharge positive), V, from the cell
    /// equations. No limits are applied.
    #[inline]
    pub fn terminal_voltage_v(&self, s: &PackState, current_a: f64) -> f64 {
        let i_cell = self.limits.cell_current_a(current_a);
        let cell = match &self.cell {
            Cell::Rint(c) => c.terminal_voltage_v(s.soc, i_cell),
            Cell::Shepherd(c) => c.terminal_voltage_v(s.extracted_ah, i_cell),
            Cell::RoundTrip(c) => c.terminal_voltage_v(s.soc, i_cell < 0.0),
        };
        self.limits.pack_voltage_v(cell)
    }

    /// The most terminal power the pack can deliver now, W (≥ 0), honouring the discharge current
    /// limit, the voltage floor and the peak of the P(I) curve.
    pub fn max_discharge_power_w(&self, s: &PackState) -> f64 {
        self.affine(s).discharge_capability().1
    }

    /// As [`Self::max_discharge_power_w`], with the limit that bounds it (the current limit, the
    /// voltage floor, the P(I) peak, or empty cells).
    pub fn discharge_capability(&self, s: &PackState) -> (f64, BatteryLimit) {
        let (_, p, limit) = self.affine(s).discharge_capability();
        (p, limit)
    }

    /// The most terminal power the pack can take in now (magnitude), W (≥ 0), honouring the
    /// charge current limit.
    pub fn max_charge_power_w(&self, s: &PackState) -> f64 {
        self.affine_for(s, true).charge_capability_w()
    }

    /// The `(discharge, charge)` current the pack can carry now, A (both ≥ 0): the discharge
    /// current at [`Self::max_discharge_power_w`] (its current limit, or less at the voltage floor
    /// or the P(I) peak) and the charge current limit (or the taper's).
    pub fn max_currents_a(&self, s: &PackState) -> (f64, f64) {
        (self.affine(s).discharge_capability().0, self.affine_for(s, true).max_charge_current_a)
    }

    /// The pack at state `s` with its Thevenin forms and limits worked out once, for the many
    /// power demands a quasi-static step may try at one state ([`PackAt`]).
    #[inline]
    pub fn at(&self, s: &PackState) -> PackAt {
        let discharge = self.affine_for(s, false);
        match &self.cell {
            // Only the round-trip store's terminal voltage depends on the current's direction.
            Cell::RoundTrip(_) => PackAt {
                discharge,
                charge: self.affine_for(s, true),
                round_trip_ocv_v: Some(self.open_circuit_voltage_v(s)),
            },
            _ => PackAt { discharge, charge: discharge, round_trip_ocv_v: None },
        }
    }

    /// Turns a terminal power demand (discharge positive) into current and voltage, in closed
    /// form. A demand beyond the limits is limited to the nearest feasible power and flagged.
    #[inline]
    pub fn solve_power(&self, s: &PackState, power_w: f64) -> PowerSolution {
        let mut sol = self.affine_for(s, power_w < 0.0).solve(power_w);
        if let Cell::RoundTrip(_) = &self.cell {
            // The affine form's `a` is the terminal voltage; the internal one is V_n.
            sol.open_circuit_voltage_v = self.open_circuit_voltage_v(s);
            sol.loss_w = (sol.open_circuit_voltage_v - sol.voltage_v) * sol.current_a;
        }
        sol
    }

    /// As [`Pack::solve_power`], but finds the current with a bracketed root finder (false
    /// position, `numeric::root`) on `I·V(I) = P` using the cell equations directly. For checking the closed form, and the
    /// path for cell models that are not affine in current.
    pub fn solve_power_iterative(&self, s: &PackState, power_w: f64) -> PowerSolution {
        let af = self.affine_for(s, power_w < 0.0);
        let (lo, hi) = if power_w > 0.0 {
            let (i_max, p_max, limit) = af.discharge_capability();
            if power_w > p_max {
                return self.solution_at(s, i_max, Some(limit));
            }
            (0.0, i_max)
        } else if power_w < 0.0 {
            let p_max = af.charge_capability_w();
            if p_max <= 0.0 || -power_w > p_max {
                return self.solve_power(s, power_w);
            }
            (-af.max_charge_current_a, 0.0)
        } else {
            return af.solve(power_w); // zero or NaN
        };
        match find_root_checked(|i| i * self.terminal_voltage_v(s, i) - power_w, lo, hi) {
            Some(i) => self.solution_at(s, i, None),
            None => af.solve(power_w),
        }
    }

    /// The solution at pack current `i`, from the cell equations.
    fn solution_at(&self, s: &PackState, i: f64, limit: Option<BatteryLimit>) -> PowerSolution {
        let (ocv, v) = (self.open_circuit_voltage_v(s), self.terminal_voltage_v(s, i));
        PowerSolution {
            current_a: i,
            voltage_v: v,
            power_w: v * i,
            open_circuit_voltage_v: ocv,
            loss_w: (ocv - v) * i,
            limit,
        }
    }

    /// The state after `dt_s` seconds at pack current `current_a` (discharge positive): coulomb
    /// counting, with Peukert's law on discharge when configured. Not clamped (see the module
    /// notes); a non-finite current or step leaves the state unchanged.
    #[inline]
    pub fn advance(&self, s: &PackState, current_a: f64, dt_s: f64) -> PackState {
        if !(current_a.is_finite() && dt_s.is_finite()) {
            return *s;
        }
        let i_eff = self.peukert.effective_current_a(self.limits.cell_current_a(current_a));
        let extracted_ah = s.extracted_ah + i_eff * dt_s / C_PER_AH;
        PackState { soc: 1.0 - extracted_ah / self.cell_capacity_ah, extracted_ah }
    }

    /// `dSOC/dt` for a pack current (discharge positive), 1/s — coulomb counting with Peukert on
    /// discharge, as [`Pack::advance`] integrates it; for ODE solvers that integrate SOC themselves.
    #[inline]
    pub fn soc_rate_per_s(&self, current_a: f64) -> f64 {
        -self.peukert.effective_current_a(self.limits.cell_current_a(current_a))
            / (C_PER_AH * self.cell_capacity_ah)
    }

    /// The pack at a fixed state as a Thevenin source `V = a − b·I`: returns `(a, b)` in V and Ω
    /// (both models are affine in current at a fixed state).
    #[inline]
    pub fn thevenin_v_ohm(&self, s: &PackState) -> (f64, f64) {
        let af = self.affine(s);
        (af.ocv_v, af.resistance_ohm)
    }

    /// The cell model as configured (also for the dynamic models, whose Rint equivalent this
    /// pack runs).
    pub fn model(&self) -> BatteryModel {
        self.model
    }

    /// Pack rated capacity, Ah: cell capacity × strings in parallel.
    pub fn capacity_ah(&self) -> f64 {
        self.cell_capacity_ah * f64::from(self.limits.parallel)
    }

    /// Pack rated energy, J: cells × cell capacity × rated voltage, where the rated voltage is
    /// the mean open-circuit voltage over SOC 0…1 for Rint and Thevenin, `E₀` for Shepherd and
    /// `V_rated/2` for the supercapacitor (so cells × `½·C·V_rated²`).
    pub fn nominal_energy_j(&self) -> f64 {
        self.nominal_energy_j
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

    /// Cells in series.
    pub fn series(&self) -> u32 {
        self.limits.series
    }

    /// Strings in parallel.
    pub fn parallel(&self) -> u32 {
        self.limits.parallel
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

    /// Peukert exponent `k` (1: no rate effect).
    pub fn peukert_exponent(&self) -> f64 {
        self.peukert.exponent()
    }
}

/// The dynamic mode's store for a `[battery]` table: `Some` for `thevenin_1rc`, `thevenin_2rc`
/// and `supercapacitor`, validated (model keys, cell, pack keys — the same checks as
/// [`Pack::from_config`]); `None` for `rint` and `shepherd`, which have no states beyond the SOC:
/// the dynamic mode uses the [`Pack`] itself for them (validate it with [`Pack::from_config`];
/// only the model keys are checked here). Errors name the dotted key.
pub fn dynamic_store(cfg: &BatteryConfig) -> Result<Option<DynamicPack>, ParamError> {
    match Store::from_config(cfg)? {
        None => Ok(None),
        Some(store) => DynamicPack::from_parts(PackLimits::from_config(cfg)?, store).map(Some),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn shepherd(series: u32, e0: f64, k: f64) -> Pack {
        Pack::from_config(&BatteryConfig {
            model: BatteryModel::Shepherd,
            cells_in_series: series,
            strings_in_parallel: 1,
            soc_initial: None,
            soc_min: 0.2,
            soc_max: 1.0,
            max_discharge_current_a: 300.0,
            max_charge_current_a: 100.0,
            min_voltage_v: None,
            charge_taper: None,
            cell: CellConfig {
                capacity_ah: Some(44.0),
                resistance_ohm: None,
                e0_v: Some(e0),
                polarization_ohm: Some(k),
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
            },
        })
        .unwrap()
    }

    #[test]
    fn pack_is_send_sync_and_states_are_consistent() {
        fn assert_send_sync<T: Send + Sync + Clone>() {}
        assert_send_sync::<Pack>();
        let p = shepherd(1, 36.0, 0.04);
        let s = p.state_at_soc(0.5);
        assert_eq!(s.extracted_ah, 22.0);
        assert_eq!(p.initial_state(None).unwrap().soc, 1.0);
        assert_eq!(p.initial_state(Some(0.1)).unwrap_err().field(), "battery.soc_initial");
        assert!((p.nominal_energy_j() - 36.0 * 44.0 * 3600.0).abs() < 1e-6);
    }

    #[test]
    fn the_thevenin_form_matches_the_cell_equations() {
        let p = shepherd(3, 12.0, 0.04 / 3.0);
        for soc in [1.0, 0.8, 0.5, 0.1, 0.0005] {
            let s = p.state_at_soc(soc);
            let af = p.affine(&s);
            for i in [-100.0, 0.0, 10.0, 250.0] {
                let v = p.terminal_voltage_v(&s, i);
                assert!(
                    (af.ocv_v - af.resistance_ohm * i - v).abs() < 1e-10 * v.abs().max(1.0),
                    "soc {soc}, i {i}"
                );
            }
        }
    }
}
