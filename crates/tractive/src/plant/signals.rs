//! The plant's named inputs and outputs. Every name is `<part>.<signal>`; a bare `<signal>` names
//! it too where no other part has a signal of that name (`armature_voltage_v` on a bench with one
//! machine). Units are in the names, as in the files.

use super::eval::Eval;
use super::parts::{DriveMode, NodeKind, PlantBuilder, Store};
use super::{Channel, Plant, PlantError};
use crate::drive::Drive;
use crate::drive::terminals::TerminalMachine;
use crate::machines::dc::DcMachine;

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
    source: Source,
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

/// The winding currents' and voltages' names of a drive, `[first, second]` (`None`: unused).
fn winding_names(d: &Drive) -> ([Option<&'static str>; 2], [Option<&'static str>; 2]) {
    let dc = |m: &DcMachine| match m {
        DcMachine::SeparatelyExcited(_) => (
            [Some("armature_current_a"), Some("field_current_a")],
            [Some("armature_voltage_v"), Some("field_voltage_v")],
        ),
        DcMachine::Shunt(_) => {
            ([Some("armature_current_a"), Some("field_current_a")], [Some("voltage_v"), None])
        }
        DcMachine::Series(_) => ([Some("current_a"), None], [Some("voltage_v"), None]),
        DcMachine::PermanentMagnet(_) => {
            ([Some("armature_current_a"), None], [Some("armature_voltage_v"), None])
        }
    };
    match d {
        Drive::Map { .. } => ([None, None], [None, None]),
        Drive::Dc { q, .. } => dc(&q.machine),
        Drive::Terminals(t) => match t.as_ref() {
            TerminalMachine::Dc(m) => dc(m.as_ref()),
            TerminalMachine::Pmsm(_) => {
                ([Some("d_current_a"), Some("q_current_a")], [Some("d_voltage_v"), Some("q_voltage_v")])
            }
        },
        Drive::Pmsm { .. } => {
            ([Some("d_current_a"), Some("q_current_a")], [Some("d_voltage_v"), Some("q_voltage_v")])
        }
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
            let (currents, voltages) = winding_names(&d.drive);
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
                out(&p, "duty_1", Source::DriveDuty(k, 0));
                out(&p, "duty_2", Source::DriveDuty(k, 1));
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
            .map(|(full, short, src)| OutputSignal {
                column: if count(short) == 1 { short.clone() } else { full.clone() },
                unit: unit(short),
                name: full.clone(),
                source: *src,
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
