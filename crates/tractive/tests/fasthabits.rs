//! The FASTSim-habit options (issue 14), each against a closed form, in both modes where the mode
//! has the component: the adhesion limit, the small-angle grade force, the air density from
//! temperature and altitude, the SOC-tapered charge limit, the efficiency curve over the fraction
//! of peak power and the round-trip-efficiency battery.

use tractive::battery::{BatteryLimit, BatteryModel, ChargeTaperConfig};
use tractive::cycle::DriveCycle;
use tractive::machines::{CurveConfig, EfficiencyCurveConfig, MotorConfig};
use tractive::sim::{Dynamic, DynamicOptions, Limits, QuasiStatic, Summary, TimeSeries};
use tractive::vehicle::{AdhesionConfig, AirConfig, GradeForce, RoadLoadConfig, Vehicle, VehicleConfig};

const G: f64 = 9.80665;

fn i3() -> VehicleConfig {
    Vehicle::load("bmw-i3").unwrap().config
}

fn build(c: &VehicleConfig) -> Vehicle {
    Vehicle::from_config(c, None).unwrap()
}

fn test_mass_kg(c: &VehicleConfig) -> f64 {
    c.body.curb_mass_kg + c.body.payload_mass_kg
}

/// `speed(t)` sampled at 1 Hz for `seconds`, on a constant grade `grade` (a fraction, tan θ).
fn trace(seconds: usize, grade: f64, speed: impl Fn(f64) -> f64) -> DriveCycle {
    let t: Vec<f64> = (0..=seconds).map(|k| k as f64).collect();
    let v = t.iter().map(|&t| speed(t)).collect();
    let n = t.len();
    DriveCycle::new("trace", t, v, vec![grade.atan(); n]).unwrap()
}

fn quasi_static(v: &Vehicle, cycle: &DriveCycle) -> (Summary, TimeSeries) {
    let mut sim = QuasiStatic::new(v.clone(), None).unwrap();
    let mut ts = TimeSeries::default();
    sim.run(cycle, &mut ts);
    (Summary::new(&sim, cycle, None), ts)
}

fn dynamic(v: &Vehicle, cycle: &DriveCycle) -> (Summary, TimeSeries) {
    let parts = v.dynamic_parts().unwrap();
    let mut sim = Dynamic::new(v.clone(), parts, None).unwrap();
    let dt = sim.recommended_dt_s().min(0.01);
    let mut ts = TimeSeries::dynamic(cycle.len() * 10);
    sim.run(cycle, &DynamicOptions::new(dt, 0.1).unwrap(), &mut ts).unwrap();
    (sim.summary(cycle), ts)
}

fn flagged(ts: &TimeSeries, k: usize, l: Limits) -> bool {
    Limits::from_bits(ts.column("limits").unwrap()[k] as u8).contains(l)
}

fn with_adhesion(mu: f64, phi: f64) -> VehicleConfig {
    let mut c = i3();
    c.adhesion = Some(AdhesionConfig { friction_coefficient: mu, driven_axle_mass_fraction: phi });
    c
}

#[test]
fn adhesion_caps_the_quasi_static_wheel_force_at_mu_phi_m_g() {
    // 6 m/s² asked for 5 s: far above μ = 0.2 on a half-loaded driven axle (0.98 m/s²).
    let cycle = trace(10, 0.0, |t| 6.0 * t.min(5.0));
    let c = with_adhesion(0.2, 0.5);
    let f_adh = 0.2 * 0.5 * test_mass_kg(&c) * G;
    let (s, ts) = quasi_static(&build(&c), &cycle);
    let f = ts.column("force_wheel_n").unwrap();
    let mut capped = 0;
    for (k, &fk) in f.iter().enumerate().skip(1) {
        assert!(fk <= f_adh * (1.0 + 1e-9), "row {k}: {fk} N above F_adh = {f_adh} N");
        if flagged(&ts, k, Limits::ADHESION) {
            capped += 1;
            assert!((fk / f_adh - 1.0).abs() < 1e-6, "row {k}: {fk} N, F_adh {f_adh} N");
        }
    }
    assert!(capped >= 5, "{capped} rows at the adhesion limit");
    assert!(s.trace_miss_s > 0.0);
    assert!(s.audit_residual_fraction < 1e-9, "{}", s.audit_residual_fraction);
    // Without [adhesion] the same demand passes μ·φ·m·g (the check above can fail).
    let (_, free) = quasi_static(&build(&i3()), &cycle);
    assert!(free.column("force_wheel_n").unwrap()[1] > 1.5 * f_adh);
}

