//! The co-simulation master (004 §3, Fig. 5): slaves stepped together at a fixed master step `H`,
//! exchanging their connected signals at every `t_k = t_0 + k·H`.
//!
//! One exchange, Jacobi (parallel) scheme — every slave steps over `[t_k, t_k + H]` on the values
//! exchanged at `t_k`, so the slaves could run at once and a remote slave costs one round trip per
//! micro-step:
//! 1. every connected output is read: `y_k` (and logged: one row per exchange);
//! 2. each slave takes `n` micro-steps of `h = H/n` (its [`SlaveOptions::micro_steps`]); before
//!    micro-step `m` each input is reconstructed from the exchanged values
//!    ([`Reconstruction`]): zero-order hold `u = y_k`, or linear extrapolation from the last two
//!    exchanges evaluated at the micro-step's midpoint, `u = y_k + (y_k − y_{k−1})·(m + ½)·h/H`
//!    (at `k = 0`, with no history, a hold).
//!
//! A loop through the slaves (driver → vehicle → driver) therefore sees one exchange step of
//! delay: the price of stepping the slaves in parallel.
//!
//! Connections are made by name, `slave.output → slave.input`, and checked when the master is
//! built: unknown slaves or signals, unit mismatches, an input fed twice and an input fed by
//! nothing are errors naming the signals. An input may be fixed to a constant instead.
//!
//! Two clocks ([`Clock`]): offline, as fast as possible (deterministic: the same slaves give the
//! same log bit for bit), and wall-clock (`schedule.rs`): exchange `k` is released at an absolute
//! deadline, waited for by a sleep and then a spin; an exchange that ends after the next release
//! is an overrun, handled by the [`OverrunPolicy`] and counted. Simulated time never jumps under
//! any policy, so the values are the offline values; the policies differ in how the schedule
//! recovers.

use super::jitter::{Histogram, TimingStats};
use super::log::{ExchangeLog, LogColumn};
use super::realtime::{self, RealTimeRequest, RealTimeStatus};
use super::slave::{Slave, SlaveError};
use crate::output::WriteError;
use crate::params::{self, ParamError};

/// How an input is rebuilt between two exchanges from the exchanged values.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum Reconstruction {
    /// Held at the last exchanged value (zero-order hold).
    #[default]
    ZeroOrderHold,
    /// Extrapolated along the line through the last two exchanged values, at each micro-step's
    /// midpoint.
    LinearExtrapolation,
}

/// How the master steps one slave.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SlaveOptions {
    /// Micro-steps per exchange, at least 1: the slave's step is `H / micro_steps`.
    pub micro_steps: u32,
    /// How its inputs are rebuilt between exchanges.
    pub reconstruction: Reconstruction,
}

impl Default for SlaveOptions {
    fn default() -> Self {
        Self { micro_steps: 1, reconstruction: Reconstruction::ZeroOrderHold }
    }
}

/// What the master does when an exchange ends after the next one's release time.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum OverrunPolicy {
    /// Drop the releases that passed: the next exchange waits for the next release on the
    /// original grid `t_0 + j·H` (the schedule stays aligned; counted in `skipped_releases`).
    #[default]
    Skip,
    /// Start the next exchange at once and shift every later release by the lateness (the
    /// schedule slips; the total in `extended_s`).
    Extend,
    /// Stop the run with [`MasterError::Overrun`].
    Abort,
}

impl OverrunPolicy {
    /// The policy's name as the CLI and reports spell it.
    pub fn name(self) -> &'static str {
        match self {
            Self::Skip => "skip",
            Self::Extend => "extend",
            Self::Abort => "abort",
        }
    }
}

/// Options of a wall-clock run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WallClockOptions {
    /// What an overrun does.
    pub overrun: OverrunPolicy,
    /// How long before a release the master stops sleeping and spins, s (a sleep wakes late by
    /// the scheduler's latency; the spin takes the rest).
    pub spin_s: f64,
    /// `SCHED_FIFO` and CPU pinning, when permitted.
    pub realtime: RealTimeRequest,
}

impl Default for WallClockOptions {
    fn default() -> Self {
        Self { overrun: OverrunPolicy::Skip, spin_s: 200e-6, realtime: RealTimeRequest::default() }
    }
}

