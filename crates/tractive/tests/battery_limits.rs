//! Every drive type of the dynamic mode holds the battery's discharge and charge limits, saturates
//! at them and flags it (`Limits::BATTERY`): the efficiency-map drive (`bmw-i3`), the PMSM under
//! field-oriented control (`examples/vehicles/bmw-i3-pmsm.toml`) and the separately excited DC
//! machine on its two-quadrant choppers (`parcar`). Each vehicle is given battery current limits
//! well inside what its motor could draw or return, launched at full demand and then braked hard;
//! the closed form is the limit itself: while saturated the pack carries its limit current
//! `I_max` (to the drives' 0.1 % power margin, `sim/dynamic`), never more, and every row near it
//! is flagged. (000's Alltrax path: `tests/dynamic.rs`, `muev_launch_holds_the_packs_current_limit_and_flags_it`.)

use tractive::cycle::DriveCycle;
use tractive::sim::{Dynamic, DynamicOptions, Limits, Recorder, StepRecord, Summary};
use tractive::vehicle::Vehicle;

#[derive(Default)]
struct Rows(Vec<StepRecord>);

impl Recorder for Rows {
    fn record(&mut self, s: &StepRecord) {
        self.0.push(*s);
    }
}

/// A trace that asks for `top_mps` at once (full demand), holds it to `brake_at_s`, then for a
/// stop in `stop_s` (hard braking), then rest to `end_s`.
fn launch_and_stop(top_mps: f64, brake_at_s: f64, stop_s: f64, end_s: f64) -> DriveCycle {
    let t = vec![0.0, 0.5, brake_at_s, brake_at_s + stop_s, end_s];
    let v = vec![0.0, top_mps, top_mps, 0.0, 0.0];
    DriveCycle::flat("launch and stop", t, v).unwrap()
}

fn run(v: &Vehicle, cycle: &DriveCycle) -> (Vec<StepRecord>, Summary) {
    let mut sim = Dynamic::new(v.clone(), v.dynamic_parts().unwrap(), None).unwrap();
    let dt = sim.recommended_dt_s();
    let mut rows = Rows::default();
    sim.run(cycle, &DynamicOptions::new(dt, 0.01).unwrap(), &mut rows).unwrap();
    let s = sim.summary(cycle);
    (rows.0, s)
}

fn with_limits(text: &str, discharge_a: f64, charge_a: f64) -> String {
    let re = |t: &str, key: &str, value: f64| {
        let start = t.find(&format!("\n{key} = ")).unwrap_or_else(|| panic!("{key}")) + 1;
        let stop = start + t[start..].find('\n').unwrap();
        format!("{}{key} = {value}{}", &t[..start], &t[stop..])
    };
    re(&re(text, "max_discharge_current_a", discharge_a), "max_charge_current_a", charge_a)
}

/// The run's rows and summary hold both limits: never beyond them (bound `slack` of the limit,
/// rounding), saturated at them within 1 % for
/// at least `min_s` each, and every row within 1 % of a limit flagged.
fn holds_both_limits(
    name: &str,
    rows: &[StepRecord],
    s: &Summary,
    dis_a: f64,
    chg_a: f64,
    slack: f64,
    min_s: f64,
) {
    eprintln!(
        "{name}: peak discharge {:.3} A (limit {dis_a}), peak charge {:.3} A (limit {chg_a}), battery-limited {:.2} s",
        s.peak_discharge_current_a, s.peak_charge_current_a, s.battery_limited_s
    );
    assert!(s.peak_discharge_current_a <= dis_a * (1.0 + slack), "{name}: {}", s.peak_discharge_current_a);
    assert!(s.peak_charge_current_a <= chg_a * (1.0 + slack), "{name}: {}", s.peak_charge_current_a);
    let (mut at_dis, mut at_chg) = (0.0, 0.0);
    for r in rows {
        let near_dis = r.battery_current_a >= 0.99 * dis_a;
        let near_chg = -r.battery_current_a >= 0.99 * chg_a;
        if near_dis || near_chg {
            // At the crossing of the motor's envelope and the battery's limit the motor may bind
            // first (MOTOR_TORQUE): never silent.
            assert!(
                r.limits.contains(Limits::BATTERY) || (r.limits.contains(Limits::MOTOR_TORQUE) && near_dis),
                "{name}: t = {} s, {} A unflagged ({:?})",
                r.time_s,
                r.battery_current_a,
                r.limits
            );
        }
        if near_dis {
            at_dis += r.dt_s;
        }
        if near_chg {
            at_chg += r.dt_s;
        }
    }
    eprintln!("{name}: at the discharge limit {at_dis:.2} s, at the charge limit {at_chg:.2} s");
    assert!(at_dis >= min_s && at_chg >= min_s, "{name}: {at_dis} s, {at_chg} s at the limits");
    assert!(s.battery_limited_s >= at_dis + at_chg - 0.05, "{name}: {}", s.battery_limited_s);
}

/// The efficiency-map drive (`Drive::Map`): the torque backed off to the pack's power at its
/// current limit, both ways.
#[test]
fn efficiency_map_drive_holds_and_flags_the_battery_limits() {
    let text = with_limits(tractive::presets::vehicle_toml("bmw-i3").unwrap(), 100.0, 30.0);
    let v = Vehicle::from_toml_str(&text, "bmw-i3, 100 A / 30 A", None).unwrap();
    let (rows, s) = run(&v, &launch_and_stop(30.0, 8.0, 4.0, 13.0));
    holds_both_limits("map", &rows, &s, 100.0, 30.0, 1e-6, 0.5);
}

/// The PMSM drive: the field-oriented references backed off to the pack's power at its current
/// limit, both ways.
#[test]
fn pmsm_drive_holds_and_flags_the_battery_limits() {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/vehicles/bmw-i3-pmsm.toml");
    let text = with_limits(&std::fs::read_to_string(&path).unwrap(), 100.0, 30.0);
    let v = Vehicle::from_toml_str(&text, "bmw-i3-pmsm, 100 A / 30 A", None).unwrap();
    let (rows, s) = run(&v, &launch_and_stop(30.0, 4.0, 3.0, 8.0));
    holds_both_limits("pmsm", &rows, &s, 100.0, 30.0, 1e-6, 0.5);
}

/// The separately excited DC drive on two-quadrant choppers (001's parcar, torque control): the
/// references backed off to the pack's power and the duties to its current, both ways.
#[test]
fn dc_chopper_drive_holds_and_flags_the_battery_limits() {
    let text = with_limits(tractive::presets::vehicle_toml("parcar").unwrap(), 150.0, 40.0);
    let v = Vehicle::from_toml_str(&text, "parcar, 150 A / 40 A", None).unwrap();
    let (rows, s) = run(&v, &launch_and_stop(8.0, 8.0, 3.0, 13.0));
    holds_both_limits("dc", &rows, &s, 150.0, 40.0, 1e-6, 0.5);
}