#[test]
fn adhesion_bounds_regenerative_braking_and_the_brakes_take_the_rest() {
    // From 25 m/s to rest at 5 m/s²: regen is held at F_adh, friction brakes take the rest.
    let cycle = trace(8, 0.0, |t| (25.0 - 5.0 * t).max(0.0));
    let c = with_adhesion(0.2, 0.5);
    let f_adh = 0.2 * 0.5 * test_mass_kg(&c) * G;
    let v = build(&c);
    let mut sim = QuasiStatic::new(v.clone(), None).unwrap();
    sim.reset_motion(0.0, 25.0);
    let rec = sim.step(20.0, 0.0, 1.0);
    assert!(rec.limits.contains(Limits::ADHESION));
    // Powertrain wheel force = wheel force − friction brake force = −F_adh.
    let f_pt = rec.force_wheel_n - rec.force_friction_brake_n;
    assert!((f_pt / -f_adh - 1.0).abs() < 1e-9, "{f_pt} N vs −{f_adh} N");
    let (s, _) = quasi_static(&v, &cycle);
    assert!(s.audit_residual_fraction < 1e-9);
}

#[test]
fn adhesion_holds_the_dynamic_drive_at_the_traction_controller_torque() {
    let cycle = trace(6, 0.0, |t| 6.0 * t);
    let c = with_adhesion(0.2, 0.5);
    let v = build(&c);
    let f_adh = 0.2 * 0.5 * test_mass_kg(&c) * G;
    let t_adh = f_adh * v.body.wheel_radius_m / (v.driveline.gear_ratio * v.driveline.efficiency_motoring);
    let (s, ts) = dynamic(&v, &cycle);
    let (torque, speed, time) = (
        ts.column("motor_torque_nm").unwrap(),
        ts.column("speed_mps").unwrap(),
        ts.column("time_s").unwrap(),
    );
    let mut capped = 0;
    for k in 1..ts.len() {
        assert!(torque[k] <= t_adh * (1.0 + 1e-3), "t = {}: {} N·m above {t_adh}", time[k], torque[k]);
        capped += usize::from(flagged(&ts, k, Limits::ADHESION));
    }
    assert!(capped > 10, "{capped} rows flagged");
    // Between 2 s and 5 s the vehicle accelerates at (F_adh − F_road)/m_e (road load at the mean speed).
    let (k2, k5) = (
        time.iter().position(|&t| t >= 2.0 - 1e-9).unwrap(),
        time.iter().position(|&t| t >= 5.0 - 1e-9).unwrap(),
    );
    let a = (speed[k5] - speed[k2]) / (time[k5] - time[k2]);
    let f_road = v.road_load.forces(0.5 * (speed[k2] + speed[k5]), 0.0).total_n();
    let a_expected = (f_adh - f_road) / v.body.equivalent_mass_kg;
    assert!((a / a_expected - 1.0).abs() < 0.02, "{a} m/s² vs {a_expected}");
    assert!(s.audit_residual_fraction < 5e-3, "{}", s.audit_residual_fraction);
}

fn set_grade_force(c: &mut VehicleConfig, form: GradeForce) {
    match &mut c.road_load {
        RoadLoadConfig::Physical { grade_force, .. } | RoadLoadConfig::CoastDown { grade_force, .. } => {
            *grade_force = form
        }
    }
}

