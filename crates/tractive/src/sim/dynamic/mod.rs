//! The dynamic (causal, forward) simulation of a vehicle on the road: a driver presses throttle
//! and brake to follow the speed trace, the VCU turns the pedals into a torque request and a
//! friction-brake torque; both are controllers connected to the inputs of an open plant
//! ([`crate::plant`]) of three parts — the battery on the DC bus, the drive (machine, converter
//! and its own controller), the vehicle body on the road — integrated forward with a fixed-step
//! RK4 (deterministic, as a real-time rig or an FMU's `do_step` needs; ADR 0005, 0006).
//! Controllers hold their outputs between updates (zero-order hold): the drive's current loops
//! run every step, the driver and the VCU every [`VEHICLE_CONTROL_PERIOD_S`] (or every step when
//! the step is longer).
//!
//! The same vehicle file as the quasi-static mode, the same loss models, the same time series
//! and summary, and an energy audit that adds what the windings and RC elements store.
//! [`Dynamic`] is a plain value: build it, `step` it, clone it, send it to another thread.

pub mod driver_slave;
pub mod setup;
mod state;
pub mod vehicle_slave;

pub use driver_slave::DriverSlave;
pub use setup::{DynamicParts, default_driver_config};
pub use state::DYNAMIC_STATE_KIND;
pub use vehicle_slave::VehicleSlave;

use super::ledger::EnergyLedger;
use super::quasi_static::RunStats;
use super::record::Recorder;
use super::step::{Limits, StepRecord};
use super::summary::{RunTotals, Summary};
use crate::battery::BatteryLimit;
use crate::control::driver::{DriverInputs, DriverOutput, DriverState, PedalReversals};
use crate::control::{Driver, TorqueRequest, Vcu, VcuInputs};
use crate::cycle::{Cursor, DriveCycle};
use crate::drive::drive_for;
use crate::params::{self, ParamError};
pub use crate::plant::Solver;
use crate::plant::{Channel, DriveMode, Eval, Initial, Plant, PlantBuilder, PlantError, Store, VehicleBody};
use crate::vehicle::Vehicle;

/// Speed error above which a dynamic run counts a trace miss, m/s: a driver always lags a
/// little, so the quasi-static 0.01 m/s would count every step (EPA's dynamometer tolerance is
/// ±2 mph ≈ 0.9 m/s; this is stricter).
pub const DYNAMIC_TRACE_TOLERANCE_MPS: f64 = 0.5;

/// How often the driver and the VCU run, s (1 kHz, a fast VCU; with a longer step, every step).
/// Between updates their outputs — pedals, torque request — and the limits they saw are held;
/// the drive's current loops run every step.
pub const VEHICLE_CONTROL_PERIOD_S: f64 = 1e-3;

/// Options of a dynamic run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DynamicOptions {
    /// Integration and control step, s.
    pub dt_s: f64,
    /// Recording interval, s (rounded to a whole number of steps; at least one step).
    pub sample_s: f64,
    /// The integrator.
    pub solver: Solver,
}

impl DynamicOptions {
    /// Validated options with the fixed-step RK4.
    pub fn new(dt_s: f64, sample_s: f64) -> Result<Self, ParamError> {
        Ok(Self {
            dt_s: params::within("--dt", dt_s, 1e-7, 1.0)?,
            sample_s: params::within("--sample", sample_s, 0.0, 3600.0)?,
            solver: Solver::Rk4,
        })
    }

    /// The same with another integrator.
    pub fn with_solver(mut self, solver: Solver) -> Result<Self, ParamError> {
        if let Solver::Dopri5 { rtol } | Solver::Rodas4 { rtol } = solver {
            params::within("--rtol", rtol, 1e-12, 1e-2)?;
        }
        self.solver = solver;
        Ok(self)
    }
}

/// Statistics particular to the dynamic mode.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct DynamicStats {
    /// Σ (v − v_ref)²·dt, m²/s.
    pub speed_error_sq_s: f64,
    /// Pedal reversals.
    pub reversals: PedalReversals,
}

/// The plant's input slots the vehicle's controllers write (the driver and VCU of [`Dynamic`],
/// or a co-simulation master through [`VehicleSlave`]).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Wiring {
    torque_ref: usize,
    throttle: usize,
    brake: usize,
    torque_max: usize,
    torque_min: usize,
    bus_power_max: usize,
    bus_power_min: usize,
    grade: usize,
    friction_brake: usize,
}

