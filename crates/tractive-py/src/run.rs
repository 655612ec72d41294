//! `tractive.run`: one vehicle over one cycle, as `tractive run` runs it, with the summary (the
//! CLI's `summary.json`), the time series (the CLI's `timeseries.csv` columns), the energy
//! ledger and the HTML report.

use std::path::PathBuf;
use std::time::Instant;

use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use tractive::cycle::DriveCycle;
use tractive::plant::PlantError as LibPlantError;
use tractive::sim::{EnergyLedger, RunOptions, Solver, Summary, TimeSeries};
use tractive::vehicle::Vehicle;

use crate::convert::from_json;
use crate::errors::{OutputError, ParameterError, Place, SimulationError, param_error, raise};
use crate::{cycle, vehicle};

/// The simulation mode.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// Backward.
    QuasiStatic,
    /// Forward.
    Dynamic,
}

impl Mode {
    /// `quasi_static` (or `quasi-static`) or `dynamic`.
    pub fn parse(py: Python<'_>, s: &str) -> PyResult<Self> {
        match s.to_ascii_lowercase().replace('-', "_").as_str() {
            "quasi_static" => Ok(Self::QuasiStatic),
            "dynamic" => Ok(Self::Dynamic),
            _ => Err(raise::<ParameterError>(
                py,
                format!("mode = {s:?}; allowed: \"quasi_static\", \"dynamic\""),
                Place { key: Some("mode".into()), ..Place::default() },
            )),
        }
    }
}

/// How the dynamic mode integrates: `rk4`, or `dopri5`/`rodas4` at `rtol` (default 1e-6).
fn solver(py: Python<'_>, name: &str, rtol: Option<f64>) -> PyResult<Solver> {
    let tol = rtol.unwrap_or(1e-6);
    let place = || Place { key: Some("solver".into()), ..Place::default() };
    match name.to_ascii_lowercase().as_str() {
        "rk4" if rtol.is_some() => Err(raise::<ParameterError>(
            py,
            "`rtol` applies to solver \"dopri5\" and \"rodas4\" only (rk4 takes fixed steps)",
            Place { key: Some("rtol".into()), ..Place::default() },
        )),
        "rk4" => Ok(Solver::Rk4),
        "dopri5" => Ok(Solver::Dopri5 { rtol: tol }),
        "rodas4" => Ok(Solver::Rodas4 { rtol: tol }),
        _ => Err(raise::<ParameterError>(
            py,
            format!("solver = {name:?}; allowed: \"rk4\", \"dopri5\", \"rodas4\""),
            place(),
        )),
    }
}

/// A finished run.
#[pyclass(name = "RunResult", module = "tractive._tractive", frozen)]
pub struct RunResult {
    summary: Summary,
    series: TimeSeries,
    ledger: EnergyLedger,
    vehicle: Vehicle,
    cycle: DriveCycle,
    native_s: f64,
}

/// Why the native part of a run failed.
enum Failed {
    Param(tractive::params::ParamError),
    Plant(LibPlantError),
    Impossible(String),
}