#[test]
fn small_angle_grade_work_is_m_g_grade_distance_in_both_modes() {
    let cycle = trace(60, 0.10, |_| 15.0);
    let mut c = i3();
    let m = test_mass_kg(&c);
    let exact = build(&c);
    set_grade_force(&mut c, GradeForce::SmallAngle);
    let small = build(&c);
    for (mode, run) in [
        ("quasi-static", quasi_static as fn(&Vehicle, &DriveCycle) -> (Summary, TimeSeries)),
        ("dynamic", dynamic),
    ] {
        let (s_small, _) = run(&small, &cycle);
        let (s_exact, _) = run(&exact, &cycle);
        let d_m = s_small.distance_km * 1000.0;
        let e_small = s_small.potential_delta_kwh * 3.6e6;
        // ΔE_p = m·g·G·d (small angle), m·g·sin(atan G)·d (exact).
        assert!((e_small / (m * G * 0.10 * d_m) - 1.0).abs() < 1e-4, "{mode}: {e_small} J");
        let e_exact = s_exact.potential_delta_kwh * 3.6e6 / (s_exact.distance_km * 1000.0);
        assert!((e_exact / (m * G * 0.10 / 1.01_f64.sqrt()) - 1.0).abs() < 1e-4, "{mode}: {e_exact} J/m");
        assert!(s_small.audit_residual_fraction < 5e-3, "{mode}");
    }
}

#[test]
fn air_density_from_temperature_and_altitude_scales_the_aero_work() {
    // ISA (ISO 2533) at 2000 m geopotential altitude and its 2.0 °C: ρ = 1.0065 kg/m³ (to the
    // table's 5e-5 kg/m³, so a 1e-4 relative tolerance).
    let mut c = i3();
    let sea = build(&c);
    c.environment.air = Some(AirConfig { temperature_c: 2.0, altitude_m: 2000.0 });
    let high = build(&c);
    let ratio = 1.0065 / 1.225;
    let nedc = DriveCycle::builtin("nedc").unwrap();
    let aero = |s: &Summary| s.losses_kwh["aerodynamic"];
    let (q_sea, _) = quasi_static(&sea, &nedc);
    let (q_high, _) = quasi_static(&high, &nedc);
    assert!((aero(&q_high) / aero(&q_sea) / ratio - 1.0).abs() < 1e-4, "{} {}", aero(&q_high), aero(&q_sea));
    // Dynamic: a steady cruise (the driver's small speed error is well below 1e-3 of v³).
    let cruise = trace(30, 0.0, |_| 25.0);
    let (d_sea, _) = dynamic(&sea, &cruise);
    let (d_high, _) = dynamic(&high, &cruise);
    assert!((aero(&d_high) / aero(&d_sea) / ratio - 1.0).abs() < 1e-3, "{} {}", aero(&d_high), aero(&d_sea));
}

/// The i3 at SOC 0.85 with a 30 kW charge limit tapering from SOC 0.75 to zero at its 0.95.
fn tapered_i3() -> VehicleConfig {
    let mut c = i3();
    c.battery.soc_initial = Some(0.85);
    c.battery.charge_taper = Some(ChargeTaperConfig { max_charge_power_w: 30_000.0, taper_start_soc: 0.75 });
    c
}

/// `P_max·clamp((z_max − z)/(z_max − z_start), 0, 1)` for [`tapered_i3`], W.
fn taper_w(soc: f64) -> f64 {
    30_000.0 * ((0.95 - soc) / (0.95 - 0.75)).clamp(0.0, 1.0)
}

#[test]
fn the_charge_taper_is_linear_in_soc_to_zero_at_soc_max() {
    let pack = build(&tapered_i3()).battery;
    let untapered = build(&i3()).battery;
    for z in [0.5, 0.75, 0.8, 0.85, 0.9, 0.95] {
        let s = pack.state_at_soc(z);
        let full = untapered.max_charge_power_w(&s);
        let expected = taper_w(z).min(full);
        assert!(
            (pack.max_charge_power_w(&s) - expected).abs() < 1e-6,
            "SOC {z}: {}",
            pack.max_charge_power_w(&s)
        );
        let sol = pack.solve_power(&s, -1e6);
        assert!((sol.power_w + expected).abs() < 1e-6, "SOC {z}: {sol:?}");
        let which = if taper_w(z) < full { BatteryLimit::ChargePower } else { BatteryLimit::ChargeCurrent };
        assert_eq!(sol.limit, Some(which), "SOC {z}");
        // Below the limit the demand is met exactly.
        let half = pack.solve_power(&s, -0.5 * expected);
        assert!(half.limit.is_none() || expected == 0.0, "SOC {z}");
    }
}

