//! The open plant: a dynamic model assembled from parts joined by ports, stepped from outside by
//! named inputs, read by named outputs (ADR 0006).
//!
//! ```text
//!   named inputs ─► drives' controllers (current loops, FOC, speed loop) ─► held commands
//!                        │                                                      │
//!   parts:  Store ══ DC bus ══ Drive ── node (vehicle | shaft | speed source) ── coupling ── node
//!           each part: its states (offsets given at assembly), derivatives, energy channels
//!                        │
//!   step(h): control → RK4 over h with the commands held → outputs by name; ledger = Σ parts
//! ```
//!
//! A [`Plant`] is a plain value: build it ([`PlantBuilder`]), [`Plant::set_input`], [`Plant::step`]
//! by a fixed `h`, read [`Plant::output`], clone it mid-run, send it to another thread. Errors
//! come back as values ([`PlantError`]). The vehicle on the road ([`crate::sim::Dynamic`]) is a
//! plant of a store, a drive and a vehicle node with the driver and VCU connected to its inputs;
//! a machine on a test bench ([`crate::bench`]) is a plant of a drive on a shaft.
//!
//! ```
//! use tractive::{sim::vehicle_plant, vehicle::Vehicle};
//! // The i3's battery, motor and body, without driver or VCU: the torque reference is an input.
//! let mut p = vehicle_plant(&Vehicle::load("bmw-i3").unwrap(), None).unwrap();
//! p.set_input("motor.torque_ref_nm", 120.0).unwrap();
//! for _ in 0..1000 {
//!     p.step(0.01).unwrap();
//! }
//! let v = p.output("vehicle.speed_mps").unwrap();
//! assert!(v > 10.0 && v < 30.0, "{v} m/s after 10 s at 120 N·m");
//! assert!(p.output("battery.current_a").unwrap() > 0.0);
//! assert!(p.audit().residual_fraction < 1e-6);
//! ```
//!
//! Controllers inside a drive run every step (its current loops) or at their own period (its
//! reference updates, 1 kHz); controllers outside the plant — driver, VCU, a co-simulation master —
//! set inputs between steps, and the plant holds them (zero-order hold).

pub mod energy;
pub mod eval;
pub mod exponential;
pub mod parts;
mod signals;
mod state;

use thiserror::Error;

pub use energy::{Channel, LedgerEntry, PlantAudit, Role};
pub use eval::{BusEval, ContactEval, Eval, Held, Schedule, ShaftEval, State, VehicleEval};
pub use parts::{
    BusPart, ContactPart, CouplingPart, DriveMode, DrivePart, MAX_CONTACTS, MAX_COUPLINGS, MAX_DRIVES,
    MAX_NODES, NodeId, NodeKind, NodePart, PlantBuilder, STATE_CAPACITY, Store, VehicleBody,
};
pub use signals::{OutputSignal, RowMark};
pub use state::PLANT_STATE_KIND;

use crate::battery::dynamic::StoreState;
use crate::battery::{BatteryLimit, PackState};
use crate::drive::{Drive, DriveRequest};
use crate::params::ParamError;
use crate::sim::integrate::{AdaptiveOptions, Dopri5, IntegrateError, Integrator, Rodas4};

/// Why a plant could not be built or stepped.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum PlantError {
    /// The parts do not fit together.
    #[error("plant assembly: {0}")]
    Assembly(String),
    /// A parameter or initial condition is out of range.
    #[error(transparent)]
    Param(#[from] ParamError),
    /// No input of that name.
    #[error("no input `{name}`; the inputs are: {available}")]
    UnknownInput {
        /// The name asked for.
        name: String,
        /// The plant's inputs.
        available: String,
    },
    /// No output of that name.
    #[error("no output `{name}`; the outputs are: {available}")]
    UnknownOutput {
        /// The name asked for.
        name: String,
        /// The plant's outputs.
        available: String,
    },
    /// An input value that is not a finite number.
    #[error("input `{name}` = {value}: must be a finite number")]
    NonFiniteInput {
        /// The input.
        name: String,
        /// The value given.
        value: f64,
    },
    /// A step that is not finite and positive.
    #[error("step h = {h_s} s: must be finite and > 0")]
    BadStep {
        /// The step given, s.
        h_s: f64,
    },
    /// The adaptive solver stopped inside a step.
    #[error("at t = {time_s} s the solver stopped: {error}")]
    Solver {
        /// The step's start, s.
        time_s: f64,
        /// Why.
        error: IntegrateError,
    },
    /// The state left the numbers (a step far too long for the windings, an unstable set-up).
    #[error(
        "at t = {time_s} s the state of `{part}` is not finite: the step is too long for this plant or the set-up is unstable"
    )]
    NonFiniteState {
        /// The step's end, s.
        time_s: f64,
        /// The part whose state went bad.
        part: String,
    },
}

