//! The roller rig (document 002): the `elba-rig` preset against 002's own figures, the emulation
//! controller, the speed sensor, the plan, and bad rig files. Expected values come from 002's
//! printed numbers or from closed forms written out here, never from the code under test.

use tractive::cycle::DriveCycle;
use tractive::error::LoadError;
use tractive::rig::{Emulation, EmulationInputs, PlanOptions, Rig, SpeedEstimator, plan};
use tractive::vehicle::Vehicle;

/// 002's identified figures, typed from the document.
const K_T: f64 = 0.1286; // §4.1.3
const N_M2R: f64 = 24.0 / 11.0; // §3.3.5
const J_ALL: f64 = 0.006851; // §4.1.5 eq. 26
const TC: f64 = 0.1086; // Table 2, positive direction
const DM: f64 = 8.362e-4; // Table 2

fn rig() -> Rig {
    Rig::load("elba-rig").unwrap()
}

fn near(x: f64, want: f64, rel: f64) -> bool {
    (x - want).abs() <= rel * want.abs()
}

/// 002 §4.3: the roller radius behind "at 15 A … 63.2891 N".
fn r_roller() -> f64 {
    K_T * 15.0 * N_M2R / 63.2891
}

#[test]
fn the_002_capability_figures_follow_from_the_preset() {
    let r = rig();
    assert!(near(r.chain_ratio, N_M2R, 1e-12));
    assert!(near(r.inertia_at_motor_kgm2(), J_ALL, 1e-4), "{}", r.inertia_at_motor_kgm2());
    // 002 §4.3: 1.25 m/s² with m_e = 230 kg → 287.5 N → 8.76 N·m → 68.14 A.
    let f = 230.0 * 1.25;
    assert!(near(f, 287.5, 1e-12));
    let t = r.torque_for_force_nm(f);
    assert!(near(t, 8.76, 0.005), "{t} N·m");
    let i = r.current_for_force_a(f);
    assert!(near(i, 68.1, 0.005), "{i} A");
    // The ±15 A driver: 63.29 N; the rated 26.7 A: K_T·26.7/r_eq (002 prints 122.65 N; its own
    // K_T and r_eq give 112.65 N — the README says why).
    assert!(near(r.force_for_current_n(r.driver.current_limit_a), 63.29, 0.005));
    let rated = K_T * 26.7 * N_M2R / r_roller();
    assert!(near(rated, 112.65, 0.001), "{rated}");
    assert!(near(r.force_for_current_n(r.rated_current_a), rated, 1e-4));
}

#[test]
fn the_controller_splits_the_1_25_mps2_step_and_the_driver_caps_it_at_63_29_n() {
    let r = rig();
    let elba = Vehicle::load("elba").unwrap();
    let e = Emulation::new(&r, elba.road_load, 230.0).unwrap();
    let v = 10.0 / 3.6; // 002 Figure 31: the 10 km/h step
    let c =
        e.command(&EmulationInputs { time_s: 2.5, speed_mps: v, acceleration_mps2: 1.25, grade_rad: 0.0 });
    assert!(near(c.forces.inertia_n, 287.5, 1e-9));
    assert!(near(r.current_for_force_a(c.forces.inertia_n), 68.1, 0.005));
    // The rig's own rotating mass J_all/r_eq² is accelerated by the wheel anyway.
    let r_eq = r_roller() / N_M2R;
    let m_rig = J_ALL / (r_eq * r_eq);
    assert!(
        near(c.forces.rig_inertia_n, -m_rig * 1.25, 1e-3),
        "{} vs {}",
        c.forces.rig_inertia_n,
        -m_rig * 1.25
    );
    let w = v / r_eq;
    let friction_n = (TC + DM * w) / r_eq;
    assert!(near(-c.forces.rig_friction_n, friction_n, 1e-4));
    // The demand is far beyond ±15 A: clamped, flagged, and the force is 002's 63.29 N.
    assert!(c.current_demand_a < -60.0, "a resisting force is a negative current: {}", c.current_demand_a);
    assert_eq!(c.current_ref_a, -15.0);
    assert!(near(c.applied_force_n, 63.29, 0.005), "{}", c.applied_force_n);
    let s = c.saturation.expect("flagged");
    assert_eq!(s.time_s, 2.5);
    assert!(near(s.excess_a, -c.current_demand_a - 15.0, 1e-12));
    assert!(near(s.force_shortfall_n, c.motor_force_n - 63.2891, 1e-3));
    // 002 Table 1: −15 A is a 10 % duty.
    assert!(near(c.pwm_duty, 0.10, 1e-12));
}

