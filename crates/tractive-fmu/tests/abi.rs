//! The C ABI called in-process, as an importer would: misuse gets error statuses (never a crash),
//! a saved state replays bit for bit, two instances do not interfere, parameters reach the model.

use std::ffi::{CString, c_char, c_void};
use std::path::Path;
use std::sync::Mutex;

use tractive_fmu::fmi2::*;
use tractive_fmu::fmi3::*;
use tractive_fmu::{Config, DriverKind, Source, Spec};

const OK: i32 = 0;
const ERROR: i32 = 3;

/// An unpacked FMU's resources in a temporary folder.
struct Unpacked {
    dir: tempfile::TempDir,
    spec: Spec,
}

impl Unpacked {
    fn new(source: Source, text: &str) -> Self {
        let config = Config { source, file: "model.toml".into() };
        let spec = Spec::new(config, text.to_owned(), None).expect("spec");
        let dir = tempfile::tempdir().unwrap();
        for (name, contents) in spec.resources() {
            std::fs::write(dir.path().join(name), contents).unwrap();
        }
        Self { dir, spec }
    }

    fn vehicle(driver: DriverKind) -> Self {
        Self::new(Source::Vehicle { driver }, tractive::presets::vehicle_toml("muev").unwrap())
    }

    fn uri(&self) -> CString {
        CString::new(format!("file://{}", self.dir.path().display())).unwrap()
    }

    fn path(&self) -> CString {
        CString::new(format!("{}/", self.dir.path().display())).unwrap()
    }

    fn vr(&self, name: &str) -> u32 {
        self.spec.variables.iter().position(|v| v.name == name).unwrap_or_else(|| panic!("no {name}")) as u32
    }

    /// An FMI 2 instance (no callbacks: logging goes nowhere).
    fn fmi2(&self) -> Component {
        let (name, guid, uri) = (c"a", CString::new(self.spec.token.clone()).unwrap(), self.uri());
        // SAFETY: valid strings; null callbacks are accepted.
        unsafe { fmi2Instantiate(name.as_ptr(), 1, guid.as_ptr(), uri.as_ptr(), std::ptr::null(), 0, 0) }
    }
}

fn _dir_exists(p: &Path) -> bool {
    p.exists()
}

fn get(c: Component, vr: u32) -> f64 {
    let mut x = f64::NAN;
    // SAFETY: one value reference, one value.
    assert_eq!(unsafe { fmi2GetReal(c, &vr, 1, &mut x) }, OK);
    x
}

fn set(c: Component, vr: u32, x: f64) -> i32 {
    // SAFETY: one value reference, one value.
    unsafe { fmi2SetReal(c, &vr, 1, &x) }
}

fn init(c: Component, stop: Option<f64>) {
    assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, i32::from(stop.is_some()), stop.unwrap_or(0.0)), OK);
    assert_eq!(fmi2EnterInitializationMode(c), OK);
    assert_eq!(fmi2ExitInitializationMode(c), OK);
}

/// Steps `n` communication steps of `h`, the reference rising, and returns every output's bits.
fn run(c: Component, u: &Unpacked, t0: f64, h: f64, n: usize) -> Vec<Vec<u64>> {
    let outs: Vec<u32> = (0..u.spec.variables.len() as u32)
        .filter(|k| u.spec.variables[*k as usize].causality == tractive_fmu::spec::Causality::Output)
        .collect();
    let (v, p) = (u.vr("speed_ref_mps"), u.vr("speed_ref_preview_mps"));
    let mut rows = Vec::new();
    for k in 0..n {
        let t = t0 + k as f64 * h;
        assert_eq!(set(c, v, 0.5 * t), OK);
        assert_eq!(set(c, p, 0.5 * (t + 0.1)), OK);
        assert_eq!(fmi2DoStep(c, t, h, 1), OK, "step at {t}");
        rows.push(outs.iter().map(|vr| get(c, *vr).to_bits()).collect());
    }
    rows
}

