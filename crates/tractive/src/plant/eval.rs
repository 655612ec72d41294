//! The plant's right-hand side `dx/dt = f(x, held inputs)`: every part evaluated once, in the
//! order the ports need — node speeds, then the drives and the DC bus together, then the
//! couplings, then each node's balance of torques or forces, then every energy channel.
//!
//! Vehicle (004 §2.3, 002 eq. 1–4): `m_e·dv/dt = F_pt − F_b − F_R − F_D − F_G`, with the
//! powertrain force through the driveline, `F_pt = T·N·η/r_w` motoring and `T·N/(η·r_w)`
//! generating, and the friction-brake force `F_b = τ_b/r_w` while moving. At standstill the
//! vehicle stays put until the powertrain force less the brake exceeds the breakaway force
//! (static friction + grade, 000); it never rolls backwards.
//!
//! Shaft (002 eq. 13): `J·dω/dt = Σ T_drive − T_bearing − T_load ∓ T_coupling`. A speed source
//! takes whatever torque holds its speed: `T_s = −Σ T` on it, its work `T_s·ω` enters the plant.
//! A drive through a gear stage puts `T·n·η_m` (motoring) or `T·n/η_g` (generating) on its node
//! ([`crate::mechanics::Gear`]). A wheel on a roller without slip is merged into the roller (a
//! drive on it turns the roller through its gear times `r_r/r_w`), and the contact's rolling
//! resistance acts on the roller; with a slip law the traction force `F(s)` acts on the wheel and
//! roller nodes ([`crate::mechanics::contact`]).
//!
//! DC bus: at a fixed state a Thevenin source `V = a − b·I`; a pack's `a`, `b` are sampled at the
//! step's start and held over it ([`Held::pack`]), a dynamic store's come from its states. A power
//! demand gives `I = 2P/(a + √(a² − 4bP))` (limited at the pack's limits, as the quasi-static
//! mode); chopper current demands `I_dc` with power demands and auxiliaries `P` give
//! `V = ((a − b·I_dc) + √((a − b·I_dc)² − 4b·P))/2`.

use super::parts::{
    BusPart, DrivePart, MAX_CONTACTS, MAX_COUPLINGS, MAX_DRIVES, MAX_NODES, NodeKind, NodePart,
    STATE_CAPACITY, Store, VehicleBody,
};
use super::{Parts, StoreSample};
use crate::battery::dynamic::StoreState;
use crate::battery::{BatteryLimit, PackState, PowerSolution};
use crate::drive::{BusDemand, BusState, DriveCommand, DriveEval};
use crate::numeric::rk4;
use crate::vehicle::RoadForces;

/// Inputs held constant over one integration step (zero-order hold of the controllers and of
/// the named inputs).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Held {
    /// Each drive's commands.
    pub cmd: [DriveCommand; MAX_DRIVES],
    /// Auxiliary power on the bus, W.
    pub auxiliary_w: f64,
    /// The pack's state and Thevenin source `(a, b)` at the step's start (a [`Store::Pack`]).
    pub pack: StoreSample,
    /// Vehicle: grade, rad.
    pub grade_rad: f64,
    /// Vehicle: `(sin, cos)` of the grade.
    pub grade_sin_cos: (f64, f64),
    /// Vehicle: friction-brake torque at the wheels, N·m (≥ 0).
    pub friction_brake_torque_nm: f64,
    /// Per node: the load-torque input (shafts) or the imposed speed (speed sources).
    pub node_input: [f64; MAX_NODES],
}

/// The vehicle node's forces at an instant.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct VehicleEval {
    /// Road-load forces, N.
    pub forces: RoadForces,
    /// Powertrain force at the wheels, N.
    pub powertrain_force_n: f64,
    /// Friction-brake force (≤ 0), N.
    pub brake_force_n: f64,
    /// Held at standstill.
    pub held: bool,
}

/// A shaft or speed source's torques at an instant, N·m.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ShaftEval {
    /// Bearing friction (opposing positive speed).
    pub friction_torque_nm: f64,
    /// Load torque, input + law (opposing positive speed).
    pub load_torque_nm: f64,
    /// The torque a speed source applies to hold its speed.
    pub source_torque_nm: f64,
}

/// The DC bus at an instant.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct BusEval {
    /// Store current, A (discharge positive).
    pub current_a: f64,
    /// Bus voltage, V.
    pub voltage_v: f64,
    /// The store's source voltage `a`, V.
    pub source_v: f64,
    /// Auxiliary power served, W.
    pub auxiliary_w: f64,
    /// A store limit was hit.
    pub limited: bool,
}

