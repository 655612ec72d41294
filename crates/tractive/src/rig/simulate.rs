//! The vehicle standing on the rig, simulated in closed loop, beside the same cycle on the road
//! (`tractive rig simulate`, issue 9 item 4; 002's research question 2: does the rig's energy
//! result agree with the road?).
//!
//! **The rig** is a plant of parts ([`rig_plant`]): the vehicle's store on its DC bus; the vehicle's
//! own drive (its machine and converter from the vehicle file) in speed mode, like ELBA's BLDC
//! (002 §3.3.2: "such a speed controller has already been put into use on the vehicle"), turning
//! its driven wheel through the final drive (`N`, the driveline's efficiencies); the wheel on the
//! chained roller without slip ([`crate::mechanics::WheelOnRoller`]: the vehicle's rotating inertia
//! reflected onto the roller, the contact's share `k/n` of the rolling resistance); the roller
//! with the rig's inertia `J_all·n_m2r²`; the rig's PM DC motor through the 24/11 chain
//! ([`crate::mechanics::Gear`], lossless: 002 identified the friction of motor, chain and roller
//! together, Table 2, and that friction is the motor's). The motor's ESCON driver is a current
//! controller: every step `v = K·ω_m + R·i_ref + (L/τ_c)·(i_ref − i)`, a first-order current
//! response of `τ_c` = [`CURRENT_LOOP_TIME_CONSTANT_S`] (002 §4.1.2 omits the 53.6 kHz loop as
//! fast; no supply-voltage limit is modelled, 002 gives none). Every sampling period the encoder
//! angle goes through [`SpeedEstimator`] (speed and FIR acceleration) into the emulation
//! controller ([`Emulation`]), whose clamped current reference the driver then holds; each clamped
//! sample is counted and sized.
//!
//! **The road** is the same vehicle node, drive and speed loop on the road ([`road_plant`]), with
//! the equivalent mass the rig emulates.
//!
//! **Inertia.** The rig turns the vehicle's rotating parts itself — taken as all of them,
//! `m_e,vehicle − m` at the tyre (for ELBA the BLDC rotor through `G = 10` is 44.5 of 51.6 kg; the
//! undriven wheels' share is counted too, the assumption) — so the controller emulates
//! `m_e − m_rot` ([`SimulateSummary::controller_mass_kg`]). 002's controller took `δ·m` whole:
//! the run with that setting gives the inertia-mismatch term.
//!
//! **Causes** of the rig-vs-road difference, each from a run with one cause removed:
//! saturation (the driver unlimited), sampling and filter delay (ideal sensing: the true speed and
//! acceleration every millisecond), friction-model error (`friction_error`: the real rig's friction
//! `(1 + f)·` the rig file's, which the controller keeps compensating), and what remains (the current
//! response, the speed loop's different plant). Validity: emulating more inertia than the rig has
//! from measured acceleration is stable only with the vehicle's speed loop in control (the roller
//! alone, `m_phys·a(t) = F − m_emul·a(t − d)`, diverges for `m_emul > m_phys`); where the vehicle
//! cannot follow the cycle the run is flagged but means nothing. The battery energy is the store's
//! energy given ([`store_energy_j`]: `∫a·I dt` less the change of its capacitive energy).

use serde::Serialize;

use super::config::Rig;
use super::controller::{Emulation, EmulationInputs};
use super::sensor::SpeedEstimator;
use crate::control::Pi;
use crate::cycle::{Cursor, DriveCycle};
use crate::drive::Drive;
use crate::drive::drive_for;
use crate::drive::terminals::TerminalMachine;
use crate::machines::MotorConfig;
use crate::machines::dc::{DcMachine, Friction, FrictionConfig};
use crate::mechanics::{Gear, Shaft, SlipLaw, WheelOnRoller};
use crate::params::{self, ParamError};
use crate::plant::{Channel, DriveMode, Initial, Plant, PlantBuilder, PlantError, Store, VehicleBody};
use crate::units;
use crate::vehicle::Vehicle;

