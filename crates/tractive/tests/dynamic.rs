//! The dynamic (causal) mode: drivers follow the standard cycles, the energy audit closes with
//! stored energies included, and at steady state the dynamic answer equals the quasi-static one.

use tractive::cycle::DriveCycle;
use tractive::presets::VEHICLES;
use tractive::sim::{Dynamic, DynamicOptions, QuasiStatic, Summary};
use tractive::vehicle::Vehicle;

fn dynamic(vehicle: &Vehicle, cycle: &DriveCycle, dt: Option<f64>) -> Summary {
    let parts = vehicle.dynamic_parts().unwrap();
    let mut sim = Dynamic::new(vehicle.clone(), parts, None).unwrap();
    let dt = dt.unwrap_or(sim.recommended_dt_s()).min(sim.recommended_dt_s());
    sim.run(cycle, &DynamicOptions::new(dt, 1.0).unwrap(), &mut ()).unwrap();
    sim.summary(cycle)
}

/// A cycle holding `speed` from t = 0 for `seconds` (the vehicle starts at that speed).
fn cruise(speed: f64, seconds: usize) -> DriveCycle {
    let t: Vec<f64> = (0..=seconds).map(|k| k as f64).collect();
    let n = t.len();
    DriveCycle::new("cruise", t, vec![speed; n], vec![0.0; n]).unwrap()
}

#[test]
fn i3_follows_udds_and_nedc_and_the_audit_closes() {
    let i3 = Vehicle::load("bmw-i3").unwrap();
    for cycle in ["udds", "nedc"] {
        let s = dynamic(&i3, &DriveCycle::builtin(cycle).unwrap(), Some(0.01));
        let rms = s.speed_rms_error_mps.unwrap();
        let rev = s.pedal_reversals_per_min.unwrap();
        eprintln!(
            "bmw-i3 {cycle}: rms {rms:.3} m/s, reversals {rev:.2}/min, audit {:.2e}",
            s.audit_residual_fraction
        );
        assert!(rms < 0.3, "{cycle}: rms {rms}");
        // The cycle's own force sign changes set the floor (~1.8–2.4/min); limit cycling would be far more.
        assert!(rev < 5.0, "{cycle}: {rev} reversals/min");
        assert!(s.audit_residual_fraction < 5e-3, "{cycle}: audit {}", s.audit_residual_fraction);
    }
}

#[test]
fn every_preset_closes_the_audit_on_the_start_of_udds() {
    // The first 200 s of UDDS, every preset, its drive's own step (DC windings need < 1 ms).
    let udds = DriveCycle::builtin("udds").unwrap();
    let n = 201;
    let short = DriveCycle::new(
        "udds-200s",
        udds.time_s()[..n].to_vec(),
        udds.speed_mps()[..n].to_vec(),
        vec![0.0; n],
    )
    .unwrap();
    for p in VEHICLES {
        let v = Vehicle::load(p.name).unwrap();
        let s = dynamic(&v, &short, None);
        eprintln!(
            "{}: audit {:.2e}, rms {:.3}",
            p.name,
            s.audit_residual_fraction,
            s.speed_rms_error_mps.unwrap()
        );
        assert!(s.audit_residual_fraction < 5e-3, "{}: audit {}", p.name, s.audit_residual_fraction);
        for (k, l) in &s.losses_kwh {
            assert!(*l >= -1e-9, "{}: loss {k} = {l}", p.name);
        }
    }
}

// Every preset on every built-in cycle it can drive closes its audit in the dynamic mode: the
// release snapshot (`snapshot.rs`) holds it on the runs it makes anyway.