/// Everything the right-hand side computes on the way (outputs and statistics read it).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Eval {
    /// Node speeds (m/s for a vehicle, rad/s otherwise).
    pub node_speed: [f64; MAX_NODES],
    /// Node accelerations.
    pub node_acceleration: [f64; MAX_NODES],
    /// Each drive's shaft speed, rad/s.
    pub shaft_speed_radps: [f64; MAX_DRIVES],
    /// Each drive.
    pub drive: [DriveEval; MAX_DRIVES],
    /// The bus.
    pub bus: BusEval,
    /// The vehicle node (if any).
    pub vehicle: VehicleEval,
    /// Shafts and speed sources.
    pub shaft: [ShaftEval; MAX_NODES],
    /// Torque each coupling passes from `a` to `b`, N·m.
    pub coupling_torque_nm: [f64; MAX_COUPLINGS],
    /// Each wheel-on-roller contact.
    pub contact: [ContactEval; MAX_CONTACTS],
}

/// A wheel-on-roller contact at an instant.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ContactEval {
    /// Traction force the wheel puts on the roller, N (without slip: the torque on the wheel over
    /// `r_w`, less the rolling resistance).
    pub force_n: f64,
    /// Slip `s` (0 without a slip law).
    pub slip: f64,
    /// Rolling resistance at the contact, N.
    pub rolling_n: f64,
    /// The wheel's speed, rad/s.
    pub wheel_speed_radps: f64,
}

/// The store's Thevenin source `(a, b)` at the present states.
#[inline(always)]
fn thevenin(bus: &BusPart, h: &Held, ss: &StoreState) -> (f64, f64) {
    match &bus.store {
        Store::Dynamic(st) => {
            let a = st.terminal_voltage_v(ss, 0.0);
            (a, a - st.terminal_voltage_v(ss, 1.0))
        }
        Store::Pack(_) => h.pack.thevenin_v_ohm,
        Store::Ideal { voltage_v, resistance_ohm } => (*voltage_v, *resistance_ohm),
    }
}

/// An ideal source's answer to a power demand: `I = 2P/(a + √(a² − 4bP))`, limited at its
/// maximum power point `a²/4b`.
#[inline]
fn ideal_power(a: f64, b: f64, power_w: f64) -> PowerSolution {
    let disc = a * a - 4.0 * b * power_w;
    let (i, limit) = if disc >= 0.0 {
        (2.0 * power_w / (a + disc.sqrt()), None)
    } else {
        (a / (2.0 * b), Some(BatteryLimit::MaxPower))
    };
    let v = a - b * i;
    PowerSolution {
        current_a: i,
        voltage_v: v,
        power_w: v * i,
        open_circuit_voltage_v: a,
        loss_w: (a - v) * i,
        limit,
    }
}

/// The bus for a demand, as the store and the auxiliaries settle it.
#[inline(always)]
fn settle(bus: &BusPart, h: &Held, ss: &StoreState, ab: (f64, f64), demand: BusDemand) -> BusState {
    let (a, b) = ab;
    match demand {
        BusDemand::Power(p_dc) => {
            let sol = match &bus.store {
                Store::Dynamic(st) => st.solve_power(ss, p_dc + h.auxiliary_w),
                Store::Pack(p) => p.solve_power(&h.pack.pack, p_dc + h.auxiliary_w),
                Store::Ideal { .. } => ideal_power(a, b, p_dc + h.auxiliary_w),
            };
            BusState {
                battery_current_a: sol.current_a,
                voltage_v: sol.voltage_v,
                auxiliary_w: h.auxiliary_w.min((sol.power_w - p_dc).max(0.0)),
                limited: sol.limit.is_some() && !matches!(sol.limit, Some(BatteryLimit::InvalidDemand)),
            }
        }
        BusDemand::Current(i_dc) => current_demand(a, b, i_dc, h.auxiliary_w),
    }
}

/// The bus for a current demand `i_dc` beside a power `p_w` (auxiliaries, power-demanding drives).
#[inline(always)]
fn current_demand(a: f64, b: f64, i_dc: f64, p_w: f64) -> BusState {
    let e = a - b * i_dc;
    let disc = e * e - 4.0 * b * p_w;
    if disc < 0.0 || e <= 0.0 {
        let v = 0.5 * e.max(0.0);
        let aux = if v > 0.0 { p_w.min(v * v / b.max(1e-300)) } else { 0.0 };
        // The bus has collapsed to half the source: the power loads get what is left.
        BusState {
            battery_current_a: i_dc + if v > 0.0 { aux / v } else { 0.0 },
            voltage_v: v,
            auxiliary_w: aux,
            limited: true,
        }
    } else {
        let v = 0.5 * (e + disc.sqrt());
        BusState { battery_current_a: i_dc + p_w / v, voltage_v: v, auxiliary_w: p_w, limited: false }
    }
}

