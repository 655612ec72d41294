//! The vehicle on the road as a co-simulation slave ([`crate::cosim::Slave`]): the plant of
//! [`vehicle_plant`] — battery on the DC bus, the drive of the vehicle's machine under its own
//! controller, the body on the road — without its driver and VCU. It takes the VCU's outputs as
//! inputs and gives what the driver and the VCU read back: speed, the drive's torque limits and
//! the state of charge. Everything the [`super::Dynamic`] simulation does at a vehicle-control
//! update besides the driver and the VCU happens at the start of each `do_step`: the drive's
//! torque limits (with adhesion) and the battery's power limits are written to the plant, as
//! `Dynamic` writes them (`drive_torque_limits_nm`, the same margins).
//!
//! A step of `h` is taken as `ceil(h / plant_step_s)` equal RK4 steps with the inputs held.
//!
//! Inputs: `torque_request_nm` (N*m, at the motor shaft), `friction_brake_torque_nm` (N*m, at
//! the wheels), `throttle` and `brake` (1, the pedals, for drives that read them), `grade_rad`.
//! Outputs: `speed_mps`, `torque_max_nm`, `torque_min_nm` (N*m, the limits for the next
//! request), `soc` (1), `distance_m`, `motor_torque_nm` (N*m, the shaft torque at the last
//! step's start), `battery_power_w` (W, terminal power at the last step's start, discharge
//! positive).

use super::{Wiring, drive_torque_limits_nm, vehicle_plant};
use crate::cosim::{SignalSpec, Slave, SlaveError};
use crate::params::{self, ParamError};
use crate::plant::{Plant, PlantError};
use crate::vehicle::Vehicle;

/// Input indices.
const TORQUE_REQUEST: usize = 0;
const FRICTION_BRAKE: usize = 1;
const THROTTLE: usize = 2;
const BRAKE: usize = 3;
const GRADE: usize = 4;
const INPUTS: usize = 5;

/// The vehicle-on-road plant as a slave.
#[derive(Debug, Clone)]
pub struct VehicleSlave {
    name: String,
    vehicle: Vehicle,
    plant: Plant,
    slots: Wiring,
    inputs: Vec<SignalSpec>,
    outputs: Vec<SignalSpec>,
    input: [f64; INPUTS],
    output: [f64; 7],
    plant_step_s: f64,
}

impl VehicleSlave {
    /// The vehicle at rest at `t = 0`, SOC `soc0` (default: the battery's), stepped by RK4 steps
    /// of at most `plant_step_s`, s (shortened to what the drive's windings allow).
    pub fn new(
        name: &str,
        vehicle: Vehicle,
        soc0: Option<f64>,
        plant_step_s: f64,
    ) -> Result<Self, PlantError> {
        params::within("plant_step_s", plant_step_s, 1e-7, 1.0)?;
        let battery = vehicle.battery.initial_state(soc0)?;
        let mut plant = vehicle_plant(&vehicle, soc0)?;
        plant.set_bus_voltage_measurement(vehicle.battery.open_circuit_voltage_v(&battery));
        let slots = Wiring::of(&plant)?;
        let plant_step_s = plant_step_s.min(plant.drive(0).recommended_dt_s());
        let s = |n: &str, u: &str| SignalSpec::new(n, u);
        let mut me = Self {
            name: name.to_owned(),
            inputs: vec![
                s("torque_request_nm", "N*m"),
                s("friction_brake_torque_nm", "N*m"),
                s("throttle", "1"),
                s("brake", "1"),
                s("grade_rad", "rad"),
            ],
            outputs: vec![
                s("speed_mps", "m/s"),
                s("torque_max_nm", "N*m"),
                s("torque_min_nm", "N*m"),
                s("soc", "1"),
                s("distance_m", "m"),
                s("motor_torque_nm", "N*m"),
                s("battery_power_w", "W"),
            ],
            input: [0.0; INPUTS],
            output: [0.0; 7],
            vehicle,
            plant,
            slots,
            plant_step_s,
        };
        me.refresh_outputs(0.0);
        Ok(me)
    }

    /// Sets time and speed before the first step (a cycle that starts moving).
    pub fn reset_motion(&mut self, time_s: f64, speed_mps: f64) {
        self.plant.set_initial_motion(time_s, 0, speed_mps);
        self.refresh_outputs(0.0);
    }

    /// The plant (state, ledger, outputs by name).
    pub fn plant(&self) -> &Plant {
        &self.plant
    }

    /// The vehicle.
    pub fn vehicle(&self) -> &Vehicle {
        &self.vehicle
    }

    /// The RK4 step taken inside a slave step, s (at most).
    pub fn plant_step_s(&self) -> f64 {
        self.plant_step_s
    }

    fn refresh_outputs(&mut self, distance_m: f64) {
        let ((t_max, t_min), _) = drive_torque_limits_nm(&self.vehicle, &self.plant, self.input[GRADE]);
        let start = self.plant.step_start();
        self.output = [
            self.plant.node_speed(0),
            t_max,
            t_min,
            self.plant.soc(),
            distance_m,
            start.drive[0].shaft_torque_nm,
            start.bus.current_a * start.bus.voltage_v,
        ];
    }

    fn set(&mut self, slot: usize, v: f64, t_s: f64) -> Result<(), SlaveError> {
        self.plant.set_input_at(slot, v).map_err(|e| self.model_error(t_s, e))
    }

    fn model_error(&self, t_s: f64, e: impl std::fmt::Display) -> SlaveError {
        SlaveError::Model { slave: self.name.clone(), time_s: t_s, message: e.to_string() }
    }
}

impl Slave for VehicleSlave {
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
        if !(h_s > 0.0 && h_s.is_finite()) {
            return Err(
                self.model_error(t_s, ParamError::invalid("h_s", format!("step {h_s} s must be > 0")))
            );
        }
        let n = (h_s / self.plant_step_s).ceil().max(1.0);
        let dt = h_s / n;
        let grade = self.input[GRADE];
        let ((t_max, t_min), _) = drive_torque_limits_nm(&self.vehicle, &self.plant, grade);
        // As `Dynamic` does at a vehicle-control update: the battery's limits with a margin.
        let aux_w = self.plant.auxiliary_power_w(self.plant.time_s() + 0.5 * dt);
        let (max_dis, max_chg) = self.plant.store_power_limits_w();
        let sl = self.slots;
        let inp = self.input;
        self.set(sl.torque_ref, inp[TORQUE_REQUEST], t_s)?;
        self.set(sl.friction_brake, inp[FRICTION_BRAKE], t_s)?;
        self.set(sl.throttle, inp[THROTTLE], t_s)?;
        self.set(sl.brake, inp[BRAKE], t_s)?;
        self.set(sl.grade, grade, t_s)?;
        self.set(sl.torque_max, t_max, t_s)?;
        self.set(sl.torque_min, t_min, t_s)?;
        self.set(sl.bus_power_max, ((max_dis - aux_w) * 0.999).max(0.0), t_s)?;
        self.set(sl.bus_power_min, ((max_chg + aux_w) * 0.999).max(0.0), t_s)?;
        let mut distance = self.output[4];
        for _ in 0..n as u64 {
            let v0 = self.plant.node_speed(0);
            self.plant.step(dt).map_err(|e| self.model_error(t_s, e))?;
            distance += 0.5 * (v0 + self.plant.node_speed(0)) * dt;
        }
        self.refresh_outputs(distance);
        Ok(())
    }

    fn output(&self, i: usize) -> f64 {
        self.output.get(i).copied().unwrap_or(f64::NAN)
    }
}