#[test]
fn fmi2_misuse_returns_errors() {
    let u = Unpacked::vehicle(DriverKind::Builtin);
    let uri = u.uri();
    let guid = CString::new(u.spec.token.clone()).unwrap();
    // SAFETY: every pointer is valid or null, as each case says.
    unsafe {
        assert!(
            fmi2Instantiate(c"x".as_ptr(), 1, c"{wrong}".as_ptr(), uri.as_ptr(), std::ptr::null(), 0, 0)
                .is_null()
        );
        assert!(
            fmi2Instantiate(c"x".as_ptr(), 0, guid.as_ptr(), uri.as_ptr(), std::ptr::null(), 0, 0).is_null()
        );
        assert!(
            fmi2Instantiate(c"x".as_ptr(), 1, guid.as_ptr(), std::ptr::null(), std::ptr::null(), 0, 0)
                .is_null()
        );
        assert!(
            fmi2Instantiate(
                c"x".as_ptr(),
                1,
                guid.as_ptr(),
                c"file:///nowhere".as_ptr(),
                std::ptr::null(),
                0,
                0
            )
            .is_null()
        );
    }
    let null: Component = std::ptr::null_mut();
    assert_eq!(fmi2EnterInitializationMode(null), ERROR);
    assert_eq!(fmi2DoStep(null, 0.0, 0.1, 1), ERROR);
    // A pointer that is no instance is refused, not dereferenced.
    let mut fake = 0u64;
    assert_eq!(fmi2DoStep((&mut fake as *mut u64).cast(), 0.0, 0.1, 1), ERROR);

    let c = u.fmi2();
    assert!(!c.is_null());
    // Out of order.
    assert_eq!(fmi2DoStep(c, 0.0, 0.1, 1), ERROR);
    assert_eq!(fmi2ExitInitializationMode(c), ERROR);
    let speed = u.vr("speed_mps");
    let mut x = 0.0;
    // SAFETY: valid pointers, or null arrays the FMU must refuse.
    unsafe {
        assert_eq!(fmi2GetReal(c, &speed, 1, &mut x), ERROR, "outputs before initialisation");
        assert_eq!(fmi2GetReal(c, std::ptr::null(), 1, &mut x), ERROR);
        assert_eq!(fmi2GetReal(c, &speed, 1, std::ptr::null_mut()), ERROR);
        let unknown = 1_000_000u32;
        assert_eq!(fmi2GetReal(c, &unknown, 1, &mut x), ERROR);
        assert_eq!(fmi2SetReal(c, &unknown, 1, &1.0), ERROR);
        let mut i = 0;
        assert_eq!(fmi2GetInteger(c, &speed, 1, &mut i), ERROR, "a Real read as Integer");
        assert_eq!(fmi2SerializedFMUstateSize(c, std::ptr::null_mut(), &mut 0), ERROR);
        assert_eq!(fmi2GetFMUstate(c, std::ptr::null_mut()), ERROR);
        assert_eq!(fmi2SetFMUstate(c, std::ptr::null_mut()), ERROR);
    }
    assert_eq!(set(c, speed, 1.0), ERROR, "an output cannot be set");
    assert_eq!(set(c, u.vr("speed_ref_mps"), f64::NAN), ERROR);
    assert_eq!(set(c, u.vr("speed_ref_mps"), -1.0), ERROR, "below the input's range");
    assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 1, -1.0), ERROR, "stop before start");
    init(c, Some(0.2));
    assert_eq!(fmi2EnterInitializationMode(c), ERROR, "initialised twice");
    assert_eq!(set(c, u.vr("body.curb_mass_kg"), 200.0), ERROR, "a parameter after initialisation");
    assert_eq!(fmi2DoStep(c, 0.05, 0.1, 1), ERROR, "not the instance's time");
    assert_eq!(fmi2DoStep(c, 0.0, -0.1, 1), ERROR, "negative step");
    assert_eq!(fmi2DoStep(c, 0.0, 0.1, 1), OK);
    assert_eq!(fmi2DoStep(c, 0.1, 0.2, 1), ERROR, "past the stop time");
    assert_eq!(fmi2DoStep(c, 0.1, 0.1, 1), OK, "the instance still works after refused calls");
    assert_eq!(fmi2Terminate(c), OK);
    assert_eq!(fmi2DoStep(c, 0.2, 0.1, 1), ERROR, "after terminate");
    assert_eq!(fmi2Reset(c), OK);
    init(c, None);
    assert_eq!(fmi2DoStep(c, 0.0, 0.1, 1), OK, "after reset");
    fmi2FreeInstance(c);
    assert_eq!(fmi2DoStep(c, 0.1, 0.1, 1), ERROR, "a freed instance");
    fmi2FreeInstance(c);
    fmi2FreeInstance(std::ptr::null_mut());
}

