//! The FMI 2.0 co-simulation C functions (`fmi2Functions.h`), over [`crate::instance`]. Every
//! function checks its instance handle and pointers, runs under `catch_unwind`
//! ([`crate::boundary`]) and logs why it returns `fmi2Error`. Model-exchange functions are
//! exported only to answer `fmi2Error`: the model description declares co-simulation only.
#![allow(non_snake_case)]

use std::ffi::{c_char, c_void};
use std::path::PathBuf;

use crate::access::{self, boolean, integer, real};
use crate::boundary::{self, c_str, slice};
use crate::flat::Scalar;
use crate::instance::{Fmi2Logger, Instance, Logger, Snapshot, Status};
use crate::spec::Spec;

/// `fmi2Component`.
pub type Component = *mut Instance;
/// `fmi2Status`.
pub type Fmi2Status = i32;
/// `fmi2Boolean`.
pub type Fmi2Boolean = i32;
/// `fmi2FMUstate`.
pub type FmuState = *mut Snapshot;

/// `fmi2CallbackFunctions`.
#[repr(C)]
pub struct CallbackFunctions {
    /// `logger`.
    pub logger: Option<Fmi2Logger>,
    /// `allocateMemory` (unused: this FMU allocates with Rust's allocator).
    pub allocate_memory: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    /// `freeMemory` (unused).
    pub free_memory: Option<unsafe extern "C" fn(*mut c_void)>,
    /// `stepFinished` (unused: `doStep` never returns `fmi2Pending`).
    pub step_finished: Option<unsafe extern "C" fn(*mut c_void, i32)>,
    /// `componentEnvironment`.
    pub component_environment: *mut c_void,
}

/// The platform this binary's types are for.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

/// The FMI version.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

/// The resource folder of a `file:` URI (`file:///p`, `file:/p`, `file://localhost/p`;
/// percent-escapes decoded).
pub fn resource_dir(uri: &str) -> Option<PathBuf> {
    let rest = uri.strip_prefix("file:")?;
    let path = match rest.strip_prefix("//") {
        Some(r) => r.strip_prefix("localhost").unwrap_or(r),
        None => rest,
    };
    let bytes = path.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut k = 0;
    while k < bytes.len() {
        if bytes[k] == b'%' {
            let hex = std::str::from_utf8(bytes.get(k + 1..k + 3)?).ok()?;
            out.push(u8::from_str_radix(hex, 16).ok()?);
            k += 3;
        } else {
            out.push(bytes[k]);
            k += 1;
        }
    }
    Some(PathBuf::from(String::from_utf8(out).ok()?))
}

/// `fmi2Instantiate`: reads the file from the resources, checks the GUID; null on any failure
/// (logged through the callbacks when given).
///
/// # Safety
/// The strings are null or NUL-terminated; `functions` is null or a valid callback struct.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Instantiate(
    instance_name: *const c_char,
    fmu_type: i32,
    guid: *const c_char,
    resource_location: *const c_char,
    functions: *const CallbackFunctions,
    _visible: Fmi2Boolean,
    logging_on: Fmi2Boolean,
) -> Component {
    // SAFETY: the caller's contract.
    let logger = match unsafe { functions.as_ref() } {
        Some(CallbackFunctions { logger: Some(f), component_environment, .. }) => {
            Logger::Fmi2(*f, *component_environment)
        }
        _ => Logger::None,
    };
    // SAFETY: the caller's contract.
    let (name, guid, location) = unsafe { (c_str(instance_name), c_str(guid), c_str(resource_location)) };
    let name = name.unwrap_or("").to_owned();
    let made = boundary::guarded(|| -> Result<Instance, String> {
        if fmu_type != 1 {
            return Err(format!(
                "fmuType {fmu_type}: this FMU is for co-simulation only (fmi2CoSimulation = 1)"
            ));
        }
        let location = location.ok_or("fmuResourceLocation is null")?;
        let dir = resource_dir(location)
            .ok_or_else(|| format!("fmuResourceLocation `{location}` is not a file: URI"))?;
        let spec = Spec::from_resources(&dir)?;
        match guid {
            Some(g) if g == spec.token => {}
            other => {
                return Err(format!(
                    "GUID {other:?} is not this FMU's {} (the model description and the resources differ)",
                    spec.token
                ));
            }
        }
        Ok(Instance::new(name.clone(), spec, logger, logging_on != 0))
    });
    match made {
        Some(Ok(inst)) => boundary::register(inst),
        Some(Err(e)) => {
            logger.log(&name, Status::Error, "logStatusError", &format!("fmi2Instantiate: {e}"));
            std::ptr::null_mut()
        }
        None => {
            logger.log(&name, Status::Fatal, "logStatusFatal", "fmi2Instantiate: internal error (a panic)");
            std::ptr::null_mut()
        }
    }
}

