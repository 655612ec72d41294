//! The energy audit closes for every preset on every built-in cycle (issue "Core": below 0.1 % of
//! battery energy), and the physical invariants hold on every step: losses never negative,
//! regeneration never creates energy, SOC never rises while discharging.
//!
//! The audit's own residual compares ledger terms the step computes; so the ledger is also
//! checked against quantities integrated here, independently of it (issue 14): the battery's
//! terminal, internal and loss energies as `Σ V·I·Δt`, `Σ OCV·I·Δt`, `Σ (OCV − V)·I·Δt` of the
//! recorded current and voltages, and the rolling and aerodynamic work in closed form from the
//! cycle's speeds and the vehicle file's coefficients (`(a + b·v̄)·m·g·v̄·Δt`, `½·ρ·C_d·A·v̄³·Δt`,
//! `(f0 + f1·v̄ + f2·v̄²)·v̄·Δt`, with `v̄` the mean of the step's end speeds), wherever the trace
//! is followed exactly.

use std::io::Write;

use tractive::cycle::DriveCycle;
use tractive::presets::VEHICLES;
use tractive::sim::{QuasiStatic, RunOptions, TimeSeries, run_quasi_static};
use tractive::vehicle::{RoadLoadConfig, RollingConfig, Vehicle};

/// The rolling and aerodynamic work of a vehicle that follows `cycle` exactly on the flat, J, in
/// closed form from the vehicle file's coefficients (not through the library's road load).
fn road_work_j(v: &Vehicle, cycle: &DriveCycle) -> (f64, f64) {
    let c = &v.config;
    let g = c.environment.gravity_mps2.unwrap_or(9.80665);
    let m = c.body.curb_mass_kg + c.body.payload_mass_kg;
    let rho = v.environment.air_density_kg_m3; // as configured or derived: tests/fasthabits.rs checks it
    let (t, s) = (cycle.time_s(), cycle.speed_mps());
    let (mut rolling, mut aero) = (0.0, 0.0);
    for k in 1..t.len() {
        let (dt, vm) = (t[k] - t[k - 1], 0.5 * (s[k] + s[k - 1]));
        if vm <= 0.0 {
            continue;
        }
        let (f_r, f_d) = match &c.road_load {
            RoadLoadConfig::Physical { drag_coefficient, frontal_area_m2, rolling, .. } => {
                let crr = match rolling {
                    RollingConfig::Constant { coefficient } => *coefficient,
                    RollingConfig::SpeedLinear { a, b_s_per_m } => a + b_s_per_m * vm,
                };
                (crr * m * g, 0.5 * rho * drag_coefficient * frontal_area_m2 * vm * vm)
            }
            RoadLoadConfig::CoastDown { f0_n, f1_n_per_mps, f2_n_per_mps2, .. } => {
                (f0_n + f1_n_per_mps * vm, f2_n_per_mps2 * vm * vm)
            }
        };
        rolling += f_r * vm * dt;
        aero += f_d * vm * dt;
    }
    (rolling, aero)
}

#[test]
fn the_ledger_equals_independently_integrated_battery_and_road_energies() {
    let kwh = 3.6e6;
    let mut road_checked = 0;
    for p in VEHICLES {
        let vehicle = Vehicle::load(p.name).unwrap();
        // The cycles as they are, and at 40 % of their speeds (which the slow presets follow).
        for (c, scale) in [("nedc", 1.0), ("udds", 1.0), ("wltc3b", 1.0), ("udds", 0.4), ("wltc3b", 0.4)] {
            let cycle = DriveCycle::builtin(c).unwrap().scaled(scale).unwrap();
            let out =
                run_quasi_static(&vehicle, &cycle, &RunOptions { record: true, ..RunOptions::default() })
                    .unwrap();
            let (s, ts) = (&out.summary, out.series.as_ref().unwrap());
            let col = |n: &str| ts.column(n).unwrap();
            let (t, i, v, ocv) =
                (col("time_s"), col("battery_current_a"), col("battery_voltage_v"), col("battery_ocv_v"));
            let (mut terminal, mut internal, mut loss) = (0.0, 0.0, 0.0);
            for k in 1..ts.len() {
                let dt = t[k] - t[k - 1];
                terminal += v[k] * i[k] * dt;
                internal += ocv[k] * i[k] * dt;
                loss += (ocv[k] - v[k]) * i[k] * dt;
            }
            let scale = s.battery_discharge_kwh * kwh;
            let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * scale;
            let name = format!("{} on {c} × {scale}", p.name);
            assert!(
                close(terminal, s.battery_net_kwh * kwh),
                "{name}: Σ V·I·Δt {terminal} J vs ledger {} kWh",
                s.battery_net_kwh
            );
            assert!(
                close(loss, s.losses_kwh["battery"] * kwh),
                "{name}: Σ (OCV − V)·I·Δt {loss} J vs {}",
                s.losses_kwh["battery"]
            );
            // First law from the recorded battery alone: Σ OCV·I·Δt = every loss + ΔE_kinetic + ΔE_potential.
            let accounted: f64 =
                s.losses_kwh.values().sum::<f64>() + s.kinetic_delta_kwh + s.potential_delta_kwh;
            assert!(
                close(internal, accounted * kwh),
                "{name}: Σ OCV·I·Δt {internal} J vs accounted {accounted} kWh"
            );
            if s.trace_miss_s == 0.0 {
                let (rolling, aero) = road_work_j(&vehicle, &cycle);
                let rel = |a: f64, b: f64| (a - b).abs() / b;
                assert!(
                    rel(s.losses_kwh["rolling_resistance"] * kwh, rolling) < 1e-9,
                    "{name}: rolling {} kWh vs {rolling} J",
                    s.losses_kwh["rolling_resistance"]
                );
                assert!(
                    rel(s.losses_kwh["aerodynamic"] * kwh, aero) < 1e-9,
                    "{name}: aero {} kWh vs {aero} J",
                    s.losses_kwh["aerodynamic"]
                );
                road_checked += 1;
            }
        }
    }
    assert!(road_checked >= 8, "only {road_checked} preset × cycle runs followed their trace");
}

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
        // Straight to stderr, past the test harness's capture, so the skip shows in every run.
        // US06 may not be committed (../shared/data/cycles/SOURCES.md: check-only, copied from a
        // repository, not from a regulation text or a registry).
        writeln!(std::io::stderr(), "SKIPPED us06_with_the_muev_misses_the_trace_but_completes: {path} (check-only data outside the repository) is absent").expect("stderr");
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
