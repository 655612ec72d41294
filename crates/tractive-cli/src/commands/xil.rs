//! `tractive xil …`: scaled motor-in-the-loop testing (document 004, issue 11). One file per
//! subcommand (`xil_scale.rs`, `xil_benches.rs`, `xil_run.rs`, `xil_slave.rs`); a new one is a
//! variant here and a file.

use clap::{Args, Subcommand};

use super::{xil_benches, xil_run, xil_scale, xil_slave};
use crate::CliError;

/// Arguments of `tractive xil`.
#[derive(Args)]
pub struct XilArgs {
    #[command(subcommand)]
    action: XilAction,
}

#[derive(Subcommand)]
enum XilAction {
    /// Scale the vehicle's traction motor onto a bench's motor under test (004 §5): the scale
    /// factors, both envelopes on normalised axes, each cycle's operating points on the bench and
    /// the overload (points and time outside the bench's continuous envelope).
    Scale(xil_scale::ScaleArgs),
    /// List the built-in XiL bench presets, or print one as an editable bench file.
    Benches(xil_benches::BenchesArgs),
    /// Serve a co-simulation slave (the vehicle, or the driver with its VCU) over UDP, for a
    /// master in another process (docs/xil.md, docs/xil-frames.md).
    Slave(xil_slave::SlaveArgs),
    /// Close 004's loop over a cycle: the vehicle model and its driver/VCU with the motor on the
    /// virtual bench (scaled down and back up), offline or in wall-clock time; the bench's energy
    /// upscaled to the vehicle's battery.
    Run(xil_run::RunArgs),
}

/// Runs the command.
pub fn run(a: XilArgs) -> Result<(), CliError> {
    match a.action {
        XilAction::Scale(s) => xil_scale::run(s),
        XilAction::Benches(b) => xil_benches::run(b),
        XilAction::Slave(s) => xil_slave::run(s),
        XilAction::Run(r) => xil_run::run(r),
    }
}
