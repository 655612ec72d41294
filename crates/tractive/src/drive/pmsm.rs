//! The PMSM drive of the dynamic mode: the dq machine ([`crate::machines::pmsm::dq`]) behind an
//! averaged SVPWM inverter ([`crate::power::inverter`]), under field-oriented current control.
//!
//! ```text
//! every 1 ms:  T* → (i_d*, i_q*) = operating_point_for_torque(T*, ω, V_f)   MTPA / field weakening at the
//!              filtered bus voltage V_f, backed off to the largest feasible T* with P_dc within the
//!              battery's limits (foc.rs, quasi_static.rs)
//! every step:  (v_d*, v_q*) = PI_dq(i* − i) + decoupling(i*),  |v*| ≤ V_bus/√3      control/dq_current.rs gains
//!              held over the step (the inverter applies the reference: averaged, no ripple)
//! plant:       L_d·di_d/dt = v_d − R·i_d + ω_e·L_q·i_q,  L_q·di_q/dt = v_q − R·i_q − ω_e·(L_d·i_d + ψ)
//! bus:         P_dc = [1.5·(v_d·i_d + v_q·i_q) + P_inv(i, V_cmd)] through [converter]   (a power demand)
//! stored:      W = ½·1.5·(L_d·i_d² + L_q·i_q²)
//! ```
//!
//! The states are `i_d, i_q` (the simulation's two drive slots). Losses are booked as in the
//! quasi-static mode ([`crate::machines::pmsm_drive`]): copper, iron, friction and the inverter's
//! conduction and switching losses under "motor", `[converter]` under "converter". At steady
//! state the integrators hold `R·i*` and the currents equal the quasi-static operating point's,
//! so both modes give the same electrical power wherever the operating point does not depend on
//! the bus voltage (MTPA); in field weakening the dynamic mode's sagging bus asks for more `−i_d`.
//!
//! Step size: explicit RK4 on the windings wants `Δt ≤ τ/5` (τ = min(L_d, L_q)/R_s), the
//! discrete loops `ω_c·Δt ≤ 0.2`, and the decoupling, computed from currents sampled once per step,
//! `ω_e,max·Δt ≤ 1.5` at the drive's top speed ([`recommended_dt_s`]).

use super::{
    DriveCommand, DriveControlState, DriveEval, dq_state, feasible_fraction, filter_bus_voltage, ramped,
    reference_due, set_references,
};
use crate::control::{CurrentController, CurrentControllerState, Pi};
use crate::machines::PmsmQuasiStatic;
use crate::machines::pmsm::{Pmsm, PmsmInputs, PmsmState};
use crate::power::Converter;
use crate::power::inverter::linear_modulation_limit_v;
use crate::sim::step::Limits;

/// The share of the filtered bus voltage the references may use: field weakening keeps 5 % of
/// the inverter's voltage for the current loops (at 100 % they sit on the voltage limit in steady
/// state, d-axis priority leaves q uncontrolled, and a torque step then runs away).
pub const REFERENCE_VOLTAGE_FRACTION: f64 = 0.95;

/// Bisection steps of the torque back-off (2⁻¹⁶ of the request).
const BACK_OFF_STEPS: usize = 16;

/// The parts of a PMSM drive its controller reads.
pub struct PmsmDrive<'a> {
    /// Machine, limits, inverter, envelope.
    pub q: &'a PmsmQuasiStatic,
    /// The dq current loops.
    pub current_controller: &'a CurrentController,
    /// `[converter]`.
    pub converter: &'a Converter,
}

/// Current references `(i_d*, i_q*, T)` for shaft torque `t` at ω on a bus `v_ref`: the
/// quasi-static operating point of the largest feasible torque within the bus power limits, and
/// whether those limits backed it off (a little more torque, 1 % of the request, within the
/// machine's reach at `v_ref` but not the bus's).
fn references(
    d: &PmsmDrive<'_>,
    t: f64,
    w: f64,
    v_ref: f64,
    dc_power_limits_w: (f64, f64),
) -> ((f64, f64, f64), bool) {
    let q = d.q;
    let w = w.max(1e-3);
    let p_dc = |f: f64| q.electrical_power_at_w(w, f * t, v_ref).map(|p| d.converter.dc_power_w(p));
    // Not even zero torque within the bus limits (an empty battery): zero torque, the least the
    // drive can draw.
    let f = feasible_fraction(p_dc, t < 0.0, dc_power_limits_w, BACK_OFF_STEPS, None, false).unwrap_or(0.0);
    let bus_limited =
        f < 1.0 && p_dc((f + 0.01).min(1.0)).is_some_and(|p| !super::within_bus_limits(p, dc_power_limits_w));
    let refs = match q.machine.operating_point_for_torque(f * t, w, v_ref) {
        Some(op) => (op.d_current_a, op.q_current_a, op.shaft_torque_nm),
        None => {
            // No current holds the voltage even at zero torque (above the speed the bus allows):
            // the least-voltage d current, no torque.
            let r = q.machine.current_reference(0.0, w, v_ref);
            (r.d_current_a, r.q_current_a, 0.0)
        }
    };
    (refs, bus_limited)
}