/// `fmi2FreeInstance` (a null or unknown handle is ignored).
#[unsafe(no_mangle)]
pub extern "C" fn fmi2FreeInstance(c: Component) {
    boundary::free(c);
}

/// `fmi2SetDebugLogging` (categories are accepted and not filtered).
#[unsafe(no_mangle)]
pub extern "C" fn fmi2SetDebugLogging(
    c: Component,
    logging_on: Fmi2Boolean,
    _n: usize,
    _categories: *const *const c_char,
) -> Fmi2Status {
    boundary::with(c, |inst| {
        inst.logging_on = logging_on != 0;
        Status::Ok
    }) as i32
}

/// `fmi2SetupExperiment` (the tolerance is not used: the internal step is fixed).
#[unsafe(no_mangle)]
pub extern "C" fn fmi2SetupExperiment(
    c: Component,
    _tolerance_defined: Fmi2Boolean,
    _tolerance: f64,
    start_time: f64,
    stop_time_defined: Fmi2Boolean,
    stop_time: f64,
) -> Fmi2Status {
    boundary::with(c, |inst| {
        let stop = (stop_time_defined != 0).then_some(stop_time);
        let r = inst.setup_experiment(start_time, stop, "fmi2SetupExperiment");
        inst.status(r)
    }) as i32
}

/// `fmi2EnterInitializationMode`.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2EnterInitializationMode(c: Component) -> Fmi2Status {
    boundary::with(c, |inst| {
        let r = inst.enter_initialization("fmi2EnterInitializationMode");
        inst.status(r)
    }) as i32
}

/// `fmi2ExitInitializationMode`: builds the model with the parameters set.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2ExitInitializationMode(c: Component) -> Fmi2Status {
    boundary::with(c, |inst| {
        let r = inst.exit_initialization("fmi2ExitInitializationMode");
        inst.status(r)
    }) as i32
}

/// `fmi2Terminate`.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2Terminate(c: Component) -> Fmi2Status {
    boundary::with(c, |inst| {
        let r = inst.terminate("fmi2Terminate");
        inst.status(r)
    }) as i32
}

/// `fmi2Reset`.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2Reset(c: Component) -> Fmi2Status {
    boundary::with(c, |inst| {
        inst.reset();
        Status::Ok
    }) as i32
}

/// `fmi2GetReal`.
///
/// # Safety
/// Non-null arrays hold `nvr` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetReal(
    c: Component,
    vr: *const u32,
    nvr: usize,
    value: *mut f64,
) -> Fmi2Status {
    // SAFETY: the caller's contract.
    unsafe { access::get(c, vr, nvr, value, "fmi2GetReal", real) as i32 }
}

/// `fmi2GetInteger`.
///
/// # Safety
/// Non-null arrays hold `nvr` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetInteger(
    c: Component,
    vr: *const u32,
    nvr: usize,
    value: *mut i32,
) -> Fmi2Status {
    // SAFETY: the caller's contract.
    unsafe { access::get(c, vr, nvr, value, "fmi2GetInteger", integer) as i32 }
}

/// `fmi2GetBoolean`.
///
/// # Safety
/// Non-null arrays hold `nvr` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetBoolean(
    c: Component,
    vr: *const u32,
    nvr: usize,
    value: *mut i32,
) -> Fmi2Status {
    // SAFETY: the caller's contract.
    unsafe { access::get(c, vr, nvr, value, "fmi2GetBoolean", |x| boolean(x).map(i32::from)) as i32 }
}

