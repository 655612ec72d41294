//! The parts a plant is assembled from, and the assembly ([`PlantBuilder`]).
//!
//! A part declares its continuous states (the builder gives them offsets in the one state
//! vector; there are no fixed slots), its energy channels ([`super::energy`]), its named inputs and
//! its ports:
//!
//! | part | states | ports |
//! |---|---|---|
//! | [`Store`] on a DC bus (battery, supercapacitor, ideal source) | SOC, RC voltages (none for an ideal source) | DC: current ↔ voltage, shared by the drives on the bus |
//! | [`DrivePart`]: machine + converter + its own controller | two winding currents | DC (or prescribed terminal voltages) ↔ mechanical: torque ↔ speed on a node |
//! | [`NodeKind::Vehicle`]: body, road load, brakes, driveline | speed, m/s | longitudinal force ↔ speed; the drives' shafts through the gear `ω = N·v/r` |
//! | [`NodeKind::Shaft`]: inertia, bearing friction, load torque | speed, rad/s | mechanical torque ↔ speed |
//! | [`NodeKind::SpeedSource`]: a dynamometer in speed mode | none (speed is an input) | mechanical: imposes speed, returns the torque it takes |
//! | [`CouplingPart`]: compliant shaft between two nodes | twist, rad | mechanical on both sides |
//! | a drive's [`Gear`] (gear or chain stage, [`PlantBuilder::drive_geared`]) | none | drive shaft ↔ node: `T·n·η_m` motoring, `T·n/η_g` generating; its loss channel |
//! | [`ContactPart`]: a wheel on a roller ([`PlantBuilder::wheel_on_roller`]) | none | tyre rolling resistance; with a slip law, the traction force between the wheel and roller nodes |
//!
//! Rigid connections merge inertias: a drive on a node adds its rotor to the node's inertia
//! (the vehicle's equivalent mass already holds the rotor reflected through the gear,
//! [`crate::vehicle::Body`]); a wheel on a roller without slip is merged into the roller (its
//! inertia joins the roller's as `J_w·(r_r/r_w)²`, a drive on it turns the roller through its gear
//! times `r_r/r_w`, [`crate::mechanics::contact`]); a compliant
//! coupling keeps two nodes apart and adds a twist state, a slipping contact keeps the wheel a node
//! of its own.

use super::PlantError;
use super::eval::At;
use crate::battery::Pack;
use crate::battery::dynamic::DynamicPack;
use crate::control::{Pi, PiState};
use crate::drive::{Drive, DriveCommand, DriveControlState};
use crate::mechanics::{CompliantCoupling, Gear, LoadTorque, Shaft, WheelOnRoller};
use crate::vehicle::{Auxiliaries, Body, Driveline, RoadLoad};

/// The most drives, nodes and couplings a plant holds (fixed so an evaluation is a plain `Copy`
/// value on the stack: no allocation per step).
pub const MAX_DRIVES: usize = 2;
/// See [`MAX_DRIVES`].
pub const MAX_NODES: usize = 3;
/// See [`MAX_DRIVES`].
pub const MAX_COUPLINGS: usize = 2;
/// See [`MAX_DRIVES`].
pub const MAX_CONTACTS: usize = 1;
/// The most states (physical and integrated energies) a plant holds.
pub const STATE_CAPACITY: usize = 40;

/// What holds the DC bus up.
#[derive(Debug, Clone)]
pub enum Store {
    /// A pack whose only state is SOC (Rint, Shepherd): its Thevenin source is sampled at the
    /// step's start and held over the step.
    Pack(Pack),
    /// A store with states beyond SOC (Thevenin RC, supercapacitor).
    Dynamic(DynamicPack),
    /// An ideal laboratory supply `V = V0 − R·I` (no SOC, no limit).
    Ideal {
        /// Open-circuit voltage V0, V.
        voltage_v: f64,
        /// Internal resistance R, Ω (≥ 0).
        resistance_ohm: f64,
    },
}

