//! One quasi-static (backward) step: from the speed the cycle asks for at the end of the step to
//! the battery current that delivers it.
//!
//! Over a step of length `Δt` from speed `v₀` to `v₁` the vehicle is taken at the mean speed
//! `v̄ = (v₀ + v₁)/2` with the mean acceleration `a = (v₁ − v₀)/Δt`. Then (see `docs/conventions.md`):
//!
//! 1. wheel force `F = m_e·a + F_R(v̄, θ) + F_D(v̄) + F_G(θ)` (002 eq. 1–3, 004 eq. 3–4);
//! 2. wheel speed `ω_w = v̄/r_w`, motor speed `ω_m = N·ω_w`;
//! 3. traction (`F ≥ 0`): motor torque `T_m = F·r_w/(N·η_mot)`, checked against the envelope;
//!    braking (`F < 0`): the machine takes what the envelope, the battery's charge limit and the
//!    regen policy allow, `T_m = η_regen·F_regen·r_w/N`, and the friction brakes the rest;
//!    with `[adhesion]`, the powertrain's wheel force is held within `±F_adh` (`vehicle/adhesion.rs`):
//!    a traction demand above it is short (bisection, below), a regen force above it goes to the
//!    friction brakes;
//! 4. `P_e` from the machine model, `P_dc` through the converter, `P_batt = P_dc + P_aux`;
//! 5. the battery's current from `P_batt` (exact solve), and SOC by coulomb counting.
//!
//! With the forces at `v̄` and `a` as above, `m_e·a·v̄·Δt = ½·m_e·(v₁² − v₀²)` exactly, so the
//! step conserves energy to rounding.
//!
//! When the powertrain cannot deliver `v₁` (torque, power or speed limit, or the battery's maximum
//! power), or the brakes cannot shed it, the reachable `v₁` is found by bisection — the vehicle
//! falls behind (or runs ahead of) the trace, and the shortfall is reported as trace miss. It tries
//! to catch up on the following steps.

use crate::battery::{PackAt, PackState, PowerSolution};
use crate::numeric::bisect::bisect;
use crate::vehicle::{RoadForces, Vehicle};

/// Limits active during a step, as bits.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Limits(u8);

impl Limits {
    /// Motor torque or power envelope.
    pub const MOTOR_TORQUE: Limits = Limits(1);
    /// Motor top speed.
    pub const MOTOR_SPEED: Limits = Limits(2);
    /// Battery power, current or voltage limit.
    pub const BATTERY: Limits = Limits(4);
    /// Friction-brake capacity.
    pub const BRAKES: Limits = Limits(8);
    /// Regeneration inhibited by speed or SOC.
    pub const REGEN_INHIBITED: Limits = Limits(16);
    /// Not enough force to break away from standstill.
    pub const BREAKAWAY: Limits = Limits(32);
    /// The driven wheels' adhesion limit (`[adhesion]`, `vehicle/adhesion.rs`).
    pub const ADHESION: Limits = Limits(64);

    /// The raw bits.
    pub fn bits(self) -> u8 {
        self.0
    }

    /// The limits of raw bits (as the `limits` column records them).
    pub fn from_bits(bits: u8) -> Limits {
        Limits(bits)
    }

    /// Whether every bit of `other` is set.
    pub fn contains(self, other: Limits) -> bool {
        self.0 & other.0 == other.0
    }

    /// Whether no limit is set.
    pub fn is_empty(self) -> bool {
        self.0 == 0
    }
}

impl std::ops::BitOr for Limits {
    type Output = Limits;
    fn bitor(self, rhs: Limits) -> Limits {
        Limits(self.0 | rhs.0)
    }
}

impl std::ops::BitOrAssign for Limits {
    fn bitor_assign(&mut self, rhs: Limits) {
        self.0 |= rhs.0;
    }
}