#[test]
fn fmi2_state_replays_bit_for_bit() {
    let u = Unpacked::vehicle(DriverKind::Builtin);
    let c = u.fmi2();
    init(c, None);
    run(c, &u, 0.0, 0.02, 5);
    let mut state: tractive_fmu::fmi2::FmuState = std::ptr::null_mut();
    // SAFETY: a valid state slot.
    assert_eq!(unsafe { fmi2GetFMUstate(c, &mut state) }, OK);
    let first = run(c, &u, 0.1, 0.02, 10);
    assert_eq!(fmi2SetFMUstate(c, state), OK);
    assert_eq!(get(c, 0), 0.1f64.max(0.02 * 5.0), "time restored");
    let again = run(c, &u, 0.1, 0.02, 10);
    assert_eq!(first, again);
    // The speed moved: the comparison is not of constants.
    let speed_col = u.spec.variables[1..].iter().position(|v| v.name == "speed_mps").unwrap();
    assert_ne!(first[0][speed_col], first[9][speed_col]);
    // SAFETY: the state slot from above.
    assert_eq!(unsafe { fmi2FreeFMUstate(c, &mut state) }, OK);
    assert!(state.is_null());
    assert_eq!(fmi2SetFMUstate(c, state), ERROR, "a freed state");
    fmi2FreeInstance(c);
}

#[test]
fn two_instances_do_not_interfere() {
    let u = Unpacked::vehicle(DriverKind::Builtin);
    let (a, b, alone) = (u.fmi2(), u.fmi2(), u.fmi2());
    for c in [a, b, alone] {
        init(c, None);
    }
    let (v, p) = (u.vr("speed_ref_mps"), u.vr("speed_ref_preview_mps"));
    let speed = u.vr("speed_mps");
    let (mut ab, mut al) = (Vec::new(), Vec::new());
    for k in 0..10 {
        let t = k as f64 * 0.02;
        // `b` follows another reference between `a`'s calls.
        assert_eq!(set(b, v, 5.0), OK);
        assert_eq!(set(b, p, 5.0), OK);
        for c in [a, alone] {
            assert_eq!(set(c, v, 0.5 * t), OK);
            assert_eq!(set(c, p, 0.5 * (t + 0.1)), OK);
        }
        assert_eq!(fmi2DoStep(a, t, 0.02, 1), OK);
        assert_eq!(fmi2DoStep(b, t, 0.02, 1), OK);
        assert_eq!(fmi2DoStep(alone, t, 0.02, 1), OK);
        ab.push(get(a, speed).to_bits());
        al.push(get(alone, speed).to_bits());
    }
    assert_eq!(ab, al);
    assert_ne!(get(a, speed), get(b, speed));
    for c in [a, b, alone] {
        fmi2FreeInstance(c);
    }
}

#[test]
fn parameters_reach_the_model_and_bad_ones_are_refused() {
    let u = Unpacked::vehicle(DriverKind::OpenLoop);
    let speed_after = |mass_kg: f64| {
        let c = u.fmi2();
        assert_eq!(set(c, u.vr("body.curb_mass_kg"), mass_kg), OK);
        init(c, None);
        assert_eq!(set(c, u.vr("throttle"), 0.5), OK);
        assert_eq!(fmi2DoStep(c, 0.0, 0.2, 1), OK);
        let v = get(c, u.vr("speed_mps"));
        fmi2FreeInstance(c);
        v
    };
    let (light, heavy) = (speed_after(180.0), speed_after(360.0));
    assert!(light > 0.0 && heavy > 0.0 && heavy < light, "light {light} m/s, heavy {heavy} m/s");

    let c = u.fmi2();
    assert_eq!(set(c, u.vr("body.curb_mass_kg"), -5.0), OK, "checked when the model is built");
    assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), OK);
    assert_eq!(fmi2EnterInitializationMode(c), OK);
    assert_eq!(fmi2ExitInitializationMode(c), ERROR);
    assert_eq!(fmi2DoStep(c, 0.0, 0.1, 1), ERROR);
    assert_eq!(fmi2Reset(c), OK, "reset brings it back");
    init(c, None);
    fmi2FreeInstance(c);
}

