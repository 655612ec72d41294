//! One FMU instance, the same for FMI 2.0 and FMI 3.0: the variables' values, the mode (the FMI
//! state machine), the model once initialised, and the log. The C functions in [`crate::fmi2`]
//! and [`crate::fmi3`] are thin adapters over it; every misuse here is an `Err` with a message
//! the adapter logs and turns into `fmi2Error` / `fmi3Error`.
//!
//! Modes: `Instantiated` (parameters and inputs may be set; FMI 2's `setupExperiment`) →
//! `Initialization` (still settable) → `exitInitializationMode` builds the model from the file
//! with the parameters written into it ([`crate::flat::with_overrides`]) → `Step` (`doStep`,
//! inputs settable, outputs readable, state get/set) → `Terminated`. `reset` returns to
//! `Instantiated` with the start values. A model failure (a bad parameter, a solver failure)
//! puts the instance in `Error`, where only getting values, reset and free are allowed.

mod serial;

use std::ffi::c_void;

use crate::flat::{self, Scalar};
use crate::model::Model;
use crate::spec::{Causality, Spec};

/// The FMI state machine's modes this FMU has.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// After instantiation or reset.
    Instantiated,
    /// Between enter and exit initialisation mode.
    Initialization,
    /// Stepping.
    Step,
    /// After terminate.
    Terminated,
    /// After a model failure.
    Error,
}

/// A status both FMI versions number the same way.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(i32)]
pub enum Status {
    /// OK.
    Ok = 0,
    /// Warning.
    Warning = 1,
    /// Discard.
    Discard = 2,
    /// Error.
    Error = 3,
    /// Fatal.
    Fatal = 4,
}

/// FMI 2's logger (variadic: called with the format `%s`).
pub type Fmi2Logger = unsafe extern "C" fn(
    *mut c_void,
    *const std::ffi::c_char,
    i32,
    *const std::ffi::c_char,
    *const std::ffi::c_char,
    ...
);
/// FMI 3's logger.
pub type Fmi3Logger =
    unsafe extern "C" fn(*mut c_void, i32, *const std::ffi::c_char, *const std::ffi::c_char);

/// Where log messages go.
#[derive(Debug, Clone, Copy)]
pub enum Logger {
    /// Nowhere.
    None,
    /// An FMI 2 logger and its environment.
    Fmi2(Fmi2Logger, *mut c_void),
    /// An FMI 3 logger and its environment.
    Fmi3(Fmi3Logger, *mut c_void),
}

impl Logger {
    /// Sends `message` (status, category) to the importer.
    pub fn log(&self, instance: &str, status: Status, category: &str, message: &str) {
        let c = |s: &str| std::ffi::CString::new(s.replace('\0', " ")).unwrap_or_default();
        let (name, cat, msg) = (c(instance), c(category), c(message));
        match *self {
            Logger::None => {}
            // SAFETY: the importer gave these callbacks for this purpose; the strings live to
            // the end of the call and the format `%s` takes exactly the one string given.
            Logger::Fmi2(f, env) => unsafe {
                f(env, name.as_ptr(), status as i32, cat.as_ptr(), c"%s".as_ptr(), msg.as_ptr());
            },
            Logger::Fmi3(f, env) => unsafe {
                f(env, status as i32, cat.as_ptr(), msg.as_ptr());
            },
        }
    }
}

/// What `getFMUstate` saves and `setFMUstate` restores.
#[derive(Debug, Clone)]
pub struct Snapshot {
    values: Vec<Scalar>,
    derivatives: Vec<f64>,
    time_s: f64,
    start_s: f64,
    stop_s: Option<f64>,
    mode: Mode,
    model: Option<Model>,
}

/// One instance.
#[derive(Debug)]
pub struct Instance {
    /// The instance name the importer gave.
    pub name: String,
    spec: Spec,
    values: Vec<Scalar>,
    derivatives: Vec<f64>,
    time_s: f64,
    start_s: f64,
    stop_s: Option<f64>,
    mode: Mode,
    model: Option<Model>,
    logger: Logger,
    /// Whether the importer asked for debug logging.
    pub logging_on: bool,
    /// The strings the last get-string call returned (valid until the next call).
    pub strings: Vec<std::ffi::CString>,
}

