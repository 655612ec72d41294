//! The bench file: parsed (serde, unknown keys refused), then validated into a [`Bench`].

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::control::{MotorControllerConfig, machine_and_controller};
use crate::drive::terminals::TerminalMachine;
use crate::drive::{Drive, drive_for};
use crate::error::{LoadError, Location, load_toml};
use crate::machines::MotorConfig;
use crate::machines::dc::DcMachine;
use crate::machines::pmsm::Pmsm;
use crate::mechanics::{LoadTorque, LoadTorqueConfig};
use crate::params::{self, ParamError};
use crate::power::Converter;

/// A bench file, as written.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct BenchConfig {
    /// Name shown in reports.
    pub name: String,
    /// Free text.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub description: Option<String>,
    /// `[motor]`: the vehicle file's keys.
    pub motor: MotorConfig,
    /// `[motor_controller]`: the vehicle file's keys (torque commands through the controller).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub motor_controller: Option<MotorControllerConfig>,
    /// `[bench]`.
    pub bench: BenchSection,
}

/// `[bench]`.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct BenchSection {
    /// Inertia on the shaft beyond the rotor's (a flywheel, a dynamometer rotor), kg·m², ≥ 0.
    pub load_inertia_kgm2: f64,
    /// The DC supply of the controller, V (needed with `[motor_controller]`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub supply_voltage_v: Option<f64>,
    /// The supply's internal resistance, Ω (default 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub supply_resistance_ohm: Option<f64>,
    /// `[bench.load]`: a speed-dependent load law.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub load: Option<LoadTorqueConfig>,
}

/// A validated bench.
#[derive(Debug, Clone)]
pub struct Bench {
    /// Name.
    pub name: String,
    /// The machine on its laboratory supplies.
    pub terminals: TerminalMachine,
    /// The machine with its controller and supply (`[motor_controller]` + `supply_voltage_v`).
    pub controlled: Option<(Drive, f64, f64)>,
    /// Rotor + load inertia, kg·m².
    pub inertia_kgm2: f64,
    /// The load law.
    pub load: Option<LoadTorque>,
    /// The file as written.
    pub config: BenchConfig,
}

impl Bench {
    /// Validates a parsed bench file.
    pub fn from_config(c: &BenchConfig, base_dir: Option<&Path>) -> Result<Self, ParamError> {
        if c.name.trim().is_empty() {
            return Err(ParamError::invalid("name", "must not be empty"));
        }
        let terminals = match (&c.motor, c.motor.dc()) {
            (_, Some(dc)) => TerminalMachine::Dc(Box::new(DcMachine::from_config(&dc, "motor")?)),
            (MotorConfig::Pmsm(p), None) => TerminalMachine::Pmsm(Pmsm::from_config(p, "motor")?),
            _ => {
                return Err(ParamError::invalid(
                    "motor.model",
                    "a bench needs a physical machine: separately_excited_dc, series_dc, shunt_dc, permanent_magnet_dc or pmsm",
                ));
            }
        };
        let rotor = match &terminals {
            TerminalMachine::Dc(m) => m.rotor_inertia_kgm2(),
            TerminalMachine::Pmsm(m) => m.rotor_inertia_kgm2,
        };
        let b = &c.bench;
        let load_inertia = params::within("bench.load_inertia_kgm2", b.load_inertia_kgm2, 0.0, 1e4)?;
        let inertia_kgm2 = rotor + load_inertia;
        if inertia_kgm2 <= 0.0 {
            return Err(ParamError::invalid(
                "bench.load_inertia_kgm2",
                "the shaft has no inertia: give the rotor's (motor.rotor_inertia_kgm2) or a load inertia > 0",
            ));
        }
        let load = b.load.as_ref().map(|l| LoadTorque::from_config(l, "bench.load")).transpose()?;
        let controlled = match (&c.motor_controller, b.supply_voltage_v) {
            (Some(mc), Some(v)) => {
                let v = params::within("bench.supply_voltage_v", v, 1e-3, 1e5)?;
                let r = params::within(
                    "bench.supply_resistance_ohm",
                    b.supply_resistance_ohm.unwrap_or(0.0),
                    0.0,
                    1e3,
                )?;
                let (machine, controller) = machine_and_controller(&c.motor, Some(mc), v, base_dir)?;
                Some((drive_for(&machine, controller.as_ref(), Converter { efficiency: 1.0 })?, v, r))
            }
            (Some(_), None) => {
                return Err(ParamError::invalid(
                    "bench.supply_voltage_v",
                    "required with [motor_controller]: the controller's DC supply, V",
                ));
            }
            (None, Some(_)) => {
                return Err(ParamError::invalid(
                    "motor_controller",
                    "bench.supply_voltage_v feeds a controller: add [motor_controller] or leave the key out",
                ));
            }
            (None, None) => None,
        };
        Ok(Self { name: c.name.clone(), terminals, controlled, inertia_kgm2, load, config: c.clone() })
    }

    /// Parses and validates TOML text; `source` names it in errors.
    pub fn from_toml_str(text: &str, source: &str, base_dir: Option<&Path>) -> Result<Self, LoadError> {
        if crate::error::is_blank(text) {
            return Err(LoadError::Syntax {
                at: Location { source: source.to_owned(), line: None, column: None },
                message: "the file is empty; a bench file needs `name`, [motor] and [bench]".into(),
            });
        }
        load_toml(text, source, |c: &BenchConfig| Self::from_config(c, base_dir))
    }

    /// Reads a bench file.
    pub fn from_path(path: &Path) -> Result<Self, LoadError> {
        let text = crate::error::read_toml_text(path)?;
        Self::from_toml_str(&text, &path.display().to_string(), path.parent())
    }
}