/// How the plant is integrated over each step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Solver {
    /// One classical RK4 step per step: deterministic, fixed cost (real time, FMU).
    Rk4,
    /// Dormand–Prince 5(4) with error control inside each step (accuracy runs).
    Dopri5 {
        /// Relative tolerance.
        rtol: f64,
    },
    /// RODAS4 (stiff, L-stable Rosenbrock) with error control inside each step.
    Rodas4 {
        /// Relative tolerance.
        rtol: f64,
    },
    /// The exponential midpoint rule, one step per step: the windings' R-L decay (with the bus
    /// seen through the choppers) integrated exactly, everything else by the explicit midpoint
    /// rule; two right-hand sides per step against RK4's four, and no step limit from the
    /// windings' time constants ([`exponential`]).
    ExpMidpoint,
}

impl Solver {
    /// The solver's name in vehicle files and on the command line (`rk4`, `dopri5`, `rodas4`,
    /// `exp-midpoint`).
    pub fn name(&self) -> &'static str {
        match self {
            Solver::Rk4 => "rk4",
            Solver::Dopri5 { .. } => "dopri5",
            Solver::Rodas4 { .. } => "rodas4",
            Solver::ExpMidpoint => "exp-midpoint",
        }
    }
}

/// The fixed-step method a plant without an adaptive solver takes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
enum FixedMethod {
    #[default]
    Rk4,
    ExpMidpoint,
}

/// A pack's state and its Thevenin source `(a, b)` (V, Ω), sampled at a step's start.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct StoreSample {
    /// The pack's state.
    pub pack: PackState,
    /// `(a, b)`.
    pub thevenin_v_ohm: (f64, f64),
}

/// The assembled parts, with their state and channel offsets.
#[derive(Debug, Clone)]
pub struct Parts {
    /// The DC bus, if any.
    pub bus: Option<BusPart>,
    /// The drives.
    pub drives: Vec<DrivePart>,
    /// The mechanical nodes.
    pub nodes: Vec<NodePart>,
    /// The compliant couplings.
    pub couplings: Vec<CouplingPart>,
    /// The wheel-on-roller contacts.
    pub contacts: Vec<ContactPart>,
    /// How the right-hand side walks the parts.
    pub(crate) schedule: eval::Schedule,
    /// Physical states (the integrator's inner stages form only these).
    pub(crate) n_physical: usize,
    /// Slots in use: physical states and energy channels.
    pub(crate) n: usize,
    /// Where the vehicle's speed lives (it never goes negative).
    pub(crate) no_reverse: Option<usize>,
}

/// The schedule for an assembled plant: the straight line for one node with at most one drive and
/// no coupling — with constant offsets when they are the vehicle-on-road layout — else the
/// general walk.
fn schedule(b: &PlantBuilder, n_physical: usize, n_total: usize) -> eval::Schedule {
    use eval::{At, Schedule, SingleLayout};
    if !(b.nodes.len() == 1 && b.drives.len() <= 1 && b.couplings.is_empty() && b.contacts.is_empty()) {
        return Schedule::General;
    }
    let at = |state, energy| At { state, energy };
    let l = SingleLayout {
        node: at(b.nodes[0].offset, b.nodes[0].energy),
        drive: b.drives.first().map_or(At::default(), |d| at(d.offset, d.energy)),
        bus: b.bus.as_ref().map_or(At::default(), |s| at(s.offset, s.energy)),
        on_bus: b.drives.first().is_some_and(|d| d.on_bus),
        physical: n_physical,
        total: n_total,
    };
    let vehicle_on_bus = matches!(b.nodes[0].kind, NodeKind::Vehicle(_))
        && b.drives.len() == 1
        && b.drives[0].on_bus
        && b.bus.as_ref().is_some_and(|s| !matches!(s.store, Store::Ideal { .. }));
    if vehicle_on_bus && l == eval::VEHICLE_LAYOUT { Schedule::Vehicle } else { Schedule::Single(l) }
}

impl Parts {
    /// Keeps states in their domain after a step (a vehicle never rolls backwards).
    #[inline]
    pub(crate) fn clamp_states(&self, x: &mut [f64]) {
        if let Some(o) = self.no_reverse
            && x[o] < 0.0
        {
            x[o] = 0.0;
        }
    }
}

