//! The DC drive of the dynamic mode: a DC machine ([`crate::machines::dc`]) fed by averaged
//! choppers (001 eq. 1–2: `V = D·V_bus`, `I_bus = D·I`; two-quadrant for the armature so
//! regeneration flows back, one quadrant for a field, a series motor and 000's Alltrax), under
//! one of three controls:
//!
//! - **torque control** (001): every [`REFERENCE_PERIOD_S`](super::REFERENCE_PERIOD_S) the torque
//!   request becomes current references from the machine's steady state at the filtered bus
//!   voltage `V_f` (constant field below base speed, field weakening above it —
//!   `operating_point_for_torque`), backed off to the largest torque that is feasible there, whose
//!   bus power `P_e/η_c` the battery can deliver (or take) and whose armature current the
//!   controller allows now; PI current loops with the steady-state voltage as feed-forward set the
//!   duties every step. Gains by pole–zero cancellation, `k_p = L·ω_c`, `k_i = R·ω_c`
//!   (ω_c = 2π·bandwidth); conditional-integration anti-windup when a duty saturates. The loops'
//!   duties are then lowered, as the Alltrax path's, to the choppers' bus current the battery
//!   allows, `η_c·min(I_max, P_max/V_bus)` (its current limit and its power limit at the bus
//!   voltage; [`crate::control::alltrax::limit_duties`], the field served first): the power limit
//!   alone lets the pack settle past its maximum-power point, and with the field still rising the
//!   references' steady state does not bound the armature loop's transient — on `muev`'s
//!   full-throttle launch the pack gave 554.6 A against its 300 A limit, unflagged (regression test
//!   `muev_launch_holds_the_packs_current_limit_and_flags_it` in `tests/dynamic.rs`). Either
//!   back-off (references to the bus power, duties to the bus current) flags `Limits::BATTERY`.
//!   The charge current of a regenerating armature is bounded by the power limit only.
//! - **000's Alltrax DC-X** (`[motor_controller.alltrax]`, [`crate::control::alltrax`]): armature
//!   duty from the throttle look-up (000 Table 5), field duty from the armature-current polynomial
//!   of the throttle band (000 Table 6), both lowered every step by the controller's current-limit
//!   loop to the field, armature and battery limits (flagged in the command's `limits`); the
//!   torque request is not used. The armature chopper is
//!   one-quadrant: at zero throttle the current freewheels to zero (000's regeneration path is not
//!   modelled; the VCU gives the braking to the friction brakes).
//!
//! - **current control** (a bench's `armature_current_ref_a`, and `field_current_ref_a` for a
//!   separately excited machine — default its rated field current): the same current loops follow
//!   the commanded currents, clamped to the controller's current limits, with the steady-state
//!   winding voltages at those currents as feed-forward (the references are sampled and ramped as
//!   in torque control); the bus power limits are not applied.
//!
//! Speed governor (`[motor_controller.speed_governor]`, [`crate::control::speed_governor`]): under
//! torque control the motoring request is first held to the governor's share of the envelope,
//! every step; the command then carries `Limits::MOTOR_SPEED`.
//!
//! Time-rated current limit (`[motor_controller.current_limit]`, [`crate::power::current_limit`]):
//! the thermal state advances every control step with the measured armature current, and the
//! armature reference (torque control) is clamped to `min(max_armature_current_a, I_allowed(θ))`.
//!
//! Why the references see a *filtered* bus voltage and a *feasible* torque: on 000's MUEV at full
//! throttle near top speed (NEDC, 830–1160 s) the battery is at its 300 A limit and sags by up to
//! half. References recomputed every 1 ms at the sagging voltage, with the old rule "no operating
//! point → zero armature current", chattered — the armature and field duties jumped 0…100 % at
//! ≈ 400 Hz, the armature current by up to 230 A — because the loop "more current → more sag →
//! weaker field → more current" ran away until no operating point existed, and the kart stalled
//! at 5 m/s with the pedal down. Backing off to the largest feasible torque within the battery's
//! power limit, filtering the voltage (τ = 20 ms) and ramping the references in removes it
//! (regression test `muev_full_throttle_on_nedc_does_not_chatter` in `tests/drives.rs`).
//!
//! One-quadrant windings: the state may overshoot below zero within an RK4 step when the current
//! collapses (discontinuous conduction); a state ≤ 0 is read as zero current (no torque, no
//! power, no stored energy) with a derivative that cannot push it further down.

