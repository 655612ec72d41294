//! The battery's cut-off: a pack held at its voltage floor (`min_voltage_v`) or at the peak of
//! its P(I) curve that can no longer carry the vehicle stops the run cleanly, as an empty one does
//! (`battery_cutoff_at_s`, `battery_cutoff`), instead of standing at the floor for the rest of
//! the cycle or booking power the pack never delivered.

use tractive::cycle::DriveCycle;
use tractive::presets::vehicle_toml;
use tractive::sim::{RunOptions, Summary, run_quasi_static};
use tractive::vehicle::Vehicle;

fn edited(preset: &str, from: &str, to: &str) -> Vehicle {
    let text = vehicle_toml(preset).unwrap();
    assert!(text.contains(from), "{preset} has no `{from}`");
    Vehicle::from_toml_str(&text.replacen(from, to, 1), "edited.toml", None).unwrap()
}

fn quasi_static(v: &Vehicle, cycle: &str, repeat: usize) -> Summary {
    let c = DriveCycle::builtin(cycle).unwrap().repeated(repeat).unwrap();
    run_quasi_static(v, &c, &RunOptions { range: true, ..RunOptions::default() }).unwrap().summary
}

/// MUEV with 10 Ah batteries: near empty the Shepherd polarisation resistance `K·Q/(Q − it)`
/// (000 eq. 19) grows until the pack's peak power `a²/(4b)` falls to what the separately excited
/// field takes at rest, `I_f²·R_f/η_conv`. The step that asked for more used to be booked in
/// full although the pack delivered less: the audit was off by 31 % (exit 2).
#[test]
fn a_small_shepherd_pack_stops_at_its_power_peak_with_the_books_closed() {
    let v = edited("muev", "capacity_ah = 44.0", "capacity_ah = 10.0");
    let s = quasi_static(&v, "udds", 1);
    assert!(s.audit_residual_fraction.abs() < 1e-9, "audit {:e}", s.audit_residual_fraction);
    s.check().unwrap();
    let t = s.battery_cutoff_at_s.unwrap_or_else(|| panic!("no cut-off: {s:?}"));
    assert_eq!(s.battery_cutoff, Some("max_power"));
    assert_eq!(s.battery_empty_at_s, None);
    assert!((s.duration_s - t).abs() < 1e-9 && t < 1369.0, "{t} / {}", s.duration_s);
    assert!(s.distance_km < s.cycle_distance_km);
    // The pack's peak power at the state where it stopped, 000 eq. 19 for three 12 V batteries
    // (E₀ = 12 V, K = 0.04/3 Ω, Q = 10 Ah), against the field's holding power (17.4 A through
    // 1.35 Ω, behind the 95 % converter).
    let (e0, k, q) = (12.0, 0.04 / 3.0, 10.0);
    let it = (1.0 - s.soc_final) * q;
    let (a, b) = (3.0 * (e0 - k * q / (q - it) * it), 3.0 * k * q / (q - it));
    let peak_w = a * a / (4.0 * b);
    let field_w = 17.4 * 17.4 * 1.35 / 0.95;
    assert!((peak_w / field_w - 1.0).abs() < 0.02, "peak {peak_w} W, field {field_w} W");
    // The Shepherd equation stayed in its range: the open-circuit voltage is zero at
    // it* = E₀·Q/(E₀ + K·Q), far below where the run stopped.
    let soc_star = 1.0 - e0 / (e0 + k * q);
    assert!(s.soc_final > 5.0 * soc_star, "soc {} vs {soc_star}", s.soc_final);
    // The range estimate stops there too.
    assert_eq!(s.range_stop, Some("soc_floor"));
}

/// A BMW i3 whose floor is raised to 340 V (3.54 V a cell): the pack reaches it long before it is
/// empty; the run stops there instead of crawling along the floor.
#[test]
fn a_pack_at_its_voltage_floor_stops_the_run() {
    let v = edited("bmw-i3", "min_voltage_v = 268.8", "min_voltage_v = 340.0");
    let s = quasi_static(&v, "udds", 20);
    let t = s.battery_cutoff_at_s.unwrap_or_else(|| panic!("no cut-off: {s:?}"));
    assert_eq!(s.battery_cutoff, Some("min_voltage"));
    assert!((s.duration_s - t).abs() < 1e-9 && s.distance_km < s.cycle_distance_km, "{s:?}");
    assert!(s.soc_final > 0.1, "stopped at SOC {}", s.soc_final);
    assert!(s.audit_residual_fraction.abs() < 1e-9);
    assert!(s.min_battery_voltage_v >= 340.0 - 1e-6, "{}", s.min_battery_voltage_v);
    // The shipped floor (2.8 V a cell) is never the cut-off on the same run.
    let healthy = quasi_static(&Vehicle::load("bmw-i3").unwrap(), "udds", 20);
    assert_eq!((healthy.battery_cutoff_at_s, healthy.battery_cutoff), (None, None));
    assert!(healthy.distance_km > s.distance_km);
}