/// An adaptive solver held by a plant (allocated once).
#[derive(Debug, Clone, PartialEq)]
enum Adaptive {
    Dopri5(Dopri5),
    Rodas4(Rodas4),
}

/// A dynamic plant: parts, their state, the named inputs and the integrator. `Clone + Send`.
#[derive(Debug, Clone)]
pub struct Plant {
    parts: Parts,
    x: State,
    inputs: Vec<f64>,
    signals: signals::Signals,
    held: Held,
    time_s: f64,
    /// The bus voltage the controllers last measured (the first stage of the last step), V.
    bus_voltage_v: f64,
    stages: [State; 5],
    start: Eval,
    /// The inner stages' values (not read; kept to avoid zeroing one each step).
    scratch: Eval,
    adaptive: Option<Adaptive>,
    /// The fixed-step method, when `adaptive` is `None`.
    fixed: FixedMethod,
    initial_stored_j: f64,
}

/// Initial conditions of a plant.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Initial {
    /// SOC of the store (default: its file's initial SOC).
    pub soc: Option<f64>,
}

impl PlantBuilder {
    /// Assigns every part its states, channels and inputs, and sets the initial state.
    pub fn build(mut self, initial: &Initial) -> Result<Plant, PlantError> {
        if self.nodes.is_empty() {
            return Err(PlantError::Assembly("a plant needs at least one mechanical node".into()));
        }
        // States: nodes, drives, bus, couplings; then the energy channels.
        let n = std::cell::Cell::new(0usize);
        let take = |k: usize| {
            let o = n.get();
            n.set(o + k);
            o
        };
        for node in &mut self.nodes {
            node.offset = take(usize::from(!matches!(node.kind, NodeKind::SpeedSource)));
        }
        for d in &mut self.drives {
            d.offset = take(2);
        }
        if let Some(b) = &mut self.bus {
            // SOC and two RC voltages; an ideal source has no state.
            b.offset = take(if matches!(b.store, Store::Ideal { .. }) { 0 } else { 3 });
        }
        for c in &mut self.couplings {
            c.offset = take(1);
        }
        let n_physical = n.get();
        let mut ledger = Vec::new();
        let mut channels = |part: &str, list: &[Channel], base: &mut usize| {
            *base = take(list.len());
            for (i, c) in list.iter().enumerate() {
                ledger.push((part.to_string(), *c, *base + i));
            }
        };
        use Channel::*;
        if let Some(b) = &mut self.bus {
            let list = [
                StoreInternal,
                StoreInternalDischarge,
                StoreLoss,
                StoreStored,
                StoreDischarge,
                StoreRegen,
                Auxiliary,
            ];
            channels(&b.name, &list, &mut b.energy);
        }
        for d in &mut self.drives {
            let first = if d.on_bus { ConverterLoss } else { TerminalInput };
            let list = [first, MotorLoss, MotorRegen, GearLoss];
            let n = if d.transmission.is_some() { 4 } else { 3 };
            channels(&d.name, &list[..n], &mut d.energy);
        }
        for node in &mut self.nodes {
            let list: &[Channel] = match node.kind {
                NodeKind::Vehicle(_) => {
                    &[DrivelineLoss, FrictionBrake, Rolling, Aero, Grade, WheelPositive, WheelBraking]
                }
                NodeKind::Shaft { .. } => &[ShaftFriction, LoadWork],
                NodeKind::SpeedSource => &[SourceWork],
            };
            channels(&node.name, list, &mut node.energy);
        }
        for c in &mut self.couplings {
            channels(&c.name, &[CouplingLoss], &mut c.energy);
        }
        for c in &mut self.contacts {
            channels(&c.name, &[ContactRolling, SlipLoss], &mut c.energy);
        }
        let n_total = n.get();
        if n_total > STATE_CAPACITY {
            return Err(PlantError::Assembly(format!(
                "the parts need {n_total} states and energy channels; a plant holds at most {STATE_CAPACITY}"
            )));
        }

        let signals = signals::Signals::assign(&mut self, ledger)?;
        let parts = Parts {
            schedule: schedule(&self, n_physical, n_total),
            n_physical,
            n: n_total,
            no_reverse: self.nodes.iter().find(|n| matches!(n.kind, NodeKind::Vehicle(_))).map(|n| n.offset),
            bus: self.bus,
            drives: self.drives,
            nodes: self.nodes,
            couplings: self.couplings,
            contacts: self.contacts,
        };

        let mut x = [0.0; STATE_CAPACITY];
        let mut bus_voltage_v = 0.0;
        if let Some(b) = &parts.bus {
            match &b.store {
                Store::Pack(p) => {
                    let s = p.initial_state(initial.soc)?;
                    x[b.offset] = s.soc;
                    bus_voltage_v = p.open_circuit_voltage_v(&s);
                }
                Store::Dynamic(st) => {
                    let s = st.initial_state(initial.soc)?;
                    s.write(&mut x[b.offset..b.offset + 3]);
                    bus_voltage_v = st.open_circuit_voltage_v(&s);
                }
                Store::Ideal { voltage_v, .. } => bus_voltage_v = *voltage_v,
            }
        }
        for d in &parts.drives {
            let x0 = d.drive.initial_state();
            x[d.offset] = x0[0];
            x[d.offset + 1] = x0[1];
        }
        let inputs = signals.defaults();
        let mut plant = Plant {
            x,
            inputs,
            signals,
            held: Held { grade_sin_cos: (0.0, 1.0), ..Held::default() },
            time_s: 0.0,
            bus_voltage_v,
            stages: [[0.0; STATE_CAPACITY]; 5],
            start: Eval::default(),
            scratch: Eval::default(),
            adaptive: None,
            fixed: FixedMethod::Rk4,
            initial_stored_j: 0.0,
            parts,
        };
        plant.initial_stored_j = plant.stored_energy_j();
        Ok(plant)
    }
}