use super::{
    BusDemand, BusLimits, BusState, DriveCommand, DriveControlState, DriveEval, DriveRequest,
    feasible_fraction, filter_bus_voltage, ramped, reference_due, set_references, through,
};
use crate::control::alltrax::{Alltrax, DutyLimits, WindingPrediction, limit_duties};
use crate::control::speed_governor::SpeedGovernor;
use crate::machines::DcQuasiStatic;
use crate::machines::dc::DcOperatingPoint;
use crate::machines::dc::{
    DcInputs, DcMachine, DcOutputs, PermanentMagnetState, SeparatelyExcitedInputs, SeparatelyExcitedState,
    SeriesState,
};
use crate::power::current_limit::CurrentLimit;
use crate::power::{Chopper, Converter};
use crate::sim::step::Limits;

/// Resolution of the torque back-off: 2⁻¹⁶ of the request. (2⁻¹² is visible: the references
/// then step by the resolution each millisecond and the duties wiggle — `tests/drives.rs`.)
const BACK_OFF_STEPS: usize = 16;

/// What a DC drive's controller adds to the machine's limits (from `[motor_controller]`).
#[derive(Debug, Clone, PartialEq)]
pub struct DcController {
    /// Bandwidth of the PI current loops, Hz.
    pub current_loop_bandwidth_hz: f64,
    /// The time-rated current limit, if any.
    pub current_limit: Option<CurrentLimit>,
    /// 000's empirical duty law instead of torque control, if chosen.
    pub alltrax: Option<Box<Alltrax>>,
    /// The speed governor (torque control), if `[motor_controller.speed_governor]` gave one.
    pub speed_governor: Option<SpeedGovernor>,
}

/// The parts of a DC drive its controller reads.
pub struct DcDrive<'a> {
    /// Machine, limits, envelope.
    pub q: &'a DcQuasiStatic,
    /// Current loops, time ratings, duty law.
    pub controller: &'a DcController,
    /// The armature chopper.
    pub armature_chopper: &'a Chopper,
    /// The field chopper (unused by machines without a field supply).
    pub field_chopper: &'a Chopper,
    /// `[converter]`.
    pub converter: &'a Converter,
}

/// The winding currents as the machine sees them: a one-quadrant winding at or below zero carries
/// none.
#[inline(always)]
fn conducting(armature_chopper: &Chopper, x: &[f64; 2]) -> [f64; 2] {
    let a = if armature_chopper.topology.reverses() { x[0] } else { x[0].max(0.0) };
    [a, x[1].max(0.0)]
}

/// Machine outputs and derivatives for terminal voltages `v` (armature, field) at ω.
#[inline(always)]
fn dc_eval(m: &DcMachine, x: &[f64; 2], v: [f64; 2], w: f64) -> ([f64; 2], DcOutputs) {
    match m {
        DcMachine::SeparatelyExcited(m) => {
            let s = SeparatelyExcitedState { armature_current_a: x[0], field_current_a: x[1] };
            let u =
                SeparatelyExcitedInputs { armature_voltage_v: v[0], field_voltage_v: v[1], speed_radps: w };
            let (d, o) = m.evaluate(&s, &u);
            ([d.armature_current_a, d.field_current_a], o)
        }
        DcMachine::Shunt(m) => {
            let s = SeparatelyExcitedState { armature_current_a: x[0], field_current_a: x[1] };
            let u = DcInputs { voltage_v: v[0], speed_radps: w };
            let (d, o) = m.evaluate(&s, &u);
            ([d.armature_current_a, d.field_current_a], o)
        }
        DcMachine::Series(m) => {
            let s = SeriesState { current_a: x[0] };
            let u = DcInputs { voltage_v: v[0], speed_radps: w };
            ([m.derivatives(&s, &u).current_a, 0.0], m.outputs(&s, &u))
        }
        DcMachine::PermanentMagnet(m) => {
            let s = PermanentMagnetState { armature_current_a: x[0] };
            let u = DcInputs { voltage_v: v[0], speed_radps: w };
            ([m.derivatives(&s, &u).armature_current_a, 0.0], m.outputs(&s, &u))
        }
    }
}