#[test]
fn a_constant_speed_point_needs_road_load_over_kt_n_by_r_less_friction() {
    let r = rig();
    let elba = Vehicle::load("elba").unwrap();
    let e = Emulation::new(&r, elba.road_load, 230.0).unwrap();
    for kmh in [5.0, 10.0, 20.0, 30.0] {
        let v: f64 = kmh / 3.6;
        let c =
            e.command(&EmulationInputs { time_s: 0.0, speed_mps: v, acceleration_mps2: 0.0, grade_rad: 0.0 });
        // The elba preset: C_rr = 0.002, m = 178 kg, C_d·A = 0.3 m², ISA air, standard gravity;
        // three of four wheels are emulated (002 §3.5).
        let road = 0.75 * 0.002 * 178.0 * 9.80665 + 0.5 * 1.225 * 0.3 * 1.0 * v * v;
        let r_eq = r_roller() / N_M2R;
        let w = v / r_eq;
        // Resisting is negative current; the rig's friction already resists, so it adds back.
        let want = -road / (K_T * N_M2R / r_roller()) + (TC + DM * w) / K_T;
        assert!(
            (c.current_ref_a - want).abs() < 1e-4 * want.abs().max(1.0),
            "{kmh} km/h: {} vs {want}",
            c.current_ref_a
        );
        assert!(c.saturation.is_none());
    }
}

#[test]
fn the_miscounted_sprocket_over_reads_the_roller_distance_by_9_1_percent() {
    let good = rig();
    let text = tractive::presets::rig_toml("elba-rig")
        .unwrap()
        .replace("motor_sprocket_teeth = 11", "motor_sprocket_teeth = 12");
    let bad = Rig::from_toml_str(&text, "miscounted").unwrap();
    assert_eq!(bad.chain_ratio, 2.0);
    // 002 §4.1.1: the wheel moved 250.6358 m; the encoder turned by x/r_eq with the true chain.
    let x = 250.6358;
    let theta = x / (r_roller() / N_M2R);
    let read = bad.roller_distance_m(theta);
    assert!(near(read / x - 1.0, 24.0 / 22.0 - 1.0, 1e-4), "{}", read / x - 1.0);
    assert!(near(good.roller_distance_m(theta), x, 1e-4));
    // The same through the sensor over one period.
    let s = SpeedEstimator::new(&bad);
    let (_, m) = s.sample(&s.at_rest(0.0), theta);
    assert!(near(m.distance_m / x - 1.0, 1.0 / 11.0, 1e-4));
}

#[test]
fn the_fir_estimate_reads_a_ramp_exactly_once_filled_and_lags_a_step() {
    let r = rig();
    let s = SpeedEstimator::new(&r);
    let r_eq = r.equivalent_radius_m();
    let (a, period) = (0.8, 0.1);
    let mut x = s.at_rest(0.0);
    let mut est = Vec::new();
    for k in 1..=10 {
        let t = k as f64 * period;
        let (nx, e) = s.sample(&x, 0.5 * a * t * t / r_eq);
        x = nx;
        est.push(e);
    }
    // The encoder speed is the mean over each period: a·(t_k − T/2).
    assert!(near(est[9].speed_mps, a * (1.0 - 0.05), 1e-9));
    // Four equal taps: the k-th sample sees min(k, 4)/4 of the ramp's slope (the first difference
    // includes the start from rest at half a period's mean speed).
    assert!(near(est[0].acceleration_mps2, 0.25 * a * 0.5, 1e-9), "{}", est[0].acceleration_mps2);
    for e in &est[4..] {
        assert!(near(e.acceleration_mps2, a, 1e-9), "{}", e.acceleration_mps2);
    }
}

