//! A PMSM's dq current controller: two PI loops ([`super::pi`]) with decoupling feed-forward
//! and the inverter's voltage limit, as a plain-data state advanced by [`CurrentController::update`].
//! The machine it controls is [`crate::machines::pmsm::dq`]; the dynamic drive that runs it,
//! [`crate::drive::pmsm`].
//!
//! ```text
//! v_d* = PI_d(i_d* − i_d) − ω_e·L_q·i_q                 |v_d*| ≤ V_max
//! v_q* = PI_q(i_q* − i_q) + ω_e·(L_d·i_d + ψ)           |v_q*| ≤ √(V_max² − v_d*²)   (d-axis priority)
//! k_p = 2π·f_c·L,  k_i = 2π·f_c·R_s                      per axis (L = L_d or L_q)
//! ```
//!
//! With exact feed-forward each axis is `L·di/dt + R·i = PI(e)`, and the gains above cancel
//! the plant pole: the closed loop is first order, `i/i* = ω_c/(s + ω_c)`, `ω_c = 2π·f_c`
//! (technical optimum / internal-model tuning). Anti-windup by conditional integration (the PI's
//! own). The sampled loop behaves so while `ω_c·Δt ≪ 1`. The voltage limit `V_max = V_dc/√3` is
//! the SVPWM linear range (`power/inverter.rs`); the limits change every step with the bus, so
//! the PIs are copied with the step's limits (no allocation).

use super::pi::{Pi, PiState};
use crate::machines::pmsm::Pmsm;
use crate::params::{self, ParamError};
use crate::power::inverter::linear_modulation_limit_v;

/// The two current loops of a PMSM drive. `Copy`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CurrentController {
    /// d-axis PI (its output limits are replaced each step by the voltage limit).
    pub d: Pi,
    /// q-axis PI (likewise).
    pub q: Pi,
    /// The closed-loop bandwidth the gains are tuned for, Hz.
    pub bandwidth_hz: f64,
    pole_pairs: f64,
    d_inductance_h: f64,
    q_inductance_h: f64,
    flux_linkage_wb: f64,
}

/// The integrators of both loops.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct CurrentControllerState {
    /// d-axis integrator.
    pub d: PiState,
    /// q-axis integrator.
    pub q: PiState,
}

/// What the controller reads each step.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct CurrentControlInputs {
    /// i_d*, A.
    pub d_current_ref_a: f64,
    /// i_q*, A.
    pub q_current_ref_a: f64,
    /// Measured i_d, A.
    pub d_current_a: f64,
    /// Measured i_q, A.
    pub q_current_a: f64,
    /// Mechanical speed ω_m, rad/s.
    pub speed_radps: f64,
    /// DC-bus voltage, V.
    pub dc_voltage_v: f64,
}

/// The voltage references for the inverter.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct CurrentControlOutput {
    /// v_d*, V.
    pub d_voltage_ref_v: f64,
    /// v_q*, V.
    pub q_voltage_ref_v: f64,
    /// Either loop hit the voltage limit this step.
    pub saturated: bool,
}

impl CurrentController {
    /// Gains for a closed-loop bandwidth `f_c` (Hz, > 0) on `machine`.
    pub fn new(machine: &Pmsm, bandwidth_hz: f64) -> Result<Self, ParamError> {
        let bandwidth_hz = params::positive("motor.current_loop_bandwidth_hz", bandwidth_hz)?;
        let wc = 2.0 * std::f64::consts::PI * bandwidth_hz;
        let r = machine.stator_resistance_ohm;
        Ok(Self {
            d: Pi::new("motor.current_loop.d", wc * machine.d_inductance_h, wc * r, -1.0, 1.0)?,
            q: Pi::new("motor.current_loop.q", wc * machine.q_inductance_h, wc * r, -1.0, 1.0)?,
            bandwidth_hz,
            pole_pairs: f64::from(machine.pole_pairs),
            d_inductance_h: machine.d_inductance_h,
            q_inductance_h: machine.q_inductance_h,
            flux_linkage_wb: machine.flux_linkage_wb,
        })
    }

    /// From the machine's `current_loop_bandwidth_hz` key (an error names it when absent).
    pub fn from_machine(machine: &Pmsm) -> Result<Self, ParamError> {
        let f = machine.current_loop_bandwidth_hz.ok_or_else(|| {
            ParamError::invalid("motor.current_loop_bandwidth_hz", "is required for the dynamic mode")
        })?;
        Self::new(machine, f)
    }

    /// One controller step of length `dt_s`: the voltage references and the advanced integrators.
    #[inline]
    pub fn update(
        &self,
        s: &CurrentControllerState,
        u: &CurrentControlInputs,
        dt_s: f64,
    ) -> (CurrentControllerState, CurrentControlOutput) {
        let v_max = linear_modulation_limit_v(u.dc_voltage_v);
        let we = self.pole_pairs * u.speed_radps;
        let ff_d = -we * self.q_inductance_h * u.q_current_a;
        let ff_q = we * (self.d_inductance_h * u.d_current_a + self.flux_linkage_wb);
        let (e_d, e_q) = (u.d_current_ref_a - u.d_current_a, u.q_current_ref_a - u.q_current_a);

        let pi_d = Pi { u_min: -v_max, u_max: v_max, ..self.d };
        let raw_d = pi_d.kp * e_d + s.d.integral + ff_d;
        let (v_d, d) = pi_d.step(&s.d, e_d, ff_d, dt_s);
        let vq_max = (v_max * v_max - v_d * v_d).max(0.0).sqrt();
        let pi_q = Pi { u_min: -vq_max, u_max: vq_max, ..self.q };
        let raw_q = pi_q.kp * e_q + s.q.integral + ff_q;
        let (v_q, q) = pi_q.step(&s.q, e_q, ff_q, dt_s);
        let saturated = raw_d.abs() > v_max || raw_q.abs() > vq_max;
        (
            CurrentControllerState { d, q },
            CurrentControlOutput { d_voltage_ref_v: v_d, q_voltage_ref_v: v_q, saturated },
        )
    }
}