static LOG: Mutex<Vec<String>> = Mutex::new(Vec::new());

extern "C" fn log3(_env: *mut c_void, status: i32, _category: *const c_char, message: *const c_char) {
    // SAFETY: the FMU passes a C string.
    let m = unsafe { std::ffi::CStr::from_ptr(message) }.to_string_lossy().into_owned();
    LOG.lock().unwrap().push(format!("{status}: {m}"));
}

#[test]
fn fmi3_misuse_is_logged_and_bench_steps() {
    let text =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/bench/muev-motor.toml"))
            .expect("examples/bench/muev-motor.toml");
    let u = Unpacked::new(Source::Bench, &text);
    let (path, token) = (u.path(), CString::new(u.spec.token.clone()).unwrap());
    // SAFETY: valid strings and callback.
    let i = unsafe {
        fmi3InstantiateCoSimulation(
            c"bench".as_ptr(),
            token.as_ptr(),
            path.as_ptr(),
            false,
            false,
            false,
            false,
            std::ptr::null(),
            0,
            std::ptr::null_mut(),
            Some(log3),
            std::ptr::null(),
        )
    };
    assert!(!i.is_null());
    let (mut ev, mut term, mut early, mut last) = (false, false, false, 0.0);
    // SAFETY: valid pointers throughout, except the null ones each case names.
    unsafe {
        assert_eq!(fmi3DoStep(i, 0.0, 1e-3, true, &mut ev, &mut term, &mut early, &mut last), ERROR);
        assert!(
            LOG.lock().unwrap().iter().any(|m| m.starts_with("3: fmi3DoStep is not allowed")),
            "{:?}",
            LOG.lock()
        );
        assert_eq!(fmi3EnterInitializationMode(i, false, 0.0, 0.0, true, 0.01), OK);
        assert_eq!(fmi3ExitInitializationMode(i), OK);
        let names: Vec<&str> = u.spec.variables.iter().map(|v| v.name.as_str()).collect();
        assert!(names.contains(&"armature_voltage_v") && names.contains(&"load_torque_nm"), "{names:?}");
        let (va, vf) = (u.vr("armature_voltage_v"), u.vr("field_voltage_v"));
        assert_eq!(fmi3SetFloat64(i, [va, vf].as_ptr(), 2, [24.0, 12.0].as_ptr(), 2), OK);
        assert_eq!(
            fmi3SetFloat64(i, [va, vf].as_ptr(), 2, [24.0, 12.0].as_ptr(), 1),
            ERROR,
            "count mismatch"
        );
        assert_eq!(
            fmi3DoStep(i, 0.0, 5e-3, true, std::ptr::null_mut(), &mut term, &mut early, &mut last),
            ERROR
        );
        assert_eq!(fmi3DoStep(i, 0.0, 5e-3, true, &mut ev, &mut term, &mut early, &mut last), OK);
        assert_eq!(last, 5e-3);
        assert_eq!(
            fmi3DoStep(i, 5e-3, 1e-2, true, &mut ev, &mut term, &mut early, &mut last),
            ERROR,
            "past stop"
        );
        let mut x = 0.0;
        let unknown = 99_999u32;
        assert_eq!(fmi3GetFloat64(i, &unknown, 1, &mut x, 1), ERROR);
        assert!(LOG.lock().unwrap().iter().any(|m| m.contains("unknown value reference 99999")));
        let mut s = 0usize;
        assert_eq!(fmi3SerializedFMUStateSize(i, std::ptr::null_mut(), &mut s), ERROR);
        assert_eq!(fmi3GetInt8(i, &unknown, 1, &mut 0, 1), ERROR);
        fmi3FreeInstance(i);
        assert_eq!(fmi3Terminate(i), ERROR, "freed");
    }
}

