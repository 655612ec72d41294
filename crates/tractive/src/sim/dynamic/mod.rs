//! The dynamic (causal, forward) simulation: a driver presses throttle and brake to follow the
//! speed trace, the VCU turns the pedals into torque requests, the drive's controller into
//! converter commands; the plant — vehicle, windings, battery — integrates forward with a
//! fixed-step RK4 (deterministic, as a real-time rig or an FMU's `do_step` needs; ADR 0005).
//! Controllers hold their outputs between updates (zero-order hold): the drive's current loops
//! run every step, the driver and the VCU every [`VEHICLE_CONTROL_PERIOD_S`] (or every step when
//! the step is longer).
//!
//! The same vehicle file as the quasi-static mode, the same loss models, the same time series
//! and summary, and an energy audit that adds what the windings and RC elements store.
//! [`Dynamic`] is a plain value: build it, `step` it, clone it, send it to another thread.

pub mod drive;
pub mod layout;
pub mod plant;
pub mod setup;

use drive::{Drive, DriveControlState};
use layout::{BATTERY, DRIVE, Energy, N, SPEED, energy};
use plant::{Held, Instant, rhs, rk4_step};
pub use setup::{DynamicParts, default_driver_config};

use super::ledger::EnergyLedger;
use super::quasi_static::RunStats;
use super::record::Recorder;
use super::step::{Limits, StepRecord};
use super::summary::{RunTotals, Summary};
use crate::battery::dynamic::StoreState;
use crate::control::driver::{DriverInputs, DriverOutput, DriverState, PedalReversals};
use crate::control::{Driver, TorqueRequest, Vcu, VcuInputs};
use crate::cycle::{Cursor, DriveCycle};
use crate::params::{self, ParamError};
use crate::vehicle::Vehicle;

/// Speed error above which a dynamic run counts a trace miss, m/s: a driver always lags a
/// little, so the quasi-static 0.01 m/s would count every step (EPA's dynamometer tolerance is
/// ±2 mph ≈ 0.9 m/s; this is stricter).
pub const DYNAMIC_TRACE_TOLERANCE_MPS: f64 = 0.5;

/// How often the driver and the VCU run, s (1 kHz, a fast VCU; with a longer step, every step).
/// Between updates their outputs — pedals, torque request — and the limits they saw are held;
/// the drive's current loops run every step.
pub const VEHICLE_CONTROL_PERIOD_S: f64 = 1e-3;

/// How the plant is integrated over each control step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Solver {
    /// One classical RK4 step per control step: deterministic, fixed cost (real time, FMU).
    Rk4,
    /// Dormand–Prince 5(4) with error control inside each control step (accuracy runs).
    Dopri5 {
        /// Relative tolerance.
        rtol: f64,
    },
    /// RODAS4 (stiff, L-stable Rosenbrock) with error control inside each control step.
    Rodas4 {
        /// Relative tolerance.
        rtol: f64,
    },
}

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

/// An adaptive solver held by a simulation (allocated once).
#[derive(Debug, Clone, PartialEq)]
enum Adaptive {
    Dopri5(crate::sim::integrate::Dopri5),
    Rodas4(crate::sim::integrate::Rodas4),
}

/// Statistics particular to the dynamic mode.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct DynamicStats {
    /// Σ (v − v_ref)²·dt, m²/s.
    pub speed_error_sq_s: f64,
    /// Pedal reversals.
    pub reversals: PedalReversals,
}

/// A dynamic simulation of one vehicle.
#[derive(Debug, Clone)]
pub struct Dynamic {
    vehicle: Vehicle,
    drive: Drive,
    driver: Driver,
    vcu: Vcu,
    x: [f64; N],
    time_s: f64,
    driver_state: DriverState,
    drive_state: DriveControlState,
    pedals: DriverOutput,
    /// The VCU's request, held between its updates.
    request: TorqueRequest,
    /// The drive's torque envelope `(max, min)` at the last vehicle-control update, N·m.
    torque_limits_nm: (f64, f64),
    /// `(max discharge, max charge)` the drive may draw from / return to the bus, W.
    bus_power_limits_w: (f64, f64),
    /// Time since the driver and VCU last ran, s (∞: never).
    control_elapsed_s: f64,
    bus_voltage_v: f64,
    stats: RunStats,
    dyn_stats: DynamicStats,
    initial_soc: f64,
    initial_speed_mps: f64,
    initial_stored_j: f64,
    record: StepRecord,
    last: LastStep,
    adaptive: Option<Adaptive>,
}

