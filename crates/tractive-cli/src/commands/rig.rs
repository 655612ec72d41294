//! `tractive rig plan`: a vehicle's drive cycle on a roller rig, planned offline; `tractive rig
//! simulate`: the vehicle standing on the rig in closed loop beside the same cycle on the road
//! (issue 9, 002).

use std::path::{Path, PathBuf};

use clap::{Args, Subcommand};
use tractive::cycle::DriveCycle;
use tractive::output;
use tractive::rig::{Plan, PlanOptions, Rig, SimulateOptions, Simulation, plan, simulate_observed};
use tractive::vehicle::Vehicle;

use super::report_args::ReportArgs;
use super::rig_report;
use super::run::input;
use crate::CliError;
use crate::outputs::{Outputs, RUN_FOLDER, Spec};
use crate::table::render;
use crate::{out, outln};

/// Arguments of `tractive rig`.
#[derive(Args)]
pub struct RigArgs {
    #[command(subcommand)]
    action: RigAction,
}

#[derive(Subcommand)]
enum RigAction {
    /// From the cycle alone: the force, torque and current the rig motor needs, by cause; time and
    /// energy beyond the driver limit, the motor's rating and its overload; driver ratings.
    Plan(PlanArgs),
    /// The vehicle on the rig in closed loop (its own drive in speed mode on the wheel, the rig
    /// motor's current-controlled driver fed by the emulation controller through the sampled,
    /// filtered sensor) beside the same cycle on the road: battery energy rig vs road, by cause.
    Simulate(SimulateArgs),
}

/// The vehicle, the rig and the cycle both rig commands take.
#[derive(Args)]
pub struct Case {
    /// Vehicle preset name (see `tractive vehicles`) or vehicle TOML file.
    #[arg(long)]
    vehicle: String,
    /// Rig preset name (see `tractive rigs`) or rig TOML file (docs/rig-file.md).
    #[arg(long)]
    rig: String,
    /// Built-in cycle name (see `tractive cycles`) or cycle CSV file.
    #[arg(long)]
    cycle: String,
    /// Multiply the cycle's speeds by this factor, > 0 (002 §5.2: 1/3).
    #[arg(long, allow_negative_numbers = true)]
    speed_scale: Option<f64>,
}

impl Case {
    /// Loads the three (the cycle scaled by `--speed-scale`).
    fn load(&self) -> Result<(Vehicle, Rig, DriveCycle), CliError> {
        let vehicle = Vehicle::load(&self.vehicle).map_err(input)?;
        let rig = Rig::load(&self.rig).map_err(input)?;
        let mut cycle = DriveCycle::load(&self.cycle).map_err(input)?;
        if let Some(k) = self.speed_scale {
            cycle = cycle.scaled(k).map_err(|e| CliError::Input(format!("--speed-scale: {e}")))?;
        }
        Ok((vehicle, rig, cycle))
    }
}

/// Arguments of `tractive rig simulate`.
#[derive(Args)]
pub struct SimulateArgs {
    #[command(flatten)]
    case: Case,
    /// Equivalent mass to emulate and to drive on the road, kg (default: the vehicle's m_e).
    #[arg(long, allow_negative_numbers = true)]
    mass: Option<f64>,
    /// The driver's current limit, A (default: the rig file's; e.g. a recommended driver).
    #[arg(long, allow_negative_numbers = true)]
    current_limit: Option<f64>,
    /// The real rig's friction is (1 + f) times the rig file's, which the controller compensates, 0–10.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    friction_error: f64,
    /// Skip the runs that split the difference by cause (one rig run instead of five).
    #[arg(long)]
    no_causes: bool,
    /// Print summary.json to stdout instead of the tables.
    #[arg(long)]
    json: bool,
    /// Folder for timeseries.csv and summary.json (created if missing).
    #[arg(long)]
    out: Option<PathBuf>,
    #[command(flatten)]
    report: ReportArgs,
}

