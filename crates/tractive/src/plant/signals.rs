//! The plant's named inputs and outputs. Every name is `<part>.<signal>`; a bare `<signal>` names
//! it too where no other part has a signal of that name (`armature_voltage_v` on a bench with one
//! machine). Units are in the names, as in the files.
//!
//! A recording ([`Plant::write_row`]) follows the simulator's one recording rule
//! (`docs/timeseries.md`, [`SignalKind`]): a row at `t_k` describes `(t_{k−1}, t_k]`; states at
//! `t_k`; a power that one of the plant's energy channels integrates as the interval's mean
//! `ΔE/Δt` (so `Σ P·Δt` over the rows is the ledger whatever the sampling); every other output
//! at the instant `t_k`.

use super::eval::Eval;
use super::parts::MAX_DRIVES;
use super::parts::{DriveMode, NodeKind, PlantBuilder, Store};
use super::{Channel, Plant, PlantError, State};
use crate::drive::Drive;
use crate::sim::SignalKind;

/// Where an output's value comes from.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Source {
    Time,
    BusCurrent,
    BusVoltage,
    StoreEmf,
    BusPower,
    Auxiliary,
    Soc,
    DriveSpeed(usize),
    DriveTorque(usize),
    DriveShaftTorque(usize),
    DriveFriction(usize),
    DriveCurrent(usize, usize),
    DriveVoltage(usize, usize),
    DriveElectrical(usize),
    DriveDcPower(usize),
    DriveMotorLoss(usize),
    DriveConverterLoss(usize),
    DriveDuty(usize, usize),
    DriveShaftPower(usize),
    NodeSpeed(usize),
    NodeAcceleration(usize),
    NodeBearingFriction(usize),
    NodeLoad(usize),
    NodeSourceTorque(usize),
    VehicleForce(u8),
    CouplingTorque(usize),
    CouplingTwist(usize),
    ContactForce(usize),
    ContactSlip(usize),
    ContactRolling(usize),
    ContactWheelSpeed(usize),
}

/// One named output.
#[derive(Debug, Clone, PartialEq)]
pub struct OutputSignal {
    /// `<part>.<signal>`.
    pub name: String,
    /// The short name a recording uses: the bare signal where it is unique, else the full one.
    pub column: String,
    /// Unit, as in the name's suffix.
    pub unit: &'static str,
    /// What its value at a recorded row stands for ([`Plant::write_row`]).
    pub kind: SignalKind,
    source: Source,
    mean: Option<ChannelSum>,
}

/// A power as its energy channels count it: `Σ sign·E[slot]`, less the magnetic energy of drive
/// `less_stored_of` (the shaft power of a drive: what its terminals took, less its losses and
/// what its windings now hold), J.
#[derive(Debug, Clone, Copy, PartialEq)]
struct ChannelSum {
    terms: [(usize, f64); 5],
    len: usize,
    less_stored_of: Option<usize>,
}

impl ChannelSum {
    fn of(terms: &[(usize, f64)], less_stored_of: Option<usize>) -> Self {
        let mut t = [(0, 0.0); 5];
        t[..terms.len()].copy_from_slice(terms);
        Self { terms: t, len: terms.len(), less_stored_of }
    }

    fn with(self, more: (usize, f64), less_stored_of: Option<usize>) -> Self {
        let mut c = Self { less_stored_of, ..self };
        c.terms[c.len] = more;
        c.len += 1;
        c
    }

    /// The energy it counts, J, at state `x` with the drives' magnetic energies `stored_j`.
    fn energy_j(&self, x: &State, stored_j: &[f64; MAX_DRIVES]) -> f64 {
        let e: f64 = self.terms[..self.len].iter().map(|(k, sign)| sign * x[*k]).sum();
        e - self.less_stored_of.map_or(0.0, |k| stored_j[k])
    }
}

/// The plant at a recorded row: the interval means of the next row are taken from it
/// ([`Plant::write_row`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RowMark {
    time_s: f64,
    x: State,
    stored_j: [f64; MAX_DRIVES],
}

impl Plant {
    /// The mark of the present state (take it at the first row).
    pub fn row_mark(&self) -> RowMark {
        let mut stored_j = [0.0; MAX_DRIVES];
        for (k, d) in self.parts.drives.iter().enumerate() {
            stored_j[k] = d.drive.stored_energy_j(&[self.x[d.offset], self.x[d.offset + 1]]);
        }
        RowMark { time_s: self.time_s, x: self.x, stored_j }
    }