/// The inputs' values, in order.
fn inputs(spec: &Spec, values: &[Scalar]) -> Vec<f64> {
    let k0 = spec.first_input;
    (k0..k0 + spec.n_inputs)
        .map(|k| match values[k] {
            Scalar::Real(x) => x,
            _ => 0.0,
        })
        .collect()
}

/// The model of `spec` with the parameters in `values`, started at `start_s` with the inputs
/// in `values` (what `exitInitializationMode` builds).
fn build_model(spec: &Spec, values: &[Scalar], start_s: f64) -> Result<Model, String> {
    let max_step = match values[spec.max_step_vr] {
        Scalar::Real(h) if h > 0.0 && h <= spec.default_max_step_s * (1.0 + 1e-12) => h,
        ref other => {
            return Err(format!(
                "fmu.max_step_s = {other:?}: must be in (0, {}] s (what the model's fastest states allow)",
                spec.default_max_step_s
            ));
        }
    };
    let overrides: Vec<(&str, &Scalar)> = spec
        .variables
        .iter()
        .zip(values)
        .skip(spec.max_step_vr + 1)
        .filter(|(v, x)| v.start != **x)
        .map(|(v, x)| (v.name.as_str(), x))
        .collect();
    let mut model = flat::with_overrides(&spec.text, &overrides)
        .and_then(|text| Model::build(spec.config.source, &text, spec.base_dir.as_deref()))
        .map_err(|e| format!("the parameters do not make a model: {e}"))?;
    model.start(start_s, &inputs(spec, values), max_step)?;
    Ok(model)
}

/// Tolerance for matching the importer's communication point to the instance's time, s.
fn time_tolerance(t: f64) -> f64 {
    1e-9 * t.abs().max(1.0)
}

impl Instance {
    /// A new instance of `spec`.
    pub fn new(name: String, spec: Spec, logger: Logger, logging_on: bool) -> Self {
        let values = spec.variables.iter().map(|v| v.start.clone()).collect();
        let derivatives = vec![0.0; spec.n_inputs];
        Self {
            name,
            spec,
            values,
            derivatives,
            time_s: 0.0,
            start_s: 0.0,
            stop_s: None,
            mode: Mode::Instantiated,
            model: None,
            logger,
            logging_on,
            strings: Vec::new(),
        }
    }

    /// The mode.
    pub fn mode(&self) -> Mode {
        self.mode
    }

    /// Logs an error (always: an importer needs to know why) and returns [`Status::Error`].
    pub fn error(&self, message: &str) -> Status {
        self.logger.log(&self.name, Status::Error, "logStatusError", message);
        Status::Error
    }

    /// Logs a debug message when logging is on.
    pub fn debug(&self, message: &str) {
        if self.logging_on {
            self.logger.log(&self.name, Status::Ok, "logAll", message);
        }
    }

    /// The status of `r`: OK, or the error logged.
    pub fn status(&self, r: Result<(), String>) -> Status {
        match r {
            Ok(()) => Status::Ok,
            Err(m) => self.error(&m),
        }
    }

    /// A model failure: logged, the instance in `Error`.
    fn fail(&mut self, message: String) -> String {
        self.mode = Mode::Error;
        message
    }

    /// Marks the instance failed (a panic caught at the boundary).
    pub fn poison(&mut self) {
        self.mode = Mode::Error;
    }

    fn expect(&self, allowed: &[Mode], call: &str) -> Result<(), String> {
        if allowed.contains(&self.mode) {
            Ok(())
        } else {
            Err(format!("{call} is not allowed in mode {:?} (allowed in {allowed:?})", self.mode))
        }
    }