#[test]
fn the_charge_taper_bounds_regeneration_downhill_in_both_modes() {
    // 25 m/s down a 12 % grade: some 30 kW of regen offered, 15 kW allowed at SOC 0.85.
    let cycle = trace(30, -0.12, |_| 25.0);
    let v = build(&tapered_i3());
    for (mode, run, tol) in [
        ("quasi-static", quasi_static as fn(&Vehicle, &DriveCycle) -> (Summary, TimeSeries), 1e-9),
        ("dynamic", dynamic, 1e-3),
    ] {
        let (s, ts) = run(&v, &cycle);
        let (p, soc, time) =
            (ts.column("power_battery_w").unwrap(), ts.column("soc").unwrap(), ts.column("time_s").unwrap());
        let mut binding = 0;
        for k in 1..ts.len() {
            let lim = taper_w(soc[k - 1]);
            assert!(-p[k] <= lim * (1.0 + tol), "{mode} t = {}: {} W charged, limit {lim} W", time[k], -p[k]);
            binding += usize::from(time[k] > 2.0 && -p[k] > 0.99 * lim);
        }
        assert!(binding > 5, "{mode}: the taper never bound ({binding} rows)");
        assert!(s.audit_residual_fraction < 5e-3, "{mode}: {}", s.audit_residual_fraction);
    }
}

/// The i3 with its map replaced by a FASTSim-style curve over the fraction of its peak power:
/// motoring 0.80 / 0.92 / 0.95 at 0 / 0.3 / 1, generating 0.75 / 0.90 / 0.93.
fn curve_i3() -> (VehicleConfig, f64) {
    let mut c = i3();
    let MotorConfig::EfficiencyMap(m) = &c.motor else { panic!("the i3 preset has an efficiency map") };
    let peak = m.max_power_w;
    c.motor = MotorConfig::EfficiencyCurve(EfficiencyCurveConfig {
        max_torque_nm: m.max_torque_nm,
        max_power_w: peak,
        max_speed_rpm: m.max_speed_rpm,
        rotor_inertia_kgm2: m.rotor_inertia_kgm2,
        regen_max_torque_nm: m.regen_max_torque_nm,
        regen_max_power_w: m.regen_max_power_w,
        power_fraction: vec![0.0, 0.3, 1.0],
        efficiency: vec![0.80, 0.92, 0.95],
        regen: Some(CurveConfig { power_fraction: vec![0.0, 0.3, 1.0], efficiency: vec![0.75, 0.90, 0.93] }),
    });
    (c, peak)
}

/// Linear interpolation in the three-point curve of [`curve_i3`], by hand.
fn curve_eta(f: f64, e: [f64; 3]) -> f64 {
    if f <= 0.3 { e[0] + (e[1] - e[0]) * f / 0.3 } else { e[1] + (e[2] - e[1]) * (f.min(1.0) - 0.3) / 0.7 }
}

#[test]
fn the_efficiency_curve_gives_p_e_from_the_fraction_of_peak_power_in_both_modes() {
    let (c, peak) = curve_i3();
    let v = build(&c);
    // Quasi-static: one step at 20 m/s, a cruise (motoring) and down a 10 % grade (generating).
    for (grade, e) in [(0.0, [0.80, 0.92, 0.95]), (-0.10, [0.75, 0.90, 0.93])] {
        let mut qs = QuasiStatic::new(v.clone(), None).unwrap();
        qs.reset_motion(0.0, 20.0);
        let r = qs.step(20.0, f64::atan(grade), 1.0);
        let p_m = r.power_motor_shaft_w;
        let eta = curve_eta(p_m.abs() / peak, e);
        let expected = if p_m > 0.0 { p_m / eta } else { p_m * eta };
        assert!(
            (r.power_motor_electrical_w / expected - 1.0).abs() < 1e-12,
            "grade {grade}: {} vs {expected} W",
            r.power_motor_electrical_w
        );
    }
    // Dynamic: a steady 25 m/s cruise; the last row's mean powers at steady state.
    let (s, ts) = dynamic(&v, &trace(30, 0.0, |_| 25.0));
    let (shaft, elec) =
        (ts.column("power_motor_shaft_w").unwrap(), ts.column("power_motor_electrical_w").unwrap());
    let k = ts.len() - 1;
    let expected = shaft[k] / curve_eta(shaft[k] / peak, [0.80, 0.92, 0.95]);
    assert!((elec[k] / expected - 1.0).abs() < 1e-6, "dynamic: {} vs {expected} W", elec[k]);
    assert!(s.audit_residual_fraction < 5e-3);
    // A curve with an efficiency above 1 is refused with its key and index.
    let mut bad = c.clone();
    if let MotorConfig::EfficiencyCurve(m) = &mut bad.motor {
        m.efficiency[2] = 1.05;
    }
    assert_eq!(Vehicle::from_config(&bad, None).unwrap_err().field(), "motor.efficiency[2]");
}

