//! `tractive cycles [show NAME|FILE]`.

use clap::{Args, Subcommand};
use tractive::cycle::DriveCycle;

use crate::CliError;
use crate::out;
use crate::table::render;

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

fn row(c: &DriveCycle) -> Vec<String> {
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
    ]
}

const HEADER: &[&str] =
    &["cycle", "s", "km", "max km/h", "mean km/h", "max acc m/s2", "max dec m/s2", "idle %", "PKE m/s2"];

/// The width the listing keeps within, characters (the sources are listed under the table,
/// wrapped, instead of as a last column that made it 200 wide).
pub const WIDTH: usize = 100;

/// `name  text`, wrapped at spaces to [`WIDTH`], continuation lines indented under the text.
fn described(name: &str, text: &str, indent: usize) -> String {
    let mut out = format!("{name:<indent$}");
    let mut col = indent;
    for word in text.split(' ') {
        if col > indent && col + 1 + word.chars().count() > WIDTH {
            out.push('\n');
            out.push_str(&" ".repeat(indent));
            col = indent;
        } else if col > indent {
            out.push(' ');
            col += 1;
        }
        out.push_str(word);
        col += word.chars().count();
    }
    out.push('\n');
    out
}

/// Runs the command.
pub fn run(args: CyclesArgs) -> Result<(), CliError> {
    match args.action {
        None => {
            let mut rows = Vec::new();
            let mut sources = String::new();
            let indent = DriveCycle::builtins().iter().map(|b| b.name.len()).max().unwrap_or(0) + 2;
            for b in DriveCycle::builtins() {
                let c = DriveCycle::builtin(b.name).map_err(|e| CliError::Other(e.to_string()))?;
                rows.push(row(&c));
                sources.push_str(&described(b.name, b.description, indent));
            }
            out!("{}", render(HEADER, &rows))?;
            out!("\nsources:\n{sources}")?;
            out!(
                "\n{}",
                described(
                    "",
                    "Any CSV with a time column (time_s) and a speed column (speed_mps, speed_kmh or \
                     speed_mph) works too: --cycle FILE.",
                    0
                )
            )?;
            Ok(())
        }
        Some(Action::Show { cycle }) => {
            let c = DriveCycle::load(&cycle).map_err(|e| CliError::Input(e.to_string()))?;
            out!("{}", render(HEADER, &[row(&c)]))?;
            Ok(())
        }
    }
}
