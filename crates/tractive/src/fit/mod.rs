//! Parameter identification from test data (000, 002): each routine reads a test CSV
//! ([`data`]: the header names every column with its unit) and returns the fitted values with
//! standard errors and 95 % confidence intervals ([`stats::Estimate`]); [`toml_out`] writes them
//! as the vehicle file's own sections.
//!
//! | test | routine | document |
//! |---|---|---|
//! | locked rotor, steady segments | [`resistance::fit_resistance`], [`resistance::fit_resistance_table`] | 002 §4.1.2, 000 Table 1 |
//! | locked-rotor transient | [`inductance::fit_inductance`] (R-L circuit, optionally in the PI current loop) | 002 §4.1.2 |
//! | (ω, V) at zero current | [`back_emf::fit_back_emf`] | 002 §4.1.3 |
//! | steady states | [`friction::fit_friction`] (Coulomb + viscous per direction) | 002 §4.1.4, Table 2 |
//! | voltage step, current step, coast-down | [`inertia`] | 002 eq. 18, 25, 26; 000 eq. 3 |
//! | no-load runs | [`flux::fit_flux`] (K(I_f) table, polynomial, power law) | 000 Table 2 |
//! | vehicle coast-down | [`coast_down::fit_coast_down`] (f0, f1, f2) | — |
//! | sensor calibration | [`calibration::fit_calibration`] | 000 eq. A-1 |
//! | all of a PM DC motor's tests | [`dc_motor::fit_dc_motor`] | 002 §4.1 |
//!
//! Linear fits use nalgebra's SVD ([`stats`]); the simulation-based ones (inductance, step
//! response, coast-downs) use the `levenberg-marquardt` crate ([`optimize`]). A fit that does not
//! converge returns [`FitError::NotConverged`] with the optimiser's reason.

pub mod back_emf;
pub mod calibration;
pub mod coast_down;
pub mod data;
pub mod dc_motor;
pub mod error;
pub mod flux;
pub mod friction;
pub mod inductance;
pub mod inertia;
pub mod optimize;
pub mod resistance;
pub mod stats;
pub mod toml_out;

pub use error::FitError;