/// The DC bus: its store and the auxiliary loads on it.
#[derive(Debug, Clone)]
pub struct BusPart {
    /// Part name (input and output prefix).
    pub name: String,
    /// The store.
    pub store: Store,
    /// Auxiliary loads, scheduled in time.
    pub auxiliaries: Auxiliaries,
    /// Offset of its three states (SOC, RC 1, RC 2); unused for an ideal source.
    pub(crate) offset: usize,
    /// Offset of its seven energy channels.
    pub(crate) energy: usize,
}

/// How a drive's controller is commanded.
#[derive(Debug, Clone, PartialEq)]
pub enum DriveMode {
    /// Follows the input `torque_ref_nm` (and the pedals, for a pedal-driven controller).
    Torque,
    /// A speed loop turns `speed_ref_radps` into the torque reference (a load machine in speed
    /// mode, 004): PI with anti-windup within the drive's torque envelope.
    Speed {
        /// The speed loop (k_p N·m·s/rad, k_i N·m/rad; output limits in N·m).
        pi: Pi,
    },
    /// The inputs are the winding voltages ([`Drive::Terminals`]).
    Voltage,
    /// The drive's current loops follow current-reference inputs instead of a torque reference
    /// ([`Drive::current_inputs`]: a DC machine's `armature_current_ref_a`, a separately excited
    /// machine's `field_current_ref_a`, a PMSM's `d_current_ref_a` and `q_current_ref_a`).
    Current,
}

/// The input slots a drive reads.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct DriveInputs {
    pub torque_ref: usize,
    pub speed_ref: usize,
    pub current_ref: [usize; 2],
    pub voltage: [usize; 2],
    pub throttle: usize,
    pub brake: usize,
    pub torque_max: usize,
    pub torque_min: usize,
    pub bus_power_max: usize,
    pub bus_power_min: usize,
}

/// A drive placed in a plant: the machine with its converter and its controller, the node that
/// turns its shaft, and the controller's discrete state.
#[derive(Debug, Clone)]
pub struct DrivePart {
    /// Part name.
    pub name: String,
    /// The drive.
    pub drive: Drive,
    /// How it is commanded.
    pub mode: DriveMode,
    /// The node that turns its shaft.
    pub(crate) node: usize,
    /// `ω_shaft = node speed · gear / radius` (a vehicle: N and r_w; a shaft: 1 and 1, or the
    /// transmission's ratio).
    pub(crate) gear: f64,
    /// A gear or chain stage between the drive and a shaft node (its loss is the drive's fourth
    /// channel); on a wheel merged into a roller, its ratio includes `r_r/r_w`.
    pub(crate) transmission: Option<Gear>,
    /// The wheel-on-roller contact whose merged wheel it turns (its torque at the wheel is the
    /// node torque over `r_r/r_w`).
    pub(crate) via_contact: Option<usize>,
    pub(crate) radius: f64,
    /// On the plant's DC bus (else fed at its terminals).
    pub(crate) on_bus: bool,
    pub(crate) offset: usize,
    pub(crate) energy: usize,
    pub(crate) inputs: DriveInputs,
    /// The controller's state (current loops, references, filters, thermal budget).
    pub(crate) control: DriveControlState,
    /// The speed loop's integrator.
    pub(crate) speed_loop: PiState,
    /// The controller's commands for the present step (a switched chopper's windings see its
    /// gate, [`Drive::modulate`]).
    pub(crate) cmd: DriveCommand,
    /// Switched choppers: the carrier period and the duty latched at its start, per winding.
    pub(crate) pwm_latch: [(f64, f64); 2],
}

impl BusPart {
    /// Where its states and channels sit.
    pub(crate) fn at(&self) -> At {
        At { state: self.offset, energy: self.energy }
    }
}

impl DrivePart {
    /// Where its states and channels sit.
    pub(crate) fn at(&self) -> At {
        At { state: self.offset, energy: self.energy }
    }
}

impl NodePart {
    /// Where its state and channels sit.
    pub(crate) fn at(&self) -> At {
        At { state: self.offset, energy: self.energy }
    }
}

