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

/// A measured steady-state point: speed ω (rad/s, ≥ 0), shaft torque T (N·m, negative
/// generating) and the electrical input power P_e (W, negative when power is returned).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SteadyPoint {
    /// ω, rad/s.
    pub speed_radps: f64,
    /// T, N·m.
    pub torque_nm: f64,
    /// P_e, W.
    pub electrical_power_w: f64,
}

/// The efficiency-map `[motor]` from measured steady points on a complete speed × torque grid
/// (motoring `T ≥ 0`; a second complete grid of `T < 0` points gives the generating map, else
/// the motoring map is mirrored), with the envelope `envelope_of` gives (the vehicle's machine).
/// Efficiencies as [`efficiency_map_of`]'s, floored at [`ETA_FLOOR`] where the mechanical power
/// is zero or smaller than the losses; a point whose efficiency would exceed 1 is an error
/// naming it (`points[k]`).
pub fn efficiency_map_from_points(
    points: &[SteadyPoint],
    envelope_of: &Machine,
) -> Result<EfficiencyMapConfig, ParamError> {
    let grid = |generating: bool| -> Result<Option<MapConfig>, ParamError> {
        let chosen: Vec<(usize, &SteadyPoint)> =
            points.iter().enumerate().filter(|(_, p)| (p.torque_nm < 0.0) == generating).collect();
        if chosen.is_empty() {
            return Ok(None);
        }
        let mut speeds: Vec<f64> = chosen.iter().map(|(_, p)| p.speed_radps).collect();
        let mut torques: Vec<f64> = chosen.iter().map(|(_, p)| p.torque_nm.abs()).collect();
        for v in [&mut speeds, &mut torques] {
            v.sort_by(f64::total_cmp);
            v.dedup();
        }
        let mut eff = vec![vec![f64::NAN; torques.len()]; speeds.len()];
        for (k, p) in chosen {
            let field = format!("points[{k}]");
            params::non_negative(&format!("{field}.speed_radps"), p.speed_radps)?;
            let p_m = p.torque_nm * p.speed_radps;
            let eta = if p_m == 0.0 {
                ETA_FLOOR
            } else if generating {
                -p.electrical_power_w / -p_m
            } else {
                p_m / p.electrical_power_w
            };
            if eta > 1.0 + 1e-9 {
                return Err(ParamError::OutOfRange {
                    field: format!("{field}.electrical_power_w"),
                    value: p.electrical_power_w,
                    allowed: format!(
                        "a power that keeps the efficiency ≤ 1 at {:.1} rad/s, {:.3} N·m (mechanical {p_m:.1} W)",
                        p.speed_radps, p.torque_nm
                    ),
                });
            }
            let i = speeds.partition_point(|x| *x < p.speed_radps);
            let j = torques.partition_point(|x| *x < p.torque_nm.abs());
            if !eff[i][j].is_nan() {
                return Err(ParamError::invalid(field, "a second point at the same speed and torque"));
            }
            eff[i][j] = if eta.is_finite() { eta.clamp(ETA_FLOOR, 1.0) } else { ETA_FLOOR };
        }
        if eff.iter().flatten().any(|e| e.is_nan()) {
            return Err(ParamError::invalid(
                "points",
                format!(
                    "the {} points do not fill a grid of {} speeds × {} torques: every speed needs every torque",
                    if generating { "generating (T < 0)" } else { "motoring (T ≥ 0)" },
                    speeds.len(),
                    torques.len()
                ),
            ));
        }
        if speeds.len() < 2 || torques.len() < 2 {
            return Err(ParamError::invalid("points", "a map needs at least 2 speeds and 2 torques"));
        }
        Ok(Some(MapConfig {
            speed_rpm: Some(speeds.iter().map(|w| radps_to_rpm(*w)).collect()),
            torque_nm: Some(torques),
            efficiency: Some(eff),
            file: None,
        }))
    };
    let map = grid(false)?.ok_or_else(|| ParamError::invalid("points", "no motoring point (T ≥ 0)"))?;
    let regen_map = grid(true)?;
    let e = envelope_of.envelope;
    Ok(EfficiencyMapConfig {
        max_torque_nm: e.max_torque_nm,
        max_power_w: e.max_power_w,
        max_speed_rpm: radps_to_rpm(e.max_speed_radps),
        rotor_inertia_kgm2: envelope_of.rotor_inertia_kgm2,
        regen_max_torque_nm: Some(e.regen_max_torque_nm),
        regen_max_power_w: Some(e.regen_max_power_w),
        map,
        regen_map,
    })
}

/// `motor` as a vehicle file's `[motor]` section (TOML text, with `[motor.map]` and
/// `[motor.regen_map]` sub-tables).
pub fn motor_section_toml(motor: &super::MotorConfig) -> Result<String, String> {
    #[derive(serde::Serialize)]
    struct Section<'a> {
        motor: &'a super::MotorConfig,
    }
    toml::to_string(&Section { motor }).map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn point(w: f64, t: f64, eta: f64) -> SteadyPoint {
        // Motoring: P_e = T·ω/η; generating: P_e = T·ω·η (T < 0, power returned).
        let p_m = t * w;
        SteadyPoint {
            speed_radps: w,
            torque_nm: t,
            electrical_power_w: if t >= 0.0 { p_m / eta } else { p_m * eta },
        }
    }

    #[test]
    fn measured_points_give_their_own_efficiencies() {
        let parcar = crate::vehicle::Vehicle::load("parcar").unwrap();
        let mut pts =
            vec![point(10.0, 1.0, 0.8), point(20.0, 1.0, 0.8), point(10.0, 2.0, 0.5), point(20.0, 2.0, 0.9)];
        pts.extend([
            point(10.0, -1.0, 0.7),
            point(20.0, -1.0, 0.7),
            point(10.0, -2.0, 0.6),
            point(20.0, -2.0, 0.6),
        ]);
        let m = efficiency_map_from_points(&pts, &parcar.machine).unwrap();
        let eff = m.map.efficiency.unwrap();
        let close = |a: f64, b: f64| (a - b).abs() < 1e-12;
        assert!(close(eff[0][0], 0.8) && close(eff[0][1], 0.5) && close(eff[1][1], 0.9), "{eff:?}");
        let regen = m.regen_map.unwrap().efficiency.unwrap();
        assert!(close(regen[0][0], 0.7) && close(regen[1][1], 0.6), "{regen:?}");
        assert_eq!(m.map.torque_nm.unwrap(), vec![1.0, 2.0]);
        // An efficiency above 1 names its point; a hole in the grid is refused.
        let mut bad = pts.clone();
        bad[3].electrical_power_w = 30.0;
        let e = efficiency_map_from_points(&bad, &parcar.machine).unwrap_err();
        assert_eq!(e.field(), "points[3].electrical_power_w");
        let e = efficiency_map_from_points(&pts[..3], &parcar.machine).unwrap_err();
        assert!(e.to_string().contains("do not fill a grid"), "{e}");
    }
}
