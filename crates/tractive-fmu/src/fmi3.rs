//! The FMI 3.0 co-simulation C functions (`fmi3Functions.h`), over [`crate::instance`]: the
//! common functions and the co-simulation ones. Model exchange and scheduled execution are not
//! offered (their instantiation returns null, logged); variable types this FMU does not have
//! (Float32, the other integer widths, Binary, Clock) answer `fmi3Error` unless asked for none.
#![allow(non_snake_case)]

use std::ffi::{c_char, c_void};
use std::path::PathBuf;

use crate::access::{self, boolean, integer, real};
use crate::boundary::{self, c_str};
use crate::flat::Scalar;
use crate::instance::{Fmi3Logger, Instance, Logger, Snapshot, Status};
use crate::spec::Spec;

/// `fmi3Instance`.
pub type Fmi3Instance = *mut Instance;
/// `fmi3Status`.
pub type Fmi3Status = i32;
/// `fmi3FMUState`.
pub type FmuState = *mut Snapshot;

/// The FMI version.
#[unsafe(no_mangle)]
pub extern "C" fn fmi3GetVersion() -> *const c_char {
    c"3.0".as_ptr()
}

/// `fmi3SetDebugLogging` (categories are accepted and not filtered).
#[unsafe(no_mangle)]
pub extern "C" fn fmi3SetDebugLogging(
    i: Fmi3Instance,
    logging_on: bool,
    _n: usize,
    _categories: *const *const c_char,
) -> Fmi3Status {
    boundary::with(i, |inst| {
        inst.logging_on = logging_on;
        Status::Ok
    }) as i32
}

/// `fmi3InstantiateModelExchange`: not offered (null, logged).
///
/// # Safety
/// The strings are null or NUL-terminated.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3InstantiateModelExchange(
    name: *const c_char,
    _token: *const c_char,
    _resource_path: *const c_char,
    _visible: bool,
    _logging_on: bool,
    env: *mut c_void,
    log: Option<Fmi3Logger>,
) -> Fmi3Instance {
    // SAFETY: the caller's contract.
    let name = unsafe { c_str(name) }.unwrap_or("");
    if let Some(f) = log {
        Logger::Fmi3(f, env).log(name, Status::Error, "logStatusError", "this FMU is for co-simulation only");
    }
    std::ptr::null_mut()
}

/// `fmi3InstantiateScheduledExecution`: not offered (null, logged).
///
/// # Safety
/// The strings are null or NUL-terminated.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3InstantiateScheduledExecution(
    name: *const c_char,
    _token: *const c_char,
    _resource_path: *const c_char,
    _visible: bool,
    _logging_on: bool,
    env: *mut c_void,
    log: Option<Fmi3Logger>,
    _clock_update: *const c_void,
    _lock: *const c_void,
    _unlock: *const c_void,
) -> Fmi3Instance {
    // SAFETY: the caller's contract.
    let name = unsafe { c_str(name) }.unwrap_or("");
    if let Some(f) = log {
        Logger::Fmi3(f, env).log(name, Status::Error, "logStatusError", "this FMU is for co-simulation only");
    }
    std::ptr::null_mut()
}

