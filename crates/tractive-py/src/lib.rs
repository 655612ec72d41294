//! `tractive._tractive`, the native half of the Python package `tractive` (python/; built by
//! maturin: `pip install ./python`). A thin adapter: every figure comes from the library, every
//! check is the library's, and the Python package (python/tractive/) adds only what is Python's —
//! DataFrames, keyword arguments, Dask.
//!
//! - [`run`]: `tractive.run(vehicle, cycle, mode, **overrides)` — the summary (`summary.json`),
//!   the time series (`timeseries.csv`'s columns), the ledger, the HTML report;
//! - [`vehicle`]: `tractive.Vehicle` — a preset, file or dict with dotted-key overrides
//!   (`tractive::vehicle::dotted`), validated as the CLI validates it, its keys by item access;
//! - [`cycle`]: `tractive.Cycle`, `tractive.cycles()`;
//! - [`plant`]: `tractive.Plant` — the open plant stepped from Python, numpy in and out;
//! - [`sweep`]: the library's sweep into a Parquet folder, whole or one shard (`tractive.sweep`,
//!   `tractive.dask.sweep`);
//! - [`errors`]: the `tractive.TractiveError` hierarchy, with the library's messages and their
//!   file, line and key; [`convert`]: values across the boundary.
//!
//! The GIL is released while a simulation runs.
#![deny(missing_docs)]

pub mod convert;
pub mod cycle;
pub mod errors;
pub mod plant;
pub mod run;
pub mod sweep;
pub mod vehicle;

use pyo3::prelude::*;

/// The module `tractive._tractive`.
#[pymodule]
fn _tractive(m: &Bound<'_, PyModule>) -> PyResult<()> {
    errors::register(m)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<vehicle::PyVehicle>()?;
    m.add_class::<cycle::PyCycle>()?;
    m.add_class::<run::RunResult>()?;
    m.add_class::<plant::PyPlant>()?;
    m.add_function(wrap_pyfunction!(run::run, m)?)?;
    m.add_function(wrap_pyfunction!(cycle::cycles, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::sweep, m)?)?;
    m.add_function(wrap_pyfunction!(vehicles, m)?)?;
    Ok(())
}

/// The vehicle presets: a list of (name, description).
#[pyfunction]
fn vehicles() -> Vec<(&'static str, &'static str)> {
    tractive::presets::VEHICLES.iter().map(|p| (p.name, p.description)).collect()
}