    /// Every output into `out` (length [`Self::outputs`]`.len()`) by the recording rule: the
    /// powers an energy channel integrates ([`SignalKind::Mean`]) as their mean since `mark`
    /// (0 when no time has passed: the first row), everything else at the present instant
    /// (as [`Self::write_outputs`]); `mark` then moves here.
    pub fn write_row(&self, mark: &mut RowMark, out: &mut [f64]) {
        let ev = self.evaluate();
        let now = self.row_mark();
        let span = now.time_s - mark.time_s;
        for (o, s) in out.iter_mut().zip(&self.signals.outputs) {
            *o = match &s.mean {
                None => s.value(&ev, self),
                Some(_) if span <= 0.0 => 0.0,
                Some(c) => (c.energy_j(&now.x, &now.stored_j) - c.energy_j(&mark.x, &mark.stored_j)) / span,
            };
        }
        *mark = now;
    }
}

impl OutputSignal {
    /// The value at an instant.
    #[inline]
    pub(crate) fn value(&self, ev: &Eval, p: &Plant) -> f64 {
        use Source::*;
        match self.source {
            Time => p.time_s,
            BusCurrent => ev.bus.current_a,
            BusVoltage => ev.bus.voltage_v,
            StoreEmf => ev.bus.source_v,
            BusPower => ev.bus.voltage_v * ev.bus.current_a,
            Auxiliary => ev.bus.auxiliary_w,
            Soc => p.soc(),
            DriveSpeed(k) => ev.shaft_speed_radps[k],
            DriveTorque(k) => ev.drive[k].electromagnetic_torque_nm,
            DriveShaftTorque(k) => ev.drive[k].shaft_torque_nm,
            DriveFriction(k) => ev.drive[k].friction_torque_nm,
            DriveCurrent(k, j) => ev.drive[k].current_a[j],
            DriveVoltage(k, j) => ev.drive[k].terminal_voltage_v[j],
            DriveElectrical(k) => ev.drive[k].electrical_power_w,
            DriveDcPower(k) => ev.drive[k].dc_power_w,
            DriveMotorLoss(k) => ev.drive[k].motor_loss_w,
            DriveConverterLoss(k) => ev.drive[k].converter_loss_w,
            DriveDuty(k, j) => p.parts.drives[k].cmd.duty[j],
            DriveShaftPower(k) => ev.drive[k].shaft_torque_nm * ev.shaft_speed_radps[k],
            NodeSpeed(k) => ev.node_speed[k],
            NodeAcceleration(k) => ev.node_acceleration[k],
            NodeBearingFriction(k) => ev.shaft[k].friction_torque_nm,
            NodeLoad(k) => ev.shaft[k].load_torque_nm,
            NodeSourceTorque(k) => ev.shaft[k].source_torque_nm,
            VehicleForce(f) => {
                let v = &ev.vehicle;
                match f {
                    0 => v.forces.rolling_n,
                    1 => v.forces.aero_n,
                    2 => v.forces.grade_n,
                    3 => v.powertrain_force_n,
                    _ => v.brake_force_n,
                }
            }
            CouplingTorque(k) => ev.coupling_torque_nm[k],
            CouplingTwist(k) => p.x[p.parts.couplings[k].offset],
            ContactForce(k) => ev.contact[k].force_n,
            ContactSlip(k) => ev.contact[k].slip,
            ContactRolling(k) => ev.contact[k].rolling_n,
            ContactWheelSpeed(k) => ev.contact[k].wheel_speed_radps,
        }
    }
}

/// The names of a plant's inputs, outputs, states and ledger.
#[derive(Debug, Clone, Default)]
pub(crate) struct Signals {
    inputs: Vec<(String, Option<String>, f64, bool)>,
    pub outputs: Vec<OutputSignal>,
    pub state_names: Vec<String>,
    pub ledger: Vec<(String, Channel, usize)>,
}

