//! Transports: how frames (`frame.rs`, `docs/xil-frames.md`) travel between the master's
//! [`RemoteSlave`] proxy and a [`serve`] loop hosting a slave — in memory between threads
//! ([`MemoryTransport`]), or over UDP between processes (`udp.rs`).
//!
//! The protocol is request → reply, one outstanding request at a time: `Describe` →
//! `Description` when the proxy connects, `Read` → `Outputs` for the initial outputs, then per
//! step `Step` (the inputs) → `Outputs`, and `Close` → `Closed` at the end. Any request that
//! fails gets `Error` with the reason in words. Every wait is bounded: a proxy that hears nothing
//! within its timeout fails with an error naming the peer and the time waited, never hangs.

use std::sync::mpsc;
use std::time::Duration;

use super::frame::{self, FrameError, Header, Kind, Payload};
use super::slave::{SignalSpec, Slave, SlaveError};

/// Why a frame could not be sent or received.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TransportError {
    /// Nothing arrived in time.
    #[error("no frame from {peer} within {waited_s} s")]
    Timeout {
        /// The peer.
        peer: String,
        /// The time waited, s.
        waited_s: f64,
    },
    /// The other end is gone.
    #[error("{peer}: {message}")]
    Closed {
        /// The peer.
        peer: String,
        /// How it was seen to be gone.
        message: String,
    },
    /// An operating-system error.
    #[error("{peer}: {message}")]
    Io {
        /// The peer.
        peer: String,
        /// The system's message.
        message: String,
    },
}

/// Carries whole frames, one at a time.
pub trait Transport: Send {
    /// Sends one frame.
    fn send(&mut self, frame: &[u8]) -> Result<(), TransportError>;
    /// Receives one frame into `buf` (replaced), waiting at most `timeout`.
    fn recv(&mut self, buf: &mut Vec<u8>, timeout: Duration) -> Result<(), TransportError>;
    /// The other end, for messages (`udp 127.0.0.1:40001`, `memory`).
    fn peer(&self) -> String;
}

/// One end of an in-memory transport (a pair of channels between two threads).
#[derive(Debug)]
pub struct MemoryTransport {
    tx: mpsc::Sender<Vec<u8>>,
    rx: mpsc::Receiver<Vec<u8>>,
}

/// Two connected in-memory ends.
pub fn memory_pair() -> (MemoryTransport, MemoryTransport) {
    let (a_tx, b_rx) = mpsc::channel();
    let (b_tx, a_rx) = mpsc::channel();
    (MemoryTransport { tx: a_tx, rx: a_rx }, MemoryTransport { tx: b_tx, rx: b_rx })
}

impl Transport for MemoryTransport {
    fn send(&mut self, frame: &[u8]) -> Result<(), TransportError> {
        self.tx.send(frame.to_vec()).map_err(|_| TransportError::Closed {
            peer: self.peer(),
            message: "the other end was dropped".into(),
        })
    }
    fn recv(&mut self, buf: &mut Vec<u8>, timeout: Duration) -> Result<(), TransportError> {
        match self.rx.recv_timeout(timeout) {
            Ok(f) => {
                *buf = f;
                Ok(())
            }
            Err(mpsc::RecvTimeoutError::Timeout) => {
                Err(TransportError::Timeout { peer: self.peer(), waited_s: timeout.as_secs_f64() })
            }
            Err(mpsc::RecvTimeoutError::Disconnected) => {
                Err(TransportError::Closed { peer: self.peer(), message: "the other end was dropped".into() })
            }
        }
    }
    fn peer(&self) -> String {
        "memory".into()
    }
}

/// Options of a [`RemoteSlave`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RemoteOptions {
    /// How long to wait for each reply.
    pub timeout: Duration,
}

impl Default for RemoteOptions {
    fn default() -> Self {
        Self { timeout: Duration::from_secs(1) }
    }
}

/// A slave in another thread or process, reached over a [`Transport`]: implements [`Slave`] by
/// one request and one reply per call that steps or reads.
#[derive(Debug)]
pub struct RemoteSlave<T: Transport> {
    transport: T,
    opts: RemoteOptions,
    name: String,
    slave_id: u32,
    inputs: Vec<SignalSpec>,
    outputs: Vec<SignalSpec>,
    input: Vec<f64>,
    output: Vec<f64>,
    sequence: u32,
    /// The slave id of the last reply.
    last_slave_id: u32,
    buf: Vec<u8>,
    values: Vec<f64>,
}

