//! `rig::simulate`: the vehicle on the rig in closed loop beside the road (issue 9, item 4).
//! A steady speed checks the rig's whole force path against the closed form; the acceptance runs
//! (002's UDDS × 1/3, a minute of simulated time each) run in release builds.

use tractive::cycle::DriveCycle;
use tractive::rig::{Rig, SimulateOptions, simulate};
use tractive::vehicle::Vehicle;

fn column<'a>(s: &'a tractive::rig::Simulation, name: &str) -> &'a [f64] {
    let k = s.names.iter().position(|n| *n == name).unwrap();
    &s.columns[k]
}

#[test]
fn at_a_steady_speed_the_rig_loads_the_wheel_with_the_road_load() {
    // 0 → 4 m/s in 20 s, then 60 s at 4 m/s. At the end the road motor carries
    // (f0 + f2·v²)·r_w/N (ELBA: lossless driveline), the rig's motor current is
    // −(¾·F_R + F_D − T_f(ω_m)/r_eq)·r_eq/K_T (the contact gives one wheel's rolling of four, the
    // rig's own friction resists already), and the vehicle's motor on the rig carries the same
    // torque as on the road.
    let v = Vehicle::load("elba").unwrap();
    let rig = Rig::load("elba-rig").unwrap();
    let cycle = DriveCycle::flat("steady", vec![0.0, 20.0, 80.0], vec![0.0, 4.0, 4.0]).unwrap();
    let o = SimulateOptions { causes: false, record: true, ..SimulateOptions::default() };
    let s = simulate(&v, &rig, &cycle, &o).unwrap();
    let last = |name: &str| *column(&s, name).last().unwrap();
    let (f0, _, f2) = v.road_load.coast_down_coefficients();
    let speed = 4.0;
    let (f_r, f_d) = (f0, f2 * speed * speed);
    let torque = (f_r + f_d) * v.body.wheel_radius_m / v.driveline.gear_ratio;
    assert!(
        (last("motor_torque_road_nm") / torque - 1.0).abs() < 1e-3,
        "{} vs {torque}",
        last("motor_torque_road_nm")
    );
    assert!(
        (last("motor_torque_rig_nm") / torque - 1.0).abs() < 2e-3,
        "{} vs {torque}",
        last("motor_torque_rig_nm")
    );
    let r_eq = rig.equivalent_radius_m();
    let t_f = rig.friction().torque_nm(speed / r_eq);
    let i = -(0.75 * f_r + f_d - t_f / r_eq) * r_eq / rig.torque_constant_nm_per_a();
    assert!((last("current_ref_a") / i - 1.0).abs() < 1e-3, "{} vs {i}", last("current_ref_a"));
    assert!((last("current_a") / i - 1.0).abs() < 2e-3, "{} vs {i}", last("current_a"));
    assert!((last("rig_speed_mps") - speed).abs() < 1e-3 && (last("road_speed_mps") - speed).abs() < 1e-3);
    assert!(s.summary.audit_residual_rig < 1e-6 && s.summary.audit_residual_road < 1e-6, "{:?}", s.summary);
    assert_eq!(s.summary.saturated_samples, 0);
}

#[test]
fn a_mass_below_the_rotating_parts_on_the_rig_is_refused_by_name() {
    let v = Vehicle::load("elba").unwrap();
    let rig = Rig::load("elba-rig").unwrap();
    let cycle = DriveCycle::flat("short", vec![0.0, 1.0], vec![0.0, 0.0]).unwrap();
    let o = SimulateOptions { emulated_mass_kg: Some(40.0), causes: false, ..SimulateOptions::default() };
    let e = simulate(&v, &rig, &cycle, &o).unwrap_err().to_string();
    assert!(e.contains("`mass`") && e.contains("rotating parts"), "{e}");
}

fn udds_third() -> DriveCycle {
    DriveCycle::load("udds").unwrap().scaled(1.0 / 3.0).unwrap()
}

/// Issue 9's acceptance: with an unsaturated driver and the rig file's sampling the rig-vs-road
/// energy difference is below 2 % (002 §5.2's test: UDDS × 1/3, 100 kg).
#[test]
#[cfg_attr(debug_assertions, ignore = "a 1369 s cycle five times: run in release")]
fn udds_third_with_100_kg_agrees_with_the_road_within_2_percent() {
    let v = Vehicle::load("elba").unwrap();
    let rig = Rig::load("elba-rig").unwrap();
    let o = SimulateOptions { emulated_mass_kg: Some(100.0), ..SimulateOptions::default() };
    let s = simulate(&v, &rig, &udds_third(), &o).unwrap().summary;
    eprintln!("{s:#?}");
    assert_eq!(s.saturated_samples, 0);
    assert!(s.energy_difference_fraction.abs() < 0.02, "{}", s.energy_difference_fraction);
    let c = s.causes.unwrap();
    assert_eq!(c.saturation_kwh, 0.0, "an unsaturated run is its own unlimited run");
    // What is left is the sensor's delay: the rig with ideal sensing agrees to 0.2 %.
    assert!((c.energy_ideal_sensing_kwh / s.energy_road_kwh - 1.0).abs() < 2e-3, "{c:?}");
    assert!((s.distance_rig_m / s.distance_road_m - 1.0).abs() < 1e-3);
}

