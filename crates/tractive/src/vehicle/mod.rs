//! The vehicle: its file format ([`VehicleConfig`], `docs/vehicle-file.md`) and the validated
//! parameters ([`Vehicle`]) the simulations use.
//!
//! A file is parsed by serde (unknown keys are errors), then validated into parameters; every
//! error names the file, the line and the dotted key.

pub mod adhesion;
pub mod auxiliary;
pub mod body;
pub mod brakes;
pub mod dotted;
pub mod driveline;
pub mod dynamic;
pub mod environment;
pub mod keys;
pub mod requirements;
pub mod road_load;
pub mod sections;

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::battery::{BatteryConfig, Pack};
use crate::control::{
    DriverConfig, MotorController, MotorControllerConfig, RegenConfig, RegenPolicy, Vcu, VcuConfig,
    machine_and_controller,
};
use crate::error::{LoadError, load_toml};
use crate::machines::{Machine, MotorConfig};
use crate::params::ParamError;
use crate::power::{Converter, ConverterConfig};
pub use adhesion::{Adhesion, AdhesionConfig};
pub use auxiliary::{Auxiliaries, AuxiliaryConfig};
pub use body::{Body, BodyConfig, RotatingInertiaConfig};
pub use brakes::{Brakes, BrakesConfig};
pub use driveline::{Driveline, DrivelineConfig};
pub use dynamic::{DynamicConfig, DynamicSettings, SolverName};
pub use environment::{AirConfig, Environment, EnvironmentConfig};
pub use requirements::{Requirements, RequirementsConfig};
pub use road_load::{GradeForce, RoadForces, RoadLoad, RoadLoadConfig, RollingConfig};
pub use sections::Sections;

/// A vehicle file, as written.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct VehicleConfig {
    /// Name shown in reports.
    pub name: String,
    /// Free text.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub description: Option<String>,
    /// `[body]`.
    pub body: BodyConfig,
    /// `[road_load]`.
    pub road_load: RoadLoadConfig,
    /// `[environment]`.
    #[serde(default)]
    pub environment: EnvironmentConfig,
    /// `[adhesion]`: the tyres' traction limit (default: none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub adhesion: Option<AdhesionConfig>,
    /// `[driveline]`.
    pub driveline: DrivelineConfig,
    /// `[brakes]`.
    pub brakes: BrakesConfig,
    /// `[motor]`.
    pub motor: MotorConfig,
    /// `[motor_controller]`: limits and current loops of a physical machine model.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub motor_controller: Option<MotorControllerConfig>,
    /// `[converter]`.
    pub converter: ConverterConfig,
    /// `[battery]`.
    pub battery: BatteryConfig,
    /// `[regen]`.
    pub regen: RegenConfig,
    /// `[[auxiliary]]`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub auxiliary: Vec<AuxiliaryConfig>,
    /// `[driver]`, dynamic mode only (default: a PI + anticipative driver tuned from the vehicle).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub driver: Option<DriverConfig>,
    /// `[vcu]`, dynamic mode only (default: all braking regenerative within the limits).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub vcu: Option<VcuConfig>,
    /// `[dynamic]`: the dynamic mode's solver and step when the command line gives none
    /// (default: RK4 at the drive's own step).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dynamic: Option<DynamicConfig>,
    /// `[requirements]`: what `tractive perf` checks and `tractive optimize` holds; never an
    /// input to a simulation (`vehicle/requirements.rs`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub requirements: Option<RequirementsConfig>,
}

/// A validated vehicle: everything a simulation needs, SI units. `Clone + Send + Sync`.
#[derive(Debug, Clone)]
pub struct Vehicle {
    /// Name.
    pub name: String,
    /// Body and equivalent mass.
    pub body: Body,
    /// Ambient conditions.
    pub environment: Environment,
    /// Road load.
    pub road_load: RoadLoad,
    /// The driven wheels' adhesion limit, if modelled.
    pub adhesion: Option<Adhesion>,
    /// Gear and its efficiencies.
    pub driveline: Driveline,
    /// Friction brakes.
    pub brakes: Brakes,
    /// Traction machine.
    pub machine: Machine,
    /// A physical machine's controller (`[motor_controller]`): its limits are in `machine` too;
    /// the dynamic drive takes its current loops, choppers or inverter, and time ratings.
    pub motor_controller: Option<MotorController>,
    /// Motor controller / inverter.
    pub converter: Converter,
    /// Traction battery (the quasi-static mode's pack; for RC and supercapacitor models their
    /// quasi-static equivalent).
    pub battery: Pack,
    /// The dynamic mode's store, for models with states beyond SOC (Thevenin RC, supercapacitor).
    pub store: Option<crate::battery::dynamic::DynamicPack>,
    /// When regeneration is allowed.
    pub regen: RegenPolicy,
    /// Auxiliary loads on the battery bus.
    pub auxiliaries: Auxiliaries,
    /// `[requirements]` (none: an empty set); read by `perf` and `optimize` only.
    pub requirements: Requirements,
    /// `[dynamic]`, if given: the dynamic mode's solver and step.
    pub dynamic: Option<DynamicSettings>,
    /// The file it came from, for reports and `vehicles show`.
    pub config: VehicleConfig,
    /// The folder of the file, for the relative paths in it.
    pub base_dir: Option<std::path::PathBuf>,
}

