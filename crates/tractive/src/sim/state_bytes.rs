//! A simulation's mutable state as bytes, and back: what an FMU's `fmi2SerializeFMUstate` writes,
//! what a sweep or a Python user keeps to resume a run. Only the state is written — the plant
//! vector, the held inputs and commands, the controllers' integrators and clocks, the driver's,
//! the statistics and the ledger marks —, never the parameters: a state is restored into a
//! simulation built from the same file, which the header's model id checks.
//!
//! Format (version 1), every number little-endian:
//!
//! | bytes | what |
//! |---|---|
//! | 0–7 | magic `TRSTATE\0` |
//! | 8–11 | version, `u32` (1) |
//! | 12–15 | kind, `u32`: 1 a [`crate::plant::Plant`], 2 a [`crate::sim::Dynamic`], 3 … an adapter's own (the FMU's) |
//! | 16–23 | model id, `u64`: FNV-1a of the parameters and the layout (what the state is a state *of*) |
//! | 24–31 | word count `n`, `u64` |
//! | 32–39 | checksum, `u64`: FNV-1a of the payload's bytes |
//! | 40 … 40 + 8n | the payload: `n` `f64` words, in the order the types' [`Visit`] impls list them |
//!
//! Booleans are 0 or 1, small integers and enum tags exact `f64`s, an `Option<f64>` a flag and a
//! value. A buffer that is short, long, of another version or kind, of another model, or whose
//! checksum fails is refused with a [`StateError`], and the simulation is left as it was (the
//! state is read into a copy first).

use thiserror::Error;

use crate::battery::PackState;
use crate::control::driver::feed_forward::FeedForwardState;
use crate::control::driver::pi_anticipative::PiAnticipativeState;
use crate::control::driver::{DriverOutput, DriverState, Pedal};
use crate::control::{PiState, TorqueRequest};
use crate::drive::{DriveCommand, DriveControlState};
use crate::plant::StoreSample;
use crate::plant::eval::Held;
use crate::power::current_limit::CurrentLimitState;
use crate::sim::ledger::EnergyLedger;
use crate::sim::quasi_static::RunStats;
use crate::sim::step::Limits;

/// The magic bytes a state starts with.
pub const MAGIC: [u8; 8] = *b"TRSTATE\0";
/// The format's version.
pub const VERSION: u32 = 1;
/// The header's length, bytes.
pub const HEADER_BYTES: usize = 40;

/// Why a state cannot be read.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum StateError {
    /// Shorter than its header or than its header says.
    #[error("the state is {len} bytes: too short ({need} expected)")]
    Truncated {
        /// Bytes given.
        len: usize,
        /// Bytes the header or the format needs.
        need: usize,
    },
    /// Not a tractive state (magic), or of another version or kind.
    #[error("not a tractive state of this kind and version: {0}")]
    Foreign(String),
    /// A state of another model (other parameters or layout).
    #[error(
        "the state is of another model (id {found:#018x}; this one is {expected:#018x}): restore it into a simulation built from the same file and parameters"
    )]
    OtherModel {
        /// The state's model id.
        found: u64,
        /// This simulation's.
        expected: u64,
    },
    /// The payload does not match its checksum, or its words do not fit the model.
    #[error("the state is corrupt: {0}")]
    Corrupt(String),
    /// The simulation holds state that has no byte form.
    #[error("{0}")]
    Unsupported(String),
}

/// Reads or writes one `f64` word at a time: [`Visit`] impls list their fields through it.
pub trait Visitor {
    /// Writes `x` (saving) or overwrites it with the next word (restoring).
    fn real(&mut self, x: &mut f64);
}

/// A value whose mutable state is a fixed list of words.
pub trait Visit {
    /// Passes every word of the state, in a fixed order, to `v`.
    fn visit(&mut self, v: &mut dyn Visitor);
}

/// The words of a state being saved.
#[derive(Debug, Default)]
pub struct Writer(pub Vec<f64>);

impl Visitor for Writer {
    fn real(&mut self, x: &mut f64) {
        self.0.push(*x);
    }
}

/// The words of a state being restored; short when they run out.
#[derive(Debug)]
pub struct Reader<'a> {
    words: &'a [f64],
    at: usize,
}

impl<'a> Reader<'a> {
    /// A reader of `words`.
    pub fn new(words: &'a [f64]) -> Self {
        Self { words, at: 0 }
    }

    /// Whether every word was read, and no more than there are.
    pub fn check_consumed(&self) -> Result<(), StateError> {
        if self.at == self.words.len() {
            Ok(())
        } else {
            Err(StateError::Corrupt(format!(
                "{} words given, the model's state has {}",
                self.words.len(),
                self.at
            )))
        }
    }
}