/// The saturated case: 230 kg on the ±15 A driver is clamped, flagged and never exceeded, and
/// the run quantifies what the clamp costs; a 36 A driver removes it.
#[test]
#[cfg_attr(debug_assertions, ignore = "a 1369 s cycle several times: run in release")]
fn udds_third_with_230_kg_saturates_the_15_a_driver_and_quantifies_the_error() {
    let v = Vehicle::load("elba").unwrap();
    let rig = Rig::load("elba-rig").unwrap();
    let o = SimulateOptions { record: true, ..SimulateOptions::default() };
    let sim = simulate(&v, &rig, &udds_third(), &o).unwrap();
    let s = &sim.summary;
    eprintln!("{s:#?}");
    assert!(s.saturated_samples > 0 && s.saturated_time_fraction > 0.01, "{s:?}");
    assert!(s.peak_current_demand_a > 15.0 && s.peak_force_shortfall_n > 0.0);
    let refs = column(&sim, "current_ref_a");
    assert!(refs.iter().all(|i| i.abs() <= 15.0 + 1e-12), "the limit is never exceeded");
    let c = s.causes.unwrap();
    // The clamp withholds resisting force while the vehicle accelerates: energy is lost to it.
    assert!(c.saturation_kwh.abs() > 0.0);
    let total = s.energy_rig_kwh - s.energy_road_kwh;
    let parts = c.saturation_kwh + c.sampling_kwh + c.friction_model_kwh + c.remainder_kwh;
    assert!((parts - total).abs() < 1e-12, "{parts} vs {total}");
    let o36 = SimulateOptions { current_limit_a: Some(36.0), causes: false, ..SimulateOptions::default() };
    let s36 = simulate(&v, &rig, &udds_third(), &o36).unwrap().summary;
    assert_eq!(s36.saturated_samples, 0);
    assert!((s36.energy_rig_kwh - c.energy_unlimited_kwh).abs() < 1e-12, "36 A is as good as unlimited here");
}

/// The rig file with a `[contact.slip]` table appended (the preset's `[contact]` is its last).
fn elba_rig_with_slip(slip: &str) -> Result<Rig, tractive::error::LoadError> {
    let base = tractive::presets::rig_toml("elba-rig").unwrap();
    Rig::from_toml_str(&format!("{base}\n[contact.slip]\n{slip}\n"), "slip.toml")
}

#[test]
fn a_slipping_tyre_costs_the_battery_its_slip_loss_and_the_ledger_still_closes() {
    // 0 → 4 m/s in 20 s, 60 s at 4 m/s. With the slip law F = F_n·clamp(k·s, −μ, μ) the tyre
    // turns faster than the roller by s = F/(F_n·k) of its speed; the traction loss F·Δv comes out
    // of the battery, so the rig run costs more than without slip — by a fraction of the order of
    // s (ELBA: F ≈ 10 N against F_n = m·g/4 ≈ 440 N, k = 15 → s ≈ 0.2 %), never less.
    let v = Vehicle::load("elba").unwrap();
    let cycle = DriveCycle::flat("steady", vec![0.0, 20.0, 80.0], vec![0.0, 4.0, 4.0]).unwrap();
    let o = SimulateOptions { causes: false, ..SimulateOptions::default() };
    let rigid = simulate(&v, &Rig::load("elba-rig").unwrap(), &cycle, &o).unwrap();
    let slipping = elba_rig_with_slip("slip_stiffness = 15.0\nadhesion_coefficient = 0.8").unwrap();
    assert!(slipping.slip.is_some());
    let s = simulate(&v, &slipping, &cycle, &o).unwrap();
    assert!(s.summary.audit_residual_rig < 1e-6, "{:?}", s.summary);
    let extra = s.summary.energy_rig_kwh / rigid.summary.energy_rig_kwh - 1.0;
    assert!(extra > 0.0 && extra < 0.02, "slip costs {extra}");
    // A softer tyre slips more and costs more.
    let soft = elba_rig_with_slip("slip_stiffness = 5.0\nadhesion_coefficient = 0.8").unwrap();
    let s_soft = simulate(&v, &soft, &cycle, &o).unwrap();
    assert!(s_soft.summary.energy_rig_kwh > s.summary.energy_rig_kwh, "{:?}", s_soft.summary);
}

#[test]
fn a_bad_slip_law_is_refused_by_its_key() {
    let e = elba_rig_with_slip("slip_stiffness = 15.0\nadhesion_coefficient = 0.0").unwrap_err().to_string();
    assert!(e.contains("contact.slip.adhesion_coefficient"), "{e}");
    let e = elba_rig_with_slip("slip_stiffness = 15.0\nadhesion_coefficient = 0.8\ngrip = 1")
        .unwrap_err()
        .to_string();
    assert!(e.contains("grip"), "{e}");
}