impl Plant {
    /// The parts.
    pub fn parts(&self) -> &Parts {
        &self.parts
    }

    /// Time, s.
    pub fn time_s(&self) -> f64 {
        self.time_s
    }

    /// The state vector (offsets as assigned at assembly; [`Self::state_names`]).
    pub fn state(&self) -> &[f64] {
        &self.x[..self.parts.n]
    }

    /// The names of the states, `<part>.<state>`, in state-vector order.
    pub fn state_names(&self) -> &[String] {
        &self.signals.state_names
    }

    /// Sets the time and a node's speed before the first step (a run that starts moving): m/s for
    /// a vehicle, rad/s for a shaft.
    pub fn set_initial_motion(&mut self, time_s: f64, node: usize, speed: f64) {
        self.time_s = time_s;
        if let Some(n) = self.parts.nodes.get(node)
            && !matches!(n.kind, NodeKind::SpeedSource)
        {
            self.x[n.offset] = speed;
        }
        self.initial_stored_j = self.stored_energy_j();
    }

    /// The bus voltage the drives' controllers measured last, V.
    pub fn bus_voltage_v(&self) -> f64 {
        self.bus_voltage_v
    }

    /// Sets the controllers' bus-voltage measurement (before the first step).
    pub fn set_bus_voltage_measurement(&mut self, voltage_v: f64) {
        self.bus_voltage_v = voltage_v;
    }

    /// The store's SOC (1 without a store).
    pub fn soc(&self) -> f64 {
        match &self.parts.bus {
            Some(b) if !matches!(b.store, Store::Ideal { .. }) => self.x[b.offset],
            _ => 1.0,
        }
    }

    /// The store's state (SOC and RC voltages).
    pub fn store_state(&self) -> Option<StoreState> {
        self.parts
            .bus
            .as_ref()
            .filter(|b| !matches!(b.store, Store::Ideal { .. }))
            .map(|b| StoreState::read(&self.x[b.offset..b.offset + 3]))
    }

    /// A node's speed (m/s for a vehicle, rad/s otherwise; a speed source: its input).
    pub fn node_speed(&self, node: usize) -> f64 {
        let n = &self.parts.nodes[node];
        match n.kind {
            NodeKind::SpeedSource => self.inputs[n.inputs[0]],
            _ => self.x[n.offset],
        }
    }

    /// Drive `k`'s shaft speed as its controller sees it, rad/s.
    #[inline]
    pub fn drive_speed_radps(&self, k: usize) -> f64 {
        let d = &self.parts.drives[k];
        self.node_speed(d.node) * d.gear / d.radius
    }

    /// Drive `k`'s torque envelope `(max ≥ 0, min ≤ 0)` at its present speed, N·m.
    pub fn drive_envelope_nm(&self, k: usize) -> (f64, f64) {
        self.parts.drives[k].drive.torque_limits_nm(self.drive_speed_radps(k), self.bus_voltage_v)
    }

    /// Drive `k`'s two winding-current states, A (DC: armature or series, field; PMSM: d, q).
    pub fn drive_currents_a(&self, k: usize) -> [f64; 2] {
        let o = self.parts.drives[k].offset;
        [self.x[o], self.x[o + 1]]
    }