/// `fmi3InstantiateCoSimulation`: reads the file from the resources, checks the token; null on
/// any failure (logged). Event mode and early return are not used.
///
/// # Safety
/// The strings are null or NUL-terminated.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3InstantiateCoSimulation(
    name: *const c_char,
    token: *const c_char,
    resource_path: *const c_char,
    _visible: bool,
    logging_on: bool,
    event_mode_used: bool,
    _early_return_allowed: bool,
    _required_intermediate: *const u32,
    _n_required: usize,
    env: *mut c_void,
    log: Option<Fmi3Logger>,
    _intermediate_update: *const c_void,
) -> Fmi3Instance {
    let logger = log.map_or(Logger::None, |f| Logger::Fmi3(f, env));
    // SAFETY: the caller's contract.
    let (name, token, path) = unsafe { (c_str(name), c_str(token), c_str(resource_path)) };
    let name = name.unwrap_or("").to_owned();
    let made = boundary::guarded(|| -> Result<Instance, String> {
        if event_mode_used {
            return Err("event mode is not supported (hasEventMode = false)".into());
        }
        let path = path.ok_or("resourcePath is null")?;
        let spec = Spec::from_resources(&PathBuf::from(path))?;
        match token {
            Some(t) if t == spec.token => {}
            other => {
                return Err(format!(
                    "instantiationToken {other:?} is not this FMU's {} (the model description and the resources differ)",
                    spec.token
                ));
            }
        }
        Ok(Instance::new(name.clone(), spec, logger, logging_on))
    });
    match made {
        Some(Ok(inst)) => boundary::register(inst),
        Some(Err(e)) => {
            logger.log(&name, Status::Error, "logStatusError", &format!("fmi3InstantiateCoSimulation: {e}"));
            std::ptr::null_mut()
        }
        None => {
            logger.log(
                &name,
                Status::Fatal,
                "logStatusFatal",
                "fmi3InstantiateCoSimulation: internal error (a panic)",
            );
            std::ptr::null_mut()
        }
    }
}

/// `fmi3FreeInstance` (a null or unknown handle is ignored).
#[unsafe(no_mangle)]
pub extern "C" fn fmi3FreeInstance(i: Fmi3Instance) {
    boundary::free(i);
}

/// `fmi3EnterInitializationMode` with the experiment's start and stop time.
#[unsafe(no_mangle)]
pub extern "C" fn fmi3EnterInitializationMode(
    i: Fmi3Instance,
    _tolerance_defined: bool,
    _tolerance: f64,
    start_time: f64,
    stop_time_defined: bool,
    stop_time: f64,
) -> Fmi3Status {
    boundary::with(i, |inst| {
        let call = "fmi3EnterInitializationMode";
        let r = inst
            .setup_experiment(start_time, stop_time_defined.then_some(stop_time), call)
            .and_then(|()| inst.enter_initialization(call));
        inst.status(r)
    }) as i32
}

/// `fmi3ExitInitializationMode`: builds the model with the parameters set.
#[unsafe(no_mangle)]
pub extern "C" fn fmi3ExitInitializationMode(i: Fmi3Instance) -> Fmi3Status {
    boundary::with(i, |inst| {
        let r = inst.exit_initialization("fmi3ExitInitializationMode");
        inst.status(r)
    }) as i32
}

/// `fmi3EnterEventMode`: no event mode (logged error).
#[unsafe(no_mangle)]
pub extern "C" fn fmi3EnterEventMode(i: Fmi3Instance) -> Fmi3Status {
    boundary::with(i, |inst| inst.error("fmi3EnterEventMode: this FMU has no event mode")) as i32
}

/// `fmi3EnterStepMode`: the instance is in step mode after initialisation already.
#[unsafe(no_mangle)]
pub extern "C" fn fmi3EnterStepMode(i: Fmi3Instance) -> Fmi3Status {
    boundary::with(i, |inst| match inst.mode() {
        crate::instance::Mode::Step => Status::Ok,
        m => inst.error(&format!("fmi3EnterStepMode: not allowed in mode {m:?}")),
    }) as i32
}

/// `fmi3Terminate`.
#[unsafe(no_mangle)]
pub extern "C" fn fmi3Terminate(i: Fmi3Instance) -> Fmi3Status {
    boundary::with(i, |inst| {
        let r = inst.terminate("fmi3Terminate");
        inst.status(r)
    }) as i32
}

/// `fmi3Reset`.
#[unsafe(no_mangle)]
pub extern "C" fn fmi3Reset(i: Fmi3Instance) -> Fmi3Status {
    boundary::with(i, |inst| {
        inst.reset();
        Status::Ok
    }) as i32
}

fn scalar_count(i: Fmi3Instance, call: &str, nvr: usize, n_values: usize) -> Result<(), Status> {
    if nvr == n_values {
        return Ok(());
    }
    Err(boundary::with(i, |inst| {
        inst.error(&format!("{call}: {n_values} values for {nvr} value references (this FMU has no arrays)"))
    }))
}