/// Resistance and inductance of the armature (or series) circuit and of the field circuit at
/// the present currents, for the loop gains.
fn dc_circuits(m: &DcMachine, x: &[f64; 2]) -> ([f64; 2], [f64; 2]) {
    match m {
        DcMachine::SeparatelyExcited(m) => {
            let (r, l) = m.armature().resistance_inductance(x[0]);
            ([r, m.field_resistance_ohm()], [l, m.field_inductance_h()])
        }
        DcMachine::Shunt(m) => {
            let m = m.machine();
            let (r, l) = m.armature().resistance_inductance(x[0]);
            ([r, m.field_resistance_ohm()], [l, m.field_inductance_h()])
        }
        DcMachine::Series(m) => ([m.total_resistance_ohm(), 1.0], [m.total_inductance_h(), 1.0]),
        DcMachine::PermanentMagnet(m) => ([m.resistance_ohm(), 1.0], [m.inductance_h(), 1.0]),
    }
}

fn has_field_supply(m: &DcMachine) -> bool {
    matches!(m, DcMachine::SeparatelyExcited(_))
}

/// The armature current the controller allows now, A.
#[inline]
pub fn allowed_armature_current_a(d: &DcDrive<'_>, s: &DriveControlState) -> f64 {
    let max = d.q.controller.max_armature_current_a;
    d.controller.current_limit.map_or(max, |l| l.allowed_current_a(&s.current_limit).min(max))
}

#[allow(clippy::too_many_arguments)]
/// Current references `(i_ref, v_ff, torque)` for torque `t` at ω, bus voltage `v_ref`, armature
/// current limit `i_max` and the bus power limits, and whether those limits backed it off (the
/// request feasible for the machine but not for the bus); `previous_torque_nm`, the last
/// references' torque, seeds the back-off search.
fn references(
    d: &DcDrive<'_>,
    t: f64,
    w: f64,
    v_ref: f64,
    i_max: f64,
    x: &[f64; 2],
    dc_power_limits_w: (f64, f64),
    previous_torque_nm: f64,
) -> (([f64; 2], [f64; 2], f64), bool) {
    let mut limits = d.q.limits;
    limits.max_voltage_v = v_ref;
    limits.max_armature_current_a = i_max;
    let w = w.max(1e-3);
    let op = |t: f64| d.q.machine.operating_point_for_torque(t, w, &limits);
    let p_dc = |o: &DcOperatingPoint| d.converter.dc_power_w(o.power.electrical_input_w);
    let refs = |o: DcOperatingPoint, t: f64| {
        ([o.armature_current_a, o.field_current_a], [o.armature_voltage_v, o.field_voltage_v], t)
    };
    // The request itself when it is feasible and within the bus limits (motoring: one solve).
    if t >= 0.0
        && let Some(o) = op(t)
        && super::within_bus_limits(p_dc(&o), dc_power_limits_w)
    {
        return (refs(o, t), false);
    }
    // Backed off, searched from the last reference's share of this request (the torque moves
    // little in 1 ms). The operating point of the largest fraction found feasible is kept, so the
    // answer is not solved twice.
    let guess = (t != 0.0).then(|| previous_torque_nm / t);
    let best = std::cell::Cell::new(None::<(f64, DcOperatingPoint)>);
    let p_of = |f: f64| {
        op(f * t).map(|o| {
            let p = p_dc(&o);
            if super::within_bus_limits(p, dc_power_limits_w) && best.get().is_none_or(|(g, _)| f > g) {
                best.set(Some((f, o)));
            }
            p
        })
    };
    // Not even zero torque within the bus limits (an empty battery): zero torque, the least the
    // drive can draw.
    let f =
        feasible_fraction(p_of, t < 0.0, dc_power_limits_w, BACK_OFF_STEPS, guess, t >= 0.0).unwrap_or(0.0);
    let chosen = match best.get() {
        Some((g, o)) if g == f => Some(o),
        _ => op(f * t),
    };
    let r = match chosen {
        Some(o) => refs(o, f * t),
        // Not even zero torque is reachable (back-EMF above the bus even with the weakest field):
        // no armature current; the field holds.
        None => ([0.0, x[1]], [0.0, 0.0], 0.0),
    };
    // Bus-limited when a little more torque (1 % of the request) is within the machine's reach
    // but not the bus's.
    let bus_limited = f < 1.0
        && op((f + 0.01).min(1.0) * t)
            .is_some_and(|o| !super::within_bus_limits(p_dc(&o), dc_power_limits_w));
    (r, bus_limited)
}