/// Offline or wall-clock.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub enum Clock {
    /// As fast as possible, deterministic.
    #[default]
    Offline,
    /// Each exchange released at its absolute deadline.
    WallClock(WallClockOptions),
}

/// The master's options.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MasterOptions {
    /// The master (exchange) step `H`, s.
    pub step_s: f64,
    /// The start time `t_0`, s.
    pub start_s: f64,
}

impl MasterOptions {
    /// Validated options: `step_s` in [1 µs, 10 s].
    pub fn new(step_s: f64, start_s: f64) -> Result<Self, ParamError> {
        Ok(Self {
            step_s: params::within("master_step_s", step_s, 1e-6, 10.0)?,
            start_s: params::within("start_s", start_s, -1e9, 1e9)?,
        })
    }
}

/// Why a master could not be built or could not finish its run.
#[derive(Debug, thiserror::Error)]
pub enum MasterError {
    /// A bad option.
    #[error(transparent)]
    Param(#[from] ParamError),
    /// Two slaves of one name.
    #[error("two slaves are named `{0}`: names must be unique")]
    DuplicateSlave(String),
    /// A signal reference that is not `slave.signal`.
    #[error("`{0}` is not a signal reference: write `slave.signal`")]
    BadReference(String),
    /// No slave of that name.
    #[error("`{reference}`: no slave `{slave}` (slaves: {known})")]
    UnknownSlave {
        /// The reference as given.
        reference: String,
        /// The slave's name in it.
        slave: String,
        /// The slaves there are.
        known: String,
    },
    /// The slave has no such signal.
    #[error("`{reference}`: slave `{slave}` has no {direction} `{signal}` ({direction}s: {known})")]
    UnknownSignal {
        /// The reference as given.
        reference: String,
        /// The slave.
        slave: String,
        /// `input` or `output`.
        direction: &'static str,
        /// The signal asked for.
        signal: String,
        /// The signals there are.
        known: String,
    },
    /// A connection between signals of different units.
    #[error("`{from}` [{from_unit}] → `{to}` [{to_unit}]: the units differ")]
    UnitMismatch {
        /// The output.
        from: String,
        /// Its unit.
        from_unit: String,
        /// The input.
        to: String,
        /// Its unit.
        to_unit: String,
    },
    /// An input given two sources.
    #[error("input `{0}` is fed twice: an input takes one connection or one constant")]
    InputFedTwice(String),
    /// Inputs fed by nothing.
    #[error("inputs fed by nothing: {0} (connect each to an output, or fix it to a constant)")]
    Unconnected(String),
    /// A slave failed.
    #[error(transparent)]
    Slave(#[from] SlaveError),
    /// An overrun under [`OverrunPolicy::Abort`].
    #[error(
        "overrun at exchange {exchange} (t = {time_s} s): it ended {late_s:.6} s after the next release (master step {step_s} s); policy abort"
    )]
    Overrun {
        /// The exchange's index.
        exchange: u64,
        /// Its simulated time, s.
        time_s: f64,
        /// How late it ended, s.
        late_s: f64,
        /// The master step, s.
        step_s: f64,
    },
    /// The log could not be written.
    #[error("the exchange log: {0}")]
    Log(#[from] WriteError),
}

/// Where a slave's input comes from.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Source {
    /// Exchanged signal `k` (an index into the master's values).
    Exchanged(usize),
    /// A constant.
    Constant(f64),
}

struct Entry<'a> {
    slave: Box<dyn Slave + 'a>,
    opts: SlaveOptions,
    /// One per input.
    sources: Vec<Source>,
}

/// Builds a [`Master`]: slaves, connections, constants; every check at [`Self::build`].
pub struct MasterBuilder<'a> {
    entries: Vec<(Box<dyn Slave + 'a>, SlaveOptions)>,
    links: Vec<(String, String)>,
    constants: Vec<(String, f64)>,
}

impl Default for MasterBuilder<'_> {
    fn default() -> Self {
        Self::new()
    }
}

impl std::fmt::Debug for MasterBuilder<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let names: Vec<&str> = self.entries.iter().map(|(s, _)| s.name()).collect();
        write!(f, "MasterBuilder({names:?}, {} links)", self.links.len())
    }
}

