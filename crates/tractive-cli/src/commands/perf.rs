//! `tractive perf --vehicle V [--json]`: top speed, acceleration times, gradeability and range,
//! each against the file's `[requirements]` (library: `tractive::perf`). A failed requirement
//! is a result, not an error: exit 0, with the failures said plainly; bad input exits 2.

use clap::Args;
use tractive::cycle::DriveCycle;
use tractive::params::{self, Number};
use tractive::perf::{self, PerfOptions, PerfReport};
use tractive::units::kmh_to_mps;
use tractive::vehicle::Vehicle;

use super::run::input;
use crate::table::render;
use crate::{CliError, flags, out, outln};

/// Arguments of `tractive perf`.
#[derive(Args)]
pub struct PerfArgs {
    /// Vehicle preset name (see `tractive vehicles`) or vehicle TOML file.
    #[arg(long, default_value = "muev")]
    pub vehicle: String,
    /// Range on this built-in cycle or cycle CSV when the file states no range requirement
    /// (the file's `range_cycle` otherwise; a different one is refused).
    #[arg(long)]
    pub cycle: Option<String>,
    /// Gradeability also at this speed, km/h (repeatable).
    #[arg(long = "grade-at", value_name = "KMH", allow_negative_numbers = true)]
    pub grade_at: Vec<f64>,
    /// An acceleration time also from FROM to TO km/h, as `FROM:TO` (repeatable).
    #[arg(long, value_name = "FROM:TO", allow_hyphen_values = true)]
    pub accel: Vec<String>,
    /// Initial state of charge, 0–1 (default: the vehicle file's).
    #[arg(long, allow_negative_numbers = true)]
    pub soc0: Option<f64>,
    /// Print the figures as JSON instead of the table.
    #[arg(long)]
    pub json: bool,
}

/// `FROM:TO` in km/h, checked, as m/s.
pub fn accel_pair(text: &str) -> Result<(f64, f64), CliError> {
    let bad = || CliError::Input(format!("`--accel` = {text:?}: expected FROM:TO in km/h, e.g. 0:50"));
    let (a, b) = text.split_once(':').ok_or_else(bad)?;
    let from: f64 = a.trim().parse().map_err(|_| bad())?;
    let to: f64 = b.trim().parse().map_err(|_| bad())?;
    params::within("--accel FROM", from, 0.0, 500.0).map_err(|e| flags::param("--accel FROM", e, ""))?;
    params::within("--accel TO", to, 1.0, 500.0).map_err(|e| flags::param("--accel TO", e, ""))?;
    if to <= from {
        return Err(CliError::Input(format!("`--accel` = {text}: TO must exceed FROM")));
    }
    Ok((kmh_to_mps(from), kmh_to_mps(to)))
}

/// The options the flags ask for, checked before anything runs.
fn options(a: &PerfArgs, vehicle: &Vehicle) -> Result<PerfOptions, CliError> {
    let mut o = PerfOptions::standard();
    if let Some(s) = a.soc0 {
        params::unit_interval("--soc0", s).map_err(|e| flags::param("--soc0", e, ""))?;
        o.soc0 = Some(s);
    }
    for &v in &a.grade_at {
        params::within("--grade-at", v, 0.0, 500.0).map_err(|e| flags::param("--grade-at", e, "km/h"))?;
        o.grade_speeds_mps.push(kmh_to_mps(v));
    }
    for p in &a.accel {
        o.accel_pairs_mps.push(accel_pair(p)?);
    }
    if let Some(c) = &a.cycle {
        let cycle = DriveCycle::load(c).map_err(input)?;
        if let Some(r) = &vehicle.requirements.range
            && !r.cycle.eq_ignore_ascii_case(cycle.name())
        {
            return Err(CliError::Input(format!(
                "`--cycle` = {c}: the vehicle file's range requirement is on `{}` (requirements.range_cycle); \
                 leave --cycle out or edit the file",
                r.cycle
            )));
        }
        o.range_cycle = Some(cycle);
    }
    Ok(o)
}