impl Wiring {
    /// The slots of `vehicle_plant`'s inputs, found by name.
    fn of(plant: &Plant) -> Result<Self, PlantError> {
        let slot = |name: &str| plant.input_index(name);
        Ok(Self {
            torque_ref: slot("motor.torque_ref_nm")?,
            throttle: slot("motor.throttle")?,
            brake: slot("motor.brake")?,
            torque_max: slot("motor.torque_max_nm")?,
            torque_min: slot("motor.torque_min_nm")?,
            bus_power_max: slot("motor.bus_power_discharge_max_w")?,
            bus_power_min: slot("motor.bus_power_charge_max_w")?,
            grade: slot("vehicle.grade_rad")?,
            friction_brake: slot("vehicle.friction_brake_torque_nm")?,
        })
    }
}

/// The vehicle-on-road plant: the battery (or dynamic store) on the DC bus with the auxiliaries,
/// the drive of the vehicle's machine (`motor`), and the vehicle body (`vehicle`).
pub fn vehicle_plant(vehicle: &Vehicle, soc0: Option<f64>) -> Result<Plant, PlantError> {
    if vehicle.battery.model() == crate::battery::BatteryModel::RoundTripEfficiency {
        return Err(crate::params::ParamError::invalid(
            "battery.model",
            "\"round_trip_efficiency\" is a quasi-static model: the dynamic mode's DC bus needs a voltage law in current, which an energy store with a round-trip efficiency has not; run --mode quasi-static, or choose \"rint\"",
        )
        .into());
    }
    let store = match &vehicle.store {
        Some(st) => Store::Dynamic(st.clone()),
        None => Store::Pack(vehicle.battery.clone()),
    };
    let mut b = PlantBuilder::new().bus("battery", store, vehicle.auxiliaries.clone())?;
    let node = b.vehicle(
        "vehicle",
        VehicleBody {
            body: vehicle.body.clone(),
            road_load: vehicle.road_load,
            driveline: vehicle.driveline,
        },
    )?;
    let drive = drive_for(&vehicle.machine, vehicle.motor_controller.as_ref(), vehicle.converter)?;
    b.drive("motor", drive, node, DriveMode::Torque)?;
    b.build(&Initial { soc: soc0 })
}

/// The drive's torque limits `(max, min)` now, N·m, with the adhesion limit as a traction
/// controller holds it — the torque whose wheel force is `±F_adh` (`vehicle/adhesion.rs`) — and
/// that limit's torques `(motoring, regen)` where they bind (±∞ where they do not), for the flag.
pub(crate) fn drive_torque_limits_nm(
    veh: &Vehicle,
    plant: &Plant,
    grade_rad: f64,
) -> ((f64, f64), (f64, f64)) {
    let r = veh.body.wheel_radius_m;
    let n = veh.driveline.gear_ratio;
    let (mut t_max, mut t_min) = plant.drive_envelope_nm(0);
    let mut adhesion_nm = (f64::INFINITY, f64::NEG_INFINITY);
    if let Some(adh) = &veh.adhesion {
        let f_adh = adh.max_force_n(veh.road_load.grade_factors(grade_rad).1);
        let motoring = f_adh * r / (n * veh.driveline.efficiency_motoring);
        let regen = -f_adh * r * veh.driveline.efficiency_regen / n;
        if motoring < t_max {
            (t_max, adhesion_nm.0) = (motoring, motoring);
        }
        if regen > t_min {
            (t_min, adhesion_nm.1) = (regen, regen);
        }
    }
    ((t_max, t_min), adhesion_nm)
}

/// What the driver reads from its cycle at one update.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct DriverReference {
    /// t, s.
    pub time_s: f64,
    /// The reference speed now, m/s.
    pub v_ref: f64,
    /// The reference speed one preview ahead, m/s.
    pub v_preview: f64,
    /// The grade now, rad.
    pub grade_rad: f64,
}

/// The driver's inputs: the reference, the vehicle's speed `v`, m/s, its road load at the
/// reference, and the drive's torque limits `(max, min)`, N·m, as wheel forces.
pub(crate) fn driver_inputs(
    veh: &Vehicle,
    rf: &DriverReference,
    v: f64,
    (t_max, t_min): (f64, f64),
) -> DriverInputs {
    let r = veh.body.wheel_radius_m;
    let n = veh.driveline.gear_ratio;
    let rl = veh.road_load.forces(rf.v_ref, rf.grade_rad).total_n();
    let rl_up = veh.road_load.forces(rf.v_ref + 0.1, rf.grade_rad).total_n();
    DriverInputs {
        time_s: rf.time_s,
        speed_mps: v,
        reference_mps: rf.v_ref,
        preview_reference_mps: rf.v_preview,
        equivalent_mass_kg: veh.body.equivalent_mass_kg,
        road_load_n: rl,
        road_load_slope_n_s_per_m: (rl_up - rl) / 0.1,
        max_traction_force_n: (t_max * n * veh.driveline.efficiency_motoring / r).max(1e-9),
        max_brake_force_n: veh.brakes.max_force_n - t_min * n / (veh.driveline.efficiency_regen * r),
    }
}