/// Everything known about one step, for the recorder and the ledger. Plain data.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct StepRecord {
    /// Time at the end of the step, s.
    pub time_s: f64,
    /// Step length, s (0 for the initial row).
    pub dt_s: f64,
    /// Cycle speed at the end of the step, m/s.
    pub speed_ref_mps: f64,
    /// Achieved speed at the end of the step, m/s.
    pub speed_mps: f64,
    /// Mean speed over the step, m/s.
    pub mean_speed_mps: f64,
    /// Mean acceleration, m/s².
    pub acceleration_mps2: f64,
    /// Distance at the end of the step, m.
    pub distance_m: f64,
    /// Grade, rad.
    pub grade_rad: f64,
    /// Road-load forces, N.
    pub forces: RoadForces,
    /// `m_e·a`, N.
    pub force_inertia_n: f64,
    /// Total wheel force demanded, N.
    pub force_wheel_n: f64,
    /// Friction-brake force (≤ 0), N.
    pub force_friction_brake_n: f64,
    /// Powertrain torque at the wheels, N·m.
    pub wheel_torque_nm: f64,
    /// Wheel speed, rad/s.
    pub wheel_speed_radps: f64,
    /// Motor torque, N·m.
    pub motor_torque_nm: f64,
    /// Motor speed, rad/s.
    pub motor_speed_radps: f64,
    /// Total wheel power demanded, W.
    pub power_wheel_w: f64,
    /// Powertrain power at the wheels, W.
    pub power_wheel_powertrain_w: f64,
    /// Motor shaft power, W.
    pub power_motor_shaft_w: f64,
    /// Motor electrical power, W.
    pub power_motor_electrical_w: f64,
    /// Converter DC-side power, W.
    pub power_dc_bus_w: f64,
    /// Auxiliary power served, W.
    pub power_auxiliary_w: f64,
    /// Battery terminal power, W.
    pub power_battery_w: f64,
    /// Battery internal (OCV·I) power, W.
    pub power_battery_internal_w: f64,
    /// Battery internal loss, W.
    pub power_battery_loss_w: f64,
    /// Friction-brake dissipation, W.
    pub power_friction_brake_w: f64,
    /// Battery current, A.
    pub battery_current_a: f64,
    /// Battery terminal voltage, V.
    pub battery_voltage_v: f64,
    /// Battery OCV, V.
    pub battery_ocv_v: f64,
    /// SOC at the end of the step.
    pub soc: f64,
    /// Limits active in the step.
    pub limits: Limits,
    /// Throttle pedal, 0–1 (dynamic mode).
    pub throttle: f64,
    /// Brake pedal, 0–1 (dynamic mode).
    pub brake: f64,
    /// First winding current (armature, series or d-axis), A (dynamic mode).
    pub winding_current_1_a: f64,
    /// Second winding current (field or q-axis), A (dynamic mode).
    pub winding_current_2_a: f64,
    /// First converter duty cycle (dynamic mode).
    pub duty_1: f64,
    /// Second converter duty cycle (dynamic mode).
    pub duty_2: f64,
}

/// An operating point tried for a step (kept in the simulation and overwritten in place, so the
/// hot loop moves no large structs).
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Trial {
    pub(crate) rec: StepRecord,
    pub(crate) battery: PowerSolution,
    /// Needs more traction than available (after [`solve_step`]: even at the lowest speed).
    pub(crate) short_traction: bool,
    /// Needs more braking than available.
    short_braking: bool,
}

