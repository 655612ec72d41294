//! `tractive vehicles [show NAME]`.

use clap::{Args, Subcommand};
use tractive::presets::VEHICLES;
use tractive::vehicle::Vehicle;

use crate::CliError;
use crate::table::render;
use crate::{out, outln};

/// Arguments of `tractive vehicles`.
#[derive(Args)]
pub struct VehiclesArgs {
    #[command(subcommand)]
    action: Option<Action>,
}

#[derive(Subcommand)]
enum Action {
    /// Print a preset's vehicle file (TOML, with its source comments) to copy and edit.
    Show {
        /// Preset name (see `tractive vehicles`).
        name: String,
    },
}

/// Runs the command.
pub fn run(args: VehiclesArgs) -> Result<(), CliError> {
    match args.action {
        None => {
            let mut rows = Vec::new();
            for p in VEHICLES {
                let v = Vehicle::load(p.name).map_err(|e| CliError::Other(e.to_string()))?;
                rows.push(vec![
                    p.name.to_owned(),
                    format!("{:.0}", v.body.mass_kg),
                    format!("{:.1}", v.machine.envelope.max_power_w / 1000.0),
                    format!("{:.1}", v.battery.nominal_energy_j() / 3.6e6),
                    p.description.to_owned(),
                ]);
            }
            out!("{}", render(&["preset", "test mass kg", "motor kW", "battery kWh", "description"], &rows))?;
            outln!("\n`tractive vehicles show NAME` prints one as a vehicle file.")?;
            Ok(())
        }
        Some(Action::Show { name }) => match tractive::presets::vehicle_toml(&name) {
            Some(t) => {
                out!("{t}")?;
                Ok(())
            }
            None => Err(CliError::Input(format!(
                "no vehicle preset `{name}`; presets: {}",
                VEHICLES.iter().map(|p| p.name).collect::<Vec<_>>().join(", ")
            ))),
        },
    }
}
