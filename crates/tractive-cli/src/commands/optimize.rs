//! `tractive optimize --vehicle V --vary key=min:max [--vary …] --minimize wh_per_km|cost
//! [--cost key=c …] [--cycle C] [--json]`: the keys' values that minimise the objective under the
//! file's `[requirements]` (library: `tractive::optimize`, argmin). An optimum that meets no
//! requirement set is a result (exit 0, said plainly); bad input exits 2.

use clap::{Args, ValueEnum};
use tractive::cycle::DriveCycle;
use tractive::optimize::{self, KeyKind, Method, Objective, Problem};
use tractive::params::Number;
use tractive::vehicle::Vehicle;
use tractive::vehicle::keys::{Integers, SetError, Template};

use super::run::input;
use crate::table::render;
use crate::{CliError, out, outln};

/// What `--minimize` takes.
#[derive(Clone, Copy, ValueEnum)]
pub enum Minimize {
    /// Net battery energy per km of one lap of the cycle.
    #[value(name = "wh_per_km")]
    WhPerKm,
    /// Σ c·value of the --cost keys (+ c·Wh/km with --cost wh_per_km=c).
    Cost,
}

/// What `--method` takes.
#[derive(Clone, Copy, ValueEnum)]
pub enum MethodName {
    /// argmin's particle swarm: bounded global search (default).
    #[value(name = "pso")]
    Pso,
    /// argmin's Nelder–Mead from the box's centre: local.
    #[value(name = "nelder-mead")]
    NelderMead,
}

/// Arguments of `tractive optimize`.
#[derive(Args)]
pub struct OptimizeArgs {
    /// Vehicle preset name (see `tractive vehicles`) or vehicle TOML file; its [requirements]
    /// are the constraints.
    #[arg(long, default_value = "muev")]
    pub vehicle: String,
    /// A key to vary and its bounds, `key=min:max` (dotted as in error messages; repeatable).
    /// Integer keys (cells_in_series, strings_in_parallel) are rounded.
    #[arg(long, value_name = "KEY=MIN:MAX", required = true)]
    pub vary: Vec<String>,
    /// The objective.
    #[arg(long, value_enum)]
    pub minimize: Minimize,
    /// A cost coefficient per unit of a varied key, `key=c`, or per Wh/km, `wh_per_km=c`
    /// (repeatable; with --minimize cost).
    #[arg(long, value_name = "KEY=C")]
    pub cost: Vec<String>,
    /// The cycle of the Wh/km (default: the file's range_cycle).
    #[arg(long)]
    pub cycle: Option<String>,
    /// The solver.
    #[arg(long, value_enum, default_value = "pso")]
    pub method: MethodName,
    /// Solver iterations (default: 40 for pso, 200 for nelder-mead).
    #[arg(long, allow_negative_numbers = true)]
    pub iterations: Option<u64>,
    /// Particles of the swarm.
    #[arg(long, allow_negative_numbers = true, default_value_t = 16)]
    pub particles: usize,
    /// Seed of the swarm's random numbers.
    #[arg(long, allow_negative_numbers = true, default_value_t = 1)]
    pub seed: u64,
    /// Print the outcome as JSON instead of the table.
    #[arg(long)]
    pub json: bool,
}

fn number(flag: &str, text: &str, whole: &str) -> Result<f64, CliError> {
    text.trim()
        .parse::<f64>()
        .ok()
        .filter(|v| v.is_finite())
        .ok_or_else(|| CliError::Input(format!("`{flag}` = {whole:?}: {text:?} is not a finite number")))
}

/// `key=min:max`.
pub fn vary_arg(text: &str) -> Result<(String, f64, f64), CliError> {
    let bad = || {
        CliError::Input(format!("`--vary` = {text:?}: expected KEY=MIN:MAX, e.g. driveline.gear_ratio=3:8"))
    };
    let (key, range) = text.split_once('=').ok_or_else(bad)?;
    let (a, b) = range.split_once(':').ok_or_else(bad)?;
    let (min, max) = (number("--vary", a, text)?, number("--vary", b, text)?);
    if min >= max {
        return Err(CliError::Input(format!("`--vary` = {text}: MIN must be below MAX")));
    }
    Ok((key.trim().to_owned(), min, max))
}

fn objective(a: &OptimizeArgs) -> Result<Objective, CliError> {
    match a.minimize {
        Minimize::WhPerKm => {
            if !a.cost.is_empty() {
                return Err(CliError::Input("`--cost` belongs to `--minimize cost`".into()));
            }
            Ok(Objective::WhPerKm)
        }
        Minimize::Cost => {
            let (mut per_key, mut per_wh) = (Vec::new(), 0.0);
            for c in &a.cost {
                let (k, v) = c.split_once('=').ok_or_else(|| {
                    CliError::Input(format!(
                        "`--cost` = {c:?}: expected KEY=C, e.g. battery.strings_in_parallel=400"
                    ))
                })?;
                let v = number("--cost", v, c)?;
                if k.trim() == "wh_per_km" {
                    per_wh = v;
                } else {
                    per_key.push((k.trim().to_owned(), v));
                }
            }
            if per_key.is_empty() && per_wh == 0.0 {
                return Err(CliError::Input("`--minimize cost` needs at least one `--cost KEY=C`".into()));
            }
            Ok(Objective::Cost { per_key, per_wh_per_km: per_wh })
        }
    }
}