#[test]
fn the_pwm_and_feedback_maps_are_002_table_1() {
    let d = rig().driver;
    assert!(near(d.pwm.signal_for(15.0), 0.9, 1e-12));
    assert!(near(d.pwm.signal_for(0.0), 0.5, 1e-12));
    assert!(d.analog_feedback.current_for(1.65).abs() < 1e-12);
    assert!(near(d.analog_feedback.current_for(3.3), 15.0, 1e-12));
    assert!(near(d.max_speed_radps, 3917.0 * std::f64::consts::PI / 30.0, 1e-12));
}

#[test]
fn udds_at_a_third_with_100_kg_stays_within_15_a_and_at_full_scale_with_230_kg_does_not() {
    let (elba, r) = (Vehicle::load("elba").unwrap(), rig());
    let udds = DriveCycle::builtin("udds").unwrap();
    let third = udds.scaled(1.0 / 3.0).unwrap();
    let p = plan(&elba, &r, &third, &PlanOptions { emulated_mass_kg: Some(100.0), ..Default::default() })
        .unwrap();
    let s = &p.summary;
    assert_eq!(s.saturated_time_fraction, 0.0, "peak {} A", s.peak_current_a);
    assert_eq!(s.saturation_count, 0);
    assert!(s.peak_current_a < 15.0);
    // UDDS's hardest acceleration is 1.48 m/s² (EPA); at a third, 100 kg needs about 49 N of it.
    assert!(
        near(s.peak_force_by_cause_n.inertia, 100.0 * 1.475_2 / 3.0, 0.01),
        "{}",
        s.peak_force_by_cause_n.inertia
    );
    let full =
        plan(&elba, &r, &udds, &PlanOptions { emulated_mass_kg: Some(230.0), ..Default::default() }).unwrap();
    let s = &full.summary;
    assert!(s.saturated_time_fraction > 0.05, "{}", s.saturated_time_fraction);
    assert!(s.saturation_count > 10);
    assert!(s.peak_current_a > 68.0, "{}", s.peak_current_a);
    let shares: Vec<f64> = s.levels.iter().map(|l| l.time_fraction).collect();
    assert!(shares[0] > shares[1] && shares[1] > shares[2], "{shares:?}");
    assert!(near(s.levels[0].time_fraction, s.saturated_time_fraction, 1e-12));
    assert!(s.over_speed_time_fraction > 0.0, "full-scale UDDS runs the motor past 3917 rpm");
}

#[test]
fn a_steady_hold_gives_its_current_as_peak_rms_and_the_ratings_with_margin() {
    let (elba, r) = (Vehicle::load("elba").unwrap(), rig());
    let v: f64 = 10.0 / 3.6;
    let t: Vec<f64> = (0..=120).map(f64::from).collect();
    let hold = DriveCycle::flat("hold", t.clone(), vec![v; t.len()]).unwrap();
    let p = plan(&elba, &r, &hold, &PlanOptions::default()).unwrap();
    let road = 0.75 * 0.002 * 178.0 * 9.80665 + 0.5 * 1.225 * 0.3 * v * v;
    let r_eq = r_roller() / N_M2R;
    // Friction beyond the road load: the motor must push (positive current).
    let i = ((TC + DM * v / r_eq) - road * r_eq) / K_T;
    assert!(i > 0.3);
    let s = &p.summary;
    assert!(near(s.peak_current_a, i, 1e-4), "{} vs {i}", s.peak_current_a);
    assert!(near(s.rms_current_a, i, 1e-4));
    for w in &s.windows {
        assert!(near(w.peak_rms_a, i, 1e-4), "{w:?}");
    }
    assert_eq!(s.recommended_peak_a, (i * 1.2).ceil());
    assert_eq!(s.recommended_continuous_a, (i * 1.2).ceil());
    assert!(near(s.energy_by_cause_wh.aero, 0.5 * 1.225 * 0.3 * v * v * v * 120.0 / 3600.0, 1e-9));
    assert_eq!(s.saturated_time_fraction, 0.0);
}