impl<'a> MasterBuilder<'a> {
    /// No slaves yet.
    pub fn new() -> Self {
        Self { entries: Vec::new(), links: Vec::new(), constants: Vec::new() }
    }

    /// Adds a slave (owned, or borrowed as `&mut S`: the caller keeps it and reads it after the
    /// run) with its options.
    pub fn slave(mut self, slave: impl Slave + 'a, opts: SlaveOptions) -> Self {
        self.entries.push((Box::new(slave), opts));
        self
    }

    /// Connects output `from` (`slave.signal`) to input `to` (`slave.signal`).
    pub fn connect(mut self, from: &str, to: &str) -> Self {
        self.links.push((from.to_owned(), to.to_owned()));
        self
    }

    /// Connects every `(from, to)` pair of `links`, as [`Self::connect`] does each.
    pub fn connect_all<'l>(self, links: impl IntoIterator<Item = &'l (&'l str, &'l str)>) -> Self {
        links.into_iter().fold(self, |b, (from, to)| b.connect(from, to))
    }

    /// Fixes input `to` (`slave.signal`) at `value` for the whole run.
    pub fn constant(mut self, to: &str, value: f64) -> Self {
        self.constants.push((to.to_owned(), value));
        self
    }

    /// The master, every connection checked.
    pub fn build(self, opts: MasterOptions) -> Result<Master<'a>, MasterError> {
        let opts = MasterOptions::new(opts.step_s, opts.start_s)?;
        let names: Vec<String> = self.entries.iter().map(|(s, _)| s.name().to_owned()).collect();
        for (i, n) in names.iter().enumerate() {
            if names[..i].contains(n) {
                return Err(MasterError::DuplicateSlave(n.clone()));
            }
        }
        for (i, (_, o)) in self.entries.iter().enumerate() {
            if o.micro_steps == 0 {
                return Err(
                    ParamError::invalid(format!("{}.micro_steps", names[i]), "must be at least 1").into()
                );
            }
        }
        let known = names.join(", ");
        let find = |reference: &str, output: bool| -> Result<(usize, usize), MasterError> {
            let (slave, signal) =
                reference.split_once('.').ok_or_else(|| MasterError::BadReference(reference.to_owned()))?;
            let s = names.iter().position(|n| n == slave).ok_or_else(|| MasterError::UnknownSlave {
                reference: reference.to_owned(),
                slave: slave.to_owned(),
                known: known.clone(),
            })?;
            let sl = &self.entries[s].0;
            let list = if output { sl.outputs() } else { sl.inputs() };
            let i = list.iter().position(|x| x.name == signal).ok_or_else(|| MasterError::UnknownSignal {
                reference: reference.to_owned(),
                slave: slave.to_owned(),
                direction: if output { "output" } else { "input" },
                signal: signal.to_owned(),
                known: list.iter().map(|x| x.name.as_str()).collect::<Vec<_>>().join(", "),
            })?;
            Ok((s, i))
        };
        let mut sources: Vec<Vec<Option<Source>>> =
            self.entries.iter().map(|(s, _)| vec![None; s.inputs().len()]).collect();
        let mut exchanged: Vec<(usize, usize)> = Vec::new();
        let mut columns = vec![LogColumn { name: "time_s".into(), unit: "s".into() }];
        for (from, to) in &self.links {
            let (fs, fo) = find(from, true)?;
            let (ts, ti) = find(to, false)?;
            let out = &self.entries[fs].0.outputs()[fo];
            let inp = &self.entries[ts].0.inputs()[ti];
            if out.unit != inp.unit {
                return Err(MasterError::UnitMismatch {
                    from: from.clone(),
                    from_unit: out.unit.clone(),
                    to: to.clone(),
                    to_unit: inp.unit.clone(),
                });
            }
            let k = match exchanged.iter().position(|&e| e == (fs, fo)) {
                Some(k) => k,
                None => {
                    exchanged.push((fs, fo));
                    columns.push(LogColumn {
                        name: format!("{}.{}", names[fs], out.name),
                        unit: out.unit.clone(),
                    });
                    exchanged.len() - 1
                }
            };
            if sources[ts][ti].replace(Source::Exchanged(k)).is_some() {
                return Err(MasterError::InputFedTwice(to.clone()));
            }
        }
        for (to, v) in &self.constants {
            let (ts, ti) = find(to, false)?;
            params::within(to, *v, f64::MIN, f64::MAX)?;
            if sources[ts][ti].replace(Source::Constant(*v)).is_some() {
                return Err(MasterError::InputFedTwice(to.clone()));
            }
        }
        let mut open = Vec::new();
        for (s, list) in sources.iter().enumerate() {
            for (i, src) in list.iter().enumerate() {
                if src.is_none() {
                    open.push(format!("{}.{}", names[s], self.entries[s].0.inputs()[i].name));
                }
            }
        }
        if !open.is_empty() {
            return Err(MasterError::Unconnected(open.join(", ")));
        }
        let entries = self
            .entries
            .into_iter()
            .zip(sources)
            .map(|((slave, opts), src)| Entry { slave, opts, sources: src.into_iter().flatten().collect() })
            .collect();
        let n = exchanged.len();
        Ok(Master {
            entries,
            exchanged,
            columns,
            values: vec![0.0; n],
            previous: vec![0.0; n],
            opts,
            exchange: 0,
        })
    }
}