#[test]
fn steady_cruise_equals_the_quasi_static_answer() {
    for (name, speed) in [("bmw-i3", 20.0), ("muev", 8.0), ("parcar", 6.0), ("golf-cart", 5.0)] {
        let v = Vehicle::load(name).unwrap();
        let parts = v.dynamic_parts().unwrap();
        let mut sim = Dynamic::new(v.clone(), parts, None).unwrap();
        let dt = sim.recommended_dt_s();
        sim.run(&cruise(speed, 120), &DynamicOptions::new(dt, 1.0).unwrap(), &mut ()).unwrap();
        // One more step at steady state, recorded.
        let rec = *sim.step(speed, speed, speed, 0.0, dt).unwrap();
        let v_dyn = rec.speed_mps;
        assert!((v_dyn - speed).abs() < 1e-3, "{name}: {v_dyn} m/s");
        // The quasi-static mode at exactly that speed and the same SOC.
        let mut qs = QuasiStatic::new(v, Some(rec.soc)).unwrap();
        qs.reset_motion(0.0, v_dyn);
        let q = qs.step(v_dyn, 0.0, 1.0);
        let rel = |a: f64, b: f64| (a - b).abs() / b.abs();
        eprintln!(
            "{name}: motor torque {:.6} vs {:.6} N·m, electrical {:.4} vs {:.4} W, battery {:.4} vs {:.4} W",
            rec.motor_torque_nm,
            q.motor_torque_nm,
            rec.power_motor_electrical_w,
            q.power_motor_electrical_w,
            rec.power_battery_w,
            q.power_battery_w
        );
        assert!(rel(rec.motor_torque_nm, q.motor_torque_nm) < 1e-6, "{name}: torque");
        assert!(rel(rec.power_motor_electrical_w, q.power_motor_electrical_w) < 1e-6, "{name}: P_e");
        assert!(rel(rec.power_battery_w, q.power_battery_w) < 1e-6, "{name}: P_batt");
    }
}

#[test]
fn thevenin_and_supercapacitor_stores_close_the_audit_in_both_modes() {
    // The i3 with a 2-RC Thevenin cell (illustrative RC values), and the ELBA preset's supercapacitor.
    let text = tractive::presets::vehicle_toml("bmw-i3").unwrap();
    let text = text.replacen("model = \"rint\"", "model = \"thevenin_2rc\"", 1).replacen(
        "[battery.cell]\n",
        "[battery.cell]\nrc1_resistance_ohm = 0.0005\nrc1_capacitance_f = 20000.0\nrc2_resistance_ohm = 0.0005\nrc2_capacitance_f = 200000.0\n",
        1,
    );
    let thevenin = Vehicle::from_toml_str(&text, "i3 with a 2-RC cell", None).unwrap();
    assert!(thevenin.store.is_some());
    let elba = Vehicle::load("elba").unwrap();
    assert!(elba.store.is_some());
    let cycle = DriveCycle::builtin("euv-route").unwrap();
    for v in [thevenin, elba] {
        let s = dynamic(&v, &cycle, Some(0.01));
        eprintln!(
            "{}: audit {:.2e}, stored {:.3e} kWh, Wh/km {:.2}",
            v.name, s.audit_residual_fraction, s.stored_delta_kwh, s.battery_net_wh_per_km
        );
        assert!(s.audit_residual_fraction < 5e-3, "{}: {}", v.name, s.audit_residual_fraction);
        let q = tractive::sim::run_quasi_static(&v, &cycle, &tractive::sim::RunOptions::default())
            .unwrap()
            .summary;
        assert!(q.audit_residual_fraction < 1e-3);
        // The same energy within a few per cent (transients, driver).
        let rel = (s.battery_net_wh_per_km - q.battery_net_wh_per_km).abs() / q.battery_net_wh_per_km;
        assert!(
            rel < 0.05,
            "{}: dynamic {} vs quasi-static {} Wh/km",
            v.name,
            s.battery_net_wh_per_km,
            q.battery_net_wh_per_km
        );
    }
}

