//! The lean quasi-static step ([`Kernel::Fast`](super::quasi_static::Kernel::Fast)): the same
//! step as [`super::step::solve_step`] + [`super::step::evaluate`] when nothing binds, without
//! building a [`super::step::StepRecord`] — only what the ledger and the statistics read.
//!
//! Same equations as `step.rs` (002 eq. 1–3, 004 eq. 3–4), in the same order, so the result is
//! bit for bit the reference step's:
//!
//! ```text
//! v̄ = (v₀ + v₁)/2,  a = (v₁ − v₀)/Δt,  F = m_e·a + F_R(v̄, θ) + F_D(v̄) + F_G(θ),  ω_m = N·v̄/r_w
//! traction  T_m = F·r_w/(N·η_mot)                     P_e = machine(ω_m, T_m)
//! braking   T_m = max(η_regen·F·r_w/N, −T_regen,max(ω_m))  (0 when regen is inhibited)
//!           F_brake = F − T_m·N/(r_w·η_regen)
//! P_batt = P_dc(P_e) + P_aux,  I = 2P/(a + √(a² − 4bP))   (battery/solve.rs)
//! ```
//!
//! It answers `None` — the caller then takes the full step — whenever the full step would do more
//! than evaluate the chain once at the trace's speed: a breakaway from standstill to check, a
//! traction or braking shortfall (adhesion, motor speed or torque, brake capacity: the bisection),
//! the battery's charge limit on regen (the regen-torque bisection), or any battery limit.

use super::step::Limits;
use crate::battery::{PackAt, PackState, PowerSolution};
use crate::vehicle::{RoadForces, Vehicle};

/// What the energy ledger and the run statistics read of one step (the reference step's record
/// reduced to them). Plain data.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Booked {
    /// The battery's solution for the step.
    pub(crate) battery: PowerSolution,
    /// Road-load forces at `v̄`, N.
    pub(crate) forces: RoadForces,
    /// Achieved speed at the end of the step, m/s.
    pub(crate) speed_mps: f64,
    /// Mean speed over the step, m/s.
    pub(crate) mean_speed_mps: f64,
    /// Motor torque, N·m.
    pub(crate) motor_torque_nm: f64,
    /// Total wheel power demanded, W.
    pub(crate) power_wheel_w: f64,
    /// Powertrain power at the wheels, W.
    pub(crate) power_wheel_powertrain_w: f64,
    /// Motor shaft power, W.
    pub(crate) power_motor_shaft_w: f64,
    /// Motor electrical power, W.
    pub(crate) power_motor_electrical_w: f64,
    /// Converter DC-side power, W.
    pub(crate) power_dc_bus_w: f64,
    /// Auxiliary power served, W.
    pub(crate) power_auxiliary_w: f64,
    /// Friction-brake dissipation, W.
    pub(crate) power_friction_brake_w: f64,
    /// Limits active in the step.
    pub(crate) limits: Limits,
}

/// The step `v₀ → v₁` when nothing binds (module header), else `None`. `pack` is the pack at
/// `battery`.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub(crate) fn fast_step(
    veh: &Vehicle,
    battery: &PackState,
    pack: &PackAt,
    v0: f64,
    v1: f64,
    grade_rad: f64,
    dt: f64,
    p_aux: f64,
) -> Option<Booked> {
    // A start from standstill checks breakaway (static friction and grade) first.
    if v0 <= 0.0 && v1 > 0.0 {
        return None;
    }
    let v = 0.5 * (v0 + v1);
    let a = (v1 - v0) / dt;
    let mut b = Booked { speed_mps: v1, mean_speed_mps: v, ..Booked::default() };
    if v > 0.0 {
        let m_e = veh.body.equivalent_mass_kg;
        let r = veh.body.wheel_radius_m;
        let n = veh.driveline.gear_ratio;
        let forces = veh.road_load.forces(v, grade_rad);
        let f_inertia = m_e * a;
        let f_total = f_inertia + forces.total_n();
        let w_m = n * v / r;
        let machine = &veh.machine;
        let f_adhesion = match &veh.adhesion {
            Some(adh) => adh.max_force_n(veh.road_load.grade_factors(grade_rad).1),
            None => f64::INFINITY,
        };
        let (t_m, f_brake, p_e, p_dc) = if f_total >= 0.0 {
            if f_total > f_adhesion * (1.0 + 1e-12) {
                return None;
            }
            let t_m = f_total * r / (n * veh.driveline.efficiency_motoring);
            if w_m > machine.max_speed_radps() * (1.0 + 1e-12)
                || t_m > machine.max_motoring_torque_nm(w_m) * (1.0 + 1e-12)
            {
                return None;
            }
            let p_e = machine.electrical_power_w(w_m, t_m);
            (t_m, 0.0, p_e, veh.converter.dc_power_w(p_e))
        } else {
            let mut t_needed = f_total * r * veh.driveline.efficiency_regen / n;
            if -f_total > f_adhesion {
                b.limits |= Limits::ADHESION;
                t_needed = -f_adhesion * r * veh.driveline.efficiency_regen / n;
            }
            let mut t_m = 0.0;
            let mut at_t_m = None;
            if !veh.regen.allows(v, battery.soc) {
                b.limits |= Limits::REGEN_INHIBITED;
            } else if w_m <= machine.max_speed_radps() {
                t_m = t_needed.max(-machine.max_regen_torque_nm(w_m));
                if t_m > t_needed {
                    b.limits |= Limits::MOTOR_TORQUE;
                }
                let p_min = -pack.max_charge_power_w();
                let p_e = machine.electrical_power_w(w_m, t_m);
                let p_dc = veh.converter.dc_power_w(p_e);
                if p_dc + p_aux < p_min {
                    // The charge limit binds: the full step backs the regen torque off.
                    return None;
                }
                at_t_m = Some((p_e, p_dc));
            }
            let f_regen = t_m * n / (r * veh.driveline.efficiency_regen);
            let f_brake = f_total - f_regen;
            if -f_brake > veh.brakes.max_force_n * (1.0 + 1e-12) {
                return None;
            }
            let (p_e, p_dc) = at_t_m.unwrap_or_else(|| {
                let p_e = machine.electrical_power_w(w_m, t_m);
                (p_e, veh.converter.dc_power_w(p_e))
            });
            (t_m, f_brake, p_e, p_dc)
        };
        b.forces = forces;
        b.motor_torque_nm = t_m;
        b.power_wheel_w = f_total * v;
        b.power_wheel_powertrain_w = (f_total - f_brake) * v;
        b.power_motor_shaft_w = t_m * w_m;
        b.power_motor_electrical_w = p_e;
        b.power_dc_bus_w = p_dc;
        b.power_friction_brake_w = -f_brake * v;
    } else {
        // Standstill: what holds the machine ready (0 for an efficiency model).
        let p_e = veh.machine.electrical_power_w(0.0, 0.0);
        b.power_motor_electrical_w = p_e;
        b.power_dc_bus_w = veh.converter.dc_power_w(p_e);
    }
    let sol = pack.solve_power(b.power_dc_bus_w + p_aux);
    if sol.limit.is_some() {
        return None;
    }
    b.power_auxiliary_w = p_aux;
    b.battery = sol;
    Some(b)
}
