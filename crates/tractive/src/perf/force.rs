//! The most tractive force the powertrain gives at the wheels at a steady speed `v` on a grade
//! θ — the one envelope top speed, gradeability and the acceleration check share.
//!
//! ```text
//! ω_m = N·v/r_w                                        motor speed (000 eq. 12, N the gear ratio)
//! T_env = T_max(ω_m)                                   the machine's envelope (0 above its top speed)
//! P_batt(T) = P_dc(P_e(ω_m, T)) + P_aux ≤ P_batt,max  the battery's discharge capability (current
//!                                                      limit, voltage floor, P(I) peak) at its state
//! T = min(T_env, T_b) with P_batt(T_b) = P_batt,max    (root of a monotone function, numeric::root)
//! F_max = T·N·η_mot/r_w                                 (000 eq. 13; 004 eq. 3 with η)
//! F_max ≤ F_adh = μ·share·m·g·cos θ                     ([adhesion], when modelled)
//! ```
//!
//! These are exactly the tests the quasi-static step makes (`sim/step.rs`, items 3–5): a demand
//! at or below `F_max` is delivered unflagged, one above it is short, so a figure here and a
//! simulated one agree.

use crate::battery::PackState;
use crate::numeric::root::find_root;
use crate::sim::Limits;
use crate::vehicle::Vehicle;

/// The tractive-force limit at one operating point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TractionLimit {
    /// The most wheel force, N (≥ 0).
    pub force_n: f64,
    /// What bounds it: `MOTOR_TORQUE` (the envelope), `MOTOR_SPEED`, `BATTERY`, `ADHESION`.
    pub limits: Limits,
}

/// The most wheel force at speed `v` (m/s, ≥ 0) on grade `grade_rad`, with the battery at
/// `battery` and auxiliaries drawing `p_aux_w`.
pub fn max_wheel_force(
    veh: &Vehicle,
    battery: &PackState,
    p_aux_w: f64,
    speed_mps: f64,
    grade_rad: f64,
) -> TractionLimit {
    let n = veh.driveline.gear_ratio;
    let r = veh.body.wheel_radius_m;
    let w_m = n * speed_mps.max(0.0) / r;
    let machine = &veh.machine;
    if w_m > machine.max_speed_radps() * (1.0 + 1e-12) {
        return TractionLimit { force_n: 0.0, limits: Limits::MOTOR_SPEED };
    }
    let t_env = machine.max_motoring_torque_nm(w_m);
    let p_max = veh.battery.max_discharge_power_w(battery);
    let p_batt = |t: f64| veh.converter.dc_power_w(machine.electrical_power_w(w_m, t)) + p_aux_w;
    let (t, mut limits) = if p_batt(t_env) <= p_max {
        (t_env, Limits::MOTOR_TORQUE)
    } else if p_batt(0.0) >= p_max {
        (0.0, Limits::BATTERY)
    } else {
        // P_batt rises with T; the root's end on the side of T = 0 (feasible to rounding).
        (find_root(|t| p_batt(t) - p_max, t_env, 0.0), Limits::BATTERY)
    };
    let mut force_n = t * n * veh.driveline.efficiency_motoring / r;
    if let Some(adh) = &veh.adhesion {
        let f_adh = adh.max_force_n(veh.road_load.grade_factors(grade_rad).1);
        if f_adh < force_n {
            force_n = f_adh;
            limits = Limits::ADHESION;
        }
    }
    TractionLimit { force_n, limits }
}

/// The names of the limits set in `l`, as `summary.json` and `perf` print them.
pub fn limit_names(l: Limits) -> Vec<&'static str> {
    [
        (Limits::MOTOR_TORQUE, "motor_torque"),
        (Limits::MOTOR_SPEED, "motor_speed"),
        (Limits::BATTERY, "battery"),
        (Limits::BRAKES, "brakes"),
        (Limits::REGEN_INHIBITED, "regen_inhibited"),
        (Limits::BREAKAWAY, "breakaway"),
        (Limits::ADHESION, "adhesion"),
    ]
    .into_iter()
    .filter(|(bit, _)| l.contains(*bit))
    .map(|(_, name)| name)
    .collect()
}
