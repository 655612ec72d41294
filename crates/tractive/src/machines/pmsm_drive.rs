//! The PMSM drive — machine ([`super::pmsm`]), its controller's limits (`[motor_controller]`,
//! [`ControllerLimits`]) and its averaged inverter (`[motor_controller.inverter]`, optional) — as
//! the quasi-static mode sees it: a torque–speed envelope tabulated at the supply voltage and the electrical power of a
//! steady operating point. The dynamic drive (`drive`) uses the same machine, limits
//! and inverter, so both modes share one parameter set and one loss model (STYLE §4).
//!
//! ```text
//! I_max = min(motor.max_phase_current_peak_a, motor_controller.max_armature_current_a)   peak phase
//! ω_max = min(motor.max_speed_rpm, motor_controller.max_speed_rpm)
//! T_max(ω), T_regen(ω):  max_shaft_torque_nm / max_regen_shaft_torque_nm at V_supply   (foc.rs)
//! P_e(T, ω) = P_in(op) + P_inv(i_d, i_q, V_supply)                                    op = operating_point_for_torque
//!           = P_cu + P_fe + P_f + P_inv + T·ω
//! ```
//!
//! `P_e` is what the drive takes at its DC terminals before `[converter]` (set its efficiency to 1
//! when the inverter's losses are given, or it counts twice). Since the quasi-static step books
//! one machine power, the inverter's loss is booked with the motor's in both modes. Without an
//! inverter the inverter is ideal (`P_inv = 0`).
//!
//! The envelope is tabulated once at validation at 64 speeds from standstill to `ω_max`
//! (standstill evaluated at 1e-3 rad/s, inside friction's smoothing band) at the supply voltage —
//! the battery's open-circuit voltage at its initial SOC, with the SVPWM limit `V_dc/√3`; the
//! dynamic mode applies the actual bus voltage. Just beyond the tabulated curve (linear
//! interpolation of a concave curve can promise a little more than the machine gives) the power of
//! the nearest feasible point is scaled, which keeps the loss positive.

use super::physical::ControllerLimits;
use super::pmsm::Pmsm;
use super::tabulated::TabulatedEnvelope;
use crate::params::{self, ParamError};
use crate::power::inverter::Inverter;

/// A PMSM with its controller limits, inverter and tabulated envelope.
#[derive(Debug, Clone, PartialEq)]
pub struct PmsmQuasiStatic {
    /// The machine, with `max_current_a` and `max_speed_radps` already lowered to the
    /// controller's limits.
    pub machine: Pmsm,
    /// The controller's limits.
    pub controller: ControllerLimits,
    /// The inverter (`None`: ideal).
    pub inverter: Option<Inverter>,
    /// Bus voltage of the quasi-static mode, V.
    pub supply_v: f64,
    envelope: TabulatedEnvelope,
}

impl PmsmQuasiStatic {
    /// Applies the controller's limits to `machine` and tabulates the envelope at `supply_v`.
    pub fn new(
        machine: Pmsm,
        controller: ControllerLimits,
        inverter: Option<Inverter>,
        supply_v: f64,
    ) -> Result<Self, ParamError> {
        let supply_v = params::positive("battery (supply voltage)", supply_v)?;
        let mut m = machine;
        m.max_current_a = m.max_current_a.min(controller.max_armature_current_a);
        m.max_speed_radps = m.max_speed_radps.min(controller.max_speed_radps);
        let envelope = TabulatedEnvelope::tabulate(
            m.max_speed_radps,
            supply_v,
            |w| m.max_shaft_torque_nm(w, supply_v),
            |w| m.max_regen_shaft_torque_nm(w, supply_v),
        )?;
        Ok(Self { machine: m, controller, inverter, supply_v, envelope })
    }

    /// Largest motoring shaft torque at ω, N·m (0 above top speed).
    #[inline]
    pub fn max_motoring_torque_nm(&self, speed_radps: f64) -> f64 {
        self.envelope.max_motoring_torque_nm(speed_radps)
    }

    /// Largest generating shaft torque (magnitude) at ω, N·m (0 above top speed).
    #[inline]
    pub fn max_regen_torque_nm(&self, speed_radps: f64) -> f64 {
        self.envelope.max_regen_torque_nm(speed_radps)
    }

    /// The peak of the motoring envelope, N·m, and of T·ω, W.
    pub fn peaks(&self) -> (f64, f64) {
        self.envelope.peaks()
    }

    /// The peak of the generating envelope, N·m, and of T·ω, W.
    pub fn regen_peaks(&self) -> (f64, f64) {
        self.envelope.regen_peaks()
    }

    /// Inverter losses at dq currents (peak phase) on a bus `V_dc`, W (0 for an ideal inverter).
    #[inline]
    pub fn inverter_loss_w(&self, d_current_a: f64, q_current_a: f64, dc_voltage_v: f64) -> f64 {
        self.inverter.map_or(0.0, |inv| inv.losses(d_current_a, q_current_a, dc_voltage_v).total_w())
    }

    /// The drive's electrical power for shaft torque `t` at ω on a bus `V_dc`, W — terminal
    /// power plus inverter loss — or `None` where the limits do not allow the torque.
    #[inline]
    pub fn electrical_power_at_w(&self, speed_radps: f64, torque_nm: f64, dc_voltage_v: f64) -> Option<f64> {
        let op = self.machine.operating_point_for_torque(torque_nm, speed_radps, dc_voltage_v)?;
        Some(op.power.input_w + self.inverter_loss_w(op.d_current_a, op.q_current_a, dc_voltage_v))
    }

    /// The electrical power for shaft torque `t` at ω at the supply voltage, W (the quasi-static
    /// mode; just outside the tabulated envelope: [`TabulatedEnvelope::power_near_envelope`]).
    #[inline]
    pub fn electrical_power_w(&self, speed_radps: f64, torque_nm: f64) -> f64 {
        self.envelope.power_near_envelope(speed_radps, torque_nm, |w, t| {
            self.electrical_power_at_w(w, t, self.supply_v)
        })
    }
}
