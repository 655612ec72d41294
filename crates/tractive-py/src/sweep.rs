//! The sweep behind `tractive.sweep` and `tractive.dask.sweep`: the library's
//! [`tractive::sweep::run_sweep`] into a folder of Parquet parts, exactly as `tractive sweep
//! --out DIR` writes it (the Python side reads the folder into a DataFrame). A shard `(K, N)` is
//! `--shard K/N`: a Dask task runs one.

use std::path::PathBuf;

use pyo3::prelude::*;
use pyo3::types::PyDict;
use tractive::sim::RunOptions;
use tractive::sweep::{
    Axis, Design, ParquetSink, Shard, SweepError as LibSweepError, SweepMode, SweepOptions, SweepSpec,
};

use crate::errors::{OutputError, Place, SweepError, raise};
use crate::run::Mode;

fn sweep_error(py: Python<'_>, e: &LibSweepError) -> PyErr {
    match e {
        LibSweepError::UnknownKey { key, .. } => {
            raise::<SweepError>(py, e.to_string(), Place { key: Some(key.clone()), ..Place::default() })
        }
        e if e.is_input() => raise::<SweepError>(py, e.to_string(), Place::default()),
        e => raise::<OutputError>(py, e.to_string(), Place::default()),
    }
}

/// Runs a sweep into `out` (a new, empty or interrupted sweep's folder) and returns its report
/// (`runs`, `shard_runs`, `resumed_runs`, `ran`, `failed`, `parts`). `axes` are `--set` texts
/// (`key=start:stop:n`, `key=v1,v2,…`, `key=start:stop`); `lhs`: a Latin hypercube of that many
/// runs from `seed`; `shard`: `(K, N)`; `threads` 0: one per core.
#[pyfunction]
#[pyo3(signature = (vehicle, cycle, axes, out, lhs = None, seed = 0, mode = "quasi_static", threads = 0, shard = None, runs_per_part = 0, range = true, soc0 = None))]
#[allow(clippy::too_many_arguments)]
pub fn sweep<'py>(
    py: Python<'py>,
    vehicle: String,
    cycle: String,
    axes: Vec<String>,
    out: PathBuf,
    lhs: Option<usize>,
    seed: u64,
    mode: &str,
    threads: usize,
    shard: Option<(u64, u64)>,
    runs_per_part: usize,
    range: bool,
    soc0: Option<f64>,
) -> PyResult<Bound<'py, PyDict>> {
    let axes = axes
        .iter()
        .map(|a| Axis::parse(a))
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| sweep_error(py, &e))?;
    let design = match lhs {
        Some(samples) => Design::LatinHypercube { samples, seed },
        None => Design::Factorial,
    };
    let spec = SweepSpec { vehicle, cycle, axes, design };
    let mode = match Mode::parse(py, mode)? {
        Mode::QuasiStatic => SweepMode::QuasiStatic,
        Mode::Dynamic => SweepMode::Dynamic,
    };
    let shard = match shard {
        Some((index, count)) => Shard { index, count },
        None => Shard::default(),
    };
    let options = SweepOptions {
        mode,
        run: RunOptions { soc0, range: range && mode == SweepMode::QuasiStatic, ..RunOptions::default() },
        threads,
        shard,
        runs_per_part,
    };
    let mut sink = ParquetSink::new(out);
    let report = py
        .detach(|| tractive::sweep::run_sweep(&spec, &options, &mut sink))
        .map_err(|e| sweep_error(py, &e))?;
    let d = PyDict::new(py);
    d.set_item("runs", report.runs)?;
    d.set_item("shard_runs", report.shard_runs)?;
    d.set_item("resumed_runs", report.resumed_runs)?;
    d.set_item("ran", report.ran)?;
    d.set_item("failed", report.failed)?;
    d.set_item("parts", report.parts)?;
    Ok(d)
}
