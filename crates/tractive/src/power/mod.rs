//! Power electronics between the battery bus and the machine.
pub mod chopper;
pub mod converter;
pub mod current_limit;
pub mod inverter;
pub use chopper::{Chopper, ChopperConfig, ChopperModel, Topology};
pub use converter::{Converter, ConverterConfig};
pub use current_limit::{CurrentLimit, CurrentLimitConfig, CurrentLimitState, CurrentRating};
pub use inverter::{Inverter, InverterConfig};
