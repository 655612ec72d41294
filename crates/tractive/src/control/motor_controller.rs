//! `[motor_controller]`: the controller of a physical machine (a DC machine or a PMSM) — the
//! limits it holds the machine to, its current loops, the choppers or the inverter it drives the
//! windings with, its time ratings, and for 000's kart the empirical Alltrax duty law.
//!
//! The file's table ([`MotorControllerConfig`]) is validated against the machine model it drives
//! into a [`MotorController`]. Its limits ([`ControllerLimits`]) and a PMSM's inverter go to the
//! quasi-static machine ([`crate::machines`]), which tabulates its envelope and losses under
//! them; the rest only the dynamic drive uses ([`crate::drive::drive_for`]).
//! [`machine_and_controller`] does both for the vehicle and the bench files. The machine module
//! knows nothing of controllers: it takes plain limits.
//!
//! Sub-tables, each optional and each used by the dynamic mode only (the quasi-static mode has no
//! pedal law, no thermal history, averaged ideal choppers, and books a PMSM's inverter losses
//! through [`crate::machines::pmsm_drive`]):
//! - `[motor_controller.current_limit]` — the controller's time ratings
//!   ([`crate::power::current_limit`]); DC drives clamp their armature-current reference to it;
//! - `[motor_controller.armature_chopper]`, `[motor_controller.field_chopper]` — a DC drive's
//!   choppers ([`crate::power::chopper`]; absent: ideal, averaged, 18 kHz);
//! - `[motor_controller.alltrax]` — 000's empirical Alltrax DC-X duty law
//!   ([`super::alltrax`]) instead of torque control; separately excited machines only;
//! - `[motor_controller.inverter]` — the averaged inverter of a PMSM ([`crate::power::inverter`]);
//! - `[motor_controller.speed_governor]` — a DC drive's speed limiter under torque control
//!   ([`super::speed_governor`]): the torque held so the motor does not pass `max_speed_rpm`
//!   (the quasi-static mode's steady state of it is the envelope ending there).
//!
//! Keys, ranges and the machines each applies to: `docs/vehicle-file.md`.

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::alltrax::{Alltrax, AlltraxConfig};
use super::speed_governor::{SpeedGovernor, SpeedGovernorConfig};
use crate::machines::{ControllerLimits, Machine, MotorConfig};
use crate::params::{self, ParamError};
use crate::power::current_limit::{CurrentLimit, CurrentLimitConfig};
use crate::power::inverter::{Inverter, InverterConfig};
use crate::power::{Chopper, ChopperConfig, Topology};
use crate::units::rpm_to_radps;

/// The current-loop bandwidth when the file gives none, Hz.
pub const DEFAULT_CURRENT_LOOP_BANDWIDTH_HZ: f64 = 200.0;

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
    /// `[motor_controller.speed_governor]`: hold the motor at `max_speed_rpm` under full demand
    /// (a DC drive under torque control, dynamic mode); absent: the envelope simply ends there.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub speed_governor: Option<SpeedGovernorConfig>,
}

/// A validated `[motor_controller]`, checked against the machine model it drives.
#[derive(Debug, Clone, PartialEq)]
pub struct MotorController {
    /// The limits it holds the machine to (both modes).
    pub limits: ControllerLimits,
    /// Bandwidth of the dynamic mode's PI current loops, Hz (a PMSM's from `[motor]` or
    /// `[motor_controller]`; default [`DEFAULT_CURRENT_LOOP_BANDWIDTH_HZ`]).
    pub current_loop_bandwidth_hz: f64,
    /// The time-rated current limit, if any (DC drives).
    pub current_limit: Option<CurrentLimit>,
    /// `[motor_controller.armature_chopper]`, if given.
    pub armature_chopper: Option<Chopper>,
    /// `[motor_controller.field_chopper]`, if given.
    pub field_chopper: Option<Chopper>,
    /// 000's empirical controller, if `[motor_controller.alltrax]` chose it.
    pub alltrax: Option<Box<Alltrax>>,
    /// A PMSM's inverter (`None`: ideal).
    pub inverter: Option<Inverter>,
    /// The speed governor, if `[motor_controller.speed_governor]` gave one (DC drives).
    pub speed_governor: Option<SpeedGovernor>,
}

/// Which family of physical machine a `[motor]` is, for the checks that depend on it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Family {
    SeparatelyExcited,
    Series,
    Shunt,
    PermanentMagnet,
    Pmsm,
}

impl Family {
    fn of(motor: &MotorConfig) -> Option<Self> {
        Some(match motor {
            MotorConfig::SeparatelyExcitedDc(_) => Self::SeparatelyExcited,
            MotorConfig::SeriesDc(_) => Self::Series,
            MotorConfig::ShuntDc(_) => Self::Shunt,
            MotorConfig::PermanentMagnetDc(_) => Self::PermanentMagnet,
            MotorConfig::Pmsm(_) => Self::Pmsm,
            MotorConfig::ConstantEfficiency(_)
            | MotorConfig::EfficiencyMap(_)
            | MotorConfig::EfficiencyCurve(_) => {
                return None;
            }
        })
    }
}