/// Parses a `Description` text: the name, then `in NAME UNIT` / `out NAME UNIT` lines.
fn parse_description(text: &str) -> Result<(String, Vec<SignalSpec>, Vec<SignalSpec>), String> {
    let mut lines = text.lines();
    let name = lines.next().filter(|n| !n.trim().is_empty()).ok_or("description without a name")?;
    let (mut ins, mut outs) = (Vec::new(), Vec::new());
    for (k, line) in lines.enumerate() {
        let mut w = line.split_whitespace();
        let (Some(dir), Some(n), Some(u), None) = (w.next(), w.next(), w.next(), w.next()) else {
            return Err(format!("description line {}: `{line}`, expected `in|out NAME UNIT`", k + 2));
        };
        match dir {
            "in" => ins.push(SignalSpec::new(n, u)),
            "out" => outs.push(SignalSpec::new(n, u)),
            _ => return Err(format!("description line {}: `{dir}`, expected `in` or `out`", k + 2)),
        }
    }
    Ok((name.trim().to_owned(), ins, outs))
}

/// The `Description` text of a slave.
pub fn description<S: Slave + ?Sized>(slave: &S) -> String {
    let mut s = slave.name().to_owned();
    for i in slave.inputs() {
        s.push_str(&format!("\nin {} {}", i.name, i.unit));
    }
    for o in slave.outputs() {
        s.push_str(&format!("\nout {} {}", o.name, o.unit));
    }
    s
}

impl<T: Transport> RemoteSlave<T> {
    /// Connects: asks the slave behind `transport` for its description and initial outputs.
    /// Fails within `2 × opts.timeout` when nothing answers.
    pub fn connect(transport: T, opts: RemoteOptions) -> Result<Self, SlaveError> {
        let peer = transport.peer();
        let mut me = Self {
            transport,
            opts,
            name: peer,
            slave_id: 0,
            inputs: Vec::new(),
            outputs: Vec::new(),
            input: Vec::new(),
            output: Vec::new(),
            sequence: 0,
            last_slave_id: 0,
            buf: Vec::with_capacity(1024),
            values: Vec::new(),
        };
        let text = me.request(Kind::Describe, 0.0, 0.0, Kind::Description)?;
        let (name, ins, outs) = parse_description(&text.unwrap_or_default()).map_err(|m| me.err(m))?;
        me.name = name;
        me.input = vec![0.0; ins.len()];
        me.output = vec![f64::NAN; outs.len()];
        me.inputs = ins;
        me.outputs = outs;
        me.slave_id = me.last_slave_id;
        me.request(Kind::Read, 0.0, 0.0, Kind::Outputs)?;
        me.take_outputs()?;
        Ok(me)
    }

    fn err(&self, message: impl Into<String>) -> SlaveError {
        SlaveError::Transport {
            slave: self.name.clone(),
            message: format!("{} ({})", message.into(), self.transport.peer()),
        }
    }

    fn take_outputs(&mut self) -> Result<(), SlaveError> {
        if self.values.len() != self.output.len() {
            return Err(self.err(format!(
                "reply carries {} outputs, the slave declared {}",
                self.values.len(),
                self.output.len()
            )));
        }
        self.output.copy_from_slice(&self.values);
        Ok(())
    }

