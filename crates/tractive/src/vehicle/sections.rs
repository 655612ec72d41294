//! The top-level sections of a vehicle file (`[body]`, `[battery]`, `[[auxiliary]]`, …) as a set
//! of bits, and one section of a [`VehicleConfig`] as a TOML tree and back.
//!
//! [`super::Vehicle::with_sections`] rebuilds only the components that read a changed section
//! (or a component rebuilt before them); `vehicle/keys.rs` edits one section's tree, not the whole
//! file's, to set a dotted key. A section's tree is the same tree the whole file's holds under its
//! name (the same serde types), so either way gives the same [`VehicleConfig`].

use serde::Serialize;
use serde::de::DeserializeOwned;

use super::VehicleConfig;

/// A set of the vehicle file's sections.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Sections(u16);

impl Sections {
    /// None.
    pub const NONE: Sections = Sections(0);
    /// `[environment]`.
    pub const ENVIRONMENT: Sections = Sections(1);
    /// `[driveline]`.
    pub const DRIVELINE: Sections = Sections(1 << 1);
    /// `[battery]`.
    pub const BATTERY: Sections = Sections(1 << 2);
    /// `[motor]`.
    pub const MOTOR: Sections = Sections(1 << 3);
    /// `[motor_controller]`.
    pub const MOTOR_CONTROLLER: Sections = Sections(1 << 4);
    /// `[body]`.
    pub const BODY: Sections = Sections(1 << 5);
    /// `[road_load]`.
    pub const ROAD_LOAD: Sections = Sections(1 << 6);
    /// `[brakes]`.
    pub const BRAKES: Sections = Sections(1 << 7);
    /// `[adhesion]`.
    pub const ADHESION: Sections = Sections(1 << 8);
    /// `[converter]`.
    pub const CONVERTER: Sections = Sections(1 << 9);
    /// `[regen]`.
    pub const REGEN: Sections = Sections(1 << 10);
    /// `[[auxiliary]]`.
    pub const AUXILIARY: Sections = Sections(1 << 11);
    /// `[requirements]`.
    pub const REQUIREMENTS: Sections = Sections(1 << 12);
    /// `[driver]`.
    pub const DRIVER: Sections = Sections(1 << 13);
    /// `[vcu]`.
    pub const VCU: Sections = Sections(1 << 14);
    /// `[dynamic]`.
    pub const DYNAMIC: Sections = Sections(1 << 15);
    /// Every section (and `name`, `description`).
    pub const ALL: Sections = Sections(u16::MAX);

    /// The section named `name` at the top of the file (`None`: not a section, e.g. `name`).
    pub fn named(name: &str) -> Option<Sections> {
        Some(match name {
            "environment" => Self::ENVIRONMENT,
            "driveline" => Self::DRIVELINE,
            "battery" => Self::BATTERY,
            "motor" => Self::MOTOR,
            "motor_controller" => Self::MOTOR_CONTROLLER,
            "body" => Self::BODY,
            "road_load" => Self::ROAD_LOAD,
            "brakes" => Self::BRAKES,
            "adhesion" => Self::ADHESION,
            "converter" => Self::CONVERTER,
            "regen" => Self::REGEN,
            "auxiliary" => Self::AUXILIARY,
            "requirements" => Self::REQUIREMENTS,
            "driver" => Self::DRIVER,
            "vcu" => Self::VCU,
            "dynamic" => Self::DYNAMIC,
            _ => return None,
        })
    }

    /// Whether any section is in both sets.
    pub fn intersects(self, other: Sections) -> bool {
        self.0 & other.0 != 0
    }
}

impl std::ops::BitOr for Sections {
    type Output = Sections;
    fn bitor(self, rhs: Sections) -> Sections {
        Sections(self.0 | rhs.0)
    }
}

fn tree<T: Serialize>(section: &T) -> Option<toml::Value> {
    toml::Value::try_from(section).ok()
}

fn parsed<T: DeserializeOwned>(tree: toml::Value) -> Result<T, toml::de::Error> {
    tree.try_into()
}

/// Section `name` of `c` as the TOML tree the whole file holds under that name (`None`: no such
/// section, or an optional one the file leaves out).
pub(crate) fn section_tree(c: &VehicleConfig, name: &str) -> Option<toml::Value> {
    match name {
        "environment" => tree(&c.environment),
        "driveline" => tree(&c.driveline),
        "battery" => tree(&c.battery),
        "motor" => tree(&c.motor),
        "motor_controller" => c.motor_controller.as_ref().and_then(tree),
        "body" => tree(&c.body),
        "road_load" => tree(&c.road_load),
        "brakes" => tree(&c.brakes),
        "adhesion" => c.adhesion.as_ref().and_then(tree),
        "converter" => tree(&c.converter),
        "regen" => tree(&c.regen),
        "auxiliary" => tree(&c.auxiliary),
        "requirements" => c.requirements.as_ref().and_then(tree),
        "driver" => c.driver.as_ref().and_then(tree),
        "vcu" => c.vcu.as_ref().and_then(tree),
        "dynamic" => c.dynamic.as_ref().and_then(tree),
        _ => None,
    }
}

/// `c` with section `name` read from `tree`; an error where the tree is not a valid section (the
/// caller then reads the whole file, whose error names the key as a file's would).
pub(crate) fn set_section(
    c: &mut VehicleConfig,
    name: &str,
    tree: toml::Value,
) -> Result<(), toml::de::Error> {
    match name {
        "environment" => c.environment = parsed(tree)?,
        "driveline" => c.driveline = parsed(tree)?,
        "battery" => c.battery = parsed(tree)?,
        "motor" => c.motor = parsed(tree)?,
        "motor_controller" => c.motor_controller = Some(parsed(tree)?),
        "body" => c.body = parsed(tree)?,
        "road_load" => c.road_load = parsed(tree)?,
        "brakes" => c.brakes = parsed(tree)?,
        "adhesion" => c.adhesion = Some(parsed(tree)?),
        "converter" => c.converter = parsed(tree)?,
        "regen" => c.regen = parsed(tree)?,
        "auxiliary" => c.auxiliary = parsed(tree)?,
        "requirements" => c.requirements = Some(parsed(tree)?),
        "driver" => c.driver = Some(parsed(tree)?),
        "vcu" => c.vcu = Some(parsed(tree)?),
        "dynamic" => c.dynamic = Some(parsed(tree)?),
        _ => {}
    }
    Ok(())
}