/// What the last step held, for building its record on demand.
#[derive(Debug, Clone, Copy, Default)]
struct LastStep {
    held: Held,
    limits: Limits,
    pedals: DriverOutput,
    v_ref_end: f64,
    grade_rad: f64,
    dt_s: f64,
}

impl Dynamic {
    /// A simulation at rest at `t = 0`, SOC `soc0` (default: the battery's initial SOC), with
    /// the vehicle's driver and VCU (`parts`).
    pub fn new(vehicle: Vehicle, parts: DynamicParts, soc0: Option<f64>) -> Result<Self, ParamError> {
        let battery = vehicle.battery.initial_state(soc0)?;
        let store0 = vehicle.store.as_ref().map(|st| st.initial_state(soc0)).transpose()?;
        let drive = drive::drive_for(&vehicle.machine, vehicle.converter);
        let mut x = [0.0; N];
        match &store0 {
            Some(s0) => s0.write(&mut x[BATTERY..BATTERY + 3]),
            None => x[BATTERY] = battery.soc,
        }
        let xd = drive.initial_state();
        x[DRIVE] = xd[0];
        x[DRIVE + 1] = xd[1];
        let ocv = vehicle.battery.open_circuit_voltage_v(&battery);
        let initial_stored_j = drive.stored_energy_j(&xd);
        let mut stats = RunStats { min_voltage_v: f64::INFINITY, ..RunStats::default() };
        if battery.soc <= vehicle.battery.soc_min() {
            stats.soc_min_reached_s = Some(0.0);
            stats.soc_min_reached_distance_m = Some(0.0);
        }
        Ok(Self {
            drive,
            driver_state: parts.driver.initial_state(0.0),
            driver: parts.driver,
            vcu: parts.vcu,
            x,
            time_s: 0.0,
            drive_state: DriveControlState::default(),
            pedals: DriverOutput::default(),
            request: TorqueRequest::default(),
            torque_limits_nm: (0.0, 0.0),
            bus_power_limits_w: (0.0, 0.0),
            control_elapsed_s: f64::INFINITY,
            bus_voltage_v: ocv,
            stats,
            dyn_stats: DynamicStats::default(),
            initial_soc: battery.soc,
            initial_speed_mps: 0.0,
            initial_stored_j,
            record: StepRecord::default(),
            last: LastStep::default(),
            adaptive: None,
            vehicle,
        })
    }

    /// The vehicle.
    pub fn vehicle(&self) -> &Vehicle {
        &self.vehicle
    }

    /// The largest step the drive's electrical states allow with the fixed-step RK4, s.
    pub fn recommended_dt_s(&self) -> f64 {
        self.drive.recommended_dt_s()
    }

    /// The driver's look-ahead, s: [`Self::step`] wants the reference this far ahead too.
    pub fn preview_s(&self) -> f64 {
        self.driver.preview_s()
    }

    /// Time, s.
    pub fn time_s(&self) -> f64 {
        self.time_s
    }

    /// Vehicle speed, m/s.
    pub fn speed_mps(&self) -> f64 {
        self.x[SPEED]
    }

    /// State of charge.
    pub fn soc(&self) -> f64 {
        self.x[BATTERY]
    }

    /// Statistics so far.
    pub fn stats(&self) -> &RunStats {
        &self.stats
    }

    /// Sets time and speed before the first step (a cycle that starts moving).
    pub fn reset_motion(&mut self, time_s: f64, speed_mps: f64) {
        self.time_s = time_s;
        self.x[SPEED] = speed_mps;
        self.initial_speed_mps = speed_mps;
        self.driver_state = self.driver.initial_state(speed_mps);
    }

