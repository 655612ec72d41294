//! The road-load emulation controller (002 §3.5, Figures 13–14): each control step, from the
//! measured roller surface speed `v` and the estimated acceleration `a`, the force the rig must
//! apply at the roller, the load motor's torque, its current reference and the PWM command.
//!
//! The force the load motor must resist with, positive against the vehicle's forward motion:
//!
//! `F_m = k_r·F_R(v, θ) + F_D(v) + F_G(θ) + (m_e − m_rig)·a − T_f(v/r_eq)/r_eq`
//!
//! - `k_r = (n − k)/n`: the wheels not on the rollers; the contact itself gives the rolling
//!   resistance of the `k` wheels that stand on them (002 §3.5);
//! - `F_R, F_D, F_G`: the vehicle's road load (002 eq. 1–4, [`crate::vehicle::RoadLoad`]);
//! - `m_e`: the emulated equivalent mass (002 eq. 7–8, or as the user sets it, 002 §5.2's 100 kg);
//!   `m_rig = J_all/r_eq²`: the rig's own rotating mass, which the wheel accelerates anyway
//!   (dynamic-force compensation without a flywheel, 002 §3.1.2);
//! - `T_f`: the rig's friction (002 eq. 14, Table 2), which already resists the wheel, so the
//!   motor resists that much less (002 Figure 14).
//!
//! Motor torque `T_m = −F_m·r_eq` and current `i = T_m/K_T` are motoring-positive: positive
//! current drives the roller forward and helps the wheel, as in 002 §4.3 ("the positive current
//! reference … has similar impact as a downhill road"); a resisting load is a negative current.
//! The reference is clamped at the driver's limit; a clamped step is flagged with its time and the
//! current and force that were cut off. PWM duty follows the driver's two-point map (002 Table 1:
//! 10 % ↔ −15 A, 90 % ↔ +15 A).
//!
//! Assumptions: no slip at the contact; the vehicle's own driven wheel and driveline turn on the
//! rig as on the road, and `m_e` is what the user asks to emulate (002 uses `δ·m` whole).

use super::config::{LinearMap, Rig};
use crate::machines::dc::Friction;
use crate::params::{self, ParamError};
use crate::vehicle::RoadLoad;

/// What the controller reads at one control step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EmulationInputs {
    /// Time, s (for the saturation flag).
    pub time_s: f64,
    /// Measured roller surface speed, m/s.
    pub speed_mps: f64,
    /// Estimated acceleration, m/s².
    pub acceleration_mps2: f64,
    /// Road grade, rad, positive uphill.
    pub grade_rad: f64,
}

/// The force the load motor must resist with, by cause, N (positive against forward motion).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ForceSplit {
    /// Rolling resistance of the wheels not on the rollers.
    pub rolling_n: f64,
    /// Aerodynamic drag.
    pub aero_n: f64,
    /// Grade force.
    pub grade_n: f64,
    /// Vehicle inertia, `m_e·a`.
    pub inertia_n: f64,
    /// The rig's own inertia, `−m_rig·a` (the wheel accelerates it anyway).
    pub rig_inertia_n: f64,
    /// The rig's friction, `−T_f/r_eq` (it already resists the wheel).
    pub rig_friction_n: f64,
}

impl ForceSplit {
    /// `F_m`, the sum.
    pub fn total_n(&self) -> f64 {
        self.rolling_n
            + self.aero_n
            + self.grade_n
            + self.inertia_n
            + self.rig_inertia_n
            + self.rig_friction_n
    }
}

/// A control step that hit the driver's limit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Saturation {
    /// When, s.
    pub time_s: f64,
    /// The current asked for, A (signed).
    pub demand_a: f64,
    /// How far beyond the limit, A (> 0).
    pub excess_a: f64,
    /// The force not applied, N (> 0).
    pub force_shortfall_n: f64,
}