#[test]
fn a_windowed_rms_sees_a_burst_the_cycle_rms_averages_away() {
    // 10 s at 0.1 m/s², 50 s at 1 m/s, a 10 s stop, 10 s at rest, 50 kg emulated: the 10 s
    // window finds the stop; the 60 s window and the whole-cycle RMS dilute it.
    let (elba, r) = (Vehicle::load("elba").unwrap(), rig());
    let mut t = Vec::new();
    let mut v = Vec::new();
    for k in 0..=80 {
        let tk = f64::from(k);
        t.push(tk);
        v.push(if tk <= 10.0 {
            0.1 * tk
        } else if tk <= 60.0 {
            1.0
        } else if tk <= 70.0 {
            1.0 - 0.1 * (tk - 60.0)
        } else {
            0.0
        });
    }
    let c = DriveCycle::flat("burst", t, v).unwrap();
    let p = plan(&elba, &r, &c, &PlanOptions { emulated_mass_kg: Some(50.0), ..Default::default() }).unwrap();
    let s = &p.summary;
    let w10 = s.windows.iter().find(|w| w.window_s == 10.0).unwrap();
    let w60 = s.windows.iter().find(|w| w.window_s == 60.0).unwrap();
    // The worst 10 s is the stop (60–70 s, a = −0.1 m/s²): there the rig's friction and the
    // inertia both push the motor to drive the roller. Each 1 s interval at its mean speed:
    // F_m = ¾·C_rr·m·g + ½ρC_dA·v² + (m_e − m_rig)·a − (T_c·tanh(ω/1 rad/s) + d_m·ω)/r_eq.
    let r_eq = r_roller() / N_M2R;
    let m_rig = J_ALL / (r_eq * r_eq);
    let sq: f64 = (0..10)
        .map(|k| {
            let v = 0.95 - 0.1 * f64::from(k);
            let w = v / r_eq;
            let f = 0.75 * 0.002 * 178.0 * 9.80665 + 0.5 * 1.225 * 0.3 * v * v + (50.0 - m_rig) * -0.1
                - (TC * w.tanh() + DM * w) / r_eq;
            let i = -f * r_eq / K_T;
            i * i
        })
        .sum();
    let want = (sq / 10.0).sqrt();
    assert!(near(w10.peak_rms_a, want, 1e-3), "{w10:?} vs {want}");
    assert_eq!(w10.at_s, 70.0);
    assert!(w60.peak_rms_a < w10.peak_rms_a);
    assert!(s.rms_current_a < w60.peak_rms_a);
}

fn bad(text: &str) -> String {
    match Rig::from_toml_str(text, "bad.toml") {
        Ok(_) => panic!("accepted"),
        Err(e) => e.to_string(),
    }
}

fn preset() -> String {
    tractive::presets::rig_toml("elba-rig").unwrap().to_owned()
}