    /// One control + integration step of `dt_s`: the driver sees the reference `v_ref` now and
    /// `v_preview` at `t + preview_s()` (it and the VCU act when their period is due — the first
    /// step, then every [`VEHICLE_CONTROL_PERIOD_S`] — and hold in between); `v_ref_end` is the
    /// reference at the end of the step (for the speed error). Returns the step's record (values
    /// at its end).
    pub fn step(
        &mut self,
        v_ref: f64,
        v_preview: f64,
        v_ref_end: f64,
        grade_rad: f64,
        dt_s: f64,
    ) -> &StepRecord {
        self.advance(v_ref, || v_preview, v_ref_end, grade_rad, dt_s);
        self.finish_record()
    }

    /// The driver, the VCU and the limits they see, when due (every [`VEHICLE_CONTROL_PERIOD_S`],
    /// or every step when the step is longer): updates the held pedals, torque request and limits.
    fn vehicle_control(
        &mut self,
        v_ref: f64,
        v_preview: impl FnOnce() -> f64,
        grade_rad: f64,
        aux_w: f64,
        dt_s: f64,
    ) {
        let first = self.control_elapsed_s.is_infinite();
        if !first && self.control_elapsed_s + 1e-12 < VEHICLE_CONTROL_PERIOD_S {
            return;
        }
        // The driver integrates over the time its last output was held.
        let hold_s = if first { dt_s } else { self.control_elapsed_s };
        self.control_elapsed_s = 0.0;
        let veh = &self.vehicle;
        let v = self.x[SPEED];
        let r = veh.body.wheel_radius_m;
        let n = veh.driveline.gear_ratio;
        let w = v * n / r;
        let soc = self.x[BATTERY];
        let (t_max, t_min) = self.drive.torque_limits_nm(w, self.bus_voltage_v);

        // Driver.
        let rl = veh.road_load.forces(v_ref, grade_rad).total_n();
        let rl_up = veh.road_load.forces(v_ref + 0.1, grade_rad).total_n();
        let inputs = DriverInputs {
            time_s: self.time_s,
            speed_mps: v,
            reference_mps: v_ref,
            preview_reference_mps: v_preview(),
            equivalent_mass_kg: veh.body.equivalent_mass_kg,
            road_load_n: rl,
            road_load_slope_n_s_per_m: (rl_up - rl) / 0.1,
            max_traction_force_n: (t_max * n * veh.driveline.efficiency_motoring / r).max(1e-9),
            max_brake_force_n: veh.brakes.max_force_n - t_min * n / (veh.driveline.efficiency_regen * r),
        };
        let (ds, pedals) = self.driver.update(&self.driver_state, &inputs, hold_s);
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

        // What the battery can deliver and take now; a small margin keeps it off its limit as the
        // state moves until the next update.
        let (max_dis, max_chg) = match &veh.store {
            Some(st) => {
                let s = StoreState::read(&self.x[BATTERY..BATTERY + 3]);
                (st.max_discharge_power_w(&s).0, st.max_charge_power_w(&s))
            }
            None => {
                let pack = veh.battery.state_at_soc(soc);
                (veh.battery.max_discharge_power_w(&pack), veh.battery.max_charge_power_w(&pack))
            }
        };
        self.bus_power_limits_w =
            (((max_dis - aux_w) * 0.999).max(0.0), ((max_chg + aux_w) * 0.999).max(0.0));
    }