/// The store's state. An ideal source has none: what it reads there (the slots after its
/// offset, always within the vector, as its seven energy channels follow) is never used.
#[inline(always)]
fn store_state(at: At, x: &State) -> StoreState {
    StoreState::read(&x[at.state..at.state + 3])
}

/// The store's derivatives and energy channels for the bus as settled.
#[inline(always)]
fn store_terms<const KEEP: bool>(
    bus: &BusPart,
    at: At,
    ss: &StoreState,
    ab: (f64, f64),
    state: &BusState,
    dx: &mut State,
    ev: &mut Eval,
) {
    let (current, voltage) = (state.battery_current_a, state.voltage_v);
    if KEEP {
        ev.bus = BusEval {
            current_a: current,
            voltage_v: voltage,
            source_v: ab.0,
            auxiliary_w: state.auxiliary_w,
            limited: state.limited,
        };
    }
    // Chemical input, losses, and what the store's capacitances hold.
    let p_term = voltage * current;
    let (p_int, p_loss, p_stored) = match &bus.store {
        Store::Dynamic(st) => {
            st.derivatives(ss, current).write(&mut dx[at.state..at.state + 3]);
            let pb = st.outputs(ss, current).power_balance;
            (
                pb.chemical_input_w,
                pb.series_loss_w + pb.polarization_loss_w + pb.leakage_loss_w,
                pb.electric_stored_rate_w,
            )
        }
        Store::Pack(pack) => {
            dx[at.state] = pack.soc_rate_per_s(current);
            dx[at.state + 1] = 0.0;
            dx[at.state + 2] = 0.0;
            (ab.0 * current, ab.0 * current - p_term, 0.0)
        }
        Store::Ideal { .. } => (ab.0 * current, ab.0 * current - p_term, 0.0),
    };
    let e = &mut dx[at.energy..at.energy + 7];
    e[0] = p_int;
    e[1] = p_int.max(0.0);
    e[2] = p_loss;
    e[3] = p_stored;
    e[4] = p_term.max(0.0);
    e[5] = (-p_term).max(0.0);
    e[6] = state.auxiliary_w;
}

/// A drive's derivatives and energy channels.
#[inline(always)]
fn drive_terms(on_bus: bool, at: At, de: &DriveEval, w: f64, dx: &mut State) {
    dx[at.state] = de.dx[0];
    dx[at.state + 1] = de.dx[1];
    let e = &mut dx[at.energy..at.energy + 3];
    e[0] = if on_bus { de.converter_loss_w } else { de.electrical_power_w };
    e[1] = de.motor_loss_w;
    e[2] = (-de.shaft_torque_nm * w).max(0.0);
}

/// A drive's shaft torque `t` at shaft speed `w` through a vehicle's driveline at speed `v`: the
/// force at the wheels (`T·N·η/r_w` motoring, `T·N/(η·r_w)` generating) and the driveline loss.
#[inline(always)]
fn driveline(veh: &VehicleBody, t: f64, w: f64, v: f64) -> (f64, f64) {
    let (r, n_g) = (veh.body.wheel_radius_m, veh.driveline.gear_ratio);
    let f = if t >= 0.0 {
        t * n_g * veh.driveline.efficiency_motoring / r
    } else {
        t * n_g / (veh.driveline.efficiency_regen * r)
    };
    (f, t * w - f * v)
}

/// A drive's shaft torque `t` on its (shaft or wheel) node turning at `w_node`: through its gear
/// stage, whose loss goes to the drive's fourth channel, or directly times its `gear` (1).
#[inline(always)]
fn node_torque(d: &DrivePart, t: f64, w_node: f64, dx: &mut State) -> f64 {
    match &d.transmission {
        Some(g) => {
            dx[d.energy + 3] = g.loss_w(t, w_node);
            g.node_torque_nm(t, w_node)
        }
        None => t * d.gear,
    }
}

/// A vehicle node's balance for powertrain force `f_pt` (N) and driveline loss (W).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn vehicle_balance<const KEEP: bool>(
    at: At,
    veh: &VehicleBody,
    k: usize,
    v: f64,
    f_pt: f64,
    p_driveline: f64,
    h: &Held,
    dx: &mut State,
    ev: &mut Eval,
) {
    let r = veh.body.wheel_radius_m;
    let forces = veh.road_load.forces_on(v, h.grade_sin_cos);
    let f_b_cap = h.friction_brake_torque_nm / r;
    let m_e = veh.body.equivalent_mass_kg;
    let (acc, f_b, held) = if v <= 0.0 {
        let push = f_pt - f_b_cap;
        if push > veh.road_load.breakaway_force_on(h.grade_sin_cos) && push > forces.total_n() {
            ((push - forces.total_n()) / m_e, -f_b_cap, false)
        } else {
            (0.0, 0.0, true)
        }
    } else {
        ((f_pt - f_b_cap - forces.total_n()) / m_e, -f_b_cap, false)
    };
    dx[at.state] = acc;
    if KEEP {
        ev.node_acceleration[k] = acc;
        ev.vehicle = VehicleEval { forces, powertrain_force_n: f_pt, brake_force_n: f_b, held };
    }
    let p_wheel = (f_pt + f_b) * v;
    let e = &mut dx[at.energy..at.energy + 7];
    e[0] = p_driveline;
    e[1] = -f_b * v;
    e[2] = forces.rolling_n * v;
    e[3] = forces.aero_n * v;
    e[4] = forces.grade_n * v;
    e[5] = p_wheel.max(0.0);
    e[6] = (-p_wheel).max(0.0);
}