/// `fmi3GetFloat64`.
///
/// # Safety
/// Non-null arrays hold `nvr` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetFloat64(
    i: Fmi3Instance,
    vr: *const u32,
    nvr: usize,
    values: *mut f64,
    n_values: usize,
) -> Fmi3Status {
    if let Err(s) = scalar_count(i, "fmi3GetFloat64", nvr, n_values) {
        return s as i32;
    }
    // SAFETY: the caller's contract.
    unsafe { access::get(i, vr, nvr, values, "fmi3GetFloat64", real) as i32 }
}

/// `fmi3SetFloat64`.
///
/// # Safety
/// Non-null arrays hold `nvr` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetFloat64(
    i: Fmi3Instance,
    vr: *const u32,
    nvr: usize,
    values: *const f64,
    n_values: usize,
) -> Fmi3Status {
    if let Err(s) = scalar_count(i, "fmi3SetFloat64", nvr, n_values) {
        return s as i32;
    }
    // SAFETY: the caller's contract.
    unsafe { access::set(i, vr, nvr, values, "fmi3SetFloat64", Scalar::Real) as i32 }
}

/// `fmi3GetInt32`.
///
/// # Safety
/// Non-null arrays hold `nvr` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetInt32(
    i: Fmi3Instance,
    vr: *const u32,
    nvr: usize,
    values: *mut i32,
    n_values: usize,
) -> Fmi3Status {
    if let Err(s) = scalar_count(i, "fmi3GetInt32", nvr, n_values) {
        return s as i32;
    }
    // SAFETY: the caller's contract.
    unsafe { access::get(i, vr, nvr, values, "fmi3GetInt32", integer) as i32 }
}

/// `fmi3SetInt32`.
///
/// # Safety
/// Non-null arrays hold `nvr` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetInt32(
    i: Fmi3Instance,
    vr: *const u32,
    nvr: usize,
    values: *const i32,
    n_values: usize,
) -> Fmi3Status {
    if let Err(s) = scalar_count(i, "fmi3SetInt32", nvr, n_values) {
        return s as i32;
    }
    // SAFETY: the caller's contract.
    unsafe { access::set(i, vr, nvr, values, "fmi3SetInt32", Scalar::Integer) as i32 }
}

/// `fmi3GetBoolean`.
///
/// # Safety
/// Non-null arrays hold `nvr` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetBoolean(
    i: Fmi3Instance,
    vr: *const u32,
    nvr: usize,
    values: *mut bool,
    n_values: usize,
) -> Fmi3Status {
    if let Err(s) = scalar_count(i, "fmi3GetBoolean", nvr, n_values) {
        return s as i32;
    }
    // SAFETY: the caller's contract.
    unsafe { access::get(i, vr, nvr, values, "fmi3GetBoolean", boolean) as i32 }
}

/// `fmi3SetBoolean`.
///
/// # Safety
/// Non-null arrays hold `nvr` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetBoolean(
    i: Fmi3Instance,
    vr: *const u32,
    nvr: usize,
    values: *const bool,
    n_values: usize,
) -> Fmi3Status {
    if let Err(s) = scalar_count(i, "fmi3SetBoolean", nvr, n_values) {
        return s as i32;
    }
    // SAFETY: the caller's contract.
    unsafe { access::set(i, vr, nvr, values, "fmi3SetBoolean", Scalar::Boolean) as i32 }
}

/// `fmi3GetString`: the strings stay valid until the next string read of this instance.
///
/// # Safety
/// Non-null arrays hold `nvr` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetString(
    i: Fmi3Instance,
    vr: *const u32,
    nvr: usize,
    values: *mut *const c_char,
    n_values: usize,
) -> Fmi3Status {
    if let Err(s) = scalar_count(i, "fmi3GetString", nvr, n_values) {
        return s as i32;
    }
    // SAFETY: the caller's contract.
    unsafe { access::get_strings(i, vr, nvr, values, "fmi3GetString") as i32 }
}

