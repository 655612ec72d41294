//! The permanent-magnet synchronous machine of the dynamic mode (004: the bench PMSM of
//! Table 1 and the BMW i3 motor it emulates), with its field-oriented current references:
//!
//! - [`dq`]: the machine in the rotor frame — states `i_d, i_q`, torque, power balance by
//!   mechanism, closed-form steady state, Park transforms;
//! - [`flux`]: the magnet flux ψ from `K_t` or `K_e`, and which reading the model takes;
//! - [`config`]: `[motor]` with `model = "pmsm"` and its validation;
//! - [`foc`]: current references (MTPA, field weakening, current limit) and the torque envelope;
//! - [`quasi_static`]: the steady-state inverse (torque → currents, voltages, losses) for the
//!   quasi-static mode.
//!
//! The PI current loops that follow the references are the controller's (`control/dq_current.rs`).
//!
//! Conventions: amplitude-invariant dq (peak phase quantities, power `1.5·(v_d·i_d + v_q·i_q)`),
//! motor convention, motoring torque positive (`docs/conventions.md`); keys, equations and
//! validation in `docs/machines-pmsm.md`. The inverter between bus and machine is
//! `crate::power::inverter`.

pub mod config;
pub mod dq;
pub mod flux;
pub mod foc;
pub mod quasi_static;

pub use config::PmsmConfig;
pub use dq::{Pmsm, PmsmInputs, PmsmOutputs, PmsmPowerBalance, PmsmState, abc_to_dq, dq_to_abc};
pub use foc::{CurrentReference, FocRegion};
pub use quasi_static::OperatingPoint;
