//! Work-precision of the dynamic mode's solvers on 000's MUEV over UDDS: each method at several
//! steps or tolerances against a tight reference — fixed-step RK4 at 0.01 ms (the current loops,
//! which run once per step, at 100 kHz: their continuous design) — on the three criteria of
//! issue 13: the final SOC (within 1e-4), the battery's net energy (within 0.1 %) and the largest
//! speed deviation over the 1 Hz samples (within 1 % of UDDS's top speed, 91.2 km/h).
//!
//! `cargo run --release -p tractive-report --example work_precision [SECONDS [OUT_DIR]]`
//! (default: the whole UDDS, `docs/figures`) writes `OUT_DIR/work-precision.csv`, the figure
//! `OUT_DIR/work-precision.svg` (error over its tolerance against wall time, one panel per
//! criterion) and the reference's 1 Hz speed trace with its final SOC, energy and limit times
//! (`crates/tractive/validation/solvers/muev-udds-{SECONDS}s-rk4-0p01ms.csv`, the data
//! `tests/exp_midpoint.rs` compares with). With
//! `WP_REUSE_REFERENCE=1` a reference file already there for the same span is read instead of
//! recomputed. Wall times are single runs in this process, one after another (the load average
//! is printed): read ratios, not absolute figures, on a shared machine.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use plotters::prelude::*;
use tractive::cycle::DriveCycle;
use tractive::sim::{Dynamic, DynamicOptions, Recorder, Solver, StepRecord};
use tractive::vehicle::Vehicle;

/// The criteria's tolerances (issue 13 item 5): SOC, relative energy, speed over the top speed.
const TOLERANCES: [f64; 3] = [1e-4, 1e-3, 1e-2];
const REFERENCE_DT_S: f64 = 1e-5;

/// The 1 Hz speed samples of a run.
#[derive(Default)]
struct Speeds(Vec<(f64, f64)>);

impl Recorder for Speeds {
    fn record(&mut self, s: &StepRecord) {
        self.0.push((s.time_s, s.speed_mps));
    }
}

/// One run's figures.
struct Outcome {
    wall_s: f64,
    soc: f64,
    energy_kwh: f64,
    audit: f64,
    /// Time at the battery's and at the motor's limits, s.
    limited_s: (f64, f64),
    speeds: Vec<(f64, f64)>,
}

fn simulate(vehicle: &Vehicle, cycle: &DriveCycle, solver: Solver, dt_s: f64) -> Result<Outcome, String> {
    let mut sim = Dynamic::new(vehicle.clone(), vehicle.dynamic_parts().map_err(|e| e.to_string())?, None)
        .map_err(|e| e.to_string())?;
    let opts =
        DynamicOptions::new(dt_s, 1.0).and_then(|o| o.with_solver(solver)).map_err(|e| e.to_string())?;
    let mut speeds = Speeds::default();
    let t = Instant::now();
    sim.run(cycle, &opts, &mut speeds).map_err(|e| e.to_string())?;
    let wall_s = t.elapsed().as_secs_f64();
    let s = sim.summary(cycle);
    Ok(Outcome {
        wall_s,
        soc: s.soc_final,
        energy_kwh: s.battery_net_kwh,
        audit: s.audit_residual_fraction,
        limited_s: (s.battery_limited_s, s.motor_limited_s),
        speeds: speeds.0,
    })
}

/// The reference's speed at `t`, linear between its samples.
fn speed_at(reference: &[(f64, f64)], t: f64) -> f64 {
    let k = reference.partition_point(|(tr, _)| *tr < t).clamp(1, reference.len() - 1);
    let ((t0, v0), (t1, v1)) = (reference[k - 1], reference[k]);
    if t1 > t0 { v0 + (v1 - v0) * ((t - t0) / (t1 - t0)).clamp(0.0, 1.0) } else { v1 }
}

/// The three errors of `o` against the reference `r`: |ΔSOC|, |ΔE|/|E|, max|Δv|/v_top.
fn errors(o: &Outcome, r: &Outcome, v_top: f64) -> [f64; 3] {
    let dv = o.speeds.iter().map(|(t, v)| (v - speed_at(&r.speeds, *t)).abs()).fold(0.0, f64::max);
    [(o.soc - r.soc).abs(), ((o.energy_kwh - r.energy_kwh) / r.energy_kwh).abs(), dv / v_top]
}

fn write_reference(path: &Path, seconds: usize, r: &Outcome) -> std::io::Result<()> {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# Reference for the MUEV preset on the first {seconds} s of UDDS: fixed-step RK4 at 0.01 ms (current loops at 100 kHz), written by crates/tractive-report/examples/work_precision.rs"
    );
    let _ = writeln!(s, "# seconds,{seconds}");
    let _ = writeln!(s, "# soc_final,{:.15e}", r.soc);
    let _ = writeln!(s, "# battery_net_kwh,{:.15e}", r.energy_kwh);
    let _ = writeln!(s, "# audit_residual_fraction,{:.3e}", r.audit);
    let _ = writeln!(s, "# battery_limited_s,{:.6}", r.limited_s.0);
    let _ = writeln!(s, "# motor_limited_s,{:.6}", r.limited_s.1);
    let _ = writeln!(s, "# wall_s,{:.3}", r.wall_s);
    s.push_str("time_s,speed_mps\n");
    for (t, v) in &r.speeds {
        let _ = writeln!(s, "{t},{v:.15e}");
    }
    std::fs::write(path, s)
}

