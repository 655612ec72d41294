//! Getting and setting values through C arrays, shared by both FMI versions: the arrays are
//! checked for null, each value reference for existence and type, before anything is written.

use std::ffi::{CString, c_char};

use crate::boundary::{self, slice, slice_mut};
use crate::flat::Scalar;
use crate::instance::{Instance, Snapshot, Status};

/// Reads `nvr` values into `out`, converting each with `conv` (`None`: not of this type).
///
/// # Safety
/// Non-null `vr` and `out` point to `nvr` valid elements.
pub unsafe fn get<T>(
    p: *mut Instance,
    vr: *const u32,
    nvr: usize,
    out: *mut T,
    call: &str,
    conv: fn(&Scalar) -> Option<T>,
) -> Status {
    boundary::with(p, |inst| {
        // SAFETY: the caller's contract.
        let (Some(vrs), Some(out)) = (unsafe { slice(vr, nvr) }, unsafe { slice_mut(out, nvr) }) else {
            return inst.error(&format!("{call}: a null array for {nvr} values"));
        };
        for (r, o) in vrs.iter().zip(out) {
            match inst.get(*r, call) {
                Ok(x) => match conv(&x) {
                    Some(v) => *o = v,
                    None => {
                        return inst
                            .error(&format!("{call}: value reference {r} is not of this type ({x:?})"));
                    }
                },
                Err(e) => return inst.error(&e),
            }
        }
        Status::Ok
    })
}

/// Sets `nvr` values from `values`, each made a [`Scalar`] by `conv`. Every value is checked
/// first: on an error none is set.
///
/// # Safety
/// Non-null `vr` and `values` point to `nvr` valid elements.
pub unsafe fn set<T: Copy>(
    p: *mut Instance,
    vr: *const u32,
    nvr: usize,
    values: *const T,
    call: &str,
    conv: fn(T) -> Scalar,
) -> Status {
    boundary::with(p, |inst| {
        // SAFETY: the caller's contract.
        let (Some(vrs), Some(values)) = (unsafe { slice(vr, nvr) }, unsafe { slice(values, nvr) }) else {
            return inst.error(&format!("{call}: a null array for {nvr} values"));
        };
        for (r, v) in vrs.iter().zip(values) {
            if let Err(e) = inst.check_set(*r, &conv(*v), call) {
                return inst.error(&e);
            }
        }
        for (r, v) in vrs.iter().zip(values) {
            if let Err(e) = inst.set(*r, conv(*v), call) {
                return inst.error(&e);
            }
        }
        Status::Ok
    })
}

/// Reads string values: the pointers stay valid until the instance's next string read.
///
/// # Safety
/// Non-null `vr` and `out` point to `nvr` valid elements.
pub unsafe fn get_strings(
    p: *mut Instance,
    vr: *const u32,
    nvr: usize,
    out: *mut *const c_char,
    call: &str,
) -> Status {
    boundary::with(p, |inst| {
        // SAFETY: the caller's contract.
        let (Some(vrs), Some(out)) = (unsafe { slice(vr, nvr) }, unsafe { slice_mut(out, nvr) }) else {
            return inst.error(&format!("{call}: a null array for {nvr} values"));
        };
        let mut strings = Vec::with_capacity(nvr);
        for r in vrs {
            match inst.get(*r, call) {
                Ok(Scalar::String(s)) => strings.push(CString::new(s.replace('\0', " ")).unwrap_or_default()),
                Ok(x) => return inst.error(&format!("{call}: value reference {r} is not a string ({x:?})")),
                Err(e) => return inst.error(&e),
            }
        }
        for (o, s) in out.iter_mut().zip(&strings) {
            *o = s.as_ptr();
        }
        inst.strings = strings;
        Status::Ok
    })
}