#[test]
fn resources_read_back() {
    let u = Unpacked::vehicle(DriverKind::Builtin);
    let back = Spec::from_resources(u.dir.path()).expect("reads back");
    assert_eq!(back.token, u.spec.token);
    assert!(!u.spec.config_text().is_empty());
}

/// `c`'s state `s` as bytes through the FMI 2 calls.
fn serialized(c: Component, s: tractive_fmu::fmi2::FmuState) -> Vec<u8> {
    let mut n = 0usize;
    // SAFETY: valid pointers; a buffer of the size the FMU gave.
    unsafe {
        assert_eq!(fmi2SerializedFMUstateSize(c, s, &mut n), OK);
        let mut b = vec![0u8; n];
        assert_eq!(fmi2SerializeFMUstate(c, s, b.as_mut_ptr(), n), OK);
        assert_eq!(fmi2SerializeFMUstate(c, s, b.as_mut_ptr(), n - 1), ERROR, "a buffer too small");
        assert_eq!(fmi2SerializeFMUstate(c, s, std::ptr::null_mut(), n), ERROR, "a null buffer");
        b
    }
}

/// A new state of `c` from `bytes` (the status, and the handle).
fn deserialized(c: Component, bytes: &[u8]) -> (i32, tractive_fmu::fmi2::FmuState) {
    let mut s: tractive_fmu::fmi2::FmuState = std::ptr::null_mut();
    // SAFETY: `bytes` is readable; the state slot writable.
    let status = unsafe { fmi2DeSerializeFMUstate(c, bytes.as_ptr(), bytes.len(), &mut s) };
    (status, s)
}

#[test]
fn fmi2_serialized_state_replays_bit_for_bit_here_and_in_a_fresh_instance() {
    let u = Unpacked::vehicle(DriverKind::Builtin);
    let a = u.fmi2();
    // A parameter away from the file's value travels in the state.
    assert_eq!(set(a, u.vr("body.curb_mass_kg"), 200.0), OK);
    init(a, None);
    run(a, &u, 0.0, 0.02, 5);
    let mut saved: tractive_fmu::fmi2::FmuState = std::ptr::null_mut();
    // SAFETY: a valid state slot.
    assert_eq!(unsafe { fmi2GetFMUstate(a, &mut saved) }, OK);
    let bytes = serialized(a, saved);
    assert_eq!(&bytes[..8], b"TRSTATE\0");
    let first = run(a, &u, 0.1, 0.02, 10);
    // Serialise → step → deserialise → step: the same outputs, bit for bit.
    let (status, back) = deserialized(a, &bytes);
    assert_eq!(status, OK);
    assert_eq!(fmi2SetFMUstate(a, back), OK);
    assert_eq!(run(a, &u, 0.1, 0.02, 10), first);
    // In an instance that was only instantiated (the file's own mass): the same again.
    let b = u.fmi2();
    let (status, into_b) = deserialized(b, &bytes);
    assert_eq!(status, OK);
    assert_eq!(fmi2SetFMUstate(b, into_b), OK);
    assert_eq!(get(b, 0), 0.1, "time restored");
    assert_eq!(get(b, u.vr("body.curb_mass_kg")), 200.0, "parameter restored");
    assert_eq!(run(b, &u, 0.1, 0.02, 10), first);
    // The state of a run that went on serialises to other bytes (the comparison is not of
    // constants).
    let mut later: tractive_fmu::fmi2::FmuState = std::ptr::null_mut();
    // SAFETY: a valid state slot.
    assert_eq!(unsafe { fmi2GetFMUstate(b, &mut later) }, OK);
    assert_ne!(serialized(b, later), bytes);
    for c in [a, b] {
        fmi2FreeInstance(c);
    }
}