fn read_reference(path: &Path, seconds: usize) -> Option<Outcome> {
    let text = std::fs::read_to_string(path).ok()?;
    let mut o = Outcome {
        wall_s: f64::NAN,
        soc: f64::NAN,
        energy_kwh: f64::NAN,
        audit: f64::NAN,
        limited_s: (f64::NAN, f64::NAN),
        speeds: vec![],
    };
    for line in text.lines() {
        if let Some(kv) = line.strip_prefix("# ") {
            // The first comment is prose; the others are `key,value`.
            let Some((k, Ok(v))) = kv.split_once(',').map(|(k, v)| (k, v.parse::<f64>())) else { continue };
            match k {
                "seconds" if v as usize != seconds => return None,
                "soc_final" => o.soc = v,
                "battery_net_kwh" => o.energy_kwh = v,
                "audit_residual_fraction" => o.audit = v,
                "wall_s" => o.wall_s = v,
                "battery_limited_s" => o.limited_s.0 = v,
                "motor_limited_s" => o.limited_s.1 = v,
                _ => {}
            }
        } else if let Some((t, v)) = line.split_once(',')
            && let (Ok(t), Ok(v)) = (t.parse(), v.parse())
        {
            o.speeds.push((t, v));
        }
    }
    (o.soc.is_finite() && !o.speeds.is_empty()).then_some(o)
}

/// A point of the figure: the method, its wall time and its errors.
struct Row {
    method: &'static str,
    wall_s: f64,
    errors: [f64; 3],
}

