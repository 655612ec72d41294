//! `tractive xil …`: scaled motor-in-the-loop testing (document 004, issue 11). One file per
//! subcommand; a new one is a variant here and a file.

use clap::{Args, Subcommand};

use super::xil_slave;
use crate::CliError;

/// Arguments of `tractive xil`.
#[derive(Args)]
pub struct XilArgs {
    #[command(subcommand)]
    action: XilAction,
}

#[derive(Subcommand)]
enum XilAction {
    /// Serve a co-simulation slave (the vehicle, or the driver with its VCU) over UDP, for a
    /// master in another process (docs/xil.md, docs/xil-frames.md).
    Slave(xil_slave::SlaveArgs),
}

/// Runs the command.
pub fn run(a: XilArgs) -> Result<(), CliError> {
    match a.action {
        XilAction::Slave(s) => xil_slave::run(s),
    }
}
