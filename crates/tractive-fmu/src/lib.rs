//! tractive's vehicles and benches as FMI co-simulation FMUs (FMI 2.0 and FMI 3.0), the C ABI
//! written by hand over the library's own stepping API (ADR 0007, `docs/fmu.md`).
//!
//! A tour:
//! - [`spec`]: what an FMU holds — the model (a vehicle with the built-in driver or open-loop
//!   pedals, or a bench), the file, and the variables in value-reference order, derived the same
//!   way by the `tractive fmu` command (for `modelDescription.xml`) and by the binary (from its
//!   `resources/`);
//! - [`flat`]: the file's scalars as dotted parameter names, and writing them back;
//! - [`model`]: the models, built at the end of initialisation, stepped in micro-steps;
//! - [`instance`]: one instance — values, the FMI state machine, snapshots, the log;
//! - [`boundary`] and [`access`]: handle and pointer checks, `catch_unwind`, value arrays;
//! - [`fmi2`], [`fmi3`]: the exported C functions;
//! - [`xml`]: the model descriptions.
#![deny(missing_docs)]

pub mod access;
pub mod boundary;
pub mod flat;
pub mod fmi2;
pub mod fmi3;
pub mod instance;
pub mod model;
pub mod spec;
pub mod units;
pub mod xml;

pub use spec::{Config, DriverKind, Source, Spec};
pub use xml::FmiVersion;
