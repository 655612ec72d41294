//! The exponential-midpoint solver (`--solver exp-midpoint`, `plant/exponential.rs`): the
//! windings' R-L step in closed form on a locked rotor, its accuracy on 000's MUEV against the
//! tight reference of the work-precision figure (RK4 at 0.01 ms,
//! `validation/solvers/muev-udds-1369s-rk4-0p01ms.csv`, written by
//! `crates/tractive-report/examples/work_precision.rs`), the limits and flags it keeps, and the
//! energy audit.

use tractive::bench::Bench;
use tractive::cycle::DriveCycle;
use tractive::drive::Drive;
use tractive::plant::{DriveMode, Initial, PlantBuilder, Solver};
use tractive::sim::{Dynamic, DynamicOptions, Recorder, StepRecord};
use tractive::vehicle::Vehicle;

/// The step the short MUEV runs take here, s: half the 1 ms control period, longer than RK4's
/// 0.32 ms limit for this drive.
const MUEV_STEP_S: f64 = 0.5e-3;

/// On a locked rotor a terminal-fed PM DC machine's armature is a linear R-L circuit,
/// `L·di/dt = v − R·i`: the exponential step gives the closed-form step response
/// `i(t) = (v/R)·(1 − e^{−tR/L})` at steps longer than the time constant, where RK4 at the same
/// step is visibly off (and beyond `h·R/L ≈ 2.79` diverges).
#[test]
fn a_locked_rotor_armature_steps_as_the_closed_form_r_l_response() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/bench/pm-dc-rig-motor.toml");
    let bench = Bench::from_path(std::path::Path::new(path)).unwrap();
    // 002 §4.1.2: R = 0.46 Ω, L = 3.1 mH (τ = 6.74 ms); a 12 V step.
    let (r, l, v) = (0.46, 3.1e-3, 12.0);
    let h = 10e-3;
    let run = |solver: Solver| {
        let mut b = PlantBuilder::new();
        let node = b.speed_source("shaft").unwrap();
        b.drive("motor", Drive::Terminals(Box::new(bench.terminals.clone())), node, DriveMode::Voltage)
            .unwrap();
        let mut p = b.build(&Initial::default()).unwrap();
        p.set_solver(solver, h).unwrap();
        p.set_input("motor.armature_voltage_v", v).unwrap();
        let mut worst = 0.0f64;
        for k in 1..=20 {
            p.step(h).unwrap();
            let t = k as f64 * h;
            let closed = v / r * (1.0 - (-t * r / l).exp());
            let i = p.output("motor.armature_current_a").unwrap();
            worst = worst.max((i - closed).abs() / (v / r));
        }
        (worst, p.audit().residual_fraction)
    };
    let (exp, exp_audit) = run(Solver::ExpMidpoint);
    let (rk4, _) = run(Solver::Rk4);
    eprintln!("largest error over v/R: exp-midpoint {exp:.2e}, RK4 {rk4:.2e}; audit {exp_audit:.2e}");
    assert!(exp < 1e-12, "exp-midpoint {exp}");
    assert!(rk4 > 1e-3, "RK4 at 1.5 τ should be visibly off: {rk4}");
}

/// The reference of the work-precision figure: its final SOC, battery energy, time at the limits,
/// and its 1 Hz speed trace `(t, v)`.
struct Reference {
    soc: f64,
    energy_kwh: f64,
    battery_limited_s: f64,
    motor_limited_s: f64,
    speeds: Vec<(f64, f64)>,
}

fn reference() -> Reference {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/validation/solvers/muev-udds-1369s-rk4-0p01ms.csv");
    let text = std::fs::read_to_string(path).unwrap();
    let mut r = Reference {
        soc: f64::NAN,
        energy_kwh: f64::NAN,
        battery_limited_s: f64::NAN,
        motor_limited_s: f64::NAN,
        speeds: Vec::new(),
    };
    for line in text.lines() {
        if let Some((k, v)) = line.strip_prefix("# ").and_then(|kv| kv.split_once(',')) {
            let Ok(v) = v.parse::<f64>() else { continue };
            match k {
                "soc_final" => r.soc = v,
                "battery_net_kwh" => r.energy_kwh = v,
                "battery_limited_s" => r.battery_limited_s = v,
                "motor_limited_s" => r.motor_limited_s = v,
                _ => {}
            }
        } else if let Some((t, v)) = line.split_once(',')
            && let (Ok(t), Ok(v)) = (t.parse(), v.parse())
        {
            r.speeds.push((t, v));
        }
    }
    assert!(r.soc.is_finite() && r.energy_kwh.is_finite() && r.speeds.len() > 1300, "{path}");
    r
}

/// The 1 Hz speed samples of a run.
#[derive(Default)]
struct Speeds(Vec<(f64, f64)>);

impl Recorder for Speeds {
    fn record(&mut self, s: &StepRecord) {
        self.0.push((s.time_s, s.speed_mps));
    }
}

/// The first `seconds` of UDDS (flat).
fn udds(seconds: usize) -> DriveCycle {
    let udds = DriveCycle::builtin("udds").unwrap();
    let n = (seconds + 1).min(udds.time_s().len());
    DriveCycle::new("udds-window", udds.time_s()[..n].to_vec(), udds.speed_mps()[..n].to_vec(), vec![0.0; n])
        .unwrap()
}