/// The energy channels that integrate a power output, where some do: the bus's terminal power
/// and auxiliaries; a drive's losses; its DC power and electrical power where it is the only
/// drive on the bus (or is fed at its terminals); its shaft power as electrical power less
/// losses less its windings' energy. `None`: no channel holds it (recorded at the instant).
fn mean_of(b: &PlantBuilder, src: Source) -> Option<ChannelSum> {
    // A store's channels: internal, internal discharge, loss, stored, discharge, regen, auxiliary.
    let bus = b.bus.as_ref().map(|bus| bus.energy);
    let alone = b.drives.iter().filter(|d| d.on_bus).count() == 1;
    let drive = |k: usize| &b.drives[k];
    let dc = |k: usize| {
        let d = drive(k);
        bus.filter(|_| d.on_bus && alone)
            .map(|e| ChannelSum::of(&[(e + 4, 1.0), (e + 5, -1.0), (e + 6, -1.0)], None))
    };
    // A drive's channels: converter loss (or, at its terminals, the supplies' input), motor loss,
    // motor regeneration.
    let electrical = |k: usize| {
        let d = drive(k);
        if d.on_bus {
            dc(k).map(|c| c.with((d.energy, -1.0), None))
        } else {
            Some(ChannelSum::of(&[(d.energy, 1.0)], None))
        }
    };
    match src {
        Source::BusPower => bus.map(|e| ChannelSum::of(&[(e + 4, 1.0), (e + 5, -1.0)], None)),
        Source::Auxiliary => bus.map(|e| ChannelSum::of(&[(e + 6, 1.0)], None)),
        Source::DriveMotorLoss(k) => Some(ChannelSum::of(&[(drive(k).energy + 1, 1.0)], None)),
        Source::DriveConverterLoss(k) => {
            drive(k).on_bus.then(|| ChannelSum::of(&[(drive(k).energy, 1.0)], None))
        }
        Source::DriveDcPower(k) => dc(k),
        Source::DriveElectrical(k) => electrical(k),
        Source::DriveShaftPower(k) => electrical(k).map(|c| c.with((drive(k).energy + 1, -1.0), Some(k))),
        _ => None,
    }
}

/// The kind of an output no energy channel integrates.
fn kind_of(b: &PlantBuilder, src: Source) -> SignalKind {
    use Source::*;
    match src {
        NodeSpeed(k) if matches!(b.nodes[k].kind, NodeKind::SpeedSource) => SignalKind::Held,
        Time | Soc | NodeSpeed(_) | DriveSpeed(_) | DriveCurrent(..) | CouplingTwist(_) => SignalKind::State,
        DriveDuty(..) => SignalKind::Held,
        _ => SignalKind::Flow,
    }
}

fn unit(name: &str) -> &'static str {
    for (suffix, unit) in [
        ("_radps2", "rad/s²"),
        ("_radps", "rad/s"),
        ("_mps2", "m/s²"),
        ("_mps", "m/s"),
        ("_nm", "N·m"),
        ("_a", "A"),
        ("_v", "V"),
        ("_w", "W"),
        ("_n", "N"),
        ("_rad", "rad"),
        ("_s", "s"),
    ] {
        if name.ends_with(suffix) {
            return unit;
        }
    }
    "1"
}

