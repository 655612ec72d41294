//! A machine on a test bench: the vehicle file's `[motor]` on a shaft with a load, fed by
//! laboratory supplies or through its controller, driven by a measured or planned input profile
//! (000's no-load runs, 002's identification tests). The bench is an open plant
//! ([`crate::plant`]): a drive on a shaft node (or on a speed source when the profile prescribes
//! the speed).
//!
//! A bench file (TOML, `docs/bench-file.md`) holds `[motor]` (any physical model, the vehicle
//! file's keys), an optional `[motor_controller]` with `[bench] supply_voltage_v` (to command the
//! machine by torque through its controller), and `[bench]`: `load_inertia_kgm2` and an optional
//! `[bench.load]` law. The profile ([`profile`]) names its inputs by column.

pub mod config;
pub mod profile;
pub mod run;

pub use config::{Bench, BenchConfig, BenchSection};
pub use profile::{BenchInput, Profile, ProfileError};
pub use run::{BenchOptions, BenchRun, BenchSummary, run_bench, run_bench_observed};