/// A vehicle on the road, as a mechanical node.
#[derive(Debug, Clone)]
pub struct VehicleBody {
    /// Masses and wheel.
    pub body: Body,
    /// Road load.
    pub road_load: RoadLoad,
    /// Gear and its efficiencies.
    pub driveline: Driveline,
}

/// What a mechanical node is.
#[derive(Debug, Clone)]
pub enum NodeKind {
    /// A vehicle's longitudinal motion (speed in m/s; it never rolls backwards).
    Vehicle(Box<VehicleBody>),
    /// A rigid shaft (speed in rad/s), with an optional speed-dependent load.
    Shaft {
        /// Inertia and bearing friction.
        shaft: Shaft,
        /// The load law (beside the `load_torque_nm` input).
        load: Option<LoadTorque>,
    },
    /// A speed source: the speed is the input `speed_radps`.
    SpeedSource,
}

/// A mechanical node in a plant.
#[derive(Debug, Clone)]
pub struct NodePart {
    /// Part name.
    pub name: String,
    /// What it is.
    pub kind: NodeKind,
    pub(crate) offset: usize,
    pub(crate) energy: usize,
    /// Inputs: vehicle — grade, friction-brake torque; shaft — load torque; source — speed.
    pub(crate) inputs: [usize; 2],
}

/// A compliant coupling between two nodes.
#[derive(Debug, Clone)]
pub struct CouplingPart {
    /// Part name.
    pub name: String,
    /// Spring and damper.
    pub coupling: CompliantCoupling,
    pub(crate) a: usize,
    pub(crate) b: usize,
    pub(crate) offset: usize,
    pub(crate) energy: usize,
}

/// A wheel on a roller: the tyre's rolling resistance and, with a slip law, the traction force
/// between the wheel node and the roller node ([`crate::mechanics::contact`]).
#[derive(Debug, Clone)]
pub struct ContactPart {
    /// Part name.
    pub name: String,
    /// The contact.
    pub contact: WheelOnRoller,
    /// The wheel's node with slip (a shaft); `None` without: the wheel is merged into the roller.
    pub(crate) wheel: Option<usize>,
    /// The roller's node.
    pub(crate) roller: usize,
    /// Its two channels (rolling, slip).
    pub(crate) energy: usize,
}

/// A handle to a node while a plant is being built: the node, and — for a wheel merged into its
/// roller ([`PlantBuilder::wheel_on_roller`] without slip) — the contact it stands on, whose
/// `r_r/r_w` a drive on it turns through.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct NodeId(pub(crate) usize, pub(crate) Option<usize>);

/// Assembles a plant: add the parts, connect them, then [`Self::build`].
#[derive(Debug, Clone, Default)]
pub struct PlantBuilder {
    pub(crate) bus: Option<BusPart>,
    pub(crate) drives: Vec<DrivePart>,
    pub(crate) nodes: Vec<NodePart>,
    pub(crate) couplings: Vec<CouplingPart>,
    pub(crate) contacts: Vec<ContactPart>,
}

impl PlantBuilder {
    /// An empty plant.
    pub fn new() -> Self {
        Self::default()
    }

    /// The DC bus with its store and auxiliaries (one per plant).
    pub fn bus(mut self, name: &str, store: Store, auxiliaries: Auxiliaries) -> Result<Self, PlantError> {
        if self.bus.is_some() {
            return Err(PlantError::Assembly("a plant has one DC bus".into()));
        }
        if let Store::Ideal { voltage_v, resistance_ohm } = store
            && !(voltage_v.is_finite()
                && voltage_v > 0.0
                && resistance_ohm.is_finite()
                && resistance_ohm >= 0.0)
        {
            return Err(PlantError::Assembly(format!(
                "{name}: an ideal source needs a voltage > 0 and a resistance ≥ 0 (got {voltage_v} V, {resistance_ohm} Ω)"
            )));
        }
        self.bus = Some(BusPart { name: name.into(), store, auxiliaries, offset: 0, energy: 0 });
        Ok(self)
    }

