//! The energy audit closes for every preset on every built-in cycle (issue "Core": below 0.1 % of
//! battery energy), and the physical invariants hold on every step: losses never negative,
//! regeneration never creates energy, SOC never rises while discharging.

use tractive::cycle::DriveCycle;
use tractive::presets::VEHICLES;
use tractive::sim::{QuasiStatic, RunOptions, TimeSeries, run_quasi_static};
use tractive::vehicle::Vehicle;

#[test]
fn audit_closes_for_every_preset_and_cycle() {
    for p in VEHICLES {
        let vehicle = Vehicle::load(p.name).unwrap();
        for c in DriveCycle::builtins() {
            let cycle = DriveCycle::builtin(c.name).unwrap();
            let out = run_quasi_static(&vehicle, &cycle, &RunOptions::default()).unwrap();
            let s = &out.summary;
            assert!(
                s.audit_residual_fraction < 1e-3,
                "{} on {}: residual {}",
                p.name,
                c.name,
                s.audit_residual_fraction
            );
            assert!(
                s.battery_net_wh_per_km.is_finite() && s.battery_net_wh_per_km > 0.0,
                "{} {}",
                p.name,
                c.name
            );
            for (k, v) in &s.losses_kwh {
                assert!(*v >= -1e-12, "{} on {}: loss {k} = {v}", p.name, c.name);
            }
        }
    }
}

#[test]
fn step_invariants_hold_on_every_sample() {
    for p in VEHICLES {
        let vehicle = Vehicle::load(p.name).unwrap();
        let cycle = DriveCycle::builtin("wltc3b").unwrap();
        let mut sim = QuasiStatic::new(vehicle, None).unwrap();
        let mut ts = TimeSeries::default();
        sim.run(&cycle, &mut ts);
        let col = |n: &str| ts.column(n).unwrap();
        let (shaft, elec, dc) =
            (col("power_motor_shaft_w"), col("power_motor_electrical_w"), col("power_dc_bus_w"));
        let (i, soc, brake) = (col("battery_current_a"), col("soc"), col("power_friction_brake_w"));
        for k in 1..ts.len() {
            assert!(elec[k] - shaft[k] >= -1e-9, "{}: motor loss < 0 at {k}", p.name);
            assert!(dc[k] - elec[k] >= -1e-9, "{}: converter loss < 0 at {k}", p.name);
            assert!(brake[k] >= -1e-9, "{}: brakes create energy at {k}", p.name);
            if shaft[k] < 0.0 {
                // Regeneration returns less than the shaft gives.
                assert!(-dc[k] <= -shaft[k] + 1e-9, "{}: regen creates energy at {k}", p.name);
            }
            if i[k] > 0.0 {
                assert!(soc[k] <= soc[k - 1], "{}: SOC rose while discharging at {k}", p.name);
            }
            for (sig, c) in ts.columns() {
                assert!(c[k].is_finite(), "{}: {} not finite at {k}", p.name, sig.name);
            }
        }
    }
}

#[test]
fn us06_with_the_muev_misses_the_trace_but_completes() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/data/cycles/us06.csv");
    if !std::path::Path::new(path).exists() {
        eprintln!("skipped: {path} is check-only data outside the repository and is absent here");
        return;
    }
    let cycle = DriveCycle::from_csv_path(std::path::Path::new(path)).unwrap();
    let vehicle = Vehicle::load("muev").unwrap();
    let out =
        run_quasi_static(&vehicle, &cycle, &RunOptions { record: true, ..RunOptions::default() }).unwrap();
    let s = &out.summary;
    assert!(s.trace_miss_s > 60.0, "the MUEV cannot follow US06: {} s missed", s.trace_miss_s);
    assert!(s.trace_miss_max_mps > 5.0, "{}", s.trace_miss_max_mps);
    assert!(s.distance_km < s.cycle_distance_km);
    assert!(s.audit_residual_fraction < 1e-3, "{}", s.audit_residual_fraction);
}

#[test]
fn a_demand_beyond_the_battery_is_limited_and_recorded() {
    // The i3 with a tiny pack: the motor could, the battery cannot.
    let mut cfg = Vehicle::load("bmw-i3").unwrap().config;
    cfg.battery.max_discharge_current_a = 20.0;
    let vehicle = Vehicle::from_config(&cfg, None).unwrap();
    let cycle = DriveCycle::builtin("wltc3b").unwrap();
    let out =
        run_quasi_static(&vehicle, &cycle, &RunOptions { record: true, ..RunOptions::default() }).unwrap();
    let s = &out.summary;
    assert!(s.battery_limited_s > 0.0);
    assert!(s.peak_discharge_current_a <= 20.0 + 1e-6, "{}", s.peak_discharge_current_a);
    assert!(s.trace_miss_s > 0.0);
    assert!(s.audit_residual_fraction < 1e-3);
}