/// `fmi3SetString`.
///
/// # Safety
/// Non-null arrays hold `nvr` elements, each a C string.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetString(
    i: Fmi3Instance,
    vr: *const u32,
    nvr: usize,
    values: *const *const c_char,
    n_values: usize,
) -> Fmi3Status {
    if let Err(s) = scalar_count(i, "fmi3SetString", nvr, n_values) {
        return s as i32;
    }
    // SAFETY: the caller's contract.
    unsafe { access::set_strings(i, vr, nvr, values, "fmi3SetString") as i32 }
}

/// Getters and setters of types this FMU has no variables of: OK for none, else a logged error.
macro_rules! no_such_type {
    ($($get:ident, $set:ident, $t:ty, $what:literal;)*) => {$(
        #[doc = concat!("`", stringify!($get), "`: this FMU has no ", $what, " variables.")]
        #[unsafe(no_mangle)]
        pub extern "C" fn $get(i: Fmi3Instance, _vr: *const u32, nvr: usize, _values: *mut $t, _n: usize) -> Fmi3Status {
            boundary::with(i, |inst| {
                if nvr == 0 { Status::Ok } else { inst.error(concat!(stringify!($get), ": this FMU has no ", $what, " variables")) }
            }) as i32
        }
        #[doc = concat!("`", stringify!($set), "`: this FMU has no ", $what, " variables.")]
        #[unsafe(no_mangle)]
        pub extern "C" fn $set(i: Fmi3Instance, _vr: *const u32, nvr: usize, _values: *const $t, _n: usize) -> Fmi3Status {
            boundary::with(i, |inst| {
                if nvr == 0 { Status::Ok } else { inst.error(concat!(stringify!($set), ": this FMU has no ", $what, " variables")) }
            }) as i32
        }
    )*};
}

no_such_type! {
    fmi3GetFloat32, fmi3SetFloat32, f32, "Float32";
    fmi3GetInt8, fmi3SetInt8, i8, "Int8";
    fmi3GetUInt8, fmi3SetUInt8, u8, "UInt8";
    fmi3GetInt16, fmi3SetInt16, i16, "Int16";
    fmi3GetUInt16, fmi3SetUInt16, u16, "UInt16";
    fmi3GetUInt32, fmi3SetUInt32, u32, "UInt32";
    fmi3GetInt64, fmi3SetInt64, i64, "Int64";
    fmi3GetUInt64, fmi3SetUInt64, u64, "UInt64";
}

/// `fmi3GetBinary`: no Binary variables.
#[unsafe(no_mangle)]
pub extern "C" fn fmi3GetBinary(
    i: Fmi3Instance,
    _vr: *const u32,
    nvr: usize,
    _sizes: *mut usize,
    _values: *mut *const u8,
    _n: usize,
) -> Fmi3Status {
    boundary::with(
        i,
        |inst| if nvr == 0 { Status::Ok } else { inst.error("fmi3GetBinary: no Binary variables") },
    ) as i32
}

/// `fmi3SetBinary`: no Binary variables.
#[unsafe(no_mangle)]
pub extern "C" fn fmi3SetBinary(
    i: Fmi3Instance,
    _vr: *const u32,
    nvr: usize,
    _sizes: *const usize,
    _values: *const *const u8,
    _n: usize,
) -> Fmi3Status {
    boundary::with(
        i,
        |inst| if nvr == 0 { Status::Ok } else { inst.error("fmi3SetBinary: no Binary variables") },
    ) as i32
}

/// `fmi3GetClock`: no clocks.
#[unsafe(no_mangle)]
pub extern "C" fn fmi3GetClock(
    i: Fmi3Instance,
    _vr: *const u32,
    nvr: usize,
    _values: *mut bool,
) -> Fmi3Status {
    boundary::with(i, |inst| if nvr == 0 { Status::Ok } else { inst.error("fmi3GetClock: no clocks") }) as i32
}

/// `fmi3SetClock`: no clocks.
#[unsafe(no_mangle)]
pub extern "C" fn fmi3SetClock(
    i: Fmi3Instance,
    _vr: *const u32,
    nvr: usize,
    _values: *const bool,
) -> Fmi3Status {
    boundary::with(i, |inst| if nvr == 0 { Status::Ok } else { inst.error("fmi3SetClock: no clocks") }) as i32
}