/// Evaluates the chain for a step `v0 → v1`; `battery` is the state at its start, `pack` the
/// pack at that state.
#[allow(clippy::too_many_arguments)]
pub(crate) fn evaluate(
    veh: &Vehicle,
    battery: &PackState,
    pack: &PackAt,
    v0: f64,
    v1: f64,
    grade_rad: f64,
    dt: f64,
    p_aux: f64,
    out: &mut Trial,
) {
    let v = 0.5 * (v0 + v1);
    let a = (v1 - v0) / dt;
    let m_e = veh.body.equivalent_mass_kg;
    let r = veh.body.wheel_radius_m;
    let n = veh.driveline.gear_ratio;
    out.rec = StepRecord {
        dt_s: dt,
        speed_mps: v1,
        mean_speed_mps: v,
        acceleration_mps2: a,
        grade_rad,
        ..StepRecord::default()
    };
    let rec = &mut out.rec;
    let mut short_traction = false;
    let mut short_braking = false;

    if v > 0.0 {
        let forces = veh.road_load.forces(v, grade_rad);
        let f_inertia = m_e * a;
        let f_total = f_inertia + forces.total_n();
        let w_m = n * v / r;
        let machine = &veh.machine;
        // The adhesion limit at the wheels, N (infinite when not modelled).
        let f_adhesion = match &veh.adhesion {
            Some(adh) => adh.max_force_n(veh.road_load.grade_factors(grade_rad).1),
            None => f64::INFINITY,
        };
        let (t_m, f_brake, at_t_m) = if f_total >= 0.0 {
            if f_total > f_adhesion * (1.0 + 1e-12) {
                rec.limits |= Limits::ADHESION;
                short_traction = true;
            }
            let t_m = f_total * r / (n * veh.driveline.efficiency_motoring);
            if w_m > machine.max_speed_radps() * (1.0 + 1e-12) {
                rec.limits |= Limits::MOTOR_SPEED;
                short_traction = true;
            }
            if t_m > machine.max_motoring_torque_nm(w_m) * (1.0 + 1e-12) {
                rec.limits |= Limits::MOTOR_TORQUE;
                short_traction = true;
            }
            (t_m, 0.0, None)
        } else {
            let mut t_needed = f_total * r * veh.driveline.efficiency_regen / n;
            if -f_total > f_adhesion {
                // The driven wheels pass at most F_adh; the friction brakes take the rest.
                rec.limits |= Limits::ADHESION;
                t_needed = -f_adhesion * r * veh.driveline.efficiency_regen / n;
            }
            let mut t_m = 0.0;
            // The machine's and the converter's power at `t_m`, when already worked out.
            let mut at_t_m = None;
            if !veh.regen.allows(v, battery.soc) {
                rec.limits |= Limits::REGEN_INHIBITED;
            } else if w_m <= machine.max_speed_radps() {
                t_m = t_needed.max(-machine.max_regen_torque_nm(w_m));
                if t_m > t_needed {
                    rec.limits |= Limits::MOTOR_TORQUE;
                }
                // The battery's charge limit: back off the regen torque until it accepts the power.
                let p_min = -pack.max_charge_power_w();
                let p_batt =
                    |t: f64| veh.converter.dc_power_w(veh.machine.electrical_power_w(w_m, t)) + p_aux;
                let p_e = veh.machine.electrical_power_w(w_m, t_m);
                let p_dc = veh.converter.dc_power_w(p_e);
                if p_dc + p_aux < p_min {
                    rec.limits |= Limits::BATTERY;
                    if p_batt(0.0) < p_min {
                        t_m = 0.0;
                    } else {
                        // The regen torque whose charge power the battery just accepts.
                        t_m = bisect(|t| p_batt(t) < p_min, t_m, 0.0, 60).1;
                    }
                } else {
                    at_t_m = Some((p_e, p_dc));
                }
            }
            let f_regen = t_m * n / (r * veh.driveline.efficiency_regen);
            let f_brake = f_total - f_regen;
            if -f_brake > veh.brakes.max_force_n * (1.0 + 1e-12) {
                rec.limits |= Limits::BRAKES;
                short_braking = true;
            }
            (t_m, f_brake, at_t_m)
        };
        let p_shaft = t_m * w_m;
        let (p_e, p_dc) = at_t_m.unwrap_or_else(|| {
            let p_e = veh.machine.electrical_power_w(w_m, t_m);
            (p_e, veh.converter.dc_power_w(p_e))
        });
        rec.forces = forces;
        rec.force_inertia_n = f_inertia;
        rec.force_wheel_n = f_total;
        rec.force_friction_brake_n = f_brake;
        rec.wheel_torque_nm = (f_total - f_brake) * r;
        rec.wheel_speed_radps = v / r;
        rec.motor_torque_nm = t_m;
        rec.motor_speed_radps = w_m;
        rec.power_wheel_w = f_total * v;
        rec.power_wheel_powertrain_w = (f_total - f_brake) * v;
        rec.power_motor_shaft_w = p_shaft;
        rec.power_motor_electrical_w = p_e;
        rec.power_dc_bus_w = p_dc;
        rec.power_friction_brake_w = -f_brake * v;
    } else {
        // Standstill: no torque, but a physical machine still takes what holds it ready (a wound
        // field stays excited, as in the dynamic mode's drive); 0 for an efficiency model.
        let p_e = veh.machine.electrical_power_w(0.0, 0.0);
        rec.power_motor_electrical_w = p_e;
        rec.power_dc_bus_w = veh.converter.dc_power_w(p_e);
    }
    let demand = rec.power_dc_bus_w + p_aux;
    let sol = pack.solve_power(demand);
    if sol.limit.is_some() {
        rec.limits |= Limits::BATTERY;
        // The battery cannot deliver what traction asks: the vehicle must ask for less.
        if demand > 0.0 && rec.power_dc_bus_w > 0.0 {
            short_traction = true;
        }
    }
    // What the auxiliaries actually got: all they asked for, unless the battery could not serve
    // the whole demand.
    rec.power_auxiliary_w =
        if sol.limit.is_none() { p_aux } else { (sol.power_w - rec.power_dc_bus_w).clamp(0.0, p_aux) };
    out.battery = sol;
    out.short_traction = short_traction;
    out.short_braking = short_braking;
}

