//! Simulation: the quasi-static (backward) mode, its recorder, energy ledger, summary and range
//! estimate.

pub mod batch;
pub mod dynamic;
mod fast_step;
pub mod integrate;
pub mod ledger;
pub mod quasi_static;
pub mod range;
pub mod record;
pub mod state_bytes;
pub mod step;
pub mod summary;

pub use batch::{QuasiStaticBatch, run_quasi_static_batch};
pub use dynamic::{Dynamic, DynamicOptions, DynamicParts, Solver, vehicle_plant};
pub use ledger::{Audit, EnergyLedger};
pub use quasi_static::{
    Kernel, KernelCounts, QuasiStatic, QuasiStaticOptions, RunStats, SimState, TRACE_MISS_TOLERANCE_MPS,
};
pub use range::{RangeEstimate, RangeLap, RangeObserver, RangeStop, estimate_range, estimate_range_observed};
pub use record::{DYNAMIC_SIGNALS, Recorder, SIGNALS, Signal, SignalKind, TimeSeries};
pub use step::{Limits, StepRecord};
pub use summary::{ImpossibleResult, Summary};

use crate::cycle::DriveCycle;
use crate::params::ParamError;
use crate::plant::PlantError;
use crate::vehicle::Vehicle;

/// Everything one run produces.
#[derive(Debug, Clone)]
pub struct RunOutput {
    /// The summary.
    pub summary: Summary,
    /// The time series, if recorded.
    pub series: Option<TimeSeries>,
    /// The run's energy ledger (the one the summary's losses and audit come from), J.
    pub ledger: EnergyLedger,
}

/// The dynamic mode's default recording interval, s (one row per second, as the cycles' own
/// sampling).
pub const DEFAULT_SAMPLE_S: f64 = 1.0;

/// What a run records and how it steps, in both modes. The defaults: the file's initial SOC, no
/// time series, no range estimate, the dynamic mode at the drive's recommended RK4 step recorded
/// every [`DEFAULT_SAMPLE_S`].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RunOptions {
    /// Initial SOC (default: the vehicle file's).
    pub soc0: Option<f64>,
    /// Keep the time series.
    pub record: bool,
    /// Estimate the range by repeating the cycle to the SOC floor (quasi-static mode).
    pub range: bool,
    /// Dynamic mode: the integration step, s (default: the file's `[dynamic] step_s`, else the
    /// solver's own, [`Dynamic::default_step_s`]; a step beyond what the solver allows,
    /// [`Dynamic::max_step_s`], is shortened to it).
    pub dt_s: Option<f64>,
    /// Dynamic mode: the recording interval, s (default [`DEFAULT_SAMPLE_S`]).
    pub sample_s: Option<f64>,
    /// Dynamic mode: the integrator (default: the vehicle file's `[dynamic] solver`, else RK4).
    pub solver: Option<Solver>,
}

/// Runs `vehicle` over `cycle` quasi-statically (`opts`: SOC, recording, range estimate).
pub fn run_quasi_static(
    vehicle: &Vehicle,
    cycle: &DriveCycle,
    opts: &RunOptions,
) -> Result<RunOutput, ParamError> {
    run_quasi_static_observed(vehicle, cycle, opts, &mut ())
}

/// As [`run_quasi_static`], with every step and every lap of the range estimate also given to
/// `observer` (a progress bar).
pub fn run_quasi_static_observed<O: Recorder + RangeObserver>(
    vehicle: &Vehicle,
    cycle: &DriveCycle,
    opts: &RunOptions,
    observer: &mut O,
) -> Result<RunOutput, ParamError> {
    let fresh = QuasiStatic::new(vehicle.clone(), opts.soc0)?;
    let mut sim = fresh.clone();
    let mut series = opts.record.then(|| TimeSeries::with_capacity(cycle.len()));
    match series.as_mut() {
        Some(ts) => sim.run(cycle, &mut (ts, &mut *observer)),
        None => sim.run(cycle, observer),
    }
    let range = opts.range.then(|| estimate_range_observed(&fresh, cycle, observer));
    Ok(RunOutput { summary: Summary::new(&sim, cycle, range), series, ledger: sim.state().ledger })
}

/// The dynamic step a run takes: `dt_s`, shortened to what the drive's windings allow (`None`:
/// that step), s.
pub fn dynamic_step_s(sim: &Dynamic, dt_s: Option<f64>) -> f64 {
    let allowed = sim.recommended_dt_s();
    dt_s.map_or(allowed, |d| d.min(allowed))
}

/// The solver and step a dynamic run takes: `solver`, else the vehicle file's `[dynamic]`
/// solver, else RK4; `dt_s`, else the file's `step_s`, else the solver's own step
/// ([`Dynamic::default_step_s`]) — shortened to the longest the solver allows
/// ([`Dynamic::max_step_s`]), s.
pub fn dynamic_solver_and_step(sim: &Dynamic, solver: Option<Solver>, dt_s: Option<f64>) -> (Solver, f64) {
    let file = sim.vehicle().dynamic;
    let solver = solver.or(file.map(|f| f.solver)).unwrap_or(Solver::Rk4);
    let dt = dt_s.or(file.and_then(|f| f.step_s)).unwrap_or(sim.default_step_s(solver));
    (solver, dt.min(sim.max_step_s(solver)))
}

/// Runs `vehicle` over `cycle` in the dynamic mode (`opts`: SOC, recording, step, sampling,
/// solver). A bad option is an error naming it; a solver failure stops the run with the error.
pub fn run_dynamic(
    vehicle: &Vehicle,
    cycle: &DriveCycle,
    opts: &RunOptions,
) -> Result<RunOutput, PlantError> {
    run_dynamic_observed(vehicle, cycle, opts, &mut ())
}

/// As [`run_dynamic`], with every recorded step also given to `observer` (a progress bar).
pub fn run_dynamic_observed<O: Recorder>(
    vehicle: &Vehicle,
    cycle: &DriveCycle,
    opts: &RunOptions,
    observer: &mut O,
) -> Result<RunOutput, PlantError> {
    let parts = vehicle.dynamic_parts()?;
    let mut sim = Dynamic::new(vehicle.clone(), parts, opts.soc0)?;
    if let Some(dt) = opts.dt_s {
        crate::params::within("--dt", dt, 1e-7, 1.0)?;
    }
    let (solver, dt) = dynamic_solver_and_step(&sim, opts.solver, opts.dt_s);
    let d = DynamicOptions::new(dt, opts.sample_s.unwrap_or(DEFAULT_SAMPLE_S))?.with_solver(solver)?;
    let rows = (cycle.duration_s() / d.sample_s.max(d.dt_s)) as usize + 2;
    let mut series = opts.record.then(|| TimeSeries::dynamic(rows));
    match series.as_mut() {
        Some(ts) => sim.run(cycle, &d, &mut (ts, observer))?,
        None => sim.run(cycle, &d, observer)?,
    }
    Ok(RunOutput { summary: sim.summary(cycle), series, ledger: sim.ledger() })
}
