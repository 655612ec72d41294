//! Every drive type of the dynamic mode holds the battery's discharge and charge limits, saturates
//! at them and flags it (`Limits::BATTERY`): the efficiency-map drive (`bmw-i3`), the PMSM under
//! field-oriented control (`examples/vehicles/bmw-i3-pmsm.toml`) and the separately excited DC
//! machine on its two-quadrant choppers (`parcar`). Each vehicle is given battery current limits
//! well inside what its motor could draw or return, launched at full demand and then braked hard;
//! the closed form is the limit itself: while saturated the pack carries its limit current
//! `I_max` (to the drives' 0.1 % power margin, `sim/dynamic`), never more, and every row near it
//! is flagged. (000's Alltrax path: `tests/dynamic.rs`, `muev_launch_holds_the_packs_current_limit_and_flags_it`.)
//!
//! The preset's own limits on a whole cycle: `muev` (44 A charge, 300 A discharge) on UDDS,
//! where the separately excited machine's regeneration once returned 48.1 A (`drive/dc.rs`, the
//! charge side). And what no controller can hold is reported apart (`Limits::BATTERY_EXCEEDED`,
//! the summary's `charge_limit_exceeded_s`): a permanent-magnet machine driven downhill above
//! the speed where its back-EMF equals the bus, whose current returns through the chopper's
//! free-wheel diode at `(V_bus − K·ω)/R_a` whatever the duty.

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

/// Checks every row as it is recorded (a whole cycle's rows are not kept): the rows within 0.5 %
/// of the pack's charge limit (the drive holds it at 0.1 % below, `drive/dc.rs`).
struct ChargeRows {
    limit_a: f64,
    at_limit_s: f64,
    unflagged: Vec<(f64, f64, Limits)>,
}

impl Recorder for ChargeRows {
    fn record(&mut self, r: &StepRecord) {
        if -r.battery_current_a >= 0.995 * self.limit_a {
            self.at_limit_s += r.dt_s;
            if !r.limits.contains(Limits::BATTERY) {
                self.unflagged.push((r.time_s, r.battery_current_a, r.limits));
            }
        }
    }
}

/// `muev` on the whole UDDS under the preset's torque control, RK4 at the drive's recommended
/// step (as `tractive run --mode dynamic` runs it): the pack's charge current stays within its
/// 44 A as the discharge current stays within its 300 A, to the same 1e-6 of the limit; it is
/// at the limit for seconds, so the bound is not vacuous, and those rows are flagged (but for a
/// few passing through as the request falls and the limit lets go: under 5 %);
/// nothing is reported beyond either limit; the energy audit closes. Before the charge side
/// was fixed the peak was 48.1 A (`drive/dc.rs`).
#[test]
fn muev_on_udds_holds_the_packs_charge_limit_as_its_discharge_limit() {
    let v = Vehicle::load("muev").unwrap();
    let (dis_a, chg_a) = (v.battery.max_discharge_current_a(), v.battery.max_charge_current_a());
    assert_eq!((dis_a, chg_a), (300.0, 44.0), "the preset's limits");
    let cycle = DriveCycle::builtin("udds").unwrap();
    let mut sim = Dynamic::new(v.clone(), v.dynamic_parts().unwrap(), None).unwrap();
    let dt = sim.recommended_dt_s();
    let mut rows = ChargeRows { limit_a: chg_a, at_limit_s: 0.0, unflagged: Vec::new() };
    sim.run(&cycle, &DynamicOptions::new(dt, 0.01).unwrap(), &mut rows).unwrap();
    let s = sim.summary(&cycle);
    eprintln!(
        "muev UDDS: peak charge {:.4} A, peak discharge {:.4} A, at the charge limit {:.2} s, audit {:.2e}",
        s.peak_charge_current_a, s.peak_discharge_current_a, rows.at_limit_s, s.audit_residual_fraction
    );
    assert!(s.peak_discharge_current_a <= dis_a * (1.0 + 1e-6), "{}", s.peak_discharge_current_a);
    assert!(s.peak_charge_current_a <= chg_a * (1.0 + 1e-6), "{}", s.peak_charge_current_a);
    assert!(s.charge_limit_exceeded_s.is_none() && s.peak_charge_current_excess_a.is_none(), "{s:?}");
    assert!(s.discharge_limit_exceeded_s.is_none(), "{:?}", s.discharge_limit_exceeded_s);
    assert!(rows.at_limit_s >= 1.0, "at the charge limit only {} s", rows.at_limit_s);
    let near = rows.at_limit_s / 0.01;
    assert!(
        (rows.unflagged.len() as f64) < 0.05 * near,
        "rows at the charge limit unflagged: {:?}",
        &rows.unflagged[..3.min(rows.unflagged.len())]
    );
    assert!(s.audit_residual_fraction < 1e-6, "{}", s.audit_residual_fraction);
}

/// Rows kept where the pack's charge current is beyond its limit by more than 1 %.
struct Beyond {
    limit_a: f64,
    rows: Vec<StepRecord>,
    unflagged: usize,
}

