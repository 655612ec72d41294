//! `tractive.Plant`: the open plant of a vehicle (battery, motor with its controller, the
//! vehicle on the road; `tractive::sim::vehicle_plant`) without driver or VCU, stepped from
//! Python: named inputs in, named outputs out, one at a time or as numpy arrays.

use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use tractive::plant::{Plant, PlantError as LibPlantError};

use crate::errors::{ParameterError, Place, SimulationError, param_error, raise};
use crate::vehicle;

/// A plant error as a Python exception: bad names, inputs and steps are `ParameterError`, a run
/// that cannot go on `SimulationError`.
fn plant_error(py: Python<'_>, e: &LibPlantError) -> PyErr {
    match e {
        LibPlantError::Param(p) => param_error::<ParameterError>(py, p),
        LibPlantError::UnknownInput { name, .. } | LibPlantError::UnknownOutput { name, .. } => {
            raise::<ParameterError>(py, e.to_string(), Place { key: Some(name.clone()), ..Place::default() })
        }
        LibPlantError::NonFiniteInput { name, .. } => {
            raise::<ParameterError>(py, e.to_string(), Place { key: Some(name.clone()), ..Place::default() })
        }
        LibPlantError::BadStep { .. } => raise::<ParameterError>(py, e.to_string(), Place::default()),
        _ => raise::<SimulationError>(py, e.to_string(), Place::default()),
    }
}

/// A vehicle's open plant: `Plant(vehicle, soc0=None, **overrides)`; `set_input(name, value)`,
/// `step(h)`, `output(name)`; `set_inputs(array)`, `outputs()`, `simulate(h, inputs)`.
#[pyclass(name = "Plant", module = "tractive._tractive")]
pub struct PyPlant {
    plant: Plant,
    /// The plant's slot of each input, in `input_names` order.
    slots: Vec<usize>,
}

#[pymethods]
impl PyPlant {
    #[new]
    #[pyo3(signature = (vehicle, soc0 = None, **overrides))]
    fn new(
        py: Python<'_>,
        vehicle: &Bound<'_, PyAny>,
        soc0: Option<f64>,
        overrides: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let v = vehicle::resolve(py, vehicle, vehicle::overrides(overrides)?)?.vehicle;
        let plant = tractive::sim::vehicle_plant(&v, soc0).map_err(|e| plant_error(py, &e))?;
        let slots = plant
            .input_names()
            .iter()
            .map(|n| plant.input_index(n))
            .collect::<Result<Vec<_>, _>>()
            .map_err(|e| plant_error(py, &e))?;
        Ok(Self { plant, slots })
    }

    /// The inputs' names, in the order `set_inputs` takes them.
    #[getter]
    fn input_names(&self) -> Vec<String> {
        self.plant.input_names().into_iter().map(str::to_owned).collect()
    }

    /// The outputs' names, in the order `outputs()` gives them.
    #[getter]
    fn output_names(&self) -> Vec<String> {
        self.plant.outputs().iter().map(|o| o.name.clone()).collect()
    }

