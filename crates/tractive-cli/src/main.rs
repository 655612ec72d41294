//! `tractive` — the command-line front end of the tractive EV powertrain simulator.
//!
//! Exit codes: 0 success, 2 bad input (a file, a key, an option), 1 anything else (an output file
//! that cannot be written, stdout on a full disk), 141 stdout closed by its reader (`| head`;
//! quiet, as a shell reports a writer stopped by SIGPIPE), 130 and 143 stopped by SIGINT and
//! SIGTERM (outputs as they were, or whole).

mod commands;
mod flags;
mod outputs;
mod print;
mod table;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// What `tractive --help` says after the commands.
const EXAMPLES: &str = "\
Examples:
  tractive run                                     the BMW i3 over the NEDC: energy, losses, range
  tractive run --vehicle muev --cycle udds --mode dynamic --out res/
                                                   a driver follows the trace; time series in res/
  tractive compare --vehicle golf-cart --report r.html
                                                   both modes side by side, as an HTML report
  tractive vehicles show bmw-i3 > car.toml         a preset as a file to edit, then --vehicle car.toml

Vehicle and cycle names are case-insensitive. Exit codes: 0 success, 2 bad input, 1 an output
that cannot be written, 141 stdout closed by its reader.";

/// Simulates an electric vehicle's powertrain — battery, converter, motor, driveline, wheels —
/// over a drive cycle: quasi-statically (the cycle prescribes the speed; energy, losses, range)
/// or dynamically (a driver model follows the cycle; currents and limits in time). Also runs a
/// machine alone on a test bench.
#[derive(Parser)]
#[command(
    name = "tractive",
    version,
    about = "Simulates an electric vehicle's powertrain over a drive cycle: energy use, losses by \
             component, range; quasi-static or dynamic.",
    after_help = EXAMPLES
)]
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
    /// Replay a measurement through a model (a machine on a bench, a vehicle), or compare two run
    /// folders, signal by signal: NRMSE, RMSE, errors, SNR, R².
    Validate(commands::validate::ValidateArgs),
    /// Fit machine, road-load or sensor parameters to test data; write them as vehicle-file sections.
    Fit(commands::fit::FitArgs),
    /// Pack a vehicle or bench file into an FMI 2.0 or 3.0 co-simulation FMU.
    Fmu(commands::fmu::FmuArgs),
    /// Scaled motor-in-the-loop testing (document 004): scale a vehicle's motor onto a bench.
    Xil(commands::xil::XilArgs),
}

/// An error for the user, with its exit code.
#[derive(Debug)]
pub enum CliError {
    /// Bad input: exit code 2.
    Input(String),
    /// Anything else: exit code 1.
    Other(String),
    /// Stdout's reader has gone (`| head`): no message, exit code 141.
    BrokenPipe,
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        // `--help` and `--version` on stdout (exit 0), usage errors on stderr (exit 2), printed
        // without a panic.
        Err(e) => {
            let code = ExitCode::from(u8::try_from(e.exit_code()).unwrap_or(2));
            return match e.print() {
                Err(io) if !e.use_stderr() => exit(print::stdout_error(io)),
                // A usage error whose stderr cannot be written still exits as a usage error.
                _ => code,
            };
        }
    };
    if let Err(e) = outputs::clean_up_on_signals() {
        print::note(&format!("warning: no clean-up on SIGINT/SIGTERM: {e}"));
    }
    let result = match cli.command {
        Command::Run(a) => commands::run::run(a),
        Command::Compare(a) => commands::compare::run(a),
        Command::Bench(a) => commands::bench::run(a),
        Command::Vehicles(a) => commands::vehicles::run(a),
        Command::Cycles(a) => commands::cycles::run(a),
        Command::Rig(a) => commands::rig::run(a),
        Command::Rigs(a) => commands::rigs::run(a),
        Command::Validate(a) => commands::validate::run(a),
        Command::Fit(a) => commands::fit::run(a),
        Command::Fmu(a) => commands::fmu::run(a),
        Command::Xil(a) => commands::xil::run(a),
    };
    match result.and_then(|()| print::flush()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => exit(e),
    }
}

/// Reports an error on stderr and gives its exit code.
fn exit(e: CliError) -> ExitCode {
    match e {
        CliError::Input(m) => {
            print::note(&format!("error: {m}"));
            ExitCode::from(2)
        }
        CliError::Other(m) => {
            print::note(&format!("error: {m}"));
            ExitCode::from(1)
        }
        CliError::BrokenPipe => ExitCode::from(141),
    }
}
