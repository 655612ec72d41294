//! `tractive xil …`: scaled motor-in-the-loop testing (document 004, issue 11). One file per
//! subcommand; a new one is a variant here and a file.

use clap::{Args, Subcommand};

use super::xil_run;
use crate::CliError;

/// Arguments of `tractive xil`.
#[derive(Args)]
pub struct XilArgs {
    #[command(subcommand)]
    action: XilAction,
}

#[derive(Subcommand)]
enum XilAction {
    /// Close 004's loop over a cycle: the vehicle model and its driver/VCU with the motor on the
    /// virtual bench (scaled down and back up), offline or in wall-clock time; the bench's energy
    /// upscaled to the vehicle's battery.
    Run(xil_run::RunArgs),
}

/// Runs the command.
pub fn run(a: XilArgs) -> Result<(), CliError> {
    match a.action {
        XilAction::Run(r) => xil_run::run(r),
    }
}
