//! A physical machine under its controller, tabulated into the efficiency-map `[motor]` section
//! the quasi-static mode reads ([`super::map`]): the step 001 takes when it sets its causal DC
//! model beside an efficiency-map model (001 §IV, 0.75 % SOC apart after one lap).
//!
//! On a grid of `n_ω` speeds over `[0, ω_max]` and `n_T` torques over `[0, T_peak]` (the
//! machine's own envelope peaks), from the machine's steady state under the controller's limits
//! (`Machine::electrical_power_w`, the same equations the physical model runs in both modes):
//!
//! ```text
//! motoring    η(ω, T) = T·ω / P_e(ω, T)          (P_e > 0)
//! generating  η_g(ω, T) = P_e(ω, −T) / (−T·ω)    (P_e < 0: power returned)
//! ```
//!
//! Where the machine's standing losses exceed the mechanical power — at `ω = 0`, at `T = 0`, and
//! a small braking torque that does not cover the field and friction losses (the machine still
//! draws power) — the map cannot say so: it has no loss without mechanical power and `η ∈ (0, 1]`.
//! There the efficiency is floored at [`ETA_FLOOR`], so the map's bilinear interpolation falls
//! towards zero as the physical efficiency does; the standing loss itself (a DC machine's field
//! copper loss at standstill) is what the map model leaves out, and the reason the two models
//! differ on a cycle with stops. The map's envelope is the physical one's peaks
//! (`max_torque_nm`, `max_power_w`, the top speed, the regenerative pair): a torque limit, then a
//! power limit — a simplification of the tabulated physical envelope.

use super::map::MapConfig;
use super::{EfficiencyMapConfig, Machine};
use crate::params::{self, ParamError};
use crate::units::radps_to_rpm;

/// The lowest efficiency a map cell takes, where the machine's losses exceed the mechanical
/// power (see the module header).
pub const ETA_FLOOR: f64 = 0.01;

/// The grid a machine is tabulated on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MapGrid {
    /// Speed points over `[0, ω_max]`, ≥ 3.
    pub speeds: usize,
    /// Torque points over `[0, T_peak]`, ≥ 3.
    pub torques: usize,
}

impl Default for MapGrid {
    fn default() -> Self {
        Self { speeds: 41, torques: 41 }
    }
}

/// The efficiency-map `[motor]` of a physical `machine` (see the module header). An error when
/// the machine is already an efficiency model, or for a grid with fewer than 3 points a side.
pub fn efficiency_map_of(machine: &Machine, grid: MapGrid) -> Result<EfficiencyMapConfig, ParamError> {
    use super::LossModel;
    if !matches!(machine.losses, LossModel::Dc(_) | LossModel::Pmsm(_)) {
        return Err(ParamError::invalid(
            "motor.model",
            "an efficiency map is tabulated from a physical machine (a DC machine or a PMSM with its [motor_controller]); this one is already an efficiency model",
        ));
    }
    params::within("--speeds", grid.speeds as f64, 3.0, 1000.0)?;
    params::within("--torques", grid.torques as f64, 3.0, 1000.0)?;
    let e = machine.envelope;
    let w_max = e.max_speed_radps;
    let t_max = e.max_torque_nm.max(e.regen_max_torque_nm);
    let speeds: Vec<f64> = (0..grid.speeds).map(|k| w_max * k as f64 / (grid.speeds - 1) as f64).collect();
    let torques: Vec<f64> = (0..grid.torques).map(|k| t_max * k as f64 / (grid.torques - 1) as f64).collect();
    let cell = |eta: f64| if eta.is_finite() { eta.clamp(ETA_FLOOR, 1.0) } else { ETA_FLOOR };
    let motoring: Vec<Vec<f64>> = speeds
        .iter()
        .map(|&w| {
            torques
                .iter()
                .map(|&t| {
                    let p_m = t * w;
                    if p_m <= 0.0 { ETA_FLOOR } else { cell(p_m / machine.electrical_power_w(w, t)) }
                })
                .collect()
        })
        .collect();
    let generating: Vec<Vec<f64>> = speeds
        .iter()
        .map(|&w| {
            torques
                .iter()
                .map(|&t| {
                    let p_m = t * w;
                    if p_m <= 0.0 { ETA_FLOOR } else { cell(-machine.electrical_power_w(w, -t) / p_m) }
                })
                .collect()
        })
        .collect();
    let speed_rpm: Vec<f64> = speeds.iter().map(|w| radps_to_rpm(*w)).collect();
    let map = |eff: Vec<Vec<f64>>| MapConfig {
        speed_rpm: Some(speed_rpm.clone()),
        torque_nm: Some(torques.clone()),
        efficiency: Some(eff),
        file: None,
    };
    Ok(EfficiencyMapConfig {
        max_torque_nm: e.max_torque_nm,
        max_power_w: e.max_power_w,
        max_speed_rpm: radps_to_rpm(w_max),
        rotor_inertia_kgm2: machine.rotor_inertia_kgm2,
        regen_max_torque_nm: Some(e.regen_max_torque_nm),
        regen_max_power_w: Some(e.regen_max_power_w),
        map: map(motoring),
        regen_map: Some(map(generating)),
    })
}