    /// Sends a request of `kind` (the inputs as values for a step) and waits for the reply of
    /// `want` with the same sequence number; returns its text, if a text kind.
    fn request(
        &mut self,
        kind: Kind,
        time_s: f64,
        step_s: f64,
        want: Kind,
    ) -> Result<Option<String>, SlaveError> {
        self.sequence = self.sequence.wrapping_add(1);
        let header = Header { kind, sequence: self.sequence, slave_id: self.slave_id, time_s, step_s };
        let payload = if kind == Kind::Step { Payload::Values(&self.input) } else { Payload::Values(&[]) };
        frame::encode(&header, payload, &mut self.buf).map_err(|e| self.err(e.to_string()))?;
        self.transport
            .send(&self.buf)
            .map_err(|e| SlaveError::Transport { slave: self.name.clone(), message: e.to_string() })?;
        let deadline = std::time::Instant::now() + self.opts.timeout;
        loop {
            let left = deadline.saturating_duration_since(std::time::Instant::now());
            if left.is_zero() {
                return Err(self.err(format!(
                    "no reply to {kind:?} #{} within {} s",
                    self.sequence,
                    self.opts.timeout.as_secs_f64()
                )));
            }
            match self.transport.recv(&mut self.buf, left) {
                Ok(()) => {}
                Err(TransportError::Timeout { .. }) => continue,
                Err(e) => {
                    return Err(SlaveError::Transport { slave: self.name.clone(), message: e.to_string() });
                }
            }
            let d = frame::decode(&self.buf, &mut self.values)
                .map_err(|e: FrameError| self.err(format!("malformed reply: {e}")))?;
            if d.header.sequence != self.sequence {
                // A late reply to an earlier request: not ours, keep waiting (bounded).
                continue;
            }
            if d.header.kind == Kind::Error {
                return Err(SlaveError::Model {
                    slave: self.name.clone(),
                    time_s,
                    message: d.text.unwrap_or_default(),
                });
            }
            if d.header.kind != want {
                return Err(
                    self.err(format!("reply of kind {:?} to {kind:?}, expected {want:?}", d.header.kind))
                );
            }
            self.last_slave_id = d.header.slave_id;
            return Ok(d.text);
        }
    }

    /// Ends the session: the server's loop returns.
    pub fn close(mut self) -> Result<(), SlaveError> {
        self.request(Kind::Close, 0.0, 0.0, Kind::Closed).map(|_| ())
    }
}

impl<T: Transport> Slave for RemoteSlave<T> {
    fn name(&self) -> &str {
        &self.name
    }
    fn inputs(&self) -> &[SignalSpec] {
        &self.inputs
    }
    fn outputs(&self) -> &[SignalSpec] {
        &self.outputs
    }
    fn set_input(&mut self, i: usize, v: f64) {
        if let Some(x) = self.input.get_mut(i) {
            *x = v;
        }
    }
    fn do_step(&mut self, t_s: f64, h_s: f64) -> Result<(), SlaveError> {
        self.request(Kind::Step, t_s, h_s, Kind::Outputs)?;
        self.take_outputs()
    }
    fn output(&self, i: usize) -> f64 {
        self.output.get(i).copied().unwrap_or(f64::NAN)
    }
}

/// Options of a [`serve`] loop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ServeOptions {
    /// The id this slave answers to (requests for another id get an `Error`).
    pub slave_id: u32,
    /// How long to wait for a request before giving up (`None`: forever).
    pub idle_timeout: Option<Duration>,
}

impl Default for ServeOptions {
    fn default() -> Self {
        Self { slave_id: 0, idle_timeout: Some(Duration::from_secs(60)) }
    }
}

/// What a [`serve`] loop did.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct ServeReport {
    /// Steps taken.
    pub steps: u64,
    /// Frames refused as malformed (each answered with an `Error` frame).
    pub malformed: u64,
    /// Requests that failed otherwise (each answered with an `Error` frame).
    pub failed: u64,
}

/// Why a [`serve`] loop stopped before a `Close`.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ServeError {
    /// No request within the idle timeout.
    #[error("slave `{slave}`: no request within {waited_s} s; stopping")]
    Idle {
        /// The slave.
        slave: String,
        /// The time waited, s.
        waited_s: f64,
    },
    /// The transport failed.
    #[error("slave `{slave}`: {source}")]
    Transport {
        /// The slave.
        slave: String,
        /// What failed.
        source: TransportError,
    },
}