    /// As [`Self::step`] without building the record (the hot loop between recorded samples).
    fn advance(
        &mut self,
        v_ref: f64,
        v_preview: impl FnOnce() -> f64,
        v_ref_end: f64,
        grade_rad: f64,
        dt_s: f64,
    ) {
        let aux = self.vehicle.auxiliaries.power_w(self.time_s + 0.5 * dt_s);
        self.vehicle_control(v_ref, v_preview, grade_rad, aux, dt_s);
        let veh = &self.vehicle;
        let v = self.x[SPEED];
        let w = v * veh.driveline.gear_ratio / veh.body.wheel_radius_m;
        let soc = self.x[BATTERY];
        let (t_max, _) = self.torque_limits_nm;
        let pedals = self.pedals;
        let req = self.request;

        // Drive control (every step: the current loops).
        let xd = [self.x[DRIVE], self.x[DRIVE + 1]];
        let (cs, cmd) = self.drive.control(
            &self.drive_state,
            &xd,
            &drive::DriveRequest {
                torque_nm: req.motor_torque_nm,
                throttle: pedals.throttle,
                brake: pedals.brake,
            },
            w,
            self.bus_voltage_v,
            self.torque_limits_nm,
            self.bus_power_limits_w,
            dt_s,
        );
        self.drive_state = cs;
        let mut held = Held {
            cmd,
            friction_brake_torque_nm: req.friction_brake_torque_nm,
            auxiliary_w: aux,
            grade_rad,
            ..Held::default()
        };
        held.sample_pack(veh, soc);

        // Plant.
        let x0 = self.x;
        // Statistics and the bus voltage for the next control step come from the step's first
        // stage (with this step's commands); the end state is evaluated only when recorded.
        let start: Instant = match &mut self.adaptive {
            None => rk4_step(veh, &self.drive, &held, &mut self.x, dt_s),
            Some(solver) => {
                let mut d0 = [0.0; N];
                let start = rhs(veh, &self.drive, &held, &self.x, &mut d0);
                let drive = &self.drive;
                let mut f = |_t: f64, y: &[f64], dy: &mut [f64]| {
                    if let (Ok(y), Ok(dy)) = (<&[f64; N]>::try_from(y), <&mut [f64; N]>::try_from(dy)) {
                        rhs(veh, drive, &held, y, dy);
                    }
                };
                let t0 = self.time_s;
                // On a solver failure the state holds the last accepted point; the run goes on
                // (the audit shows any loss of accuracy).
                let _ = match solver {
                    Adaptive::Dopri5(s) => {
                        crate::sim::integrate::Integrator::integrate(s, &mut f, t0, t0 + dt_s, &mut self.x)
                    }
                    Adaptive::Rodas4(s) => {
                        crate::sim::integrate::Integrator::integrate(s, &mut f, t0, t0 + dt_s, &mut self.x)
                    }
                };
                if self.x[SPEED] < 0.0 {
                    self.x[SPEED] = 0.0;
                }
                start
            }
        };
        self.time_s += dt_s;
        self.control_elapsed_s += dt_s;
        self.bus_voltage_v = start.battery_voltage_v;
        let end = &start;

        // Statistics.
        let st = &mut self.stats;
        let d_dist = 0.5 * (x0[SPEED] + self.x[SPEED]) * dt_s;
        st.duration_s += dt_s;
        st.distance_m += d_dist;
        let err = self.x[SPEED] - v_ref_end;
        self.dyn_stats.speed_error_sq_s += err * err * dt_s;
        if err.abs() > DYNAMIC_TRACE_TOLERANCE_MPS {
            st.trace_miss_s += dt_s;
        }
        st.trace_miss_max_mps = st.trace_miss_max_mps.max(err.abs());
        let mut limits = Limits::default();
        if end.battery_limited || cmd.limits.contains(Limits::BATTERY) {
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
        if !req.regen_allowed && pedals.brake > 0.0 {
            limits |= Limits::REGEN_INHIBITED;
        }
        if end.held && pedals.throttle > 0.0 {
            limits |= Limits::BREAKAWAY;
        }
        let i = end.battery_current_a;
        let p = i * end.battery_voltage_v;
        st.peak_discharge_current_a = st.peak_discharge_current_a.max(i);
        st.peak_charge_current_a = st.peak_charge_current_a.max(-i);
        st.peak_discharge_power_w = st.peak_discharge_power_w.max(p);
        st.peak_charge_power_w = st.peak_charge_power_w.max(-p);
        let shaft_w = end.drive.shaft_torque_nm * end.motor_speed_radps;
        st.peak_motor_power_w = st.peak_motor_power_w.max(shaft_w);
        st.peak_motor_torque_nm = st.peak_motor_torque_nm.max(end.drive.shaft_torque_nm.abs());
        st.min_voltage_v = st.min_voltage_v.min(end.battery_voltage_v);
        let soc_min = veh.battery.soc_min();
        if st.soc_min_reached_s.is_none() && self.x[BATTERY] <= soc_min {
            let f = if x0[BATTERY] > self.x[BATTERY] {
                ((x0[BATTERY] - soc_min) / (x0[BATTERY] - self.x[BATTERY])).clamp(0.0, 1.0)
            } else {
                1.0
            };
            st.soc_min_reached_s = Some(self.time_s + (f - 1.0) * dt_s);
            st.soc_min_reached_distance_m = Some(st.distance_m + (f - 1.0) * d_dist);
        }

        self.last = LastStep { held, limits, pedals, v_ref_end, grade_rad, dt_s };
    }

    /// The record of the step just taken, with the algebraic values at its end.
    fn finish_record(&mut self) -> &StepRecord {
        let veh = &self.vehicle;
        let LastStep { mut held, limits, pedals, v_ref_end, grade_rad, dt_s } = self.last;
        held.sample_pack(veh, self.x[BATTERY]);
        let cmd = held.cmd;
        let mut scratch = [0.0; N];
        let end: Instant = rhs(veh, &self.drive, &held, &self.x, &mut scratch);
        let r = veh.body.wheel_radius_m;
        let st = &self.stats;
        let i = end.battery_current_a;
        let p = i * end.battery_voltage_v;
        let shaft_w = end.drive.shaft_torque_nm * end.motor_speed_radps;
        let rec = &mut self.record;
        let v_end = self.x[SPEED];
        let f_total = end.powertrain_force_n + end.brake_force_n;
        *rec = StepRecord {
            time_s: self.time_s,
            dt_s,
            speed_ref_mps: v_ref_end,
            speed_mps: v_end,
            mean_speed_mps: v_end,
            acceleration_mps2: end.acceleration_mps2,
            distance_m: st.distance_m,
            grade_rad,
            forces: end.forces,
            force_inertia_n: veh.body.equivalent_mass_kg * end.acceleration_mps2,
            force_wheel_n: f_total,
            force_friction_brake_n: end.brake_force_n,
            wheel_torque_nm: end.powertrain_force_n * r,
            wheel_speed_radps: v_end / r,
            motor_torque_nm: end.drive.shaft_torque_nm,
            motor_speed_radps: end.motor_speed_radps,
            power_wheel_w: f_total * v_end,
            power_wheel_powertrain_w: end.powertrain_force_n * v_end,
            power_motor_shaft_w: shaft_w,
            power_motor_electrical_w: end.drive.electrical_power_w,
            power_dc_bus_w: end.drive.dc_power_w,
            power_auxiliary_w: end.auxiliary_w,
            power_battery_w: p,
            power_battery_internal_w: end.battery_source_v * i,
            power_battery_loss_w: (end.battery_source_v - end.battery_voltage_v) * i,
            power_friction_brake_w: -end.brake_force_n * v_end,
            battery_current_a: i,
            battery_voltage_v: end.battery_voltage_v,
            battery_ocv_v: end.battery_source_v,
            soc: self.x[BATTERY],
            limits,
            throttle: pedals.throttle,
            brake: pedals.brake,
            winding_current_1_a: end.drive.current_a[0],
            winding_current_2_a: end.drive.current_a[1],
            duty_1: cmd.duty[0],
            duty_2: cmd.duty[1],
        };
        &self.record
    }

    /// The record of the current state (row 0 of a time series).
    pub fn initial_record(&self, v_ref: f64, grade_rad: f64) -> StepRecord {
        StepRecord {
            time_s: self.time_s,
            speed_ref_mps: v_ref,
            speed_mps: self.x[SPEED],
            mean_speed_mps: self.x[SPEED],
            grade_rad,
            soc: self.x[BATTERY],
            battery_voltage_v: self.bus_voltage_v,
            battery_ocv_v: self.bus_voltage_v,
            ..StepRecord::default()
        }
    }

    /// Chooses the integrator (the fixed-step RK4 unless set).
    pub fn set_solver(&mut self, solver: Solver, dt_s: f64) {
        use crate::sim::integrate::{AdaptiveOptions, Dopri5, Rodas4};
        let opts = |rtol: f64| {
            AdaptiveOptions::new(rtol, rtol * 1e-3)
                .and_then(|o| o.with_max_step(dt_s))
                .and_then(|o| o.with_initial_step(dt_s))
        };
        self.adaptive = match solver {
            Solver::Rk4 => None,
            Solver::Dopri5 { rtol } => opts(rtol).ok().map(|o| Adaptive::Dopri5(Dopri5::new(N, o))),
            Solver::Rodas4 { rtol } => opts(rtol).ok().map(|o| Adaptive::Rodas4(Rodas4::new(N, o))),
        };
    }

    /// Runs a whole cycle at `opts.dt_s`, recording every `opts.sample_s`.
    pub fn run<R: Recorder>(&mut self, cycle: &DriveCycle, opts: &DynamicOptions, recorder: &mut R) {
        self.set_solver(opts.solver, opts.dt_s);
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
            self.advance(v_now, || preview_speed.at(now + preview), v_next, grade.at(now), next - now);
            v_now = v_next;
            if (k + 1) % every == 0 || k + 1 == steps {
                recorder.record(self.finish_record());
            }
        }
    }

