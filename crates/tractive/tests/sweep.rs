//! Parameter sweeps (`tractive::sweep`, docs/sweep.md): the designs' properties, overrides that
//! reach the vehicle (a mass sweep against the road load's closed form), failed runs as rows,
//! the same rows on any thread count and from merged shards, and a folder that resumes after an
//! interruption without repeating or losing a row.

use std::path::Path;

use arrow_array::{Array, Float64Array, RecordBatch, StringArray, UInt64Array};
use tractive::cycle::DriveCycle;
use tractive::sim::RunOptions;
use tractive::sweep::folder::{MANIFEST_FILE, read_folder};
use tractive::sweep::{
    Axis, Design, MemorySink, ParquetSink, Shard, SweepError, SweepHeader, SweepOptions, SweepReport,
    SweepRow, SweepSink, SweepSpec, run_sweep,
};
use tractive::vehicle::{RoadLoadConfig, RollingConfig, Vehicle};

fn spec(vehicle: &str, cycle: &str, axes: &[&str], design: Design) -> SweepSpec {
    SweepSpec {
        vehicle: vehicle.into(),
        cycle: cycle.into(),
        axes: axes.iter().map(|a| Axis::parse(a).unwrap()).collect(),
        design,
    }
}

/// Without the range estimate (a sweep of energy figures; the range repeats the cycle).
fn options(threads: usize) -> SweepOptions {
    SweepOptions { run: RunOptions::default(), threads, ..SweepOptions::default() }
}

fn rows(spec: &SweepSpec, options: &SweepOptions) -> Vec<SweepRow> {
    let mut sink = MemorySink::default();
    run_sweep(spec, options, &mut sink).unwrap();
    sink.rows
}

#[test]
fn a_grid_is_the_full_factorial_in_nested_order() {
    let s = spec(
        "bmw-i3",
        "euv-route",
        &["body.curb_mass_kg=1000:1400:3", "driveline.gear_ratio=8,9.665"],
        Design::Factorial,
    );
    let r = rows(&s, &options(2));
    let inputs: Vec<Vec<f64>> = r.iter().map(|r| r.inputs.clone()).collect();
    let want: Vec<Vec<f64>> =
        [1000.0, 1200.0, 1400.0].iter().flat_map(|&m| [8.0, 9.665].map(|g| vec![m, g])).collect();
    assert_eq!(inputs, want);
    assert_eq!(r.iter().map(|r| r.run).collect::<Vec<_>>(), (0..6).collect::<Vec<_>>());
    assert!(r.iter().all(|r| r.result.is_ok()));
}

#[test]
fn a_latin_hypercube_uses_each_stratum_of_each_key_once() {
    let n = 40;
    let design = Design::LatinHypercube { samples: n, seed: 2026 };
    let s = spec(
        "bmw-i3",
        "euv-route",
        &["body.curb_mass_kg=1000:1400", "driveline.gear_ratio=6:12", "battery.cells_in_series=88:100"],
        design,
    );
    let r = rows(&s, &options(2));
    assert_eq!(r.len(), n);
    for (k, (lo, hi)) in [(0, (1000.0, 1400.0)), (1, (6.0, 12.0))] {
        let mut used = vec![0; n];
        for row in &r {
            let x = row.inputs[k];
            assert!((lo..hi).contains(&x), "{x}");
            used[((x - lo) / (hi - lo) * n as f64).floor() as usize] += 1;
        }
        assert!(used.iter().all(|&u| u == 1), "key {k}: strata used {used:?}");
    }
    // A whole-number key takes the nearest whole number of its sample, inside the range.
    assert!(r.iter().all(|row| row.inputs[2].fract() == 0.0 && (88.0..=100.0).contains(&row.inputs[2])));
    assert!(r.iter().all(|row| row.result.is_ok()), "{:?}", r.iter().find(|r| r.result.is_err()));
    // The same seed, the same runs; another seed, others.
    assert_eq!(rows(&s, &options(1)), r);
    let other = SweepSpec { design: Design::LatinHypercube { samples: n, seed: 2027 }, ..s };
    assert_ne!(rows(&other, &options(1))[0].inputs, r[0].inputs);
}