    fn node(&mut self, name: &str, kind: NodeKind) -> Result<NodeId, PlantError> {
        if self.nodes.len() == MAX_NODES {
            return Err(PlantError::Assembly(format!("at most {MAX_NODES} mechanical nodes")));
        }
        if matches!(kind, NodeKind::Vehicle(_))
            && self.nodes.iter().any(|n| matches!(n.kind, NodeKind::Vehicle(_)))
        {
            return Err(PlantError::Assembly("a plant holds one vehicle".into()));
        }
        self.nodes.push(NodePart { name: name.into(), kind, offset: 0, energy: 0, inputs: [0; 2] });
        Ok(NodeId(self.nodes.len() - 1, None))
    }

    /// A vehicle body on the road.
    pub fn vehicle(&mut self, name: &str, body: VehicleBody) -> Result<NodeId, PlantError> {
        self.node(name, NodeKind::Vehicle(Box::new(body)))
    }

    /// A rigid shaft with an optional load law.
    pub fn shaft(
        &mut self,
        name: &str,
        shaft: Shaft,
        load: Option<LoadTorque>,
    ) -> Result<NodeId, PlantError> {
        self.node(name, NodeKind::Shaft { shaft, load })
    }

    /// A speed source (its speed is the input `<name>.speed_radps`).
    pub fn speed_source(&mut self, name: &str) -> Result<NodeId, PlantError> {
        self.node(name, NodeKind::SpeedSource)
    }

    /// A drive turning `node`; fed from the bus unless it is a [`Drive::Terminals`] machine.
    pub fn drive(
        &mut self,
        name: &str,
        drive: Drive,
        node: NodeId,
        mode: DriveMode,
    ) -> Result<(), PlantError> {
        self.add_drive(name, drive, node, mode, None)
    }

    /// A drive turning a shaft or wheel node through a gear or chain stage ([`Gear`]: the drive
    /// turns at `n·ω`, its torque reaches the node as `T·n·η_m` motoring, `T·n/η_g` generating;
    /// the loss is the drive's channel `gear_loss`). A vehicle node has its own driveline.
    pub fn drive_geared(
        &mut self,
        name: &str,
        drive: Drive,
        node: NodeId,
        mode: DriveMode,
        gear: Gear,
    ) -> Result<(), PlantError> {
        if matches!(self.nodes.get(node.0).map(|n| &n.kind), Some(NodeKind::Vehicle(_))) {
            return Err(PlantError::Assembly(format!(
                "{name}: a vehicle node turns its drive through its own driveline; a gear stage joins a drive to a shaft or wheel"
            )));
        }
        self.add_drive(name, drive, node, mode, Some(gear))
    }