    /// The energy ledger so far.
    pub fn ledger(&self) -> EnergyLedger {
        let e = |k: Energy| self.x[energy(k)];
        EnergyLedger {
            battery_internal_j: e(Energy::BatteryInternal),
            battery_internal_discharge_j: e(Energy::BatteryInternalDischarge),
            battery_discharge_j: e(Energy::BatteryDischarge),
            battery_regen_j: e(Energy::BatteryRegen),
            battery_loss_j: e(Energy::BatteryLoss),
            auxiliary_j: e(Energy::Auxiliary),
            converter_loss_j: e(Energy::ConverterLoss),
            motor_loss_j: e(Energy::MotorLoss),
            driveline_loss_j: e(Energy::DrivelineLoss),
            friction_brake_j: e(Energy::FrictionBrake),
            rolling_j: e(Energy::Rolling),
            aero_j: e(Energy::Aero),
            grade_j: e(Energy::Grade),
            wheel_positive_j: e(Energy::WheelPositive),
            wheel_braking_j: e(Energy::WheelBraking),
            motor_regen_j: e(Energy::MotorRegen),
        }
    }

    /// The summary of the run so far over `cycle`.
    pub fn summary(&self, cycle: &DriveCycle) -> Summary {
        let ledger = self.ledger();
        let m_e = self.vehicle.body.equivalent_mass_kg;
        let v = self.x[SPEED];
        let kinetic = 0.5 * m_e * (v * v - self.initial_speed_mps * self.initial_speed_mps);
        let stored = self.drive.stored_energy_j(&[self.x[DRIVE], self.x[DRIVE + 1]]) - self.initial_stored_j
            + self.x[energy(Energy::BatteryStored)];
        let mut s = Summary::from_parts(&RunTotals {
            mode: "dynamic",
            vehicle: &self.vehicle.name,
            cycle,
            ledger: &ledger,
            audit: ledger.audit(kinetic, stored),
            stats: &self.stats,
            soc_initial: self.initial_soc,
            soc_final: self.x[BATTERY],
            range: None,
        });
        let d = self.stats.duration_s;
        s.speed_rms_error_mps =
            Some(if d > 0.0 { (self.dyn_stats.speed_error_sq_s / d).sqrt() } else { 0.0 });
        s.pedal_reversals_per_min = Some(self.dyn_stats.reversals.per_minute(d));
        s
    }
}
