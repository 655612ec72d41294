//! `tractive` — the command-line front end of the tractive EV powertrain simulator.
//!
//! Exit codes: 0 success, 2 bad input (a file, a key, an option), 1 anything else (an output file
//! that cannot be written).

mod commands;
mod table;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// Electric-vehicle powertrain simulation.
#[derive(Parser)]
#[command(name = "tractive", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Simulate a vehicle over a drive cycle and print the energy summary.
    Run(commands::run::RunArgs),
    /// Run a vehicle over a cycle in both modes and report how far apart they land.
    Compare(commands::compare::CompareArgs),
    /// Run a machine alone on a test bench (a shaft, a load) driven by an input profile.
    Bench(commands::bench::BenchArgs),
    /// List the built-in vehicle presets, or print one as an editable vehicle file.
    Vehicles(commands::vehicles::VehiclesArgs),
    /// List the built-in drive cycles with their statistics, or describe a cycle file.
    Cycles(commands::cycles::CyclesArgs),
    /// Plan a vehicle's drive cycle on a roller test rig (document 002).
    Rig(commands::rig::RigArgs),
    /// List the built-in roller-rig presets, or print one as an editable rig file.
    Rigs(commands::rigs::RigsArgs),
}

/// An error for the user, with its exit code.
#[derive(Debug)]
pub enum CliError {
    /// Bad input: exit code 2.
    Input(String),
    /// Anything else: exit code 1.
    Other(String),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Run(a) => commands::run::run(a),
        Command::Compare(a) => commands::compare::run(a),
        Command::Bench(a) => commands::bench::run(a),
        Command::Vehicles(a) => commands::vehicles::run(a),
        Command::Cycles(a) => commands::cycles::run(a),
        Command::Rig(a) => commands::rig::run(a),
        Command::Rigs(a) => commands::rigs::run(a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(CliError::Input(m)) => {
            eprintln!("error: {m}");
            ExitCode::from(2)
        }
        Err(CliError::Other(m)) => {
            eprintln!("error: {m}");
            ExitCode::from(1)
        }
    }
}