impl Signals {
    /// Gives every part its input slots, and names the outputs and states.
    pub fn assign(b: &mut PlantBuilder, ledger: Vec<(String, Channel, usize)>) -> Result<Self, PlantError> {
        let mut s = Signals { ledger, ..Default::default() };
        // Slot 0: a constant zero, read by inputs a part does not have.
        s.inputs.push((String::new(), None, 0.0, false));
        let input = |s: &mut Signals, part: &str, name: &str, default: f64, nan: bool| {
            s.inputs.push((format!("{part}.{name}"), Some(name.to_owned()), default, nan));
            s.inputs.len() - 1
        };
        let mut states: Vec<(usize, String)> = Vec::new();
        let mut outputs: Vec<(String, String, Source)> =
            vec![("time_s".into(), "time_s".into(), Source::Time)];
        let mut out = |part: &str, name: &str, src: Source| {
            outputs.push((format!("{part}.{name}"), name.to_owned(), src))
        };

        for (k, n) in b.nodes.iter_mut().enumerate() {
            let p = n.name.clone();
            match &n.kind {
                NodeKind::Vehicle(_) => {
                    n.inputs = [
                        input(&mut s, &p, "grade_rad", 0.0, false),
                        input(&mut s, &p, "friction_brake_torque_nm", 0.0, false),
                    ];
                    states.push((n.offset, format!("{p}.speed_mps")));
                    out(&p, "speed_mps", Source::NodeSpeed(k));
                    out(&p, "acceleration_mps2", Source::NodeAcceleration(k));
                    out(&p, "force_rolling_n", Source::VehicleForce(0));
                    out(&p, "force_aero_n", Source::VehicleForce(1));
                    out(&p, "force_grade_n", Source::VehicleForce(2));
                    out(&p, "force_powertrain_n", Source::VehicleForce(3));
                    out(&p, "force_friction_brake_n", Source::VehicleForce(4));
                }
                NodeKind::Shaft { .. } => {
                    n.inputs = [input(&mut s, &p, "load_torque_nm", 0.0, false), 0];
                    states.push((n.offset, format!("{p}.speed_radps")));
                    out(&p, "speed_radps", Source::NodeSpeed(k));
                    out(&p, "acceleration_radps2", Source::NodeAcceleration(k));
                    out(&p, "load_torque_nm", Source::NodeLoad(k));
                    out(&p, "bearing_friction_torque_nm", Source::NodeBearingFriction(k));
                }
                NodeKind::SpeedSource => {
                    n.inputs = [input(&mut s, &p, "speed_radps", 0.0, false), 0];
                    out(&p, "speed_radps", Source::NodeSpeed(k));
                    out(&p, "source_torque_nm", Source::NodeSourceTorque(k));
                }
            }
        }
        for (k, d) in b.drives.iter_mut().enumerate() {
            let p = d.name.clone();
            let i = &mut d.inputs;
            match &d.mode {
                DriveMode::Torque => i.torque_ref = input(&mut s, &p, "torque_ref_nm", 0.0, false),
                DriveMode::Current => {
                    for (j, c) in d.drive.current_inputs().unwrap_or_default().iter().enumerate() {
                        if let Some((name, default, nan)) = c {
                            i.current_ref[j] = input(&mut s, &p, name, *default, *nan);
                        }
                    }
                }
                DriveMode::Speed { .. } => i.speed_ref = input(&mut s, &p, "speed_ref_radps", 0.0, false),
                DriveMode::Voltage => {
                    if let Drive::Terminals(t) = &d.drive {
                        for (j, v) in t.voltage_inputs().iter().enumerate() {
                            if let Some(v) = v {
                                i.voltage[j] = input(&mut s, &p, v, 0.0, false);
                            }
                        }
                    }
                }
            }
            if d.on_bus {
                i.throttle = input(&mut s, &p, "throttle", 0.0, false);
                i.brake = input(&mut s, &p, "brake", 0.0, false);
                i.torque_max = input(&mut s, &p, "torque_max_nm", f64::NAN, true);
                i.torque_min = input(&mut s, &p, "torque_min_nm", f64::NAN, true);
                i.bus_power_max = input(&mut s, &p, "bus_power_discharge_max_w", f64::NAN, true);
                i.bus_power_min = input(&mut s, &p, "bus_power_charge_max_w", f64::NAN, true);
            }
            let (currents, voltages) = d.drive.winding_names();
            states.push((d.offset, format!("{p}.{}", currents[0].unwrap_or("state_1"))));
            states.push((d.offset + 1, format!("{p}.{}", currents[1].unwrap_or("state_2"))));
            out(&p, "motor_speed_radps", Source::DriveSpeed(k));
            out(&p, "torque_nm", Source::DriveTorque(k));
            out(&p, "shaft_torque_nm", Source::DriveShaftTorque(k));
            out(&p, "friction_torque_nm", Source::DriveFriction(k));
            for j in 0..2 {
                if let Some(c) = currents[j] {
                    out(&p, c, Source::DriveCurrent(k, j));
                }
                if let Some(v) = voltages[j] {
                    out(&p, v, Source::DriveVoltage(k, j));
                }
            }
            out(&p, "power_shaft_w", Source::DriveShaftPower(k));
            out(&p, "power_electrical_w", Source::DriveElectrical(k));
            out(&p, "power_motor_loss_w", Source::DriveMotorLoss(k));
            if d.on_bus {
                out(&p, "power_dc_w", Source::DriveDcPower(k));
                out(&p, "power_converter_loss_w", Source::DriveConverterLoss(k));
                for (j, name) in d.drive.duty_names().iter().enumerate() {
                    if let Some(name) = name {
                        out(&p, name, Source::DriveDuty(k, j));
                    }
                }
            }
        }
        if let Some(bus) = &b.bus {
            let p = bus.name.clone();
            if !matches!(bus.store, Store::Ideal { .. }) {
                states.push((bus.offset, format!("{p}.soc")));
                states.push((bus.offset + 1, format!("{p}.rc_1_v")));
                states.push((bus.offset + 2, format!("{p}.rc_2_v")));
                out(&p, "soc", Source::Soc);
            }
            out(&p, "current_a", Source::BusCurrent);
            out(&p, "voltage_v", Source::BusVoltage);
            out(&p, "source_voltage_v", Source::StoreEmf);
            out(&p, "power_w", Source::BusPower);
            out(&p, "power_auxiliary_w", Source::Auxiliary);
        }
        for (k, c) in b.couplings.iter().enumerate() {
            states.push((c.offset, format!("{}.twist_rad", c.name)));
            out(&c.name, "torque_nm", Source::CouplingTorque(k));
            out(&c.name, "twist_rad", Source::CouplingTwist(k));
        }
        for (k, c) in b.contacts.iter().enumerate() {
            out(&c.name, "force_n", Source::ContactForce(k));
            out(&c.name, "slip", Source::ContactSlip(k));
            out(&c.name, "rolling_force_n", Source::ContactRolling(k));
            out(&c.name, "wheel_speed_radps", Source::ContactWheelSpeed(k));
        }
        // Names must be unique.
        let mut seen = std::collections::HashSet::new();
        for (full, _, _) in &outputs {
            if !seen.insert(full.clone()) {
                return Err(PlantError::Assembly(format!(
                    "two parts give the output `{full}`: name the parts apart"
                )));
            }
        }
        let count = |short: &str| outputs.iter().filter(|(_, s, _)| s == short).count();
        s.outputs = outputs
            .iter()
            .map(|(full, short, src)| {
                let mean = mean_of(b, *src);
                OutputSignal {
                    column: if count(short) == 1 { short.clone() } else { full.clone() },
                    unit: unit(short),
                    name: full.clone(),
                    kind: if mean.is_some() { SignalKind::Mean } else { kind_of(b, *src) },
                    source: *src,
                    mean,
                }
            })
            .collect();
        states.sort_by_key(|(o, _)| *o);
        s.state_names = states.into_iter().map(|(_, n)| n).collect();
        Ok(s)
    }