/// Runs `vehicle` on `cycle` as `tractive run` does (`range`: the range estimate, on by default as
/// in the CLI). Overrides are dotted vehicle-file keys.
#[pyfunction]
#[pyo3(signature = (vehicle, cycle, mode = "quasi_static", overrides = None, soc0 = None, range = true, dt = None, sample = None, solver = "rk4", rtol = None))]
#[allow(clippy::too_many_arguments)]
pub fn run(
    py: Python<'_>,
    vehicle: &Bound<'_, PyAny>,
    cycle: &Bound<'_, PyAny>,
    mode: &str,
    overrides: Option<&Bound<'_, PyDict>>,
    soc0: Option<f64>,
    range: bool,
    dt: Option<f64>,
    sample: Option<f64>,
    solver: &str,
    rtol: Option<f64>,
) -> PyResult<RunResult> {
    let started = Instant::now();
    let mode = Mode::parse(py, mode)?;
    let v = vehicle::resolve(py, vehicle, vehicle::overrides(overrides)?)?.vehicle;
    let c = cycle::resolve(py, cycle)?;
    if let Some(s) = soc0 {
        v.battery.initial_state(Some(s)).map_err(|e| {
            raise::<ParameterError>(
                py,
                format!("soc0: {e} (allowed: the vehicle's battery.soc_min to battery.soc_max)"),
                Place { key: Some("soc0".into()), ..Place::default() },
            )
        })?;
    }
    let opts = match mode {
        Mode::QuasiStatic => {
            for (name, given) in
                [("dt", dt.is_some()), ("sample", sample.is_some()), ("rtol", rtol.is_some())]
            {
                if given {
                    return Err(raise::<ParameterError>(
                        py,
                        format!("`{name}` applies to mode=\"dynamic\" only"),
                        Place { key: Some(name.into()), ..Place::default() },
                    ));
                }
            }
            RunOptions { soc0, record: true, range, ..RunOptions::default() }
        }
        Mode::Dynamic => RunOptions {
            soc0,
            record: true,
            dt_s: dt,
            sample_s: Some(sample.unwrap_or(tractive::sim::DEFAULT_SAMPLE_S)),
            solver: Some(self::solver(py, solver, rtol)?),
            ..RunOptions::default()
        },
    };
    let (out, native_s) = py.detach(|| {
        let out = match mode {
            Mode::QuasiStatic => tractive::sim::run_quasi_static(&v, &c, &opts).map_err(Failed::Param),
            Mode::Dynamic => tractive::sim::run_dynamic(&v, &c, &opts).map_err(Failed::Plant),
        }
        .and_then(|o| match o.summary.check() {
            Ok(()) => Ok(o),
            Err(e) => Err(Failed::Impossible(format!("{} on {}: {e}", o.summary.vehicle, o.summary.cycle))),
        });
        (out, started.elapsed().as_secs_f64())
    });
    let out = out.map_err(|f| match f {
        Failed::Param(e) => param_error::<ParameterError>(py, &e),
        Failed::Plant(LibPlantError::Param(e)) => param_error::<ParameterError>(py, &e),
        Failed::Plant(e @ (LibPlantError::BadStep { .. } | LibPlantError::NonFiniteInput { .. })) => {
            raise::<ParameterError>(py, e.to_string(), Place::default())
        }
        Failed::Plant(e) => {
            raise::<SimulationError>(py, format!("the dynamic run stopped: {e}"), Place::default())
        }
        Failed::Impossible(m) => raise::<SimulationError>(py, m, Place::default()),
    })?;
    Ok(RunResult {
        summary: out.summary,
        series: out.series.unwrap_or_default(),
        ledger: out.ledger,
        vehicle: v,
        cycle: c,
        native_s,
    })
}

#[pymethods]
impl RunResult {
    /// `summary.json` as a dict.
    #[getter]
    fn summary<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let v = serde_json::to_value(&self.summary)
            .map_err(|e| raise::<OutputError>(py, e.to_string(), Place::default()))?;
        from_json(py, &v)
    }

    /// The energy ledger: every energy integrated over the run, J (`battery_internal_j`,
    /// `motor_loss_j`, `rolling_j`, …; docs/summary.md).
    #[getter]
    fn ledger<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let v = serde_json::to_value(self.ledger)
            .map_err(|e| raise::<OutputError>(py, e.to_string(), Place::default()))?;
        from_json(py, &v)
    }

    /// `quasi_static` or `dynamic`.
    #[getter]
    fn mode(&self) -> &'static str {
        self.summary.mode
    }

    /// Seconds the native run took: loading, simulating, checking (no Python conversions).
    #[getter]
    fn native_s(&self) -> f64 {
        self.native_s
    }

    /// The time-series columns in `timeseries.csv` order: a list of (name, unit, numpy array).
    fn columns<'py>(&self, py: Python<'py>) -> Vec<(&'static str, &'static str, Bound<'py, PyArray1<f64>>)> {
        self.series.columns().map(|(s, c)| (s.name, s.unit, PyArray1::from_slice(py, c))).collect()
    }

    /// Writes the self-contained HTML report (`tractive run --report`) to `path`.
    fn report(&self, py: Python<'_>, path: PathBuf) -> PyResult<()> {
        let title = format!("{} on {}", self.summary.vehicle, self.summary.cycle);
        let stats = self.cycle.stats();
        let view = tractive_report::RunView {
            title: &title,
            summary: &self.summary,
            series: tractive_report::Rows::Full(&self.series),
            vehicle: &self.vehicle.config,
            cycle: &self.cycle,
            cycle_stats: &stats,
            envelope: Some(&self.vehicle.machine.envelope),
        };
        py.detach(|| tractive_report::write_report(&view, &path)).map_err(|e| {
            raise::<OutputError>(
                py,
                format!("{}: {e}", path.display()),
                Place { file: Some(path.display().to_string()), ..Place::default() },
            )
        })
    }

    fn __repr__(&self) -> String {
        format!(
            "<tractive.RunResult {} on {} ({}): {:.1} Wh/km>",
            self.summary.vehicle, self.summary.cycle, self.summary.mode, self.summary.battery_net_wh_per_km
        )
    }
}
