//! Physical machine models (the DC machines of [`super::dc`]) in the quasi-static mode: the
//! torque–speed envelope and the electrical power both come from the machine's own steady-state
//! equations (`operating_point_for_torque`) under the motor controller's limits, so the
//! quasi-static and the dynamic mode share one parameter set and one loss model (STYLE §4).
//! The PMSM counterpart is [`super::pmsm_drive`]; both take `[motor_controller]` from here.
//!
//! The envelope is tabulated once at validation: for 64 speeds from standstill to the
//! controller's top speed, the largest motoring and generating shaft torque the operating point
//! allows, found by bisection. Supply voltage: the battery's open-circuit voltage at its initial
//! SOC, times the converter's highest duty (1) — a quasi-static simplification; the dynamic mode
//! applies the actual terminal voltage.
//!
//! `[motor_controller]` also carries three optional sub-tables, each used by the dynamic mode
//! only (the quasi-static mode has no pedal law, no thermal history and books an inverter's
//! losses through [`super::pmsm_drive`]):
//! - `[motor_controller.current_limit]` — the controller's time ratings
//!   ([`crate::power::current_limit`]); DC drives clamp their armature-current reference to it;
//! - `[motor_controller.alltrax]` — 000's empirical Alltrax DC-X duty law
//!   ([`crate::control::alltrax`]) instead of torque control; separately excited machines only;
//! - `[motor_controller.inverter]` — the averaged inverter of a PMSM ([`crate::power::inverter`]).

use serde::{Deserialize, Serialize};

use super::dc::{DcLimits, DcMachine};
use super::tabulated::TabulatedEnvelope;
use crate::control::alltrax::{Alltrax, AlltraxConfig};
use crate::numeric::bisect::bisect;
use crate::params::{self, ParamError};
use crate::power::current_limit::{CurrentLimit, CurrentLimitConfig};
use crate::power::inverter::InverterConfig;
use crate::power::{Chopper, ChopperConfig};
use crate::units::rpm_to_radps;

/// `[motor_controller]`: the controller limits and current-loop tuning of a physical machine.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct MotorControllerConfig {
    /// Armature (or series, or phase-peak) current limit, A.
    pub max_armature_current_a: f64,
    /// Separately excited / shunt: field current held below base speed, and the most the field may
    /// take, A (001: 10 A). Other models: leave out.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_field_current_a: Option<f64>,
    /// Top speed of the drive, rpm.
    pub max_speed_rpm: f64,
    /// Separately excited only: base speed, rpm, in (0, `max_speed_rpm`]. Above it the controller
    /// weakens the field to hold the back-EMF at its base-speed value, `K(I_f)·ω = K_max·ω_base`
    /// (001 §II.C: 2000 rpm, field 10 A below it). Absent: the field is weakened only where the
    /// supply voltage requires it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub base_speed_rpm: Option<f64>,
    /// Bandwidth of the PI current loops of the dynamic mode, Hz (default 200 Hz; a PMSM may
    /// give it in `[motor]` instead).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub current_loop_bandwidth_hz: Option<f64>,
    /// `[motor_controller.current_limit]`: time-rated current limit (dynamic mode, DC drives);
    /// absent: `max_armature_current_a` at any time.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub current_limit: Option<CurrentLimitConfig>,
    /// `[motor_controller.armature_chopper]`: the armature (or series-winding) chopper of a DC
    /// drive (dynamic mode); absent: an ideal averaged chopper at 18 kHz (000's Alltrax DC-X).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub armature_chopper: Option<ChopperConfig>,
    /// `[motor_controller.field_chopper]`: a separately excited machine's field chopper (one
    /// quadrant); absent: ideal, averaged, 18 kHz.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub field_chopper: Option<ChopperConfig>,
    /// `[motor_controller.alltrax]`: 000's empirical controller — armature duty from the throttle,
    /// field duty from the armature current (dynamic mode, separately excited machines);
    /// absent: torque control with PI current loops.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub alltrax: Option<AlltraxConfig>,
    /// `[motor_controller.inverter]`: the averaged inverter's losses (PMSM only); absent: ideal.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub inverter: Option<InverterConfig>,
}