/// Arguments of `tractive rig plan`.
#[derive(Args)]
pub struct PlanArgs {
    #[command(flatten)]
    case: Case,
    /// Equivalent mass to emulate, kg (default: the vehicle's m_e; 002 §5.2: 100 kg).
    #[arg(long, allow_negative_numbers = true)]
    mass: Option<f64>,
    /// Headroom on the recommended driver ratings, 0–10 (0.2 = 20 %).
    #[arg(long, default_value_t = 0.2, allow_negative_numbers = true)]
    margin: f64,
    /// Print summary.json to stdout instead of the tables.
    #[arg(long)]
    json: bool,
    /// Folder for timeseries.csv and summary.json (created if missing).
    #[arg(long)]
    out: Option<PathBuf>,
    #[command(flatten)]
    report: ReportArgs,
}

/// Runs the command.
pub fn run(a: RigArgs) -> Result<(), CliError> {
    match a.action {
        RigAction::Plan(p) => run_plan(p),
        RigAction::Simulate(s) => run_simulate(s),
    }
}

fn flag(name: &'static str) -> impl Fn(tractive::params::ParamError) -> CliError {
    move |e| CliError::Input(format!("--{name}: {e}"))
}

fn run_plan(a: PlanArgs) -> Result<(), CliError> {
    // Everything is read and checked, and the plan made, before anything is written.
    let (vehicle, rig, cycle) = a.case.load()?;
    if let Some(m) = a.mass {
        tractive::params::within("mass", m, 1e-3, 1e5).map_err(flag("mass"))?;
    }
    tractive::params::within("margin", a.margin, 0.0, 10.0).map_err(flag("margin"))?;
    let mut specs: Vec<Spec> = a.out.iter().map(|d| Spec::folder("--out", d, &RUN_FOLDER)).collect();
    let slots = a.report.plan(&mut specs);
    let mut outs = Outputs::check(&specs)?;
    let opts = PlanOptions { emulated_mass_kg: a.mass, margin: a.margin, ..PlanOptions::default() };
    let p = plan(&vehicle, &rig, &cycle, &opts).map_err(input)?;
    let json = serde_json::to_string_pretty(&p.summary).map_err(|e| CliError::Other(e.to_string()))?;
    if a.out.is_some() {
        let cols: Vec<(&str, &[f64])> =
            p.series.names.iter().zip(&p.series.columns).map(|(n, c)| (*n, c.as_slice())).collect();
        write(&outs.path(0)?, &cols, &json)?;
    }
    let s = &p.summary;
    let rows = vec![
        ("peak force N".to_owned(), format!("{:.2}", s.peak_force_n)),
        ("peak current A".to_owned(), format!("{:.2}", s.peak_current_a)),
        ("RMS current A".to_owned(), format!("{:.2}", s.rms_current_a)),
        ("time at the driver limit %".to_owned(), format!("{:.2}", 100.0 * s.saturated_time_fraction)),
        (
            "recommended continuous / peak A".to_owned(),
            format!("{:.0} / {:.0}", s.recommended_continuous_a, s.recommended_peak_a),
        ),
    ];
    let title = format!("{} on {}: plan, {}", s.vehicle, s.rig, s.cycle);
    let lines = if a.report.wants_series() {
        rig_report::emit(&a.report, &mut outs, &slots, &title, rows, rig_report::plan_figures(&p, &rig)?)?
    } else {
        Vec::new()
    };
    outs.commit()?;
    if a.json {
        outln!("{json}")?;
    } else {
        print_tables(&p, &rig)?;
        if let Some(dir) = &a.out {
            outln!("\nwrote {}", dir.display())?;
        }
        for l in lines {
            outln!("{l}")?;
        }
    }
    Ok(())
}