/// Finds the achievable step and leaves it in `out` (the record without time, distance and SOC,
/// which the caller fills in, and the battery solution); `probe` is scratch space.
#[allow(clippy::too_many_arguments)]
pub(crate) fn solve_step(
    veh: &Vehicle,
    battery: &PackState,
    v0: f64,
    v_target: f64,
    grade_rad: f64,
    dt: f64,
    p_aux: f64,
    out: &mut Trial,
    probe: &mut Trial,
) {
    // The pack at the step's start is the same for every trial speed: worked out once.
    let pack = veh.battery.at(battery);
    let pack = &pack;
    // Breakaway from standstill: static friction and grade must be overcome first (000).
    if v0 <= 0.0 && v_target > 0.0 {
        let (f_max, adhesion_bound) = standstill_traction_n(veh, pack, p_aux, grade_rad);
        if f_max < veh.road_load.breakaway_force_n(grade_rad) {
            evaluate(veh, battery, pack, 0.0, 0.0, grade_rad, dt, p_aux, out);
            out.rec.limits |= Limits::BREAKAWAY;
            if adhesion_bound {
                out.rec.limits |= Limits::ADHESION;
            }
            return;
        }
    }
    evaluate(veh, battery, pack, v0, v_target, grade_rad, dt, p_aux, out);
    if !out.short_traction && !out.short_braking {
        return;
    }
    let want_high = out.short_traction;
    // Traction-short: every lower speed needs less traction; braking-short: every higher speed
    // needs less braking. Each predicate is monotone in v1.
    let feasible = |t: &Trial| if want_high { !t.short_traction } else { !t.short_braking };
    let (lo, hi) = if want_high {
        // Reachable speeds lie below the target: bisect on [0, v_target] for the highest.
        (0.0, v_target)
    } else {
        // Braking short: the vehicle sheds less speed; bisect upwards for the lowest reachable.
        let mut hi = v0.max(v_target) + dt * veh.environment.gravity_mps2 + 1.0;
        for _ in 0..8 {
            evaluate(veh, battery, pack, v0, hi, grade_rad, dt, p_aux, probe);
            if feasible(probe) {
                break;
            }
            hi *= 2.0;
        }
        (v_target, hi)
    };
    // `lo` moves up on a reachable speed when bisecting for the highest, on an unreachable one
    // when bisecting for the lowest.
    let (lo, hi) = bisect(
        |mid| {
            evaluate(veh, battery, pack, v0, mid, grade_rad, dt, p_aux, probe);
            feasible(probe) == want_high
        },
        lo,
        hi,
        60,
    );
    let (v1, v_beyond) = if want_high { (lo, hi) } else { (hi, lo) };
    // The limits that bind are those just beyond the reachable speed.
    evaluate(veh, battery, pack, v0, v_beyond, grade_rad, dt, p_aux, probe);
    evaluate(veh, battery, pack, v0, v1, grade_rad, dt, p_aux, out);
    out.rec.limits |= probe.rec.limits;
}

/// The most tractive force the powertrain can give at standstill on grade `grade_rad`, N, and
/// whether the adhesion limit is what bounds it.
fn standstill_traction_n(veh: &Vehicle, pack: &PackAt, p_aux: f64, grade_rad: f64) -> (f64, bool) {
    let t = veh.machine.max_motoring_torque_nm(0.0);
    let mut f = t * veh.driveline.gear_ratio * veh.driveline.efficiency_motoring / veh.body.wheel_radius_m;
    let mut adhesion_bound = false;
    if let Some(adh) = &veh.adhesion {
        let f_adh = adh.max_force_n(veh.road_load.grade_factors(grade_rad).1);
        adhesion_bound = f_adh < f;
        f = f.min(f_adh);
    }
    // At standstill no power flows to the wheels; the battery only has to carry the auxiliaries.
    if p_aux > pack.max_discharge_power_w() { (0.0, false) } else { (f, adhesion_bound) }
}