    fn add_drive(
        &mut self,
        name: &str,
        drive: Drive,
        node: NodeId,
        mode: DriveMode,
        transmission: Option<Gear>,
    ) -> Result<(), PlantError> {
        if node.0 >= self.nodes.len() {
            return Err(PlantError::Assembly(format!("{name}: no such node")));
        }
        if self.drives.len() == MAX_DRIVES {
            return Err(PlantError::Assembly(format!("at most {MAX_DRIVES} drives")));
        }
        let terminals = matches!(drive, Drive::Terminals(_));
        if terminals != (mode == DriveMode::Voltage) {
            return Err(PlantError::Assembly(format!(
                "{name}: a machine fed at its terminals is commanded by voltages, a drive with a converter by torque, speed or current"
            )));
        }
        if mode == DriveMode::Current && drive.current_inputs().is_none() {
            return Err(PlantError::Assembly(format!(
                "{name}: this drive has no current loops to follow current references (an efficiency machine, or 000's Alltrax duty law): command it by torque"
            )));
        }
        if !terminals && self.bus.is_none() {
            return Err(PlantError::Assembly(format!(
                "{name}: a drive with a converter needs a DC bus (add it first)"
            )));
        }
        // A wheel merged into its roller: the drive turns the roller through its gear and the
        // contact's r_r/r_w.
        let transmission = match node.1 {
            Some(c) => {
                let k = self.contacts[c].contact.ratio();
                let g = transmission.unwrap_or(Gear {
                    ratio: 1.0,
                    efficiency_motoring: 1.0,
                    efficiency_generating: 1.0,
                });
                Some(Gear { ratio: g.ratio * k, ..g })
            }
            None => transmission,
        };
        let (gear, radius) = match (&self.nodes[node.0].kind, transmission) {
            (NodeKind::Vehicle(v), _) => (v.driveline.gear_ratio, v.body.wheel_radius_m),
            (_, Some(g)) => (g.ratio, 1.0),
            _ => (1.0, 1.0),
        };
        self.drives.push(DrivePart {
            name: name.into(),
            drive,
            mode,
            node: node.0,
            gear,
            transmission,
            via_contact: node.1,
            radius,
            on_bus: !terminals,
            offset: 0,
            energy: 0,
            inputs: DriveInputs::default(),
            control: DriveControlState::default(),
            speed_loop: PiState::default(),
            cmd: DriveCommand::default(),
            pwm_latch: [(f64::NAN, 0.0); 2],
        });
        Ok(())
    }

    /// A compliant coupling from node `a` to node `b`.
    pub fn coupling(
        &mut self,
        name: &str,
        coupling: CompliantCoupling,
        a: NodeId,
        b: NodeId,
    ) -> Result<(), PlantError> {
        if self.couplings.len() == MAX_COUPLINGS {
            return Err(PlantError::Assembly(format!("at most {MAX_COUPLINGS} couplings")));
        }
        if a == b {
            return Err(PlantError::Assembly(format!("{name}: a coupling joins two different nodes")));
        }
        self.couplings.push(CouplingPart {
            name: name.into(),
            coupling,
            a: a.0,
            b: b.0,
            offset: 0,
            energy: 0,
        });
        Ok(())
    }

    /// A wheel standing on the shaft node `roller`; returns the node to put the vehicle's drive on
    /// ([`Self::drive_geared`] with its final drive). Without a slip law the wheel is merged into
    /// the roller: its inertia joins the roller's as `J_w·(r_r/r_w)²`, and a drive on the returned
    /// node turns the roller through its gear times `r_r/r_w` (no node, no state of its own). With
    /// one, the wheel is a shaft of inertia `J_w` and the contact's traction force joins the two.
    /// The contact is the part `<name>_contact`.
    pub fn wheel_on_roller(
        &mut self,
        name: &str,
        contact: WheelOnRoller,
        roller: NodeId,
    ) -> Result<NodeId, PlantError> {
        if self.contacts.len() == MAX_CONTACTS {
            return Err(PlantError::Assembly(format!("at most {MAX_CONTACTS} wheel-on-roller contact")));
        }
        let is_shaft = matches!(self.nodes.get(roller.0).map(|n| &n.kind), Some(NodeKind::Shaft { .. }));
        if !is_shaft || roller.1.is_some() {
            return Err(PlantError::Assembly(format!("{name}: the roller must be a shaft node")));
        }
        let c = self.contacts.len();
        let wheel = match contact.slip {
            None => {
                if let NodeKind::Shaft { shaft, .. } = &mut self.nodes[roller.0].kind {
                    let k = contact.ratio();
                    shaft.inertia_kgm2 += contact.wheel_inertia_kgm2 * k * k;
                }
                NodeId(roller.0, Some(c))
            }
            Some(_) => {
                let field = format!("{name}.wheel_inertia_kgm2");
                self.shaft(name, Shaft::new(&field, contact.wheel_inertia_kgm2, None)?, None)?
            }
        };
        self.contacts.push(ContactPart {
            name: format!("{name}_contact"),
            contact,
            wheel: contact.slip.map(|_| wheel.0),
            roller: roller.0,
            energy: 0,
        });
        Ok(wheel)
    }
}