    /// The store's most discharge power at its present state, W, and the limit that bounds it
    /// (`None` for an ideal source or no bus).
    pub fn store_discharge_capability(&self) -> Option<(f64, BatteryLimit)> {
        let b = self.parts.bus.as_ref()?;
        match &b.store {
            Store::Pack(p) => Some(p.discharge_capability(&p.state_at_soc(self.x[b.offset]))),
            Store::Dynamic(st) => {
                Some(st.max_discharge_power_w(&StoreState::read(&self.x[b.offset..b.offset + 3])))
            }
            Store::Ideal { .. } => None,
        }
    }

    /// The store's `(max discharge, max charge)` power at its present state, W (an ideal source:
    /// unlimited).
    pub fn store_power_limits_w(&self) -> (f64, f64) {
        match &self.parts.bus {
            Some(b) => match &b.store {
                Store::Pack(p) => {
                    let s = p.state_at_soc(self.x[b.offset]);
                    (p.max_discharge_power_w(&s), p.max_charge_power_w(&s))
                }
                Store::Dynamic(st) => {
                    let s = StoreState::read(&self.x[b.offset..b.offset + 3]);
                    (st.max_discharge_power_w(&s).0, st.max_charge_power_w(&s))
                }
                Store::Ideal { .. } => (f64::INFINITY, f64::INFINITY),
            },
            None => (0.0, 0.0),
        }
    }

    /// The store's `(max discharge, max charge)` current at its present state, A (an ideal
    /// source: unlimited): what the drives' converters must keep their bus current within.
    pub fn store_current_limits_a(&self) -> (f64, f64) {
        match &self.parts.bus {
            Some(b) => match &b.store {
                Store::Pack(p) => p.max_currents_a(&p.state_at_soc(self.x[b.offset])),
                Store::Dynamic(st) => st.max_currents_a(&StoreState::read(&self.x[b.offset..b.offset + 3])),
                Store::Ideal { .. } => (f64::INFINITY, f64::INFINITY),
            },
            None => (0.0, 0.0),
        }
    }

    /// The auxiliary loads' power at time `t`, W.
    pub fn auxiliary_power_w(&self, time_s: f64) -> f64 {
        self.parts.bus.as_ref().map_or(0.0, |b| b.auxiliaries.power_w(time_s))
    }

    /// The names of the inputs (`<part>.<signal>`; a bare `<signal>` also works where it is
    /// unique).
    pub fn input_names(&self) -> Vec<&str> {
        self.signals.input_names()
    }

    /// The slot of an input, for setting it every step without a name look-up.
    pub fn input_index(&self, name: &str) -> Result<usize, PlantError> {
        self.signals.input(name)
    }

    /// Sets an input by name; it holds until set again.
    pub fn set_input(&mut self, name: &str, value: f64) -> Result<(), PlantError> {
        let k = self.signals.input(name)?;
        self.set_input_at(k, value)
    }

    /// Sets an input by slot ([`Self::input_index`]). Limits accept NaN: "not set, use the
    /// drive's envelope and the store's limits".
    pub fn set_input_at(&mut self, k: usize, value: f64) -> Result<(), PlantError> {
        let allowed = value.is_finite() || (value.is_nan() && self.signals.accepts_nan(k));
        if !allowed {
            return Err(PlantError::NonFiniteInput { name: self.signals.input_name(k).to_owned(), value });
        }
        self.inputs[k] = value;
        Ok(())
    }

    /// An input's present value.
    pub fn input(&self, name: &str) -> Result<f64, PlantError> {
        Ok(self.inputs[self.signals.input(name)?])
    }

    /// The output signals (names and units), in recording order.
    pub fn outputs(&self) -> &[OutputSignal] {
        &self.signals.outputs
    }

    /// An output by name, evaluated at the present state with the held commands.
    pub fn output(&self, name: &str) -> Result<f64, PlantError> {
        let k = self.signals.output(name)?;
        let ev = self.evaluate();
        Ok(self.signals.outputs[k].value(&ev, self))
    }

    /// Every output at the present state into `out` (length [`Self::outputs`]`.len()`).
    pub fn write_outputs(&self, out: &mut [f64]) {
        let ev = self.evaluate();
        for (o, s) in out.iter_mut().zip(&self.signals.outputs) {
            *o = s.value(&ev, self);
        }
    }

    /// The instant's values at the present state, with the last step's commands and the store
    /// sampled now.
    pub fn evaluate(&self) -> Eval {
        let mut held = self.held;
        self.sample_store(&mut held);
        let mut dx = [0.0; STATE_CAPACITY];
        let mut ev = Eval::default();
        eval::rhs::<true>(&self.parts, &held, &self.x, &mut dx, &mut ev);
        ev
    }