impl MotorController {
    /// Validates `[motor_controller]` for the machine `motor` (a physical model): every key in
    /// range, and only the keys and sub-tables that machine's controller has.
    pub fn from_config(c: &MotorControllerConfig, motor: &MotorConfig) -> Result<Self, ParamError> {
        let family = Family::of(motor).ok_or_else(|| {
            ParamError::invalid(
                "motor_controller",
                "only physical machine models (DC machines, PMSM) take a [motor_controller]; an efficiency machine's limits are in [motor]",
            )
        })?;
        let refuse = |key: &str, why: &str| Err(ParamError::invalid(format!("motor_controller.{key}"), why));
        if family == Family::Pmsm {
            if c.max_field_current_a.is_some() {
                return refuse("max_field_current_a", "a PMSM has no field winding: leave the key out");
            }
            if c.armature_chopper.is_some() || c.field_chopper.is_some() {
                return refuse(
                    if c.armature_chopper.is_some() { "armature_chopper" } else { "field_chopper" },
                    "a PMSM is fed by its inverter ([motor_controller.inverter]), not by choppers",
                );
            }
            if c.base_speed_rpm.is_some() {
                return refuse(
                    "base_speed_rpm",
                    "a PMSM weakens its field where its voltage limit requires it (docs/machines-pmsm.md): leave the key out",
                );
            }
            if c.alltrax.is_some() {
                return refuse(
                    "alltrax",
                    "000's Alltrax controller drives a separately excited DC machine, not a PMSM",
                );
            }
            if c.current_limit.is_some() {
                return refuse(
                    "current_limit",
                    "time-rated current limits are implemented for the DC drives only",
                );
            }
            if c.speed_governor.is_some() {
                return refuse(
                    "speed_governor",
                    "the speed governor is implemented for the DC drives only; a PMSM's envelope ends at max_speed_rpm",
                );
            }
        } else if c.inverter.is_some() {
            return refuse(
                "inverter",
                "the three-phase inverter belongs to a PMSM (model = \"pmsm\"); a DC machine's choppers are averaged and ideal",
            );
        }
        let limits = limits(c)?;
        let bandwidth = |v: f64| params::within("motor_controller.current_loop_bandwidth_hz", v, 0.1, 1e5);
        let in_motor = match motor {
            MotorConfig::Pmsm(p) => p.current_loop_bandwidth_hz,
            _ => None,
        };
        let current_loop_bandwidth_hz = match (c.current_loop_bandwidth_hz, in_motor) {
            (Some(_), Some(_)) => {
                return refuse(
                    "current_loop_bandwidth_hz",
                    "given in both [motor] and [motor_controller]: keep one",
                );
            }
            // A PMSM's `[motor]` key, validated with the machine.
            (None, Some(f)) => f,
            (v, None) => bandwidth(v.unwrap_or(DEFAULT_CURRENT_LOOP_BANDWIDTH_HZ))?,
        };
        let controller = Self {
            limits,
            current_loop_bandwidth_hz,
            current_limit: c
                .current_limit
                .as_ref()
                .map(|l| CurrentLimit::from_config(l).map_err(|e| e.prefixed("motor_controller.")))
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
            alltrax: None,
            speed_governor: c
                .speed_governor
                .as_ref()
                .map(|g| SpeedGovernor::from_config(g, c.max_speed_rpm, "motor_controller.speed_governor"))
                .transpose()?,
            inverter: c
                .inverter
                .as_ref()
                .map(|i| Inverter::from_config(i).map_err(|e| e.prefixed("motor_controller.")))
                .transpose()?,
        };
        if family == Family::Pmsm {
            return Ok(controller);
        }
        let one_quadrant = family == Family::Series || c.alltrax.is_some();
        if one_quadrant && controller.armature_chopper.is_some_and(|ch| ch.topology == Topology::TwoQuadrant)
        {
            return refuse(
                "armature_chopper.topology",
                "a series motor (or 000's Alltrax, which does not regenerate) cannot reverse its current: use \"one_quadrant\"",
            );
        }
        if controller.field_chopper.is_some() && family != Family::SeparatelyExcited {
            return refuse(
                "field_chopper",
                "only a separately excited machine has a field supply of its own: leave the table out",
            );
        }
        let alltrax = match &c.alltrax {
            Some(_) if family != Family::SeparatelyExcited => {
                return refuse(
                    "alltrax",
                    "000's controller drives the armature and field of a separately excited machine \
                     (model = \"separately_excited_dc\")",
                );
            }
            Some(a) => Some(Box::new(Alltrax::from_config(a, "motor_controller.alltrax")?)),
            None => None,
        };
        if alltrax.is_some() && controller.speed_governor.is_some() {
            return refuse(
                "speed_governor",
                "000's Alltrax duty law sets the duties from the pedal and takes no torque request to govern: leave the table out",
            );
        }
        Ok(Self { alltrax, ..controller })
    }
}

/// The limit keys of `[motor_controller]`, validated.
fn limits(c: &MotorControllerConfig) -> Result<ControllerLimits, ParamError> {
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
    Ok(ControllerLimits {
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
    })
}

/// Validates `[motor]` with its optional `[motor_controller]`: the quasi-static machine (under
/// the controller's limits, tabulated at `supply_v`, V) and the controller the dynamic drive
/// takes. `base_dir` resolves a map's relative file.
pub fn machine_and_controller(
    motor: &MotorConfig,
    controller: Option<&MotorControllerConfig>,
    supply_v: f64,
    base_dir: Option<&Path>,
) -> Result<(Machine, Option<MotorController>), ParamError> {
    let controller = controller.map(|c| MotorController::from_config(c, motor)).transpose()?;
    let machine = Machine::from_config(
        motor,
        controller.as_ref().map(|c| &c.limits),
        controller.as_ref().and_then(|c| c.inverter.as_ref()),
        supply_v,
        base_dir,
    )?;
    Ok((machine, controller))
}
