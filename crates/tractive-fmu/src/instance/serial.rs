//! FMU states as bytes (`fmi2SerializeFMUstate`, `fmi3SerializeFMUState`, and their inverses):
//! the instance's part in the library's format (`tractive::sim::state_bytes`, kind 3, the
//! model id an FNV-1a of the FMU's instantiation token), then the model's library state
//! (`Dynamic` or `Plant`, kinds 2 and 1) when the state has a model.
//!
//! The instance's words: the mode (0 instantiated, 1 initialisation, 2 step, 3 terminated); the
//! time, the start time, the stop time (a flag and a value); every variable's value in
//! value-reference order as a type tag (0 Real, 1 Integer, 2 Boolean, 3 String) and its value
//! (a string as its length and one word per UTF-8 byte); the inputs' derivatives; whether a
//! model follows, and if so its own words (count, then the micro-step grid `t₀, h, k`, a bench's
//! row mark, the outputs). Deserialising rebuilds the model from the file with the state's
//! parameters, then restores its state into it — whose model id refuses a state of other
//! parameters or another file. Any short, long, altered or foreign buffer is an error.

use tractive::sim::state_bytes::{self, FNV_SEED, fnv1a};

use super::{Instance, Mode, Snapshot, build_model};
use crate::flat::Scalar;

/// The kind word of an FMU instance's state.
const FMU_STATE_KIND: u32 = 3;

fn mode_tag(m: Mode) -> f64 {
    match m {
        Mode::Instantiated => 0.0,
        Mode::Initialization => 1.0,
        Mode::Step => 2.0,
        Mode::Terminated => 3.0,
        Mode::Error => 4.0,
    }
}

/// Words read one at a time, with the reason when they run out or do not fit.
struct Words<'a> {
    w: &'a [f64],
    at: usize,
}

impl Words<'_> {
    fn next(&mut self, what: &str) -> Result<f64, String> {
        let x = self.w.get(self.at).copied().ok_or_else(|| format!("the state ends before {what}"))?;
        self.at += 1;
        Ok(x)
    }

    /// A whole number in `[0, max]`.
    fn count(&mut self, what: &str, max: usize) -> Result<usize, String> {
        let x = self.next(what)?;
        if x.fract() == 0.0 && (0.0..=max as f64).contains(&x) {
            Ok(x as usize)
        } else {
            Err(format!("{what} = {x} is not a whole number in [0, {max}]"))
        }
    }
}

impl Instance {
    fn state_id(&self) -> u64 {
        fnv1a(FNV_SEED, self.spec.token.as_bytes())
    }

    /// The bytes of a saved state.
    pub fn serialize(&self, s: &Snapshot) -> Result<Vec<u8>, String> {
        let mut w = vec![mode_tag(s.mode), s.time_s, s.start_s];
        w.extend([f64::from(u8::from(s.stop_s.is_some())), s.stop_s.unwrap_or(0.0)]);
        w.push(s.values.len() as f64);
        for v in &s.values {
            match v {
                Scalar::Real(x) => w.extend([0.0, *x]),
                Scalar::Integer(i) => w.extend([1.0, f64::from(*i)]),
                Scalar::Boolean(b) => w.extend([2.0, f64::from(u8::from(*b))]),
                Scalar::String(t) => {
                    w.extend([3.0, t.len() as f64]);
                    w.extend(t.bytes().map(f64::from));
                }
            }
        }
        w.extend(&s.derivatives);
        let model = match &s.model {
            Some(m) => {
                let (own, lib) = m.save_state()?;
                w.extend([1.0, own.len() as f64]);
                w.extend(own);
                Some(lib)
            }
            None => {
                w.push(0.0);
                None
            }
        };
        let mut bytes = state_bytes::encode(FMU_STATE_KIND, self.state_id(), &w);
        bytes.extend(model.unwrap_or_default());
        Ok(bytes)
    }

    /// The saved state `bytes` holds, for this FMU.
    pub fn deserialize(&self, bytes: &[u8]) -> Result<Snapshot, String> {
        let (words, used) = state_bytes::decode(bytes, FMU_STATE_KIND, self.state_id()).map_err(|e| {
            format!(
                "{e} (a state of this FMU, from fmi2SerializeFMUstate / fmi3SerializeFMUState, is expected)"
            )
        })?;
        let mut r = Words { w: &words, at: 0 };
        let mode = match r.count("the mode", 3)? {
            0 => Mode::Instantiated,
            1 => Mode::Initialization,
            2 => Mode::Step,
            _ => Mode::Terminated,
        };
        let (time_s, start_s) = (r.next("the time")?, r.next("the start time")?);
        let has_stop = r.count("the stop flag", 1)? == 1;
        let stop = r.next("the stop time")?;
        let n = r.count("the number of variables", usize::MAX)?;
        let spec = &self.spec;
        if n != spec.variables.len() {
            return Err(format!("the state has {n} variables; this FMU has {}", spec.variables.len()));
        }
        let mut values = Vec::with_capacity(n);
        for v in &spec.variables {
            let what = format!("`{}`", v.name);
            let tag = r.count(&format!("{what}'s type"), 3)?;
            let x = match (&v.start, tag) {
                (Scalar::Real(_), 0) => Scalar::Real(r.next(&what)?),
                (Scalar::Integer(_), 1) => {
                    let x = r.next(&what)?;
                    if x.fract() != 0.0 || x < f64::from(i32::MIN) || x > f64::from(i32::MAX) {
                        return Err(format!("{what} = {x} is not a 32-bit integer"));
                    }
                    Scalar::Integer(x as i32)
                }
                (Scalar::Boolean(_), 2) => Scalar::Boolean(r.count(&what, 1)? == 1),
                (Scalar::String(_), 3) => {
                    let len = r.count(&format!("{what}'s length"), words.len())?;
                    let b = (0..len)
                        .map(|_| r.count(&what, 255).map(|c| c as u8))
                        .collect::<Result<Vec<_>, _>>()?;
                    Scalar::String(String::from_utf8(b).map_err(|_| format!("{what} is not UTF-8"))?)
                }
                _ => return Err(format!("{what} has type tag {tag}, not its type {:?}", v.start)),
            };
            values.push(x);
        }
        let derivatives =
            (0..spec.n_inputs).map(|_| r.next("an input derivative")).collect::<Result<_, _>>()?;
        let rest = &bytes[used..];
        let model = if r.count("the model flag", 1)? == 1 {
            let k = r.count("the model's word count", words.len())?;
            let own: Vec<f64> = (0..k).map(|_| r.next("the model's words")).collect::<Result<_, _>>()?;
            let mut m = build_model(spec, &values, start_s)?;
            m.restore_state(&own, rest)?;
            Some(m)
        } else if !rest.is_empty() {
            return Err(format!("{} bytes after a state without a model", rest.len()));
        } else {
            None
        };
        if mode == Mode::Step && model.is_none() {
            return Err("a state in step mode without its model".into());
        }
        if r.at != words.len() {
            return Err(format!("{} words left over after the state", words.len() - r.at));
        }
        Ok(Snapshot { values, derivatives, time_s, start_s, stop_s: has_stop.then_some(stop), mode, model })
    }
}