fn print_tables(p: &Plan, rig: &Rig) -> Result<(), CliError> {
    let s = &p.summary;
    let f = |x: f64, d: usize| format!("{x:.d$}");
    let pct = |x: f64| format!("{:.1}", 100.0 * x);
    outln!("{} on {}, {} ({:.0} s)", s.vehicle, s.rig, s.cycle, s.duration_s)?;
    outln!(
        "emulated equivalent mass {:.1} kg (the rig's own rotating mass {:.2} kg is subtracted); r_eq = r_roller/n_m2r = {:.5} m; {:.3} N per A",
        s.emulated_mass_kg,
        s.rig_equivalent_mass_kg,
        s.equivalent_radius_m,
        s.force_per_current_n_per_a
    )?;
    let (pk, e) = (&s.peak_force_by_cause_n, &s.energy_by_cause_wh);
    let rows = vec![
        vec![
            format!(
                "rolling ({} of {} wheels)",
                rig.vehicle_wheels - rig.wheels_on_rollers,
                rig.vehicle_wheels
            ),
            f(pk.rolling, 2),
            f(e.rolling, 3),
        ],
        vec!["aerodynamic drag".into(), f(pk.aero, 2), f(e.aero, 3)],
        vec!["grade".into(), f(pk.grade, 2), f(e.grade, 3)],
        vec!["vehicle inertia m_e·a".into(), f(pk.inertia, 2), f(e.inertia, 3)],
        vec!["rig inertia −m_rig·a".into(), f(pk.rig_inertia, 2), f(e.rig_inertia, 3)],
        vec!["rig friction".into(), f(pk.rig_friction, 2), f(e.rig_friction, 3)],
        vec!["motor (sum)".into(), f(s.peak_force_n, 2), "".into()],
    ];
    outln!()?;
    out!("{}", render(&["force at the roller by cause", "peak |F| N", "energy Wh"], &rows))?;
    let rows: Vec<Vec<String>> = s
        .levels
        .iter()
        .map(|l| {
            vec![
                match l.level.as_str() {
                    "driver_limit" => "driver limit".to_owned(),
                    "motor_rated" => "motor rated current".to_owned(),
                    _ => format!("{}× overload", rig.overload_factor),
                },
                f(l.current_a, 2),
                f(l.force_n, 2),
                f(l.force_002_n, 2),
                pct(l.time_fraction),
                pct(l.energy_fraction),
                pct(l.unmet_energy_fraction),
            ]
        })
        .collect();
    outln!()?;
    out!(
        "{}",
        render(
            &[
                "capability level",
                "±A",
                "force N (rig file)",
                "force N (002)",
                "time beyond %",
                "energy beyond %",
                "unmet energy %"
            ],
            &rows
        )
    )?;
    outln!()?;
    let mut rows = vec![
        vec!["peak current".into(), f(s.peak_current_a, 2), "A".into()],
        vec!["RMS current (cycle)".into(), f(s.rms_current_a, 2), "A".into()],
        vec!["peak motor torque".into(), f(s.peak_torque_nm, 3), "N·m".into()],
    ];
    for w in &s.windows {
        rows.push(vec![
            format!("worst RMS over {:.0} s (ends {:.0} s)", w.window_s, w.at_s),
            f(w.peak_rms_a, 2),
            "A".into(),
        ]);
    }
    rows.push(vec!["time at the driver limit".into(), pct(s.saturated_time_fraction), "%".into()]);
    rows.push(vec!["saturation episodes".into(), s.saturation_count.to_string(), "".into()]);
    rows.push(vec!["peak motor speed".into(), f(s.peak_motor_speed_rpm, 0), "rpm".into()]);
    rows.push(vec![
        format!(
            "time beyond the driver's {:.0} rpm",
            rig.driver.max_speed_radps * 30.0 / std::f64::consts::PI
        ),
        pct(s.over_speed_time_fraction),
        "%".into(),
    ]);
    out!("{}", render(&["current", "value", "unit"], &rows))?;
    if let Some(ep) = s.saturations.iter().max_by(|a, b| a.peak_excess_a.total_cmp(&b.peak_excess_a)) {
        outln!(
            "worst saturation: {:.1}–{:.1} s, demand {:.1} A ({:.1} A beyond the limit, {:.1} N not applied)",
            ep.start_s,
            ep.end_s,
            ep.peak_demand_a,
            ep.peak_excess_a,
            ep.peak_force_shortfall_n
        )?;
    }
    let r = &s.reference_002;
    outln!()?;
    out!(
        "{}",
        render(
            &["recommended driver", "this plan A", "002 §6.1 A"],
            &[
                vec![
                    format!("continuous (worst {:.0} s RMS × {:.2})", s.continuous_window_s, 1.0 + s.margin),
                    f(s.recommended_continuous_a, 0),
                    f(r.recommended_continuous_a, 0),
                ],
                vec![
                    format!("peak (peak × {:.2})", 1.0 + s.margin),
                    f(s.recommended_peak_a, 0),
                    f(r.recommended_peak_a, 0)
                ],
            ]
        )
    )?;
    outln!(
        "002 sized its driver for the Eco-marathon lap (its Figure 34) from the motor's rating: ≈ 30 A continuous, 55 A peak ≈ 2 × 26.7 A."
    )?;
    Ok(())
}