/// `fmi2GetString`: the strings stay valid until the next string read of this instance.
///
/// # Safety
/// Non-null arrays hold `nvr` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetString(
    c: Component,
    vr: *const u32,
    nvr: usize,
    value: *mut *const c_char,
) -> Fmi2Status {
    // SAFETY: the caller's contract.
    unsafe { access::get_strings(c, vr, nvr, value, "fmi2GetString") as i32 }
}

/// `fmi2SetReal`.
///
/// # Safety
/// Non-null arrays hold `nvr` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetReal(
    c: Component,
    vr: *const u32,
    nvr: usize,
    value: *const f64,
) -> Fmi2Status {
    // SAFETY: the caller's contract.
    unsafe { access::set(c, vr, nvr, value, "fmi2SetReal", Scalar::Real) as i32 }
}

/// `fmi2SetInteger`.
///
/// # Safety
/// Non-null arrays hold `nvr` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetInteger(
    c: Component,
    vr: *const u32,
    nvr: usize,
    value: *const i32,
) -> Fmi2Status {
    // SAFETY: the caller's contract.
    unsafe { access::set(c, vr, nvr, value, "fmi2SetInteger", Scalar::Integer) as i32 }
}

/// `fmi2SetBoolean`.
///
/// # Safety
/// Non-null arrays hold `nvr` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetBoolean(
    c: Component,
    vr: *const u32,
    nvr: usize,
    value: *const i32,
) -> Fmi2Status {
    // SAFETY: the caller's contract.
    unsafe { access::set(c, vr, nvr, value, "fmi2SetBoolean", |b| Scalar::Boolean(b != 0)) as i32 }
}

/// `fmi2SetString`.
///
/// # Safety
/// Non-null arrays hold `nvr` elements, each a C string.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetString(
    c: Component,
    vr: *const u32,
    nvr: usize,
    value: *const *const c_char,
) -> Fmi2Status {
    // SAFETY: the caller's contract.
    unsafe { access::set_strings(c, vr, nvr, value, "fmi2SetString") as i32 }
}

/// `fmi2GetFMUstate`: a copy of the whole instance state, in memory.
///
/// # Safety
/// `state` is null or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetFMUstate(c: Component, state: *mut FmuState) -> Fmi2Status {
    boundary::with(c, |inst| {
        if state.is_null() {
            return inst.error("fmi2GetFMUstate: the state pointer is null");
        }
        match inst.snapshot("fmi2GetFMUstate") {
            Ok(s) => {
                // SAFETY: checked non-null; the caller's contract.
                let old = unsafe { *state };
                if !old.is_null() && boundary::state(old).is_some() {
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

/// `fmi2SetFMUstate`.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2SetFMUstate(c: Component, state: FmuState) -> Fmi2Status {
    boundary::with(c, |inst| match boundary::state(state) {
        Some(s) => {
            let r = inst.restore(s, "fmi2SetFMUstate");
            inst.status(r)
        }
        None => inst.error("fmi2SetFMUstate: not a state of this FMU (null or freed)"),
    }) as i32
}

/// `fmi2FreeFMUstate`.
///
/// # Safety
/// `state` is null or points to a state handle.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2FreeFMUstate(c: Component, state: *mut FmuState) -> Fmi2Status {
    boundary::with(c, |inst| {
        if state.is_null() {
            return inst.error("fmi2FreeFMUstate: the state pointer is null");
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
            inst.error("fmi2FreeFMUstate: not a state of this FMU")
        }
    }) as i32
}

/// `fmi2SerializedFMUstateSize`: the byte length of a state's serialised form
/// (`instance/serial.rs`).
///
/// # Safety
/// `size` is null or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: Component,
    state: FmuState,
    size: *mut usize,
) -> Fmi2Status {
    // SAFETY: the caller's contract.
    unsafe { access::serialized_size(c, state, size, "fmi2SerializedFMUstateSize") as i32 }
}

/// `fmi2SerializeFMUstate`: a state as bytes.
///
/// # Safety
/// `bytes` is null or points to `size` writable bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: Component,
    state: FmuState,
    bytes: *mut u8,
    size: usize,
) -> Fmi2Status {
    // SAFETY: the caller's contract.
    unsafe { access::serialize(c, state, bytes, size, "fmi2SerializeFMUstate") as i32 }
}

/// `fmi2DeSerializeFMUstate`: a new state from bytes a serialisation wrote.
///
/// # Safety
/// `bytes` is null or points to `size` readable bytes; `state` is null or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: Component,
    bytes: *const u8,
    size: usize,
    state: *mut FmuState,
) -> Fmi2Status {
    // SAFETY: the caller's contract.
    unsafe { access::deserialize(c, bytes, size, state, "fmi2DeSerializeFMUstate") as i32 }
}

