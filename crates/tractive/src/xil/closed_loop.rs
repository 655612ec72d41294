//! 004's closed loop: the vehicle model and its driver/VCU as co-simulation slaves, the virtual
//! bench behind the scaling, and the data logger, under the co-simulation master.
//!
//! ```text
//!   driver (cycle, 004 PI + anticipative, VCU eq. 2) ──torque_request_nm──► bench: ×k_τ → motor under test
//!        ▲  speed, torque limits, SOC                                          │ τ̃_fb = eq. 7 − τ̂_f
//!        │                                                                    ▼ ×1/k_τ
//!   vehicle (bmw-i3 plant: its drive follows the bench's torque) ◄──motor_torque_nm── bench
//!        │ speed_mps ──────────────────────────────► bench: ×k_ω·N/r_w → load machine's speed reference
//!   friction brake, pedals, grade: driver → vehicle;   every signal the report needs → monitor
//! ```
//!
//! The vehicle's own drive (the `bmw-i3` preset's efficiency map) takes the bench's torque as its
//! torque request and follows it at once within its envelope, so the vehicle model is driven by
//! the bench's measured torque — 004's loop — while its battery books the preset map's losses
//! for that torque (a figure beside the upscaled one). Every slave steps once per master step
//! (the bench in its own micro-steps); the Jacobi exchange gives each link one master step of
//! delay: driver → bench → vehicle → driver is three steps, 0.3 ms at 10 kHz.

use crate::cosim::{Clock, ExchangeLog, MasterBuilder, MasterError, MasterOptions, RunReport, SlaveOptions};
use crate::cycle::DriveCycle;
use crate::params::{self, ParamError};
use crate::plant::PlantError;
use crate::sim::dynamic::driver_slave::{DRIVER_TO_VEHICLE, VEHICLE_TO_DRIVER};
use crate::sim::dynamic::{DriverSlave, VehicleSlave};
use crate::vehicle::Vehicle;

use super::XilBench;
use super::bench_ledger::BenchLedger;
use super::bench_slave::{BenchSlave, LoopScale};
use super::monitor::{COLUMNS, LoopFigures, Monitor};
use super::upscale::Upscaler;
use super::virtual_bench::{BenchEnergy, VirtualBench, VirtualBenchParams};

/// Slave names (the log's columns are `slave.signal`).
pub const VEHICLE: &str = "vehicle";
/// See [`VEHICLE`].
pub const DRIVER: &str = "driver";
/// See [`VEHICLE`].
pub const BENCH: &str = "bench";
/// See [`VEHICLE`].
pub const MONITOR: &str = "logger";

/// How the loop runs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClosedLoopOptions {
    /// The master step `H`, s (004: the real-time master; 1e-4 for 10 kHz).
    pub master_step_s: f64,
    /// Offline or wall-clock.
    pub clock: Clock,
    /// The time series' sample period, s.
    pub sample_s: f64,
}

impl ClosedLoopOptions {
    /// Validated: `H` in [1 µs, 10 ms], the sample period in [H, 10 s].
    pub fn new(master_step_s: f64, clock: Clock, sample_s: f64) -> Result<Self, ParamError> {
        let h = params::within("master_step_s", master_step_s, 1e-6, 1e-2)?;
        Ok(Self { master_step_s: h, clock, sample_s: params::within("sample_s", sample_s, h, 10.0)? })
    }
}

