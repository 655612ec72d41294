//! Control: regeneration policy, PI controllers, and (in the dynamic mode) drivers, VCU and
//! motor control — `[motor_controller]` ([`motor_controller`]), a PMSM's dq current loops
//! ([`dq_current`]) and 000's Alltrax duty law ([`alltrax`]).
pub mod alltrax;
pub mod dq_current;
pub mod driver;
pub mod motor_controller;
pub mod pi;
pub mod regen;
pub mod speed_governor;
pub mod vcu;
pub use dq_current::{CurrentControlInputs, CurrentControlOutput, CurrentController, CurrentControllerState};
pub use driver::{Driver, DriverConfig, DriverInputs, DriverOutput, DriverState};
pub use motor_controller::{MotorController, MotorControllerConfig, machine_and_controller};
pub use pi::{Pi, PiState};
pub use regen::{RegenConfig, RegenPolicy};
pub use speed_governor::{SpeedGovernor, SpeedGovernorConfig};
pub use vcu::{TorqueRequest, Vcu, VcuConfig, VcuInputs};