impl Recorder for Beyond {
    fn record(&mut self, r: &StepRecord) {
        if -r.battery_current_a > 1.01 * self.limit_a {
            self.unflagged += usize::from(!r.limits.contains(Limits::BATTERY_EXCEEDED));
            self.rows.push(*r);
        }
    }
}

/// `muev`'s body and pack with a permanent-magnet DC machine (K = 0.1 V·s/rad, R_a = 0.03 Ω, no
/// friction) on its two-quadrant chopper, asked for 22 m/s down a 15 % grade: above
/// `V_bus/K` ≈ 398 rad/s (19.6 m/s) the back-EMF is above the bus, and at full duty (the
/// driver's pedal is down: the drive asks to motor) the armature current is
/// `(V_bus − K·ω)/R_a` < 0, returned through the chopper's free-wheel diode whatever the
/// controller does (no field to weaken). Its torque holds the kart at ≈ 21.8 m/s
/// (≈ 428 rad/s, ≈ −101 A), and the pack takes ≈ 96 A against its 44 A: the run reports the
/// time and the peak beyond the limit (`charge_limit_exceeded_s`, `peak_charge_current_excess_a`
/// = peak − 44 A) and flags every such row `Limits::BATTERY_EXCEEDED`; the settled rows'
/// armature current is the closed form above and the pack's current the chopper's through the
/// converter, `η_c·i_a` (η_c = 0.95).
#[test]
fn a_current_no_duty_can_hold_is_reported_beyond_the_charge_limit() {
    let preset = tractive::presets::vehicle_toml("muev").unwrap();
    let (start, stop) =
        (preset.find("\n[motor]\n").unwrap() + 1, preset.find("\n[motor_controller]").unwrap() + 1);
    let motor = r#"[motor]
model = "permanent_magnet_dc"
rotor_inertia_kgm2 = 8.2e-5
armature_resistance_ohm = 0.03
armature_inductance_h = 7.2e-5
flux_constant_v_s_per_rad = 0.1
[motor.friction]
coulomb_torque_nm = 0.0
viscous_nm_s_per_rad = 0.0
"#;
    let text = format!("{}{motor}{}", &preset[..start], &preset[stop..]);
    let v = Vehicle::from_toml_str(&text, "muev, PM DC machine", None).unwrap();
    let grade = (0.15f64).atan();
    let t = vec![0.0, 15.0, 60.0];
    let cycle = DriveCycle::new("downhill", t, vec![0.0, 22.0, 22.0], vec![-grade; 3]).unwrap();
    let mut sim = Dynamic::new(v.clone(), v.dynamic_parts().unwrap(), None).unwrap();
    let dt = sim.recommended_dt_s();
    let mut beyond = Beyond { limit_a: 44.0, rows: Vec::new(), unflagged: 0 };
    sim.run(&cycle, &DynamicOptions::new(dt, 0.01).unwrap(), &mut beyond).unwrap();
    let s = sim.summary(&cycle);
    let exceeded_s = s.charge_limit_exceeded_s.expect("the excess is reported");
    let excess_a = s.peak_charge_current_excess_a.expect("with its peak");
    eprintln!(
        "PM downhill: peak charge {:.2} A, beyond 44 A for {exceeded_s:.2} s (peak excess {excess_a:.2} A), {} rows beyond 1 %",
        s.peak_charge_current_a,
        beyond.rows.len()
    );
    assert!(
        (excess_a - (s.peak_charge_current_a - 44.0)).abs() < 1e-9,
        "{excess_a} vs {}",
        s.peak_charge_current_a
    );
    assert!(exceeded_s >= 10.0 && excess_a > 44.0, "{exceeded_s} s, {excess_a} A");
    assert!(
        beyond.rows.len() > 1000 && beyond.unflagged == 0,
        "{} rows, {} unflagged",
        beyond.rows.len(),
        beyond.unflagged
    );
    // Settled (from 30 s): full duty, and the currents of the closed form.
    let mut checked = 0;
    for r in beyond.rows.iter().filter(|r| r.time_s > 30.0) {
        let closed = (r.duty_1 * r.battery_voltage_v - 0.1 * r.motor_speed_radps) / 0.03;
        assert!(r.duty_1 > 0.999, "t = {} s: duty {}", r.time_s, r.duty_1);
        assert!(
            (r.winding_current_1_a - closed).abs() < 0.02 * closed.abs(),
            "t = {} s: {} A vs {closed} A",
            r.time_s,
            r.winding_current_1_a
        );
        assert!(
            (r.battery_current_a - 0.95 * r.winding_current_1_a).abs() < 0.02 * r.battery_current_a.abs(),
            "t = {} s: {} A vs {} A",
            r.time_s,
            r.battery_current_a,
            r.winding_current_1_a
        );
        checked += 1;
    }
    assert!(checked > 1000, "{checked} rows settled");
    assert!(s.audit_residual_fraction < 1e-6, "{}", s.audit_residual_fraction);
}
