//! A co-simulation slave: a model stepped from outside over a communication interval, with named
//! inputs and outputs in SI units (004 §3: "slaves run n micro-steps each" under a master).
//!
//! The contract, close to an FMI 2.0 co-simulation FMU's: the master sets every input
//! ([`Slave::set_input`]), asks for one step from `t_s` to `t_s + h_s` ([`Slave::do_step`]) and
//! reads the outputs ([`Slave::output`]), which describe the slave at `t_s + h_s`. Before the
//! first step the outputs describe the initial state at the master's start time. A slave keeps
//! an input's value until it is set again (zero-order hold inside a step). Input and output
//! lists do not change once the slave exists.

use std::fmt;

/// A signal's name and unit, as a slave declares it (`"speed_mps"`, `"m/s"`). Connections are
/// made by name and checked by unit (`master.rs`).
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct SignalSpec {
    /// The signal's name inside its slave, unit-suffixed by convention (`torque_request_nm`).
    pub name: String,
    /// Its unit as text (`"N*m"`, `"m/s"`, `"1"` for a fraction); two signals connect only when
    /// their units are the same text.
    pub unit: String,
}

impl SignalSpec {
    /// A signal of `name` in `unit`.
    pub fn new(name: impl Into<String>, unit: impl Into<String>) -> Self {
        Self { name: name.into(), unit: unit.into() }
    }
}

impl fmt::Display for SignalSpec {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} [{}]", self.name, self.unit)
    }
}

/// Why a slave could not take its step (or could not be reached).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SlaveError {
    /// The model itself failed (a solver failure, a state that left the numbers, …).
    #[error("slave `{slave}` failed at t = {time_s} s: {message}")]
    Model {
        /// The slave's name.
        slave: String,
        /// The step's start time, s.
        time_s: f64,
        /// What went wrong, in words.
        message: String,
    },
    /// A remote slave could not be reached, or answered with something that is not a valid frame
    /// (`transport.rs`, `docs/xil-frames.md`).
    #[error("slave `{slave}`: {message}")]
    Transport {
        /// The slave's name (or its address before it has told its name).
        slave: String,
        /// What went wrong, in words, with the address and the bound waited.
        message: String,
    },
}

/// A model the co-simulation master steps (`master.rs`). An open extension point: the library's
/// vehicle, driver and bench models adapt to it, and a remote process stands behind
/// [`super::transport::RemoteSlave`].
pub trait Slave: Send {
    /// The slave's name: connections address its signals as `name.signal`.
    fn name(&self) -> &str;
    /// Its inputs, in index order.
    fn inputs(&self) -> &[SignalSpec];
    /// Its outputs, in index order.
    fn outputs(&self) -> &[SignalSpec];
    /// Sets input `i` (an index into [`Self::inputs`]) to `v`, held until set again.
    fn set_input(&mut self, i: usize, v: f64);
    /// Advances from `t_s` to `t_s + h_s`, s, with the inputs as set.
    fn do_step(&mut self, t_s: f64, h_s: f64) -> Result<(), SlaveError>;
    /// Output `i` (an index into [`Self::outputs`]) at the end of the last step (or the start).
    fn output(&self, i: usize) -> f64;
}

impl<S: Slave + ?Sized> Slave for Box<S> {
    fn name(&self) -> &str {
        (**self).name()
    }
    fn inputs(&self) -> &[SignalSpec] {
        (**self).inputs()
    }
    fn outputs(&self) -> &[SignalSpec] {
        (**self).outputs()
    }
    fn set_input(&mut self, i: usize, v: f64) {
        (**self).set_input(i, v)
    }
    fn do_step(&mut self, t_s: f64, h_s: f64) -> Result<(), SlaveError> {
        (**self).do_step(t_s, h_s)
    }
    fn output(&self, i: usize) -> f64 {
        (**self).output(i)
    }
}

impl<S: Slave + ?Sized> Slave for &mut S {
    fn name(&self) -> &str {
        (**self).name()
    }
    fn inputs(&self) -> &[SignalSpec] {
        (**self).inputs()
    }
    fn outputs(&self) -> &[SignalSpec] {
        (**self).outputs()
    }
    fn set_input(&mut self, i: usize, v: f64) {
        (**self).set_input(i, v)
    }
    fn do_step(&mut self, t_s: f64, h_s: f64) -> Result<(), SlaveError> {
        (**self).do_step(t_s, h_s)
    }
    fn output(&self, i: usize) -> f64 {
        (**self).output(i)
    }
}
