//! The summary of a run: the figures an energy study reports, with stable key names (they are the
//! keys of `summary.json`, documented in `docs/summary.md`).

use std::collections::BTreeMap;

use serde::Serialize;

use super::ledger::{Audit, EnergyLedger};
use super::quasi_static::{QuasiStatic, RunStats};
use super::range::RangeEstimate;
use crate::battery::BatteryLimit;
use crate::cycle::DriveCycle;
use crate::params::Number;
use crate::units::J_PER_KWH;

/// The largest audit residual a quasi-static run may end with, as a fraction of the battery's
/// gross internal discharge energy (in practice ~1e-15: the step books every joule).
pub const AUDIT_BOUND_QUASI_STATIC: f64 = 1e-3;
/// The largest audit residual a dynamic run may end with (RK4 at the recommended step gives
/// ≤ 7e-4 on every preset and built-in cycle, `tests/dynamic.rs`).
pub const AUDIT_BOUND_DYNAMIC: f64 = 5e-3;
/// How far past [0, 1] a final SOC may lie by rounding.
pub const SOC_TOLERANCE: f64 = 1e-6;
/// How far below 0 a dynamic run stopped by an empty battery may end: it stops at the end of the
/// first step at SOC ≤ 0, up to one step's charge below (`I·dt/C`: 300 A for 1 ms from a 1 Ah
/// cell is 8e-5).
pub const SOC_TOLERANCE_EMPTY_DYNAMIC: f64 = 1e-3;

/// A finished run whose figures cannot be true: an error, not a result.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ImpossibleResult {
    /// The SOC ended outside [0, 1].
    #[error(
        "the run ended at SOC {} (started at {}), outside [0, 1]: a battery cannot hold that; \
         check the battery keys",
        Number(*soc_final),
        Number(*soc_initial)
    )]
    Soc {
        /// SOC at the start.
        soc_initial: f64,
        /// SOC at the end.
        soc_final: f64,
    },
    /// The energy audit did not close within its bound.
    #[error(
        "the energy audit is off by {} kWh, {} of the battery's energy (bound {} in the {mode} \
         mode): the figures do not add up; check the vehicle's values or take a shorter --dt",
        Number(*residual_kwh),
        Number(*fraction),
        Number(*bound)
    )]
    Audit {
        /// `quasi_static` or `dynamic`.
        mode: &'static str,
        /// The residual, kWh.
        residual_kwh: f64,
        /// The residual over the battery's gross internal discharge energy.
        fraction: f64,
        /// The bound for the mode.
        bound: f64,
    },
}

/// Losses by component, kWh (keys of `losses_kwh`).
pub type Losses = BTreeMap<&'static str, f64>;

