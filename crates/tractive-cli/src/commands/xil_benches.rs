//! `tractive xil benches [show NAME]`: the built-in XiL bench presets (`docs/xil.md`).

use clap::{Args, Subcommand};
use tractive::presets::XIL_BENCHES;
use tractive::units::RADPS_PER_RPM;
use tractive::xil::XilBench;

use crate::CliError;
use crate::table::render;
use crate::{out, outln};

/// Arguments of `tractive xil benches`.
#[derive(Args)]
pub struct BenchesArgs {
    #[command(subcommand)]
    action: Option<Action>,
}

#[derive(Subcommand)]
enum Action {
    /// Print a preset's bench file (TOML, with its source comments) to copy and edit.
    Show {
        /// Preset name (see `tractive xil benches`), in any case.
        name: String,
    },
}

/// Runs the command.
pub fn run(args: BenchesArgs) -> Result<(), CliError> {
    match args.action {
        None => {
            let mut rows = Vec::new();
            for p in XIL_BENCHES {
                let b = XilBench::load(p.name).map_err(|e| CliError::Other(e.to_string()))?;
                let r = &b.rating;
                rows.push(vec![
                    p.name.to_owned(),
                    format!("{:.0}", r.max_speed_radps / RADPS_PER_RPM),
                    format!("{:.1}", 1e3 * r.max_torque_nm),
                    format!("{:.1}", r.max_power_w),
                    format!("{:.1}", b.dc_bus_voltage_v),
                    p.description.to_owned(),
                ]);
            }
            out!("{}", render(&["preset", "max rpm", "max mN·m", "max W", "bus V", "description"], &rows))?;
            outln!("\n`tractive xil benches show NAME` prints one as a bench file (docs/xil.md).")?;
            Ok(())
        }
        Some(Action::Show { name }) => match tractive::presets::xil_bench(&name) {
            Some(p) => {
                out!("{}", p.toml)?;
                Ok(())
            }
            None => Err(CliError::Input(format!(
                "no XiL bench preset `{name}`; presets: {}",
                XIL_BENCHES.iter().map(|p| p.name).collect::<Vec<_>>().join(", ")
            ))),
        },
    }
}