/// ELBA's supercapacitor on WLTC class 2, both modes: the pack falls to its 18 V floor (the DC/DC
/// converter's input minimum, 002 §3.2.2), where `V_OC = SOC·V_rated` leaves nothing to draw
/// (SOC 18/48 = 0.375). The run used to stand at the floor to 1800 s, the vehicle still, the
/// dynamic mode unflagged; both modes now stop there, within a minute of each other.
#[test]
fn elba_stops_at_its_floor_in_both_modes() {
    let v = Vehicle::load("elba").unwrap();
    let q = quasi_static(&v, "wltc2", 1);
    let cycle = DriveCycle::builtin("wltc2").unwrap();
    let d = tractive::sim::run_dynamic(&v, &cycle, &RunOptions::default()).unwrap().summary;
    for s in [&q, &d] {
        let t = s.battery_cutoff_at_s.unwrap_or_else(|| panic!("{}: no cut-off: {s:?}", s.mode));
        assert_eq!(s.battery_cutoff, Some("min_voltage"), "{}", s.mode);
        assert!((s.duration_s - t).abs() < 1e-6 && t < 1300.0, "{}: {t}", s.mode);
        assert!((s.soc_final - 18.0 / 48.0).abs() < 1e-3, "{}: soc {}", s.mode, s.soc_final);
        s.check().unwrap();
    }
    let (tq, td) = (q.battery_cutoff_at_s.unwrap(), d.battery_cutoff_at_s.unwrap());
    assert!((tq - td).abs() < 60.0, "quasi-static {tq} s, dynamic {td} s");
}

/// The same 10 Ah MUEV in the dynamic mode, from SOC 0.2: the driver's throttle full, the
/// vehicle stalls at the pack's power peak, and the run stops there (`max_power`) instead of
/// standing at the peak to the cycle's end with the SOC running down (it did: the drive's
/// current-limit loop held the pack at 99.5 % of its peak power, under the 99.9 % the check
/// asked for). Bounded in steps, not wall time: the run ends within 300 simulated seconds of
/// UDDS's 1369 (every row recorded is 1 s of steps).
#[test]
fn a_small_shepherd_pack_stops_at_its_power_peak_in_the_dynamic_mode() {
    let v = edited("muev", "capacity_ah = 44.0", "capacity_ah = 10.0");
    let cycle = DriveCycle::builtin("udds").unwrap();
    let opts = RunOptions { soc0: Some(0.2), record: true, ..RunOptions::default() };
    let out = tractive::sim::run_dynamic(&v, &cycle, &opts).unwrap();
    let (s, rows) = (out.summary, out.series.unwrap().len());
    let t = s.battery_cutoff_at_s.unwrap_or_else(|| panic!("no cut-off: {s:?}"));
    assert_eq!(s.battery_cutoff, Some("max_power"));
    assert_eq!(s.battery_empty_at_s, None);
    assert!((s.duration_s - t).abs() < 1e-9 && t < 300.0, "stopped at {t} s, ran {} s", s.duration_s);
    assert!(rows <= 302, "{rows} rows of 1 s");
    assert!(s.soc_final > 0.0 && s.distance_km < s.cycle_distance_km, "{s:?}");
    s.check().unwrap();
    // At the stop the pack gives its peak a²/(4b) (000 eq. 19, three 12 V batteries, E₀ = 12 V,
    // K = 0.04/3 Ω, Q = 10 Ah), and that is about what the field takes at rest (17.4 A through
    // 1.35 Ω behind the 95 % converter, as in the quasi-static case above) — within 10 %: the
    // field current has fallen with the bus voltage.
    let (e0, k, q) = (12.0, 0.04 / 3.0, 10.0);
    let it = (1.0 - s.soc_final) * q;
    let (a, b) = (3.0 * (e0 - k * q / (q - it) * it), 3.0 * k * q / (q - it));
    let peak_w = a * a / (4.0 * b);
    let field_w = 17.4 * 17.4 * 1.35 / 0.95;
    assert!(peak_w < field_w * 1.1, "peak {peak_w} W, field at rated current {field_w} W");
}
