//! The bench's measurements scaled back up to the vehicle's battery (004 §6, Figs. 14, 15, 17).
//!
//! ```text
//! η̃(ω̃, τ̃) = τ̃·ω̃ / P̃_dc(ω̃, τ̃ + τ̃_f(ω̃))        the bench map: shaft torque after the bench friction
//!                                                 over the inverter's DC power, τ̃ ≥ 0 (004 Fig. 15's source)
//! η(ω, τ)  = min(η̃(k_ω·ω, k_τ·|τ|) + 0.15, η_cap)   004 §6: "adding a 15 % constant offset" (Fig. 15)
//! P_batt   = τ·ω / (η·η_c)      τ·ω ≥ 0            η_c = 0.95, 004 §6 "a constant 95 % converter efficiency"
//! P_batt   = τ·ω · η·η_c        τ·ω < 0            (the same map both ways: 004 Fig. 15 shows one quadrant)
//! E_batt   = ∫ P_batt dt,  Wh/km = E_batt / distance   (004 Fig. 17: 168 Wh/km on the NEDC)
//! ```
//!
//! `τ`, `ω` are the vehicle-scale torque and speed from the bench ([`super::bench_slave`]:
//! `τ̃_fb/k_τ`, `ω̃/k_ω`). The bench map is tabulated once on a grid over the bench's envelope from
//! the motor under test's steady state (its quasi-static drive at the bus voltage, the same losses
//! the dynamic drive books), with the bench friction at each speed; it is 0 at standstill and at
//! zero torque, where the bench's DC power is only losses. A map value beyond `η_cap` (0.99) is
//! held there and counted ([`UpscaleEnergy::capped_samples`]): the offset is 004's and has no
//! physical bound.

use crate::drive::Drive;
use crate::params::{self, ParamError};
use crate::table::Table2;

use super::friction::BenchFriction;

/// 004 §6: the EV motor's efficiency is the bench's plus this.
pub const EFFICIENCY_OFFSET: f64 = 0.15;
/// 004 §6: the EV's converter.
pub const CONVERTER_EFFICIENCY: f64 = 0.95;
/// The most the offset map may reach.
pub const EFFICIENCY_CAP: f64 = 0.99;

/// Grid of the bench map: speeds and torques.
const SPEED_POINTS: usize = 61;
const TORQUE_POINTS: usize = 41;

/// The map and the factors.
#[derive(Debug, Clone)]
pub struct Upscaler {
    bench_map: Table2,
    torque_scale: f64,
    speed_scale: f64,
}

impl Upscaler {
    /// The bench map of the motor under test `drive` (a PMSM drive) on a bus `bus_v` with the
    /// bench friction, over `[0, max_speed] × [0, max_torque]` (the bench's rating without
    /// friction), and the scale factors `k_τ`, `k_ω`.
    pub fn new(
        drive: &Drive,
        friction: &BenchFriction,
        bus_v: f64,
        max_torque_nm: f64,
        max_speed_radps: f64,
        torque_scale: f64,
        speed_scale: f64,
    ) -> Result<Self, ParamError> {
        let Drive::Pmsm { q, converter, .. } = drive else {
            return Err(ParamError::invalid("motor.model", "the upscaling's bench map needs a PMSM drive"));
        };
        let t_max = params::positive("motor_rating.max_torque_nm", max_torque_nm)?;
        let w_max = params::positive("motor_rating.max_speed_radps", max_speed_radps)?;
        let xs: Vec<f64> = (0..SPEED_POINTS).map(|i| w_max * i as f64 / (SPEED_POINTS - 1) as f64).collect();
        let ys: Vec<f64> =
            (0..TORQUE_POINTS).map(|j| t_max * j as f64 / (TORQUE_POINTS - 1) as f64).collect();
        let z = xs
            .iter()
            .map(|&w| {
                ys.iter()
                    .map(|&t| {
                        if w <= 0.0 || t <= 0.0 {
                            return 0.0;
                        }
                        // Beyond the machine's reach at this speed: the envelope's edge.
                        let t_shaft = t + friction.total_torque_nm(w);
                        let t_reach = t_shaft.min(q.max_motoring_torque_nm(w));
                        match q.electrical_power_at_w(w, t_reach, bus_v) {
                            Some(p) if p > 0.0 => {
                                let net = (t_reach - friction.total_torque_nm(w)).max(0.0);
                                (net * w / converter.dc_power_w(p)).clamp(0.0, 1.0)
                            }
                            _ => 0.0,
                        }
                    })
                    .collect()
            })
            .collect();
        Ok(Self {
            bench_map: Table2::new("bench_map", xs, ys, z)?,
            torque_scale: params::positive("torque_scale", torque_scale)?,
            speed_scale: params::positive("speed_scale", speed_scale)?,
        })
    }

    /// The bench map η̃ at bench speed ω̃ (rad/s) and shaft torque |τ̃| (N·m).
    pub fn bench_efficiency(&self, speed_radps: f64, torque_nm: f64) -> f64 {
        self.bench_map.eval(speed_radps.abs(), torque_nm.abs())
    }

    /// The EV motor's efficiency at vehicle-scale speed and torque, and whether it was capped.
    pub fn vehicle_efficiency(&self, speed_radps: f64, torque_nm: f64) -> (f64, bool) {
        let e = self.bench_efficiency(self.speed_scale * speed_radps, self.torque_scale * torque_nm)
            + EFFICIENCY_OFFSET;
        if e > EFFICIENCY_CAP { (EFFICIENCY_CAP, true) } else { (e, false) }
    }

    /// The battery power for vehicle-scale torque (N·m) and motor speed (rad/s), W, and whether
    /// the map was capped.
    pub fn battery_power_w(&self, torque_nm: f64, speed_radps: f64) -> (f64, bool) {
        let p = torque_nm * speed_radps;
        let (eta, capped) = self.vehicle_efficiency(speed_radps, torque_nm);
        let eta = eta * CONVERTER_EFFICIENCY;
        (if p >= 0.0 { p / eta } else { p * eta }, capped)
    }

    /// The bench map (speed rad/s × torque N·m → efficiency).
    pub fn bench_map(&self) -> &Table2 {
        &self.bench_map
    }
}

/// The upscaled energies integrated along a run, J.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct UpscaleEnergy {
    /// `∫ P_batt dt` (net).
    pub battery_j: f64,
    /// `∫ max(P_batt, 0) dt`.
    pub discharge_j: f64,
    /// `∫ max(−P_batt, 0) dt`.
    pub regen_j: f64,
    /// `∫ τ·ω dt` at the EV motor's shaft (004 Fig. 14, "EV motor shaft").
    pub shaft_j: f64,
    /// Samples where the map was capped at [`EFFICIENCY_CAP`].
    pub capped_samples: u64,
}

impl UpscaleEnergy {
    /// Adds a sample of vehicle-scale torque and speed held over `dt_s`.
    pub fn add(&mut self, up: &Upscaler, torque_nm: f64, speed_radps: f64, dt_s: f64) {
        let (p, capped) = up.battery_power_w(torque_nm, speed_radps);
        self.battery_j += p * dt_s;
        self.discharge_j += p.max(0.0) * dt_s;
        self.regen_j += (-p).max(0.0) * dt_s;
        self.shaft_j += torque_nm * speed_radps * dt_s;
        self.capped_samples += u64::from(capped);
    }
}