    /// The instant's values at the present state, into `scratch` (no allocation: the vehicle
    /// run's recorder).
    pub fn evaluate_into(&mut self, ev: &mut Eval) {
        let mut held = self.held;
        self.sample_store(&mut held);
        let [k1, ..] = &mut self.stages;
        eval::rhs::<true>(&self.parts, &held, &self.x, k1, ev);
    }

    /// The values at the start of the last step (its first stage: what the statistics see).
    pub fn step_start(&self) -> &Eval {
        &self.start
    }

    /// Drive `k`'s controller commands for the last step (a switched chopper's windings saw its
    /// gate, [`Held::cmd`]).
    pub fn command(&self, k: usize) -> &crate::drive::DriveCommand {
        &self.parts.drives[k].cmd
    }

    /// The commands held over the last step, as the plant saw them.
    pub fn held(&self) -> &Held {
        &self.held
    }

    fn sample_store(&self, held: &mut Held) {
        if let Some(b) = &self.parts.bus
            && let Store::Pack(p) = &b.store
        {
            held.pack = eval::sample(p, self.x[b.offset]);
        }
    }

    /// Chooses the integrator (RK4 unless set); an adaptive one never steps beyond `max_step_s`.
    pub fn set_solver(&mut self, solver: Solver, max_step_s: f64) -> Result<(), PlantError> {
        let err = |error| PlantError::Solver { time_s: self.time_s, error };
        let opts = |rtol: f64| {
            AdaptiveOptions::new(rtol, rtol * 1e-3)
                .and_then(|o| o.with_max_step(max_step_s))
                .and_then(|o| o.with_initial_step(max_step_s))
        };
        let n = self.parts.n;
        self.fixed = if solver == Solver::ExpMidpoint { FixedMethod::ExpMidpoint } else { FixedMethod::Rk4 };
        self.adaptive = match solver {
            Solver::Rk4 | Solver::ExpMidpoint => None,
            Solver::Dopri5 { rtol } => Some(Adaptive::Dopri5(Dopri5::new(n, opts(rtol).map_err(err)?))),
            Solver::Rodas4 { rtol } => Some(Adaptive::Rodas4(Rodas4::new(n, opts(rtol).map_err(err)?))),
        };
        Ok(())
    }

    /// The largest step the drives' windings allow with explicit RK4, s (10 ms without any).
    pub fn recommended_step_s(&self) -> f64 {
        self.parts.drives.iter().map(|d| d.drive.recommended_dt_s()).fold(0.01, f64::min)
    }

    /// One step of `h_s`: the drives' controllers act on the inputs, then the plant integrates
    /// over `h_s` with their commands held.
    pub fn step(&mut self, h_s: f64) -> Result<(), PlantError> {
        if !(h_s.is_finite() && h_s > 0.0) {
            return Err(PlantError::BadStep { h_s });
        }
        let aux = self.auxiliary_power_w(self.time_s + 0.5 * h_s);
        self.control(aux, h_s);
        self.advance(h_s)
    }