/// The rolling work of the vehicle file's road load over `cycle` followed exactly, J:
/// `Σ C_rr(v̄)·m·g·v̄·Δt`, from the file's coefficients (not through the library's road load).
fn rolling_work_j(v: &Vehicle, cycle: &DriveCycle, mass_kg: f64) -> f64 {
    let g = v.config.environment.gravity_mps2.unwrap_or(9.80665);
    let RoadLoadConfig::Physical { rolling: RollingConfig::SpeedLinear { a, b_s_per_m }, .. } =
        &v.config.road_load
    else {
        panic!("the i3 has a speed-linear rolling coefficient")
    };
    let (t, s) = (cycle.time_s(), cycle.speed_mps());
    (1..t.len())
        .map(|k| {
            let vm = 0.5 * (s[k] + s[k - 1]);
            if vm > 0.0 { (a + b_s_per_m * vm) * mass_kg * g * vm * (t[k] - t[k - 1]) } else { 0.0 }
        })
        .sum()
}

#[test]
fn a_mass_sweep_moves_the_road_work_as_the_closed_form_says() {
    let s = spec("bmw-i3", "udds", &["body.curb_mass_kg=900:1500:4"], Design::Factorial);
    let r = rows(&s, &options(2));
    let base = Vehicle::load("bmw-i3").unwrap();
    let cycle = DriveCycle::load("udds").unwrap();
    let payload = base.config.body.payload_mass_kg;
    let kwh = 3.6e6;
    let mut aero = Vec::new();
    let mut wh = Vec::new();
    for row in &r {
        let sm = row.result.as_ref().unwrap();
        assert_eq!(sm.trace_miss_s, 0.0, "the i3 follows UDDS at any of these masses");
        let m = row.inputs[0] + payload;
        let rolling = rolling_work_j(&base, &cycle, m);
        let got = sm.losses_kwh["rolling_resistance"] * kwh;
        assert!(
            (got - rolling).abs() < 1e-9 * rolling,
            "m = {m} kg: rolling {got} J vs closed form {rolling} J"
        );
        // From rest to rest: the net wheel work is the road load's, rolling + aero.
        let net_wheel = (sm.wheel_positive_kwh - sm.wheel_braking_kwh) * kwh;
        let road = rolling + sm.losses_kwh["aerodynamic"] * kwh;
        assert!((net_wheel - road).abs() < 1e-6 * road, "m = {m} kg: {net_wheel} J vs {road} J");
        aero.push(sm.losses_kwh["aerodynamic"]);
        wh.push(sm.battery_net_wh_per_km);
    }
    assert!(aero.windows(2).all(|w| w[0] == w[1]), "mass does not move the aero work: {aero:?}");
    assert!(wh.windows(2).all(|w| w[1] > w[0]), "Wh/km rises with mass: {wh:?}");
}

#[test]
fn a_failed_run_is_a_row_with_its_error_and_the_sweep_goes_on() {
    let s = spec("bmw-i3", "euv-route", &["body.curb_mass_kg=-1,1195,1e9"], Design::Factorial);
    let r = rows(&s, &options(2));
    assert_eq!(r.len(), 3);
    assert_eq!(r[0].result.as_ref().unwrap_err(), "`body.curb_mass_kg` = -1 is out of range; allowed: > 0");
    assert!(r[1].result.is_ok());
    assert!(r[2].result.as_ref().unwrap_err().contains("`body.curb_mass_kg` = 1000000000 is out of range"));
    let s = spec("bmw-i3", "euv-route", &["battery.cells_in_series=90.5"], Design::Factorial);
    assert_eq!(
        rows(&s, &options(1))[0].result.as_ref().unwrap_err(),
        "`battery.cells_in_series` = 90.5: the key takes a whole number"
    );
}