#[test]
fn adaptive_solvers_agree_with_the_fixed_step_rk4() {
    use tractive::sim::Solver;
    // The MUEV's DC drive over the first 60 s of UDDS: its windings are the stiff part.
    let udds = DriveCycle::builtin("udds").unwrap();
    let n = 61;
    let short = DriveCycle::new(
        "udds-60s",
        udds.time_s()[..n].to_vec(),
        udds.speed_mps()[..n].to_vec(),
        vec![0.0; n],
    )
    .unwrap();
    let v = Vehicle::load("muev").unwrap();
    let run = |solver: Solver| {
        let mut sim = Dynamic::new(v.clone(), v.dynamic_parts().unwrap(), None).unwrap();
        let dt = sim.recommended_dt_s();
        sim.run(&short, &DynamicOptions::new(dt, 1.0).unwrap().with_solver(solver).unwrap(), &mut ())
            .unwrap();
        sim.summary(&short)
    };
    let rk4 = run(Solver::Rk4);
    for solver in [Solver::Dopri5 { rtol: 1e-8 }, Solver::Rodas4 { rtol: 1e-8 }] {
        let s = run(solver);
        let rel = (s.battery_net_kwh - rk4.battery_net_kwh).abs() / rk4.battery_net_kwh;
        eprintln!(
            "{solver:?}: {:.9} kWh vs RK4 {:.9} kWh ({rel:.2e}), audit {:.2e}",
            s.battery_net_kwh, rk4.battery_net_kwh, s.audit_residual_fraction
        );
        assert!(rel < 1e-5, "{solver:?}: {rel}");
        assert!(s.audit_residual_fraction < 5e-3);
    }
}

/// A full-throttle launch from rest on `muev` under torque control (the preset's own drive): the
/// pack's 300 A discharge limit (`battery.max_discharge_current_a`, 000 §III.D.2) holds from the
/// first millisecond, while the field is still rising, and the steps at it are flagged. The 1 %
/// tolerance is the one-step-ahead limiter's prediction error (R_a(i_a) and the pack's sag move
/// within a control step). Before the fix the launch drew 554.6 A with no flag.
#[test]
fn muev_launch_holds_the_packs_current_limit_and_flags_it() {
    let (s, rows) = muev_full_throttle_launch(|dt| DynamicOptions::new(dt, dt).unwrap());
    assert_launch_holds_the_packs_limit(&s, &rows);
}

/// The MUEV at full throttle from rest for 3 s (open-loop pedals), run with the options
/// `options` gives for its recommended step; its summary and every step's record.
pub fn muev_full_throttle_launch(
    options: impl FnOnce(f64) -> DynamicOptions,
) -> (Summary, Vec<tractive::sim::StepRecord>) {
    use tractive::sim::{Recorder, StepRecord};
    struct Rows(Vec<StepRecord>);
    impl Recorder for Rows {
        fn record(&mut self, s: &StepRecord) {
            self.0.push(*s);
        }
    }
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("pedals.csv"), "time_s,throttle\n0,1\n3,1\n").unwrap();
    let text = tractive::presets::vehicle_toml("muev").unwrap().to_owned()
        + "\n[driver]\nmodel = \"open_loop\"\nfile = \"pedals.csv\"\n";
    let v = Vehicle::from_toml_str(&text, "muev launch", Some(dir.path())).unwrap();
    let cycle = DriveCycle::new("pedal", vec![0.0, 1.0, 2.0, 3.0], vec![0.0; 4], vec![0.0; 4]).unwrap();
    let mut sim = Dynamic::new(v.clone(), v.dynamic_parts().unwrap(), None).unwrap();
    let opts = options(sim.recommended_dt_s());
    let mut rows = Rows(Vec::new());
    sim.run(&cycle, &opts, &mut rows).unwrap();
    (sim.summary(&cycle), rows.0)
}

/// The launch's checks: the pack's 300 A limit holds within the limiter's 1 %, every step above
/// it is flagged, and the launch is battery-limited throughout.
pub fn assert_launch_holds_the_packs_limit(s: &Summary, rows: &[tractive::sim::StepRecord]) {
    use tractive::sim::Limits;
    let limit_a = 300.0;
    eprintln!(
        "muev launch: peak {:.1} A, battery-limited {:.3} s, audit {:.2e}",
        s.peak_discharge_current_a, s.battery_limited_s, s.audit_residual_fraction
    );
    assert!(s.peak_discharge_current_a <= limit_a * 1.01, "peak {} A", s.peak_discharge_current_a);
    for r in rows {
        if r.battery_current_a > limit_a {
            assert!(
                r.limits.contains(Limits::BATTERY),
                "t = {} s: {} A unflagged",
                r.time_s,
                r.battery_current_a
            );
        }
    }
    // The references are backed off to the pack's power while the field rises, then the pack is
    // held at its current limit.
    assert!(s.battery_limited_s > 2.5, "{}", s.battery_limited_s);
}