/// A dynamic simulation of one vehicle on the road: the plant with the driver and the VCU
/// connected to its inputs.
#[derive(Debug, Clone)]
pub struct Dynamic {
    vehicle: Vehicle,
    plant: Plant,
    wiring: Wiring,
    driver: Driver,
    vcu: Vcu,
    driver_state: DriverState,
    pedals: DriverOutput,
    /// The VCU's request, held between its updates.
    request: TorqueRequest,
    /// The drive's torque envelope `(max, min)` at the last vehicle-control update, N·m.
    torque_limits_nm: (f64, f64),
    /// The adhesion limit's torques `(motoring, regen)` where they bound that envelope (±∞ where
    /// not), N·m.
    adhesion_torque_nm: (f64, f64),
    /// Time since the driver and VCU last ran, s (∞: never).
    control_elapsed_s: f64,
    stats: RunStats,
    dyn_stats: DynamicStats,
    initial_soc: f64,
    initial_speed_mps: f64,
    initial_stored_j: f64,
    record: StepRecord,
    last: LastStep,
    /// The ledger at the last recorded row, for the interval means of the next.
    mark: RecordMark,
    scratch: Eval,
    /// Pedals given from outside (an FMU's inputs) in place of the driver's, when set.
    given_pedals: Option<DriverOutput>,
}

/// Time and ledger at the last recorded row (or the start): a row's powers are the ledger's
/// change since then over the time since then (`docs/timeseries.md`).
#[derive(Debug, Clone, Copy, Default)]
struct RecordMark {
    time_s: f64,
    ledger: EnergyLedger,
}

/// What the last step held, for building its record on demand.
#[derive(Debug, Clone, Copy, Default)]
struct LastStep {
    limits: Limits,
    pedals: DriverOutput,
    v_ref_end: f64,
    grade_rad: f64,
}

impl Dynamic {
    /// A simulation at rest at `t = 0`, SOC `soc0` (default: the battery's initial SOC), with
    /// the vehicle's driver and VCU (`parts`).
    pub fn new(vehicle: Vehicle, parts: DynamicParts, soc0: Option<f64>) -> Result<Self, PlantError> {
        let battery = vehicle.battery.initial_state(soc0)?;
        let mut plant = vehicle_plant(&vehicle, soc0)?;
        plant.set_bus_voltage_measurement(vehicle.battery.open_circuit_voltage_v(&battery));
        let wiring = Wiring::of(&plant)?;
        let initial_stored_j = plant.drives_stored_energy_j();
        let mut stats = RunStats { min_voltage_v: f64::INFINITY, ..RunStats::default() };
        if battery.soc <= vehicle.battery.soc_min() {
            stats.soc_min_reached_s = Some(0.0);
            stats.soc_min_reached_distance_m = Some(0.0);
        }
        let mut sim = Self {
            plant,
            wiring,
            driver_state: parts.driver.initial_state(0.0),
            driver: parts.driver,
            vcu: parts.vcu,
            pedals: DriverOutput::default(),
            request: TorqueRequest::default(),
            torque_limits_nm: (0.0, 0.0),
            adhesion_torque_nm: (f64::INFINITY, f64::NEG_INFINITY),
            control_elapsed_s: f64::INFINITY,
            stats,
            dyn_stats: DynamicStats::default(),
            initial_soc: battery.soc,
            initial_speed_mps: 0.0,
            initial_stored_j,
            record: StepRecord::default(),
            last: LastStep::default(),
            mark: RecordMark::default(),
            scratch: Eval::default(),
            given_pedals: None,
            vehicle,
        };
        // The limits the drive starts with, until the VCU's first update.
        sim.set(sim.wiring.torque_max, 0.0);
        sim.set(sim.wiring.torque_min, 0.0);
        sim.set(sim.wiring.bus_power_max, 0.0);
        sim.set(sim.wiring.bus_power_min, 0.0);
        Ok(sim)
    }

    /// Sets a plant input the controllers own (always a finite number here).
    #[inline]
    fn set(&mut self, slot: usize, value: f64) {
        // The controllers' outputs are finite by construction; a NaN would be a bug upstream,
        // and the plant refuses it rather than integrating it.
        if let Err(e) = self.plant.set_input_at(slot, value) {
            debug_assert!(false, "{e}");
        }
    }