/// The i3 with its Rint pack replaced by a FASTSim-style energy store: one 360 V "cell" of
/// 60 Ah (21.6 kWh), η_rt = 0.9025 (√η = 0.95 each way).
fn round_trip_i3() -> VehicleConfig {
    let mut c = i3();
    let b = &mut c.battery;
    b.model = BatteryModel::RoundTripEfficiency;
    b.cells_in_series = 1;
    b.strings_in_parallel = 1;
    b.min_voltage_v = None;
    let cell = &mut b.cell;
    (cell.resistance_ohm, cell.ocv, cell.peukert_exponent, cell.peukert_reference_current_a) =
        (None, None, None, None);
    cell.capacity_ah = Some(60.0);
    cell.nominal_voltage_v = Some(360.0);
    cell.round_trip_efficiency = Some(0.9025);
    c
}

#[test]
fn the_round_trip_store_loses_sqrt_eta_each_way() {
    let pack = build(&round_trip_i3()).battery;
    let s = pack.state_at_soc(0.8);
    // Discharge 10 kW: V = 360·0.95 = 342 V, the cells give 10 kW/0.95.
    let d = pack.solve_power(&s, 10_000.0);
    assert!((d.voltage_v - 342.0).abs() < 1e-12 && d.limit.is_none(), "{d:?}");
    assert!((d.power_w + d.loss_w - 10_000.0 / 0.95).abs() < 1e-9, "{d:?}");
    // Charge 10 kW: V = 360/0.95, the cells keep 10 kW·0.95.
    let c = pack.solve_power(&s, -10_000.0);
    assert!((c.voltage_v - 360.0 / 0.95).abs() < 1e-12, "{c:?}");
    assert!((c.power_w + c.loss_w + 10_000.0 * 0.95).abs() < 1e-9, "{c:?}");
    assert!(c.loss_w >= 0.0 && d.loss_w >= 0.0);
    // A full cycle: out for an hour at 10 kW, back in at 10 kW takes 1/η_rt hours.
    let out = pack.advance(&s, d.current_a, 3600.0);
    let back = pack.advance(&out, c.current_a, 3600.0 / 0.9025);
    assert!((back.soc - 0.8).abs() < 1e-12, "{} → {} → {}", s.soc, out.soc, back.soc);
    // SOC drop from energy: 10 kWh/0.95 of 21.6 kWh.
    assert!((s.soc - out.soc - 10.0 / 0.95 / 21.6).abs() < 1e-12);
    // The power limits are the current limits at these voltages.
    let i3 = build(&i3()).battery;
    assert!((pack.max_discharge_power_w(&s) - i3.max_discharge_current_a() * 342.0).abs() < 1e-9);
    assert!((pack.max_charge_power_w(&s) - i3.max_charge_current_a() * 360.0 / 0.95).abs() < 1e-9);
}