/// Current references `(i_ref, v_ff, torque)` for commanded currents `c` (A: armature, field —
/// NaN for the rated field) at ω: the armature clamped to `±i_max` (a one-quadrant chopper: to
/// `[0, i_max]`), a separately excited machine's field to `[0, max_field_current_a]` (other
/// machines have no field loop: their field current is the measured one); the feed-forward is
/// the winding voltages that hold those currents at ω (the windings' equations are affine in
/// their voltages: two evaluations give it exactly); the torque, the shaft torque there. The bus
/// power limits are not applied: a current-commanded drive obeys its current limits only.
fn current_references(
    d: &DcDrive<'_>,
    c: [f64; 2],
    w: f64,
    i_max: f64,
    x: &[f64; 2],
) -> ([f64; 2], [f64; 2], f64) {
    let m = &d.q.machine;
    let lo = if d.armature_chopper.topology.reverses() { -i_max } else { 0.0 };
    let armature = c[0].clamp(lo, i_max);
    let field_loop = has_field_supply(m);
    let field = if field_loop {
        let max = d.q.controller.max_field_current_a;
        if c[1].is_nan() { max } else { c[1].clamp(0.0, max) }
    } else {
        x[1]
    };
    let i = [armature, field];
    let (d0, o) = dc_eval(m, &i, [0.0, 0.0], w);
    let (d1, _) = dc_eval(m, &i, [1.0, 1.0], w);
    let hold = |k: usize| -d0[k] / (d1[k] - d0[k]);
    (i, [hold(0), if field_loop { hold(1) } else { 0.0 }], o.shaft_torque_nm)
}