impl Visitor for Reader<'_> {
    fn real(&mut self, x: &mut f64) {
        if let Some(w) = self.words.get(self.at) {
            *x = *w;
        }
        self.at += 1;
    }
}

/// 64-bit FNV-1a of `bytes` from `seed`.
pub fn fnv1a(seed: u64, bytes: &[u8]) -> u64 {
    bytes.iter().fold(seed, |h, b| (h ^ u64::from(*b)).wrapping_mul(0x0000_0100_0000_01b3))
}

/// FNV-1a's offset basis.
pub const FNV_SEED: u64 = 0xcbf2_9ce4_8422_2325;

/// The bytes of a state: the header, then `words`.
pub fn encode(kind: u32, model_id: u64, words: &[f64]) -> Vec<u8> {
    let payload: Vec<u8> = words.iter().flat_map(|w| w.to_le_bytes()).collect();
    let mut out = Vec::with_capacity(HEADER_BYTES + payload.len());
    out.extend_from_slice(&MAGIC);
    out.extend_from_slice(&VERSION.to_le_bytes());
    out.extend_from_slice(&kind.to_le_bytes());
    out.extend_from_slice(&model_id.to_le_bytes());
    out.extend_from_slice(&(words.len() as u64).to_le_bytes());
    out.extend_from_slice(&fnv1a(FNV_SEED, &payload).to_le_bytes());
    out.extend_from_slice(&payload);
    out
}

/// The words of a state of `kind` and `model_id`, checked against its header; the number of
/// bytes it took (a state may be followed by others).
pub fn decode(bytes: &[u8], kind: u32, model_id: u64) -> Result<(Vec<f64>, usize), StateError> {
    if bytes.len() < HEADER_BYTES {
        return Err(StateError::Truncated { len: bytes.len(), need: HEADER_BYTES });
    }
    let u32_at = |k: usize| u32::from_le_bytes(bytes[k..k + 4].try_into().unwrap_or_default());
    let u64_at = |k: usize| u64::from_le_bytes(bytes[k..k + 8].try_into().unwrap_or_default());
    if bytes[..8] != MAGIC {
        return Err(StateError::Foreign("it does not start with `TRSTATE`".into()));
    }
    let (version, found_kind) = (u32_at(8), u32_at(12));
    if version != VERSION {
        return Err(StateError::Foreign(format!("version {version}; this build reads version {VERSION}")));
    }
    if found_kind != kind {
        return Err(StateError::Foreign(format!("kind {found_kind}, expected {kind}")));
    }
    let found = u64_at(16);
    if found != model_id {
        return Err(StateError::OtherModel { found, expected: model_id });
    }
    let n = u64_at(24);
    let need = usize::try_from(n)
        .ok()
        .and_then(|n| n.checked_mul(8))
        .and_then(|b| b.checked_add(HEADER_BYTES))
        .ok_or_else(|| StateError::Corrupt(format!("a word count of {n}")))?;
    if bytes.len() < need {
        return Err(StateError::Truncated { len: bytes.len(), need });
    }
    let payload = &bytes[HEADER_BYTES..need];
    if fnv1a(FNV_SEED, payload) != u64_at(32) {
        return Err(StateError::Corrupt("the checksum does not match the payload".into()));
    }
    let words =
        payload.chunks_exact(8).map(|c| f64::from_le_bytes(c.try_into().unwrap_or_default())).collect();
    Ok((words, need))
}

/// How a value visits every word of its state, in the format's order (a type's own
/// `visit_state`): what [`save`] and [`restore`] walk.
pub type VisitState<T> = fn(&mut T, &mut dyn Visitor) -> Result<(), StateError>;

/// The state of `value` as bytes of `kind` and `model_id`. It visits a clone, so that a
/// visitor that only reads can still take `&mut`.
pub fn save<T: Clone>(
    value: &T,
    kind: u32,
    model_id: u64,
    visit: VisitState<T>,
) -> Result<Vec<u8>, StateError> {
    let mut w = Writer::default();
    visit(&mut value.clone(), &mut w)?;
    Ok(encode(kind, model_id, &w.0))
}

/// Restores into `value` a state [`save`] wrote for the same `kind` and `model_id`, which must
/// fill `bytes` exactly and be consumed word for word; on an error `value` is as it was.
pub fn restore<T: Clone>(
    value: &mut T,
    bytes: &[u8],
    kind: u32,
    model_id: u64,
    visit: VisitState<T>,
) -> Result<(), StateError> {
    let (words, used) = decode(bytes, kind, model_id)?;
    if used != bytes.len() {
        return Err(StateError::Corrupt(format!("{} bytes after the state", bytes.len() - used)));
    }
    let mut copy = value.clone();
    let mut r = Reader::new(&words);
    visit(&mut copy, &mut r)?;
    r.check_consumed()?;
    *value = copy;
    Ok(())
}