/// Writes the plan folder: a fresh folder beside `dir` renamed into place when `dir` does not
/// exist yet (it appears whole or not at all), else file by file, each atomically.
/// Writes the run folder's files into `dir` (its staging, [`Outputs`]).
fn write(dir: &Path, cols: &[(&str, &[f64])], json: &str) -> Result<(), CliError> {
    let other = |e: output::WriteError| CliError::Other(e.to_string());
    output::write_atomically(&dir.join("timeseries.csv"), |w| output::csv::write_columns_csv(cols, w))
        .map_err(other)?;
    output::write_atomically(&dir.join("summary.json"), |w| {
        use std::io::Write;
        writeln!(w, "{json}").map_err(|e| e.to_string())
    })
    .map_err(other)
}

fn run_simulate(a: SimulateArgs) -> Result<(), CliError> {
    // Everything is read and checked, and the simulation run, before anything is written.
    let (vehicle, rig, cycle) = a.case.load()?;
    if let Some(m) = a.mass {
        tractive::params::within("mass", m, 1e-3, 1e5).map_err(flag("mass"))?;
    }
    if let Some(i) = a.current_limit {
        tractive::params::within("current_limit", i, 1e-3, 1e5).map_err(flag("current-limit"))?;
    }
    tractive::params::within("friction_error", a.friction_error, 0.0, 10.0)
        .map_err(flag("friction-error"))?;
    let mut specs: Vec<Spec> = a.out.iter().map(|d| Spec::folder("--out", d, &RUN_FOLDER)).collect();
    let slots = a.report.plan(&mut specs);
    let mut outs = Outputs::check(&specs)?;
    let opts = SimulateOptions {
        emulated_mass_kg: a.mass,
        current_limit_a: a.current_limit,
        friction_error: a.friction_error,
        causes: !a.no_causes,
        record: a.out.is_some() || a.report.wants_series(),
    };
    let (t0, t_end) = (cycle.time_s()[0], cycle.time_s()[cycle.len() - 1]);
    let mut last_pass = "";
    let mut at = |pass: &'static str, t: f64| {
        if pass != last_pass {
            last_pass = pass;
            crate::position::start(&format!("{} over {}, {pass}", vehicle.name, cycle.name()), t0, t_end);
        }
        crate::position::at(t);
    };
    let s = simulate_observed(&vehicle, &rig, &cycle, &opts, &mut at);
    crate::position::finish();
    let s = s.map_err(|e| match e {
        tractive::plant::PlantError::Param(p) => CliError::Input(p.to_string()),
        other => CliError::Other(other.to_string()),
    })?;
    let json = serde_json::to_string_pretty(&s.summary).map_err(|e| CliError::Other(e.to_string()))?;
    if a.out.is_some() {
        let cols: Vec<(&str, &[f64])> =
            s.names.iter().zip(&s.columns).map(|(n, c)| (*n, c.as_slice())).collect();
        write(&outs.path(0)?, &cols, &json)?;
    }
    let m = &s.summary;
    let rows = vec![
        (
            "battery energy road / rig Wh".to_owned(),
            format!("{:.3} / {:.3}", 1e3 * m.energy_road_kwh, 1e3 * m.energy_rig_kwh),
        ),
        ("rig − road %".to_owned(), format!("{:+.2}", 100.0 * m.energy_difference_fraction)),
        ("time at the driver limit %".to_owned(), format!("{:.2}", 100.0 * m.saturated_time_fraction)),
        ("driver limit A".to_owned(), format!("{:.1}", m.current_limit_a)),
        ("emulated equivalent mass kg".to_owned(), format!("{:.1}", m.emulated_mass_kg)),
    ];
    let title = format!("{} on {}: rig vs road, {}", m.vehicle, m.rig, m.cycle);
    let lines = if a.report.wants_series() {
        rig_report::emit(&a.report, &mut outs, &slots, &title, rows, rig_report::simulation_figures(&s)?)?
    } else {
        Vec::new()
    };
    outs.commit()?;
    if a.json {
        outln!("{json}")?;
    } else {
        print_simulation(&s)?;
        if let Some(dir) = &a.out {
            outln!("\nwrote {}", dir.display())?;
        }
        for l in lines {
            outln!("{l}")?;
        }
    }
    Ok(())
}