#[allow(clippy::too_many_arguments)]
/// One control step (see the module header): `req`'s pedals or current references, or the torque
/// `torque_nm` (the request within the drive's envelope).
#[inline]
pub fn control(
    d: &DcDrive<'_>,
    s: &DriveControlState,
    x: &[f64; 2],
    req: &DriveRequest,
    torque_nm: f64,
    speed_radps: f64,
    bus_voltage_v: f64,
    bus: BusLimits,
    dt_s: f64,
) -> (DriveControlState, DriveCommand) {
    let dc_power_limits_w = bus.power_w;
    let q = d.q;
    let v_bus = bus_voltage_v.max(1e-3);
    // The choppers' bus current the battery allows: its current limit, and its power limit at the
    // bus voltage (which alone would let the pack settle past its maximum-power point at a higher
    // current), through the converter.
    let max_chopper_bus_current_a = d.converter.efficiency * bus.current_a.0.min(dc_power_limits_w.0 / v_bus);
    let mut next = *s;
    filter_bus_voltage(&mut next, v_bus, dt_s);
    if let Some(l) = &d.controller.current_limit {
        next.current_limit = l.update(&s.current_limit, x[0], dt_s).0;
    }
    let i_max = allowed_armature_current_a(d, &next);
    let base = DriveCommand { bus_voltage_v: v_bus, ..DriveCommand::default() };

    if let Some(a) = &d.controller.alltrax {
        // The controller measures the conducting currents; its duty law's duties are lowered to
        // the field, armature and battery limits by the current-limit loop
        // (`control::alltrax::limit_duties`).
        let xc = conducting(d.armature_chopper, x);
        let law = a.duties(req.throttle, xc[0]);
        let (_, o) = dc_eval(&q.machine, &xc, [law.0 * v_bus, law.1 * v_bus], speed_radps);
        let (r, l) = dc_circuits(&q.machine, &xc);
        let winding = |k: usize, emf: f64| WindingPrediction {
            current_a: xc[k],
            resistance_ohm: r[k],
            time_constant_s: l[k] / r[k],
            back_emf_v: emf,
            topology: [d.armature_chopper.topology, d.field_chopper.topology][k],
        };
        let limits = DutyLimits {
            max_armature_current_a: i_max,
            max_field_current_a: q.controller.max_field_current_a,
            max_chopper_bus_current_a,
        };
        let ld = limit_duties(law, &winding(0, o.back_emf_v), &winding(1, 0.0), &limits, v_bus, dt_s);
        let mut flags = Limits::default();
        if ld.battery_limited {
            flags |= Limits::BATTERY;
        }
        if ld.motor_limited {
            flags |= Limits::MOTOR_TORQUE;
        }
        next.reference_torque_nm = o.shaft_torque_nm;
        return (
            next,
            DriveCommand {
                torque_nm: o.shaft_torque_nm,
                duty: [ld.armature, ld.field],
                limits: flags,
                ..base
            },
        );
    }

    // The speed governor (torque control): the motoring request held to the governor's share of
    // the envelope at the governed speed (`control::speed_governor`), flagged when it binds.
    let mut torque_nm = torque_nm;
    let mut flags = Limits::default();
    if let Some(g) = &d.controller.speed_governor
        && req.current_ref_a.is_none()
    {
        let envelope = q.max_motoring_torque_nm(speed_radps.min(g.max_speed_radps));
        let o = g.update(s.governor_integral, speed_radps, torque_nm.max(0.0), envelope, dt_s);
        next.governor_integral = o.integral;
        if o.limited && torque_nm > o.max_torque_nm {
            torque_nm = o.max_torque_nm;
            flags |= Limits::MOTOR_SPEED;
        }
    }

    let (due, since) = reference_due(s, dt_s);
    next.since_reference_s = since;
    if due {
        let v_ref = next.bus_voltage_filtered_v;
        let ((i_ref, v_ff, t), bus_limited) = match req.current_ref_a {
            Some(c) => (current_references(d, c, speed_radps, i_max, x), false),
            None => references(
                d,
                torque_nm,
                speed_radps,
                v_ref,
                i_max,
                x,
                dc_power_limits_w,
                s.reference_torque_nm,
            ),
        };
        set_references(&mut next, i_ref, v_ff, t);
        next.reference_bus_limited = bus_limited;
    }
    if next.reference_bus_limited {
        flags |= Limits::BATTERY;
    }
    let (i_ref, v_ff) = ramped(&next);
    // The thermal limit moves between references too.
    let i_ref = [i_ref[0].clamp(-i_max, i_max), i_ref[1]];
    let (r, l) = dc_circuits(&q.machine, x);
    let wc = 2.0 * std::f64::consts::PI * d.controller.current_loop_bandwidth_hz;
    let loops = if has_field_supply(&q.machine) { 2 } else { 1 };
    let mut duty = [0.0; 2];
    let mut err = [0.0; 2];
    for k in 0..loops {
        let e = i_ref[k] - x[k];
        err[k] = e;
        let raw = (v_ff[k] + l[k] * wc * e + next.integral[k]) / v_bus;
        duty[k] = raw.clamp(0.0, 1.0);
        let winding_up = (raw > 1.0 && e > 0.0) || (raw < 0.0 && e < 0.0);
        if !winding_up {
            next.integral[k] += r[k] * wc * e * dt_s;
        }
    }
    // The battery's current limit on the loops' duties, as the Alltrax path applies it
    // (`control::alltrax::limit_duties`, the field served first): while the field rises the
    // armature loop would otherwise draw its full current at a high duty.
    let xc = conducting(d.armature_chopper, x);
    let emf = dc_eval(&q.machine, &xc, [duty[0] * v_bus, duty[1] * v_bus], speed_radps).1.back_emf_v;
    let (rc, lc) = dc_circuits(&q.machine, &xc);
    let winding = |k: usize, emf: f64| WindingPrediction {
        current_a: xc[k],
        resistance_ohm: rc[k],
        time_constant_s: lc[k] / rc[k],
        back_emf_v: emf,
        topology: [d.armature_chopper.topology, d.field_chopper.topology][k],
    };
    let only_bus = DutyLimits {
        max_armature_current_a: f64::INFINITY,
        max_field_current_a: f64::INFINITY,
        max_chopper_bus_current_a,
    };
    // Only while the armature draws (a regenerating armature's bus current is negative: lowering
    // its duty would drive more current back, not less).
    let ld = limit_duties((duty[0], duty[1]), &winding(0, emf), &winding(1, 0.0), &only_bus, v_bus, dt_s);
    if ld.battery_limited && xc[0] <= 0.0 && ld.field < duty[1] {
        flags |= Limits::BATTERY;
        duty[1] = ld.field;
    } else if xc[0] > 0.0 && ld.battery_limited {
        flags |= Limits::BATTERY;
        for (k, lowered) in [ld.armature, ld.field].into_iter().enumerate().take(loops) {
            // A loop held below its duty by the battery does not integrate further up.
            if lowered < duty[k] && err[k] > 0.0 {
                next.integral[k] -= r[k] * wc * err[k] * dt_s;
            }
        }
        duty = [ld.armature, ld.field];
    }
    // The charge side (a two-quadrant armature returning current): the references hold the
    // pack's charge power at steady state, but the armature loop's transient does not (parcar,
    // motoring to braking in one reference period: 48 A against a 40 A limit,
    // `tests/battery_limits.rs`). One step ahead, the armature current is held at the current
    // whose holding duty returns the charge limit `min(I_chg, P_chg/V_bus)` — the choppers'
    // `Σ D·i ≥ −I/η_c` through the converter, the field's draw counted —
    // (`WindingPrediction::charge_limited_current_a`): its duty raised to reach no further.
    if d.armature_chopper.topology.reverses() {
        let max_charge_a = bus.current_a.1.min(dc_power_limits_w.1 / v_bus) / d.converter.efficiency;
        let field_bus_a =
            if loops == 2 { winding(1, 0.0).bus_current_after(duty[1], v_bus, dt_s) } else { 0.0 };
        let arm = winding(0, emf);
        if let Some(i_min) = arm.charge_limited_current_a(max_charge_a + field_bus_a, v_bus)
            && arm.current_after(duty[0], v_bus, dt_s) < i_min
        {
            let held = arm.min_duty_for_current(i_min, v_bus, dt_s).max(duty[0]);
            flags |= Limits::BATTERY;
            // Back-calculation: the integrator takes the held duty, so the loop starts from it next
            // step instead of asking for its own again (which alternated the duty step by step).
            next.integral[0] = held * v_bus - v_ff[0] - l[0] * wc * err[0];
            duty[0] = held;
        }
    }
    (next, DriveCommand { torque_nm: next.reference_torque_nm, duty, limits: flags, ..base })
}