#[test]
fn bad_sweeps_are_refused_before_any_run() {
    let err = |s: SweepSpec, o: SweepOptions| run_sweep(&s, &o, &mut MemorySink::default()).unwrap_err();
    let e = err(spec("bmw-i3", "udds", &["body.mass_kg=1,2"], Design::Factorial), options(1));
    assert!(matches!(&e, SweepError::UnknownKey { key, .. } if key == "body.mass_kg"), "{e}");
    assert!(e.to_string().contains("body.curb_mass_kg, body.payload_mass_kg"), "{e}");
    let shard = SweepOptions { shard: Shard { index: 3, count: 3 }, ..options(1) };
    let e = err(spec("bmw-i3", "udds", &["body.curb_mass_kg=1,2"], Design::Factorial), shard);
    assert!(e.to_string().contains("K = 3 is out of range; allowed: 0 to 2"), "{e}");
    let e = err(spec("no-such-car", "udds", &["body.curb_mass_kg=1,2"], Design::Factorial), options(1));
    assert!(matches!(e, SweepError::Load(_)), "{e}");
}

#[test]
fn a_thousand_runs_give_the_same_rows_on_one_and_two_threads() {
    let s = spec(
        "bmw-i3",
        "euv-route",
        &["body.curb_mass_kg=1000:1400:40", "driveline.gear_ratio=6:12:25"],
        Design::Factorial,
    );
    // Parts of 96 runs: the two thread counts split every part differently.
    let one = rows(&s, &SweepOptions { runs_per_part: 96, ..options(1) });
    let two = rows(&s, &SweepOptions { runs_per_part: 96, ..options(2) });
    assert_eq!(one.len(), 1000);
    assert!(one == two, "rows differ between 1 and 2 threads");
    assert_eq!(one.iter().map(|r| r.run).collect::<Vec<_>>(), (0..1000).collect::<Vec<_>>());
}

#[test]
fn shards_merged_are_the_whole_sweep() {
    let s = spec(
        "bmw-i3",
        "euv-route",
        &["body.curb_mass_kg=1000:1400:11", "driveline.gear_ratio=7,10"],
        Design::Factorial,
    );
    let whole = rows(&s, &options(2));
    let mut merged: Vec<SweepRow> = (0..3)
        .flat_map(|k| {
            rows(&s, &SweepOptions { shard: Shard { index: k, count: 3 }, runs_per_part: 4, ..options(2) })
        })
        .collect();
    let shard1 = rows(&s, &SweepOptions { shard: Shard { index: 1, count: 3 }, ..options(1) });
    assert!(shard1.iter().all(|r| r.run % 3 == 1), "shard 1/3 takes the runs i ≡ 1 (mod 3)");
    merged.sort_by_key(|r| r.run);
    assert_eq!(merged.len(), 22);
    assert!(merged == whole, "merged shards differ from the whole sweep");
}

/// A sink that stops (an error, as a killed process stops) after `parts` parts.
struct Interrupted {
    inner: ParquetSink,
    parts: usize,
}

impl SweepSink for Interrupted {
    fn begin(&mut self, header: &SweepHeader) -> Result<usize, SweepError> {
        self.inner.begin(header)
    }
    fn write_part(&mut self, part: usize, rows: &[SweepRow]) -> Result<(), SweepError> {
        if self.parts == 0 {
            return Err(SweepError::Write("interrupted".into()));
        }
        self.parts -= 1;
        self.inner.write_part(part, rows)
    }
    fn finish(&mut self, report: &SweepReport) -> Result<(), SweepError> {
        self.inner.finish(report)
    }
}