/// The MUEV on `cycle` with exp-midpoint at `step_s`: its summary and 1 Hz speeds.
fn muev_exp(cycle: &DriveCycle, step_s: f64) -> (tractive::sim::Summary, Vec<(f64, f64)>) {
    let v = Vehicle::load("muev").unwrap();
    let mut sim = Dynamic::new(v.clone(), v.dynamic_parts().unwrap(), None).unwrap();
    let opts = DynamicOptions::new(step_s, 1.0).unwrap().with_solver(Solver::ExpMidpoint).unwrap();
    let mut speeds = Speeds::default();
    sim.run(cycle, &opts, &mut speeds).unwrap();
    (sim.summary(cycle), speeds.0)
}

/// The largest speed deviation from the reference's 1 Hz samples, m/s.
fn max_speed_deviation(got: &[(f64, f64)], r: &Reference) -> f64 {
    got.iter()
        .map(|(t, v)| {
            let k = r.speeds.partition_point(|(tr, _)| *tr < t - 1e-6).min(r.speeds.len() - 1);
            assert!((r.speeds[k].0 - t).abs() < 1e-6, "sample at {t} s");
            (v - r.speeds[k].1).abs()
        })
        .fold(0.0, f64::max)
}

/// The first 100 s (no limit reached), in every build: the speed within 1 % of UDDS's top speed
/// of the reference's, and the audit closed.
#[test]
fn muev_first_100s_follows_the_reference_speed() {
    let r = reference();
    let cycle = udds(100);
    let (s, speeds) = muev_exp(&cycle, MUEV_STEP_S);
    let top = udds(1369).speed_mps().iter().copied().fold(0.0, f64::max);
    let dv = max_speed_deviation(&speeds, &r);
    eprintln!(
        "first 100 s: max |Δv| {dv:.4} m/s ({:.3} % of top), audit {:.2e}",
        100.0 * dv / top,
        s.audit_residual_fraction
    );
    assert!(dv < 0.01 * top, "{dv} m/s");
    assert!(s.audit_residual_fraction < 1e-4, "{}", s.audit_residual_fraction);
}

/// The whole UDDS (release only: 4.3 M steps at the MUEV's own 0.32 ms step, a few seconds):
/// against the reference, the battery energy within issue 13's 0.1 %, the largest speed
/// deviation within its 1 % of the top speed, the time at the battery's limit within 1 % (the
/// limits are held and flagged as with RK4), and the audit closed. The final SOC misses the
/// issue's 1e-4: its error is the control step's, not the integrator's — the current loops and
/// the battery-current limiter run once per step and the limiter meets the limit at the step's
/// end, so over the 627 s at the pack's 300 A limit the charge drawn moves with the step (RK4 at
/// 0.1 ms: 9.4e-5; at 0.32 ms: 5.38e-4 — this method there: 5.45e-4; BENCHMARKS.md,
/// "work-precision"). It is held here to the figure measured, 6e-4, so a change in the method's
/// own error shows.
#[cfg(not(debug_assertions))]
#[test]
fn muev_whole_udds_against_the_reference() {
    let r = reference();
    let cycle = udds(1369);
    let (s, speeds) = muev_exp(&cycle, 0.32e-3);
    let top = cycle.speed_mps().iter().copied().fold(0.0, f64::max);
    let dv = max_speed_deviation(&speeds, &r);
    let d_soc = (s.soc_final - r.soc).abs();
    let d_e = ((s.battery_net_kwh - r.energy_kwh) / r.energy_kwh).abs();
    eprintln!(
        "whole UDDS: dSOC {d_soc:.2e}, dE {d_e:.2e}, max |Δv| {dv:.4} m/s ({:.3} %), limited {:.2}/{:.2} s vs {:.2}/{:.2} s, audit {:.2e}",
        100.0 * dv / top,
        s.battery_limited_s,
        s.motor_limited_s,
        r.battery_limited_s,
        r.motor_limited_s,
        s.audit_residual_fraction
    );
    assert!(d_e < 1e-3, "energy {d_e}");
    assert!(dv < 0.01 * top, "speed {dv} m/s");
    assert!(d_soc < 6e-4, "SOC {d_soc}");
    assert!((s.battery_limited_s - r.battery_limited_s).abs() <= 0.01 * r.battery_limited_s, "battery limit");
    assert!((s.motor_limited_s - r.motor_limited_s).abs() <= 1.0, "motor limit");
    assert!(s.audit_residual_fraction < 1e-5, "{}", s.audit_residual_fraction);
}

/// A full-throttle launch from rest (as `dynamic::muev_launch_holds_the_packs_current_limit_and_
/// flags_it` with RK4): with exp-midpoint at its step the pack's 300 A limit holds within the
/// limiter's 1 % and every step at it is flagged.
#[test]
fn muev_launch_holds_the_packs_current_limit_with_exp_midpoint() {
    let (s, rows) = crate::dynamic::muev_full_throttle_launch(|_| {
        DynamicOptions::new(MUEV_STEP_S, MUEV_STEP_S).unwrap().with_solver(Solver::ExpMidpoint).unwrap()
    });
    crate::dynamic::assert_launch_holds_the_packs_limit(&s, &rows);
    assert!(s.audit_residual_fraction < 1e-4, "{}", s.audit_residual_fraction);
}