/// A shaft or speed source's balance for the net drive and coupling torque on it (N·m).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn shaft_balance<const KEEP: bool>(
    n: &NodePart,
    at: At,
    k: usize,
    w: f64,
    torque: f64,
    h: &Held,
    dx: &mut State,
    ev: &mut Eval,
) {
    match &n.kind {
        NodeKind::Shaft { shaft, load } => {
            let t_f = shaft.friction_torque_nm(w);
            let t_l = h.node_input[k] + load.map_or(0.0, |l| l.torque_nm(w));
            let acc = (torque - t_f - t_l) / shaft.inertia_kgm2;
            dx[at.state] = acc;
            if KEEP {
                ev.node_acceleration[k] = acc;
                ev.shaft[k] =
                    ShaftEval { friction_torque_nm: t_f, load_torque_nm: t_l, source_torque_nm: 0.0 };
            }
            dx[at.energy] = t_f * w;
            dx[at.energy + 1] = t_l * w;
        }
        NodeKind::SpeedSource => {
            if KEEP {
                ev.node_acceleration[k] = 0.0;
                ev.shaft[k] = ShaftEval { source_torque_nm: -torque, ..ShaftEval::default() };
            }
            dx[at.energy] = -torque * w;
        }
        NodeKind::Vehicle(_) => {}
    }
}

/// A node's speed: a vehicle never rolls backwards; a speed source's is its input.
#[inline(always)]
fn node_speed(n: &NodePart, at: At, k: usize, x: &State, h: &Held) -> f64 {
    match &n.kind {
        NodeKind::Vehicle(_) => x[at.state].max(0.0),
        NodeKind::Shaft { .. } => x[at.state],
        NodeKind::SpeedSource => h.node_input[k],
    }
}

/// Where a part's states and energy channels sit in the state vector.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct At {
    /// Offset of its first state.
    pub state: usize,
    /// Offset of its first energy channel.
    pub energy: usize,
}

/// The offsets of a plant of one node with at most one drive and no coupling (the straight-line
/// schedule), and the slots it uses.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct SingleLayout {
    /// The node.
    pub node: At,
    /// The drive (if any).
    pub drive: At,
    /// The bus (if any).
    pub bus: At,
    /// The drive is on the bus (else fed at its terminals).
    pub on_bus: bool,
    /// Physical states (the integrator's inner stages).
    pub physical: usize,
    /// Physical states and energy channels.
    pub total: usize,
}

/// The vehicle-on-road layout as [`super::PlantBuilder::build`] assigns it — speed, the drive's
/// two currents, the store's three states; then the bus's seven channels, the drive's three and
/// the vehicle's seven — as constants, so the compiler folds every offset and bound check of the
/// hot loop away (the fixed-slot core's speed with the parts' layout; ADR 0006). The builder
/// picks it only when the assigned offsets equal these (a test checks they do for every preset).
pub const VEHICLE_LAYOUT: SingleLayout = SingleLayout {
    node: At { state: 0, energy: 16 },
    drive: At { state: 1, energy: 13 },
    bus: At { state: 3, energy: 6 },
    on_bus: true,
    physical: 6,
    total: 23,
};

/// How the right-hand side walks the parts, chosen once at assembly.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Schedule {
    /// One node, at most one drive, no coupling, laid out as [`VEHICLE_LAYOUT`].
    Vehicle,
    /// One node, at most one drive, no coupling, any layout.
    Single(SingleLayout),
    /// Anything else within the plant's capacity.
    General,
}

/// Evaluates `dx = f(x)` into `dx` and, with `KEEP`, the instant's values into `ev` (the inner
/// stages of a step do without them). A plant of one node with at most one drive and no coupling
/// (a vehicle on the road, a machine on a bench) takes a straight-line schedule; any other the
/// general one. Both call the same part functions.
#[inline(always)]
pub fn rhs<const KEEP: bool>(p: &Parts, h: &Held, x: &State, dx: &mut State, ev: &mut Eval) {
    match p.schedule {
        Schedule::Vehicle => rhs_single::<KEEP>(p, &VEHICLE_LAYOUT, h, x, dx, ev),
        Schedule::Single(l) => rhs_single::<KEEP>(p, &l, h, x, dx, ev),
        Schedule::General => rhs_general(p, h, x, dx, ev),
    }
}