/// The bus current of the choppers through the converter, A.
#[inline(always)]
pub fn bus_current_a(
    armature_chopper: &Chopper,
    field_chopper: &Chopper,
    converter: &Converter,
    x: &[f64; 2],
    cmd: &DriveCommand,
) -> f64 {
    let xc = conducting(armature_chopper, x);
    through(
        converter,
        armature_chopper.conduction(cmd.duty[0], xc[0]).bus_current_a()
            + field_chopper.conduction(cmd.duty[1], xc[1]).bus_current_a(),
    )
}

#[allow(clippy::too_many_arguments)]
/// The DC drive and the bus together: the choppers' bus current (`Σ D·i`, which does not depend
/// on the bus voltage) goes to `bus` (the battery), and the windings see the voltage it settles
/// at. The choppers are evaluated once for both; `ideal_choppers` says both are lossless.
#[inline(always)]
pub fn evaluate_on_bus(
    m: &DcMachine,
    armature_chopper: &Chopper,
    field_chopper: &Chopper,
    converter: &Converter,
    ideal_choppers: bool,
    x: &[f64; 2],
    cmd: &DriveCommand,
    speed_radps: f64,
    bus: impl FnOnce(BusDemand) -> BusState,
) -> (DriveEval, BusState) {
    let xc = conducting(armature_chopper, x);
    let (ca, cf) = if ideal_choppers {
        (
            armature_chopper.ideal_conduction(cmd.duty[0], xc[0]),
            field_chopper.ideal_conduction(cmd.duty[1], xc[1]),
        )
    } else {
        (armature_chopper.conduction(cmd.duty[0], xc[0]), field_chopper.conduction(cmd.duty[1], xc[1]))
    };
    let i_chop = ca.bus_current_a() + cf.bus_current_a();
    let b = bus(BusDemand::Current(through(converter, i_chop)));
    let v_bus = b.voltage_v;
    let (va, vf) = (ca.output_voltage_v(v_bus), cf.output_voltage_v(v_bus));
    let (mut dx, o) = dc_eval(m, &xc, [va, vf], speed_radps);
    // A one-quadrant chopper cannot drive a winding current negative: it stays at zero.
    if !armature_chopper.topology.reverses() && x[0] <= 0.0 && dx[0] < 0.0 {
        dx[0] = 0.0;
    }
    if x[1] <= 0.0 && dx[1] < 0.0 {
        dx[1] = 0.0;
    }
    let p = &o.power;
    let p_bus = v_bus * through(converter, i_chop);
    let p_chop_out = va * ca.current_a + vf * cf.current_a;
    let eval = DriveEval {
        dx,
        shaft_torque_nm: o.shaft_torque_nm,
        dc_power_w: p_bus,
        converter_loss_w: p_bus - p_chop_out,
        motor_loss_w: p.losses_w(),
        electrical_power_w: p.electrical_input_w,
        current_a: xc,
        electromagnetic_torque_nm: o.electromagnetic_torque_nm,
        friction_torque_nm: o.friction_torque_nm,
        terminal_voltage_v: [va, vf],
    };
    (eval, b)
}

