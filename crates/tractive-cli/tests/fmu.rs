//! The FMUs `tractive fmu` writes, checked by an independent importer, FMPy (installed from the
//! registry into a venv under the target folder): `validate_fmu` finds no problems in the
//! `muev`, `bmw-i3` and bench FMUs in FMI 2 and FMI 3, and `simulate_fmu` gives the speed, SOC
//! and battery current of `tractive run --mode dynamic` at the same step to 1e-9 relative — the
//! built-in driver on UDDS, and open-loop pedals from a CSV against the library's pedal replay.
//!
//! Bit for bit, in fact, in two ways. With FMPy's interpolated inputs (FMI 2's input
//! derivatives) on a binary grid: 1 s communication steps on the cycle's and the pedal trace's own
//! samples, 2⁻¹² s internal steps, and the built-in driver looking 1 s ahead (`preview_s = 1`), so
//! every time is exact in binary and the FMU's `u + u̇·(τ − t)` is the library's own interpolation
//! to the last bit. And at communication steps that are not binary fractions (0.1 s, 0.05 s), the
//! muev's own driver (0.1 s look-ahead), with FMPy holding its inputs over each step (FMI's
//! default, and FMI 3's only way) and `tractive run` reading the same held trace: the FMU's
//! micro-steps lie on the run's `k·dt` grid (`tractive-fmu/src/model.rs`, `Grid`).
//!
//! What is not asserted, and why: FMPy's *interpolated* inputs at a 0.1 s step are the cycle to
//! within an ulp but not to the bit (`u + u̇·(τ − t)` against the cycle's `y₀ + f·(y₁ − y₀)`), and
//! the muev's drive turns an ulp into a jump where its loops sit at the duty clamp (near 30 s of
//! UDDS): 1.6e-9 of the largest speed, 8.7e-7 of the largest battery current there — while
//! `tractive run` against itself with the cycle's speeds one ulp up differs by 3.8e-10 and
//! 2.1e-7 at the same instant (`docs/fmu.md`).
//!
//! Without python3 or the registry the test says so and returns; with `TRACTIVE_REQUIRE_FMPY`
//! set (`.ci/run` sets it) that is a failure. Debug builds simulate UDDS's first 60 s, release
//! builds all of it.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

/// Comparison tolerance, relative to each signal's largest magnitude over the run.
const REL_TOL: f64 = 1e-9;
/// FMPy's communication step, s (the cycle's sampling); the run's sampling.
const COMM_S: f64 = 1.0;
/// Micro-steps per communication step: 2⁻¹² s = 0.244 ms, under muev's 0.318 ms bound.
const MICRO: u32 = 4096;

fn tractive() -> Command {
    Command::new(env!("CARGO_BIN_EXE_tractive"))
}

fn tmp() -> PathBuf {
    PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
}

/// The venv's python with FMPy, made once per test binary; `Err(why)` when it cannot be.
fn python() -> Result<PathBuf, String> {
    static PY: OnceLock<Result<PathBuf, String>> = OnceLock::new();
    PY.get_or_init(|| {
        let venv = tmp().join("fmpy-venv");
        let py = venv.join("bin").join("python");
        let has_fmpy = |py: &Path| {
            Command::new(py).args(["-c", "import fmpy"]).output().map(|o| o.status.success()).unwrap_or(false)
        };
        if has_fmpy(&py) {
            return Ok(py);
        }
        let made = Command::new("python3").args(["-m", "venv"]).arg(&venv).output();
        match made {
            Ok(o) if o.status.success() => {}
            Ok(o) => return Err(format!("python3 -m venv failed: {}", String::from_utf8_lossy(&o.stderr))),
            Err(e) => return Err(format!("no python3: {e}")),
        }
        let pip = Command::new(&py).args(["-m", "pip", "install", "--quiet", "fmpy"]).output();
        match pip {
            Ok(o) if o.status.success() && has_fmpy(&py) => Ok(py),
            Ok(o) => Err(format!("pip install fmpy failed: {}", String::from_utf8_lossy(&o.stderr))),
            Err(e) => Err(format!("pip: {e}")),
        }
    })
    .clone()
}