/// `fmi3GetNumberOfVariableDependencies`: not provided (the model structure lists none).
#[unsafe(no_mangle)]
pub extern "C" fn fmi3GetNumberOfVariableDependencies(
    i: Fmi3Instance,
    _vr: u32,
    _n: *mut usize,
) -> Fmi3Status {
    boundary::with(i, |inst| inst.error("fmi3GetNumberOfVariableDependencies: dependencies are not provided"))
        as i32
}

/// `fmi3GetVariableDependencies`: not provided.
#[unsafe(no_mangle)]
pub extern "C" fn fmi3GetVariableDependencies(
    i: Fmi3Instance,
    _dependent: u32,
    _element_dependent: *mut usize,
    _independents: *mut u32,
    _element_independents: *mut usize,
    _kinds: *mut i32,
    _n: usize,
) -> Fmi3Status {
    boundary::with(i, |inst| inst.error("fmi3GetVariableDependencies: dependencies are not provided")) as i32
}

/// `fmi3GetFMUState`: a copy of the whole instance state, in memory.
///
/// # Safety
/// `state` is null or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetFMUState(i: Fmi3Instance, state: *mut FmuState) -> Fmi3Status {
    boundary::with(i, |inst| {
        if state.is_null() {
            return inst.error("fmi3GetFMUState: the state pointer is null");
        }
        match inst.snapshot("fmi3GetFMUState") {
            Ok(s) => {
                // SAFETY: checked non-null; the caller's contract.
                let old = unsafe { *state };
                if boundary::state(old).is_some() {
                    boundary::free_state(old);
                }
                // SAFETY: as above.
                unsafe { *state = boundary::register_state(s) };
                Status::Ok
            }
            Err(e) => inst.error(&e),
        }
    }) as i32
}

/// `fmi3SetFMUState`.
#[unsafe(no_mangle)]
pub extern "C" fn fmi3SetFMUState(i: Fmi3Instance, state: FmuState) -> Fmi3Status {
    boundary::with(i, |inst| match boundary::state(state) {
        Some(s) => {
            let r = inst.restore(s, "fmi3SetFMUState");
            inst.status(r)
        }
        None => inst.error("fmi3SetFMUState: not a state of this FMU (null or freed)"),
    }) as i32
}

/// `fmi3FreeFMUState`.
///
/// # Safety
/// `state` is null or points to a state handle.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3FreeFMUState(i: Fmi3Instance, state: *mut FmuState) -> Fmi3Status {
    boundary::with(i, |inst| {
        if state.is_null() {
            return inst.error("fmi3FreeFMUState: the state pointer is null");
        }
        // SAFETY: checked non-null; the caller's contract.
        let s = unsafe { *state };
        if s.is_null() {
            return Status::Ok;
        }
        if boundary::free_state(s) {
            // SAFETY: as above.
            unsafe { *state = std::ptr::null_mut() };
            Status::Ok
        } else {
            inst.error("fmi3FreeFMUState: not a state of this FMU")
        }
    }) as i32
}

/// `fmi3SerializedFMUStateSize`: the byte length of a state's serialised form
/// (`instance/serial.rs`).
///
/// # Safety
/// `size` is null or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SerializedFMUStateSize(
    i: Fmi3Instance,
    state: FmuState,
    size: *mut usize,
) -> Fmi3Status {
    // SAFETY: the caller's contract.
    unsafe { access::serialized_size(i, state, size, "fmi3SerializedFMUStateSize") as i32 }
}

/// `fmi3SerializeFMUState`: a state as bytes.
///
/// # Safety
/// `bytes` is null or points to `size` writable bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SerializeFMUState(
    i: Fmi3Instance,
    state: FmuState,
    bytes: *mut u8,
    size: usize,
) -> Fmi3Status {
    // SAFETY: the caller's contract.
    unsafe { access::serialize(i, state, bytes, size, "fmi3SerializeFMUState") as i32 }
}