/// The plant step, s (the rig motor's L/R is 6.7 ms; the speed loops and the controller are far
/// slower).
pub const STEP_S: f64 = 5e-4;
/// The driver's current response, s (002's ESCON loop runs at 53.6 kHz).
pub const CURRENT_LOOP_TIME_CONSTANT_S: f64 = 2e-3;
/// The control period of ideal sensing, s.
pub const IDEAL_SENSING_PERIOD_S: f64 = 1e-3;
/// The vehicle speed loop's natural frequency, rad/s (critically damped on the road's inertia).
pub const SPEED_LOOP_NATURAL_RADPS: f64 = 5.0;
/// The recording interval of the time series, s.
pub const RECORD_PERIOD_S: f64 = 0.1;

/// Options of a simulation.
#[derive(Debug, Clone, PartialEq)]
pub struct SimulateOptions {
    /// The equivalent mass of the road run and of the emulation, kg (default: the vehicle's
    /// `m_e`; rolling and grade keep the test mass, as in [`super::plan`]).
    pub emulated_mass_kg: Option<f64>,
    /// The driver's current limit, A (default: the rig file's).
    pub current_limit_a: Option<f64>,
    /// The real rig's friction is `(1 + f)` times the rig file's, 0 … 10 (default 0).
    pub friction_error: f64,
    /// Run the variants that split the difference by cause.
    pub causes: bool,
    /// Keep the time series.
    pub record: bool,
}

impl Default for SimulateOptions {
    fn default() -> Self {
        Self {
            emulated_mass_kg: None,
            current_limit_a: None,
            friction_error: 0.0,
            causes: true,
            record: false,
        }
    }
}

/// The rig-vs-road difference by cause, kWh (each: energy with the cause − without it).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Causes {
    /// The driver limit.
    pub saturation_kwh: f64,
    /// The speed sensor's sampling and FIR delay (and the controller's period).
    pub sampling_kwh: f64,
    /// The controller's friction model against the real rig's (`friction_error`).
    pub friction_model_kwh: f64,
    /// The rest: the driver's current response, the speed loop on the rig's plant.
    pub remainder_kwh: f64,
    /// What a controller emulating `δ·m` whole (002), not subtracting the vehicle's rotating parts
    /// the rig turns anyway, would add (not part of the difference above).
    pub inertia_mismatch_kwh: f64,
    /// The rig's energy with the driver unlimited, kWh.
    pub energy_unlimited_kwh: f64,
    /// … and with ideal sensing too, kWh.
    pub energy_ideal_sensing_kwh: f64,
    /// … and without friction-model error too, kWh.
    pub energy_exact_friction_kwh: f64,
    /// The rig's energy with 002's `δ·m` setting, kWh.
    pub energy_inertia_002_kwh: f64,
}

/// `summary.json` of a simulation.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SimulateSummary {
    /// Vehicle name.
    pub vehicle: String,
    /// Rig name.
    pub rig: String,
    /// Cycle name.
    pub cycle: String,
    /// Cycle duration, s.
    pub duration_s: f64,
    /// The equivalent mass emulated (and driven on the road), kg.
    pub emulated_mass_kg: f64,
    /// The vehicle's rotating parts the rig turns, as a mass at the tyre, kg.
    pub vehicle_rotating_mass_kg: f64,
    /// What the controller emulates, `m_e − m_rot`, kg (it subtracts the rig's own `m_rig` itself).
    pub controller_mass_kg: f64,
    /// The rig's rotating mass at the roller surface, kg.
    pub rig_equivalent_mass_kg: f64,
    /// The driver's current limit, A.
    pub current_limit_a: f64,
    /// The speed sensor's sampling period, s.
    pub sample_period_s: f64,
    /// Friction-model error `f`.
    pub friction_error: f64,
    /// The vehicle's battery energy on the rig, kWh (discharge positive).
    pub energy_rig_kwh: f64,
    /// … on the road, kWh.
    pub energy_road_kwh: f64,
    /// `(rig − road)/|road|`.
    pub energy_difference_fraction: f64,
    /// Share of the time the current reference was clamped at the driver limit.
    pub saturated_time_fraction: f64,
    /// Clamped control samples.
    pub saturated_samples: usize,
    /// Largest current the controller asked for, A.
    pub peak_current_demand_a: f64,
    /// Largest force not applied because of the limit, N.
    pub peak_force_shortfall_n: f64,
    /// Share of the time the rig motor ran beyond the driver's speed limit (flagged, not stopped).
    pub over_speed_time_fraction: f64,
    /// Roller surface distance, m.
    pub distance_rig_m: f64,
    /// Road distance, m.
    pub distance_road_m: f64,
    /// RMS of (roller surface speed − cycle speed), m/s.
    pub speed_error_rms_rig_mps: f64,
    /// RMS of (vehicle speed − cycle speed) on the road, m/s.
    pub speed_error_rms_road_mps: f64,
    /// The rig plant's energy-audit residual (fraction).
    pub audit_residual_rig: f64,
    /// The road plant's.
    pub audit_residual_road: f64,
    /// The difference by cause (when asked for).
    pub causes: Option<Causes>,
}