    /// The vehicle.
    pub fn vehicle(&self) -> &Vehicle {
        &self.vehicle
    }

    /// The plant (state, outputs by name, ledger).
    pub fn plant(&self) -> &Plant {
        &self.plant
    }

    /// The largest step the drive's electrical states allow with the fixed-step RK4, s.
    pub fn recommended_dt_s(&self) -> f64 {
        self.plant.drive(0).recommended_dt_s()
    }

    /// The step `solver` takes by default, s: [`Self::recommended_dt_s`] for every solver. The
    /// exponential midpoint rule could take more (its windings set no step limit), but the drive's
    /// current loops and battery-current limiter run once per step, and beyond that step their
    /// sampling moves the speed by more than 1 % of UDDS's top speed on the MUEV
    /// (BENCHMARKS.md, "work-precision"); a longer step, up to [`Self::max_step_s`], is the
    /// user's choice (`--dt`, `[dynamic] step_s`).
    pub fn default_step_s(&self, _solver: Solver) -> f64 {
        self.recommended_dt_s()
    }

    /// The longest step `solver` takes, s (a longer one asked for is shortened to it): RK4's
    /// stability limit ([`Self::recommended_dt_s`]) for it and the adaptive solvers (which step
    /// at most that far between control updates); for the exponential midpoint rule one
    /// vehicle-control period (or RK4's step, if longer).
    pub fn max_step_s(&self, solver: Solver) -> f64 {
        match solver {
            Solver::ExpMidpoint => VEHICLE_CONTROL_PERIOD_S.max(self.recommended_dt_s()),
            _ => self.recommended_dt_s(),
        }
    }

    /// The driver's look-ahead, s: [`Self::step`] wants the reference this far ahead too.
    pub fn preview_s(&self) -> f64 {
        self.driver.preview_s()
    }

    /// Time, s.
    pub fn time_s(&self) -> f64 {
        self.plant.time_s()
    }

    /// Vehicle speed, m/s.
    pub fn speed_mps(&self) -> f64 {
        self.plant.node_speed(0)
    }

    /// State of charge.
    pub fn soc(&self) -> f64 {
        self.plant.soc()
    }

    /// Statistics so far.
    pub fn stats(&self) -> &RunStats {
        &self.stats
    }

    /// Sets time and speed before the first step (a cycle that starts moving).
    pub fn reset_motion(&mut self, time_s: f64, speed_mps: f64) {
        self.plant.set_initial_motion(time_s, 0, speed_mps);
        self.mark = RecordMark { time_s, ledger: self.ledger() };
        self.initial_speed_mps = speed_mps;
        self.driver_state = self.driver.initial_state(speed_mps);
    }

    /// One control + integration step of `dt_s`: the driver sees the reference `v_ref` now and
    /// `v_preview` at `t + preview_s()` (it and the VCU act when their period is due — the first
    /// step, then every [`VEHICLE_CONTROL_PERIOD_S`] — and hold in between); `v_ref_end` is the
    /// reference at the end of the step (for the speed error). Returns the step's record: states
    /// and flows at its end, powers as the means since the last record (`docs/timeseries.md`).
    pub fn step(
        &mut self,
        v_ref: f64,
        v_preview: f64,
        v_ref_end: f64,
        grade_rad: f64,
        dt_s: f64,
    ) -> Result<&StepRecord, PlantError> {
        self.advance(v_ref, || v_preview, v_ref_end, grade_rad, dt_s)?;
        Ok(self.finish_record())
    }