/// FMPy's python, or `None` after saying why (a failure when FMPy is required).
fn fmpy_or_skip(test: &str) -> Option<PathBuf> {
    match python() {
        Ok(py) => Some(py),
        Err(why) if std::env::var_os("TRACTIVE_REQUIRE_FMPY").is_some() => {
            panic!("{test}: FMPy is required (TRACTIVE_REQUIRE_FMPY) but unavailable: {why}")
        }
        Err(why) => {
            eprintln!(
                "SKIPPED {test}: FMPy unavailable ({why}); set TRACTIVE_REQUIRE_FMPY to make this a failure"
            );
            None
        }
    }
}

fn run_ok(cmd: &mut Command) -> String {
    let o = cmd.output().expect("runs");
    assert!(
        o.status.success(),
        "{cmd:?}: {}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn fmu(dir: &Path, name: &str, args: &[&str]) -> PathBuf {
    let out = dir.join(name);
    run_ok(tractive().arg("fmu").args(args).arg("-o").arg(&out));
    out
}

fn python_run(py: &Path, script: &str, args: &[&Path]) -> String {
    run_ok(Command::new(py).arg("-c").arg(script).args(args))
}

/// A CSV's columns by header name.
fn read_csv(path: &Path) -> Vec<(String, Vec<f64>)> {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    read_csv_text(&text)
}

/// A CSV text's columns by header name.
fn read_csv_text(text: &str) -> Vec<(String, Vec<f64>)> {
    let path = Path::new("(text)");
    let mut lines = text.lines();
    let mut cols: Vec<(String, Vec<f64>)> = lines
        .next()
        .unwrap()
        .split(',')
        .map(|h| (h.trim().trim_matches('"').to_owned(), Vec::new()))
        .collect();
    for l in lines.filter(|l| !l.trim().is_empty()) {
        for (c, x) in cols.iter_mut().zip(l.split(',')) {
            c.1.push(x.trim().parse().unwrap_or_else(|_| panic!("{}: `{x}`", path.display())));
        }
    }
    cols
}

fn column<'a>(cols: &'a [(String, Vec<f64>)], name: &str) -> &'a [f64] {
    &cols.iter().find(|(n, _)| n == name).unwrap_or_else(|| panic!("no column {name}")).1
}

/// The largest difference over the signal's largest magnitude, for each signal; rows matched
/// by time (`every`: FMU rows per run row).
fn compare(fmu: &[(String, Vec<f64>)], run: &[(String, Vec<f64>)], every: usize, what: &str) -> f64 {
    let (tf, tr) = (column(fmu, "time"), column(run, "time_s"));
    let rows = tr.len().min((tf.len() - 1) / every + 1);
    assert!(rows > 10, "{what}: {rows} rows");
    let mut worst = 0.0f64;
    for name in ["speed_mps", "soc", "battery_current_a"] {
        let (a, b) = (column(fmu, name), column(run, name));
        let scale = b[..rows].iter().fold(0.0f64, |m, x| m.max(x.abs()));
        assert!(scale > 0.0, "{what}: {name} is zero throughout");
        for k in 0..rows {
            assert!((tf[k * every] - tr[k]).abs() < 1e-9, "{what}: time {} vs {}", tf[k * every], tr[k]);
            let rel = (a[k * every] - b[k]).abs() / scale;
            assert!(
                rel <= REL_TOL,
                "{what}: {name} at t = {} s: FMU {} vs run {} (relative {rel:.3e})",
                tr[k],
                a[k * every],
                b[k]
            );
            worst = worst.max(rel);
        }
    }
    eprintln!("{what}: {rows} rows, largest relative difference {worst:.3e}");
    worst
}

/// The cycle's speed at `x`: linear inside `[t_i, t_{i+1})` (so `v_i` itself at `t_i`), held
/// outside.
fn lerp(t: &[f64], v: &[f64], x: f64) -> f64 {
    match t.partition_point(|&ti| ti <= x) {
        0 => v[0],
        k if k == t.len() => v[k - 1],
        k => v[k - 1] + (x - t[k - 1]) / (t[k] - t[k - 1]) * (v[k] - v[k - 1]),
    }
}

fn duration_s() -> f64 {
    if cfg!(debug_assertions) { 60.0 } else { 1369.0 }
}

const VALIDATE: &str = r#"
import sys
from fmpy.validation import validate_fmu
bad = 0
for f in sys.argv[1:]:
    problems = validate_fmu(f)
    print(f, len(problems), problems)
    bad += len(problems)
sys.exit(1 if bad else 0)
"#;

