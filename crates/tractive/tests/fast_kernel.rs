//! The lean quasi-static kernel (`sim/fast_step.rs`, `Kernel::Fast`, what a run without a
//! recorder takes) against the reference step (`Kernel::Reference`, `sim/step.rs` at every step):
//! every preset × every built-in cycle, with and without the range estimate, and cases where
//! limits bind (MUEV at its battery and motor limits, a low-SOC start that reaches its cut-off, a
//! small pack that runs empty, a hill, a launch on a grade) — the whole state (energy ledger,
//! statistics, final speed, SOC and charge) and the summary equal bit for bit, and the fallback
//! to the reference step is shown to have run where a limit binds.

use tractive::cycle::DriveCycle;
use tractive::presets::{VEHICLES, vehicle_toml};
use tractive::sim::{
    Kernel, KernelCounts, QuasiStatic, QuasiStaticOptions, Summary, TimeSeries, estimate_range,
};
use tractive::vehicle::Vehicle;

/// The run's end state and summary (JSON writes each number in its shortest exact form, so equal
/// strings are equal figures) and the kernel's step counts.
fn run(
    vehicle: &Vehicle,
    soc0: Option<f64>,
    cycle: &DriveCycle,
    kernel: Kernel,
    range: bool,
) -> (String, KernelCounts) {
    let mut sim = QuasiStatic::new(vehicle.clone(), soc0).unwrap();
    sim.set_options(QuasiStaticOptions { kernel });
    let fresh = sim.clone();
    sim.run(cycle, &mut ());
    let range = range.then(|| estimate_range(&fresh, cycle));
    let summary = serde_json::to_string(&Summary::new(&sim, cycle, range)).unwrap();
    (format!("{:?}\n{summary}", sim.state()), sim.kernel_counts())
}

/// Fast and reference agree exactly; the counts of the fast run.
fn agree(vehicle: &Vehicle, soc0: Option<f64>, cycle: &DriveCycle, range: bool) -> KernelCounts {
    let (fast, counts) = run(vehicle, soc0, cycle, Kernel::Fast, range);
    let (reference, ref_counts) = run(vehicle, soc0, cycle, Kernel::Reference, range);
    assert_eq!(fast, reference, "{} on {} (SOC {soc0:?}, range {range})", vehicle.name, cycle.name());
    assert_eq!(ref_counts.fast, 0, "the reference kernel never takes the lean step");
    counts
}

#[test]
fn every_preset_on_every_cycle_gives_the_reference_figures() {
    for p in VEHICLES {
        let vehicle = Vehicle::load(p.name).unwrap();
        for c in DriveCycle::builtins() {
            let cycle = DriveCycle::builtin(c.name).unwrap();
            let counts = agree(&vehicle, None, &cycle, false);
            assert!(counts.fast > 0, "{} on {}: the lean step never ran", p.name, c.name);
        }
        let udds = DriveCycle::builtin("udds").unwrap();
        agree(&vehicle, None, &udds, true);
    }
}

#[test]
fn where_limits_bind_the_reference_step_takes_over_and_the_figures_agree() {
    let udds = DriveCycle::builtin("udds").unwrap();
    let muev = Vehicle::load("muev").unwrap();
    // MUEV on UDDS is at its battery and motor limits (trace missed): the fallback runs beyond
    // the launches.
    let counts = agree(&muev, None, &udds, false);
    let (s, _) = run(&muev, None, &udds, Kernel::Fast, false);
    assert!(s.contains("trace_miss_s: ") && !s.contains("trace_miss_s: 0.0,"), "MUEV misses the trace: {s}");
    assert!(counts.full > 20, "MUEV's limits send steps to the reference step: {counts:?}");
    // A low start reaches the cut-off or empties the pack; a small pack stops the run.
    for soc0 in [0.2, 0.22] {
        agree(&muev, Some(soc0), &udds, true);
    }
    let small = vehicle_toml("muev").unwrap().replacen("capacity_ah = 44.0", "capacity_ah = 10.0", 1);
    let small = Vehicle::from_toml_str(&small, "small.toml", None).unwrap();
    let (s, counts) = run(&small, None, &udds, Kernel::Fast, false);
    assert!(s.contains("battery_cutoff_at_s: Some") || s.contains("battery_empty_at_s: Some"), "{s}");
    assert!(counts.full > 0);
    agree(&small, None, &udds, true);
    // A hill (6 % up, 6 % down) at 20 m/s: traction limits up, brakes and regen limits down.
    let n = 600;
    let t: Vec<f64> = (0..n).map(f64::from).collect();
    let v: Vec<f64> = (0..n).map(|k| (f64::from(k) * 0.5).min(20.0)).collect();
    let g: Vec<f64> = (0..n).map(|k| if k < n / 2 { 0.06f64.atan() } else { -0.06f64.atan() }).collect();
    let hill = DriveCycle::new("hill", t, v, g).unwrap();
    for p in VEHICLES {
        let vehicle = Vehicle::load(p.name).unwrap();
        let counts = agree(&vehicle, None, &hill, false);
        assert!(counts.full > 0, "{}: the launch on the hill takes the reference step", p.name);
    }
    // Near the top of the pack regen is inhibited or at the charge limit.
    for p in VEHICLES {
        let vehicle = Vehicle::load(p.name).unwrap();
        agree(&vehicle, Some(vehicle.battery.soc_max()), &udds, false);
    }
}

#[test]
fn a_recorded_run_takes_the_reference_step_and_books_the_same_state() {
    let udds = DriveCycle::builtin("udds").unwrap();
    let vehicle = Vehicle::load("bmw-i3").unwrap();
    let mut recorded = QuasiStatic::new(vehicle.clone(), None).unwrap();
    let mut ts = TimeSeries::with_capacity(udds.len());
    recorded.run(&udds, &mut ts);
    assert_eq!(recorded.kernel_counts().fast, 0);
    assert_eq!(ts.len(), udds.len());
    let mut lean = QuasiStatic::new(vehicle, None).unwrap();
    lean.run(&udds, &mut ());
    let counts = lean.kernel_counts();
    assert_eq!(counts.fast + counts.full, udds.len() as u64 - 1);
    assert!(counts.fast > 10 * counts.full, "the lean step takes most of UDDS: {counts:?}");
    assert_eq!(format!("{:?}", lean.state()), format!("{:?}", recorded.state()));
}
