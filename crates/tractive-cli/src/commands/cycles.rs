//! `tractive cycles [show NAME|FILE]`.

use clap::{Args, Subcommand};
use tractive::cycle::DriveCycle;

use crate::CliError;
use crate::table::render;
use crate::{out, outln};

/// Arguments of `tractive cycles`.
#[derive(Args)]
pub struct CyclesArgs {
    #[command(subcommand)]
    action: Option<Action>,
}

#[derive(Subcommand)]
enum Action {
    /// Statistics of one cycle: a built-in name or a CSV file.
    Show {
        /// Built-in cycle name or CSV path.
        cycle: String,
    },
}

fn row(c: &DriveCycle, note: &str) -> Vec<String> {
    let s = c.stats();
    vec![
        c.name().to_owned(),
        format!("{:.0}", s.duration_s),
        format!("{:.3}", s.distance_m / 1000.0),
        format!("{:.1}", s.max_speed_mps * 3.6),
        format!("{:.1}", s.mean_speed_mps * 3.6),
        format!("{:.2}", s.max_acceleration_mps2),
        format!("{:.2}", s.max_deceleration_mps2),
        format!("{:.0}", s.idle_fraction * 100.0),
        format!("{:.3}", s.positive_kinetic_energy_mps2),
        note.to_owned(),
    ]
}

const HEADER: &[&str] = &[
    "cycle",
    "s",
    "km",
    "max km/h",
    "mean km/h",
    "max acc m/s2",
    "max dec m/s2",
    "idle %",
    "PKE m/s2",
    "source",
];

/// Runs the command.
pub fn run(args: CyclesArgs) -> Result<(), CliError> {
    match args.action {
        None => {
            let mut rows = Vec::new();
            for b in DriveCycle::builtins() {
                let c = DriveCycle::builtin(b.name).map_err(|e| CliError::Other(e.to_string()))?;
                rows.push(row(&c, b.description));
            }
            out!("{}", render(HEADER, &rows))?;
            outln!(
                "\nAny CSV with a time column (time_s) and a speed column (speed_mps, speed_kmh or speed_mph) works too: --cycle FILE."
            )?;
            Ok(())
        }
        Some(Action::Show { cycle }) => {
            let c = DriveCycle::load(&cycle).map_err(|e| CliError::Input(e.to_string()))?;
            out!("{}", render(HEADER, &[row(&c, "")]))?;
            Ok(())
        }
    }
}