/// One node, at most one drive, no coupling, at the offsets of `l`.
#[inline(always)]
fn rhs_single<const KEEP: bool>(
    p: &Parts,
    l: &SingleLayout,
    h: &Held,
    x: &State,
    dx: &mut State,
    ev: &mut Eval,
) {
    let n = &p.nodes[0];
    let v = node_speed(n, l.node, 0, x, h);
    if KEEP {
        ev.node_speed[0] = v;
    }
    let Some(d) = p.drives.first() else {
        if !matches!(n.kind, NodeKind::Vehicle(_)) {
            shaft_balance::<KEEP>(n, l.node, 0, v, 0.0, h, dx, ev);
        }
        return;
    };
    let w = v * d.gear / d.radius;
    let xd = [x[l.drive.state], x[l.drive.state + 1]];
    let de = match &p.bus {
        Some(bus) if l.on_bus => {
            let ss = store_state(l.bus, x);
            let ab = thevenin(bus, h, &ss);
            // The drive and the bus are solved together (a chopper's bus current does not depend
            // on the bus voltage).
            let (de, state) =
                d.drive.evaluate_on_bus(&xd, &h.cmd[0], w, |demand| settle(bus, h, &ss, ab, demand));
            store_terms::<KEEP>(bus, l.bus, &ss, ab, &state, dx, ev);
            de
        }
        _ => d.drive.evaluate(&xd, &h.cmd[0], w, 0.0),
    };
    if KEEP {
        ev.shaft_speed_radps[0] = w;
        ev.drive[0] = de;
    }
    drive_terms(l.on_bus, l.drive, &de, w, dx);
    match &n.kind {
        NodeKind::Vehicle(veh) => {
            let (f_pt, p_driveline) = driveline(veh, de.shaft_torque_nm, w, v);
            vehicle_balance::<KEEP>(l.node, veh, 0, v, f_pt, p_driveline, h, dx, ev);
        }
        _ => {
            let t = node_torque(d, de.shaft_torque_nm, v, dx);
            shaft_balance::<KEEP>(n, l.node, 0, v, t, h, dx, ev)
        }
    }
}

/// The vehicle on the road: the schedule of [`rhs_single`] with its parts resolved once per
/// step (no kind matches in the stages) and the offsets of [`VEHICLE_LAYOUT`].
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn rhs_vehicle<const KEEP: bool>(
    veh: &VehicleBody,
    bus: &BusPart,
    d: &DrivePart,
    h: &Held,
    x: &State,
    dx: &mut State,
    ev: &mut Eval,
) {
    let l = &VEHICLE_LAYOUT;
    let v = x[l.node.state].max(0.0);
    let w = v * d.gear / d.radius;
    let xd = [x[l.drive.state], x[l.drive.state + 1]];
    let ss = store_state(l.bus, x);
    let ab = thevenin(bus, h, &ss);
    let (de, state) = d.drive.evaluate_on_bus(&xd, &h.cmd[0], w, |demand| settle(bus, h, &ss, ab, demand));
    store_terms::<KEEP>(bus, l.bus, &ss, ab, &state, dx, ev);
    if KEEP {
        ev.node_speed[0] = v;
        ev.shaft_speed_radps[0] = w;
        ev.drive[0] = de;
    }
    drive_terms(true, l.drive, &de, w, dx);
    let (f_pt, p_driveline) = driveline(veh, de.shaft_torque_nm, w, v);
    vehicle_balance::<KEEP>(l.node, veh, 0, v, f_pt, p_driveline, h, dx, ev);
}