    /// The drives' controllers for a step of `h_s` with auxiliaries `aux` W.
    #[inline]
    fn control(&mut self, aux: f64, h_s: f64) {
        let mut auto_power = None;
        // The store's current limits bind every converter's bus current (the power limits do not
        // bound the current: past the pack's maximum-power point a power is drawn at a higher one).
        let current_limits = self.store_current_limits_a();
        for k in 0..self.parts.drives.len() {
            let w = self.drive_speed_radps(k);
            let d = &self.parts.drives[k];
            let i = &d.inputs;
            let u = &self.inputs;
            let env = if u[i.torque_max].is_nan() || u[i.torque_min].is_nan() {
                d.drive.torque_limits_nm(w, self.bus_voltage_v)
            } else {
                (0.0, 0.0)
            };
            let pick = |v: f64, auto: f64| if v.is_nan() { auto } else { v };
            let torque_limits = (pick(u[i.torque_max], env.0), pick(u[i.torque_min], env.1));
            let power_limits = if u[i.bus_power_max].is_nan() || u[i.bus_power_min].is_nan() {
                let (dis, chg) = *auto_power.get_or_insert_with(|| self.store_power_limits_w());
                (
                    pick(u[i.bus_power_max], ((dis - aux) * 0.999).max(0.0)),
                    pick(u[i.bus_power_min], ((chg + aux) * 0.999).max(0.0)),
                )
            } else {
                (u[i.bus_power_max], u[i.bus_power_min])
            };
            let mut speed_loop = d.speed_loop;
            let torque_nm = match &d.mode {
                DriveMode::Torque => u[i.torque_ref],
                DriveMode::Speed { pi } => {
                    let (t, s) = pi.step(&d.speed_loop, u[i.speed_ref] - w, 0.0, h_s);
                    speed_loop = s;
                    t
                }
                DriveMode::Voltage | DriveMode::Current => 0.0,
            };
            let req = DriveRequest {
                torque_nm,
                throttle: u[i.throttle],
                brake: u[i.brake],
                voltage_v: [u[i.voltage[0]], u[i.voltage[1]]],
                current_ref_a: matches!(d.mode, DriveMode::Current)
                    .then(|| [u[i.current_ref[0]], u[i.current_ref[1]]]),
            };
            let xd = [self.x[d.offset], self.x[d.offset + 1]];
            let (cs, cmd) = d.drive.control(
                &d.control,
                &xd,
                &req,
                w,
                self.bus_voltage_v,
                torque_limits,
                power_limits,
                current_limits,
                h_s,
            );
            let d = &mut self.parts.drives[k];
            d.control = cs;
            d.speed_loop = speed_loop;
            d.cmd = cmd;
            self.held.cmd[k] = if d.drive.has_switched_chopper() {
                d.drive.modulate(&cmd, self.time_s, self.time_s + h_s, &mut d.pwm_latch)
            } else {
                cmd
            };
        }
        self.held.auxiliary_w = aux;
        for (k, n) in self.parts.nodes.iter().enumerate() {
            match n.kind {
                NodeKind::Vehicle(ref vb) => {
                    let g = self.inputs[n.inputs[0]];
                    if g != self.held.grade_rad {
                        self.held.grade_rad = g;
                        self.held.grade_sin_cos = vb.road_load.grade_factors(g);
                    }
                    self.held.friction_brake_torque_nm = self.inputs[n.inputs[1]];
                }
                _ => self.held.node_input[k] = self.inputs[n.inputs[0]],
            }
        }
    }

    /// Integrates over `h_s` with the held commands.
    fn advance(&mut self, h_s: f64) -> Result<(), PlantError> {
        if let Some(b) = &self.parts.bus
            && let Store::Pack(p) = &b.store
        {
            self.held.pack = eval::sample(p, self.x[b.offset]);
        }
        let t0 = self.time_s;
        let finite = match &mut self.adaptive {
            None if self.fixed == FixedMethod::ExpMidpoint => eval::exp_midpoint_step(
                &self.parts,
                &self.held,
                &mut self.x,
                &mut self.stages,
                h_s,
                &mut self.start,
                &mut self.scratch,
            ),
            None => eval::rk4_step(
                &self.parts,
                &self.held,
                &mut self.x,
                &mut self.stages,
                h_s,
                &mut self.start,
                &mut self.scratch,
            ),
            Some(solver) => {
                let [k1, y, dy, ..] = &mut self.stages;
                eval::rhs::<true>(&self.parts, &self.held, &self.x, k1, &mut self.start);
                let (parts, held, n) = (&self.parts, &self.held, self.parts.n);
                let scratch = &mut self.scratch;
                // The solver sees the slots in use; the right-hand side works on the full array.
                let mut f = |_t: f64, ys: &[f64], dys: &mut [f64]| {
                    y[..n].copy_from_slice(ys);
                    eval::rhs::<false>(parts, held, y, dy, scratch);
                    dys.copy_from_slice(&dy[..n]);
                };
                let r = match solver {
                    Adaptive::Dopri5(s) => s.integrate(&mut f, t0, t0 + h_s, &mut self.x[..n]),
                    Adaptive::Rodas4(s) => s.integrate(&mut f, t0, t0 + h_s, &mut self.x[..n]),
                };
                parts.clamp_states(&mut self.x);
                r.map_err(|error| PlantError::Solver { time_s: t0, error })?;
                self.x[..self.parts.n_physical].iter().all(|v| v.is_finite())
            }
        };
        self.time_s += h_s;
        if self.parts.bus.is_some() {
            self.bus_voltage_v = self.start.bus.voltage_v;
        }
        // A state that left the numbers (the integrator checks as it updates); found by name.
        if !finite {
            let i = self.x[..self.parts.n_physical].iter().position(|v| !v.is_finite()).unwrap_or(0);
            return Err(PlantError::NonFiniteState {
                time_s: self.time_s,
                part: self.signals.state_names.get(i).cloned().unwrap_or_default(),
            });
        }
        Ok(())
    }

