//! `tractive.Cycle` and `tractive.cycles()`: built-in cycles, CSV files and traces from arrays.

use std::path::PathBuf;

use numpy::{AllowTypeChange, PyArray1, PyArrayLike1};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use tractive::cycle::DriveCycle;

use crate::errors::cycle_error;

/// A drive cycle: time s, speed m/s, grade rad.
#[pyclass(name = "Cycle", module = "tractive._tractive", frozen)]
#[derive(Clone)]
pub struct PyCycle {
    /// The cycle.
    pub cycle: DriveCycle,
}

/// A cycle from what Python gives: a `Cycle`, or a built-in name or CSV path.
pub fn resolve(py: Python<'_>, c: &Bound<'_, PyAny>) -> PyResult<DriveCycle> {
    if let Ok(pc) = c.cast::<PyCycle>() {
        return Ok(pc.get().cycle.clone());
    }
    match c.extract::<PathBuf>() {
        Ok(p) => DriveCycle::load(&p.to_string_lossy()).map_err(|e| cycle_error(py, &e)),
        Err(_) => Err(PyTypeError::new_err(format!(
            "cycle: a {} is not a cycle; give a built-in name, a CSV path or a tractive.Cycle",
            c.get_type().name()?
        ))),
    }
}

#[pymethods]
impl PyCycle {
    /// A built-in cycle (`tractive.cycles()`) or a cycle CSV file.
    #[staticmethod]
    fn load(py: Python<'_>, name_or_path: PathBuf) -> PyResult<Self> {
        DriveCycle::load(&name_or_path.to_string_lossy())
            .map(|cycle| Self { cycle })
            .map_err(|e| cycle_error(py, &e))
    }

    /// A cycle from arrays: time `t` in s (strictly increasing), speed `v` in m/s (≥ 0), grade in
    /// rad (|grade| < π/4; default level).
    #[staticmethod]
    #[pyo3(signature = (t, v, grade = None, name = "arrays"))]
    fn from_arrays(
        py: Python<'_>,
        t: PyArrayLike1<'_, f64, AllowTypeChange>,
        v: PyArrayLike1<'_, f64, AllowTypeChange>,
        grade: Option<PyArrayLike1<'_, f64, AllowTypeChange>>,
        name: &str,
    ) -> PyResult<Self> {
        let t = t.as_array().to_vec();
        let v = v.as_array().to_vec();
        let g = match grade {
            Some(g) => g.as_array().to_vec(),
            None => vec![0.0; t.len()],
        };
        DriveCycle::new(name, t, v, g).map(|cycle| Self { cycle }).map_err(|e| cycle_error(py, &e))
    }

    /// Its name.
    #[getter]
    fn name(&self) -> String {
        self.cycle.name().to_owned()
    }

    /// Sample times, s.
    #[getter]
    fn time_s<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.cycle.time_s())
    }

    /// Speeds, m/s.
    #[getter]
    fn speed_mps<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.cycle.speed_mps())
    }

    /// Grades, rad.
    #[getter]
    fn grade_rad<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.cycle.grade_rad())
    }

    /// Last time minus first, s.
    #[getter]
    fn duration_s(&self) -> f64 {
        self.cycle.duration_s()
    }

    /// Distance (trapezoid rule), m.
    #[getter]
    fn distance_m(&self) -> f64 {
        self.cycle.stats().distance_m
    }

    fn __len__(&self) -> usize {
        self.cycle.len()
    }

    fn __repr__(&self) -> String {
        format!(
            "<tractive.Cycle {:?}: {} samples, {:.0} s, {:.3} km>",
            self.cycle.name(),
            self.cycle.len(),
            self.cycle.duration_s(),
            self.cycle.stats().distance_m / 1000.0
        )
    }
}

/// The built-in cycles: a list of dicts with `name`, `description`, `source`, `duration_s`,
/// `distance_km`, `max_speed_kmh`.
#[pyfunction]
pub fn cycles(py: Python<'_>) -> PyResult<Vec<Bound<'_, PyDict>>> {
    DriveCycle::builtins()
        .iter()
        .map(|b| {
            let c = DriveCycle::builtin(b.name).map_err(|e| cycle_error(py, &e))?;
            let s = c.stats();
            let d = PyDict::new(py);
            d.set_item("name", b.name)?;
            d.set_item("description", b.description)?;
            d.set_item("source", b.source)?;
            d.set_item("duration_s", s.duration_s)?;
            d.set_item("distance_km", s.distance_m / 1000.0)?;
            d.set_item("max_speed_kmh", s.max_speed_mps * 3.6)?;
            Ok(d)
        })
        .collect()
}