    /// The driver, the VCU and the limits they see, when due (every [`VEHICLE_CONTROL_PERIOD_S`],
    /// or every step when the step is longer): updates the plant's held pedals, torque request,
    /// friction-brake torque and the drive's limits.
    fn vehicle_control(&mut self, v_ref: f64, v_preview: impl FnOnce() -> f64, grade_rad: f64, dt_s: f64) {
        let first = self.control_elapsed_s.is_infinite();
        if !first && self.control_elapsed_s + 1e-12 < VEHICLE_CONTROL_PERIOD_S {
            return;
        }
        // The auxiliaries over the coming step, as the plant will take them.
        let aux_w = self.plant.auxiliary_power_w(self.plant.time_s() + 0.5 * dt_s);
        // The driver integrates over the time its last output was held.
        let hold_s = if first { dt_s } else { self.control_elapsed_s };
        self.control_elapsed_s = 0.0;
        let veh = &self.vehicle;
        let v = self.plant.node_speed(0);
        let soc = self.plant.soc();
        let ((t_max, t_min), adhesion_nm) = drive_torque_limits_nm(veh, &self.plant, grade_rad);

        // Driver.
        let reference =
            DriverReference { time_s: self.plant.time_s(), v_ref, v_preview: v_preview(), grade_rad };
        let inputs = driver_inputs(veh, &reference, v, (t_max, t_min));
        let (ds, pedals) = match self.given_pedals {
            Some(p) => (self.driver_state, p),
            None => self.driver.update(&self.driver_state, &inputs, hold_s),
        };
        self.driver_state = ds;
        self.pedals = pedals;
        self.dyn_stats.reversals = self.dyn_stats.reversals.record(&pedals);

        // VCU.
        self.request = self.vcu.split(
            pedals.throttle,
            pedals.brake,
            &VcuInputs { speed_mps: v, soc, max_motor_torque_nm: t_max, min_motor_torque_nm: t_min },
        );
        self.torque_limits_nm = (t_max, t_min);
        self.adhesion_torque_nm = adhesion_nm;

        // What the battery can deliver and take now; a small margin keeps it off its limit as the
        // state moves until the next update.
        let (max_dis, max_chg) = self.plant.store_power_limits_w();
        let w = self.wiring;
        let req = self.request;
        self.set(w.torque_ref, req.motor_torque_nm);
        self.set(w.friction_brake, req.friction_brake_torque_nm);
        self.set(w.throttle, pedals.throttle);
        self.set(w.brake, pedals.brake);
        self.set(w.torque_max, t_max);
        self.set(w.torque_min, t_min);
        self.set(w.bus_power_max, ((max_dis - aux_w) * 0.999).max(0.0));
        self.set(w.bus_power_min, ((max_chg + aux_w) * 0.999).max(0.0));
    }

    /// Pedals from outside (an FMU's `throttle` and `brake` inputs, each in [0, 1]) in place of
    /// the driver's from the next vehicle-control update on; `None` gives them back to the driver.
    pub fn set_pedals(&mut self, pedals: Option<DriverOutput>) {
        self.given_pedals = pedals;
    }

    /// As [`Self::step`] without building the record: several steps between two records (an
    /// FMU's micro-steps inside one communication step), whose powers [`Self::record`] then
    /// gives as the means over all of them.
    pub fn advance_unrecorded(
        &mut self,
        v_ref: f64,
        v_preview: f64,
        v_ref_end: f64,
        grade_rad: f64,
        dt_s: f64,
    ) -> Result<(), PlantError> {
        self.advance(v_ref, || v_preview, v_ref_end, grade_rad, dt_s)
    }

    /// The record of the steps since the last record (as [`Self::step`] returns it).
    pub fn record(&mut self) -> &StepRecord {
        self.finish_record()
    }