    /// The inputs' default values (limits: NaN, "not set").
    pub fn defaults(&self) -> Vec<f64> {
        self.inputs.iter().map(|i| i.2).collect()
    }

    /// Whether input `k` accepts NaN ("not set").
    pub fn accepts_nan(&self, k: usize) -> bool {
        self.inputs[k].3
    }

    /// Input `k`'s full name.
    pub fn input_name(&self, k: usize) -> &str {
        &self.inputs[k].0
    }

    /// The inputs' full names.
    pub fn input_names(&self) -> Vec<&str> {
        self.inputs.iter().skip(1).map(|i| i.0.as_str()).collect()
    }

    /// The slot of an input, by full name or a unique bare name.
    pub fn input(&self, name: &str) -> Result<usize, PlantError> {
        if let Some(k) = self.inputs.iter().skip(1).position(|i| i.0 == name) {
            return Ok(k + 1);
        }
        let bare: Vec<usize> =
            (1..self.inputs.len()).filter(|&k| self.inputs[k].1.as_deref() == Some(name)).collect();
        match bare.as_slice() {
            [k] => Ok(*k),
            _ => {
                Err(PlantError::UnknownInput { name: name.into(), available: self.input_names().join(", ") })
            }
        }
    }

    /// The index of an output, by full name or column name.
    pub fn output(&self, name: &str) -> Result<usize, PlantError> {
        self.outputs.iter().position(|o| o.name == name || o.column == name).ok_or_else(|| {
            PlantError::UnknownOutput {
                name: name.into(),
                available: self.outputs.iter().map(|o| o.column.as_str()).collect::<Vec<_>>().join(", "),
            }
        })
    }
}

impl crate::sim::state_bytes::Visit for RowMark {
    fn visit(&mut self, v: &mut dyn crate::sim::state_bytes::Visitor) {
        crate::sim::state_bytes::fields!(v, self, time_s, x, stored_j);
    }
}
