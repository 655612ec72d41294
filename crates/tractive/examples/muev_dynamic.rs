//! The dynamic mode on 000's MUEV: the separately excited DC machine with its armature and field
//! currents as states, on SECONDS of UDDS (default: all of it) from START (default 0) at a 0.1 ms
//! fixed RK4 step — the workload of `benches/dynamic.rs`, as a plain program for profilers:
//! `cargo run --release -p tractive --example muev_dynamic [SECONDS [START [SOLVER [STEP_MS]]]]`
//! (e.g. under `valgrind --tool=callgrind`); SOLVER `rk4` (default) or `exp-midpoint` (default
//! step 0.5 ms), STEP_MS the step in milliseconds.

use std::time::Instant;

use tractive::cycle::DriveCycle;
use tractive::sim::{Dynamic, DynamicOptions, Solver};
use tractive::vehicle::Vehicle;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let arg = |k: usize, default: usize| std::env::args().nth(k).map_or(Ok(default), |s| s.parse());
    let (seconds, start) = (arg(1, 1369)?, arg(2, 0)?);
    let vehicle = Vehicle::load("muev")?;
    let udds = DriveCycle::builtin("udds")?;
    let len = udds.time_s().len();
    let (a, b) = (start.min(len - 2), (start + seconds + 1).min(len));
    let t0 = udds.time_s()[a];
    let cycle = DriveCycle::new(
        "udds-window",
        udds.time_s()[a..b].iter().map(|t| t - t0).collect(),
        udds.speed_mps()[a..b].to_vec(),
        vec![0.0; b - a],
    )?;
    let solver = match std::env::args().nth(3).as_deref() {
        None | Some("rk4") => Solver::Rk4,
        Some("exp-midpoint") => Solver::ExpMidpoint,
        Some(other) => return Err(format!("SOLVER: `{other}`; allowed: rk4, exp-midpoint").into()),
    };
    let default_ms = if solver == Solver::Rk4 { 0.1 } else { 0.5 };
    let step_ms: f64 = std::env::args().nth(4).map_or(Ok(default_ms), |s| s.parse())?;
    let opts = DynamicOptions::new(step_ms * 1e-3, 1.0)?.with_solver(solver)?;
    let mut sim = Dynamic::new(vehicle.clone(), vehicle.dynamic_parts()?, None)?;
    let started = Instant::now();
    sim.run(&cycle, &opts, &mut ())?;
    let wall = started.elapsed().as_secs_f64();
    let s = sim.summary(&cycle);
    let steps = (cycle.duration_s() / opts.dt_s).round();
    println!(
        "{} on {} s of UDDS from {} s, {} at {} ms: {:.0} steps in {:.3} s = {:.2} M steps/s = {:.0}x real time; \
         speed RMS error {:.3} m/s, final SOC {:.6}, audit {:.1e}",
        s.vehicle,
        b - a - 1,
        start,
        solver.name(),
        step_ms,
        steps,
        wall,
        steps / wall / 1e6,
        cycle.duration_s() / wall,
        s.speed_rms_error_mps.unwrap_or(f64::NAN),
        s.soc_final,
        s.audit_residual_fraction
    );
    assert!(s.audit_residual_fraction < 5e-3, "audit residual {}", s.audit_residual_fraction);
    Ok(())
}
