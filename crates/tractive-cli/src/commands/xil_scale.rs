//! `tractive xil scale`: the vehicle's traction motor scaled onto an XiL bench's motor under test
//! by 004's dimensionless groups (§5, Table 2, Fig. 10) — scale factors, envelopes, each cycle's
//! operating points on the bench, the overload listed.

use std::path::PathBuf;

use clap::Args;
use tractive::cycle::DriveCycle;
use tractive::units::RADPS_PER_RPM;
use tractive::vehicle::Vehicle;
use tractive::xil::{Scaling, XilBench, scale};
use tractive_report::ImageFormat;

use super::run::input;
use crate::CliError;
use crate::outputs::{Outputs, Spec};
use crate::table::render;
use crate::{out, outln};

/// The overload points printed in the text output (all of them are in `--json`).
const LISTED: usize = 20;

/// Arguments of `tractive xil scale`.
#[derive(Args)]
pub struct ScaleArgs {
    /// Vehicle preset name (see `tractive vehicles`) or vehicle TOML file.
    #[arg(long, default_value = "bmw-i3")]
    vehicle: String,
    /// XiL bench preset name (see `tractive xil benches`) or bench TOML file (docs/xil.md).
    #[arg(long, default_value = "bench-pmsm")]
    bench: String,
    /// Built-in cycle names or cycle CSV files, comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "nedc")]
    cycle: Vec<String>,
    /// Print the result as JSON instead of the tables.
    #[arg(long)]
    json: bool,
    /// Draw 004 Fig. 10 (normalised envelopes and the cycles' points) to this file (.svg or .png).
    #[arg(long, value_name = "FILE")]
    plot: Option<PathBuf>,
}

/// Runs the command.
pub fn run(a: ScaleArgs) -> Result<(), CliError> {
    // Everything is read and checked before anything runs or is written.
    let vehicle = Vehicle::load(&a.vehicle).map_err(input)?;
    let bench = XilBench::load(&a.bench).map_err(input)?;
    let cycles: Vec<DriveCycle> = a
        .cycle
        .iter()
        .map(|c| c.trim())
        .filter(|c| !c.is_empty())
        .map(|c| DriveCycle::load(c).map_err(input))
        .collect::<Result<_, _>>()?;
    if cycles.is_empty() {
        return Err(CliError::Input("`--cycle`: give at least one cycle (e.g. nedc,wltc3b)".into()));
    }
    let format = match &a.plot {
        Some(p) => Some(ImageFormat::of(p).ok_or_else(|| {
            CliError::Input(format!("`--plot` {}: the file must end in .svg or .png", p.display()))
        })?),
        None => None,
    };
    let specs: Vec<Spec> = a.plot.iter().map(|p| Spec::file("--plot", p)).collect();
    let mut outs = Outputs::check(&specs)?;
    let s = scale::scale(&vehicle, &bench, &cycles).map_err(input)?;
    let json = serde_json::to_string_pretty(&s).map_err(|e| CliError::Other(e.to_string()))?;
    if let Some(format) = format {
        let path = outs.path(0)?;
        tractive_report::write_xil_scale_plot(&s, &path, format)
            .map_err(|e| CliError::Other(e.to_string()))?;
    }
    outs.commit()?;
    if a.json {
        outln!("{json}")?;
    } else {
        print_tables(&s)?;
        if let Some(p) = &a.plot {
            outln!("\nwrote {}", p.display())?;
        }
    }
    Ok(())
}

fn print_tables(s: &Scaling) -> Result<(), CliError> {
    let f = &s.factors;
    outln!("{} on {} (004 §5: π1 = ω/ω_max, π2 = τ/τ_max, π3 = P_max/(ω_max·τ_max))", s.vehicle, s.bench)?;
    let (v, b, w) = (&s.vehicle_rating, &s.bench_rating, &s.bench_with_friction);
    let rpm = |x: f64| format!("{:.0}", x / RADPS_PER_RPM);
    let rows = vec![
        vec!["max speed rpm".into(), rpm(v.max_speed_radps), rpm(b.max_speed_radps), rpm(b.max_speed_radps)],
        vec![
            "max torque N·m".into(),
            format!("{:.1}", v.max_torque_nm),
            format!("{:.4}", b.max_torque_nm),
            format!("{:.4}", w.max_torque_nm),
        ],
        vec![
            "max power W".into(),
            format!("{:.0}", v.max_power_w),
            format!("{:.1}", b.max_power_w),
            format!("{:.1} ({:.1} at max speed)", w.max_power_w, w.power_at_max_speed_w),
        ],
        vec!["π3".into(), format!("{:.4}", f.vehicle_pi3), format!("{:.4}", f.bench_pi3), String::new()],
    ];
    out!("{}", render(&["", "vehicle motor", "bench (w/o friction)", "bench (w/ friction)"], &rows))?;
    outln!()?;
    let rows = vec![
        vec!["torque τ̃_max/τ_max".into(), format!("{:.4e}", f.torque_scale), "1.03e-3".into()],
        vec!["speed ω̃_max/ω_max".into(), format!("{:.4}", f.speed_scale), "0.517".into()],
        vec![
            "power k_τ·k_ω (operating points, energy)".into(),
            format!("{:.4e}", f.power_scale),
            String::new(),
        ],
        vec!["P̃_max/P_max".into(), format!("{:.4e}", f.max_power_ratio), String::new()],
    ];
    out!("{}", render(&["scale factor", "value", "004 Table 2"], &rows))?;
    outln!()?;
    let rows: Vec<Vec<String>> = s
        .cycles
        .iter()
        .map(|c| {
            vec![
                c.cycle.clone(),
                c.points.to_string(),
                format!("{:.3}", c.max_pi1),
                format!("{:.3} / {:.3}", c.min_pi2, c.max_pi2),
                format!("{:.3}", c.min_margin_pi2),
                c.points_outside_envelope.to_string(),
                format!("{:.2}", 100.0 * c.points_outside_envelope_fraction),
                format!("{:.2}", 100.0 * c.time_outside_envelope_fraction),
            ]
        })
        .collect();
    out!(
        "{}",
        render(
            &[
                "cycle",
                "points",
                "max π1",
                "π2 min / max",
                "least margin π2",
                "overload",
                "% points",
                "% time"
            ],
            &rows
        )
    )?;
    for c in &s.cycles {
        if c.overload.is_empty() {
            continue;
        }
        outln!("\n{}: overload points (bench electromagnetic torque τ̃ + τ̃_f above its rating)", c.cycle)?;
        let rows: Vec<Vec<String>> = c
            .overload
            .iter()
            .take(LISTED)
            .map(|p| {
                vec![
                    format!("{:.1}", p.time_s),
                    format!("{:.3}", p.pi1),
                    format!("{:.3}", p.pi2),
                    format!("{:.1}", p.bench_speed_radps / RADPS_PER_RPM),
                    format!("{:.1}", 1e3 * p.bench_electromagnetic_torque_nm),
                    format!("{:.1}", 1e3 * p.bench_limit_nm),
                ]
            })
            .collect();
        out!("{}", render(&["time s", "π1", "π2", "bench rpm", "needs mN·m", "rated mN·m"], &rows))?;
        if c.overload.len() > LISTED {
            outln!("… {} more (all of them in --json)", c.overload.len() - LISTED)?;
        }
    }
    Ok(())
}