/// `fmi2GetDirectionalDerivative`: not provided (logged error).
#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetDirectionalDerivative(
    c: Component,
    _unknown: *const u32,
    _n_unknown: usize,
    _known: *const u32,
    _n_known: usize,
    _dv_known: *const f64,
    _dv_unknown: *mut f64,
) -> Fmi2Status {
    boundary::with(c, |inst| {
        inst.error("fmi2GetDirectionalDerivative: not provided (providesDirectionalDerivative = false)")
    }) as i32
}

/// `fmi2SetRealInputDerivatives`: first derivatives of inputs, for linear interpolation inside
/// `doStep` (`canInterpolateInputs`).
///
/// # Safety
/// Non-null arrays hold `nvr` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
    c: Component,
    vr: *const u32,
    nvr: usize,
    order: *const i32,
    value: *const f64,
) -> Fmi2Status {
    boundary::with(c, |inst| {
        let call = "fmi2SetRealInputDerivatives";
        // SAFETY: the caller's contract.
        let arrays = unsafe { (slice(vr, nvr), slice(order, nvr), slice(value, nvr)) };
        let (Some(vrs), Some(orders), Some(values)) = arrays else {
            return inst.error(&format!("{call}: a null array for {nvr} values"));
        };
        for ((r, o), v) in vrs.iter().zip(orders).zip(values) {
            if let Err(e) = inst.set_input_derivative(*r, *o, *v, call) {
                return inst.error(&e);
            }
        }
        Status::Ok
    }) as i32
}

/// `fmi2GetRealOutputDerivatives`: not provided (`maxOutputDerivativeOrder = 0`).
#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetRealOutputDerivatives(
    c: Component,
    _vr: *const u32,
    _nvr: usize,
    _order: *const i32,
    _value: *mut f64,
) -> Fmi2Status {
    boundary::with(c, |inst| {
        inst.error("fmi2GetRealOutputDerivatives: not provided (maxOutputDerivativeOrder = 0)")
    }) as i32
}

/// `fmi2DoStep`: any communication step, in micro-steps of at most `fmu.max_step_s`.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2DoStep(
    c: Component,
    current_communication_point: f64,
    communication_step_size: f64,
    _no_set_fmu_state_prior: Fmi2Boolean,
) -> Fmi2Status {
    boundary::with(c, |inst| {
        let r = inst.do_step(current_communication_point, communication_step_size, "fmi2DoStep");
        inst.status(r)
    }) as i32
}

/// `fmi2CancelStep`: `doStep` never runs asynchronously, so there is nothing to cancel.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2CancelStep(c: Component) -> Fmi2Status {
    boundary::with(c, |inst| inst.error("fmi2CancelStep: doStep is synchronous; nothing to cancel")) as i32
}

/// `fmi2GetStatus`: only `fmi2DoStepStatus` (0) is answered (OK: the last step completed).
///
/// # Safety
/// `value` is null or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetStatus(c: Component, kind: i32, value: *mut i32) -> Fmi2Status {
    boundary::with(c, |inst| {
        if value.is_null() || kind != 0 {
            return inst.error("fmi2GetStatus: only fmi2DoStepStatus with a non-null value is answered");
        }
        // SAFETY: checked non-null; the caller's contract.
        unsafe { *value = Status::Ok as i32 };
        Status::Ok
    }) as i32
}

