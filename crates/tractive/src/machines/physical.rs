//! Physical machine models (the DC machines of [`super::dc`]) in the quasi-static mode: the
//! torque–speed envelope and the electrical power both come from the machine's own steady-state
//! equations (`operating_point_for_torque`) under the motor controller's limits, so the
//! quasi-static and the dynamic mode share one parameter set and one loss model (STYLE §4).
//! The PMSM counterpart is [`super::pmsm_drive`]; both take their limits as
//! [`ControllerLimits`], plain numbers — `[motor_controller]` itself, its validation and what
//! only the dynamic drive uses (current loops, choppers, time ratings, 000's Alltrax duty law)
//! belong to the controller (`control/motor_controller.rs`).
//!
//! The envelope is tabulated once at validation: for 64 speeds from standstill to the
//! controller's top speed, the largest motoring and generating shaft torque the operating point
//! allows, found by bisection. Supply voltage: the battery's open-circuit voltage at its initial
//! SOC, times the converter's highest duty (1) — a quasi-static simplification; the dynamic mode
//! applies the actual terminal voltage.

use super::dc::{DcLimits, DcMachine};
use super::tabulated::TabulatedEnvelope;
use crate::numeric::bisect::bisect;
use crate::params::ParamError;

/// The limits a controller holds a physical machine to (`[motor_controller]`'s limit keys, in SI).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControllerLimits {
    /// Armature (or series, or phase-peak) current limit, A.
    pub max_armature_current_a: f64,
    /// The field current held below base speed and the most the field may take, A (0 where the
    /// model has no separate field).
    pub max_field_current_a: f64,
    /// Top speed, rad/s.
    pub max_speed_radps: f64,
    /// Base speed, rad/s (`f64::INFINITY` when not given): field weakening above it.
    pub base_speed_radps: f64,
}

/// A DC machine with its controller limits and tabulated envelope.
#[derive(Debug, Clone, PartialEq)]
pub struct DcQuasiStatic {
    /// The machine.
    pub machine: DcMachine,
    /// The controller's limits.
    pub controller: ControllerLimits,
    /// The supply limits used by the quasi-static mode.
    pub limits: DcLimits,
    envelope: TabulatedEnvelope,
}

impl DcQuasiStatic {
    /// Tabulates the envelope of `machine` under `controller` at supply voltage `supply_v`.
    pub fn new(machine: DcMachine, controller: ControllerLimits, supply_v: f64) -> Result<Self, ParamError> {
        if !matches!(machine, DcMachine::SeparatelyExcited(_) | DcMachine::Shunt(_)) {
            // No separate field supply: the field limit is unused.
        } else if controller.max_field_current_a <= 0.0 {
            return Err(ParamError::invalid(
                "motor_controller.max_field_current_a",
                "a wound-field machine needs the field current limit (001: 10 A)",
            ));
        }
        if controller.base_speed_radps.is_finite() && !matches!(machine, DcMachine::SeparatelyExcited(_)) {
            return Err(ParamError::invalid(
                "motor_controller.base_speed_rpm",
                "field weakening above a base speed needs a separately excited machine \
                 (model = \"separately_excited_dc\"): leave the key out",
            ));
        }
        let limits = DcLimits {
            max_voltage_v: supply_v,
            max_armature_current_a: controller.max_armature_current_a,
            max_field_current_a: controller.max_field_current_a,
            base_speed_radps: controller.base_speed_radps,
        };
        let feasible = |t: f64, w: f64| machine.operating_point_for_torque(t, w, &limits).is_some();
        // The largest feasible torque magnitude in direction `sign`: doubled until infeasible,
        // then bisected (60 steps).
        let limit = |w: f64, sign: f64| -> f64 {
            let mut hi = 1.0;
            let mut n = 0;
            while feasible(sign * hi, w) && n < 40 {
                hi *= 2.0;
                n += 1;
            }
            if !feasible(sign * 1e-9, w) {
                return 0.0;
            }
            bisect(|x| feasible(sign * x, w), 0.0, hi, 60).0
        };
        let envelope = TabulatedEnvelope::tabulate(
            controller.max_speed_radps,
            supply_v,
            |w| limit(w, 1.0),
            |w| limit(w, -1.0),
        )?;
        Ok(Self { envelope, machine, controller, limits })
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

    /// Electrical input power for shaft torque `t` at ω, W (just outside the tabulated envelope:
    /// [`TabulatedEnvelope::power_near_envelope`]).
    #[inline]
    pub fn electrical_power_w(&self, speed_radps: f64, torque_nm: f64) -> f64 {
        self.envelope.power_near_envelope(speed_radps, torque_nm, |w, t| {
            self.machine.operating_point_for_torque(t, w, &self.limits).map(|op| op.power.electrical_input_w)
        })
    }
}