/// Simulates argv[1] with the input table argv[2] (each row given twice, so FMPy takes the
/// slope of the segment ahead at every communication point), to argv[3], stop argv[4],
/// communication step argv[5], input derivatives argv[6] (0/1), internal step argv[7]. FMPy 0.3.32 sizes its buffer of
/// input derivatives for exactly 9 inputs (`(value_type * 9)()` in `Input.__init__`); the
/// script gives it one per input.
const SIMULATE: &str = r#"
import sys
import numpy as np
import fmpy
from fmpy import simulation
original_init = simulation.Input.__init__
def init(self, *args, **kwargs):
    original_init(self, *args, **kwargs)
    self.continuous = [c._replace(derivatives=(type(c.derivatives)._type_ * len(c.vrs))())
                       for c in getattr(self, 'continuous', [])]
simulation.Input.__init__ = init
fmu, table, out, stop, step, derivs, max_step = sys.argv[1:8]
data = np.genfromtxt(table, delimiter=',', names=True)
data = np.repeat(data, 2)
res = fmpy.simulate_fmu(fmu, start_time=0.0, stop_time=float(stop), output_interval=float(step),
                        input=data, output=['speed_mps', 'soc', 'battery_current_a'],
                        set_input_derivatives=derivs == '1',
                        start_values={'fmu.max_step_s': float(max_step)})
names = res.dtype.names
np.savetxt(out, np.column_stack([res[n] for n in names]), delimiter=',', header=','.join(names),
           comments='', fmt='%.17g')
"#;

#[test]
fn fmpy_validates_the_fmus() {
    let Some(py) = fmpy_or_skip("fmpy_validates_the_fmus") else { return };
    let dir = tempfile::tempdir_in(tmp()).unwrap();
    let bench = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/bench/muev-motor.toml");
    let mut fmus = Vec::new();
    for v in ["2", "3"] {
        fmus.push(fmu(dir.path(), &format!("muev{v}.fmu"), &["--vehicle", "muev", "--fmi", v]));
        fmus.push(fmu(
            dir.path(),
            &format!("muev-builtin{v}.fmu"),
            &["--vehicle", "muev", "--driver", "builtin", "--fmi", v],
        ));
        fmus.push(fmu(dir.path(), &format!("i3-{v}.fmu"), &["--vehicle", "bmw-i3", "--fmi", v]));
        fmus.push(fmu(dir.path(), &format!("bench{v}.fmu"), &["--bench", bench, "--fmi", v]));
    }
    let paths: Vec<&Path> = fmus.iter().map(PathBuf::as_path).collect();
    let out = python_run(&py, VALIDATE, &paths);
    for f in &fmus {
        assert!(out.contains(&format!("{} 0 []", f.display())), "{out}");
    }
}

/// The muev with the built-in driver on UDDS: FMPy's `simulate_fmu` at communication steps of
/// `comm_s` of `micro` internal steps against `tractive run --mode dynamic` at that internal step; the vehicle file
/// `car`, whose driver looks `preview_s` ahead. Returns the largest relative difference.
fn builtin_driver_case(py: &Path, comm_s: f64, micro: u32, car: &str, preview_s: f64) -> f64 {
    let dir = tempfile::tempdir_in(tmp()).unwrap();
    let d = dir.path();
    let udds = tractive::cycle::DriveCycle::load("udds").unwrap();
    let end = duration_s();
    // The run's cycle is UDDS up to `end`, held after it (the driver's look-ahead sees that too).
    let kept = udds.time_s().iter().take_while(|t| **t <= end).count();
    let (t, v) = (&udds.time_s()[..kept], &udds.speed_mps()[..kept]);
    // The cycle for the run, and the FMU's inputs on the communication grid (which holds the
    // cycle's rows and theirs shifted by the look-ahead, so FMPy's linear inputs are the cycle).
    let mut cycle = String::from("time_s,speed_mps\n");
    for (ti, vi) in t.iter().zip(v) {
        cycle += &format!("{ti:?},{vi:?}\n");
    }
    std::fs::write(d.join("cycle.csv"), cycle).unwrap();
    let n = (end / comm_s).round() as u32;
    let mut table = String::from("time,speed_ref_mps,speed_ref_preview_mps,grade_rad\n");
    for k in 0..=n {
        let tk = f64::from(k) * comm_s;
        table += &format!("{tk:?},{:?},{:?},0.0\n", lerp(t, v, tk), lerp(t, v, tk + preview_s));
    }
    std::fs::write(d.join("inputs.csv"), table).unwrap();
    let dt = comm_s / f64::from(micro);
    let step = format!("{dt:?}");
    let car_file = d.join("car.toml");
    std::fs::write(&car_file, car).unwrap();
    let f = fmu(d, "muev.fmu", &["--vehicle", car_file.to_str().unwrap(), "--driver", "builtin"]);
    python_run(
        py,
        SIMULATE,
        &[
            &f,
            &d.join("inputs.csv"),
            &d.join("fmu.csv"),
            Path::new(&format!("{end:?}")),
            Path::new(&format!("{comm_s:?}")),
            Path::new("1"),
            Path::new(&step),
        ],
    );
    run_ok(
        tractive()
            .args(["run", "--mode", "dynamic", "--format", "csv", "--vehicle"])
            .arg(&car_file)
            .arg("--cycle")
            .arg(d.join("cycle.csv"))
            .args(["--dt", &step, "--sample", &format!("{comm_s:?}"), "--out"])
            .arg(d.join("run")),
    );
    compare(
        &read_csv(&d.join("fmu.csv")),
        &read_csv(&d.join("run/timeseries.csv")),
        1,
        &format!("built-in driver, UDDS, {comm_s} s communication steps"),
    )
}