/// Serves `slave` over `transport` until a `Close` request (or the idle timeout): answers each
/// request, and each malformed frame or failed request with an `Error` frame naming the cause.
pub fn serve<S: Slave + ?Sized, T: Transport>(
    slave: &mut S,
    transport: &mut T,
    opts: &ServeOptions,
) -> Result<ServeReport, ServeError> {
    let mut report = ServeReport::default();
    let mut buf = Vec::with_capacity(1024);
    let mut out = Vec::with_capacity(1024);
    let mut values = Vec::new();
    let mut outputs = vec![0.0; slave.outputs().len()];
    let wait = opts.idle_timeout.unwrap_or(Duration::from_secs(3600));
    let name = slave.name().to_owned();
    let tx_err = |source| ServeError::Transport { slave: name.clone(), source };
    loop {
        match transport.recv(&mut buf, wait) {
            Ok(()) => {}
            Err(TransportError::Timeout { waited_s, .. }) if opts.idle_timeout.is_some() => {
                return Err(ServeError::Idle { slave: name.clone(), waited_s });
            }
            Err(TransportError::Timeout { .. }) => continue,
            Err(e) => return Err(tx_err(e)),
        }
        let reply = |kind: Kind, sequence: u32, time_s: f64, payload: Payload<'_>, out: &mut Vec<u8>| {
            let h = Header { kind, sequence, slave_id: opts.slave_id, time_s, step_s: 0.0 };
            // Payloads here are the slave's outputs or short messages: always within a frame.
            frame::encode(&h, payload, out).is_ok()
        };
        let d = match frame::decode(&buf, &mut values) {
            Ok(d) => d,
            Err(e) => {
                report.malformed += 1;
                // The sequence number of a frame that did not decode, if its header is there.
                let seq = buf.get(8..12).map_or(0, |b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]));
                if reply(Kind::Error, seq, 0.0, Payload::Text(&format!("malformed frame: {e}")), &mut out) {
                    transport.send(&out).map_err(tx_err)?;
                }
                continue;
            }
        };
        let h = d.header;
        let fail = |msg: String, out: &mut Vec<u8>| {
            reply(Kind::Error, h.sequence, h.time_s, Payload::Text(&msg), out)
        };
        let sent = match h.kind {
            Kind::Describe => {
                reply(Kind::Description, h.sequence, 0.0, Payload::Text(&description(slave)), &mut out)
            }
            _ if h.slave_id != opts.slave_id => {
                report.failed += 1;
                fail(
                    format!(
                        "frame for slave id {}, this is slave `{name}`, id {}",
                        h.slave_id, opts.slave_id
                    ),
                    &mut out,
                )
            }
            Kind::Read => {
                outputs.iter_mut().enumerate().for_each(|(i, o)| *o = slave.output(i));
                reply(Kind::Outputs, h.sequence, h.time_s, Payload::Values(&outputs), &mut out)
            }
            Kind::Step if values.len() != slave.inputs().len() => {
                report.failed += 1;
                fail(
                    format!("step with {} inputs, slave `{name}` has {}", values.len(), slave.inputs().len()),
                    &mut out,
                )
            }
            Kind::Step if !(h.step_s > 0.0 && h.step_s.is_finite() && h.time_s.is_finite()) => {
                report.failed += 1;
                fail(
                    format!(
                        "step from t = {} s by {} s: both must be finite, the step > 0",
                        h.time_s, h.step_s
                    ),
                    &mut out,
                )
            }
            Kind::Step => {
                values.iter().enumerate().for_each(|(i, v)| slave.set_input(i, *v));
                match slave.do_step(h.time_s, h.step_s) {
                    Ok(()) => {
                        report.steps += 1;
                        outputs.iter_mut().enumerate().for_each(|(i, o)| *o = slave.output(i));
                        reply(
                            Kind::Outputs,
                            h.sequence,
                            h.time_s + h.step_s,
                            Payload::Values(&outputs),
                            &mut out,
                        )
                    }
                    Err(e) => {
                        report.failed += 1;
                        fail(e.to_string(), &mut out)
                    }
                }
            }
            Kind::Close => {
                if reply(Kind::Closed, h.sequence, 0.0, Payload::Values(&[]), &mut out) {
                    transport.send(&out).map_err(tx_err)?;
                }
                return Ok(report);
            }
            Kind::Description | Kind::Outputs | Kind::Error | Kind::Closed => {
                report.failed += 1;
                fail(format!("a {:?} frame is a reply; a slave takes requests", h.kind), &mut out)
            }
        };
        if sent {
            transport.send(&out).map_err(tx_err)?;
        }
    }
}