/// The recorded columns, every [`RECORD_PERIOD_S`].
pub const COLUMNS: [&str; 16] = [
    "time_s",
    "cycle_speed_mps",
    "road_speed_mps",
    "rig_speed_mps",
    "measured_speed_mps",
    "estimated_acceleration_mps2",
    "current_demand_a",
    "current_ref_a",
    "current_a",
    "force_demand_n",
    "force_applied_n",
    "saturated",
    "energy_road_j",
    "energy_rig_j",
    "motor_torque_road_nm",
    "motor_torque_rig_nm",
];

/// A simulation.
#[derive(Debug, Clone, PartialEq)]
pub struct Simulation {
    /// The summary.
    pub summary: SimulateSummary,
    /// Column names ([`COLUMNS`]).
    pub names: Vec<&'static str>,
    /// Columns (empty unless recorded).
    pub columns: Vec<Vec<f64>>,
}

/// The energy the store has given since the start, J: its source's `∫a·I dt` less what its
/// capacitances now hold more (a supercapacitor's whole energy is capacitive).
pub fn store_energy_j(p: &Plant) -> f64 {
    p.channel_j(Channel::StoreInternal) - p.channel_j(Channel::StoreStored)
}

/// The vehicle's rotating parts as a mass at the tyre, `m_e − m`, kg.
pub fn rotating_mass_kg(vehicle: &Vehicle) -> f64 {
    (vehicle.body.equivalent_mass_kg - vehicle.body.mass_kg).max(0.0)
}

/// The vehicle's speed loop, the same on the road and on the rig (the vehicle's controller does
/// not know where it stands): critically damped at [`SPEED_LOOP_NATURAL_RADPS`] on the vehicle's
/// own inertia at the motor `m_e·(r_w/N)²`, within its torque.
fn speed_loop(vehicle: &Vehicle, m_e: f64) -> Result<Pi, ParamError> {
    let g = vehicle.driveline.gear_ratio / vehicle.body.wheel_radius_m;
    let j = m_e / (g * g);
    let w = SPEED_LOOP_NATURAL_RADPS;
    let t_max = vehicle.machine.max_motoring_torque_nm(0.0);
    let t_min = -vehicle.machine.max_regen_torque_nm(0.0);
    Pi::new("speed_loop", 2.0 * w * j, w * w * j, t_min.min(0.0), t_max.max(0.0))
}

fn store(vehicle: &Vehicle) -> Store {
    match &vehicle.store {
        Some(st) => Store::Dynamic(st.clone()),
        None => Store::Pack(vehicle.battery.clone()),
    }
}

/// The road: the vehicle (equivalent mass `m_e`) with its drive in speed mode (`motor`).
pub fn road_plant(vehicle: &Vehicle, m_e: f64) -> Result<Plant, PlantError> {
    let mut b = PlantBuilder::new().bus("battery", store(vehicle), vehicle.auxiliaries.clone())?;
    let mut body = vehicle.body.clone();
    body.equivalent_mass_kg = m_e;
    let node = b.vehicle(
        "vehicle",
        VehicleBody { body, road_load: vehicle.road_load, driveline: vehicle.driveline },
    )?;
    let pi = speed_loop(vehicle, vehicle.body.equivalent_mass_kg)?;
    let drive = drive_for(&vehicle.machine, vehicle.motor_controller.as_ref(), vehicle.converter)?;
    b.drive("motor", drive, node, DriveMode::Speed { pi })?;
    b.build(&Initial::default())
}