impl Vehicle {
    /// Validates a parsed file; `base_dir` resolves relative paths (motor maps).
    pub fn from_config(c: &VehicleConfig, base_dir: Option<&Path>) -> Result<Self, ParamError> {
        let vehicle = Self::build(c, base_dir, None)?;
        // Possible is not yet believable: every number against its plausible range
        // (`params::plausible`, docs/vehicle-file.md "Plausible ranges").
        crate::params::plausible::check_vehicle_tree(&config_tree(c)?)?;
        Ok(vehicle)
    }

    /// `c` validated as [`Self::from_config`] would, where `c` differs from `self.config` only in
    /// the `changed` sections: the components that read none of them (nor a component rebuilt
    /// before them) are taken from `self`, the others rebuilt by the same code in the same order,
    /// so the vehicle, and the first error, are those of `from_config`. The plausible ranges are
    /// NOT checked: the caller checks the numbers it changed (`vehicle/keys.rs`; every other
    /// number passed when `self` was built).
    pub fn with_sections(&self, c: &VehicleConfig, changed: Sections) -> Result<Self, ParamError> {
        Self::build(c, self.base_dir.as_deref(), Some((self, changed)))
    }

    /// The components of `c`, each rebuilt unless `reuse` holds a vehicle whose component of
    /// the same inputs can be taken (the `Sections` it reads are unchanged and nothing it
    /// derives from was rebuilt).
    fn build(
        c: &VehicleConfig,
        base_dir: Option<&Path>,
        reuse: Option<(&Vehicle, Sections)>,
    ) -> Result<Self, ParamError> {
        // What changed since `reuse` (all of it without one); a component rebuilt marks its own
        // section changed, so what derives from it is rebuilt too (`MOTOR`: the machine, read by
        // the body; `BODY`: the masses, read by road load, brakes, adhesion and the VCU).
        let (prev, mut dirty) = match reuse {
            Some((v, changed)) => (Some(v), changed),
            None => (None, Sections::ALL),
        };
        let kept = |dirty: Sections, s: Sections| prev.filter(|_| !dirty.intersects(s));
        if c.name.trim().is_empty() {
            return Err(ParamError::invalid("name", "must not be empty"));
        }
        let environment = match kept(dirty, Sections::ENVIRONMENT) {
            Some(v) => v.environment,
            None => Environment::from_config(&c.environment)?,
        };
        let driveline = match kept(dirty, Sections::DRIVELINE) {
            Some(v) => v.driveline,
            None => Driveline::from_config(&c.driveline)?,
        };
        let battery = match kept(dirty, Sections::BATTERY) {
            Some(v) => v.battery.clone(),
            None => Pack::from_config(&c.battery)?,
        };
        let supply_v = battery.open_circuit_voltage_v(&battery.initial_state(None)?);
        // A physical machine is evaluated at the supply voltage: kept only if that did not move.
        let (machine, motor_controller) = match kept(dirty, Sections::MOTOR | Sections::MOTOR_CONTROLLER) {
            Some(v) if v.supply_v()?.to_bits() == supply_v.to_bits() => {
                (v.machine.clone(), v.motor_controller.clone())
            }
            _ => {
                dirty = dirty | Sections::MOTOR;
                machine_and_controller(&c.motor, c.motor_controller.as_ref(), supply_v, base_dir)?
            }
        };
        let body = match kept(dirty, Sections::BODY | Sections::DRIVELINE | Sections::MOTOR) {
            Some(v) => v.body.clone(),
            None => {
                dirty = dirty | Sections::BODY;
                Body::from_config(&c.body, driveline.gear_ratio, machine.rotor_inertia_kgm2)?
            }
        };
        let road_load = match kept(dirty, Sections::ROAD_LOAD | Sections::ENVIRONMENT | Sections::BODY) {
            Some(v) => v.road_load,
            None => RoadLoad::from_config(&c.road_load, body.mass_kg, &environment)?,
        };
        let brakes = match kept(dirty, Sections::BRAKES | Sections::BODY) {
            Some(v) => v.brakes,
            None => {
                dirty = dirty | Sections::BRAKES;
                Brakes::from_config(&c.brakes, body.equivalent_mass_kg)?
            }
        };
        let adhesion = match kept(dirty, Sections::ADHESION | Sections::ENVIRONMENT | Sections::BODY) {
            Some(v) => v.adhesion,
            None => c
                .adhesion
                .as_ref()
                .map(|a| Adhesion::from_config(a, body.mass_kg, environment.gravity_mps2))
                .transpose()?,
        };
        let converter = match kept(dirty, Sections::CONVERTER) {
            Some(v) => v.converter,
            None => Converter::from_config(&c.converter)?,
        };
        let store = match kept(dirty, Sections::BATTERY) {
            Some(v) => v.store.clone(),
            None => crate::battery::dynamic_store(&c.battery)?,
        };
        let regen = match kept(dirty, Sections::REGEN) {
            Some(v) => v.regen,
            None => RegenPolicy::from_config(&c.regen)?,
        };
        let auxiliaries = match kept(dirty, Sections::AUXILIARY) {
            Some(v) => v.auxiliaries.clone(),
            None => Auxiliaries::from_config(&c.auxiliary)?,
        };
        let requirements = match kept(dirty, Sections::REQUIREMENTS) {
            Some(v) => v.requirements.clone(),
            None => c.requirements.as_ref().map(Requirements::from_config).transpose()?.unwrap_or_default(),
        };
        let dynamic = match kept(dirty, Sections::DYNAMIC) {
            Some(v) => v.dynamic,
            None => c.dynamic.as_ref().map(DynamicSettings::from_config).transpose()?,
        };
        let vehicle = Self {
            name: c.name.clone(),
            body,
            environment,
            road_load,
            adhesion,
            driveline,
            brakes,
            machine,
            motor_controller,
            converter,
            battery,
            store,
            regen,
            auxiliaries,
            requirements,
            dynamic,
            config: c.clone(),
            base_dir: base_dir.map(Path::to_path_buf),
        };
        // The dynamic-only sections are checked now, so a bad one is reported with its line
        // whichever mode runs (an open-loop driver's pedal file is a run input, read when the
        // dynamic run builds its driver: `sim::dynamic::setup`).
        if let Some(d) = c.driver.as_ref().filter(|_| kept(dirty, Sections::DRIVER).is_none()) {
            d.check()?;
        }
        if let Some(v) = c.vcu.as_ref().filter(|_| {
            kept(dirty, Sections::VCU | Sections::REGEN | Sections::DRIVELINE | Sections::BRAKES).is_none()
        }) {
            Vcu::new(
                v,
                vehicle.regen,
                vehicle.driveline.gear_ratio,
                vehicle.brakes.max_force_n * vehicle.body.wheel_radius_m,
            )?;
        }
        Ok(vehicle)
    }