/// Each `--vary` bound is a value its key may take: a bound the vehicle file refuses for that key
/// (a negative gear ratio, a mass outside its plausible range) is bad input, named by the flag,
/// not a box the search would spend its budget learning is infeasible. (A bound refused only in
/// combination with another key's value is the search's business.)
fn bounds_in_range(vehicle: &Vehicle, vary: &[(String, f64, f64)]) -> Result<(), CliError> {
    for (key, min, max) in vary {
        // A key that names no number of the file is the problem's own error, said when it is built.
        let Ok(template) = Template::new(vehicle, std::slice::from_ref(key)) else { continue };
        for (which, x) in [("MIN", *min), ("MAX", *max)] {
            let Err(SetError::Invalid(e)) = template.vehicle(&[x], Integers::Round) else {
                continue;
            };
            let f = e.field();
            if f == key || key.strip_prefix(f).is_some_and(|rest| rest.starts_with('[')) {
                return Err(CliError::Input(format!(
                    "`--vary {key}={}:{}`: {which} is not a value of the key: {e}",
                    Number(*min),
                    Number(*max)
                )));
            }
        }
    }
    Ok(())
}

/// Runs the command.
pub fn run(a: OptimizeArgs) -> Result<(), CliError> {
    let vehicle = Vehicle::load(&a.vehicle).map_err(input)?;
    let vary = a.vary.iter().map(|v| vary_arg(v)).collect::<Result<Vec<_>, _>>()?;
    let objective = objective(&a)?;
    let cycle = match (&a.cycle, &vehicle.requirements.range) {
        (Some(c), _) => Some(DriveCycle::load(c).map_err(input)?),
        (None, Some(r)) => Some(DriveCycle::builtin(&r.cycle).map_err(input)?),
        (None, None) => None,
    };
    if a.particles < 2 || a.particles > 1000 {
        return Err(CliError::Input(format!(
            "`--particles` = {} is out of range; allowed: [2, 1000]",
            a.particles
        )));
    }
    if a.iterations.is_some_and(|n| n == 0 || n > 100_000) {
        return Err(CliError::Input("`--iterations` is out of range; allowed: [1, 100000]".into()));
    }
    let method = match a.method {
        MethodName::Pso => Method::ParticleSwarm {
            particles: a.particles,
            iterations: a.iterations.unwrap_or(40),
            seed: a.seed,
        },
        MethodName::NelderMead => Method::NelderMead { iterations: a.iterations.unwrap_or(200) },
    };
    let problem =
        Problem::new(vehicle, &vary, objective, cycle).map_err(|e| CliError::Input(e.to_string()))?;
    bounds_in_range(&problem.vehicle, &vary)?;
    let outcome = optimize::optimize(&problem, method).map_err(|e| CliError::Input(e.to_string()))?;
    if a.json {
        let json = serde_json::to_string_pretty(&outcome).map_err(|e| CliError::Other(e.to_string()))?;
        outln!("{json}")?;
    } else {
        let b = &outcome.best;
        outln!(
            "{} — minimise {} by {} ({} iterations, {} vehicles evaluated)",
            problem.vehicle.name,
            outcome.objective,
            outcome.method,
            outcome.iterations,
            outcome.evaluations
        )?;
        let mut rows: Vec<Vec<String>> = problem
            .variables
            .iter()
            .zip(&b.values)
            .map(|(v, x)| {
                vec![
                    v.key.clone(),
                    match v.kind {
                        KeyKind::Integer => format!("{x:.0}"),
                        KeyKind::Real => format!("{x:.4}"),
                    },
                    format!("[{}, {}]", Number(v.min), Number(v.max)),
                ]
            })
            .collect();
        rows.push(vec![outcome.objective.to_owned(), format!("{:.4}", b.objective), String::new()]);
        if let (Some(w), "cost") = (b.wh_per_km, outcome.objective) {
            rows.push(vec!["wh_per_km".into(), format!("{w:.2}"), String::new()]);
        }
        out!("{}", render(&["key", "best", "bounds"], &rows))?;
        if !b.checks.is_empty() {
            let rows: Vec<Vec<String>> = b
                .checks
                .iter()
                .map(|c| {
                    vec![
                        c.name.clone(),
                        format!("{} {}", if c.bound == "min" { "≥" } else { "≤" }, Number(c.required)),
                        c.achieved.map_or("—".into(), |x| format!("{x:.2}")),
                        c.unit.to_owned(),
                        if c.pass { "pass".into() } else { "FAIL".into() },
                    ]
                })
                .collect();
            outln!()?;
            out!("{}", render(&["requirement", "required", "achieved", "unit", "result"], &rows))?;
        }
        if b.feasible {
            outln!("\nthe best point meets every requirement")?;
        } else {
            outln!("\nNO POINT FOUND THAT MEETS EVERY REQUIREMENT: the best shown is the least short")?;
        }
    }
    if !outcome.best.feasible {
        crate::print::note("note: no feasible point found (a result, exit 0)");
    }
    Ok(())
}