    /// As [`Self::step`] without building the record (the hot loop between recorded samples).
    fn advance(
        &mut self,
        v_ref: f64,
        v_preview: impl FnOnce() -> f64,
        v_ref_end: f64,
        grade_rad: f64,
        dt_s: f64,
    ) -> Result<(), PlantError> {
        self.vehicle_control(v_ref, v_preview, grade_rad, dt_s);
        if grade_rad != self.last.grade_rad {
            self.set(self.wiring.grade, grade_rad);
        }
        let (t_max, _) = self.torque_limits_nm;
        let pedals = self.pedals;
        let req = self.request;
        let v0 = self.plant.node_speed(0);
        let soc0 = self.plant.soc();

        // The plant: the drive's controller, then one integration step.
        self.plant.step(dt_s)?;
        self.control_elapsed_s += dt_s;
        let cmd = *self.plant.command(0);
        // Statistics come from the step's first stage (with this step's commands); the end state
        // is evaluated only when recorded.
        let start = self.plant.step_start();
        let v1 = self.plant.node_speed(0);
        let soc1 = self.plant.soc();
        let time_s = self.plant.time_s();

        let st = &mut self.stats;
        let d_dist = 0.5 * (v0 + v1) * dt_s;
        st.duration_s += dt_s;
        st.distance_m += d_dist;
        let err = v1 - v_ref_end;
        self.dyn_stats.speed_error_sq_s += err * err * dt_s;
        if err.abs() > DYNAMIC_TRACE_TOLERANCE_MPS {
            st.trace_miss_s += dt_s;
        }
        st.trace_miss_max_mps = st.trace_miss_max_mps.max(err.abs());
        let mut limits = Limits::default();
        if start.bus.limited || cmd.limits.contains(Limits::BATTERY) {
            limits |= Limits::BATTERY;
            st.battery_limited_s += dt_s;
        }
        if (cmd.torque_nm >= t_max && t_max < req.motor_torque_nm + 1e-9 && pedals.throttle >= 1.0)
            || req.motor_torque_nm > t_max
            || cmd.limits.contains(Limits::MOTOR_TORQUE)
        {
            limits |= Limits::MOTOR_TORQUE;
            st.motor_limited_s += dt_s;
        }
        if cmd.limits.contains(Limits::MOTOR_SPEED) {
            limits |= Limits::MOTOR_SPEED;
        }
        if !req.regen_allowed && pedals.brake > 0.0 {
            limits |= Limits::REGEN_INHIBITED;
        }
        if start.vehicle.held && pedals.throttle > 0.0 {
            limits |= Limits::BREAKAWAY;
        }
        let (adh_max, adh_min) = self.adhesion_torque_nm;
        if req.motor_torque_nm >= adh_max * (1.0 - 1e-9) || req.motor_torque_nm <= adh_min * (1.0 - 1e-9) {
            limits |= Limits::ADHESION;
        }
        let i = start.bus.current_a;
        let p = i * start.bus.voltage_v;
        st.peak_discharge_current_a = st.peak_discharge_current_a.max(i);
        st.peak_charge_current_a = st.peak_charge_current_a.max(-i);
        st.peak_discharge_power_w = st.peak_discharge_power_w.max(p);
        st.peak_charge_power_w = st.peak_charge_power_w.max(-p);
        let shaft_w = start.drive[0].shaft_torque_nm * start.shaft_speed_radps[0];
        st.peak_motor_power_w = st.peak_motor_power_w.max(shaft_w);
        st.peak_motor_torque_nm = st.peak_motor_torque_nm.max(start.drive[0].shaft_torque_nm.abs());
        st.min_voltage_v = st.min_voltage_v.min(start.bus.voltage_v);
        let soc_min = self.vehicle.battery.soc_min();
        if st.soc_min_reached_s.is_none() && soc1 <= soc_min {
            let f = if soc0 > soc1 { ((soc0 - soc_min) / (soc0 - soc1)).clamp(0.0, 1.0) } else { 1.0 };
            st.soc_min_reached_s = Some(time_s + (f - 1.0) * dt_s);
            st.soc_min_reached_distance_m = Some(st.distance_m + (f - 1.0) * d_dist);
        }

        if soc1 <= 0.0 {
            // Empty: the run stops here (`run`), one step's charge past zero at most.
            st.battery_empty_at_s.get_or_insert(time_s);
        }
        // The cut-off: the driver's throttle full, the vehicle stalled (below the trace tolerance,
        // the reference above it) and the pack already giving all it can at its voltage floor or
        // power peak (nothing, or what holds the machine ready and the auxiliaries): it cannot
        // carry the vehicle, and the run stops here (`run`). A pack at its current limit, as in
        // every hard launch, is not a cut-off. "All it can" is within 0.1 % of the floor's power
        // (P rises with I there); at the peak, within 1 % of it and the vehicle not gaining
        // speed: P(I) is flat there, P = P_peak·(1 − (1 − I/I_peak)²), and the drive's
        // current-limit loop holds the bus current a few per cent under I_peak (a 10 Ah MUEV
        // stalls at 0.92–0.94 I_peak, 0.995 P_peak: with 0.1 % it stood at the peak to the
        // cycle's end, tests/cutoff.rs), while a launch at the peak gains speed.
        let at_capability = |max_w: f64, limit: BatteryLimit| match limit {
            BatteryLimit::MaxPower => p >= max_w * (1.0 - 1e-2) && v1 <= v0,
            _ => p >= max_w * (1.0 - 1e-3) - 1e-9,
        };
        if st.battery_cutoff_at_s.is_none()
            && pedals.throttle >= 1.0
            && v1 < DYNAMIC_TRACE_TOLERANCE_MPS
            && v_ref_end > v1 + DYNAMIC_TRACE_TOLERANCE_MPS
            && let Some((max_w, limit @ (BatteryLimit::MinVoltage | BatteryLimit::MaxPower))) =
                self.plant.store_discharge_capability()
            && at_capability(max_w, limit)
        {
            st.battery_cutoff_at_s = Some(time_s);
            st.battery_cutoff = Some(limit);
        }

        self.last = LastStep { limits, pedals, v_ref_end, grade_rad };
        Ok(())
    }

