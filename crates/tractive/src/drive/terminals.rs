//! A machine fed at its terminals by prescribed voltages: the laboratory set-up of 000's
//! no-load runs (armature and field on their own supplies) and of 002's identification tests (the
//! PM DC motor on a bench supply). No converter and no controller stand between the inputs and
//! the windings, so the machine's own equations are all there is:
//!
//! - DC machines ([`crate::machines::dc`]): `v_a = R_a·i_a + L_a·di_a/dt + K·ω`,
//!   `v_f = R_f·i_f + L_f·di_f/dt` (001 eq. 3–5, 002 eq. 12); a series or shunt machine takes
//!   one supply voltage;
//! - the PMSM ([`crate::machines::pmsm`]): the dq voltages `v_d`, `v_q` in the rotor frame
//!   (004 eq. 3–4, amplitude-invariant).
//!
//! The supplies are ideal: they deliver `Σ v·i` whatever the sign (a four-quadrant laboratory
//! source), booked as the plant's terminal input energy.

use super::DriveEval;
use crate::machines::dc::{
    DcInputs, DcMachine, PermanentMagnetState, SeparatelyExcitedInputs, SeparatelyExcitedState, SeriesState,
};
use crate::machines::pmsm::{Pmsm, PmsmInputs, PmsmState};

/// A machine on prescribed terminal voltages.
#[derive(Debug, Clone, PartialEq)]
pub enum TerminalMachine {
    /// A DC machine: `voltage_v = [armature (or supply), field]`.
    Dc(Box<DcMachine>),
    /// A PMSM: `voltage_v = [v_d, v_q]`.
    Pmsm(Pmsm),
}

impl TerminalMachine {
    /// Derivatives and power balance for winding states `x` and terminal voltages `v` at shaft
    /// speed ω (rad/s).
    #[inline]
    pub fn evaluate(&self, x: &[f64; 2], v: [f64; 2], speed_radps: f64) -> DriveEval {
        match self {
            TerminalMachine::Dc(m) => {
                let (dx, o) = match m.as_ref() {
                    DcMachine::SeparatelyExcited(m) => {
                        let s = SeparatelyExcitedState { armature_current_a: x[0], field_current_a: x[1] };
                        let u = SeparatelyExcitedInputs {
                            armature_voltage_v: v[0],
                            field_voltage_v: v[1],
                            speed_radps,
                        };
                        let (d, o) = m.evaluate(&s, &u);
                        ([d.armature_current_a, d.field_current_a], o)
                    }
                    DcMachine::Shunt(m) => {
                        let s = SeparatelyExcitedState { armature_current_a: x[0], field_current_a: x[1] };
                        let (d, o) = m.evaluate(&s, &DcInputs { voltage_v: v[0], speed_radps });
                        ([d.armature_current_a, d.field_current_a], o)
                    }
                    DcMachine::Series(m) => {
                        let s = SeriesState { current_a: x[0] };
                        let u = DcInputs { voltage_v: v[0], speed_radps };
                        ([m.derivatives(&s, &u).current_a, 0.0], m.outputs(&s, &u))
                    }
                    DcMachine::PermanentMagnet(m) => {
                        let s = PermanentMagnetState { armature_current_a: x[0] };
                        let u = DcInputs { voltage_v: v[0], speed_radps };
                        ([m.derivatives(&s, &u).armature_current_a, 0.0], m.outputs(&s, &u))
                    }
                };
                let p = &o.power;
                DriveEval {
                    dx,
                    shaft_torque_nm: o.shaft_torque_nm,
                    dc_power_w: p.electrical_input_w,
                    converter_loss_w: 0.0,
                    motor_loss_w: p.losses_w(),
                    electrical_power_w: p.electrical_input_w,
                    current_a: match m.as_ref() {
                        DcMachine::Series(_) | DcMachine::PermanentMagnet(_) => [x[0], 0.0],
                        _ => *x,
                    },
                    electromagnetic_torque_nm: o.electromagnetic_torque_nm,
                    friction_torque_nm: o.friction_torque_nm,
                    terminal_voltage_v: match m.as_ref() {
                        DcMachine::SeparatelyExcited(_) => v,
                        _ => [v[0], 0.0],
                    },
                }
            }
            TerminalMachine::Pmsm(m) => {
                let st = PmsmState { d_current_a: x[0], q_current_a: x[1] };
                let u = PmsmInputs { d_voltage_v: v[0], q_voltage_v: v[1], speed_radps };
                let dx = m.derivatives(&st, &u);
                let o = m.outputs(&st, &u);
                let pw = &o.power;
                DriveEval {
                    dx: [dx.d_current_a, dx.q_current_a],
                    shaft_torque_nm: o.shaft_torque_nm,
                    dc_power_w: pw.input_w,
                    converter_loss_w: 0.0,
                    motor_loss_w: pw.copper_loss_w + pw.iron_loss_w + pw.friction_loss_w,
                    electrical_power_w: pw.input_w,
                    current_a: *x,
                    electromagnetic_torque_nm: o.electromagnetic_torque_nm,
                    friction_torque_nm: o.electromagnetic_torque_nm - o.shaft_torque_nm,
                    terminal_voltage_v: v,
                }
            }
        }
    }

