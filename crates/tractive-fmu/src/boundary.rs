//! The C boundary: instance handles are checked against the live ones (a null, freed or foreign
//! pointer is refused, not dereferenced), and every call runs under `catch_unwind`, so a panic
//! inside becomes an error status with a logged message and never unwinds into the importer.
//! The functions taking raw pointers are safe to call with any pointer: each is checked against
//! the registry of live handles before it is dereferenced (hence the `clippy` allowance).
#![allow(clippy::not_unsafe_ptr_arg_deref)]

use std::collections::HashSet;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::{Mutex, PoisonError};

use crate::instance::{Instance, Status};

static LIVE: Mutex<Option<HashSet<usize>>> = Mutex::new(None);

fn live() -> std::sync::MutexGuard<'static, Option<HashSet<usize>>> {
    LIVE.lock().unwrap_or_else(PoisonError::into_inner)
}

/// Boxes a new instance and registers it; the pointer is the FMU's instance handle.
pub fn register(instance: Instance) -> *mut Instance {
    let p = Box::into_raw(Box::new(instance));
    live().get_or_insert_with(HashSet::new).insert(p as usize);
    p
}

/// Whether `p` is a live instance.
pub fn is_live(p: *const Instance) -> bool {
    !p.is_null() && live().as_ref().is_some_and(|s| s.contains(&(p as usize)))
}

/// Frees a live instance (a null or unknown pointer is ignored).
pub fn free(p: *mut Instance) {
    let removed = live().as_mut().is_some_and(|s| s.remove(&(p as usize)));
    if removed {
        // SAFETY: `p` came from `register` (Box::into_raw) and was live until just now.
        let _ = catch_unwind(AssertUnwindSafe(|| drop(unsafe { Box::from_raw(p) })));
    }
}

/// Runs `f` on the live instance `p`: [`Status::Error`] for a null or unknown pointer, and for a
/// panic inside `f` (logged; the instance is then in its error mode).
pub fn with(p: *mut Instance, f: impl FnOnce(&mut Instance) -> Status) -> Status {
    if !is_live(p) {
        return Status::Error;
    }
    // SAFETY: `p` is live (registered by `register`, not yet freed); importers call one instance
    // from one thread at a time (FMI 2 §2.1.5, FMI 3 §2.2.3).
    let inst = unsafe { &mut *p };
    match catch_unwind(AssertUnwindSafe(|| f(inst))) {
        Ok(s) => s,
        Err(panic) => {
            let what = panic
                .downcast_ref::<&str>()
                .map(|s| (*s).to_owned())
                .or_else(|| panic.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown".into());
            inst.poison();
            inst.error(&format!("internal error (a panic, caught at the FMI boundary): {what}"))
        }
    }
}

/// Runs `f` under `catch_unwind` outside any instance (instantiation): `None` on a panic.
pub fn guarded<T>(f: impl FnOnce() -> T) -> Option<T> {
    catch_unwind(AssertUnwindSafe(f)).ok()
}

/// A C string as `&str` (`None` for null or not UTF-8).
///
/// # Safety
/// `p` is null or a NUL-terminated string valid for the call.
pub unsafe fn c_str<'a>(p: *const std::ffi::c_char) -> Option<&'a str> {
    if p.is_null() {
        None
    } else {
        // SAFETY: the caller's contract.
        unsafe { std::ffi::CStr::from_ptr(p) }.to_str().ok()
    }
}

static STATES: Mutex<Option<HashSet<usize>>> = Mutex::new(None);

fn states() -> std::sync::MutexGuard<'static, Option<HashSet<usize>>> {
    STATES.lock().unwrap_or_else(PoisonError::into_inner)
}

/// Boxes a saved state and registers it; the pointer is the FMU state handle.
pub fn register_state(s: crate::instance::Snapshot) -> *mut crate::instance::Snapshot {
    let p = Box::into_raw(Box::new(s));
    states().get_or_insert_with(HashSet::new).insert(p as usize);
    p
}

/// The saved state `p`, if it is one this FMU made and has not freed.
pub fn state<'a>(p: *const crate::instance::Snapshot) -> Option<&'a crate::instance::Snapshot> {
    let ok = !p.is_null() && states().as_ref().is_some_and(|s| s.contains(&(p as usize)));
    // SAFETY: registered by `register_state` and not yet freed.
    ok.then(|| unsafe { &*p })
}

/// Frees a saved state; `false` if `p` is not one.
pub fn free_state(p: *mut crate::instance::Snapshot) -> bool {
    let removed = states().as_mut().is_some_and(|s| s.remove(&(p as usize)));
    if removed {
        // SAFETY: `p` came from `register_state` and was live until just now.
        drop(unsafe { Box::from_raw(p) });
    }
    removed
}

/// `n` elements at `p` as a slice (`None`: null with `n > 0`).
///
/// # Safety
/// A non-null `p` points to `n` valid elements for the call.
pub unsafe fn slice<'a, T>(p: *const T, n: usize) -> Option<&'a [T]> {
    match (p.is_null(), n) {
        (_, 0) => Some(&[]),
        (true, _) => None,
        // SAFETY: the caller's contract.
        (false, _) => Some(unsafe { std::slice::from_raw_parts(p, n) }),
    }
}

/// `n` elements at `p` as a mutable slice (`None`: null with `n > 0`).
///
/// # Safety
/// A non-null `p` points to `n` valid, writable elements for the call.
pub unsafe fn slice_mut<'a, T>(p: *mut T, n: usize) -> Option<&'a mut [T]> {
    match (p.is_null(), n) {
        (_, 0) => Some(&mut []),
        (true, _) => None,
        // SAFETY: the caller's contract.
        (false, _) => Some(unsafe { std::slice::from_raw_parts_mut(p, n) }),
    }
}