fn opt(v: Option<f64>, digits: usize) -> String {
    v.map_or_else(|| "—".to_owned(), |x| format!("{x:.digits$}"))
}

/// The report as terminal tables.
fn print_table(r: &PerfReport) -> Result<(), CliError> {
    let passengers = r.passengers.map_or(String::new(), |n| format!(", {n} passengers"));
    outln!(
        "{} — test mass {:.0} kg (payload {:.0} kg{passengers}), SOC {:.3}",
        r.vehicle,
        r.test_mass_kg,
        r.payload_kg,
        r.soc_initial
    )?;
    let mut rows = vec![vec![
        "top speed".to_owned(),
        format!("{:.2}", r.top_speed_kmh),
        "km/h".to_owned(),
        r.top_speed_limited_by.join(", "),
    ]];
    for a in &r.accel {
        rows.push(vec![
            format!("{}–{} km/h", Number(a.from_kmh), Number(a.to_kmh)),
            opt(a.time_s, 2),
            "s".to_owned(),
            if a.time_s.is_none() { "not reached".to_owned() } else { String::new() },
        ]);
    }
    for g in &r.gradeability {
        let at = if g.at_search_limit { "≥ " } else { "" };
        rows.push(vec![
            format!("grade at {} km/h", Number(g.speed_kmh)),
            g.grade_pct.map_or("—".to_owned(), |p| format!("{at}{p:.2}")),
            "%".to_owned(),
            if g.grade_pct.is_none() {
                "speed not held on the flat".to_owned()
            } else {
                g.limited_by.join(", ")
            },
        ]);
    }
    if let Some(rg) = &r.range {
        rows.push(vec![
            format!("range on {} to SOC {}", rg.cycle, Number(rg.soc_cutoff)),
            opt(rg.range_km, 1),
            "km".to_owned(),
            rg.stop.to_owned(),
        ]);
        rows.push(vec![
            format!("energy on {}", rg.cycle),
            format!("{:.1}", rg.wh_per_km),
            "Wh/km".to_owned(),
            String::new(),
        ]);
    }
    out!("{}", render(&["figure", "value", "unit", "limited by"], &rows))?;
    if r.requirements.is_empty() {
        outln!("\nno [requirements] in the vehicle file")?;
        return Ok(());
    }
    let rows: Vec<Vec<String>> = r
        .requirements
        .iter()
        .map(|c| {
            vec![
                c.name.clone(),
                format!("{} {}", if c.bound == "min" { "≥" } else { "≤" }, Number(c.required)),
                opt(c.achieved, 2),
                opt(c.margin, 2),
                c.unit.to_owned(),
                if c.pass { "pass".to_owned() } else { "FAIL".to_owned() },
            ]
        })
        .collect();
    outln!()?;
    out!("{}", render(&["requirement", "required", "achieved", "margin", "unit", "result"], &rows))?;
    let failed: Vec<&str> = r.requirements.iter().filter(|c| !c.pass).map(|c| c.name.as_str()).collect();
    if failed.is_empty() {
        outln!("\nall {} requirements met", r.requirements.len())?;
    } else {
        outln!(
            "\nREQUIREMENTS NOT MET: {} of {} ({})",
            failed.len(),
            r.requirements.len(),
            failed.join("; ")
        )?;
    }
    Ok(())
}

/// Runs the command.
pub fn run(a: PerfArgs) -> Result<(), CliError> {
    let vehicle = Vehicle::load(&a.vehicle).map_err(input)?;
    let opts = options(&a, &vehicle)?;
    let p = perf::evaluate(&vehicle, &opts).map_err(|e| CliError::Input(format!("{}: {e}", a.vehicle)))?;
    let report = p.report();
    if a.json {
        let json = serde_json::to_string_pretty(&report).map_err(|e| CliError::Other(e.to_string()))?;
        outln!("{json}")?;
    } else {
        print_table(&report)?;
    }
    if !report.requirements_pass {
        crate::print::note("note: requirements not met (a result, exit 0): see `requirements` above");
    }
    Ok(())
}