/// Any number of nodes, drives and couplings (within the plant's capacity).
fn rhs_general(p: &Parts, h: &Held, x: &State, dx: &mut State, ev: &mut Eval) {
    for (k, n) in p.nodes.iter().enumerate() {
        ev.node_speed[k] = node_speed(n, n.at(), k, x, h);
    }
    for (k, d) in p.drives.iter().enumerate() {
        ev.shaft_speed_radps[k] = ev.node_speed[d.node] * d.gear / d.radius;
    }

    // The drives on the bus: their demands summed, the bus settled, each evaluated at its voltage.
    if let Some(bus) = &p.bus {
        let ss = store_state(bus.at(), x);
        let ab = thevenin(bus, h, &ss);
        let (mut i_dc, mut p_dc, mut any_current) = (0.0, 0.0, false);
        for (k, d) in p.drives.iter().enumerate().filter(|(_, d)| d.on_bus) {
            let xd = [x[d.offset], x[d.offset + 1]];
            match d.drive.bus_demand(&xd, &h.cmd[k], ev.shaft_speed_radps[k]) {
                BusDemand::Current(i) => {
                    i_dc += i;
                    any_current = true;
                }
                BusDemand::Power(w) => p_dc += w,
            }
        }
        let state = if any_current {
            let mut b = current_demand(ab.0, ab.1, i_dc, h.auxiliary_w + p_dc);
            b.auxiliary_w = (b.auxiliary_w - p_dc).max(0.0);
            b
        } else {
            settle(bus, h, &ss, ab, BusDemand::Power(p_dc))
        };
        for (k, d) in p.drives.iter().enumerate().filter(|(_, d)| d.on_bus) {
            let xd = [x[d.offset], x[d.offset + 1]];
            ev.drive[k] = d.drive.evaluate(&xd, &h.cmd[k], ev.shaft_speed_radps[k], state.voltage_v);
        }
        store_terms::<true>(bus, bus.at(), &ss, ab, &state, dx, ev);
    }
    for (k, d) in p.drives.iter().enumerate() {
        if !d.on_bus {
            let xd = [x[d.offset], x[d.offset + 1]];
            ev.drive[k] = d.drive.evaluate(&xd, &h.cmd[k], ev.shaft_speed_radps[k], 0.0);
        }
        let de = ev.drive[k];
        drive_terms(d.on_bus, d.at(), &de, ev.shaft_speed_radps[k], dx);
    }

    // Couplings.
    for (k, c) in p.couplings.iter().enumerate() {
        let (wa, wb) = (ev.node_speed[c.a], ev.node_speed[c.b]);
        ev.coupling_torque_nm[k] = c.coupling.torque_nm(x[c.offset], wa, wb);
        dx[c.offset] = wa - wb;
        dx[c.energy] = c.coupling.loss_w(wa, wb);
    }

    // The torques on each node: couplings, drives, contacts; the torque at each merged wheel.
    let mut torque = [0.0; MAX_NODES];
    let mut wheel_torque = [0.0; MAX_CONTACTS];
    for (c, cp) in p.couplings.iter().enumerate() {
        torque[cp.a] -= ev.coupling_torque_nm[c];
        torque[cp.b] += ev.coupling_torque_nm[c];
    }
    for (j, d) in p.drives.iter().enumerate() {
        if !matches!(p.nodes[d.node].kind, NodeKind::Vehicle(_)) {
            let t = node_torque(d, ev.drive[j].shaft_torque_nm, ev.node_speed[d.node], dx);
            torque[d.node] += t;
            if let Some(c) = d.via_contact {
                wheel_torque[c] += t / p.contacts[c].contact.ratio();
            }
        }
    }
    for (c, cp) in p.contacts.iter().enumerate() {
        let k = &cp.contact;
        let (r_w, r_r) = (k.wheel_radius_m, k.roller_radius_m);
        let v_r = ev.node_speed[cp.roller] * r_r;
        match (&k.slip, cp.wheel) {
            (Some(law), Some(wheel)) => {
                let v_w = ev.node_speed[wheel] * r_w;
                let (f, f_rr) = (law.force_n(v_w, v_r), k.rolling_force_n(v_w));
                torque[wheel] -= (f + f_rr) * r_w;
                torque[cp.roller] += f * r_r;
                ev.contact[c] = ContactEval {
                    force_n: f,
                    slip: law.slip(v_w, v_r),
                    rolling_n: f_rr,
                    wheel_speed_radps: ev.node_speed[wheel],
                };
                dx[cp.energy] = f_rr * v_w;
                dx[cp.energy + 1] = f * (v_w - v_r);
            }
            _ => {
                let f_rr = k.rolling_force_n(v_r);
                torque[cp.roller] -= f_rr * r_r;
                // The traction force follows from the roller's acceleration (below).
                ev.contact[c] = ContactEval {
                    force_n: 0.0,
                    slip: 0.0,
                    rolling_n: f_rr,
                    wheel_speed_radps: ev.node_speed[cp.roller] * k.ratio(),
                };
                dx[cp.energy] = f_rr * v_r;
                dx[cp.energy + 1] = 0.0;
            }
        }
    }

    // Each node's balance.
    for (k, n) in p.nodes.iter().enumerate() {
        let v = ev.node_speed[k];
        match &n.kind {
            NodeKind::Vehicle(veh) => {
                // A coupling's torque acts at the wheel.
                let (mut f_pt, mut p_driveline) = (torque[k] / veh.body.wheel_radius_m, 0.0);
                for (j, _) in p.drives.iter().enumerate().filter(|(_, d)| d.node == k) {
                    let (f, loss) = driveline(veh, ev.drive[j].shaft_torque_nm, ev.shaft_speed_radps[j], v);
                    f_pt += f;
                    p_driveline += loss;
                }
                vehicle_balance::<true>(n.at(), veh, k, v, f_pt, p_driveline, h, dx, ev);
            }
            _ => shaft_balance::<true>(n, n.at(), k, v, torque[k], h, dx, ev),
        }
    }
    // Without slip, the wheel pushes the roller with what its torque leaves after accelerating
    // its own inertia: `F = (T_w − J_w·α_w)/r_w`, `α_w = α_r·r_r/r_w`.
    for (c, cp) in p.contacts.iter().enumerate() {
        let k = &cp.contact;
        if cp.wheel.is_none() {
            let alpha_w = ev.node_acceleration[cp.roller] * k.ratio();
            ev.contact[c].force_n = (wheel_torque[c] - k.wheel_inertia_kgm2 * alpha_w) / k.wheel_radius_m;
        }
    }
}