    /// Energy in the winding inductances, J.
    pub fn stored_energy_j(&self, x: &[f64; 2]) -> f64 {
        match self {
            TerminalMachine::Dc(m) => match m.as_ref() {
                DcMachine::SeparatelyExcited(m) => m.magnetic_energy_j(&SeparatelyExcitedState {
                    armature_current_a: x[0],
                    field_current_a: x[1],
                }),
                DcMachine::Shunt(m) => m.magnetic_energy_j(&SeparatelyExcitedState {
                    armature_current_a: x[0],
                    field_current_a: x[1],
                }),
                DcMachine::Series(m) => m.magnetic_energy_j(&SeriesState { current_a: x[0] }),
                DcMachine::PermanentMagnet(m) => {
                    m.magnetic_energy_j(&PermanentMagnetState { armature_current_a: x[0] })
                }
            },
            TerminalMachine::Pmsm(m) => {
                m.stored_energy_j(&PmsmState { d_current_a: x[0], q_current_a: x[1] })
            }
        }
    }

    /// A fifth of the fastest winding time constant, s (explicit RK4 on the windings).
    pub fn recommended_dt_s(&self) -> f64 {
        let tau = match self {
            TerminalMachine::Dc(m) => match m.as_ref() {
                DcMachine::SeparatelyExcited(m) => {
                    let (r, l) = m.armature().resistance_inductance(0.0);
                    (l / r).min(m.field_inductance_h() / m.field_resistance_ohm())
                }
                DcMachine::Shunt(s) => {
                    let m = s.machine();
                    let (r, l) = m.armature().resistance_inductance(0.0);
                    (l / r).min(m.field_inductance_h() / m.field_resistance_ohm())
                }
                DcMachine::Series(m) => m.total_inductance_h() / m.total_resistance_ohm(),
                DcMachine::PermanentMagnet(m) => m.inductance_h() / m.resistance_ohm(),
            },
            TerminalMachine::Pmsm(m) => m.d_inductance_h.min(m.q_inductance_h) / m.stator_resistance_ohm,
        };
        (tau / 5.0).clamp(1e-7, 1e-3)
    }

    /// The supply voltages this machine takes, by input name: `[first, second]` (`None`: unused).
    pub fn voltage_inputs(&self) -> [Option<&'static str>; 2] {
        match self {
            TerminalMachine::Dc(m) => match m.as_ref() {
                DcMachine::SeparatelyExcited(_) => [Some("armature_voltage_v"), Some("field_voltage_v")],
                DcMachine::PermanentMagnet(_) => [Some("armature_voltage_v"), None],
                _ => [Some("voltage_v"), None],
            },
            TerminalMachine::Pmsm(_) => [Some("d_voltage_v"), Some("q_voltage_v")],
        }
    }
}
