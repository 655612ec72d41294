//! `tractive.Vehicle`: a vehicle file (preset, path or dict) with dotted-key overrides, validated
//! by the library exactly as `tractive run --vehicle` validates it, and its keys by item access.
//!
//! Errors keep the file's own lines: the file is first loaded as it is (its errors are the
//! CLI's, word for word); overrides are then applied to its TOML tree and the result validated
//! again, and an error there names the override it comes from (or, for a key the override did
//! not touch, that key's line in the original file).

use std::path::{Path, PathBuf};

use pyo3::exceptions::{PyKeyError, PyTypeError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use tractive::error::LoadError;
use tractive::vehicle::Vehicle;

use crate::convert::{from_toml, to_toml};
use crate::errors::{Place, VehicleFileError, load_error, raise};
use tractive::vehicle::dotted;

/// A vehicle file as given, with the overrides on it, and the vehicle it validates into.
#[derive(Clone)]
pub struct Source {
    /// Where it comes from, as errors name it (`preset \`muev\``, a path, `vehicle dict`).
    pub source: String,
    /// The file's TOML text.
    pub text: String,
    /// The folder relative paths in it resolve against.
    pub base_dir: Option<PathBuf>,
    /// Dotted keys and the values put on them, in order.
    pub overrides: Vec<(String, toml::Value)>,
    /// The validated vehicle.
    pub vehicle: Vehicle,
}

impl Source {
    /// A preset by name (any case) or a vehicle TOML file, as [`Vehicle::load`] reads them.
    pub fn load(py: Python<'_>, name_or_path: &str) -> PyResult<Self> {
        let (source, text, base_dir) = match tractive::presets::vehicle(name_or_path) {
            Some(p) => (format!("preset `{}`", p.name), p.toml.to_owned(), None),
            None if Path::new(name_or_path).exists() || name_or_path.contains(['/', '.']) => {
                let path = Path::new(name_or_path);
                let text = tractive::error::read_toml_text(path).map_err(|e| load_error(py, &e))?;
                (path.display().to_string(), text, path.parent().map(Path::to_path_buf))
            }
            // The library's own "no preset; presets: …".
            None => {
                return Err(Vehicle::load(name_or_path).err().map_or_else(
                    || {
                        raise::<VehicleFileError>(
                            py,
                            format!("no vehicle `{name_or_path}`"),
                            Place::default(),
                        )
                    },
                    |e| load_error(py, &e),
                ));
            }
        };
        Self::new(py, source, text, base_dir, Vec::new())
    }

    /// A vehicle given as a dict of the file's tables.
    pub fn from_dict(py: Python<'_>, d: &Bound<'_, PyDict>) -> PyResult<Self> {
        let tree = to_toml(d.as_any(), "vehicle")?;
        let text = toml::to_string(&tree)
            .map_err(|e| raise::<VehicleFileError>(py, format!("vehicle dict: {e}"), Place::default()))?;
        Self::new(py, "vehicle dict".into(), text, None, Vec::new())
    }

    fn new(
        py: Python<'_>,
        source: String,
        text: String,
        base_dir: Option<PathBuf>,
        overrides: Vec<(String, toml::Value)>,
    ) -> PyResult<Self> {
        let vehicle =
            Vehicle::from_toml_str(&text, &source, base_dir.as_deref()).map_err(|e| load_error(py, &e))?;
        let mut s = Self { source, text, base_dir, overrides: Vec::new(), vehicle };
        if !overrides.is_empty() {
            s = s.with(py, overrides)?;
        }
        Ok(s)
    }

    /// The same file with `more` overrides after its own.
    pub fn with(&self, py: Python<'_>, more: Vec<(String, toml::Value)>) -> PyResult<Self> {
        if more.is_empty() {
            return Ok(self.clone());
        }
        let mut overrides = self.overrides.clone();
        overrides.extend(more);
        let mut tree: toml::Value = toml::from_str(&self.text)
            .map_err(|e| raise::<VehicleFileError>(py, format!("{}: {e}", self.source), self.place(None)))?;
        for (k, v) in &overrides {
            let segs = dotted::parse(k).map_err(|m| raise::<VehicleFileError>(py, m, self.place(Some(k))))?;
            dotted::set(&mut tree, k, &segs, v.clone()).map_err(|m| {
                raise::<VehicleFileError>(py, format!("{}: override {m}", self.source), self.place(Some(k)))
            })?;
        }
        let edited = toml::to_string(&tree)
            .map_err(|e| raise::<VehicleFileError>(py, format!("{}: {e}", self.source), self.place(None)))?;
        let what = format!("{} with {}", self.source, describe(&overrides));
        let vehicle = Vehicle::from_toml_str(&edited, &what, self.base_dir.as_deref())
            .map_err(|e| self.override_error(py, &e, &overrides, &what))?;
        Ok(Self {
            source: self.source.clone(),
            text: self.text.clone(),
            base_dir: self.base_dir.clone(),
            overrides,
            vehicle,
        })
    }

    fn place(&self, key: Option<&str>) -> Place {
        Place { file: Some(self.source.clone()), line: None, key: key.map(str::to_owned) }
    }

    /// An error of the overridden file, placed: on the override it comes from, or on the line of
    /// the original file that holds the key.
    fn override_error(
        &self,
        py: Python<'_>,
        e: &LoadError,
        overrides: &[(String, toml::Value)],
        what: &str,
    ) -> PyErr {
        match e {
            LoadError::Param { error, .. } => {
                let field = error.field();
                let by = overrides.iter().rev().find(|(k, _)| {
                    field == k || field.starts_with(&format!("{k}.")) || field.starts_with(&format!("{k}["))
                });
                match by {
                    Some((k, v)) => raise::<VehicleFileError>(
                        py,
                        format!("{}: override `{k}` = {v}: {error}", self.source),
                        self.place(Some(field)),
                    ),
                    None => {
                        let line = tractive::error::find_key_line(&self.text, field);
                        let at = line.map_or(self.source.clone(), |l| format!("{}:{l}", self.source));
                        raise::<VehicleFileError>(
                            py,
                            format!("{at}: {error} (with {})", describe(overrides)),
                            Place { line, ..self.place(Some(field)) },
                        )
                    }
                }
            }
            LoadError::Syntax { message, .. } => {
                raise::<VehicleFileError>(py, format!("{what}: {message}"), self.place(None))
            }
            other => load_error(py, other),
        }
    }

    /// The validated file as a TOML tree (every key, defaults included).
    pub fn tree(&self, py: Python<'_>) -> PyResult<toml::Value> {
        toml::Value::try_from(&self.vehicle.config)
            .map_err(|e| raise::<VehicleFileError>(py, format!("{}: {e}", self.source), self.place(None)))
    }
}

/// `k = v, …` for messages.
fn describe(overrides: &[(String, toml::Value)]) -> String {
    overrides.iter().map(|(k, v)| format!("{k} = {v}")).collect::<Vec<_>>().join(", ")
}

/// Overrides from a dict of dotted keys (`body__curb_mass_kg` is read as `body.curb_mass_kg`,
/// for keyword arguments).
pub fn overrides(d: Option<&Bound<'_, PyDict>>) -> PyResult<Vec<(String, toml::Value)>> {
    let Some(d) = d else { return Ok(Vec::new()) };
    d.iter()
        .map(|(k, v)| {
            let k: String =
                k.extract().map_err(|_| PyTypeError::new_err("an override key that is not a string"))?;
            let k = k.replace("__", ".");
            let v = to_toml(&v, &k)?;
            Ok((k, v))
        })
        .collect()
}

/// A vehicle file, validated: `Vehicle.load("muev")`, `Vehicle.load("my.toml", **{"body.curb_mass_kg": 120})`,
/// `Vehicle.load({...})`; `v["driveline.gear_ratio"]` reads a key, `v["driveline.gear_ratio"] = 5.0`
/// sets it (validated again; on an error nothing changes).
#[pyclass(name = "Vehicle", module = "tractive._tractive")]
#[derive(Clone)]
pub struct PyVehicle {
    /// The file and its vehicle.
    pub inner: Source,
}

/// A vehicle from what Python gives: a `Vehicle`, a preset name or path (`str` or `os.PathLike`)
/// or a dict; then `more` overrides.
pub fn resolve(py: Python<'_>, v: &Bound<'_, PyAny>, more: Vec<(String, toml::Value)>) -> PyResult<Source> {
    let base = if let Ok(pv) = v.cast::<PyVehicle>() {
        pv.borrow().inner.clone()
    } else if let Ok(d) = v.cast::<PyDict>() {
        Source::from_dict(py, d)?
    } else if let Ok(s) = v.extract::<PathBuf>() {
        Source::load(py, &s.to_string_lossy())?
    } else {
        return Err(PyTypeError::new_err(format!(
            "vehicle: a {} is not a vehicle; give a preset name, a path, a dict or a tractive.Vehicle",
            v.get_type().name()?
        )));
    };
    base.with(py, more)
}

#[pymethods]
impl PyVehicle {
    /// Loads a preset (any case), a vehicle TOML file or a dict, with dotted-key overrides.
    #[staticmethod]
    #[pyo3(signature = (vehicle, **overrides))]
    fn load(
        py: Python<'_>,
        vehicle: &Bound<'_, PyAny>,
        overrides: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        Ok(Self { inner: resolve(py, vehicle, self::overrides(overrides)?)? })
    }

    /// The same vehicle with more overrides (dotted keys; `a__b` for `a.b`).
    #[pyo3(signature = (**overrides))]
    fn with_overrides(&self, py: Python<'_>, overrides: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        Ok(Self { inner: self.inner.with(py, self::overrides(overrides)?)? })
    }

    /// The vehicle's name.
    #[getter]
    fn name(&self) -> String {
        self.inner.vehicle.name.clone()
    }

    /// Where the file comes from.
    #[getter]
    fn source(&self) -> String {
        self.inner.source.clone()
    }

    /// The overrides applied, as a dict of dotted keys.
    #[getter]
    fn overrides<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (k, v) in &self.inner.overrides {
            d.set_item(k, from_toml(py, v)?)?;
        }
        Ok(d)
    }

    /// Every dotted key of the file (arrays of numbers as one key; `key[i]` reads an entry).
    fn keys(&self, py: Python<'_>) -> PyResult<Vec<String>> {
        Ok(dotted::leaves(&self.inner.tree(py)?))
    }

    fn __getitem__<'py>(&self, py: Python<'py>, key: &str) -> PyResult<Bound<'py, PyAny>> {
        let tree = self.inner.tree(py)?;
        let segs = dotted::parse(key).map_err(PyKeyError::new_err)?;
        match dotted::get(&tree, &segs) {
            Some(v) => from_toml(py, v),
            None => Err(PyKeyError::new_err(format!(
                "`{key}` is not a key of {}'s file; see Vehicle.keys()",
                self.inner.vehicle.name
            ))),
        }
    }

    fn __setitem__(&mut self, py: Python<'_>, key: &str, value: &Bound<'_, PyAny>) -> PyResult<()> {
        let v = to_toml(value, key)?;
        self.inner = self.inner.with(py, vec![(key.to_owned(), v)])?;
        Ok(())
    }

    fn __contains__(&self, py: Python<'_>, key: &str) -> PyResult<bool> {
        let tree = self.inner.tree(py)?;
        Ok(dotted::parse(key).is_ok_and(|s| dotted::get(&tree, &s).is_some()))
    }

    fn __len__(&self, py: Python<'_>) -> PyResult<usize> {
        Ok(self.keys(py)?.len())
    }

    fn __iter__(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        let keys = self.keys(py)?;
        Ok(keys.into_pyobject(py)?.try_iter()?.into_any().unbind())
    }

    /// The file's tables as a dict (every key, defaults included).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        from_toml(py, &self.inner.tree(py)?)
    }

    /// The file as TOML text (the validated tree; comments are not kept).
    fn to_toml(&self, py: Python<'_>) -> PyResult<String> {
        toml::to_string(&self.inner.tree(py)?)
            .map_err(|e| raise::<VehicleFileError>(py, e.to_string(), Place::default()))
    }

    fn __repr__(&self) -> String {
        let o = if self.inner.overrides.is_empty() {
            String::new()
        } else {
            format!(" with {}", describe(&self.inner.overrides))
        };
        format!("<tractive.Vehicle {:?} from {}{o}>", self.inner.vehicle.name, self.inner.source)
    }
}