    /// The record of the step just taken: the states and the instantaneous flows (forces,
    /// torques, currents, voltages, duties) at its end; the powers as the means over the interval
    /// since the last record, from the ledger's integrated channels (so `Σ P·Δt` over the rows is
    /// the ledger exactly, whatever the sampling; `docs/timeseries.md`). Called at record points
    /// only: the hot loop never pays for it.
    fn finish_record(&mut self) -> &StepRecord {
        let LastStep { limits, pedals, v_ref_end, grade_rad } = self.last;
        let mut end = self.scratch;
        self.plant.evaluate_into(&mut end);
        let veh = &self.vehicle;
        let cmd = *self.plant.command(0);
        let r = veh.body.wheel_radius_m;
        let st = &self.stats;
        let de = &end.drive[0];
        let i = end.bus.current_a;
        let w = end.shaft_speed_radps[0];
        let v_end = self.plant.node_speed(0);
        let acc = end.node_acceleration[0];
        let ve = &end.vehicle;
        let f_total = ve.powertrain_force_n + ve.brake_force_n;
        let time_s = self.plant.time_s();
        let ledger = self.ledger();
        let (l, l0) = (&ledger, &self.mark.ledger);
        let span = time_s - self.mark.time_s;
        // The mean over the interval of a power whose integral is `e(ledger)`, W.
        let mean = |e: fn(&EnergyLedger) -> f64| if span > 0.0 { (e(l) - e(l0)) / span } else { 0.0 };
        let battery = |l: &EnergyLedger| l.battery_discharge_j - l.battery_regen_j;
        let dc_bus = |l: &EnergyLedger| l.battery_discharge_j - l.battery_regen_j - l.auxiliary_j;
        let electrical =
            |l: &EnergyLedger| l.battery_discharge_j - l.battery_regen_j - l.auxiliary_j - l.converter_loss_j;
        let wheel = |l: &EnergyLedger| l.wheel_positive_j - l.wheel_braking_j;
        let powertrain = |l: &EnergyLedger| l.wheel_positive_j - l.wheel_braking_j + l.friction_brake_j;
        // The shaft power reaches the wheels through the driveline: mean(T·ω) without the
        // windings' stored energy, which the motor's own channels would include.
        let shaft = |l: &EnergyLedger| {
            l.wheel_positive_j - l.wheel_braking_j + l.friction_brake_j + l.driveline_loss_j
        };
        self.record = StepRecord {
            time_s,
            dt_s: span,
            speed_ref_mps: v_ref_end,
            speed_mps: v_end,
            mean_speed_mps: v_end,
            acceleration_mps2: acc,
            distance_m: st.distance_m,
            grade_rad,
            forces: ve.forces,
            force_inertia_n: veh.body.equivalent_mass_kg * acc,
            force_wheel_n: f_total,
            force_friction_brake_n: ve.brake_force_n,
            wheel_torque_nm: ve.powertrain_force_n * r,
            wheel_speed_radps: v_end / r,
            motor_torque_nm: de.shaft_torque_nm,
            motor_speed_radps: w,
            power_wheel_w: mean(wheel),
            power_wheel_powertrain_w: mean(powertrain),
            power_motor_shaft_w: mean(shaft),
            power_motor_electrical_w: mean(electrical),
            power_dc_bus_w: mean(dc_bus),
            power_auxiliary_w: mean(|l| l.auxiliary_j),
            power_battery_w: mean(battery),
            power_battery_internal_w: mean(|l| l.battery_internal_j),
            power_battery_loss_w: mean(|l| l.battery_loss_j),
            power_friction_brake_w: mean(|l| l.friction_brake_j),
            battery_current_a: i,
            battery_voltage_v: end.bus.voltage_v,
            battery_ocv_v: end.bus.source_v,
            soc: self.plant.soc(),
            limits,
            throttle: pedals.throttle,
            brake: pedals.brake,
            winding_current_1_a: de.current_a[0],
            winding_current_2_a: de.current_a[1],
            duty_1: cmd.duty[0],
            duty_2: cmd.duty[1],
        };
        self.mark = RecordMark { time_s, ledger };
        self.scratch = end;
        &self.record
    }

    /// The record of the current state (row 0 of a time series).
    pub fn initial_record(&self, v_ref: f64, grade_rad: f64) -> StepRecord {
        StepRecord {
            time_s: self.plant.time_s(),
            speed_ref_mps: v_ref,
            speed_mps: self.plant.node_speed(0),
            mean_speed_mps: self.plant.node_speed(0),
            grade_rad,
            soc: self.plant.soc(),
            battery_voltage_v: self.plant.bus_voltage_v(),
            battery_ocv_v: self.plant.bus_voltage_v(),
            ..StepRecord::default()
        }
    }

    /// Chooses the integrator (the fixed-step RK4 unless set); an adaptive one takes steps of at
    /// most `dt_s` inside each control step.
    pub fn set_solver(&mut self, solver: Solver, dt_s: f64) -> Result<(), PlantError> {
        self.plant.set_solver(solver, dt_s)
    }