/// The rig's friction beyond the rig file's, `f·T_f`, as a law at the roller: `n·f·T_f(n·ω_r)`.
fn extra_friction(rig: &Rig, f: f64) -> Result<Option<Friction>, ParamError> {
    if f == 0.0 {
        return Ok(None);
    }
    let MotorConfig::PermanentMagnetDc(pm) = &rig.config.motor else {
        return Err(ParamError::invalid("motor.model", "a rig's load motor is permanent_magnet_dc"));
    };
    let (c, n) = (&pm.friction, rig.chain_ratio);
    let k = |x: f64| x * f * n;
    let cfg = FrictionConfig {
        coulomb_torque_nm: k(c.coulomb_torque_nm),
        viscous_nm_s_per_rad: k(c.viscous_nm_s_per_rad) * n,
        reverse_coulomb_torque_nm: c.reverse_coulomb_torque_nm.map(k),
        reverse_viscous_nm_s_per_rad: c.reverse_viscous_nm_s_per_rad.map(|x| k(x) * n),
        smoothing_speed_radps: Some(
            c.smoothing_speed_radps.unwrap_or(crate::machines::dc::config::DEFAULT_SMOOTHING_SPEED_RADPS) / n,
        ),
    };
    Friction::from_config(&cfg, "friction_error").map(Some)
}

/// The vehicle on the rig: `battery`, `motor` (the vehicle's drive, speed mode, through its final
/// drive on the wheel), the wheel merged into `roller` without slip, `rig_motor` (the load motor
/// at its terminals, through the chain); the real rig's friction `(1 + friction_error)·` the rig
/// file's (the extra on the roller's bearings).
pub fn rig_plant(vehicle: &Vehicle, rig: &Rig, friction_error: f64) -> Result<Plant, PlantError> {
    let mut b = PlantBuilder::new().bus("battery", store(vehicle), vehicle.auxiliaries.clone())?;
    let n = rig.chain_ratio;
    let j_roller = rig.inertia_at_motor_kgm2() * n * n;
    let roller = b.shaft(
        "roller",
        Shaft::new("roller.inertia", j_roller, extra_friction(rig, friction_error)?)?,
        None,
    )?;
    let r_w = vehicle.body.wheel_radius_m;
    let share = f64::from(rig.wheels_on_rollers) / f64::from(rig.vehicle_wheels);
    let (f0, f1, _) = vehicle.road_load.coast_down_coefficients();
    let slip = match &rig.slip {
        Some(c) => Some(SlipLaw::new(
            "contact.slip",
            c.normal_force_n.unwrap_or(
                vehicle.body.mass_kg * vehicle.environment.gravity_mps2 * f64::from(rig.wheels_on_rollers)
                    / f64::from(rig.vehicle_wheels),
            ),
            c.slip_stiffness,
            c.adhesion_coefficient,
            c.speed_floor_mps.unwrap_or(super::config::SLIP_SPEED_FLOOR_MPS),
        )?),
        None => None,
    };
    let contact = WheelOnRoller::new(
        "contact",
        r_w,
        rig.roller_radius_m,
        rotating_mass_kg(vehicle) * r_w * r_w,
        [share * f0, share * f1],
        slip,
    )?;
    let wheel = b.wheel_on_roller("wheel", contact, roller)?;
    let dl = vehicle.driveline;
    let final_drive = Gear::new("driveline", dl.gear_ratio, dl.efficiency_motoring, dl.efficiency_regen)?;
    let pi = speed_loop(vehicle, vehicle.body.equivalent_mass_kg)?;
    let drive = drive_for(&vehicle.machine, vehicle.motor_controller.as_ref(), vehicle.converter)?;
    b.drive_geared("motor", drive, wheel, DriveMode::Speed { pi }, final_drive)?;
    let load =
        Drive::Terminals(Box::new(TerminalMachine::Dc(Box::new(DcMachine::PermanentMagnet(rig.motor)))));
    b.drive_geared("rig_motor", load, roller, DriveMode::Voltage, Gear::ideal("chain", n)?)?;
    b.build(&Initial::default())
}

/// One run's results.
#[derive(Debug, Clone, Default)]
struct Run {
    energy_j: f64,
    distance_m: f64,
    speed_error_sq_s: f64,
    saturated_time_s: f64,
    saturated_samples: usize,
    peak_demand_a: f64,
    peak_shortfall_n: f64,
    over_speed_s: f64,
    residual: f64,
    /// Per record: cycle speed, speed, and the rig's columns.
    rows: Vec<[f64; 16]>,
}

