//! The driver and the VCU as a co-simulation slave ([`crate::cosim::Slave`]): a drive cycle, the
//! vehicle's driver (004 PI + anticipative, or another `[driver]`) and its VCU (004 eq. 2, the
//! regen/friction split) — what [`super::Dynamic`] runs at each vehicle-control update, with the
//! vehicle's state coming in as inputs instead of read from a plant.
//!
//! A discrete controller: `do_step(t, h)` samples its inputs and the cycle at `t`, updates the
//! driver over the `h` its last output was held, and holds the new pedals and torque request as
//! its outputs until the next step. Under a Jacobi master the loop vehicle → driver → vehicle
//! therefore has one exchange step of delay (`docs/xil.md`).
//!
//! Inputs: `speed_mps` (m/s), `torque_max_nm` and `torque_min_nm` (N*m, the drive's limits now),
//! `soc` (1). Outputs: `torque_request_nm` (N*m at the motor shaft), `friction_brake_torque_nm`
//! (N*m at the wheels), `throttle`, `brake` (1), `grade_rad` (the cycle's grade at `t`),
//! `speed_ref_mps` (the cycle's speed at `t`).

use super::{DriverReference, DynamicParts, driver_inputs};
use crate::control::driver::{DriverState, PedalReversals};
use crate::control::{Driver, Vcu, VcuInputs};
use crate::cosim::{SignalSpec, Slave, SlaveError};
use crate::cycle::{Cursor, DriveCycle};
use crate::vehicle::Vehicle;

/// What a [`super::VehicleSlave`] named `vehicle` feeds back to a [`DriverSlave`] named
/// `driver`: its speed, the drive's torque limits now, and the SOC, as `(from, to)`.
pub const VEHICLE_TO_DRIVER: [(&str, &str); 4] = [
    ("vehicle.speed_mps", "driver.speed_mps"),
    ("vehicle.torque_max_nm", "driver.torque_max_nm"),
    ("vehicle.torque_min_nm", "driver.torque_min_nm"),
    ("vehicle.soc", "driver.soc"),
];

/// The driver's pedals, friction brake and the cycle's grade to the vehicle, as `(from, to)`:
/// every driver output the vehicle takes but the torque request, which a bench in the loop
/// (004) takes instead ([`DRIVER_TORQUE_TO_VEHICLE`] when the vehicle takes it itself).
pub const DRIVER_TO_VEHICLE: [(&str, &str); 4] = [
    ("driver.friction_brake_torque_nm", "vehicle.friction_brake_torque_nm"),
    ("driver.throttle", "vehicle.throttle"),
    ("driver.brake", "vehicle.brake"),
    ("driver.grade_rad", "vehicle.grade_rad"),
];

/// The driver's torque request straight to the vehicle's drive.
pub const DRIVER_TORQUE_TO_VEHICLE: [(&str, &str); 1] =
    [("driver.torque_request_nm", "vehicle.torque_request_nm")];

const SPEED: usize = 0;
const TORQUE_MAX: usize = 1;
const TORQUE_MIN: usize = 2;
const SOC: usize = 3;

/// A cursor's position in the cycle's columns, kept between steps.
#[derive(Debug, Clone, Copy, Default)]
struct Segments {
    speed: usize,
    preview: usize,
    grade: usize,
}

/// Cycle + driver + VCU as a slave.
#[derive(Debug, Clone)]
pub struct DriverSlave {
    name: String,
    vehicle: Vehicle,
    cycle: DriveCycle,
    driver: Driver,
    vcu: Vcu,
    state: DriverState,
    seg: Segments,
    reversals: PedalReversals,
    inputs: Vec<SignalSpec>,
    outputs: Vec<SignalSpec>,
    input: [f64; 4],
    output: [f64; 6],
}

impl DriverSlave {
    /// The vehicle's driver and VCU (`parts`, from [`Vehicle::dynamic_parts`]) on `cycle`.
    pub fn new(name: &str, vehicle: Vehicle, parts: DynamicParts, cycle: DriveCycle) -> Self {
        let v0 = cycle.speed_mps()[0];
        let s = |n: &str, u: &str| SignalSpec::new(n, u);
        let mut me = Self {
            name: name.to_owned(),
            state: parts.driver.initial_state(v0),
            driver: parts.driver,
            vcu: parts.vcu,
            seg: Segments::default(),
            reversals: PedalReversals::default(),
            inputs: vec![
                s("speed_mps", "m/s"),
                s("torque_max_nm", "N*m"),
                s("torque_min_nm", "N*m"),
                s("soc", "1"),
            ],
            outputs: vec![
                s("torque_request_nm", "N*m"),
                s("friction_brake_torque_nm", "N*m"),
                s("throttle", "1"),
                s("brake", "1"),
                s("grade_rad", "rad"),
                s("speed_ref_mps", "m/s"),
            ],
            input: [0.0; 4],
            output: [0.0; 6],
            vehicle,
            cycle,
        };
        me.output[4] = me.cycle.grade_rad()[0];
        me.output[5] = v0;
        me
    }

    /// The cycle.
    pub fn cycle(&self) -> &DriveCycle {
        &self.cycle
    }

    /// Pedal reversals so far.
    pub fn reversals(&self) -> PedalReversals {
        self.reversals
    }
}

impl Slave for DriverSlave {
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
        let c = &self.cycle;
        let (t, v, g) = (c.time_s(), c.speed_mps(), c.grade_rad());
        let mut speed = Cursor::resume(t, v, self.seg.speed);
        let mut preview = Cursor::resume(t, v, self.seg.preview);
        let mut grade = Cursor::resume(t, g, self.seg.grade);
        let reference = DriverReference {
            time_s: t_s,
            v_ref: speed.at(t_s),
            v_preview: preview.at(t_s + self.driver.preview_s()),
            grade_rad: grade.at(t_s),
        };
        self.seg = Segments { speed: speed.segment(), preview: preview.segment(), grade: grade.segment() };
        let limits = (self.input[TORQUE_MAX], self.input[TORQUE_MIN]);
        let inputs = driver_inputs(&self.vehicle, &reference, self.input[SPEED], limits);
        // The driver integrates over the time its output is held: one step (fixed master step).
        let (state, pedals) = self.driver.update(&self.state, &inputs, h_s);
        self.state = state;
        self.reversals = self.reversals.record(&pedals);
        let req = self.vcu.split(
            pedals.throttle,
            pedals.brake,
            &VcuInputs {
                speed_mps: self.input[SPEED],
                soc: self.input[SOC],
                max_motor_torque_nm: limits.0,
                min_motor_torque_nm: limits.1,
            },
        );
        self.output = [
            req.motor_torque_nm,
            req.friction_brake_torque_nm,
            pedals.throttle,
            pedals.brake,
            reference.grade_rad,
            reference.v_ref,
        ];
        Ok(())
    }

    fn output(&self, i: usize) -> f64 {
        self.output.get(i).copied().unwrap_or(f64::NAN)
    }
}