/// Commanded dq currents `c` (A, peak phase) as references `(i_d*, i_q*, T)`: scaled down
/// together to the current limit `|i| ≤ I_max` where they exceed it; `T` the shaft torque they
/// give at ω. No MTPA, no field weakening, no bus power limit: the bench asks for these currents.
fn current_references(d: &PmsmDrive<'_>, c: [f64; 2], w: f64) -> (f64, f64, f64) {
    let m = &d.q.machine;
    let norm = c[0].hypot(c[1]);
    let k = if norm > m.max_current_a { m.max_current_a / norm } else { 1.0 };
    let (id, iq) = (k * c[0], k * c[1]);
    let st = PmsmState { d_current_a: id, q_current_a: iq };
    let o = m.outputs(&st, &PmsmInputs { d_voltage_v: 0.0, q_voltage_v: 0.0, speed_radps: w });
    (id, iq, o.shaft_torque_nm)
}

#[allow(clippy::too_many_arguments)]
/// The dq PI loops of [`CurrentController`] — its gains (`k_p = 2π·f_c·L`, `k_i = 2π·f_c·R_s`), its
/// d-axis-priority voltage limit `|v| ≤ V_bus/√3` and its conditional-integration anti-windup —
/// with the decoupling taken from the *reference* currents, `v_d,ff = −ω_e·L_q·i_q*`,
/// `v_q,ff = ω_e·(L_d·i_d* + ψ)`, instead of the measured ones. At steady state they are the same.
/// Under saturation in deep field weakening they are not: the measured-current decoupling puts
/// `ω_e·L_q·i_q` (1.9 V per A of i_q for the i3 set at 30 m/s) on the d axis, the d-axis priority
/// then takes the whole voltage, q loses control and the currents settle into a limit cycle of
/// ±600 A at any step size (test `pmsm_current_loops_recover_from_saturation_in_field_weakening`).
/// From references the loops recover; the price is a slowly decaying residual (≈ 1 % of the
/// current, time constant ≈ 0.3 s) after a saturating transient.
fn dq_loops(
    d: &PmsmDrive<'_>,
    s: &DriveControlState,
    i_ref: [f64; 2],
    x: &[f64; 2],
    speed_radps: f64,
    v_bus: f64,
    dt_s: f64,
) -> (CurrentControllerState, f64, f64) {
    let m = &d.q.machine;
    let we = m.electrical_speed_radps(speed_radps);
    let ff_d = -we * m.q_inductance_h * i_ref[1];
    let ff_q = we * (m.d_inductance_h * i_ref[0] + m.flux_linkage_wb);
    let v_max = linear_modulation_limit_v(v_bus);
    let st = dq_state(s);
    let cc = d.current_controller;
    let pi_d = Pi { u_min: -v_max, u_max: v_max, ..cc.d };
    let (v_d, sd) = pi_d.step(&st.d, i_ref[0] - x[0], ff_d, dt_s);
    let vq_max = (v_max * v_max - v_d * v_d).max(0.0).sqrt();
    let pi_q = Pi { u_min: -vq_max, u_max: vq_max, ..cc.q };
    let (v_q, sq) = pi_q.step(&st.q, i_ref[1] - x[1], ff_q, dt_s);
    (CurrentControllerState { d: sd, q: sq }, v_d, v_q)
}