/// The controller's output at one step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RigCommand {
    /// The force by cause.
    pub forces: ForceSplit,
    /// `F_m`, N, resisting positive.
    pub motor_force_n: f64,
    /// The motor torque for `F_m`, N·m, motoring positive (before the limit).
    pub motor_torque_nm: f64,
    /// The current for `F_m`, A, motoring positive (before the limit).
    pub current_demand_a: f64,
    /// The current reference sent, clamped to ± the driver limit, A.
    pub current_ref_a: f64,
    /// The force the clamped reference gives, N, resisting positive.
    pub applied_force_n: f64,
    /// PWM duty for the reference, 0–1.
    pub pwm_duty: f64,
    /// Set when the limit clamped the reference.
    pub saturation: Option<Saturation>,
}

/// The emulation controller: immutable parameters; [`Self::command`] is a pure function.
#[derive(Debug, Clone, Copy)]
pub struct Emulation {
    road_load: RoadLoad,
    rolling_fraction: f64,
    emulated_mass_kg: f64,
    rig_mass_kg: f64,
    equivalent_radius_m: f64,
    torque_constant_nm_per_a: f64,
    friction: Friction,
    current_limit_a: f64,
    pwm: LinearMap,
}

impl Emulation {
    /// The controller of `rig` emulating a vehicle of road load `road_load` and equivalent mass
    /// `emulated_mass_kg` (> 0, ≤ 1e5; the key `mass` in errors).
    pub fn new(rig: &Rig, road_load: RoadLoad, emulated_mass_kg: f64) -> Result<Self, ParamError> {
        let emulated_mass_kg = params::within("mass", emulated_mass_kg, 1e-3, 1e5)?;
        Ok(Self {
            road_load,
            rolling_fraction: rig.emulated_rolling_fraction(),
            emulated_mass_kg,
            rig_mass_kg: rig.equivalent_mass_kg(),
            equivalent_radius_m: rig.equivalent_radius_m(),
            torque_constant_nm_per_a: rig.torque_constant_nm_per_a(),
            friction: *rig.friction(),
            current_limit_a: rig.driver.current_limit_a,
            pwm: rig.driver.pwm,
        })
    }

    /// The emulated equivalent mass `m_e`, kg.
    pub fn emulated_mass_kg(&self) -> f64 {
        self.emulated_mass_kg
    }

    /// The force by cause at measured speed `v` (m/s) and acceleration `a` (m/s²) on grade θ.
    pub fn forces(&self, speed_mps: f64, acceleration_mps2: f64, grade_rad: f64) -> ForceSplit {
        let road = self.road_load.forces(speed_mps, grade_rad);
        let motor_speed = speed_mps / self.equivalent_radius_m;
        ForceSplit {
            rolling_n: self.rolling_fraction * road.rolling_n,
            aero_n: road.aero_n,
            grade_n: road.grade_n,
            inertia_n: self.emulated_mass_kg * acceleration_mps2,
            rig_inertia_n: -self.rig_mass_kg * acceleration_mps2,
            rig_friction_n: -self.friction.torque_nm(motor_speed) / self.equivalent_radius_m,
        }
    }

    /// One control step.
    pub fn command(&self, u: &EmulationInputs) -> RigCommand {
        let forces = self.forces(u.speed_mps, u.acceleration_mps2, u.grade_rad);
        let motor_force_n = forces.total_n();
        let motor_torque_nm = -motor_force_n * self.equivalent_radius_m;
        let current_demand_a = motor_torque_nm / self.torque_constant_nm_per_a;
        let limit = self.current_limit_a;
        let current_ref_a = current_demand_a.clamp(-limit, limit);
        let newton_per_amp = self.torque_constant_nm_per_a / self.equivalent_radius_m;
        let saturation = (current_demand_a.abs() > limit).then(|| {
            let excess_a = current_demand_a.abs() - limit;
            Saturation {
                time_s: u.time_s,
                demand_a: current_demand_a,
                excess_a,
                force_shortfall_n: excess_a * newton_per_amp,
            }
        });
        RigCommand {
            forces,
            motor_force_n,
            motor_torque_nm,
            current_demand_a,
            current_ref_a,
            applied_force_n: -current_ref_a * newton_per_amp,
            pwm_duty: self.pwm.signal_for(current_ref_a),
            saturation,
        }
    }
}
