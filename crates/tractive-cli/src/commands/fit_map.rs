//! `tractive fit efficiency-map`: a physical machine with its controller (the vehicle file's
//! `[motor]` and `[motor_controller]`), or measured steady-state points, tabulated into the
//! efficiency-map `[motor]` section the quasi-static mode uses
//! (`tractive::machines::map_from_machine`, docs/validate.md).

use std::path::PathBuf;

use clap::Args;
use tractive::machines::{MapGrid, MotorConfig, SteadyPoint, efficiency_map_from_points, efficiency_map_of};
use tractive::validate::Measured;
use tractive::vehicle::Vehicle;

use super::run::input;
use crate::CliError;
use crate::outln;
use crate::outputs::{Outputs, Spec};

/// Arguments of `tractive fit efficiency-map`.
#[derive(Args)]
pub struct EfficiencyMapArgs {
    /// Vehicle file or preset whose physical machine and controller are tabulated (its envelope
    /// bounds the map).
    #[arg(long)]
    pub vehicle: String,
    /// Measured steady points instead of the model: `speed_radps` (or `speed_rpm`), `torque_nm`
    /// (negative: generating) and `power_electrical_w`, on a complete speed × torque grid.
    #[arg(long, value_name = "points.csv")]
    pub steady_state: Option<PathBuf>,
    /// Speed points of the tabulated grid, 3 … 1000.
    #[arg(long, allow_negative_numbers = true, default_value_t = MapGrid::default().speeds)]
    pub speeds: usize,
    /// Torque points of the tabulated grid, 3 … 1000.
    #[arg(long, allow_negative_numbers = true, default_value_t = MapGrid::default().torques)]
    pub torques: usize,
    /// The `[motor]` section written (TOML).
    #[arg(short = 'o', long = "output", value_name = "map.toml")]
    pub output: PathBuf,
}

/// Runs the command.
pub fn run(a: EfficiencyMapArgs) -> Result<(), CliError> {
    let vehicle = Vehicle::load(&a.vehicle).map_err(input)?;
    let (map, from) = match &a.steady_state {
        Some(path) => {
            let m = Measured::from_path(path).map_err(input)?;
            let col = |n: &str| {
                m.column(n).ok_or_else(|| {
                    CliError::Input(format!(
                        "{}: missing column `{n}`; steady points need speed_radps (or speed_rpm), torque_nm, power_electrical_w",
                        m.source
                    ))
                })
            };
            let (w, t) = (col("speed_radps")?, col("torque_nm")?);
            let p = col("power_electrical_w")?;
            let points: Vec<SteadyPoint> = (0..m.time_s.len())
                .map(|k| SteadyPoint { speed_radps: w[k], torque_nm: t[k], electrical_power_w: p[k] })
                .collect();
            let map = efficiency_map_from_points(&points, &vehicle.machine).map_err(|e| {
                CliError::Input(format!("{}: {e} (points[k] is the k-th data row)", m.source))
            })?;
            (map, format!("{} steady points from {}", points.len(), m.source))
        }
        None => {
            let grid = MapGrid { speeds: a.speeds, torques: a.torques };
            let map = efficiency_map_of(&vehicle.machine, grid).map_err(input)?;
            (
                map,
                format!("{}'s machine under its controller, {} × {} grid", vehicle.name, a.speeds, a.torques),
            )
        }
    };
    let motor = MotorConfig::EfficiencyMap(map);
    let body = tractive::machines::map_from_machine::motor_section_toml(&motor).map_err(CliError::Other)?;
    let text = format!(
        "# Efficiency-map [motor] written by `tractive fit efficiency-map`: {from}.\n\
         # Replace the vehicle file's [motor] with this section and remove [motor_controller] to run\n\
         # the map model (quasi-static mode). Efficiencies floored at {} where the losses exceed the\n\
         # mechanical power (docs/validate.md).\n{body}",
        tractive::machines::map_from_machine::ETA_FLOOR
    );
    let specs = [Spec::file("-o", &a.output)];
    let mut outs = Outputs::check(&specs)?;
    let staged = outs.path(0)?;
    tractive::output::write_atomically(&staged, |w| {
        use std::io::Write;
        w.write_all(text.as_bytes()).map_err(|e| e.to_string())
    })
    .map_err(|e| CliError::Other(e.to_string()))?;
    outs.commit()?;
    outln!("wrote {} ({from})", a.output.display())?;
    Ok(())
}