#[test]
fn a_truncated_altered_or_foreign_state_buffer_is_an_error_not_a_crash() {
    let u = Unpacked::vehicle(DriverKind::Builtin);
    let c = u.fmi2();
    init(c, None);
    run(c, &u, 0.0, 0.02, 3);
    let mut s: tractive_fmu::fmi2::FmuState = std::ptr::null_mut();
    // SAFETY: a valid state slot.
    assert_eq!(unsafe { fmi2GetFMUstate(c, &mut s) }, OK);
    let bytes = serialized(c, s);
    for n in [0, 1, 8, 39, 40, 41, bytes.len() / 2, bytes.len() - 1] {
        let (status, h) = deserialized(c, &bytes[..n]);
        assert_eq!((status, h.is_null()), (ERROR, true), "{n} of {} bytes", bytes.len());
    }
    let mut longer = bytes.clone();
    longer.push(7);
    assert_eq!(deserialized(c, &longer).0, ERROR, "a byte too many");
    for k in [0, 9, 13, 20, 28, 36, 44, bytes.len() / 3, bytes.len() - 3] {
        let mut altered = bytes.clone();
        altered[k] ^= 0x10;
        assert_eq!(deserialized(c, &altered).0, ERROR, "byte {k} altered");
    }
    // Another FMU's state: the open-loop muev, and a bench.
    let other = Unpacked::vehicle(DriverKind::OpenLoop);
    let o = other.fmi2();
    init(o, None);
    let mut os: tractive_fmu::fmi2::FmuState = std::ptr::null_mut();
    // SAFETY: a valid state slot.
    assert_eq!(unsafe { fmi2GetFMUstate(o, &mut os) }, OK);
    assert_eq!(deserialized(c, &serialized(o, os)).0, ERROR, "another FMU's state");
    assert_eq!(deserialized(o, &bytes).0, ERROR, "and the other way round");
    // SAFETY: null pointers the FMU must refuse.
    unsafe {
        assert_eq!(fmi2DeSerializeFMUstate(c, std::ptr::null(), 10, &mut s), ERROR, "null bytes");
        assert_eq!(fmi2DeSerializeFMUstate(c, bytes.as_ptr(), bytes.len(), std::ptr::null_mut()), ERROR);
        assert_eq!(fmi2SerializedFMUstateSize(c, s, std::ptr::null_mut()), ERROR, "null size");
    }
    // The instance is unharmed.
    assert_eq!(fmi2DoStep(c, 0.06, 0.02, 1), OK);
    for x in [c, o] {
        fmi2FreeInstance(x);
    }
}

#[test]
fn fmi3_bench_state_serialises_and_replays_bit_for_bit() {
    let text =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/bench/muev-motor.toml"))
            .expect("examples/bench/muev-motor.toml");
    let u = Unpacked::new(Source::Bench, &text);
    let (path, token) = (u.path(), CString::new(u.spec.token.clone()).unwrap());
    let outs: Vec<u32> = (0..u.spec.variables.len() as u32)
        .filter(|k| u.spec.variables[*k as usize].causality == tractive_fmu::spec::Causality::Output)
        .collect();
    let (va, vf) = (u.vr("armature_voltage_v"), u.vr("field_voltage_v"));
    // SAFETY: valid strings, pointers and state slots throughout.
    unsafe {
        let new = || {
            fmi3InstantiateCoSimulation(
                c"bench".as_ptr(),
                token.as_ptr(),
                path.as_ptr(),
                false,
                false,
                false,
                false,
                std::ptr::null(),
                0,
                std::ptr::null_mut(),
                None,
                std::ptr::null(),
            )
        };
        let i = new();
        assert_eq!(fmi3EnterInitializationMode(i, false, 0.0, 0.0, false, 0.0), OK);
        assert_eq!(fmi3ExitInitializationMode(i), OK);
        let steps = |i: Fmi3Instance, k0: u32, n: u32| -> Vec<Vec<u64>> {
            let (mut ev, mut term, mut early, mut last) = (false, false, false, 0.0);
            (k0..k0 + n)
                .map(|k| {
                    let t = f64::from(k) * 1e-3;
                    let v = [24.0 * (t * 50.0).min(1.0), 12.0];
                    assert_eq!(fmi3SetFloat64(i, [va, vf].as_ptr(), 2, v.as_ptr(), 2), OK);
                    assert_eq!(fmi3DoStep(i, t, 1e-3, true, &mut ev, &mut term, &mut early, &mut last), OK);
                    let mut y = vec![0.0; outs.len()];
                    assert_eq!(fmi3GetFloat64(i, outs.as_ptr(), outs.len(), y.as_mut_ptr(), y.len()), OK);
                    y.iter().map(|x| x.to_bits()).collect()
                })
                .collect()
        };
        steps(i, 0, 10);
        let mut s: tractive_fmu::fmi3::FmuState = std::ptr::null_mut();
        assert_eq!(fmi3GetFMUState(i, &mut s), OK);
        let mut n = 0usize;
        assert_eq!(fmi3SerializedFMUStateSize(i, s, &mut n), OK);
        let mut bytes = vec![0u8; n];
        assert_eq!(fmi3SerializeFMUState(i, s, bytes.as_mut_ptr(), n), OK);
        let first = steps(i, 10, 20);
        assert_ne!(first[0], first[19], "the bench moves");
        let j = new();
        let mut back: tractive_fmu::fmi3::FmuState = std::ptr::null_mut();
        assert_eq!(fmi3DeserializeFMUState(j, bytes.as_ptr(), n, &mut back), OK);
        assert_eq!(fmi3SetFMUState(j, back), OK);
        assert_eq!(steps(j, 10, 20), first);
        assert_eq!(fmi3DeserializeFMUState(j, bytes.as_ptr(), n - 1, &mut back), ERROR, "truncated");
        fmi3FreeInstance(i);
        fmi3FreeInstance(j);
    }
}