fn print_simulation(s: &Simulation) -> Result<(), CliError> {
    let s = &s.summary;
    let f = |x: f64, d: usize| format!("{x:.d$}");
    let pct = |x: f64| format!("{:+.2}", 100.0 * x);
    let wh = |kwh: f64| format!("{:.2}", 1000.0 * kwh);
    outln!("{} on {}, {} ({:.0} s)", s.vehicle, s.rig, s.cycle, s.duration_s)?;
    outln!(
        "emulated equivalent mass {:.1} kg = the vehicle's rotating parts the rig turns ({:.1} kg) + the controller's {:.1} kg (of which the rig's own {:.2} kg); driver ±{:.1} A, speed sampled every {:.3} s",
        s.emulated_mass_kg,
        s.vehicle_rotating_mass_kg,
        s.controller_mass_kg,
        s.rig_equivalent_mass_kg,
        s.current_limit_a,
        s.sample_period_s
    )?;
    let rows = vec![
        vec!["battery energy Wh".into(), wh(s.energy_road_kwh), wh(s.energy_rig_kwh)],
        vec!["distance m".into(), f(s.distance_road_m, 1), f(s.distance_rig_m, 1)],
        vec!["speed error RMS m/s".into(), f(s.speed_error_rms_road_mps, 4), f(s.speed_error_rms_rig_mps, 4)],
        vec![
            "energy audit residual".into(),
            format!("{:.1e}", s.audit_residual_road),
            format!("{:.1e}", s.audit_residual_rig),
        ],
    ];
    outln!()?;
    out!("{}", render(&["", "road", "rig"], &rows))?;
    outln!("rig vs road: {} % of the road's battery energy", pct(s.energy_difference_fraction))?;
    if s.speed_error_rms_road_mps > 0.5 {
        outln!(
            "warning: the vehicle does not follow the cycle on the road (speed error RMS {:.2} m/s): beyond its power or speed; with its speed loop saturated the rig's inertia emulation is not stable (docs/rig-file.md), so the comparison means nothing",
            s.speed_error_rms_road_mps
        )?;
    }
    outln!(
        "driver limit: clamped {:.2} % of the time ({} samples), peak demand {:.1} A, up to {:.1} N not applied; beyond the driver's speed limit {:.2} % of the time",
        100.0 * s.saturated_time_fraction,
        s.saturated_samples,
        s.peak_current_demand_a,
        s.peak_force_shortfall_n,
        100.0 * s.over_speed_time_fraction
    )?;
    if let Some(c) = &s.causes {
        let road = s.energy_road_kwh.abs().max(1e-300);
        let row = |name: &str, kwh: f64| vec![name.to_owned(), wh(kwh), pct(kwh / road)];
        let rows = vec![
            row("driver saturation", c.saturation_kwh),
            row("sampling and FIR delay", c.sampling_kwh),
            row("friction-model error", c.friction_model_kwh),
            row("remainder (current response, speed loop)", c.remainder_kwh),
            row("total", s.energy_rig_kwh - s.energy_road_kwh),
        ];
        outln!()?;
        out!("{}", render(&["rig − road by cause", "Wh", "% of road"], &rows))?;
        outln!(
            "a controller emulating m_e whole (002's δ·m, the vehicle's rotating parts counted twice) would add {} Wh ({} %)",
            wh(c.inertia_mismatch_kwh),
            pct(c.inertia_mismatch_kwh / road)
        )?;
    }
    Ok(())
}