/// Counters of the overrun policy.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct OverrunStats {
    /// The policy in force.
    pub policy: OverrunPolicy,
    /// Exchanges that ended after the next release.
    pub overruns: u64,
    /// Releases dropped ([`OverrunPolicy::Skip`]).
    pub skipped_releases: u64,
    /// Total shift of the schedule, s ([`OverrunPolicy::Extend`]).
    pub extended_s: f64,
    /// The worst lateness, s.
    pub max_late_s: f64,
}

/// What a run reports.
#[derive(Debug, Clone, PartialEq)]
pub struct RunReport {
    /// Exchanges taken (each followed by a step of every slave).
    pub exchanges: u64,
    /// The master step, s.
    pub step_s: f64,
    /// Simulated time at the end, s.
    pub end_time_s: f64,
    /// `true` for a wall-clock run.
    pub wall_clock: bool,
    /// Overrun counters (all zero offline).
    pub overrun: OverrunStats,
    /// How late each exchange started behind its release, s (wall-clock only).
    pub jitter: Option<TimingStats>,
    /// The jitter histogram in 10 µs bins from 0, the overflow last (wall-clock only).
    pub jitter_histogram_10us: Vec<u64>,
    /// How long each exchange (all slaves' steps) took, s.
    pub exchange_time: TimingStats,
    /// Wall time of the whole run, s.
    pub wall_s: f64,
    /// What the scheduler granted.
    pub realtime: RealTimeStatus,
    /// Things the caller should know (refused `SCHED_FIFO`, …), in words.
    pub warnings: Vec<String>,
}

/// Slaves joined by checked connections, stepped at a fixed master step.
pub struct Master<'a> {
    entries: Vec<Entry<'a>>,
    /// `(slave, output)` of each exchanged signal.
    exchanged: Vec<(usize, usize)>,
    columns: Vec<LogColumn>,
    values: Vec<f64>,
    previous: Vec<f64>,
    opts: MasterOptions,
    exchange: u64,
}

impl std::fmt::Debug for Master<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let names: Vec<&str> = self.entries.iter().map(|e| e.slave.name()).collect();
        write!(f, "Master({names:?}, H = {} s, exchange {})", self.opts.step_s, self.exchange)
    }
}

impl<'a> Master<'a> {
    /// The log's columns: `time_s`, then each exchanged signal as `slave.signal`.
    pub fn columns(&self) -> &[LogColumn] {
        &self.columns
    }

    /// The simulated time of the next exchange, s.
    pub fn time_s(&self) -> f64 {
        self.opts.start_s + self.exchange as f64 * self.opts.step_s
    }

    /// The last exchanged value of `slave.signal` (an output that is connected).
    pub fn exchanged(&self, reference: &str) -> Option<f64> {
        let k = self.columns[1..].iter().position(|c| c.name == reference)?;
        Some(self.values[k])
    }

    /// The slave called `name`.
    pub fn slave(&self, name: &str) -> Option<&(dyn Slave + 'a)> {
        self.entries.iter().find(|e| e.slave.name() == name).map(|e| &*e.slave)
    }