#[test]
fn bad_rig_files_name_the_file_line_key_and_allowed_range() {
    // Out of range: file, line of the key, the key, the allowed range.
    let e = bad(&preset().replace("current_limit_a = 15.0", "current_limit_a = -15.0"));
    let line = preset().lines().position(|l| l.starts_with("current_limit_a")).unwrap() + 1;
    assert!(e.starts_with(&format!("bad.toml:{line}: ")), "{e}");
    assert!(e.contains("`driver.current_limit_a` = -15") && e.contains("allowed: [0.001, 100000]"), "{e}");
    // Unknown key: refused with its line and column.
    let e = bad(&preset().replace("[chain]\n", "[chain]\nlink_pitch_mm = 8\n"));
    let line = preset().lines().position(|l| l == "[chain]").unwrap() + 2;
    assert!(e.starts_with(&format!("bad.toml:{line}:1: ")) && e.contains("link_pitch_mm"), "{e}");
    // Syntax.
    let e = bad("name = \"x\n");
    assert!(e.starts_with("bad.toml:1:"), "{e}");
    // Missing section.
    let e = bad(&preset().replace("[contact]", "[contactx]"));
    assert!(e.contains("contact"), "{e}");
    // Empty.
    assert!(bad("  \n").contains("the file is empty"));
    // Wrong motor model.
    let p = preset();
    let (head, rest) = p.split_at(p.find("[motor]").unwrap());
    let tail = &rest[rest.find("[motor_rating]").unwrap()..];
    let map_motor = "[motor]\nmodel = \"constant_efficiency\"\nmax_torque_nm = 9.0\nmax_power_w = 1000.0\nmax_speed_rpm = 3000.0\nrotor_inertia_kgm2 = 0.006\nefficiency = 0.8\n\n";
    let e = bad(&format!("{head}{map_motor}{tail}"));
    let line = head.lines().count() + 2;
    assert!(
        e.starts_with(&format!("bad.toml:{line}: "))
            && e.contains("`motor.model`")
            && e.contains("permanent_magnet_dc"),
        "{e}"
    );
    // A companion key missing.
    let e = bad(&preset().replace("roller_sprocket_teeth = 24", ""));
    assert!(
        e.contains("`chain.roller_sprocket_teeth`") && e.contains("required with motor_sprocket_teeth"),
        "{e}"
    );
    // Both ways of giving the chain.
    let e = bad(&preset().replace("[chain]\n", "[chain]\nratio = 2.0\n"));
    assert!(e.contains("`chain.ratio`"), "{e}");
    // FIR taps that do not sum to 1.
    let e = bad(&preset().replace("[0.25, 0.25, 0.25, 0.25]", "[0.25, 0.25, 0.25]"));
    assert!(e.contains("`speed_sensor.acceleration_fir_taps` = 0.75") && e.contains("summing to 1"), "{e}");
    // A PWM map that cannot express the limit.
    let e = bad(&preset()
        .replace("current_high_a = 15.0\n\n[driver.analog", "current_high_a = 10.0\n\n[driver.analog"));
    assert!(e.contains("`driver.pwm`") && e.contains("does not reach the ±15 A"), "{e}");
    // A duty outside [0, 1].
    let e = bad(&preset().replace("signal_high = 0.90", "signal_high = 1.2"));
    assert!(e.contains("`driver.pwm.signal_high` = 1.2") && e.contains("[0, 1]"), "{e}");
    // Hollow cylinder bore beyond the roller.
    let e = bad(&preset().replace(
        "model = \"given\"\ninertia_kgm2 = 3.8987e-3",
        "model = \"hollow_cylinder\"\nmass_kg = 2.0\ninner_radius_m = 0.07",
    ));
    assert!(
        e.contains("`roller.inertia.inner_radius_m` = 0.07") && e.contains("below roller.radius_m"),
        "{e}"
    );
    // More wheels on the rollers than the vehicle has.
    let e = bad(&preset().replace("wheels_on_rollers = 1", "wheels_on_rollers = 5"));
    assert!(e.contains("`contact.wheels_on_rollers` = 5") && e.contains("[1, 4]"), "{e}");
    // An unknown preset.
    assert!(matches!(Rig::load("no-such-rig"), Err(LoadError::Io { .. })));
    assert!(Rig::load("no-such-rig").unwrap_err().to_string().contains("elba-rig"));
}

#[test]
fn a_hollow_cylinder_roller_is_half_m_ro2_plus_ri2() {
    let text = preset().replace(
        "model = \"given\"\ninertia_kgm2 = 3.8987e-3",
        "model = \"hollow_cylinder\"\nmass_kg = 2.0\ninner_radius_m = 0.05",
    );
    let r = Rig::from_toml_str(&text, "x").unwrap();
    assert!(near(r.roller_inertia_kgm2, 0.5 * 2.0 * (0.0665f64.powi(2) + 0.05f64.powi(2)), 1e-12));
}