/// The state vector: a fixed capacity, of which a plant uses the first
/// [`super::Plant::state`]`.len()` slots; the rest stay 0.
pub type State = [f64; STATE_CAPACITY];

/// One classical RK4 step of `dt` with the inputs held; allocation-free (ADR 0006). Returns the
/// values at the start of the step (the first stage), for statistics, in `start`. The inner
/// stages form only the physical slots (the integrated energies feed nothing back); the update
/// covers every slot in use.
///
/// The formulas are the crate's one RK4 (`numeric::rk4::{stage, update}`, also behind
/// [`crate::sim::integrate::Rk4`]); the loop stays here because it walks the fixed `[f64; 40]`
/// in blocks of `LANES` slots and forms the inner stages over the physical slots only, which a
/// slice-generic stepper cannot. The vehicle-on-road schedule is one instance with its layout
/// constant ([`VEHICLE_LAYOUT`]): the loops' trip counts and every offset fold away.
#[inline]
pub fn rk4_step(
    p: &Parts,
    h: &Held,
    x: &mut State,
    k: &mut [State; 5],
    dt: f64,
    start: &mut Eval,
    scratch: &mut Eval,
) -> bool {
    let finite = match (p.schedule, &p.bus, p.drives.first(), &p.nodes[0].kind) {
        (Schedule::Vehicle, Some(bus), Some(d), NodeKind::Vehicle(veh)) => {
            let l = &VEHICLE_LAYOUT;
            rk4_with(&VehicleRhs { veh, bus, d, h }, (l.physical, l.total), x, k, dt, start, scratch)
        }
        (Schedule::Vehicle, ..) => {
            let l = &VEHICLE_LAYOUT;
            rk4_with(&SingleRhs { p, l, h }, (l.physical, l.total), x, k, dt, start, scratch)
        }
        (Schedule::Single(l), ..) => {
            rk4_with(&SingleRhs { p, l: &l, h }, (l.physical, l.total), x, k, dt, start, scratch)
        }
        (Schedule::General, ..) => {
            rk4_with(&GeneralRhs { p, h }, (p.n_physical, p.n), x, k, dt, start, scratch)
        }
    };
    p.clamp_states(x);
    finite
}

/// A right-hand side the RK4 stages call: `KEEP` for the first stage, whose values are kept.
pub(crate) trait Rhs {
    fn eval<const KEEP: bool>(&self, x: &State, dx: &mut State, ev: &mut Eval);
}

/// [`rhs_single`] at a layout.
struct SingleRhs<'a> {
    p: &'a Parts,
    l: &'a SingleLayout,
    h: &'a Held,
}

impl Rhs for SingleRhs<'_> {
    #[inline(always)]
    fn eval<const KEEP: bool>(&self, x: &State, dx: &mut State, ev: &mut Eval) {
        rhs_single::<KEEP>(self.p, self.l, self.h, x, dx, ev)
    }
}

/// [`rhs_vehicle`] with its parts resolved.
struct VehicleRhs<'a> {
    veh: &'a VehicleBody,
    bus: &'a BusPart,
    d: &'a DrivePart,
    h: &'a Held,
}

impl Rhs for VehicleRhs<'_> {
    #[inline(always)]
    fn eval<const KEEP: bool>(&self, x: &State, dx: &mut State, ev: &mut Eval) {
        rhs_vehicle::<KEEP>(self.veh, self.bus, self.d, self.h, x, dx, ev)
    }
}

/// [`rhs_general`].
struct GeneralRhs<'a> {
    p: &'a Parts,
    h: &'a Held,
}

impl Rhs for GeneralRhs<'_> {
    #[inline(always)]
    fn eval<const KEEP: bool>(&self, x: &State, dx: &mut State, ev: &mut Eval) {
        rhs_general(self.p, self.h, x, dx, ev)
    }
}