impl Visit for f64 {
    fn visit(&mut self, v: &mut dyn Visitor) {
        v.real(self);
    }
}

impl Visit for bool {
    fn visit(&mut self, v: &mut dyn Visitor) {
        let mut x = f64::from(u8::from(*self));
        v.real(&mut x);
        *self = x != 0.0;
    }
}

impl Visit for u32 {
    fn visit(&mut self, v: &mut dyn Visitor) {
        let mut x = f64::from(*self);
        v.real(&mut x);
        // A saturating cast: a corrupt word gives a wrong count, never undefined behaviour.
        *self = x as u32;
    }
}

impl Visit for u64 {
    fn visit(&mut self, v: &mut dyn Visitor) {
        // Exact below 2⁵³ (a step counter never gets there).
        let mut x = *self as f64;
        v.real(&mut x);
        *self = x as u64;
    }
}

impl<T: Visit + Default> Visit for Option<T> {
    fn visit(&mut self, v: &mut dyn Visitor) {
        let mut some = self.is_some();
        some.visit(v);
        let mut x = self.take().unwrap_or_default();
        x.visit(v);
        *self = some.then_some(x);
    }
}

impl<T: Visit, const N: usize> Visit for [T; N] {
    fn visit(&mut self, v: &mut dyn Visitor) {
        for x in self {
            x.visit(v);
        }
    }
}

impl<A: Visit, B: Visit> Visit for (A, B) {
    fn visit(&mut self, v: &mut dyn Visitor) {
        self.0.visit(v);
        self.1.visit(v);
    }
}

/// Visits each listed field of `$s` in order (a list, nothing more: the order is the format).
macro_rules! fields {
    ($v:expr, $s:expr, $($f:ident),+ $(,)?) => {
        {
            $( $s.$f.visit($v); )+
        }
    };
}
pub(crate) use fields;

impl Visit for Limits {
    fn visit(&mut self, v: &mut dyn Visitor) {
        let mut x = f64::from(self.bits());
        v.real(&mut x);
        *self = Limits::from_bits(x as u8);
    }
}

impl Visit for Pedal {
    fn visit(&mut self, v: &mut dyn Visitor) {
        let mut brake = *self == Pedal::Brake;
        brake.visit(v);
        *self = if brake { Pedal::Brake } else { Pedal::Throttle };
    }
}

impl Visit for PiState {
    fn visit(&mut self, v: &mut dyn Visitor) {
        self.integral.visit(v);
    }
}

impl Visit for DriverOutput {
    fn visit(&mut self, v: &mut dyn Visitor) {
        fields!(v, self, throttle, brake);
    }
}

impl Visit for TorqueRequest {
    fn visit(&mut self, v: &mut dyn Visitor) {
        fields!(v, self, motor_torque_nm, friction_brake_torque_nm, requested_torque_nm, regen_allowed);
    }
}

impl Visit for DriverState {
    fn visit(&mut self, v: &mut dyn Visitor) {
        let tag = |s: &Self| match s {
            Self::PiAnticipative(_) => 0.0,
            Self::FeedForwardPi(_) => 1.0,
            Self::OpenLoop => 2.0,
        };
        let mut t = tag(self);
        v.real(&mut t);
        if t != tag(self) {
            *self = match t {
                0.0 => Self::PiAnticipative(PiAnticipativeState::default()),
                1.0 => Self::FeedForwardPi(FeedForwardState::default()),
                _ => Self::OpenLoop,
            };
        }
        match self {
            Self::PiAnticipative(s) => fields!(v, s, throttle, brake, pedal),
            Self::FeedForwardPi(s) => fields!(v, s, filtered_reference_mps, pi, pedal),
            Self::OpenLoop => {}
        }
    }
}

impl Visit for PackState {
    fn visit(&mut self, v: &mut dyn Visitor) {
        fields!(v, self, soc, extracted_ah);
    }
}

impl Visit for StoreSample {
    fn visit(&mut self, v: &mut dyn Visitor) {
        fields!(v, self, pack, thevenin_v_ohm);
    }
}

impl Visit for DriveCommand {
    fn visit(&mut self, v: &mut dyn Visitor) {
        fields!(v, self, torque_nm, duty, voltage_v, bus_voltage_v, limits);
    }
}

impl Visit for CurrentLimitState {
    fn visit(&mut self, v: &mut dyn Visitor) {
        self.thermal_load.visit(v);
    }
}