/// Sets string values (each copied).
///
/// # Safety
/// Non-null `vr` and `values` point to `nvr` valid elements, each null or a C string.
pub unsafe fn set_strings(
    p: *mut Instance,
    vr: *const u32,
    nvr: usize,
    values: *const *const c_char,
    call: &str,
) -> Status {
    boundary::with(p, |inst| {
        // SAFETY: the caller's contract.
        let (Some(vrs), Some(values)) = (unsafe { slice(vr, nvr) }, unsafe { slice(values, nvr) }) else {
            return inst.error(&format!("{call}: a null array for {nvr} values"));
        };
        let mut owned = Vec::with_capacity(nvr);
        for v in values {
            // SAFETY: the caller's contract.
            match unsafe { boundary::c_str(*v) } {
                Some(s) => owned.push(s.to_owned()),
                None => return inst.error(&format!("{call}: a null or non-UTF-8 string")),
            }
        }
        for (r, s) in vrs.iter().zip(&owned) {
            if let Err(e) = inst.check_set(*r, &Scalar::String(s.clone()), call) {
                return inst.error(&e);
            }
        }
        for (r, s) in vrs.iter().zip(owned) {
            if let Err(e) = inst.set(*r, Scalar::String(s), call) {
                return inst.error(&e);
            }
        }
        Status::Ok
    })
}

/// A Real value.
pub fn real(x: &Scalar) -> Option<f64> {
    match x {
        Scalar::Real(v) => Some(*v),
        _ => None,
    }
}

/// An Integer value.
pub fn integer(x: &Scalar) -> Option<i32> {
    match x {
        Scalar::Integer(v) => Some(*v),
        _ => None,
    }
}

/// A Boolean value.
pub fn boolean(x: &Scalar) -> Option<bool> {
    match x {
        Scalar::Boolean(v) => Some(*v),
        _ => None,
    }
}

/// `SerializedFMUstateSize`: the byte length of `state`'s serialised form into `size`.
///
/// # Safety
/// A non-null `size` is writable.
pub unsafe fn serialized_size(
    p: *mut Instance,
    state: *mut Snapshot,
    size: *mut usize,
    call: &str,
) -> Status {
    boundary::with(p, |inst| {
        let Some(s) = boundary::state(state) else {
            return inst.error(&format!("{call}: not a state of this FMU (null or freed)"));
        };
        if size.is_null() {
            return inst.error(&format!("{call}: the size pointer is null"));
        }
        match inst.serialize(s) {
            Ok(b) => {
                // SAFETY: checked non-null; the caller's contract.
                unsafe { *size = b.len() };
                Status::Ok
            }
            Err(e) => inst.error(&format!("{call}: {e}")),
        }
    })
}

/// `SerializeFMUstate`: `state`'s bytes into the `size` bytes at `bytes` (at least what
/// [`serialized_size`] said).
///
/// # Safety
/// A non-null `bytes` points to `size` writable bytes.
pub unsafe fn serialize(
    p: *mut Instance,
    state: *mut Snapshot,
    bytes: *mut u8,
    size: usize,
    call: &str,
) -> Status {
    boundary::with(p, |inst| {
        let Some(s) = boundary::state(state) else {
            return inst.error(&format!("{call}: not a state of this FMU (null or freed)"));
        };
        let b = match inst.serialize(s) {
            Ok(b) => b,
            Err(e) => return inst.error(&format!("{call}: {e}")),
        };
        if size < b.len() {
            return inst.error(&format!("{call}: a buffer of {size} bytes; the state needs {}", b.len()));
        }
        // SAFETY: the caller's contract.
        match unsafe { slice_mut(bytes, b.len()) } {
            Some(out) => {
                out.copy_from_slice(&b);
                Status::Ok
            }
            None => inst.error(&format!("{call}: the byte buffer is null")),
        }
    })
}

/// `DeSerializeFMUstate`: a new state from the `size` bytes at `bytes` into `*state` (a state
/// handle there already is freed first).
///
/// # Safety
/// A non-null `bytes` points to `size` readable bytes; a non-null `state` is writable.
pub unsafe fn deserialize(
    p: *mut Instance,
    bytes: *const u8,
    size: usize,
    state: *mut *mut Snapshot,
    call: &str,
) -> Status {
    boundary::with(p, |inst| {
        if state.is_null() {
            return inst.error(&format!("{call}: the state pointer is null"));
        }
        // SAFETY: the caller's contract.
        let Some(b) = (unsafe { slice(bytes, size) }) else {
            return inst.error(&format!("{call}: the byte buffer is null"));
        };
        match inst.deserialize(b) {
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
            Err(e) => inst.error(&format!("{call}: {e}")),
        }
    })
}
