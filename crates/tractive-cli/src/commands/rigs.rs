//! `tractive rigs [show NAME]`: the built-in roller-rig presets.

use clap::{Args, Subcommand};
use tractive::presets::RIGS;
use tractive::rig::Rig;

use crate::CliError;
use crate::table::render;
use crate::{out, outln};

/// Arguments of `tractive rigs`.
#[derive(Args)]
pub struct RigsArgs {
    #[command(subcommand)]
    action: Option<Action>,
}

#[derive(Subcommand)]
enum Action {
    /// Print a preset's rig file (TOML, with its source comments) to copy and edit.
    Show {
        /// Preset name (see `tractive rigs`).
        name: String,
    },
}

/// Runs the command.
pub fn run(args: RigsArgs) -> Result<(), CliError> {
    match args.action {
        None => {
            let mut rows = Vec::new();
            for p in RIGS {
                let r = Rig::load(p.name).map_err(|e| CliError::Other(e.to_string()))?;
                rows.push(vec![
                    p.name.to_owned(),
                    format!("{:.4}", r.chain_ratio),
                    format!("{:.4}", r.roller_radius_m),
                    format!("{:.1}", r.driver.current_limit_a),
                    format!("{:.2}", r.force_for_current_n(r.driver.current_limit_a)),
                    format!("{:.2}", r.equivalent_mass_kg()),
                    p.description.to_owned(),
                ]);
            }
            out!(
                "{}",
                render(
                    &[
                        "preset",
                        "n_m2r",
                        "roller m",
                        "driver ±A",
                        "force at limit N",
                        "rig mass kg",
                        "description"
                    ],
                    &rows
                )
            )?;
            outln!("\n`tractive rigs show NAME` prints one as a rig file (docs/rig-file.md).")?;
            Ok(())
        }
        Some(Action::Show { name }) => match tractive::presets::rig_toml(&name) {
            Some(t) => {
                out!("{t}")?;
                Ok(())
            }
            None => Err(CliError::Input(format!(
                "no rig preset `{name}`; presets: {}",
                RIGS.iter().map(|p| p.name).collect::<Vec<_>>().join(", ")
            ))),
        },
    }
}
