//! # tractive — electric-vehicle powertrain simulation
//!
//! A vehicle file ([`vehicle`]) and a drive cycle ([`cycle`]) go into a simulation ([`sim`]);
//! out come a time series, a summary and an energy audit ([`sim::Summary`], [`output`]).
//!
//! The tree mirrors the power path (see `ARCHITECTURE.md`):
//! - [`cycle`]: speed traces — built-in standard cycles, CSV import, grade profiles, statistics;
//! - [`vehicle`]: body and equivalent mass, road load, driveline, friction brakes, auxiliaries,
//!   and the vehicle file format;
//! - [`machines`]: traction machines (envelope, constant efficiency, efficiency maps);
//! - [`power`]: the converter between battery and machine;
//! - [`battery`]: Rint and Shepherd cells in series/parallel packs;
//! - [`cosim`]: a co-simulation master stepping slaves (vehicle, driver, bench, remote processes)
//!   at a fixed exchange step, offline or on the wall clock;
//! - [`control`]: regeneration policy, PI, drivers, the VCU, `[motor_controller]` (validated against
//!   the machine; the machines take only its limits), a PMSM's dq current loops, 000's Alltrax
//!   controller;
//! - [`drive`]: a machine with its converter and its own controller (DC choppers, FOC), or on
//!   prescribed terminal voltages;
//! - [`mechanics`]: shafts, load torques, compliant couplings;
//! - `numeric` (crate-internal): the one root finder, bisection, golden section, linear
//!   interpolation and RK4 kernel every model and solver calls;
//! - [`plant`]: the open plant — parts joined by ports, named inputs and outputs, stepped from
//!   outside (ADR 0006);
//! - [`bench`](mod@bench): a machine alone on a test bench, driven by an input profile;
//! - [`rig`]: a vehicle on a roller test rig (002): rig file, road-load emulation controller,
//!   speed sensor, offline plan and driver sizing;
//! - [`sim`]: the quasi-static (backward) simulation, the dynamic vehicle on the road (a plant
//!   with driver and VCU), recorder, ledger, summary, range;
//! - [`perf`]: top speed, acceleration, gradeability and range against the vehicle file's
//!   `[requirements]`; [`optimize`]: keys of the file chosen to minimise Wh/km or a cost subject to
//!   them (argmin);
//! - [`fit`]: parameter identification from test CSVs (resistance, inductance, back-EMF,
//!   friction, inertia, K(I_f), road load, sensor calibration) with 95 % intervals;
//! - [`sweep`]: parameter sweeps — vehicle-file keys over a grid or a Latin hypercube, run in
//!   parallel, one row per run, streamed to resumable Parquet parts;
//! - [`presets`]: the documents' vehicles and rigs, embedded;
//! - [`xil`]: scaled motor-in-the-loop testing (004): the XiL bench file, dimensionless scaling,
//!   the virtual bench (two PMSMs on one shaft, friction compensation, torque estimate);
//! - [`validate`]: models replayed against measurements, and runs against runs (NRMSE, SNR, R²);
//! - [`fuzzing`]: the loaders' entry points the fuzz targets and the corpus test share.
//!
//! ```
//! use tractive::{cycle::DriveCycle, vehicle::Vehicle, sim::{RunOptions, run_quasi_static}};
//! let vehicle = Vehicle::load("bmw-i3").unwrap();
//! let cycle = DriveCycle::builtin("nedc").unwrap();
//! let out = run_quasi_static(&vehicle, &cycle, &RunOptions::default()).unwrap();
//! assert!(out.summary.audit_residual_fraction < 1e-3);
//! assert!(out.summary.battery_net_wh_per_km > 50.0 && out.summary.battery_net_wh_per_km < 250.0);
//! ```
//!
//! Conventions: SI units inside, units in every file key; power positive into a component,
//! motoring torque and discharge current positive (`docs/conventions.md`).
#![deny(missing_docs)]

pub mod battery;
pub mod bench;
pub mod control;
pub mod cosim;
pub mod cycle;
pub mod drive;
pub mod error;
pub mod fit;
pub mod fuzzing;
pub mod machines;
pub mod mechanics;
pub(crate) mod numeric;
pub mod optimize;
pub mod output;
pub mod params;
pub mod perf;
pub mod plant;
pub mod power;
pub mod presets;
pub mod rig;
pub mod sim;
pub mod sweep;
pub mod table;
pub mod units;
pub mod validate;
pub mod vehicle;
pub mod xil;