    /// Reads every exchanged output (step 1 of an exchange).
    fn sample(&mut self) {
        let first = self.exchange == 0;
        for (k, &(s, o)) in self.exchanged.iter().enumerate() {
            let v = self.entries[s].slave.output(o);
            self.previous[k] = if first { v } else { self.values[k] };
            self.values[k] = v;
        }
    }

    /// Steps every slave over `[t_k, t_k + H]` on the sampled values (step 2).
    fn step_slaves(&mut self) -> Result<(), SlaveError> {
        let h_master = self.opts.step_s;
        let t = self.time_s();
        for e in &mut self.entries {
            let n = e.opts.micro_steps;
            let h = h_master / f64::from(n);
            for m in 0..n {
                let tm = t + f64::from(m) * h;
                let frac = (f64::from(m) + 0.5) / f64::from(n);
                for (i, src) in e.sources.iter().enumerate() {
                    let v = match *src {
                        Source::Constant(c) => c,
                        Source::Exchanged(k) => match e.opts.reconstruction {
                            Reconstruction::ZeroOrderHold => self.values[k],
                            Reconstruction::LinearExtrapolation => {
                                self.values[k] + (self.values[k] - self.previous[k]) * frac
                            }
                        },
                    };
                    e.slave.set_input(i, v);
                }
                e.slave.do_step(tm, h)?;
            }
        }
        Ok(())
    }

    /// Runs exchanges until `end_s` (the last exchange's step ends there, within half a master
    /// step), logging every exchange and the final values at `end_s`.
    pub fn run(
        &mut self,
        end_s: f64,
        clock: &Clock,
        log: &mut dyn ExchangeLog,
    ) -> Result<RunReport, MasterError> {
        params::within("end_s", end_s, -1e12, 1e12)?;
        let steps = ((end_s - self.time_s()) / self.opts.step_s).round().max(0.0) as u64;
        log.begin(&self.columns)?;
        let started = std::time::Instant::now();
        let mut exec = Histogram::default();
        let mut report = RunReport {
            exchanges: 0,
            step_s: self.opts.step_s,
            end_time_s: self.time_s(),
            wall_clock: matches!(clock, Clock::WallClock(_)),
            overrun: OverrunStats::default(),
            jitter: None,
            jitter_histogram_10us: Vec::new(),
            exchange_time: TimingStats::default(),
            wall_s: 0.0,
            realtime: RealTimeStatus::default(),
            warnings: Vec::new(),
        };
        match clock {
            Clock::Offline => {
                for _ in 0..steps {
                    let t0 = std::time::Instant::now();
                    self.exchange_once(log)?;
                    exec.record(t0.elapsed().as_secs_f64());
                }
            }
            Clock::WallClock(w) => {
                report.realtime = realtime::apply(&w.realtime);
                report.warnings.extend(report.realtime.warnings.iter().cloned());
                report.overrun.policy = w.overrun;
                let mut jitter = Histogram::default();
                let out = super::schedule::run_wall_clock(
                    self,
                    steps,
                    w,
                    log,
                    &mut jitter,
                    &mut exec,
                    &mut report.overrun,
                );
                realtime::restore(&report.realtime);
                out?;
                report.jitter = Some(jitter.stats());
                report.jitter_histogram_10us = jitter.coarse(10e-6);
            }
        }
        // The values at the end.
        let last: Vec<f64> = self.exchanged.iter().map(|&(s, o)| self.entries[s].slave.output(o)).collect();
        log.record(self.time_s(), &last)?;
        log.finish()?;
        report.exchanges = steps;
        report.end_time_s = self.time_s();
        report.exchange_time = exec.stats();
        report.wall_s = started.elapsed().as_secs_f64();
        Ok(report)
    }

    /// One exchange: sample, log, step every slave.
    pub(super) fn exchange_once(&mut self, log: &mut dyn ExchangeLog) -> Result<(), MasterError> {
        self.sample();
        log.record(self.time_s(), &self.values)?;
        self.step_slaves()?;
        self.exchange += 1;
        Ok(())
    }

    /// The exchange index of the next exchange.
    pub fn exchange_index(&self) -> u64 {
        self.exchange
    }

    /// The master step, s.
    pub fn step_s(&self) -> f64 {
        self.opts.step_s
    }
}