    /// The outputs' units, in `output_names` order.
    #[getter]
    fn output_units(&self) -> Vec<&'static str> {
        self.plant.outputs().iter().map(|o| o.unit).collect()
    }

    /// Time, s.
    #[getter]
    fn time_s(&self) -> f64 {
        self.plant.time_s()
    }

    /// The step the drive's windings allow with RK4, s.
    #[getter]
    fn recommended_step_s(&self) -> f64 {
        self.plant.recommended_step_s()
    }

    /// Sets an input by name; it holds until set again.
    fn set_input(&mut self, py: Python<'_>, name: &str, value: f64) -> PyResult<()> {
        self.plant.set_input(name, value).map_err(|e| plant_error(py, &e))
    }

    /// An input's present value.
    fn input(&self, py: Python<'_>, name: &str) -> PyResult<f64> {
        self.plant.input(name).map_err(|e| plant_error(py, &e))
    }

    /// Sets every input from an array in `input_names` order.
    fn set_inputs(&mut self, py: Python<'_>, values: PyReadonlyArray1<'_, f64>) -> PyResult<()> {
        let values = values.as_array();
        let n = self.slots.len();
        if values.len() != n {
            return Err(raise::<ParameterError>(
                py,
                format!("{} values given for {n} inputs", values.len()),
                Place::default(),
            ));
        }
        for (&k, &x) in self.slots.iter().zip(values.iter()) {
            self.plant.set_input_at(k, x).map_err(|e| plant_error(py, &e))?;
        }
        Ok(())
    }

    /// `n` steps of `h` seconds with the inputs held.
    #[pyo3(signature = (h, n = 1))]
    fn step(&mut self, py: Python<'_>, h: f64, n: u64) -> PyResult<()> {
        let plant = &mut self.plant;
        py.detach(|| (0..n).try_for_each(|_| plant.step(h))).map_err(|e| plant_error(py, &e))
    }

    /// An output by name.
    fn output(&self, py: Python<'_>, name: &str) -> PyResult<f64> {
        self.plant.output(name).map_err(|e| plant_error(py, &e))
    }

    /// Every output now, in `output_names` order.
    fn outputs<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let mut out = vec![0.0; self.plant.outputs().len()];
        self.plant.write_outputs(&mut out);
        PyArray1::from_vec(py, out)
    }

    /// Steps once per row of `inputs` (rows × `input_names`): sets the row, steps `h`, records
    /// every output; returns (rows + 1) × `output_names`, the first row the outputs before.
    fn simulate<'py>(
        &mut self,
        py: Python<'py>,
        h: f64,
        inputs: PyReadonlyArray2<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let u = inputs.as_array();
        let (ni, no) = (self.slots.len(), self.plant.outputs().len());
        if u.ncols() != ni {
            return Err(raise::<ParameterError>(
                py,
                format!("inputs has {} columns for {ni} inputs", u.ncols()),
                Place::default(),
            ));
        }
        let rows = u.nrows();
        let u: Vec<f64> = u.iter().copied().collect();
        let (plant, slots) = (&mut self.plant, &self.slots);
        let out = py.detach(|| -> Result<Vec<f64>, LibPlantError> {
            let mut y = vec![0.0; (rows + 1) * no];
            plant.write_outputs(&mut y[..no]);
            for r in 0..rows {
                for (j, &k) in slots.iter().enumerate() {
                    plant.set_input_at(k, u[r * ni + j])?;
                }
                plant.step(h)?;
                plant.write_outputs(&mut y[(r + 1) * no..(r + 2) * no]);
            }
            Ok(y)
        });
        let y = out.map_err(|e| plant_error(py, &e))?;
        PyArray1::from_vec(py, y).reshape([rows + 1, no])
    }

    /// Every energy channel so far: `{"<part>.<channel>_j": J}`.
    fn ledger<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for e in self.plant.ledger() {
            d.set_item(format!("{}.{}_j", e.part, e.channel.name()), e.energy_j)?;
        }
        Ok(d)
    }

    /// The energy balance since the start: `input_j`, `loss_j`, `output_j`, `stored_delta_j`,
    /// `residual_j`, `residual_fraction`.
    fn audit<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let a = self.plant.audit();
        let d = PyDict::new(py);
        d.set_item("input_j", a.input_j)?;
        d.set_item("loss_j", a.loss_j)?;
        d.set_item("output_j", a.output_j)?;
        d.set_item("stored_delta_j", a.stored_delta_j)?;
        d.set_item("residual_j", a.residual_j)?;
        d.set_item("residual_fraction", a.residual_fraction)?;
        Ok(d)
    }

    fn __repr__(&self) -> String {
        format!(
            "<tractive.Plant t = {} s, {} inputs, {} outputs>",
            self.plant.time_s(),
            self.plant.input_names().len(),
            self.plant.outputs().len()
        )
    }
}