fn column<'a, T: 'static>(b: &'a RecordBatch, name: &str) -> &'a T {
    b.column_by_name(name).unwrap_or_else(|| panic!("no column {name}")).as_any().downcast_ref::<T>().unwrap()
}

/// `(run, Wh/km or NaN, error)` of every row in a folder, in file order.
fn folder_rows(dir: &Path) -> Vec<(u64, f64, Option<String>)> {
    let mut out = Vec::new();
    for b in read_folder(dir).unwrap() {
        let run = column::<UInt64Array>(&b, "run");
        let wh = column::<Float64Array>(&b, "battery_net_wh_per_km");
        let err = column::<StringArray>(&b, "error");
        for i in 0..b.num_rows() {
            let e = (!err.is_null(i)).then(|| err.value(i).to_owned());
            out.push((run.value(i), if wh.is_null(i) { f64::NAN } else { wh.value(i) }, e));
        }
    }
    out
}

#[test]
fn an_interrupted_sweep_resumes_without_repeating_or_losing_rows() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("sweep");
    // 25 runs, the first one failing.
    let masses: Vec<String> = std::iter::once(-100.0)
        .chain((0..24).map(|i| 900.0 + 25.0 * i as f64))
        .map(|m| m.to_string())
        .collect();
    let axis = format!("body.curb_mass_kg={}", masses.join(","));
    let s = spec("bmw-i3", "euv-route", &[&axis], Design::Factorial);
    let o = SweepOptions { runs_per_part: 5, ..options(2) };
    let e = run_sweep(&s, &o, &mut Interrupted { inner: ParquetSink::new(&out), parts: 2 }).unwrap_err();
    assert_eq!(e, SweepError::Write("interrupted".into()));
    let manifest: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join(MANIFEST_FILE)).unwrap()).unwrap();
    assert_eq!(
        (manifest["parts"].as_array().unwrap().len(), manifest["complete"].as_bool()),
        (2, Some(false))
    );
    // What a kill between the two renames leaves: a part not in the manifest, a temporary file.
    std::fs::write(out.join("part-00002.parquet"), "half").unwrap();
    std::fs::write(out.join(".part-00003.parquet.999.tmp"), "half").unwrap();
    let report = run_sweep(&s, &o, &mut ParquetSink::new(&out)).unwrap();
    assert_eq!((report.resumed_runs, report.ran, report.parts), (10, 15, 5));
    let got = folder_rows(&out);
    let want = rows(&s, &options(1));
    assert_eq!(got.iter().map(|r| r.0).collect::<Vec<_>>(), (0..25).collect::<Vec<_>>(), "every run once");
    for ((run, wh, err), w) in got.iter().zip(&want) {
        match &w.result {
            Ok(sm) => assert_eq!((*wh, err.as_deref()), (sm.battery_net_wh_per_km, None), "run {run}"),
            Err(m) => assert_eq!((wh.is_nan(), err.as_deref()), (true, Some(m.as_str())), "run {run}"),
        }
    }
    assert!(got[0].2.as_deref().unwrap().contains("`body.curb_mass_kg` = -100 is out of range"));
    let mut names: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names.len(), 7, "header, manifest, five parts, no temporary file: {names:?}");
    // Run again on the finished folder: nothing to run, the rows as they were.
    let again = run_sweep(&s, &o, &mut ParquetSink::new(&out)).unwrap();
    assert_eq!((again.resumed_runs, again.ran), (25, 0));
    assert_eq!(folder_rows(&out).len(), 25);
    // Another sweep into the same folder is refused, naming what differs.
    let other = spec("bmw-i3", "euv-route", &["body.curb_mass_kg=900:1500:3"], Design::Factorial);
    let e = run_sweep(&other, &o, &mut ParquetSink::new(&out)).unwrap_err().to_string();
    assert!(e.contains("holds another sweep (_sweep.json differs in `runs`, `shard_runs`, `spec`)"), "{e}");
    // A folder of other files is not a sweep's.
    let foreign = dir.path().join("mine");
    std::fs::create_dir(&foreign).unwrap();
    std::fs::write(foreign.join("notes.txt"), "mine").unwrap();
    let e = run_sweep(&s, &o, &mut ParquetSink::new(&foreign)).unwrap_err().to_string();
    assert!(e.contains("holds `notes.txt` and no _sweep.json"), "{e}");
}