#[test]
fn fmpy_simulates_the_builtin_driver_as_tractive_run_does() {
    let Some(py) = fmpy_or_skip("fmpy_simulates_the_builtin_driver_as_tractive_run_does") else { return };
    // On a binary grid (1 s steps, the driver looking 1 s ahead) every interpolated input is the
    // library's own value to the last bit.
    let worst = builtin_driver_case(&py, COMM_S, MICRO, &muev_with_one_second_look_ahead(), 1.0);
    assert_eq!(worst, 0.0, "bit for bit on a binary grid");
}

/// `n + 1` communication points `k·comm_s`.
fn grid(comm_s: f64, end: f64) -> Vec<f64> {
    (0..=(end / comm_s).round() as u32).map(|k| f64::from(k) * comm_s).collect()
}

/// Values `y[m]` held over `[t[m], t[m+1])` as a table `tractive` interpolates linearly: flat
/// from `t[m] − h/4` to `t[m+1] − 3h/4`, a ramp a half micro-step long between (no micro-step
/// starts there), so every micro-step `t[m] + j·h` reads `y[m]` exactly.
fn held_rows(t: &[f64], cols: &[Vec<f64>], h: f64) -> Vec<(f64, Vec<f64>)> {
    let at = |m: usize| cols.iter().map(|c| c[m]).collect::<Vec<_>>();
    let mut rows = vec![(t[0], at(0))];
    for (m, tm) in t.iter().enumerate().skip(1) {
        rows.push((tm - 0.75 * h, at(m - 1)));
        rows.push((tm - 0.25 * h, at(m)));
    }
    rows.push((t[t.len() - 1], at(t.len() - 1)));
    rows
}

fn table(header: &str, rows: impl IntoIterator<Item = (f64, Vec<f64>)>) -> String {
    let mut s = format!("{header}\n");
    for (t, ys) in rows {
        s += &format!("{t:?}");
        for y in ys {
            s += &format!(",{y:?}");
        }
        s += "\n";
    }
    s
}