/// Summary of one run. Field names are the `summary.json` keys.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    /// `quasi_static` or `dynamic`.
    pub mode: &'static str,
    /// Vehicle name.
    pub vehicle: String,
    /// Cycle name.
    pub cycle: String,
    /// Distance achieved, km.
    pub distance_km: f64,
    /// Distance the cycle asks for, km.
    pub cycle_distance_km: f64,
    /// Duration, s.
    pub duration_s: f64,
    /// Battery-terminal energy delivered, kWh.
    pub battery_discharge_kwh: f64,
    /// Battery-terminal energy recovered by regeneration, kWh.
    pub battery_regen_kwh: f64,
    /// Net battery-terminal energy (discharge − regen), kWh.
    pub battery_net_kwh: f64,
    /// Net battery-terminal energy per achieved km, Wh/km.
    pub battery_net_wh_per_km: f64,
    /// Battery-terminal discharge per km (without regen credit), Wh/km.
    pub battery_discharge_wh_per_km: f64,
    /// Positive tractive work at the wheels, kWh.
    pub wheel_positive_kwh: f64,
    /// Braking work at the wheels, kWh.
    pub wheel_braking_kwh: f64,
    /// Share of the wheel braking energy returned to the battery terminals.
    pub regen_recovery_fraction: f64,
    /// Losses by component, kWh: battery, converter, motor, driveline, friction_brakes,
    /// rolling_resistance, aerodynamic, auxiliary.
    pub losses_kwh: Losses,
    /// Change of kinetic energy (incl. rotating parts), kWh.
    pub kinetic_delta_kwh: f64,
    /// Change of potential energy, kWh.
    pub potential_delta_kwh: f64,
    /// Change of energy stored in windings and battery RC elements, kWh (0 in quasi-static mode).
    pub stored_delta_kwh: f64,
    /// SOC at the start.
    pub soc_initial: f64,
    /// SOC at the end.
    pub soc_final: f64,
    /// Range on this cycle until the SOC floor, km (`null`: not depleted).
    pub range_km: Option<f64>,
    /// Quasi-static mode: laps of the cycle the range estimate drove (`null`: no estimate).
    pub range_laps: Option<usize>,
    /// Quasi-static mode: why the range estimate stopped — `soc_floor`, `battery_empty`,
    /// `battery_cutoff`,
    /// `not_depleting`, `beyond_lap_limit` (`null`: no estimate).
    pub range_stop: Option<&'static str>,
    /// An estimate of the range from this run alone, km: the distance where the SOC reached its
    /// floor if it did, else the distance extrapolated at this run's SOC drop per km,
    /// `d·(SOC_0 − SOC_min)/(SOC_0 − SOC_end)` (`null`: the SOC did not fall).
    pub range_extrapolated_km: Option<f64>,
    /// First time the SOC floor was reached in this run, s.
    pub soc_min_reached_s: Option<f64>,
    /// When the battery was empty and the run stopped, s (`null`: it never was).
    pub battery_empty_at_s: Option<f64>,
    /// When the pack reached its cut-off and the run stopped, s: held at its voltage floor
    /// (`min_voltage_v`) or at its power peak, it could no longer carry the vehicle's standing
    /// load (absent: it never did).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub battery_cutoff_at_s: Option<f64>,
    /// The limit of the cut-off: `min_voltage`, `max_power` or `discharge_current` (absent with
    /// `battery_cutoff_at_s`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub battery_cutoff: Option<&'static str>,
    /// Time off the trace by more than 0.01 m/s, s.
    pub trace_miss_s: f64,
    /// Largest speed shortfall or excess, m/s.
    pub trace_miss_max_mps: f64,
    /// Time at a battery limit, s.
    pub battery_limited_s: f64,
    /// Time at the motor envelope, s.
    pub motor_limited_s: f64,
    /// Peak battery discharge current, A.
    pub peak_discharge_current_a: f64,
    /// Peak battery charge current, A.
    pub peak_charge_current_a: f64,
    /// Peak battery discharge power, kW.
    pub peak_discharge_power_kw: f64,
    /// Peak battery charge power, kW.
    pub peak_charge_power_kw: f64,
    /// Peak motor shaft power, kW.
    pub peak_motor_power_kw: f64,
    /// Peak motor torque, N·m.
    pub peak_motor_torque_nm: f64,
    /// Lowest battery terminal voltage, V.
    pub min_battery_voltage_v: f64,
    /// Energy audit residual, kWh.
    pub audit_residual_kwh: f64,
    /// |audit residual| / gross internal battery discharge energy.
    pub audit_residual_fraction: f64,
    /// Dynamic mode: RMS of achieved − reference speed, m/s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub speed_rms_error_mps: Option<f64>,
    /// Dynamic mode: throttle ↔ brake changes per minute.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pedal_reversals_per_min: Option<f64>,
}

