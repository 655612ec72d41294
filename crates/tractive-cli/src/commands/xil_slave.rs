//! `tractive xil slave --listen ADDR --slave vehicle|driver --vehicle V [--cycle C]`: one
//! co-simulation slave served over UDP until the master sends `Close` (exit 0) or no request
//! comes for `--idle-timeout` seconds (exit 1). The first stdout line says where it listens
//! (`--listen 127.0.0.1:0` takes a free port), so a script or test can read the port; the last
//! says what it served. Malformed frames are answered with an `Error` frame and counted; the
//! slave keeps serving.

use std::time::Duration;

use clap::{Args, ValueEnum};
use tractive::cosim::transport::{ServeOptions, serve};
use tractive::cosim::udp::UdpTransport;
use tractive::cycle::DriveCycle;
use tractive::params;
use tractive::sim::dynamic::{DriverSlave, VehicleSlave};
use tractive::vehicle::Vehicle;

use super::run::input;
use crate::{CliError, flags, outln, print};

/// Which slave to serve.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum SlaveKind {
    /// The vehicle on the road (battery, drive, body) without its driver: inputs the VCU's
    /// torque request, outputs speed, torque limits, SOC.
    Vehicle,
    /// The cycle, the driver and the VCU: inputs the vehicle's speed and limits, outputs the
    /// torque request and the pedals.
    Driver,
}

/// Arguments of `tractive xil slave`.
#[derive(Args)]
pub struct SlaveArgs {
    /// Address to listen on, `IP:PORT` (`127.0.0.1:0`: any free port, printed on the first line).
    #[arg(long, value_name = "IP:PORT")]
    listen: String,
    /// Which slave.
    #[arg(long, value_enum)]
    slave: SlaveKind,
    /// Vehicle preset or file (the driver slave reads its driver, VCU and road load from it).
    #[arg(long, default_value = "bmw-i3")]
    vehicle: String,
    /// Drive cycle, built-in or CSV (the driver slave's).
    #[arg(long, default_value = "nedc")]
    cycle: String,
    /// The vehicle slave's largest RK4 step, s (shortened to what the drive's windings allow).
    #[arg(long, allow_negative_numbers = true, default_value_t = 1e-3, value_name = "S")]
    plant_step: f64,
    /// Stop (exit 1) when no request comes for this long, s.
    #[arg(long, allow_negative_numbers = true, default_value_t = 60.0, value_name = "S")]
    idle_timeout: f64,
    /// The slave id it answers to (docs/xil-frames.md).
    #[arg(long, allow_negative_numbers = true, default_value_t = 0)]
    slave_id: u32,
}

/// Runs the command.
pub fn run(a: SlaveArgs) -> Result<(), CliError> {
    let idle = params::within("--idle-timeout", a.idle_timeout, 1e-3, 86_400.0)
        .map_err(|e| flags::param("--idle-timeout", e, ""))?;
    params::within("--plant-step", a.plant_step, 1e-7, 1.0)
        .map_err(|e| flags::param("--plant-step", e, ""))?;
    let vehicle = Vehicle::load(&a.vehicle).map_err(input)?;
    let mut slave: Box<dyn tractive::cosim::Slave> = match a.slave {
        SlaveKind::Vehicle => {
            Box::new(VehicleSlave::new("vehicle", vehicle, None, a.plant_step).map_err(input)?)
        }
        SlaveKind::Driver => {
            let cycle = DriveCycle::load(&a.cycle).map_err(input)?;
            let parts = vehicle.dynamic_parts().map_err(input)?;
            Box::new(DriverSlave::new("driver", vehicle, parts, cycle))
        }
    };
    let mut transport = UdpTransport::listen(&a.listen)
        .map_err(|e| CliError::Input(format!("`--listen {}`: {e}", a.listen)))?;
    let addr = transport.local_addr().map_err(|e| CliError::Other(e.to_string()))?;
    outln!("listening on udp {addr} (slave `{}`, id {})", slave.name(), a.slave_id)?;
    print::flush()?;
    let opts = ServeOptions { slave_id: a.slave_id, idle_timeout: Some(Duration::from_secs_f64(idle)) };
    let report = serve(&mut *slave, &mut transport, &opts).map_err(|e| CliError::Other(e.to_string()))?;
    outln!(
        "closed by the master: {} steps served, {} malformed frames, {} failed requests",
        report.steps,
        report.malformed,
        report.failed
    )?;
    Ok(())
}