    /// Runs a whole cycle at `opts.dt_s`, recording every `opts.sample_s`. A solver failure or a
    /// state that leaves the numbers stops the run with the error (the record so far stays); an
    /// empty battery (SOC ≤ 0) stops it cleanly after a last row (`stats().battery_empty_at_s`),
    /// and so does one at its cut-off (`stats().battery_cutoff_at_s`).
    pub fn run<R: Recorder>(
        &mut self,
        cycle: &DriveCycle,
        opts: &DynamicOptions,
        recorder: &mut R,
    ) -> Result<(), PlantError> {
        self.set_solver(opts.solver, opts.dt_s)?;
        let t = cycle.time_s();
        let (t0, t_end) = (t[0], t[t.len() - 1]);
        // The reference as functions of time (the cycle was validated).
        let mut speed = Cursor::new(t, cycle.speed_mps());
        let mut preview_speed = Cursor::new(t, cycle.speed_mps());
        let mut grade = Cursor::new(t, cycle.grade_rad());
        if self.stats.duration_s == 0.0 {
            self.reset_motion(t0, speed.at(t0));
        }
        recorder.record(&self.initial_record(speed.at(t0), grade.at(t0)));
        let dt = opts.dt_s;
        let steps = ((t_end - t0) / dt).round().max(1.0) as u64;
        let every = ((opts.sample_s / dt).round() as u64).max(1);
        let preview = self.preview_s();
        // Step k runs from t0 + k·dt to t0 + (k + 1)·dt (the last to the cycle's end): the
        // reference at a step's end is the next step's start.
        let mut v_now = speed.at(t0);
        for k in 0..steps {
            let now = t0 + k as f64 * dt;
            let next = if k + 1 == steps { t_end } else { t0 + (k + 1) as f64 * dt };
            let v_next = speed.at(next);
            self.advance(v_now, || preview_speed.at(now + preview), v_next, grade.at(now), next - now)?;
            v_now = v_next;
            let empty = self.stats.battery_stopped();
            if (k + 1) % every == 0 || k + 1 == steps || empty {
                recorder.record(self.finish_record());
            }
            if empty {
                break;
            }
        }
        Ok(())
    }

    /// The energy ledger so far.
    pub fn ledger(&self) -> EnergyLedger {
        let e = |c: Channel| self.plant.channel_j(c);
        EnergyLedger {
            battery_internal_j: e(Channel::StoreInternal),
            battery_internal_discharge_j: e(Channel::StoreInternalDischarge),
            battery_discharge_j: e(Channel::StoreDischarge),
            battery_regen_j: e(Channel::StoreRegen),
            battery_loss_j: e(Channel::StoreLoss),
            auxiliary_j: e(Channel::Auxiliary),
            converter_loss_j: e(Channel::ConverterLoss),
            motor_loss_j: e(Channel::MotorLoss),
            driveline_loss_j: e(Channel::DrivelineLoss),
            friction_brake_j: e(Channel::FrictionBrake),
            rolling_j: e(Channel::Rolling),
            aero_j: e(Channel::Aero),
            grade_j: e(Channel::Grade),
            wheel_positive_j: e(Channel::WheelPositive),
            wheel_braking_j: e(Channel::WheelBraking),
            motor_regen_j: e(Channel::MotorRegen),
        }
    }

    /// The summary of the run so far over `cycle`.
    pub fn summary(&self, cycle: &DriveCycle) -> Summary {
        let ledger = self.ledger();
        let m_e = self.vehicle.body.equivalent_mass_kg;
        let v = self.plant.node_speed(0);
        let kinetic = 0.5 * m_e * (v * v - self.initial_speed_mps * self.initial_speed_mps);
        let stored = self.plant.drives_stored_energy_j() - self.initial_stored_j
            + self.plant.channel_j(Channel::StoreStored);
        let mut s = Summary::from_parts(&RunTotals {
            mode: "dynamic",
            vehicle: &self.vehicle.name,
            cycle,
            ledger: &ledger,
            audit: ledger.audit(kinetic, stored),
            stats: &self.stats,
            soc_initial: self.initial_soc,
            soc_final: self.plant.soc(),
            soc_floor: self.vehicle.battery.soc_min(),
            range: None,
        });
        let d = self.stats.duration_s;
        s.speed_rms_error_mps =
            Some(if d > 0.0 { (self.dyn_stats.speed_error_sq_s / d).sqrt() } else { 0.0 });
        s.pedal_reversals_per_min = Some(self.dyn_stats.reversals.per_minute(d));
        s
    }
}