    /// The supply voltage a physical machine is evaluated at: the pack's open-circuit voltage at
    /// its initial SOC, V.
    fn supply_v(&self) -> Result<f64, ParamError> {
        Ok(self.battery.open_circuit_voltage_v(&self.battery.initial_state(None)?))
    }

    /// Parses and validates TOML text; `source` names it in errors.
    pub fn from_toml_str(text: &str, source: &str, base_dir: Option<&Path>) -> Result<Self, LoadError> {
        if crate::error::is_blank(text) {
            return Err(LoadError::Empty { file: source.to_owned() });
        }
        load_toml(text, source, |c: &VehicleConfig| Self::from_config(c, base_dir))
    }

    /// Reads a vehicle file.
    pub fn from_path(path: &Path) -> Result<Self, LoadError> {
        let text = crate::error::read_toml_text(path)?;
        Self::from_toml_str(&text, &path.display().to_string(), path.parent())
    }

    /// A preset by name (in any case: `MUEV` is `muev`), or else a file path.
    pub fn load(name_or_path: &str) -> Result<Self, LoadError> {
        match crate::presets::vehicle(name_or_path) {
            Some(p) => Self::from_toml_str(p.toml, &format!("preset `{}`", p.name), None),
            None if Path::new(name_or_path).exists() || name_or_path.contains(['/', '.']) => {
                Self::from_path(Path::new(name_or_path))
            }
            None => Err(LoadError::UnknownPreset {
                name: name_or_path.to_owned(),
                available: crate::presets::VEHICLES.iter().map(|p| p.name).collect::<Vec<_>>().join(", "),
            }),
        }
    }

    /// Motor speed for a vehicle speed, rad/s: `ω_m = N·v/r_w`.
    #[inline]
    pub fn motor_speed_radps(&self, speed_mps: f64) -> f64 {
        speed_mps * self.driveline.gear_ratio / self.body.wheel_radius_m
    }
}

/// A vehicle file as a TOML tree (what the plausible ranges and the dotted keys walk).
pub(crate) fn config_tree(c: &VehicleConfig) -> Result<toml::Value, ParamError> {
    toml::Value::try_from(c)
        .map_err(|e| ParamError::invalid("name", format!("the file cannot be re-read as TOML: {e}")))
}