/// FMPy holding its inputs over each communication step (no input derivatives: FMI's default,
/// FMI 3's only way) against `tractive run` on the same held trace: the muev with its own
/// driver (0.1 s look-ahead) on UDDS sampled every `comm_s` — bit for bit, because the FMU's
/// micro-steps lie on the run's `k·dt` grid (`model.rs`, `Grid`) and every input is the same
/// number on both sides. Returns the largest relative difference.
fn held_builtin_driver_case(py: &Path, comm_s: f64, micro: u32, fmi: &str) -> f64 {
    let dir = tempfile::tempdir_in(tmp()).unwrap();
    let d = dir.path();
    let udds = tractive::cycle::DriveCycle::load("udds").unwrap();
    let end = duration_s();
    let t = grid(comm_s, end);
    let v: Vec<f64> = t.iter().map(|x| lerp(udds.time_s(), udds.speed_mps(), *x)).collect();
    let h = comm_s / f64::from(micro);
    // The driver looks 0.1 s, `ahead` communication steps, forward.
    let ahead = (0.1 / comm_s).round() as usize;
    let preview: Vec<f64> = (0..t.len()).map(|m| v[(m + ahead).min(t.len() - 1)]).collect();
    std::fs::write(
        d.join("cycle.csv"),
        table("time_s,speed_mps", held_rows(&t, std::slice::from_ref(&v), h)),
    )
    .unwrap();
    let zeros = vec![0.0; t.len()];
    std::fs::write(
        d.join("inputs.csv"),
        table(
            "time,speed_ref_mps,speed_ref_preview_mps,grade_rad",
            t.iter().enumerate().map(|(m, x)| (*x, vec![v[m], preview[m], zeros[m]])),
        ),
    )
    .unwrap();
    let step = format!("{h:?}");
    let f = fmu(d, "muev.fmu", &["--vehicle", "muev", "--driver", "builtin", "--fmi", fmi]);
    let args = [&format!("{end:?}"), &format!("{comm_s:?}"), "0", &step];
    let mut argv: Vec<&Path> = vec![&f];
    let (inputs, out) = (d.join("inputs.csv"), d.join("fmu.csv"));
    argv.extend([inputs.as_path(), out.as_path()]);
    argv.extend(args.iter().map(Path::new));
    python_run(py, SIMULATE, &argv);
    run_ok(
        tractive()
            .args(["run", "--mode", "dynamic", "--format", "csv", "--vehicle", "muev", "--cycle"])
            .arg(d.join("cycle.csv"))
            .args(["--dt", &step, "--sample", &format!("{comm_s:?}"), "--out"])
            .arg(d.join("run")),
    );
    compare(
        &read_csv(&out),
        &read_csv(&d.join("run/timeseries.csv")),
        1,
        &format!("built-in driver, UDDS held every {comm_s} s, FMI {fmi}"),
    )
}

#[test]
fn fmpy_at_non_binary_communication_steps_equals_tractive_run() {
    let Some(py) = fmpy_or_skip("fmpy_at_non_binary_communication_steps_equals_tractive_run") else {
        return;
    };
    // Internal steps under 0.3 ms, within muev's 0.318 ms bound.
    for (comm_s, micro, fmi) in [(0.1, 334, "2"), (0.05, 167, "3")] {
        let worst = held_builtin_driver_case(&py, comm_s, micro, fmi);
        assert_eq!(worst, 0.0, "{comm_s} s, FMI {fmi}: bit for bit");
    }
    // Open-loop pedals from a CSV, held every 0.1 s: the run replays the held trace.
    let worst = held_pedals_case(&py, 0.1, 334);
    assert_eq!(worst, 0.0, "pedals every 0.1 s: bit for bit");
}

/// As [`held_builtin_driver_case`] with open-loop pedals: FMPy holds [`pedals`] (sampled every
/// `comm_s`) over each step; `tractive run` replays the same held trace from a pedal file.
fn held_pedals_case(py: &Path, comm_s: f64, micro: u32) -> f64 {
    let dir = tempfile::tempdir_in(tmp()).unwrap();
    let d = dir.path();
    let end = duration_s().min(60.0);
    let t = grid(comm_s, end);
    let trace = read_csv_text(&pedals(end));
    let at = |name: &str| -> Vec<f64> {
        let (tt, y) = (column(&trace, "time"), column(&trace, name));
        t.iter().map(|x| lerp(tt, y, *x)).collect()
    };
    let (throttle, brake, zeros) = (at("throttle"), at("brake"), vec![0.0; t.len()]);
    let h = comm_s / f64::from(micro);
    std::fs::write(
        d.join("pedals.csv"),
        table("time_s,throttle,brake", held_rows(&t, &[throttle.clone(), brake.clone()], h)),
    )
    .unwrap();
    std::fs::write(
        d.join("inputs.csv"),
        table(
            "time,throttle,brake,grade_rad",
            t.iter().enumerate().map(|(m, x)| (*x, vec![throttle[m], brake[m], zeros[m]])),
        ),
    )
    .unwrap();
    let muev = tractive::presets::vehicle_toml("muev").unwrap();
    let car = d.join("car.toml");
    std::fs::write(&car, format!("{muev}\n[driver]\nmodel = \"open_loop\"\nfile = \"pedals.csv\"\n"))
        .unwrap();
    std::fs::write(d.join("cycle.csv"), table("time_s,speed_mps", t.iter().map(|x| (*x, vec![0.0]))))
        .unwrap();
    let step = format!("{h:?}");
    run_ok(
        tractive()
            .args(["run", "--mode", "dynamic", "--format", "csv", "--vehicle"])
            .arg(&car)
            .arg("--cycle")
            .arg(d.join("cycle.csv"))
            .args(["--dt", &step, "--sample", &format!("{comm_s:?}"), "--out"])
            .arg(d.join("run")),
    );
    let f = fmu(d, "muev.fmu", &["--vehicle", "muev", "--driver", "open-loop"]);
    let (inputs, out) = (d.join("inputs.csv"), d.join("fmu.csv"));
    let args = [format!("{end:?}"), format!("{comm_s:?}"), "0".into(), step];
    let mut argv: Vec<&Path> = vec![&f, &inputs, &out];
    argv.extend(args.iter().map(Path::new));
    python_run(py, SIMULATE, &argv);
    compare(
        &read_csv(&out),
        &read_csv(&d.join("run/timeseries.csv")),
        1,
        &format!("open-loop pedals held every {comm_s} s, FMI 2"),
    )
}