#[test]
fn array_entries_are_parameters_that_reach_the_model() {
    let u = Unpacked::vehicle(DriverKind::OpenLoop);
    let k0 = "motor.flux.coefficients_v_s_per_rad[0]";
    let v = &u.spec.variables[u.vr(k0) as usize];
    assert_eq!(v.start, tractive_fmu::flat::Scalar::Real(0.03817300844), "the file's value");
    assert_eq!(v.unit, Some("V*s/rad"), "the unit of the key without its index");
    assert!(u.spec.variables.iter().any(|v| v.name == "motor.armature_resistance.resistance_ohm[9]"));
    // A weaker flux constant draws more armature current for the same throttle and speed.
    let current_after = |k: f64| {
        let c = u.fmi2();
        assert_eq!(set(c, u.vr(k0), k), OK);
        init(c, None);
        assert_eq!(set(c, u.vr("throttle"), 0.5), OK);
        assert_eq!(fmi2DoStep(c, 0.0, 0.2, 1), OK);
        let i = get(c, u.vr("winding_current_1_a"));
        fmi2FreeInstance(c);
        i
    };
    let (as_filed, weaker) = (current_after(0.03817300844), current_after(0.03));
    // (T = K·I: the same torque request with a smaller K needs more current; 302 → 322 A.)
    assert!(as_filed > 100.0 && weaker > as_filed, "{as_filed} A vs {weaker} A");
    // A bad array entry fails initialisation with the library's message naming it (FMI 3,
    // whose logger is not variadic).
    let (path, token) = (u.path(), CString::new(u.spec.token.clone()).unwrap());
    let r = u.vr("motor.armature_resistance.resistance_ohm[3]");
    // SAFETY: valid strings, callback and pointers.
    unsafe {
        let i = fmi3InstantiateCoSimulation(
            c"arr".as_ptr(),
            token.as_ptr(),
            path.as_ptr(),
            false,
            false,
            false,
            false,
            std::ptr::null(),
            0,
            std::ptr::null_mut(),
            Some(log3),
            std::ptr::null(),
        );
        assert!(!i.is_null());
        assert_eq!(fmi3SetFloat64(i, &r, 1, &-1.0, 1), OK);
        assert_eq!(fmi3EnterInitializationMode(i, false, 0.0, 0.0, false, 0.0), OK);
        assert_eq!(fmi3ExitInitializationMode(i), ERROR);
        fmi3FreeInstance(i);
    }
    let log = LOG.lock().unwrap().join("\n");
    assert!(log.contains("resistance_ohm"), "{log}");
}