    /// FMI 2's `setupExperiment`, FMI 3's arguments of `enterInitializationMode`.
    pub fn setup_experiment(&mut self, start_s: f64, stop_s: Option<f64>, call: &str) -> Result<(), String> {
        self.expect(&[Mode::Instantiated], call)?;
        if !start_s.is_finite() {
            return Err(format!("{call}: start time {start_s} is not a finite number"));
        }
        if let Some(stop) = stop_s
            && (stop.is_nan() || stop < start_s)
        {
            return Err(format!("{call}: stop time {stop} s before the start time {start_s} s"));
        }
        self.start_s = start_s;
        self.time_s = start_s;
        self.stop_s = stop_s;
        Ok(())
    }

    /// `enterInitializationMode`.
    pub fn enter_initialization(&mut self, call: &str) -> Result<(), String> {
        self.expect(&[Mode::Instantiated], call)?;
        self.mode = Mode::Initialization;
        Ok(())
    }

    /// `exitInitializationMode`: builds the model with the parameters set.
    pub fn exit_initialization(&mut self, call: &str) -> Result<(), String> {
        self.expect(&[Mode::Initialization], call)?;
        let model = match build_model(&self.spec, &self.values, self.start_s) {
            Ok(m) => m,
            Err(e) => return Err(self.fail(e)),
        };
        self.debug(&format!("initialised at t = {} s", self.start_s));
        self.model = Some(model);
        self.mode = Mode::Step;
        Ok(())
    }

    fn inputs(&self) -> Vec<f64> {
        inputs(&self.spec, &self.values)
    }

    /// `doStep(t, h)`.
    pub fn do_step(&mut self, t_s: f64, h_s: f64, call: &str) -> Result<(), String> {
        self.expect(&[Mode::Step], call)?;
        if h_s.is_nan() || h_s <= 0.0 || !h_s.is_finite() {
            return Err(format!("{call}: the communication step {h_s} s must be a positive number"));
        }
        if (t_s - self.time_s).abs() > time_tolerance(self.time_s) {
            return Err(format!(
                "{call}: the communication point {t_s} s is not the instance's time {} s",
                self.time_s
            ));
        }
        let end = self.time_s + h_s;
        if let Some(stop) = self.stop_s
            && end > stop + time_tolerance(stop)
        {
            return Err(format!("{call}: a step to {end} s goes past the stop time {stop} s"));
        }
        let max_step = match self.values[self.spec.max_step_vr] {
            Scalar::Real(h) => h,
            _ => self.spec.default_max_step_s,
        };
        let u = self.inputs();
        let (t, du) = (self.time_s, self.derivatives.clone());
        let Some(model) = self.model.as_mut() else {
            return Err(format!("{call}: no model (not initialised)"));
        };
        if let Err(e) = model.do_step(t, h_s, &u, &du, max_step) {
            return Err(self.fail(format!("{call}: {e}")));
        }
        self.time_s = end;
        Ok(())
    }

    /// `terminate`.
    pub fn terminate(&mut self, call: &str) -> Result<(), String> {
        self.expect(&[Mode::Step, Mode::Initialization, Mode::Error], call)?;
        self.mode = Mode::Terminated;
        Ok(())
    }

    /// `reset`: back to `Instantiated` with every start value.
    pub fn reset(&mut self) {
        self.values = self.spec.variables.iter().map(|v| v.start.clone()).collect();
        self.derivatives = vec![0.0; self.spec.n_inputs];
        self.time_s = 0.0;
        self.start_s = 0.0;
        self.stop_s = None;
        self.model = None;
        self.mode = Mode::Instantiated;
    }

    fn variable(&self, vr: u32, call: &str) -> Result<usize, String> {
        let k = vr as usize;
        if k < self.spec.variables.len() {
            Ok(k)
        } else {
            Err(format!(
                "{call}: unknown value reference {vr} (this FMU has 0 to {})",
                self.spec.variables.len() - 1
            ))
        }
    }