fn plot(path: &Path, rows: &[Row], seconds: usize) -> Result<(), Box<dyn std::error::Error>> {
    const DEJAVU_SANS: &[u8] = include_bytes!("../assets/fonts/DejaVuSans.ttf");
    plotters::style::register_font("sans-serif", FontStyle::Normal, DEJAVU_SANS)
        .map_err(|_| "the bundled font does not load")?;
    let root = SVGBackend::new(path, (1500, 520)).into_drawing_area();
    root.fill(&WHITE)?;
    let root = root.titled(
        &format!(
            "MUEV on {seconds} s of UDDS: error against wall time (reference: RK4 at 0.01 ms); 1 = the goal's tolerance"
        ),
        ("sans-serif", 20),
    )?;
    let panels = root.split_evenly((1, 3));
    let names =
        ["final SOC (tol. 1e-4)", "battery net energy (tol. 0.1 %)", "max speed deviation (tol. 1 % of top)"];
    let methods = ["rk4", "dopri5", "rodas4", "exp-midpoint"];
    let colours =
        [RGBColor(31, 119, 180), RGBColor(255, 127, 14), RGBColor(44, 160, 44), RGBColor(214, 39, 40)];
    let (t_lo, t_hi) =
        rows.iter().fold((f64::INFINITY, 0.0f64), |(a, b), r| (a.min(r.wall_s), b.max(r.wall_s)));
    for (c, panel) in panels.iter().enumerate() {
        let ys = rows.iter().map(|r| (r.errors[c] / TOLERANCES[c]).max(1e-6));
        let (y_lo, y_hi) = ys.fold((f64::INFINITY, 0.0f64), |(a, b), y| (a.min(y), b.max(y)));
        let mut chart = ChartBuilder::on(panel)
            .caption(names[c], ("sans-serif", 16))
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(
                ((t_lo * 0.7)..(t_hi * 1.4)).log_scale(),
                ((y_lo.min(0.1) * 0.5)..(y_hi.max(2.0) * 2.0)).log_scale(),
            )?;
        chart
            .configure_mesh()
            .x_desc("wall time, s")
            .y_desc("error / tolerance")
            .label_style(("sans-serif", 12))
            .draw()?;
        chart.draw_series(LineSeries::new([(t_lo * 0.7, 1.0), (t_hi * 1.4, 1.0)], BLACK.mix(0.5)))?;
        for (m, method) in methods.iter().enumerate() {
            let pts: Vec<(f64, f64)> = rows
                .iter()
                .filter(|r| r.method == *method)
                .map(|r| (r.wall_s, (r.errors[c] / TOLERANCES[c]).max(1e-6)))
                .collect();
            let colour = colours[m];
            chart
                .draw_series(LineSeries::new(pts.clone(), colour.stroke_width(2)))?
                .label(*method)
                .legend(move |(x, y)| PathElement::new([(x, y), (x + 18, y)], colour.stroke_width(2)));
            chart.draw_series(pts.iter().map(|p| Circle::new(*p, 4, colour.filled())))?;
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 12))
            .position(SeriesLabelPosition::UpperRight)
            .draw()?;
    }
    root.present()?;
    Ok(())
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let seconds: usize = std::env::args().nth(1).map_or(Ok(1369), |s| s.parse())?;
    let out = PathBuf::from(std::env::args().nth(2).unwrap_or_else(|| "docs/figures".into()));
    std::fs::create_dir_all(&out)?;
    let load = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
    eprintln!("load average at start: {}", load.trim());
    let vehicle = Vehicle::load("muev")?;
    let udds = DriveCycle::builtin("udds")?;
    let n = (seconds + 1).min(udds.time_s().len());
    let cycle = DriveCycle::new(
        "udds-window",
        udds.time_s()[..n].to_vec(),
        udds.speed_mps()[..n].to_vec(),
        vec![0.0; n],
    )?;
    // The speed criterion's scale: UDDS's top speed (91.2 km/h), whatever the span.
    let v_top = udds.speed_mps().iter().copied().fold(0.0, f64::max);

    let ref_dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../tractive/validation/solvers");
    std::fs::create_dir_all(&ref_dir)?;
    let ref_path = ref_dir.join(format!("muev-udds-{seconds}s-rk4-0p01ms.csv"));
    let reuse = std::env::var("WP_REUSE_REFERENCE").is_ok_and(|v| v == "1");
    let reference = match reuse.then(|| read_reference(&ref_path, seconds)).flatten() {
        Some(r) => r,
        None => {
            let r = simulate(&vehicle, &cycle, Solver::Rk4, REFERENCE_DT_S)?;
            write_reference(&ref_path, seconds, &r)?;
            r
        }
    };
    eprintln!(
        "reference: SOC {:.8}, {:.6} kWh, audit {:.1e}, limited {:.2}/{:.2} s, {:.1} s",
        reference.soc,
        reference.energy_kwh,
        reference.audit,
        reference.limited_s.0,
        reference.limited_s.1,
        reference.wall_s
    );

    let ms = 1e-3;
    // Every method's error here is dominated by the control step (the drives' current loops run
    // once per step): the adaptive solvers step at most one control step at a time, so they too
    // are run at several control steps, at rtol 1e-6 (DOPRI5 at 0.1 ms and rtol 1e-3 measured the
    // same errors as at 1e-6: the tolerance does not move them).
    let mut plan: Vec<(&'static str, Solver, f64)> = Vec::new();
    for dt in [0.1, 0.2, 0.32, 0.5] {
        plan.push(("rk4", Solver::Rk4, dt * ms));
    }
    for dt in [0.1, 0.2, 0.32, 0.5, 1.0] {
        plan.push(("exp-midpoint", Solver::ExpMidpoint, dt * ms));
    }
    for dt in [0.1, 0.5] {
        plan.push(("dopri5", Solver::Dopri5 { rtol: 1e-6 }, dt * ms));
    }
    for dt in [0.5, 1.0] {
        plan.push(("rodas4", Solver::Rodas4 { rtol: 1e-6 }, dt * ms));
    }
    let mut rows = Vec::new();
    let mut csv = String::from(
        "method,dt_ms,rtol,wall_s,real_time_factor,soc_error,energy_error,speed_error,max_error_over_tolerance,audit_residual_fraction,battery_limited_s,motor_limited_s\n",
    );
    for (method, solver, dt) in plan {
        let o = match simulate(&vehicle, &cycle, solver, dt) {
            Ok(o) => o,
            Err(e) => {
                eprintln!("{method} dt {dt}: {e}");
                continue;
            }
        };
        let e = errors(&o, &reference, v_top);
        let worst = (0..3).map(|c| e[c] / TOLERANCES[c]).fold(0.0, f64::max);
        let rtol = match solver {
            Solver::Dopri5 { rtol } | Solver::Rodas4 { rtol } => Some(rtol),
            _ => None,
        };
        let _ = writeln!(
            csv,
            "{method},{},{},{:.4},{:.1},{:.3e},{:.3e},{:.3e},{:.3},{:.2e},{:.3},{:.3}",
            dt / ms,
            rtol.map_or(String::new(), |r| format!("{r:e}")),
            o.wall_s,
            seconds as f64 / o.wall_s,
            e[0],
            e[1],
            e[2],
            worst,
            o.audit,
            o.limited_s.0,
            o.limited_s.1
        );
        eprintln!(
            "{method:13} dt {:5} ms rtol {:8}: {:8.3} s ({:6.0}x), dSOC {:.2e}, dE {:.2e}, dv {:.2e}, worst/tol {:.3}, audit {:.1e}, limited {:.2}/{:.2} s",
            dt / ms,
            rtol.map_or("-".into(), |r| format!("{r:e}")),
            o.wall_s,
            seconds as f64 / o.wall_s,
            e[0],
            e[1],
            e[2],
            worst,
            o.audit,
            o.limited_s.0,
            o.limited_s.1
        );
        rows.push(Row { method, wall_s: o.wall_s, errors: e });
    }
    std::fs::write(out.join("work-precision.csv"), csv)?;
    plot(&out.join("work-precision.svg"), &rows, seconds)?;
    eprintln!("wrote {}/work-precision.{{csv,svg}}", out.display());
    Ok(())
}