/// `fmi3DeserializeFMUState`: a new state from bytes a serialisation wrote.
///
/// # Safety
/// `bytes` is null or points to `size` readable bytes; `state` is null or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3DeserializeFMUState(
    i: Fmi3Instance,
    bytes: *const u8,
    size: usize,
    state: *mut FmuState,
) -> Fmi3Status {
    // SAFETY: the caller's contract.
    unsafe { access::deserialize(i, bytes, size, state, "fmi3DeserializeFMUState") as i32 }
}

/// `fmi3GetDirectionalDerivative`: not provided.
#[unsafe(no_mangle)]
pub extern "C" fn fmi3GetDirectionalDerivative(
    i: Fmi3Instance,
    _unknowns: *const u32,
    _n_unknowns: usize,
    _knowns: *const u32,
    _n_knowns: usize,
    _seed: *const f64,
    _n_seed: usize,
    _sensitivity: *mut f64,
    _n_sensitivity: usize,
) -> Fmi3Status {
    boundary::with(i, |inst| inst.error("fmi3GetDirectionalDerivative: not provided")) as i32
}

/// `fmi3GetAdjointDerivative`: not provided.
#[unsafe(no_mangle)]
pub extern "C" fn fmi3GetAdjointDerivative(
    i: Fmi3Instance,
    _unknowns: *const u32,
    _n_unknowns: usize,
    _knowns: *const u32,
    _n_knowns: usize,
    _seed: *const f64,
    _n_seed: usize,
    _sensitivity: *mut f64,
    _n_sensitivity: usize,
) -> Fmi3Status {
    boundary::with(i, |inst| inst.error("fmi3GetAdjointDerivative: not provided")) as i32
}

/// `fmi3EnterConfigurationMode`: no structural parameters.
#[unsafe(no_mangle)]
pub extern "C" fn fmi3EnterConfigurationMode(i: Fmi3Instance) -> Fmi3Status {
    boundary::with(i, |inst| inst.error("fmi3EnterConfigurationMode: this FMU has no structural parameters"))
        as i32
}

/// `fmi3ExitConfigurationMode`: no structural parameters.
#[unsafe(no_mangle)]
pub extern "C" fn fmi3ExitConfigurationMode(i: Fmi3Instance) -> Fmi3Status {
    boundary::with(i, |inst| inst.error("fmi3ExitConfigurationMode: this FMU has no structural parameters"))
        as i32
}

/// Functions of what this FMU does not offer: a logged error naming why.
macro_rules! not_offered {
    ($why:literal; $($name:ident($($arg:ident: $t:ty),*);)*) => {$(
        #[doc = concat!("`", stringify!($name), "`: ", $why, ".")]
        #[unsafe(no_mangle)]
        pub extern "C" fn $name(i: Fmi3Instance, $($arg: $t),*) -> Fmi3Status {
            $(let _ = $arg;)*
            boundary::with(i, |inst| inst.error(concat!(stringify!($name), ": ", $why))) as i32
        }
    )*};
}

not_offered! {
    "this FMU is for co-simulation only (no model exchange)";
    fmi3EnterContinuousTimeMode();
    fmi3CompletedIntegratorStep(no_set_prior: bool, enter_event_mode: *mut bool, terminate: *mut bool);
    fmi3SetTime(time: f64);
    fmi3SetContinuousStates(x: *const f64, n: usize);
    fmi3GetContinuousStateDerivatives(dx: *mut f64, n: usize);
    fmi3GetEventIndicators(z: *mut f64, n: usize);
    fmi3GetContinuousStates(x: *mut f64, n: usize);
    fmi3GetNominalsOfContinuousStates(nominals: *mut f64, n: usize);
    fmi3GetNumberOfEventIndicators(n: *mut usize);
    fmi3GetNumberOfContinuousStates(n: *mut usize);
}