    /// The value of `vr`.
    pub fn get(&self, vr: u32, call: &str) -> Result<Scalar, String> {
        let k = self.variable(vr, call)?;
        let v = &self.spec.variables[k];
        match v.causality {
            Causality::Independent => Ok(Scalar::Real(self.time_s)),
            Causality::Output => match &self.model {
                Some(m) => Ok(Scalar::Real(m.outputs()[self.spec.output_index[k - 1]])),
                None => Err(format!("{call}: output `{}` is known after exitInitializationMode", v.name)),
            },
            Causality::Input | Causality::Parameter => Ok(self.values[k].clone()),
        }
    }

    /// Sets `vr` to `x` (same type as the variable).
    pub fn set(&mut self, vr: u32, x: Scalar, call: &str) -> Result<(), String> {
        let k = self.check_set(vr, &x, call)?;
        self.values[k] = x;
        Ok(())
    }

    /// Whether `vr` may be set to `x` now: its index, or why not.
    pub fn check_set(&self, vr: u32, x: &Scalar, call: &str) -> Result<usize, String> {
        self.expect(&[Mode::Instantiated, Mode::Initialization, Mode::Step], call)?;
        let k = self.variable(vr, call)?;
        let v = &self.spec.variables[k];
        if std::mem::discriminant(&v.start) != std::mem::discriminant(x) {
            return Err(format!("{call}: `{}` is not of this type (it is {:?})", v.name, v.start));
        }
        match v.causality {
            Causality::Independent | Causality::Output => {
                return Err(format!("{call}: `{}` is an {:?} and cannot be set", v.name, v.causality));
            }
            Causality::Parameter if self.mode == Mode::Step => {
                return Err(format!(
                    "{call}: parameter `{}` is fixed after initialisation (reset the instance to change it)",
                    v.name
                ));
            }
            _ => {}
        }
        if let Scalar::Real(r) = *x {
            if !r.is_finite() {
                return Err(format!("{call}: `{}` = {r} is not a finite number", v.name));
            }
            if let Some((lo, hi)) = v.range
                && !(lo..=hi).contains(&r)
            {
                return Err(format!("{call}: `{}` = {r} is outside its range [{lo}, {hi}]", v.name));
            }
        }
        Ok(k)
    }

    /// FMI 2's `setRealInputDerivatives` (first order only).
    pub fn set_input_derivative(
        &mut self,
        vr: u32,
        order: i32,
        value: f64,
        call: &str,
    ) -> Result<(), String> {
        self.expect(&[Mode::Instantiated, Mode::Initialization, Mode::Step], call)?;
        let k = self.variable(vr, call)?;
        let first = self.spec.first_input;
        if !(first..first + self.spec.n_inputs).contains(&k) {
            return Err(format!("{call}: `{}` is not an input", self.spec.variables[k].name));
        }
        if order != 1 {
            return Err(format!(
                "{call}: derivative order {order}; this FMU interpolates inputs linearly (order 1)"
            ));
        }
        if !value.is_finite() {
            return Err(format!("{call}: derivative {value} is not a finite number"));
        }
        self.derivatives[k - first] = value;
        Ok(())
    }

    /// `getFMUstate`.
    pub fn snapshot(&self, call: &str) -> Result<Snapshot, String> {
        self.expect(&[Mode::Instantiated, Mode::Initialization, Mode::Step, Mode::Terminated], call)?;
        Ok(Snapshot {
            values: self.values.clone(),
            derivatives: self.derivatives.clone(),
            time_s: self.time_s,
            start_s: self.start_s,
            stop_s: self.stop_s,
            mode: self.mode,
            model: self.model.clone(),
        })
    }

    /// `setFMUstate`.
    pub fn restore(&mut self, s: &Snapshot, call: &str) -> Result<(), String> {
        self.expect(&[Mode::Instantiated, Mode::Initialization, Mode::Step, Mode::Terminated], call)?;
        if s.values.len() != self.values.len() {
            return Err(format!("{call}: the state is of another FMU"));
        }
        self.values.clone_from(&s.values);
        self.derivatives.clone_from(&s.derivatives);
        self.time_s = s.time_s;
        self.start_s = s.start_s;
        self.stop_s = s.stop_s;
        self.mode = s.mode;
        self.model.clone_from(&s.model);
        Ok(())
    }
}