/// `fmi2GetRealStatus`: only `fmi2LastSuccessfulTime` (2) is answered.
///
/// # Safety
/// `value` is null or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetRealStatus(c: Component, kind: i32, value: *mut f64) -> Fmi2Status {
    boundary::with(c, |inst| {
        if value.is_null() || kind != 2 {
            return inst
                .error("fmi2GetRealStatus: only fmi2LastSuccessfulTime with a non-null value is answered");
        }
        match inst.get(0, "fmi2GetRealStatus") {
            Ok(Scalar::Real(t)) => {
                // SAFETY: checked non-null; the caller's contract.
                unsafe { *value = t };
                Status::Ok
            }
            _ => inst.error("fmi2GetRealStatus: no time"),
        }
    }) as i32
}

/// `fmi2GetIntegerStatus`: nothing to report (logged error).
#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetIntegerStatus(c: Component, _kind: i32, _value: *mut i32) -> Fmi2Status {
    boundary::with(c, |inst| inst.error("fmi2GetIntegerStatus: no integer status")) as i32
}

/// `fmi2GetBooleanStatus`: only `fmi2Terminated` (3) is answered (false: never asks to stop).
///
/// # Safety
/// `value` is null or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetBooleanStatus(c: Component, kind: i32, value: *mut i32) -> Fmi2Status {
    boundary::with(c, |inst| {
        if value.is_null() || kind != 3 {
            return inst.error("fmi2GetBooleanStatus: only fmi2Terminated with a non-null value is answered");
        }
        // SAFETY: checked non-null; the caller's contract.
        unsafe { *value = 0 };
        Status::Ok
    }) as i32
}

/// `fmi2GetStringStatus`: nothing to report (logged error).
#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetStringStatus(c: Component, _kind: i32, _value: *mut *const c_char) -> Fmi2Status {
    boundary::with(c, |inst| inst.error("fmi2GetStringStatus: no string status")) as i32
}

/// Model-exchange functions: this FMU is for co-simulation only (a logged error).
macro_rules! not_offered {
    ($($name:ident($($arg:ident: $t:ty),*);)*) => {$(
        #[doc = concat!("`", stringify!($name), "`: co-simulation only.")]
        #[unsafe(no_mangle)]
        pub extern "C" fn $name(c: Component, $($arg: $t),*) -> Fmi2Status {
            $(let _ = $arg;)*
            boundary::with(c, |inst| {
                inst.error(concat!(stringify!($name), ": this FMU is for co-simulation only (no model exchange)"))
            }) as i32
        }
    )*};
}

not_offered! {
    fmi2EnterEventMode();
    fmi2NewDiscreteStates(info: *mut c_void);
    fmi2EnterContinuousTimeMode();
    fmi2CompletedIntegratorStep(no_set_prior: Fmi2Boolean, enter_event_mode: *mut Fmi2Boolean, terminate: *mut Fmi2Boolean);
    fmi2SetTime(time: f64);
    fmi2SetContinuousStates(x: *const f64, n: usize);
    fmi2GetDerivatives(dx: *mut f64, n: usize);
    fmi2GetEventIndicators(z: *mut f64, n: usize);
    fmi2GetContinuousStates(x: *mut f64, n: usize);
    fmi2GetNominalsOfContinuousStates(nominals: *mut f64, n: usize);
}

#[cfg(test)]
mod tests {
    use super::resource_dir;
    use std::path::PathBuf;

    #[test]
    fn file_uris() {
        assert_eq!(resource_dir("file:///tmp/a%20b/resources"), Some(PathBuf::from("/tmp/a b/resources")));
        assert_eq!(resource_dir("file:/tmp/r"), Some(PathBuf::from("/tmp/r")));
        assert_eq!(resource_dir("file://localhost/tmp/r"), Some(PathBuf::from("/tmp/r")));
        assert_eq!(resource_dir("http://x/r"), None);
        assert_eq!(resource_dir("file:///a%2"), None);
    }
}