/// Validated controller limits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MotorController {
    /// A.
    pub max_armature_current_a: f64,
    /// A (0 where the model has no separate field).
    pub max_field_current_a: f64,
    /// rad/s.
    pub max_speed_radps: f64,
    /// Base speed, rad/s (`f64::INFINITY` when not given): field weakening above it.
    pub base_speed_radps: f64,
    /// Hz.
    pub current_loop_bandwidth_hz: f64,
    /// The time-rated current limit, if any.
    pub current_limit: Option<CurrentLimit>,
    /// `[motor_controller.armature_chopper]`, if given.
    pub armature_chopper: Option<Chopper>,
    /// `[motor_controller.field_chopper]`, if given.
    pub field_chopper: Option<Chopper>,
}

/// The same error with `prefix` before its dotted key (sub-tables validated on their own).
pub(crate) fn prefixed(prefix: &str, e: ParamError) -> ParamError {
    match e {
        ParamError::OutOfRange { field, value, allowed } => {
            ParamError::OutOfRange { field: format!("{prefix}{field}"), value, allowed }
        }
        ParamError::NotFinite { field } => ParamError::NotFinite { field: format!("{prefix}{field}") },
        ParamError::Invalid { field, message } => {
            ParamError::Invalid { field: format!("{prefix}{field}"), message }
        }
    }
}

impl MotorController {
    /// Validates `[motor_controller]`.
    pub fn from_config(c: &MotorControllerConfig) -> Result<Self, ParamError> {
        let max_speed_rpm = params::positive("motor_controller.max_speed_rpm", c.max_speed_rpm)?;
        let base_speed_radps = match c.base_speed_rpm {
            None => f64::INFINITY,
            Some(v) => {
                let key = "motor_controller.base_speed_rpm";
                if !v.is_finite() {
                    return Err(ParamError::NotFinite { field: key.to_owned() });
                }
                if !(v > 0.0 && v <= max_speed_rpm) {
                    return Err(ParamError::OutOfRange {
                        field: key.to_owned(),
                        value: v,
                        allowed: format!("(0, max_speed_rpm = {max_speed_rpm}]"),
                    });
                }
                rpm_to_radps(v)
            }
        };
        Ok(Self {
            max_armature_current_a: params::positive(
                "motor_controller.max_armature_current_a",
                c.max_armature_current_a,
            )?,
            max_field_current_a: match c.max_field_current_a {
                Some(v) => params::positive("motor_controller.max_field_current_a", v)?,
                None => 0.0,
            },
            max_speed_radps: rpm_to_radps(max_speed_rpm),
            base_speed_radps,
            current_loop_bandwidth_hz: params::within(
                "motor_controller.current_loop_bandwidth_hz",
                c.current_loop_bandwidth_hz.unwrap_or(200.0),
                0.1,
                1e5,
            )?,
            current_limit: c
                .current_limit
                .as_ref()
                .map(|l| CurrentLimit::from_config(l).map_err(|e| prefixed("motor_controller.", e)))
                .transpose()?,
            armature_chopper: c
                .armature_chopper
                .as_ref()
                .map(|ch| Chopper::from_config(ch, "motor_controller.armature_chopper"))
                .transpose()?,
            field_chopper: c
                .field_chopper
                .as_ref()
                .map(|ch| Chopper::from_config(ch, "motor_controller.field_chopper"))
                .transpose()?,
        })
    }
}

/// A DC machine with its controller limits and tabulated envelope.
#[derive(Debug, Clone, PartialEq)]
pub struct DcQuasiStatic {
    /// The machine.
    pub machine: DcMachine,
    /// The controller.
    pub controller: MotorController,
    /// The supply limits used by the quasi-static mode.
    pub limits: DcLimits,
    /// 000's empirical controller, if `[motor_controller.alltrax]` chose it (dynamic mode).
    pub alltrax: Option<Box<Alltrax>>,
    envelope: TabulatedEnvelope,
}

impl DcQuasiStatic {
    /// Tabulates the envelope of `machine` under `controller` at supply voltage `supply_v`.
    pub fn new(machine: DcMachine, controller: MotorController, supply_v: f64) -> Result<Self, ParamError> {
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
        Ok(Self { envelope, machine, controller, limits, alltrax: None })
    }

    /// Adds 000's empirical controller (`[motor_controller.alltrax]`); separately excited only.
    pub fn with_alltrax(mut self, c: &AlltraxConfig) -> Result<Self, ParamError> {
        if !matches!(self.machine, DcMachine::SeparatelyExcited(_)) {
            return Err(ParamError::invalid(
                "motor_controller.alltrax",
                "000's controller drives the armature and field of a separately excited machine \
                 (model = \"separately_excited_dc\")",
            ));
        }
        self.alltrax = Some(Box::new(Alltrax::from_config(c, "motor_controller.alltrax")?));
        Ok(self)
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