/// How a rig run is set up.
#[derive(Debug, Clone, Copy)]
struct Variant {
    limit_a: f64,
    ideal_sensing: bool,
    controller_mass_kg: f64,
    friction_error: f64,
}

fn steps(cycle: &DriveCycle) -> usize {
    (cycle.duration_s() / STEP_S).round().max(1.0) as usize
}

fn record_every() -> usize {
    (RECORD_PERIOD_S / STEP_S).round() as usize
}

/// What [`simulate_observed`] tells its observer: the pass (`on the road`, `on the rig`, `on the rig
/// without the current limit`, …) and its simulated time, s, every recorded period.
pub type PassObserver<'a> = &'a mut dyn FnMut(&'static str, f64);

fn run_road(
    vehicle: &Vehicle,
    cycle: &DriveCycle,
    m_e: f64,
    record: bool,
    at: PassObserver<'_>,
) -> Result<Run, PlantError> {
    let mut p = road_plant(vehicle, m_e)?;
    let (t, v) = (cycle.time_s(), cycle.speed_mps());
    let mut speed = Cursor::new(t, v);
    let g = vehicle.driveline.gear_ratio / vehicle.body.wheel_radius_m;
    let i_ref = p.input_index("motor.speed_ref_radps")?;
    let mut r = Run::default();
    let (h, t0) = (STEP_S, t[0]);
    for k in 0..steps(cycle) {
        let time = t0 + k as f64 * h;
        if k % record_every() == 0 {
            at("on the road", time);
        }
        if record && k % record_every() == 0 {
            let mut row = [0.0; 16];
            row[0] = time;
            row[1] = speed.at(time);
            row[2] = p.node_speed(0);
            row[12] = store_energy_j(&p);
            row[14] = p.output("motor.shaft_torque_nm")?;
            r.rows.push(row);
        }
        p.set_input_at(i_ref, speed.at(time + h) * g)?;
        let v0 = p.node_speed(0);
        p.step(h)?;
        let v1 = p.node_speed(0);
        r.distance_m += 0.5 * (v0 + v1) * h;
        let e = v1 - speed.at(time + h);
        r.speed_error_sq_s += e * e * h;
    }
    r.energy_j = store_energy_j(&p);
    r.residual = p.audit().residual_fraction;
    Ok(r)
}

fn run_rig(
    vehicle: &Vehicle,
    rig: &Rig,
    cycle: &DriveCycle,
    v: Variant,
    record: bool,
    pass: (&'static str, PassObserver<'_>),
) -> Result<Run, PlantError> {
    let (pass, at) = pass;
    let mut p = rig_plant(vehicle, rig, v.friction_error)?;
    let mut limited = rig.clone();
    limited.driver.current_limit_a = v.limit_a;
    let emulation = Emulation::new(&limited, vehicle.road_load, v.controller_mass_kg)?;
    let estimator = SpeedEstimator::new(rig);
    let mut est = estimator.at_rest(0.0);
    let (t, speeds, grades) = (cycle.time_s(), cycle.speed_mps(), cycle.grade_rad());
    let (mut speed, mut grade) = (Cursor::new(t, speeds), Cursor::new(t, grades));
    let g = vehicle.driveline.gear_ratio / vehicle.body.wheel_radius_m;
    let (i_speed, i_volt) =
        (p.input_index("motor.speed_ref_radps")?, p.input_index("rig_motor.armature_voltage_v")?);
    let m = &rig.motor;
    let (k_e, r_a, l_a) = (m.flux_constant_v_s_per_rad(), m.resistance_ohm(), m.inductance_h());
    let (r_r, r_eq) = (rig.roller_radius_m, rig.equivalent_radius_m());
    let period = if v.ideal_sensing { IDEAL_SENSING_PERIOD_S } else { rig.sample_period_s };
    let every = (period / STEP_S).round().max(1.0) as usize;
    let (h, t0) = (STEP_S, t[0]);
    let mut r = Run::default();
    let (mut angle, mut last_surface) = (0.0, 0.0);
    let (mut measured, mut accel) = (0.0, 0.0);
    let mut cmd = emulation.command(&EmulationInputs {
        time_s: t0,
        speed_mps: 0.0,
        acceleration_mps2: 0.0,
        grade_rad: grade.at(t0),
    });
    cmd.current_ref_a = 0.0;
    cmd.applied_force_n = 0.0;
    cmd.saturation = None;
    for k in 0..steps(cycle) {
        let time = t0 + k as f64 * h;
        // The controller's sample: the encoder read one period after the last.
        if k > 0 && k % every == 0 {
            let surface = p.node_speed(0) * r_r;
            (measured, accel) = if v.ideal_sensing {
                (surface, (surface - last_surface) / period)
            } else {
                let (next, e) = estimator.sample(&est, angle);
                est = next;
                (e.speed_mps, e.acceleration_mps2)
            };
            last_surface = surface;
            cmd = emulation.command(&EmulationInputs {
                time_s: time,
                speed_mps: measured,
                acceleration_mps2: accel,
                grade_rad: grade.at(time),
            });
            r.peak_demand_a = r.peak_demand_a.max(cmd.current_demand_a.abs());
            if let Some(s) = cmd.saturation {
                r.saturated_time_s += period;
                r.saturated_samples += 1;
                r.peak_shortfall_n = r.peak_shortfall_n.max(s.force_shortfall_n);
            }
        }
        let w_m = p.drive_speed_radps(1);
        let i_a = p.drive_currents_a(1)[0];
        if k % record_every() == 0 {
            at(pass, time);
        }
        if record && k % record_every() == 0 {
            r.rows.push([
                time,
                speed.at(time),
                0.0,
                p.node_speed(0) * r_r,
                measured,
                accel,
                cmd.current_demand_a,
                cmd.current_ref_a,
                i_a,
                cmd.motor_force_n,
                -k_e * i_a / r_eq,
                if cmd.saturation.is_some() { 1.0 } else { 0.0 },
                0.0,
                store_energy_j(&p),
                0.0,
                p.output("motor.shaft_torque_nm")?,
            ]);
        }
        p.set_input_at(i_speed, speed.at(time + h) * g)?;
        let i_ref = cmd.current_ref_a;
        p.set_input_at(i_volt, k_e * w_m + r_a * i_ref + l_a / CURRENT_LOOP_TIME_CONSTANT_S * (i_ref - i_a))?;
        let v0 = p.node_speed(0) * r_r;
        p.step(h)?;
        let w1 = p.drive_speed_radps(1);
        angle += 0.5 * (w_m + w1) * h;
        if w1.abs() > rig.driver.max_speed_radps {
            r.over_speed_s += h;
        }
        let v1 = p.node_speed(0) * r_r;
        r.distance_m += 0.5 * (v0 + v1) * h;
        let e = v1 - speed.at(time + h);
        r.speed_error_sq_s += e * e * h;
    }
    r.energy_j = store_energy_j(&p);
    r.residual = p.audit().residual_fraction;
    Ok(r)
}

/// Simulates `vehicle` on `rig` over `cycle` and the same cycle on the road.
pub fn simulate(
    vehicle: &Vehicle,
    rig: &Rig,
    cycle: &DriveCycle,
    o: &SimulateOptions,
) -> Result<Simulation, PlantError> {
    simulate_observed(vehicle, rig, cycle, o, &mut |_, _| {})
}

/// As [`simulate`], telling `at` which pass runs and its simulated time (a CLI's progress, or
/// where a signal stopped it).
pub fn simulate_observed(
    vehicle: &Vehicle,
    rig: &Rig,
    cycle: &DriveCycle,
    o: &SimulateOptions,
    at: PassObserver<'_>,
) -> Result<Simulation, PlantError> {
    let m_e = match o.emulated_mass_kg {
        Some(m) => params::within("mass", m, 1e-3, 1e5)?,
        None => vehicle.body.equivalent_mass_kg,
    };
    let limit = match o.current_limit_a {
        Some(a) => params::within("current_limit", a, 1e-3, 1e5)?,
        None => rig.driver.current_limit_a,
    };
    let friction_error = params::within("friction_error", o.friction_error, 0.0, 10.0)?;
    let m_rot = rotating_mass_kg(vehicle);
    let controller_mass_kg = m_e - m_rot;
    if controller_mass_kg < 1e-3 {
        return Err(ParamError::OutOfRange {
            field: "mass".into(),
            value: m_e,
            allowed: format!(
                "> {m_rot:.3} kg: the vehicle's rotating parts on the rig alone have that much equivalent mass"
            ),
        }
        .into());
    }
    let road = run_road(vehicle, cycle, m_e, o.record, &mut *at)?;
    let main = Variant { limit_a: limit, ideal_sensing: false, controller_mass_kg, friction_error };
    let rig_run = run_rig(vehicle, rig, cycle, main, o.record, ("on the rig", &mut *at))?;
    let kwh = |j: f64| j / units::J_PER_KWH;
    let causes = if o.causes {
        let unlimited = Variant { limit_a: 1e5, ..main };
        let e_unlimited = run_rig(
            vehicle,
            rig,
            cycle,
            unlimited,
            false,
            ("on the rig without the current limit", &mut *at),
        )?
        .energy_j;
        let ideal = Variant { ideal_sensing: true, ..unlimited };
        let e_ideal =
            run_rig(vehicle, rig, cycle, ideal, false, ("on the rig with ideal sensing", &mut *at))?.energy_j;
        let e_exact = if friction_error == 0.0 {
            e_ideal
        } else {
            let exact = Variant { friction_error: 0.0, ..ideal };
            run_rig(vehicle, rig, cycle, exact, false, ("on the rig with exact friction", &mut *at))?.energy_j
        };
        let inertia_002 = Variant { controller_mass_kg: m_e, ..main };
        let e_002 =
            run_rig(vehicle, rig, cycle, inertia_002, false, ("on the rig with 002's inertia", &mut *at))?
                .energy_j;
        Some(Causes {
            saturation_kwh: kwh(rig_run.energy_j - e_unlimited),
            sampling_kwh: kwh(e_unlimited - e_ideal),
            friction_model_kwh: kwh(e_ideal - e_exact),
            remainder_kwh: kwh(e_exact - road.energy_j),
            inertia_mismatch_kwh: kwh(e_002 - rig_run.energy_j),
            energy_unlimited_kwh: kwh(e_unlimited),
            energy_ideal_sensing_kwh: kwh(e_ideal),
            energy_exact_friction_kwh: kwh(e_exact),
            energy_inertia_002_kwh: kwh(e_002),
        })
    } else {
        None
    };
    let duration = cycle.duration_s();
    let summary = SimulateSummary {
        vehicle: vehicle.name.clone(),
        rig: rig.name.clone(),
        cycle: cycle.name().to_owned(),
        duration_s: duration,
        emulated_mass_kg: m_e,
        vehicle_rotating_mass_kg: m_rot,
        controller_mass_kg,
        rig_equivalent_mass_kg: rig.equivalent_mass_kg(),
        current_limit_a: limit,
        sample_period_s: rig.sample_period_s,
        friction_error,
        energy_rig_kwh: kwh(rig_run.energy_j),
        energy_road_kwh: kwh(road.energy_j),
        energy_difference_fraction: (rig_run.energy_j - road.energy_j) / road.energy_j.abs().max(1e-300),
        saturated_time_fraction: rig_run.saturated_time_s / duration,
        saturated_samples: rig_run.saturated_samples,
        peak_current_demand_a: rig_run.peak_demand_a,
        peak_force_shortfall_n: rig_run.peak_shortfall_n,
        over_speed_time_fraction: rig_run.over_speed_s / duration,
        distance_rig_m: rig_run.distance_m,
        distance_road_m: road.distance_m,
        speed_error_rms_rig_mps: (rig_run.speed_error_sq_s / duration).sqrt(),
        speed_error_rms_road_mps: (road.speed_error_sq_s / duration).sqrt(),
        audit_residual_rig: rig_run.residual,
        audit_residual_road: road.residual,
        causes,
    };
    let mut columns = vec![Vec::new(); COLUMNS.len()];
    for (mut row, road_row) in rig_run.rows.into_iter().zip(road.rows) {
        row[2] = road_row[2];
        row[12] = road_row[12];
        row[14] = road_row[14];
        for (c, x) in columns.iter_mut().zip(row) {
            c.push(x);
        }
    }
    Ok(Simulation { summary, names: COLUMNS.to_vec(), columns })
}