    /// The energy stored in the parts' states now, J: kinetic (vehicle, shafts), magnetic
    /// (windings), spring (couplings); a wheel on a roller without slip is in the roller's. A store's capacitances are in its ledger channel.
    pub fn stored_energy_j(&self) -> f64 {
        let mut e = 0.0;
        for n in &self.parts.nodes {
            e += match &n.kind {
                NodeKind::Vehicle(v) => {
                    let s = self.x[n.offset];
                    0.5 * v.body.equivalent_mass_kg * s * s
                }
                NodeKind::Shaft { shaft, .. } => shaft.kinetic_energy_j(self.x[n.offset]),
                NodeKind::SpeedSource => 0.0,
            };
        }
        e + self.drives_stored_energy_j()
            + self.parts.couplings.iter().map(|c| c.coupling.stored_energy_j(self.x[c.offset])).sum::<f64>()
    }

    /// The energy in the drives' windings now, J.
    pub fn drives_stored_energy_j(&self) -> f64 {
        self.parts
            .drives
            .iter()
            .map(|d| d.drive.stored_energy_j(&[self.x[d.offset], self.x[d.offset + 1]]))
            .sum()
    }

    /// Every energy channel so far.
    pub fn ledger(&self) -> Vec<LedgerEntry> {
        self.signals
            .ledger
            .iter()
            .map(|(part, channel, k)| LedgerEntry {
                part: part.clone(),
                channel: *channel,
                energy_j: self.x[*k],
            })
            .collect()
    }

    /// The sum of one channel over all parts, J.
    pub fn channel_j(&self, channel: Channel) -> f64 {
        self.signals.ledger.iter().filter(|(_, c, _)| *c == channel).map(|(_, _, k)| self.x[*k]).sum()
    }

    /// The energy balance since the start.
    pub fn audit(&self) -> PlantAudit {
        PlantAudit::new(&self.ledger(), self.stored_energy_j() - self.initial_stored_j)
    }

    /// The drive `k` of the plant.
    pub fn drive(&self, k: usize) -> &Drive {
        &self.parts.drives[k].drive
    }

    /// How the right-hand side walks the parts (chosen at assembly).
    pub fn schedule(&self) -> Schedule {
        self.parts.schedule
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::presets::VEHICLES;
    use crate::sim::vehicle_plant;
    use crate::vehicle::Vehicle;

    /// Every preset's vehicle-on-road plant takes the constant-offset schedule: the builder's
    /// layout is the one `VEHICLE_LAYOUT` spells out.
    #[test]
    fn every_preset_takes_the_vehicle_schedule() {
        for preset in VEHICLES {
            let v = Vehicle::load(preset.name).unwrap();
            let p = vehicle_plant(&v, None).unwrap();
            assert_eq!(p.schedule(), Schedule::Vehicle, "{}", preset.name);
        }
    }

    /// The constant-offset schedule and the runtime-offset one are the same computation: stepped
    /// side by side with the same inputs, the two plants stay bit for bit identical.
    #[test]
    fn vehicle_schedule_equals_the_runtime_layout() {
        for name in ["muev", "bmw-i3"] {
            let v = Vehicle::load(name).unwrap();
            let mut a = vehicle_plant(&v, None).unwrap();
            let mut b = a.clone();
            b.parts.schedule = Schedule::Single(eval::VEHICLE_LAYOUT);
            for p in [&mut a, &mut b] {
                p.set_input("motor.throttle", 0.6).unwrap();
                p.set_input("motor.torque_ref_nm", 40.0).unwrap();
                p.set_input("vehicle.grade_rad", 0.02).unwrap();
            }
            for _ in 0..20_000 {
                a.step(1e-4).unwrap();
                b.step(1e-4).unwrap();
            }
            assert!(a.node_speed(0) > 0.5, "{name}: it moved ({} m/s)", a.node_speed(0));
            assert_eq!(a.x, b.x, "{name}");
        }
    }

    /// A step far beyond what the windings allow makes RK4 diverge: the plant stops with the
    /// state that left the numbers, by name, on both schedules (never a NaN result).
    #[test]
    fn a_diverging_step_is_an_error_naming_the_state() {
        let v = Vehicle::load("muev").unwrap();
        let a = vehicle_plant(&v, None).unwrap();
        let mut b = a.clone();
        b.parts.schedule = Schedule::General;
        for mut p in [a, b] {
            p.set_input("motor.throttle", 1.0).unwrap();
            p.set_input("motor.torque_ref_nm", 100.0).unwrap();
            let err = (0..10_000).find_map(|_| p.step(0.05).err());
            match err {
                Some(PlantError::NonFiniteState { part, .. }) => {
                    assert!(p.state_names().contains(&part), "{part}")
                }
                other => panic!("expected a non-finite state, got {other:?}"),
            }
        }
    }
}