/// The muev preset with its default driver written out, looking 1 s ahead.
fn muev_with_one_second_look_ahead() -> String {
    let muev = tractive::presets::vehicle_toml("muev").unwrap();
    let vehicle = tractive::vehicle::Vehicle::load("muev").unwrap();
    let tractive::control::DriverConfig::PiAnticipative(c) =
        tractive::sim::dynamic::default_driver_config(&vehicle)
    else {
        panic!("the default driver is PI + anticipative")
    };
    let gains = |g: &tractive::control::driver::PedalGainsConfig| {
        format!(
            "kp_s_per_m = {:?}\nki_per_m = {:?}\nka_s2_per_m = {:?}\n",
            g.kp_s_per_m, g.ki_per_m, g.ka_s2_per_m
        )
    };
    format!(
        "{muev}\n[driver]\nmodel = \"pi_anticipative\"\npreview_s = 1.0\nswitch_threshold = {:?}\n[driver.throttle]\n{}[driver.brake]\n{}",
        c.switch_threshold,
        gains(&c.throttle),
        gains(&c.brake)
    )
}

/// A pedal trace with kinks on the communication grid: throttle, coast, brake, throttle again.
fn pedals(end: f64) -> String {
    let mut s = String::from("time,throttle,brake,grade_rad\n");
    let n = (end / COMM_S).round() as u32;
    for k in 0..=n {
        let t = f64::from(k) * COMM_S;
        let throttle = match t {
            t if t < 12.0 => 0.8,
            t if t < 16.0 => 0.2 * (16.0 - t),
            t if t < 40.0 => 0.0,
            _ => 0.35,
        };
        let brake = if (22.0..28.0).contains(&t) { 0.05 * (t - 22.0) } else { 0.0 };
        s += &format!("{t:?},{throttle:?},{brake:?},0.0\n");
    }
    s
}

#[test]
fn fmpy_replays_open_loop_pedals_as_tractive_run_does() {
    let Some(py) = fmpy_or_skip("fmpy_replays_open_loop_pedals_as_tractive_run_does") else { return };
    let dir = tempfile::tempdir_in(tmp()).unwrap();
    let d = dir.path();
    let end = duration_s().min(60.0);
    let trace = pedals(end);
    std::fs::write(d.join("inputs.csv"), &trace).unwrap();
    std::fs::write(d.join("pedals.csv"), trace.replacen("time,", "time_s,", 1)).unwrap();
    let muev = run_ok(tractive().args(["vehicles", "show", "muev"]));
    std::fs::write(
        d.join("car.toml"),
        format!("{muev}\n[driver]\nmodel = \"open_loop\"\nfile = \"pedals.csv\"\n"),
    )
    .unwrap();
    let mut cycle = String::from("time_s,speed_mps\n");
    let mut t = 0.0;
    while t <= end {
        cycle += &format!("{t:?},0.0\n");
        t += 1.0;
    }
    std::fs::write(d.join("cycle.csv"), cycle).unwrap();
    let dt = COMM_S / f64::from(MICRO);
    let step = format!("{dt:?}");
    run_ok(
        tractive()
            .args(["run", "--mode", "dynamic", "--format", "csv", "--vehicle"])
            .arg(d.join("car.toml"))
            .arg("--cycle")
            .arg(d.join("cycle.csv"))
            .args(["--dt", &step, "--sample", &format!("{COMM_S:?}"), "--out"])
            .arg(d.join("run")),
    );
    let run = read_csv(&d.join("run/timeseries.csv"));
    let f2 = fmu(d, "muev2.fmu", &["--vehicle", "muev", "--driver", "open-loop"]);
    python_run(
        &py,
        SIMULATE,
        &[
            &f2,
            &d.join("inputs.csv"),
            &d.join("fmu2.csv"),
            Path::new(&format!("{end:?}")),
            Path::new(&format!("{COMM_S:?}")),
            Path::new("1"),
            Path::new(&step),
        ],
    );
    let worst = compare(&read_csv(&d.join("fmu2.csv")), &run, 1, "open-loop pedals, FMI 2");
    assert_eq!(worst, 0.0, "bit for bit");
    // FMI 3 has no input derivatives: at a communication step of one internal step the held
    // inputs are FMPy's interpolation of the trace (the first 12 s; equal to rounding).
    let f3 = fmu(d, "muev3.fmu", &["--vehicle", "muev", "--driver", "open-loop", "--fmi", "3"]);
    python_run(
        &py,
        SIMULATE,
        &[
            &f3,
            &d.join("inputs.csv"),
            &d.join("fmu3.csv"),
            Path::new("12.0"),
            Path::new(&step),
            Path::new("0"),
            Path::new(&step),
        ],
    );
    compare(&read_csv(&d.join("fmu3.csv")), &run, MICRO as usize, "open-loop pedals, FMI 3");
}