impl Visit for DriveControlState {
    fn visit(&mut self, v: &mut dyn Visitor) {
        fields!(
            v,
            self,
            integral,
            current_ref_a,
            voltage_ff_v,
            previous_ref_a,
            previous_ff_v,
            since_reference_s,
            reference_torque_nm,
            bus_voltage_filtered_v,
            bus_filter_step_gain,
            current_limit,
            governor_integral,
            reference_bus_limited,
        );
    }
}

impl Visit for Held {
    fn visit(&mut self, v: &mut dyn Visitor) {
        fields!(
            v,
            self,
            cmd,
            auxiliary_w,
            pack,
            grade_rad,
            grade_sin_cos,
            friction_brake_torque_nm,
            node_input
        );
    }
}

impl Visit for EnergyLedger {
    fn visit(&mut self, v: &mut dyn Visitor) {
        fields!(
            v,
            self,
            battery_internal_j,
            battery_internal_discharge_j,
            battery_discharge_j,
            battery_regen_j,
            battery_loss_j,
            auxiliary_j,
            converter_loss_j,
            motor_loss_j,
            driveline_loss_j,
            friction_brake_j,
            rolling_j,
            aero_j,
            grade_j,
            wheel_positive_j,
            wheel_braking_j,
            motor_regen_j,
        );
    }
}

impl Visit for RunStats {
    fn visit(&mut self, v: &mut dyn Visitor) {
        fields!(
            v,
            self,
            duration_s,
            distance_m,
            trace_miss_s,
            trace_miss_max_mps,
            battery_limited_s,
            motor_limited_s,
            brakes_limited_s,
            peak_discharge_current_a,
            peak_charge_current_a,
            peak_discharge_power_w,
            peak_charge_power_w,
            peak_motor_power_w,
            peak_motor_torque_nm,
            min_voltage_v,
            soc_min_reached_s,
            soc_min_reached_distance_m,
            battery_empty_at_s,
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_header_is_as_documented_and_every_bad_buffer_is_refused() {
        let words = [1.5, -0.0, f64::INFINITY, 3.0];
        let b = encode(2, 0xabcd, &words);
        assert_eq!(&b[..8], b"TRSTATE\0");
        assert_eq!(u32::from_le_bytes(b[8..12].try_into().unwrap()), 1);
        assert_eq!(u32::from_le_bytes(b[12..16].try_into().unwrap()), 2);
        assert_eq!(u64::from_le_bytes(b[16..24].try_into().unwrap()), 0xabcd);
        assert_eq!(u64::from_le_bytes(b[24..32].try_into().unwrap()), 4);
        assert_eq!(b.len(), 40 + 32);
        assert_eq!(f64::from_le_bytes(b[40..48].try_into().unwrap()), 1.5);
        let (back, used) = decode(&b, 2, 0xabcd).unwrap();
        assert_eq!(used, b.len());
        assert_eq!(back.iter().map(|x| x.to_bits()).collect::<Vec<_>>(), words.map(f64::to_bits));
        // Every truncation, and every single flipped bit, is refused.
        for n in 0..b.len() {
            assert!(decode(&b[..n], 2, 0xabcd).is_err(), "{n} bytes");
        }
        for k in 0..b.len() * 8 {
            let mut c = b.clone();
            c[k / 8] ^= 1 << (k % 8);
            assert!(decode(&c, 2, 0xabcd).is_err(), "bit {k}");
        }
        assert!(matches!(decode(&b, 1, 0xabcd), Err(StateError::Foreign(_))));
        assert!(matches!(decode(&b, 2, 0xabce), Err(StateError::OtherModel { .. })));
    }

    #[test]
    fn fnv1a_matches_its_published_test_vectors() {
        // FNV-1a 64-bit of "" and "a" (Fowler, Noll, Vo; the reference test suite).
        assert_eq!(fnv1a(FNV_SEED, b""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(fnv1a(FNV_SEED, b"a"), 0xaf63_dc4c_8601_ec8c);
    }

    #[test]
    fn a_reader_that_runs_out_or_has_words_left_says_so() {
        let mut x = [0.0; 3];
        let mut r = Reader::new(&[1.0, 2.0]);
        x.visit(&mut r);
        assert!(r.check_consumed().is_err());
        let mut r = Reader::new(&[1.0, 2.0, 3.0, 4.0]);
        x.visit(&mut r);
        assert!(r.check_consumed().is_err());
        let mut r = Reader::new(&[1.0, 2.0, 3.0]);
        x.visit(&mut r);
        assert!(r.check_consumed().is_ok());
        assert_eq!(x, [1.0, 2.0, 3.0]);
    }
}
