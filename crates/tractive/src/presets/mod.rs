//! The documents' vehicles, embedded as TOML so the binary needs no files. Each figure in a
//! preset carries a comment naming its source; `docs/presets.md` tabulates them.

/// An embedded vehicle file.
#[derive(Debug, Clone, Copy)]
pub struct VehiclePreset {
    /// Name used on the command line.
    pub name: &'static str,
    /// One line on what it is.
    pub description: &'static str,
    /// The TOML text.
    pub toml: &'static str,
}

/// All vehicle presets.
pub const VEHICLES: &[VehiclePreset] = &[
    VehiclePreset {
        name: "muev",
        description: "Bradley University MUEV go-kart, separately excited DC motor, 36 V lead-acid (document 000)",
        toml: include_str!("muev.toml"),
    },
    VehiclePreset {
        name: "parcar",
        description: "Columbia ParCar SUV-LN utility vehicle, 12.9 kW DC motor, 48 V lead-acid (document 001)",
        toml: include_str!("parcar.toml"),
    },
    VehiclePreset {
        name: "elba",
        description: "KTH ELBA light vehicle of the roller test rig (document 002)",
        toml: include_str!("elba.toml"),
    },
    VehiclePreset {
        name: "golf-cart",
        description: "Golf-cart LEV, series-wound DC motor, 36 V lead-acid (document 003)",
        toml: include_str!("golf_cart.toml"),
    },
    VehiclePreset {
        name: "bmw-i3",
        description: "BMW i3 (60 Ah) reference vehicle of the motor-in-the-loop study (document 004)",
        toml: include_str!("bmw_i3.toml"),
    },
];

/// The preset called `name`, in any case (`MUEV` is `muev`), surrounding spaces ignored — as
/// built-in cycle names are.
pub fn vehicle(name: &str) -> Option<&'static VehiclePreset> {
    let name = name.trim();
    VEHICLES.iter().find(|p| p.name.eq_ignore_ascii_case(name))
}

/// The TOML text of a preset, if `name` is one ([`vehicle`]).
pub fn vehicle_toml(name: &str) -> Option<&'static str> {
    vehicle(name).map(|p| p.toml)
}

/// An embedded rig file (`docs/rig-file.md`).
#[derive(Debug, Clone, Copy)]
pub struct RigPreset {
    /// Name used on the command line.
    pub name: &'static str,
    /// One line on what it is.
    pub description: &'static str,
    /// The TOML text.
    pub toml: &'static str,
}

/// All rig presets.
pub const RIGS: &[RigPreset] = &[RigPreset {
    name: "elba-rig",
    description: "KTH two-roller rig for ELBA: PM DC load motor, ESCON ±15 A driver (document 002)",
    toml: include_str!("elba_rig.toml"),
}];

/// The TOML text of a rig preset, if `name` is one.
pub fn rig_toml(name: &str) -> Option<&'static str> {
    RIGS.iter().find(|p| p.name == name).map(|p| p.toml)
}

/// An embedded XiL bench file (`docs/xil.md`, "Bench file").
#[derive(Debug, Clone, Copy)]
pub struct XilBenchPreset {
    /// Name used on the command line.
    pub name: &'static str,
    /// One line on what it is.
    pub description: &'static str,
    /// The TOML text.
    pub toml: &'static str,
}

/// All XiL bench presets.
pub const XIL_BENCHES: &[XilBenchPreset] = &[XilBenchPreset {
    name: "bench-pmsm",
    description: "004's downscaled motor-in-the-loop bench: two 170 W PMSMs on a spider coupling, 37.3 V DC bus (document 004)",
    toml: include_str!("bench_pmsm.toml"),
}];

/// The XiL bench preset called `name`, in any case, surrounding spaces ignored.
pub fn xil_bench(name: &str) -> Option<&'static XilBenchPreset> {
    let name = name.trim();
    XIL_BENCHES.iter().find(|p| p.name.eq_ignore_ascii_case(name))
}