/// What a run hands [`Summary::from_parts`].
#[derive(Debug, Clone, Copy)]
pub struct RunTotals<'a> {
    /// `quasi_static` or `dynamic`.
    pub mode: &'static str,
    /// Vehicle name.
    pub vehicle: &'a str,
    /// The cycle.
    pub cycle: &'a DriveCycle,
    /// Energies.
    pub ledger: &'a EnergyLedger,
    /// The audit.
    pub audit: Audit,
    /// Statistics.
    pub stats: &'a RunStats,
    /// SOC at the start.
    pub soc_initial: f64,
    /// SOC at the end.
    pub soc_final: f64,
    /// The SOC floor.
    pub soc_floor: f64,
    /// Range estimate.
    pub range: Option<RangeEstimate>,
}

impl Summary {
    /// Builds the summary of a finished quasi-static run.
    pub fn new(sim: &QuasiStatic, cycle: &DriveCycle, range: Option<RangeEstimate>) -> Self {
        let s = sim.state();
        Self::from_parts(&RunTotals {
            mode: "quasi_static",
            vehicle: &sim.vehicle().name,
            cycle,
            ledger: &s.ledger,
            audit: s.ledger.audit(sim.kinetic_delta_j(), 0.0),
            stats: &s.stats,
            soc_initial: s.initial_soc,
            soc_final: s.battery.soc,
            soc_floor: sim.vehicle().battery.soc_min(),
            range,
        })
    }

    /// Whether the figures can be true: the SOC ended in [0, 1] (within [`SOC_TOLERANCE`]) and
    /// the audit closed within its mode's bound ([`AUDIT_BOUND_QUASI_STATIC`],
    /// [`AUDIT_BOUND_DYNAMIC`]). A NaN fails both.
    pub fn check(&self) -> Result<(), ImpossibleResult> {
        let below = if self.mode == "dynamic" && self.battery_empty_at_s.is_some() {
            SOC_TOLERANCE_EMPTY_DYNAMIC
        } else {
            SOC_TOLERANCE
        };
        let soc_ok = (-below..=1.0 + SOC_TOLERANCE).contains(&self.soc_final);
        if !soc_ok {
            return Err(ImpossibleResult::Soc { soc_initial: self.soc_initial, soc_final: self.soc_final });
        }
        let bound = if self.mode == "dynamic" { AUDIT_BOUND_DYNAMIC } else { AUDIT_BOUND_QUASI_STATIC };
        let closed = self.audit_residual_fraction.abs() <= bound;
        if !closed {
            return Err(ImpossibleResult::Audit {
                mode: self.mode,
                residual_kwh: self.audit_residual_kwh,
                fraction: self.audit_residual_fraction,
                bound,
            });
        }
        Ok(())
    }