#[test]
fn bad_fmu_requests_are_refused_and_write_nothing() {
    let dir = tempfile::tempdir_in(tmp()).unwrap();
    let out = dir.path().join("x.fmu");
    let refused = |args: &[&str], env: Option<&str>, code: i32, says: &str| {
        let mut cmd = tractive();
        cmd.arg("fmu").args(args);
        if let Some(lib) = env {
            cmd.env("TRACTIVE_FMU_LIB", lib);
        }
        let o = cmd.output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(code), "{args:?}: {err}");
        assert!(err.contains(says), "{args:?}: {err}");
        assert!(!out.exists(), "{args:?} wrote {}", out.display());
    };
    let o = out.to_str().unwrap();
    refused(&["--vehicle", "nope", "-o", o], None, 2, "no such preset or file");
    refused(&["--vehicle", "muev", "-o", &o.replace(".fmu", ".zip")], None, 2, "ends in .fmu");
    refused(&["--vehicle", "muev", "-o", o], Some("/nowhere/lib.so"), 1, "TRACTIVE_FMU_LIB=/nowhere/lib.so");
    let car = dir.path().join("car.toml");
    let muev = tractive::presets::vehicle_toml("muev").unwrap();
    std::fs::write(&car, muev.replace("curb_mass_kg = 180.0", "curb_mass_kg = -1.0")).unwrap();
    refused(&["--vehicle", car.to_str().unwrap(), "-o", o], None, 2, "curb_mass_kg");
    std::fs::write(&car, format!("{muev}\n[driver]\nmodel = \"open_loop\"\nfile = \"pedals.csv\"\n"))
        .unwrap();
    std::fs::write(dir.path().join("pedals.csv"), "time_s,throttle\n0,0\n1,1\n").unwrap();
    refused(
        &["--vehicle", car.to_str().unwrap(), "--driver", "builtin", "-o", o],
        None,
        2,
        "--driver open-loop",
    );
    // A file that names another by relative path (the motor map as a CSV beside it) would not
    // work inside the FMU, whose resources/ holds only the vehicle file: refused, naming it —
    // though it runs here, as `tractive run` shows.
    let i3 = tractive::presets::vehicle_toml("bmw-i3").unwrap();
    let start = i3.find("[motor.map]").unwrap();
    let end = start + i3[start..].find("]\n\n").unwrap() + 2;
    std::fs::write(&car, format!("{}[motor.map]\nfile = \"map.csv\"\n\n{}", &i3[..start], &i3[end..]))
        .unwrap();
    std::fs::write(
        dir.path().join("map.csv"),
        "speed_rpm,torque_nm,efficiency\n0,0,0.9\n0,300,0.9\n12000,0,0.9\n12000,300,0.9\n",
    )
    .unwrap();
    run_ok(tractive().args(["run", "--vehicle", car.to_str().unwrap(), "--cycle", "udds"]));
    refused(&["--vehicle", car.to_str().unwrap(), "-o", o], None, 2, "does not work alone");
    refused(&["--vehicle", car.to_str().unwrap(), "-o", o], None, 2, "map.csv");
}