not_offered! {
    "this FMU has no clocks";
    fmi3GetIntervalDecimal(vr: *const u32, nvr: usize, intervals: *mut f64, qualifiers: *mut i32);
    fmi3GetIntervalFraction(vr: *const u32, nvr: usize, counters: *mut u64, resolutions: *mut u64, qualifiers: *mut i32);
    fmi3GetShiftDecimal(vr: *const u32, nvr: usize, shifts: *mut f64);
    fmi3GetShiftFraction(vr: *const u32, nvr: usize, counters: *mut u64, resolutions: *mut u64);
    fmi3SetIntervalDecimal(vr: *const u32, nvr: usize, intervals: *const f64);
    fmi3SetIntervalFraction(vr: *const u32, nvr: usize, counters: *const u64, resolutions: *const u64);
    fmi3SetShiftDecimal(vr: *const u32, nvr: usize, shifts: *const f64);
    fmi3SetShiftFraction(vr: *const u32, nvr: usize, counters: *const u64, resolutions: *const u64);
    fmi3ActivateModelPartition(clock: u32, activation_time: f64);
}

/// `fmi3EvaluateDiscreteStates`: no discrete states outside `doStep`.
#[unsafe(no_mangle)]
pub extern "C" fn fmi3EvaluateDiscreteStates(i: Fmi3Instance) -> Fmi3Status {
    boundary::with(i, |inst| inst.error("fmi3EvaluateDiscreteStates: this FMU has no event mode")) as i32
}

/// `fmi3UpdateDiscreteStates`: no event mode.
#[unsafe(no_mangle)]
pub extern "C" fn fmi3UpdateDiscreteStates(
    i: Fmi3Instance,
    _need_update: *mut bool,
    _terminate: *mut bool,
    _nominals_changed: *mut bool,
    _values_changed: *mut bool,
    _next_event_defined: *mut bool,
    _next_event_time: *mut f64,
) -> Fmi3Status {
    boundary::with(i, |inst| inst.error("fmi3UpdateDiscreteStates: this FMU has no event mode")) as i32
}

/// `fmi3GetOutputDerivatives`: not provided (`maxOutputDerivativeOrder = 0`).
#[unsafe(no_mangle)]
pub extern "C" fn fmi3GetOutputDerivatives(
    i: Fmi3Instance,
    _vr: *const u32,
    _nvr: usize,
    _orders: *const i32,
    _values: *mut f64,
    _n: usize,
) -> Fmi3Status {
    boundary::with(i, |inst| inst.error("fmi3GetOutputDerivatives: not provided")) as i32
}

/// `fmi3DoStep`: any communication step, in micro-steps of at most `fmu.max_step_s`; never
/// returns early, never asks for an event or to terminate.
///
/// # Safety
/// The flag and time pointers are null or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3DoStep(
    i: Fmi3Instance,
    current_communication_point: f64,
    communication_step_size: f64,
    _no_set_fmu_state_prior: bool,
    event_handling_needed: *mut bool,
    terminate_simulation: *mut bool,
    early_return: *mut bool,
    last_successful_time: *mut f64,
) -> Fmi3Status {
    boundary::with(i, |inst| {
        let call = "fmi3DoStep";
        // SAFETY: checked for null one by one; the caller's contract.
        let flags =
            unsafe { (event_handling_needed.as_mut(), terminate_simulation.as_mut(), early_return.as_mut()) };
        let (Some(ev), Some(term), Some(early)) = flags else {
            return inst.error(&format!("{call}: a null output flag pointer"));
        };
        let r = inst.do_step(current_communication_point, communication_step_size, call);
        *ev = false;
        *term = false;
        *early = false;
        // SAFETY: checked non-null.
        if let (Some(t), Ok(Scalar::Real(now))) =
            (unsafe { last_successful_time.as_mut() }, inst.get(0, call))
        {
            *t = now;
        }
        inst.status(r)
    }) as i32
}

#[cfg(test)]
mod tests {
    #[test]
    fn slices_refuse_null_with_elements() {
        // SAFETY: null with no elements, and a null with elements (refused before any read).
        unsafe {
            assert!(crate::boundary::slice::<f64>(std::ptr::null(), 0).is_some());
            assert!(crate::boundary::slice::<f64>(std::ptr::null(), 3).is_none());
        }
    }
}
