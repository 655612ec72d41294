//! A vehicle on a roller test rig (document 002, KTH's ELBA rig): the rig file ([`config`]), the
//! road-load emulation controller ([`controller`]), the speed sensor and acceleration estimate the
//! controller reads ([`sensor`]), and the offline plan of an emulation over a cycle ([`plan`]:
//! force by cause, capability levels, current windows, driver sizing).
//!
//! The rig: a permanent-magnet DC load motor on a current-controlled driver drives one roller
//! through a chain; the vehicle's driven wheel stands on it (and on free rollers); the motor must
//! produce at the contact the forces the road would — rolling of the wheels not on the rollers,
//! drag, grade and the vehicle's inertia instead of a flywheel — less what the rig's own inertia and
//! friction already give. Signs and symbols: `docs/conventions.md`; the file: `docs/rig-file.md`.

pub mod config;
pub mod controller;
pub mod plan;
pub mod sensor;
pub mod simulate;

pub use config::{Rig, RigConfig};
pub use controller::{Emulation, EmulationInputs, ForceSplit, RigCommand, Saturation};
pub use plan::{Plan, PlanOptions, PlanSummary, REFERENCE_002, plan};
pub use sensor::{EstimatorState, SpeedEstimate, SpeedEstimator};
pub use simulate::{
    Causes, PassObserver, SimulateOptions, SimulateSummary, Simulation, simulate, simulate_observed,
};