#[allow(clippy::too_many_arguments)]
/// One control step: references when due, then the dq current loops at the actual bus voltage.
#[inline]
pub fn control(
    d: &PmsmDrive<'_>,
    s: &DriveControlState,
    x: &[f64; 2],
    torque_nm: f64,
    current_ref_a: Option<[f64; 2]>,
    speed_radps: f64,
    bus_voltage_v: f64,
    dc_power_limits_w: (f64, f64),
    dt_s: f64,
) -> (DriveControlState, DriveCommand) {
    let v_bus = bus_voltage_v.max(1e-3);
    let mut next = *s;
    filter_bus_voltage(&mut next, v_bus, dt_s);
    let (due, since) = reference_due(s, dt_s);
    next.since_reference_s = since;
    if due {
        let ((id, iq, t), bus_limited) = match current_ref_a {
            Some(c) => (current_references(d, c, speed_radps), false),
            None => {
                let v_ref = REFERENCE_VOLTAGE_FRACTION * next.bus_voltage_filtered_v;
                references(d, torque_nm, speed_radps, v_ref, dc_power_limits_w)
            }
        };
        set_references(&mut next, [id, iq], [0.0; 2], t);
        next.reference_bus_limited = bus_limited;
    }
    // Flagged until the next references, as the DC drive's.
    let limits = if next.reference_bus_limited { Limits::BATTERY } else { Limits::default() };
    let (i_ref, _) = ramped(&next);
    let (cs, vd, vq) = dq_loops(d, s, i_ref, x, speed_radps, v_bus, dt_s);
    next.integral = [cs.d.integral, cs.q.integral];
    // The loops keep |v*| within V_bus/√3 (the inverter's linear range).
    let v_max = linear_modulation_limit_v(v_bus);
    (
        next,
        DriveCommand {
            torque_nm: next.reference_torque_nm,
            duty: [vd / v_max, vq / v_max],
            voltage_v: [vd, vq],
            bus_voltage_v: v_bus,
            limits,
        },
    )
}

/// Terminal power plus inverter loss, W.
#[inline]
fn electrical_power_w(q: &PmsmQuasiStatic, x: &[f64; 2], cmd: &DriveCommand) -> f64 {
    1.5 * (cmd.voltage_v[0] * x[0] + cmd.voltage_v[1] * x[1])
        + q.inverter_loss_w(x[0], x[1], cmd.bus_voltage_v)
}

/// The DC-bus power of the drive, W.
#[inline]
pub fn dc_power_w(q: &PmsmQuasiStatic, converter: &Converter, x: &[f64; 2], cmd: &DriveCommand) -> f64 {
    converter.dc_power_w(electrical_power_w(q, x, cmd))
}

/// Derivatives and power balance of the PMSM drive.
#[inline]
pub fn evaluate(
    q: &PmsmQuasiStatic,
    converter: &Converter,
    x: &[f64; 2],
    cmd: &DriveCommand,
    speed_radps: f64,
) -> DriveEval {
    let m = &q.machine;
    let st = PmsmState { d_current_a: x[0], q_current_a: x[1] };
    let u = PmsmInputs { d_voltage_v: cmd.voltage_v[0], q_voltage_v: cmd.voltage_v[1], speed_radps };
    let dx = m.derivatives(&st, &u);
    let o = m.outputs(&st, &u);
    let p_inv = q.inverter_loss_w(x[0], x[1], cmd.bus_voltage_v);
    let p_e = o.power.input_w + p_inv;
    let p_dc = converter.dc_power_w(p_e);
    let pw = &o.power;
    DriveEval {
        dx: [dx.d_current_a, dx.q_current_a],
        shaft_torque_nm: o.shaft_torque_nm,
        dc_power_w: p_dc,
        converter_loss_w: p_dc - p_e,
        motor_loss_w: pw.copper_loss_w + pw.iron_loss_w + pw.friction_loss_w + p_inv,
        electrical_power_w: p_e,
        current_a: *x,
        electromagnetic_torque_nm: o.electromagnetic_torque_nm,
        friction_torque_nm: o.electromagnetic_torque_nm - o.shaft_torque_nm,
        terminal_voltage_v: cmd.voltage_v,
    }
}

/// `½·1.5·(L_d·i_d² + L_q·i_q²)`, J.
#[inline]
pub fn stored_energy_j(m: &Pmsm, x: &[f64; 2]) -> f64 {
    m.stored_energy_j(&PmsmState { d_current_a: x[0], q_current_a: x[1] })
}

/// `min(τ/5, 0.2/ω_c, 1.5/ω_e,max)`, s (see the module header).
pub fn recommended_dt_s(q: &PmsmQuasiStatic, c: &CurrentController) -> f64 {
    let m = &q.machine;
    let tau = m.d_inductance_h.min(m.q_inductance_h) / m.stator_resistance_ohm;
    let loop_dt = 0.2 / (2.0 * std::f64::consts::PI * c.bandwidth_hz);
    let we_max = m.electrical_speed_radps(m.max_speed_radps);
    (tau / 5.0).min(loop_dt).min(1.5 / we_max.max(1e-9)).clamp(1e-7, 0.01)
}