/// The RK4 stages of `f` over `n_physical` inner slots and `n` updated slots; returns whether
/// every physical state stayed finite (checked in the update, where the values pass anyway).
/// Plain loops over the slots in use: with the vehicle's constant layout their trip counts are
/// constants and they unroll.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn rk4_with<R: Rhs>(
    f: &R,
    (n_physical, n): (usize, usize),
    x: &mut State,
    k: &mut [State; 5],
    dt: f64,
    start: &mut Eval,
    scratch: &mut Eval,
) -> bool {
    let [k1, k2, k3, k4, y] = k;
    let (m, n) = (n_physical.min(STATE_CAPACITY), n.min(STATE_CAPACITY));
    f.eval::<true>(x, k1, start);
    for i in 0..m {
        y[i] = rk4::stage(x[i], 0.5 * dt, k1[i]);
    }
    f.eval::<false>(y, k2, scratch);
    for i in 0..m {
        y[i] = rk4::stage(x[i], 0.5 * dt, k2[i]);
    }
    f.eval::<false>(y, k3, scratch);
    for i in 0..m {
        y[i] = rk4::stage(x[i], dt, k3[i]);
    }
    f.eval::<false>(y, k4, scratch);
    let c = dt / 6.0;
    let mut finite = true;
    for i in 0..m {
        x[i] = rk4::update(x[i], c, k1[i], k2[i], k3[i], k4[i]);
        finite &= x[i].is_finite();
    }
    for i in m..n {
        x[i] = rk4::update(x[i], c, k1[i], k2[i], k3[i], k4[i]);
    }
    finite
}

/// One exponential-midpoint step of `dt` with the inputs held ([`super::exponential`]): the
/// windings' decay rates at the step's start from each drive, then the two stages on the same
/// right-hand sides (and the same vehicle-on-road instance) as [`rk4_step`]. Returns whether every
/// physical state stayed finite; the first stage's values go to `start`.
#[inline]
pub fn exp_midpoint_step(
    p: &Parts,
    h: &Held,
    x: &mut State,
    k: &mut [State; 5],
    dt: f64,
    start: &mut Eval,
    scratch: &mut Eval,
) -> bool {
    use super::exponential::{Winding, exp_midpoint_with};
    // The bus's Thevenin resistance at the step's start, seen by the drives on it.
    let b = p.bus.as_ref().map_or(0.0, |bus| thevenin(bus, h, &store_state(bus.at(), x)).1);
    let mut windings = [Winding::default(); 2 * MAX_DRIVES];
    let mut count = 0;
    for (j, d) in p.drives.iter().enumerate() {
        let xd = [x[d.offset], x[d.offset + 1]];
        let rates = d.drive.winding_rates_per_s(&xd, &h.cmd[j], if d.on_bus { b } else { 0.0 });
        for (w, rate) in rates.into_iter().enumerate() {
            // A winding slow against the step (|λh| < 0.01: 000's field, τ_f = 0.29 s) is no
            // stiffer than the speed: the midpoint rule is as good for it, and saves an `exp_m1`.
            if rate * dt < -0.01 && rate.is_finite() && count < windings.len() {
                windings[count] = Winding { slot: d.offset + w, rate_per_s: rate };
                count += 1;
            }
        }
    }
    let windings = &windings[..count];
    let finite = match (p.schedule, &p.bus, p.drives.first(), &p.nodes[0].kind) {
        (Schedule::Vehicle, Some(bus), Some(d), NodeKind::Vehicle(veh)) => {
            let l = &VEHICLE_LAYOUT;
            let f = VehicleRhs { veh, bus, d, h };
            exp_midpoint_with(&f, windings, (l.physical, l.total), x, k, dt, start, scratch)
        }
        (Schedule::Vehicle, ..) => {
            let l = &VEHICLE_LAYOUT;
            exp_midpoint_with(
                &SingleRhs { p, l, h },
                windings,
                (l.physical, l.total),
                x,
                k,
                dt,
                start,
                scratch,
            )
        }
        (Schedule::Single(l), ..) => {
            let f = SingleRhs { p, l: &l, h };
            exp_midpoint_with(&f, windings, (l.physical, l.total), x, k, dt, start, scratch)
        }
        (Schedule::General, ..) => {
            exp_midpoint_with(&GeneralRhs { p, h }, windings, (p.n_physical, p.n), x, k, dt, start, scratch)
        }
    };
    p.clamp_states(x);
    finite
}

/// A pack's sample, held over a step.
pub(crate) fn sample(pack: &crate::battery::Pack, soc: f64) -> StoreSample {
    let s: PackState = pack.state_at_soc(soc);
    StoreSample { pack: s, thevenin_v_ohm: pack.thevenin_v_ohm(&s) }
}