/// The windings' decay rates `λ = −(R + r_bus)/L`, 1/s, at currents `x` and duties `cmd`: each
/// circuit's resistance (the armature's `R_a(i_a)`, the field's `R_f`) plus the bus's Thevenin
/// resistance `b` (Ω) seen through its chopper, `r_bus = D²·b/η` (the winding draws `D·i/η` from
/// the bus, whose voltage sags by `b` per ampere, and sees `D` of that sag). This is the diagonal
/// of the windings' Jacobian without R_a's slope and the back-EMF's field dependence: the linear
/// part the exponential step integrates exactly (`plant/exponential.rs`). A winding that is not a
/// state of this machine (a series or PM machine's second slot) gets 0.
pub fn winding_rates_per_s(
    m: &DcMachine,
    x: &[f64; 2],
    bus: Option<(&Chopper, &Chopper, &Converter, f64)>,
    cmd: &DriveCommand,
) -> [f64; 2] {
    let (r, l) = dc_circuits(m, x);
    // `bus`: the choppers, the converter and `b`, Ω (none: a machine at its terminals).
    let seen = |k: usize| {
        bus.map_or(0.0, |(a, f, conv, b)| {
            let d = [a, f][k].topology.bus_ratio(cmd.duty[k].clamp(0.0, 1.0));
            d * d * b / conv.efficiency
        })
    };
    let armature = -(r[0] + seen(0)) / l[0];
    let field = match m {
        DcMachine::SeparatelyExcited(_) => -(r[1] + seen(1)) / l[1],
        DcMachine::Shunt(_) => -r[1] / l[1],
        DcMachine::Series(_) | DcMachine::PermanentMagnet(_) => 0.0,
    };
    [armature, field]
}

/// Energy stored in the windings, J.
#[inline]
pub fn stored_energy_j(m: &DcMachine, armature_chopper: &Chopper, x: &[f64; 2]) -> f64 {
    let x = conducting(armature_chopper, x);
    match m {
        DcMachine::SeparatelyExcited(m) => {
            m.magnetic_energy_j(&SeparatelyExcitedState { armature_current_a: x[0], field_current_a: x[1] })
        }
        DcMachine::Shunt(m) => {
            m.magnetic_energy_j(&SeparatelyExcitedState { armature_current_a: x[0], field_current_a: x[1] })
        }
        DcMachine::Series(m) => m.magnetic_energy_j(&SeriesState { current_a: x[0] }),
        DcMachine::PermanentMagnet(m) => {
            m.magnetic_energy_j(&PermanentMagnetState { armature_current_a: x[0] })
        }
    }
}

/// A fifth of the fastest winding time constant, and `ω_c·Δt ≤ 0.2` for the discrete current
/// loops to behave like their continuous design, s.
pub fn recommended_dt_s(q: &DcQuasiStatic, c: &DcController) -> f64 {
    let (r, l) = dc_circuits(&q.machine, &[q.controller.max_armature_current_a, 0.0]);
    let tau = (l[0] / r[0]).min(if has_field_supply(&q.machine) { l[1] / r[1] } else { f64::INFINITY });
    let loop_dt = 0.2 / (2.0 * std::f64::consts::PI * c.current_loop_bandwidth_hz);
    (tau / 5.0).min(loop_dt).clamp(1e-6, 0.01)
}
