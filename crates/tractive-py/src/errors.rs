//! tractive's errors as Python exceptions: one hierarchy under `tractive.TractiveError`, each
//! exception carrying the library's own message (the file, line and dotted key the CLI prints)
//! and, as attributes, `file`, `line` and `key` where they are known (`None` where not).

use pyo3::exceptions::PyException;
use pyo3::prelude::*;
use pyo3::{PyTypeInfo, create_exception};
use tractive::cycle::CycleError;
use tractive::error::LoadError;
use tractive::params::ParamError;

create_exception!(
    tractive,
    TractiveError,
    PyException,
    "Every error tractive raises. `file`, `line` (1-based) and `key` (dotted) say where, when known."
);
create_exception!(
    tractive,
    VehicleFileError,
    TractiveError,
    "A vehicle (preset, file, dict or override) that does not load: syntax, unknown, missing or \
     mistyped key, or a value out of its range."
);
create_exception!(
    tractive,
    CycleFileError,
    TractiveError,
    "A drive cycle (name, CSV file or arrays) that does not load or is not a valid trace."
);
create_exception!(
    tractive,
    ParameterError,
    TractiveError,
    "A run option out of its range (mode, soc0, dt, sample, solver, rtol, a plant input or step)."
);
create_exception!(
    tractive,
    SimulationError,
    TractiveError,
    "A run that stopped (a solver failure, a state that left the numbers) or whose result is \
     impossible (SOC outside [0, 1], an energy audit that does not close)."
);
create_exception!(
    tractive,
    SweepError,
    TractiveError,
    "A sweep that cannot run: an axis, the design, a swept key, a shard or the output folder."
);
create_exception!(tractive, OutputError, TractiveError, "A report or another output that cannot be written.");

/// Where an error is, for the exception's attributes.
#[derive(Debug, Default, Clone)]
pub struct Place {
    /// The file (a path, `preset NAME`, `vehicle dict`).
    pub file: Option<String>,
    /// 1-based line.
    pub line: Option<usize>,
    /// Dotted key.
    pub key: Option<String>,
}

/// An exception of type `E` with `message` and the attributes of `place`.
pub fn raise<E: PyTypeInfo>(py: Python<'_>, message: impl Into<String>, place: Place) -> PyErr {
    let err = PyErr::new::<E, _>(message.into());
    let attrs = || -> PyResult<()> {
        let v = err.value(py);
        v.setattr("file", place.file.clone())?;
        v.setattr("line", place.line)?;
        v.setattr("key", place.key.clone())?;
        Ok(())
    };
    match attrs() {
        Ok(()) => err,
        Err(e) => e,
    }
}

/// A vehicle file's error.
pub fn load_error(py: Python<'_>, e: &LoadError) -> PyErr {
    let place = match e {
        LoadError::Io { path, .. } => Place { file: Some(path.clone()), ..Place::default() },
        LoadError::Empty { file } => Place { file: Some(file.clone()), ..Place::default() },
        LoadError::Syntax { at, .. } => Place { file: Some(at.source.clone()), line: at.line, key: None },
        LoadError::Param { at, error } => {
            Place { file: Some(at.source.clone()), line: at.line, key: Some(error.field().to_owned()) }
        }
        LoadError::UnknownPreset { .. } => Place::default(),
    };
    raise::<VehicleFileError>(py, e.to_string(), place)
}

/// A cycle's error, with its file and line where the variant has them.
pub fn cycle_error(py: Python<'_>, e: &CycleError) -> PyErr {
    let place = match e {
        CycleError::Io { file, .. } => Place { file: Some(file.clone()), ..Place::default() },
        CycleError::EmptyFile { file, line }
        | CycleError::Csv { file, line, .. }
        | CycleError::MissingColumn { file, line, .. }
        | CycleError::UnknownUnit { file, line, .. }
        | CycleError::BadHeader { file, line, .. }
        | CycleError::MissingValue { file, line, .. }
        | CycleError::NotANumber { file, line, .. }
        | CycleError::NotIncreasing { file, line, .. }
        | CycleError::OutOfRange { file, line, .. }
        | CycleError::ExtraFields { file, line, .. }
        | CycleError::TooFewRows { file, line, .. } => {
            Place { file: Some(file.clone()), line: Some(*line as usize), key: None }
        }
        _ => Place::default(),
    };
    raise::<CycleFileError>(py, e.to_string(), place)
}

/// A parameter's error (its dotted key as `key`).
pub fn param_error<E: PyTypeInfo>(py: Python<'_>, e: &ParamError) -> PyErr {
    raise::<E>(py, e.to_string(), Place { key: Some(e.field().to_owned()), ..Place::default() })
}

/// Registers the exceptions on the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("TractiveError", py.get_type::<TractiveError>())?;
    m.add("VehicleFileError", py.get_type::<VehicleFileError>())?;
    m.add("CycleFileError", py.get_type::<CycleFileError>())?;
    m.add("ParameterError", py.get_type::<ParameterError>())?;
    m.add("SimulationError", py.get_type::<SimulationError>())?;
    m.add("SweepError", py.get_type::<SweepError>())?;
    m.add("OutputError", py.get_type::<OutputError>())?;
    Ok(())
}