/// Why the loop could not be built or run.
#[derive(Debug, thiserror::Error)]
pub enum ClosedLoopError {
    /// A bad parameter.
    #[error(transparent)]
    Param(#[from] ParamError),
    /// A plant could not be assembled.
    #[error(transparent)]
    Plant(#[from] PlantError),
    /// The master stopped.
    #[error(transparent)]
    Master(#[from] MasterError),
}

/// What a closed-loop run gives.
#[derive(Debug, Clone)]
pub struct ClosedLoopRun {
    /// The master's report (exchanges, overruns, jitter).
    pub report: RunReport,
    /// The monitor's figures.
    pub figures: LoopFigures,
    /// The bench's energy ledger.
    pub ledger: BenchLedger,
    /// The bench plant's own audit residual (fraction).
    pub plant_audit_residual_fraction: f64,
    /// The DC energies the bench measured.
    pub bench_energy: BenchEnergy,
    /// Micro-steps a bench machine sat at its current limit.
    pub saturated_micro_steps: u64,
    /// The bench's micro-step, s, and micro-steps taken.
    pub bench_micro_step_s: f64,
    /// Micro-steps the bench took.
    pub bench_micro_steps: u64,
    /// The scaling.
    pub scale: LoopScale,
    /// The time series' columns (`time_s` first) and rows.
    pub columns: Vec<(&'static str, &'static str)>,
    /// Rows at the sample period.
    pub rows: Vec<Vec<f64>>,
}

impl ClosedLoopRun {
    /// The upscaled consumption at the EV's battery, Wh/km.
    pub fn upscaled_wh_per_km(&self) -> f64 {
        self.figures.upscaled.battery_j / 3600.0 / (self.figures.distance_m / 1000.0)
    }

    /// The vehicle model's own battery consumption (its map at the bench's torque), Wh/km.
    pub fn vehicle_model_wh_per_km(&self) -> f64 {
        self.figures.vehicle_battery_j / 3600.0 / (self.figures.distance_m / 1000.0)
    }

    /// The DC energy into the motor under test's inverter, Wh.
    pub fn bench_energy_wh(&self) -> f64 {
        self.bench_energy.motor_dc_j / 3600.0
    }
}

/// The vehicle's motor speed per vehicle speed `N/r_w`, rad/s per m/s.
pub fn motor_radps_per_mps(vehicle: &Vehicle) -> f64 {
    vehicle.driveline.gear_ratio / vehicle.body.wheel_radius_m
}

/// Runs `vehicle` on `cycle` with its motor on the virtual bench `bench`, scaled by
/// `torque_scale`, `speed_scale`, the master's exchanges logged to `log`.
pub fn run_closed_loop(
    vehicle: &Vehicle,
    bench: &XilBench,
    cycle: &DriveCycle,
    torque_scale: f64,
    speed_scale: f64,
    opts: &ClosedLoopOptions,
    log: &mut dyn ExchangeLog,
) -> Result<ClosedLoopRun, ClosedLoopError> {
    let scale = LoopScale::new(torque_scale, speed_scale, motor_radps_per_mps(vehicle))?;
    let params = VirtualBenchParams::from_bench(bench)?;
    let upscaler = Upscaler::new(
        &bench.motor.drive,
        &params.friction,
        bench.dc_bus_voltage_v,
        bench.rating.max_torque_nm,
        bench.rating.max_speed_radps,
        torque_scale,
        speed_scale,
    )?;
    let h = opts.master_step_s;
    let mut bench_slave = BenchSlave::new(BENCH, VirtualBench::new(&params, None)?, scale);
    let mut vehicle_slave = VehicleSlave::new(VEHICLE, vehicle.clone(), None, h)?;
    let driver = DriverSlave::new(DRIVER, vehicle.clone(), vehicle.dynamic_parts()?, cycle.clone());
    let mut monitor = Monitor::new(MONITOR, upscaler, opts.sample_s);
    let t0 = cycle.time_s()[0];
    let one = SlaveOptions::default();
    let report = {
        let mut b = MasterBuilder::new()
            .slave(driver, one)
            .slave(&mut vehicle_slave, one)
            .slave(&mut bench_slave, one)
            .slave(&mut monitor, one)
            .connect_all(&VEHICLE_TO_DRIVER)
            .connect("driver.torque_request_nm", "bench.torque_request_nm")
            .connect("vehicle.speed_mps", "bench.vehicle_speed_mps")
            .connect("bench.motor_torque_nm", "vehicle.torque_request_nm")
            .connect_all(&DRIVER_TO_VEHICLE);
        for (name, _) in COLUMNS {
            let from = match name {
                "speed_ref_mps" | "torque_request_nm" => format!("{DRIVER}.{name}"),
                "speed_mps" | "distance_m" | "battery_power_w" => format!("{VEHICLE}.{name}"),
                _ => format!("{BENCH}.{name}"),
            };
            b = b.connect(&from, &format!("{MONITOR}.{name}"));
        }
        let mut master = b.build(MasterOptions::new(h, t0)?)?;
        master.run(t0 + cycle.duration_s(), &opts.clock, log)?
    };
    let vb = bench_slave.bench();
    let mut columns = vec![("time_s", "s")];
    columns.extend(COLUMNS);
    Ok(ClosedLoopRun {
        report,
        figures: monitor.figures(),
        ledger: BenchLedger::of(vb),
        plant_audit_residual_fraction: vb.plant().audit().residual_fraction,
        bench_energy: *vb.energy(),
        saturated_micro_steps: vb.saturated_micro_steps(),
        bench_micro_step_s: vb.max_micro_step_s(),
        bench_micro_steps: vb.micro_steps(),
        scale,
        columns,
        rows: monitor.rows.iter().map(|r| r.to_vec()).collect(),
    })
}