    /// Builds a summary from a run's totals (either mode).
    pub fn from_parts(r: &RunTotals<'_>) -> Self {
        let l = r.ledger;
        let st = r.stats;
        let audit = r.audit;
        let kwh = |j: f64| j / J_PER_KWH;
        let km = st.distance_m / 1000.0;
        let net = l.battery_discharge_j - l.battery_regen_j;
        let per_km = |j: f64| if km > 0.0 { j / 3600.0 / km } else { 0.0 };
        let losses: Losses = [
            ("battery", l.battery_loss_j),
            ("converter", l.converter_loss_j),
            ("motor", l.motor_loss_j),
            ("driveline", l.driveline_loss_j),
            ("friction_brakes", l.friction_brake_j),
            ("rolling_resistance", l.rolling_j),
            ("aerodynamic", l.aero_j),
            ("auxiliary", l.auxiliary_j),
        ]
        .into_iter()
        .map(|(k, v)| (k, kwh(v)))
        .collect();
        Self {
            mode: r.mode,
            vehicle: r.vehicle.to_owned(),
            cycle: r.cycle.name().to_owned(),
            distance_km: km,
            cycle_distance_km: r.cycle.stats().distance_m / 1000.0,
            duration_s: st.duration_s,
            battery_discharge_kwh: kwh(l.battery_discharge_j),
            battery_regen_kwh: kwh(l.battery_regen_j),
            battery_net_kwh: kwh(net),
            battery_net_wh_per_km: per_km(net),
            battery_discharge_wh_per_km: per_km(l.battery_discharge_j),
            wheel_positive_kwh: kwh(l.wheel_positive_j),
            wheel_braking_kwh: kwh(l.wheel_braking_j),
            regen_recovery_fraction: if l.wheel_braking_j > 0.0 {
                l.battery_regen_j / l.wheel_braking_j
            } else {
                0.0
            },
            losses_kwh: losses,
            kinetic_delta_kwh: kwh(audit.kinetic_delta_j),
            potential_delta_kwh: kwh(audit.potential_delta_j),
            stored_delta_kwh: kwh(audit.stored_delta_j),
            soc_initial: r.soc_initial,
            soc_final: r.soc_final,
            range_km: r.range.and_then(|r| r.range_m).map(|m| m / 1000.0),
            range_laps: r.range.map(|r| r.repetitions),
            range_stop: r.range.map(|r| r.stop.as_str()),
            range_extrapolated_km: match st.soc_min_reached_distance_m {
                Some(d) => Some(d / 1000.0),
                None if r.soc_initial > r.soc_final => {
                    Some(km * (r.soc_initial - r.soc_floor) / (r.soc_initial - r.soc_final))
                }
                None => None,
            },
            soc_min_reached_s: st.soc_min_reached_s,
            battery_empty_at_s: st.battery_empty_at_s,
            battery_cutoff_at_s: st.battery_cutoff_at_s,
            battery_cutoff: st.battery_cutoff.map(|l| match l {
                BatteryLimit::MinVoltage => "min_voltage",
                BatteryLimit::MaxPower => "max_power",
                BatteryLimit::DischargeCurrent => "discharge_current",
                _ => "other",
            }),
            trace_miss_s: st.trace_miss_s,
            trace_miss_max_mps: st.trace_miss_max_mps,
            battery_limited_s: st.battery_limited_s,
            motor_limited_s: st.motor_limited_s,
            peak_discharge_current_a: st.peak_discharge_current_a,
            peak_charge_current_a: st.peak_charge_current_a,
            peak_discharge_power_kw: st.peak_discharge_power_w / 1000.0,
            peak_charge_power_kw: st.peak_charge_power_w / 1000.0,
            peak_motor_power_kw: st.peak_motor_power_w / 1000.0,
            peak_motor_torque_nm: st.peak_motor_torque_nm,
            min_battery_voltage_v: if st.min_voltage_v.is_finite() { st.min_voltage_v } else { 0.0 },
            audit_residual_kwh: kwh(audit.residual_j),
            audit_residual_fraction: audit.residual_fraction,
            speed_rms_error_mps: None,
            pedal_reversals_per_min: None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn udds_muev() -> Summary {
        let v = crate::vehicle::Vehicle::load("muev").unwrap();
        let c = DriveCycle::load("udds").unwrap();
        crate::sim::run_quasi_static(&v, &c, &crate::sim::RunOptions::default()).unwrap().summary
    }

    #[test]
    fn a_true_run_passes_and_impossible_figures_are_errors() {
        let s = udds_muev();
        s.check().unwrap();
        // The figures: a 1e-9 Ah pack ended at SOC −2.1e7; a 1e300 kg car's audit was off
        // by 1e294.
        let soc = Summary { soc_final: -2.1e7, ..s.clone() };
        assert_eq!(
            soc.check().unwrap_err().to_string(),
            "the run ended at SOC -21000000 (started at 1), outside [0, 1]: a battery cannot hold that; \
             check the battery keys"
        );
        let audit = Summary { audit_residual_kwh: 1e294, audit_residual_fraction: 2e-3, ..s.clone() };
        assert!(matches!(audit.check(), Err(ImpossibleResult::Audit { bound, .. }) if bound == 1e-3));
        let dynamic = Summary { mode: "dynamic", audit_residual_fraction: 2e-3, ..s.clone() };
        dynamic.check().unwrap();
        let nan = Summary { audit_residual_fraction: f64::NAN, ..s };
        assert!(nan.check().is_err());
    }
}