#[test]
fn the_round_trip_store_runs_quasi_static_and_is_refused_by_the_dynamic_mode() {
    let v = build(&round_trip_i3());
    let nedc = DriveCycle::builtin("nedc").unwrap();
    let (s, ts) = quasi_static(&v, &nedc);
    assert!(s.audit_residual_fraction < 1e-9, "{}", s.audit_residual_fraction);
    // The battery loss from the recorded terminal powers alone: (1/√η − 1) of what goes out,
    // (1 − √η) of what comes in.
    let (p, t) = (ts.column("power_battery_w").unwrap(), ts.column("time_s").unwrap());
    let loss_j: f64 = (1..ts.len())
        .map(|k| {
            (t[k] - t[k - 1]) * if p[k] > 0.0 { p[k] * (1.0 / 0.95 - 1.0) } else { -p[k] * (1.0 - 0.95) }
        })
        .sum();
    assert!(
        (s.losses_kwh["battery"] * 3.6e6 / loss_j - 1.0).abs() < 1e-9,
        "{} kWh vs {loss_j} J",
        s.losses_kwh["battery"]
    );
    let e = match Dynamic::new(v.clone(), v.dynamic_parts().unwrap(), None) {
        Err(e) => e.to_string(),
        Ok(_) => panic!("the dynamic mode accepted a round-trip store"),
    };
    assert!(e.contains("battery.model") && e.contains("quasi-static"), "{e}");
}

/// FASTSim 3's tabulated round-trip efficiency (here over SOC): η_rt = 0.81 at SOC 0.2 and below,
/// 0.9025 at 0.6, 0.9801 at 1.0 and above, linear in between — √η = 0.9, 0.95, 0.99 at the
/// breakpoints.
#[test]
fn the_tabulated_round_trip_efficiency_is_read_at_the_soc() {
    use tractive::battery::RoundTripTableConfig;
    let mut c = round_trip_i3();
    c.battery.cell.round_trip_efficiency = None;
    c.battery.cell.round_trip_efficiency_table =
        Some(RoundTripTableConfig { soc: vec![0.2, 0.6, 1.0], efficiency: vec![0.81, 0.9025, 0.9801] });
    let pack = build(&c).battery;
    for (soc, eta) in [
        (0.1, 0.81),
        (0.2, 0.81),
        (0.4, 0.5 * (0.81 + 0.9025)),
        (0.6, 0.9025),
        (0.8, 0.5 * (0.9025 + 0.9801)),
        (1.0, 0.9801),
    ] {
        let s = pack.state_at_soc(soc);
        let r: f64 = f64::sqrt(eta);
        // Discharge 10 kW at V = 360·√η; charge 10 kW at V = 360/√η; the loss (1/√η − 1)·P out,
        // (1 − √η)·P in.
        let d = pack.solve_power(&s, 10_000.0);
        assert!((d.voltage_v - 360.0 * r).abs() < 1e-9, "{soc}: {d:?}");
        assert!((d.loss_w - 10_000.0 * (1.0 / r - 1.0)).abs() < 1e-6, "{soc}: {d:?}");
        let ch = pack.solve_power(&s, -10_000.0);
        assert!((ch.voltage_v - 360.0 / r).abs() < 1e-9, "{soc}: {ch:?}");
        assert!((ch.loss_w - 10_000.0 * (1.0 - r)).abs() < 1e-6, "{soc}: {ch:?}");
    }
    // The quasi-static audit closes on a cycle with it.
    let v = build(&c);
    let (s, _) = quasi_static(&v, &DriveCycle::builtin("nedc").unwrap());
    assert!(s.audit_residual_fraction < 1e-9, "{}", s.audit_residual_fraction);
    // Both, neither, or an efficiency out of (0, 1]: refused by key.
    let mut both = c.clone();
    both.battery.cell.round_trip_efficiency = Some(0.9);
    assert_eq!(
        Vehicle::from_config(&both, None).unwrap_err().field(),
        "battery.cell.round_trip_efficiency_table"
    );
    let mut neither = c.clone();
    neither.battery.cell.round_trip_efficiency_table = None;
    assert_eq!(
        Vehicle::from_config(&neither, None).unwrap_err().field(),
        "battery.cell.round_trip_efficiency"
    );
    let mut bad = c.clone();
    bad.battery.cell.round_trip_efficiency_table.as_mut().unwrap().efficiency[1] = 1.2;
    assert_eq!(
        Vehicle::from_config(&bad, None).unwrap_err().field(),
        "battery.cell.round_trip_efficiency_table.efficiency[1]"
    );
}
