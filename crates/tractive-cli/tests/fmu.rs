//! The FMUs `tractive fmu` writes, checked by an independent importer, FMPy (installed from the
//! registry into a venv under the target folder): `validate_fmu` finds no problems in the
//! `muev`, `bmw-i3` and bench FMUs in FMI 2 and FMI 3, and `simulate_fmu` gives the speed, SOC
//! and battery current of `tractive run --mode dynamic` at the same step to 1e-9 relative — the
//! built-in driver on UDDS, and open-loop pedals from a CSV against the library's pedal replay.
//!
//! Bit for bit, in fact: the communication step is 1 s, on the cycle's and the pedal trace's own
//! samples, and the internal step 2⁻¹² s, so every time is exact in binary and the FMU's input
//! `u + u̇·(τ − t)` (FMPy's input derivatives) is the library's own interpolation to the last bit.
//! That is why the built-in driver here looks 1 s ahead (`preview_s = 1`, the muev's default
//! gains otherwise): its look-ahead reference then bends on the same grid. With a 0.1 s
//! look-ahead the two differ in the last bits, and the field chopper's saturation (muev's duty
//! swings between 0 and 1 near 30 s of UDDS) grows that to ~1e-6 in the battery current for a
//! moment.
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

#[test]
fn fmpy_simulates_the_builtin_driver_as_tractive_run_does() {
    let Some(py) = fmpy_or_skip("fmpy_simulates_the_builtin_driver_as_tractive_run_does") else { return };
    let dir = tempfile::tempdir_in(tmp()).unwrap();
    let d = dir.path();
    let udds = tractive::cycle::DriveCycle::load("udds").unwrap();
    let end = duration_s();
    // The run's cycle is UDDS up to `end`, held after it (the driver's look-ahead sees that too).
    let kept = udds.time_s().iter().take_while(|t| **t <= end).count();
    let (t, v) = (&udds.time_s()[..kept], &udds.speed_mps()[..kept]);
    // The cycle for the run, and the FMU's inputs on the communication grid.
    let mut cycle = String::from("time_s,speed_mps\n");
    for (ti, vi) in t.iter().zip(v) {
        cycle += &format!("{ti:?},{vi:?}\n");
    }
    std::fs::write(d.join("cycle.csv"), cycle).unwrap();
    let n = (end / COMM_S).round() as u32;
    let mut table = String::from("time,speed_ref_mps,speed_ref_preview_mps,grade_rad\n");
    for k in 0..=n {
        let tk = f64::from(k) * COMM_S;
        // The driver looks 1 s ahead.
        table += &format!("{tk:?},{:?},{:?},0.0\n", lerp(t, v, tk), lerp(t, v, tk + 1.0));
    }
    std::fs::write(d.join("inputs.csv"), table).unwrap();
    let dt = COMM_S / f64::from(MICRO);
    let step = format!("{dt:?}");
    let car = d.join("car.toml");
    std::fs::write(&car, muev_with_one_second_look_ahead()).unwrap();
    let f = fmu(d, "muev.fmu", &["--vehicle", car.to_str().unwrap(), "--driver", "builtin"]);
    python_run(
        &py,
        SIMULATE,
        &[
            &f,
            &d.join("inputs.csv"),
            &d.join("fmu.csv"),
            Path::new(&format!("{end:?}")),
            Path::new(&format!("{COMM_S:?}")),
            Path::new("1"),
            Path::new(&step),
        ],
    );
    run_ok(
        tractive()
            .args(["run", "--mode", "dynamic", "--format", "csv", "--vehicle"])
            .arg(&car)
            .arg("--cycle")
            .arg(d.join("cycle.csv"))
            .args(["--dt", &step, "--sample", &format!("{COMM_S:?}"), "--out"])
            .arg(d.join("run")),
    );
    let worst = compare(
        &read_csv(&d.join("fmu.csv")),
        &read_csv(&d.join("run/timeseries.csv")),
        1,
        "built-in driver, UDDS",
    );
    assert_eq!(worst, 0.0, "bit for bit");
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
}
