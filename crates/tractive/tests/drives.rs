//! The dynamic mode's physical drives (`drive/`): the PMSM under field-oriented
//! control in both modes, 000's Alltrax duty law, the time-rated current limit of a DC drive, and
//! the MUEV's full-throttle chatter on NEDC (regression). Example vehicles: `examples/vehicles/`.

use std::path::{Path, PathBuf};

use tractive::control::alltrax::{Alltrax, AlltraxConfig};
use tractive::cycle::DriveCycle;
use tractive::machines::LossModel;
use tractive::power::{CurrentLimit, CurrentLimitState, CurrentRating};
use tractive::presets::vehicle_toml;
use tractive::sim::{Dynamic, DynamicOptions, QuasiStatic, Recorder, StepRecord};
use tractive::vehicle::Vehicle;

/// The records of a run (every sample).
#[derive(Default)]
struct Rows(Vec<StepRecord>);

impl Recorder for Rows {
    fn record(&mut self, s: &StepRecord) {
        self.0.push(*s);
    }
}

fn example(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/vehicles").join(name)
}

fn i3_pmsm() -> Vehicle {
    Vehicle::from_path(&example("bmw-i3-pmsm.toml")).unwrap()
}

/// The example's text with a change, loaded as a vehicle.
fn edited(text: &str, from: &str, to: &str) -> Vehicle {
    assert!(text.contains(from), "{from}");
    Vehicle::from_toml_str(&text.replace(from, to), "edited", None).unwrap()
}

/// The i3 PMSM example with an ideal inverter (its `[motor_controller.inverter]` table removed).
fn i3_pmsm_ideal_inverter() -> Vehicle {
    let text = std::fs::read_to_string(example("bmw-i3-pmsm.toml")).unwrap();
    let start = text.find("[motor_controller.inverter]").unwrap();
    let end = text.find("[converter]").unwrap();
    Vehicle::from_toml_str(&format!("{}{}", &text[..start], &text[end..]), "ideal", None).unwrap()
}

fn dynamic(v: &Vehicle) -> Dynamic {
    Dynamic::new(v.clone(), v.dynamic_parts().unwrap(), None).unwrap()
}

/// A cycle holding `speed` for `seconds` (the vehicle starts at that speed).
fn cruise(speed: f64, seconds: usize) -> DriveCycle {
    let t: Vec<f64> = (0..=seconds).map(|k| k as f64).collect();
    let n = t.len();
    DriveCycle::new("cruise", t, vec![speed; n], vec![0.0; n]).unwrap()
}

/// `(dynamic record, quasi-static record)` after a 60 s cruise at `speed`, at the same SOC.
fn cruise_both_modes(v: &Vehicle, speed: f64) -> (StepRecord, StepRecord) {
    let mut sim = dynamic(v);
    let dt = sim.recommended_dt_s();
    sim.run(&cruise(speed, 60), &DynamicOptions::new(dt, 1.0).unwrap(), &mut ()).unwrap();
    let rec = *sim.step(speed, speed, speed, 0.0, dt).unwrap();
    assert!((rec.speed_mps - speed).abs() < 1e-6, "{} m/s", rec.speed_mps);
    let mut qs = QuasiStatic::new(v.clone(), Some(rec.soc)).unwrap();
    qs.reset_motion(0.0, rec.speed_mps);
    (rec, qs.step(rec.speed_mps, 0.0, 1.0))
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

fn pmsm_drive(v: &Vehicle) -> &tractive::machines::PmsmQuasiStatic {
    match &v.machine.losses {
        LossModel::Pmsm(q) => q,
        _ => panic!("not a PMSM"),
    }
}

#[test]
fn pmsm_steady_cruise_equals_the_quasi_static_answer() {
    // Ideal inverter: where the operating point does not depend on the bus voltage (MTPA), the
    // dynamic steady state is the quasi-static answer.
    let ideal = i3_pmsm_ideal_inverter();
    for speed in [5.0, 10.0, 15.0] {
        let (d, q) = cruise_both_modes(&ideal, speed);
        eprintln!(
            "ideal inverter, {speed} m/s: torque {:.9} vs {:.9} N·m, P_e {:.6} vs {:.6} W, P_batt {:.6} vs {:.6} W, i_d {:.3} A",
            d.motor_torque_nm,
            q.motor_torque_nm,
            d.power_motor_electrical_w,
            q.power_motor_electrical_w,
            d.power_battery_w,
            q.power_battery_w,
            d.winding_current_1_a
        );
        assert!(rel(d.motor_torque_nm, q.motor_torque_nm) < 1e-6, "{speed}: torque");
        assert!(rel(d.power_motor_electrical_w, q.power_motor_electrical_w) < 1e-6, "{speed}: P_e");
        assert!(rel(d.power_battery_w, q.power_battery_w) < 1e-6, "{speed}: P_batt");
    }
    // With the inverter: its switching loss scales with the bus voltage, which the quasi-static
    // mode takes at the initial open-circuit voltage; at the dynamic run's own bus voltage the
    // quasi-static operating point gives the same power (1e-6), the full quasi-static step
    // differs by the sag (< 1e-4). In field weakening (30 m/s) the references keep 5 % voltage
    // margin: the steady state is the quasi-static point at 95 % of the bus.
    let v = i3_pmsm();
    let q = pmsm_drive(&v);
    let w = |speed: f64| v.motor_speed_radps(speed);
    for (speed, margin) in [(5.0, 1.0), (15.0, 1.0), (30.0, 0.95)] {
        let (d, qs) = cruise_both_modes(&v, speed);
        // The currents of the quasi-static point at the references' voltage, the inverter's
        // switching loss at the bus it switches.
        let op = q
            .machine
            .operating_point_for_torque(d.motor_torque_nm, w(speed), margin * d.battery_voltage_v)
            .unwrap();
        let at_bus =
            op.power.input_w + q.inverter_loss_w(op.d_current_a, op.q_current_a, d.battery_voltage_v);
        eprintln!(
            "inverter, {speed} m/s: P_e {:.6} W, at its bus {:.6} W ({:.1e}), quasi-static step {:.6} W ({:.1e}), i_d {:.3} A",
            d.power_motor_electrical_w,
            at_bus,
            rel(d.power_motor_electrical_w, at_bus),
            qs.power_motor_electrical_w,
            rel(d.power_motor_electrical_w, qs.power_motor_electrical_w),
            d.winding_current_1_a
        );
        assert!(rel(d.motor_torque_nm, qs.motor_torque_nm) < 1e-6, "{speed}: torque");
        assert!(rel(d.power_motor_electrical_w, at_bus) < 1e-6, "{speed}: P_e at the bus voltage");
        if margin == 1.0 {
            assert!(rel(d.power_motor_electrical_w, qs.power_motor_electrical_w) < 1e-4, "{speed}");
        }
    }
}

/// Heavy (a whole UDDS at 0.2 ms): release builds only.
#[cfg(not(debug_assertions))]
#[test]
fn pmsm_vehicle_follows_udds_and_the_audit_closes() {
    let v = i3_pmsm();
    let mut sim = dynamic(&v);
    let dt = sim.recommended_dt_s();
    let udds = DriveCycle::builtin("udds").unwrap();
    let mut rows = Rows::default();
    sim.run(&udds, &DynamicOptions::new(dt, 0.1).unwrap(), &mut rows).unwrap();
    let s = sim.summary(&udds);
    let rms = s.speed_rms_error_mps.unwrap();
    // The inverter's limits hold throughout: |i_dq| ≤ I_max, |v_dq| ≤ V_dc/√3 (duties are v/V_max).
    let i_max = rows.0.iter().map(|r| r.winding_current_1_a.hypot(r.winding_current_2_a)).fold(0.0, f64::max);
    let m_max = rows.0.iter().map(|r| r.duty_1.hypot(r.duty_2)).fold(0.0, f64::max);
    eprintln!(
        "i3 PMSM, UDDS at {dt:.3e} s: rms {rms:.3} m/s, audit {:.2e}, {:.1} Wh/km, peak |i| {i_max:.1} A, peak modulation {m_max:.4}",
        s.audit_residual_fraction, s.battery_net_wh_per_km
    );
    // The quasi-static mode on the same file (one parameter set, one loss model): the modes differ
    // by the driver's trace error and the dynamic mode's field weakening at the sagging bus.
    let qs =
        tractive::sim::run_quasi_static(&v, &udds, &tractive::sim::RunOptions::default()).unwrap().summary;
    let diff = rel(s.battery_net_wh_per_km, qs.battery_net_wh_per_km);
    eprintln!(
        "quasi-static {:.1} Wh/km (audit {:.1e}): dynamic − quasi-static {:+.2} %",
        qs.battery_net_wh_per_km,
        qs.audit_residual_fraction,
        100.0 * (s.battery_net_wh_per_km / qs.battery_net_wh_per_km - 1.0)
    );
    assert!(diff < 0.01, "{diff}");
    assert!(rms < 0.3, "rms {rms}");
    assert!(s.audit_residual_fraction < 5e-3, "audit {}", s.audit_residual_fraction);
    assert!(i_max <= 351.0 * (1.0 + 1e-3), "{i_max} A");
    assert!(m_max <= 1.0 + 1e-9, "{m_max}");
    for (k, l) in &s.losses_kwh {
        assert!(*l >= -1e-9, "loss {k} = {l}");
    }
}

#[test]
fn quasi_static_losses_are_positive_over_the_envelope() {
    // P_e − T·ω is the sum of the operating point's losses (1e-9) and never negative, motoring and
    // generating, at 40 speeds × 20 torques of each machine's envelope.
    let pmsm = i3_pmsm();
    let muev = Vehicle::load("muev").unwrap();
    for v in [&pmsm, &muev] {
        let m = &v.machine;
        let w_max = m.max_speed_radps();
        let mut worst = f64::INFINITY;
        for i in 1..=40 {
            let w = w_max * f64::from(i) / 40.0;
            for j in 1..=20 {
                let f = f64::from(j) / 20.0;
                for t in [f * m.max_motoring_torque_nm(w), -f * m.max_regen_torque_nm(w)] {
                    let p_e = m.electrical_power_w(w, t);
                    let loss = p_e - t * w;
                    let expected = match &m.losses {
                        LossModel::Pmsm(q) => {
                            q.machine.operating_point_for_torque(t, w, q.supply_v).map(|op| {
                                let p = op.power;
                                p.copper_loss_w
                                    + p.iron_loss_w
                                    + p.friction_loss_w
                                    + q.inverter_loss_w(op.d_current_a, op.q_current_a, q.supply_v)
                            })
                        }
                        LossModel::Dc(q) => q
                            .machine
                            .operating_point_for_torque(t, w, &q.limits)
                            .map(|op| op.power.electrical_input_w - op.power.mechanical_output_w),
                        _ => unreachable!(),
                    };
                    if let Some(e) = expected {
                        assert!((loss - e).abs() <= 1e-9 * p_e.abs().max(1.0), "{}: {loss} vs {e}", v.name);
                    }
                    assert!(loss >= 0.0, "{}: loss {loss} W at {t} N·m, {w} rad/s", v.name);
                    if t > 0.0 {
                        worst = worst.min(t * w / p_e);
                    }
                }
            }
        }
        eprintln!("{}: lowest motoring efficiency over the envelope {worst:.4}", v.name);
        assert!(worst > 0.0 && worst < 1.0);
    }
}

#[test]
fn alltrax_duties_follow_the_pedal_and_the_audit_closes() {
    let v = Vehicle::from_path(&example("muev-alltrax.toml")).unwrap();
    let controller = include_str!("../validation/dc/000-table4-controller/controller.toml");
    let alltrax =
        Alltrax::from_config(&toml::from_str::<AlltraxConfig>(controller).unwrap(), "controller").unwrap();
    let udds = DriveCycle::builtin("udds").unwrap();
    let n = 201;
    let start = DriveCycle::new(
        "udds-200s",
        udds.time_s()[..n].to_vec(),
        udds.speed_mps()[..n].to_vec(),
        vec![0.0; n],
    )
    .unwrap();
    let mut sim = dynamic(&v);
    let dt = sim.recommended_dt_s();
    let mut rows = Rows::default();
    // Every step recorded: a record's end state is the next step's measured current.
    sim.run(&start, &DynamicOptions::new(dt, dt).unwrap(), &mut rows).unwrap();
    let s = sim.summary(&start);
    let (mut worst_a, mut worst_f, mut moving) = (0.0f64, 0.0f64, 0);
    for w in rows.0.windows(2) {
        let (prev, r) = (&w[0], &w[1]);
        worst_a = worst_a.max((r.duty_1 - alltrax.armature_duty(r.throttle)).abs());
        worst_f = worst_f.max((r.duty_2 - alltrax.field_duty(r.throttle, prev.winding_current_1_a)).abs());
        moving += usize::from(r.throttle > 0.0);
    }
    eprintln!(
        "MUEV + Alltrax, UDDS 0–200 s: audit {:.2e}, rms {:.3} m/s, duty errors {worst_a:.1e} / {worst_f:.1e} over {moving} throttle steps, regen {:.3e} kWh, friction brakes {:.4} kWh of {:.4} kWh braking",
        s.audit_residual_fraction,
        s.speed_rms_error_mps.unwrap(),
        s.battery_regen_kwh,
        s.losses_kwh["friction_brakes"],
        s.wheel_braking_kwh
    );
    assert!(moving > 10_000);
    assert!(worst_a < 1e-12 && worst_f < 1e-12, "{worst_a} {worst_f}");
    assert!(s.audit_residual_fraction < 5e-3, "audit {}", s.audit_residual_fraction);
    // One-quadrant armature, no regeneration modelled: nothing flows back to the battery, and the
    // only braking torque of the machine is its own friction (000 eq. 1: 0.746694·tanh(ω/1 rad/s)
    // + 0.00589·ω N·m); the friction brakes do the rest.
    assert_eq!(s.battery_regen_kwh, 0.0);
    let drag = rows
        .0
        .iter()
        .map(|r| {
            let w = r.motor_speed_radps;
            r.motor_torque_nm + 0.746694 * w.tanh() + 0.00589 * w
        })
        .fold(f64::INFINITY, f64::min);
    assert!(drag >= -1e-9, "{drag}");
    assert!(s.losses_kwh["friction_brakes"] > 0.5 * s.wheel_braking_kwh);
    // Open-loop duties: the default driver (tuned for torque control) follows less closely.
    assert!(s.speed_rms_error_mps.unwrap() < 1.0);
}

/// 000's MUEV loaded to 2 t with 000's DC-X 600 ratings (600 A for 2 min, 350 A for 5 min, 250 A
/// for 1 h) and a battery four strings strong, so that the controller, not the battery, limits.
fn heavy_muev_with_rated_controller() -> Vehicle {
    let text = vehicle_toml("muev")
        .unwrap()
        .replace("payload_mass_kg = 75.0", "payload_mass_kg = 1820.0")
        .replace("strings_in_parallel = 1", "strings_in_parallel = 4")
        .replace("max_discharge_current_a = 300.0", "max_discharge_current_a = 1200.0");
    edited(
        &text,
        "[converter]",
        "[motor_controller.current_limit]\nmodel = \"time_ratings\"\nfoldback_s = 1.0\nratings = [\n  { current_a = 600.0, duration_s = 120.0 },\n  { current_a = 350.0, duration_s = 300.0 },\n  { current_a = 250.0, duration_s = 3600.0 },\n]\n\n[converter]",
    )
}

/// Asks for 3 m/s from rest on a constant `grade_rad` for `seconds`; records every 10 ms.
fn hill_run(v: &Vehicle, grade_rad: f64, seconds: u32) -> Vec<StepRecord> {
    let t: Vec<f64> = (0..=seconds).map(f64::from).collect();
    let mut speed = vec![3.0; t.len()];
    speed[0] = 0.0;
    let hill = DriveCycle::new("hill", t.clone(), speed, vec![grade_rad; t.len()]).unwrap();
    let mut sim = dynamic(v);
    let dt = sim.recommended_dt_s();
    let mut rows = Rows::default();
    sim.run(&hill, &DynamicOptions::new(dt, 0.01).unwrap(), &mut rows).unwrap();
    rows.0
}

/// The largest relative gap between the recorded armature current and the limit the thermal
/// model gives when replayed on the recorded currents, where the current is limited (the
/// current at or above the replayed limit's 99 %), and the first time after `after_s` the
/// current falls below `fraction` of `level_a`.
fn replay(rows: &[StepRecord], after_s: f64, level_a: f64, fraction: f64) -> (f64, f64) {
    let rating = |current_a, duration_s| CurrentRating { current_a, duration_s };
    let limit =
        CurrentLimit::fit(&[rating(600.0, 120.0), rating(350.0, 300.0), rating(250.0, 3600.0)], None, 1.0)
            .unwrap();
    let mut th = CurrentLimitState::default();
    let (mut worst, mut drop_s) = (0.0f64, f64::NAN);
    for w in rows.windows(2) {
        th = limit.update(&th, w[0].winding_current_1_a, w[1].time_s - w[0].time_s).0;
        let (i, allowed) = (w[1].winding_current_1_a, limit.allowed_current_a(&th).min(600.0));
        if w[1].time_s > 5.0 && i >= 0.99 * allowed {
            worst = worst.max(rel(i, allowed));
        }
        if drop_s.is_nan() && w[1].time_s > after_s && i < fraction * level_a {
            drop_s = w[1].time_s;
        }
    }
    (worst, drop_s)
}

#[test]
fn time_rated_current_limit_folds_the_armature_current_back_over_minutes() {
    let v = heavy_muev_with_rated_controller();
    let at =
        |rows: &[StepRecord], s: f64| rows.iter().find(|r| r.time_s >= s - 1e-6).unwrap().winding_current_1_a;

    // A 12 % hill (0.12 rad) the vehicle cannot climb even at 600 A: full throttle, standstill.
    // From cold the controller holds 600 A for its 2-minute rating, then the budget is spent and it
    // folds back, within about the 1 s fold-back time, to the continuous 250 A.
    let stall = hill_run(&v, 0.12, 200);
    assert!(stall.iter().all(|r| r.speed_mps == 0.0), "the vehicle moved");
    let (worst, drop_s) = replay(&stall, 5.0, 600.0, 0.99);
    eprintln!(
        "stall: {:.1} A at 60 s, below 594 A from {drop_s:.2} s, {:.1} A at 125 s, {:.1} A at 200 s; replayed limit {worst:.1e}",
        at(&stall, 60.0),
        at(&stall, 125.0),
        at(&stall, 200.0)
    );
    assert!(rel(at(&stall, 60.0), 600.0) < 1e-3);
    assert!((119.0..=122.0).contains(&drop_s), "{drop_s}");
    assert!(rel(at(&stall, 125.0), 250.0) < 1e-2 && rel(at(&stall, 200.0), 250.0) < 1e-3);
    assert!(worst < 1e-2, "{worst}");
    // docs/control.md's table is this run (and the climb's below).
    let doc =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/control.md")).unwrap();
    let has = |s: String| assert!(doc.contains(&s), "docs/control.md should read: {s}");
    has(format!(
        "{:.1} A until {drop_s:.1} s (below 594 A from {drop_s:.2} s: the 2-minute rating), {:.1} A at 125 s, {:.1} A at 200 s",
        at(&stall, 60.0),
        at(&stall, 125.0),
        at(&stall, 200.0)
    ));
    let stall_worst = worst;

    // A 3.4 % hill (0.034 rad) it climbs at 3 m/s on about 350 A after a launch at 600 A: the
    // 5-minute rating (shortened by the launch's heat) runs out, the current folds back to 250 A,
    // the vehicle slows to a stop and holds there on full throttle.
    let climb = hill_run(&v, 0.034, 420);
    let cruise_a = at(&climb, 100.0);
    let (worst, drop_s) = replay(&climb, 20.0, cruise_a, 0.99);
    let last = climb.last().unwrap();
    eprintln!(
        "climb: {:.2} m/s on {cruise_a:.1} A at 100 s, below 99 % of it from {drop_s:.1} s, {:.1} A at 420 s ({:.2} m/s); replayed limit {worst:.1e}",
        climb.iter().find(|r| r.time_s >= 100.0).unwrap().speed_mps,
        last.winding_current_1_a,
        last.speed_mps
    );
    assert!((330.0..370.0).contains(&cruise_a), "{cruise_a}");
    assert!((260.0..=300.0).contains(&drop_s), "{drop_s}");
    assert!(rel(last.winding_current_1_a, 250.0) < 1e-2 && last.speed_mps == 0.0);
    assert!(worst < 1e-2, "{worst}");
    has(format!(
        "climbs at {:.2} m/s on {cruise_a:.1} A; below 99 % of that from {drop_s:.1} s",
        climb.iter().find(|r| r.time_s >= 100.0).unwrap().speed_mps
    ));
    has(format!("within {:.2} % and {:.2} %", 100.0 * stall_worst, 100.0 * worst));
}

/// Sign changes of the sample-to-sample difference of `x` beyond `threshold`, per second.
fn reversals_per_s(rows: &[StepRecord], x: impl Fn(&StepRecord) -> f64, threshold: f64) -> f64 {
    let mut last = 0.0;
    let mut n = 0;
    for w in rows.windows(2) {
        let d = x(&w[1]) - x(&w[0]);
        if d.abs() > threshold {
            if last * d < 0.0 {
                n += 1;
            }
            last = d;
        }
    }
    let span = rows[rows.len() - 1].time_s - rows[0].time_s;
    f64::from(n) / span
}

#[test]
fn muev_full_throttle_on_nedc_does_not_chatter() {
    // NEDC's extra-urban part (780–1180 s), from rest: 000's MUEV cannot reach 90–120 km/h and
    // runs at full throttle, field weakened, on its battery's 300 A limit from about 830 s to
    // 1160 s. Before the references were backed off within the battery's limit and computed at a
    // filtered bus voltage, the armature duty chattered 0…100 % (25 reversals/s), the field duty
    // 0…100 % (50/s) and the vehicle stalled at 5 m/s.
    let nedc = DriveCycle::builtin("nedc").unwrap();
    let k0 = nedc.time_s().iter().position(|&t| t >= 780.0).unwrap();
    let t: Vec<f64> = nedc.time_s()[k0..].iter().map(|t| t - 780.0).collect();
    let n = t.len();
    let eudc = DriveCycle::new("nedc-780s", t, nedc.speed_mps()[k0..].to_vec(), vec![0.0; n]).unwrap();
    let v = Vehicle::load("muev").unwrap();
    let mut sim = dynamic(&v);
    let dt = sim.recommended_dt_s();
    let mut rows = Rows::default();
    sim.run(&eudc, &DynamicOptions::new(dt, 0.01).unwrap(), &mut rows).unwrap();
    let s = sim.summary(&eudc);
    let window: Vec<StepRecord> =
        rows.0.iter().filter(|r| (50.0..=380.0).contains(&r.time_s)).copied().collect();
    let armature = reversals_per_s(&window, |r| r.duty_1, 1e-3);
    let field = reversals_per_s(&window, |r| r.duty_2, 1e-3);
    let current = reversals_per_s(&window, |r| r.winding_current_1_a, 0.5);
    let full: Vec<&StepRecord> = window.iter().filter(|r| r.throttle >= 1.0).collect();
    let i_batt = full.iter().map(|r| r.battery_current_a).fold(f64::NAN, f64::max);
    let i_batt_min = full.iter().map(|r| r.battery_current_a).fold(f64::NAN, f64::min);
    let v_max = window.iter().map(|r| r.speed_mps).fold(0.0, f64::max);
    eprintln!(
        "MUEV, NEDC 830–1160 s: reversals/s armature duty {armature:.3}, field duty {field:.3}, armature current {current:.3}; \
         full throttle {:.0} s, battery {i_batt_min:.1}…{i_batt:.1} A; top speed {v_max:.2} m/s; audit {:.2e}",
        full.len() as f64 * 0.01,
        s.audit_residual_fraction
    );
    assert!(armature < 0.2 && field < 1.0 && current < 0.2, "{armature} {field} {current}");
    assert!(i_batt <= 300.0 * (1.0 + 1e-3), "{i_batt} A");
    assert!(v_max > 18.0, "{v_max}");
    assert!(s.audit_residual_fraction < 1e-6, "{}", s.audit_residual_fraction);
}

#[test]
fn drive_config_errors_name_the_key() {
    let pmsm = std::fs::read_to_string(example("bmw-i3-pmsm.toml")).unwrap();
    let muev = vehicle_toml("muev").unwrap();
    let field = |text: String| match Vehicle::from_toml_str(&text, "t", None) {
        Err(tractive::error::LoadError::Param { error, .. }) => error.field().to_owned(),
        other => panic!("{:?}", other.map(|v| v.name)),
    };
    let controller = pmsm.find("[motor_controller]").unwrap();
    let converter = pmsm.find("[converter]").unwrap();
    assert_eq!(field(format!("{}{}", &pmsm[..controller], &pmsm[converter..])), "motor_controller");
    assert_eq!(
        field(pmsm.replace("switching_reference_current_a = 400.0", "switching_reference_current_a = 0.0")),
        "motor_controller.inverter.switching_reference_current_a"
    );
    assert_eq!(
        field(pmsm.replace(
            "rotor_inertia_kgm2 = 0.04 ",
            "rotor_inertia_kgm2 = 0.04\ncurrent_loop_bandwidth_hz = 500.0 "
        )),
        "motor_controller.current_loop_bandwidth_hz"
    );
    assert_eq!(
        field(pmsm.replace(
            "max_speed_rpm = 11600.0          # as",
            "max_field_current_a = 1.0\nmax_speed_rpm = 11600.0 # as"
        )),
        "motor_controller.max_field_current_a"
    );
    let inverter = &pmsm[pmsm.find("[motor_controller.inverter]").unwrap()..converter];
    assert_eq!(
        field(muev.replace("[converter]", &format!("{inverter}[converter]"))),
        "motor_controller.inverter"
    );
    let alltrax = std::fs::read_to_string(example("muev-alltrax.toml")).unwrap();
    assert_eq!(
        field(alltrax.replace("duty_fraction = [0.0, 0.0478", "duty_fraction = [0.0, 1.2")),
        "motor_controller.alltrax.armature_duty.duty_fraction[1]"
    );
    let series = vehicle_toml("golf-cart").unwrap();
    let block =
        &alltrax[alltrax.find("[motor_controller.alltrax]").unwrap()..alltrax.find("[converter]").unwrap()];
    assert_eq!(
        field(series.replace("[converter]", &format!("{block}[converter]"))),
        "motor_controller.alltrax"
    );
    assert_eq!(
        field(muev.replace(
            "[converter]",
            "[motor_controller.current_limit]\nmodel = \"thermal\"\npeak_current_a = 600.0\ncontinuous_current_a = 700.0\ntime_constant_s = 263.0\nloss_exponent = 1.14\nfoldback_s = 1.0\n\n[converter]"
        )),
        "motor_controller.current_limit.continuous_current_a"
    );
}

#[test]
fn a_bus_with_no_power_to_spare_gives_zero_torque() {
    // An auxiliary load beyond what the battery can deliver leaves the drives no discharge power:
    // even zero torque (a PMSM field weakening at 30 m/s) draws some, so the references fall back
    // to zero torque — the least the drive can draw — instead of failing. (A DC drive's choppers
    // are held off by the battery's bus-current limit: `dc_choppers_are_held_off_without_power`.)
    let pmsm = std::fs::read_to_string(example("bmw-i3-pmsm.toml")).unwrap();
    let speed = 30.0;
    let text = format!("{pmsm}\n[[auxiliary]]\nname = \"load bank\"\npower_w = 1.0e6\n");
    let v = Vehicle::from_toml_str(&text, "loaded", None).unwrap();
    let mut sim = dynamic(&v);
    let dt = sim.recommended_dt_s();
    let mut rows = Rows::default();
    sim.run(&cruise(speed, 2), &DynamicOptions::new(dt, 0.1).unwrap(), &mut rows).unwrap();
    // The second second: the drive's transients from zero current have died down.
    let late: Vec<f64> = rows.0.iter().filter(|r| r.time_s > 1.0).map(|r| r.motor_torque_nm).collect();
    let mean = late.iter().sum::<f64>() / late.len() as f64;
    let worst = late.iter().fold(0.0f64, |a, t| a.max(t.abs()));
    eprintln!("{}: motor torque over 1–2 s: mean {mean:.3e}, largest {worst:.3} N·m", v.name);
    assert!(mean.abs() < 0.05 && worst < 0.5, "{mean} {worst}");
}

#[test]
fn dc_choppers_are_held_off_without_power() {
    // The same load bank on `muev` at 8 m/s: the battery can give the choppers no current, so
    // both duties are held at zero (flagged battery-limited) and the motor carries only its
    // friction, at most 000 eq. 1's `T_CF + b·ω` at the starting speed (the kart slows).
    let text =
        format!("{}\n[[auxiliary]]\nname = \"load bank\"\npower_w = 1.0e6\n", vehicle_toml("muev").unwrap());
    let v = Vehicle::from_toml_str(&text, "loaded", None).unwrap();
    let mut sim = dynamic(&v);
    let dt = sim.recommended_dt_s();
    let mut rows = Rows::default();
    sim.run(&cruise(8.0, 2), &DynamicOptions::new(dt, 0.1).unwrap(), &mut rows).unwrap();
    let w0 = 8.0 * 4.0 / 0.2032;
    let friction = 0.746694 + 0.00589 * w0;
    for r in rows.0.iter().filter(|r| r.time_s > 1.0) {
        // The field chopper off; the armature may only regenerate (its bus current ≤ 0).
        assert_eq!(r.duty_2, 0.0, "t = {}", r.time_s);
        assert!(r.duty_1 == 0.0 || r.winding_current_1_a <= 0.0, "t = {}", r.time_s);
        assert!(r.limits.contains(tractive::sim::Limits::BATTERY), "t = {}", r.time_s);
        assert!(r.motor_torque_nm <= 0.0 && r.motor_torque_nm >= -friction * 1.001, "{}", r.motor_torque_nm);
    }
}

#[test]
fn pmsm_current_loops_recover_from_saturation_in_field_weakening() {
    // The i3 drive alone at 30 m/s (5 123 rad/s electrical: 1.65 × the back-EMF the 354.7 V bus
    // can hold) starting from zero current, at the recommended step and a quarter of it: the
    // voltage saturates at once; the loops must pull the currents back onto the references.
    use tractive::control::{CurrentControlInputs, CurrentController, CurrentControllerState};
    use tractive::drive::{DriveControlState, DriveRequest, drive_for};
    let v = i3_pmsm();
    let drive = drive_for(&v.machine, v.motor_controller.as_ref(), v.converter).unwrap();
    let q = pmsm_drive(&v);
    let (w, bus) = (v.motor_speed_radps(30.0), 354.7);
    let rk4 = |x: &mut [f64; 2], f: &dyn Fn(&[f64; 2]) -> [f64; 2], dt: f64| {
        let k1 = f(x);
        let k2 = f(&[x[0] + 0.5 * dt * k1[0], x[1] + 0.5 * dt * k1[1]]);
        let k3 = f(&[x[0] + 0.5 * dt * k2[0], x[1] + 0.5 * dt * k2[1]]);
        let k4 = f(&[x[0] + dt * k3[0], x[1] + dt * k3[1]]);
        for i in 0..2 {
            x[i] += dt / 6.0 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
        }
    };
    for (torque, div) in [(0.0, 1.0), (50.0, 1.0), (0.0, 4.0), (50.0, 4.0)] {
        let dt = drive.recommended_dt_s() / div;
        let steps = (1.0 / dt) as usize;
        let (mut s, mut x) = (DriveControlState::default(), [0.0; 2]);
        let mut dev = [0.0f64; 10];
        let req = DriveRequest { torque_nm: torque, ..DriveRequest::default() };
        for k in 0..steps {
            let limits = drive.torque_limits_nm(w, bus);
            let (ns, cmd) =
                drive.control(&s, &x, &req, w, bus, limits, (1e9, 1e9), (f64::INFINITY, f64::INFINITY), dt);
            s = ns;
            rk4(&mut x, &|x| drive.evaluate(x, &cmd, w, bus).dx, dt);
            let e = (x[0] - s.current_ref_a[0]).abs().max((x[1] - s.current_ref_a[1]).abs());
            let b = (k * 10 / steps).min(9);
            dev[b] = dev[b].max(e);
        }
        // dq_current.rs's own update (decoupling from the measured currents) on the same
        // references, for comparison.
        let cc = &CurrentController::new(
            &q.machine,
            v.motor_controller.as_ref().unwrap().current_loop_bandwidth_hz,
        )
        .unwrap();
        let (mut c, mut y) = (CurrentControllerState::default(), [0.0; 2]);
        let mut dev_measured = 0.0f64;
        for k in 0..steps {
            let u = CurrentControlInputs {
                d_current_ref_a: s.current_ref_a[0],
                q_current_ref_a: s.current_ref_a[1],
                d_current_a: y[0],
                q_current_a: y[1],
                speed_radps: w,
                dc_voltage_v: bus,
            };
            let (nc, out) = cc.update(&c, &u, dt);
            c = nc;
            let u = tractive::machines::pmsm::PmsmInputs {
                d_voltage_v: out.d_voltage_ref_v,
                q_voltage_v: out.q_voltage_ref_v,
                speed_radps: w,
            };
            let f = |x: &[f64; 2]| {
                let st = tractive::machines::pmsm::PmsmState { d_current_a: x[0], q_current_a: x[1] };
                let d = q.machine.derivatives(&st, &u);
                [d.d_current_a, d.q_current_a]
            };
            rk4(&mut y, &f, dt);
            if k > steps / 2 {
                dev_measured = dev_measured
                    .max((y[0] - s.current_ref_a[0]).abs().max((y[1] - s.current_ref_a[1]).abs()));
            }
        }
        eprintln!(
            "{torque} N·m, Δt/{div}: refs {:.1}, {:.1} A; worst |i − i*| per 0.1 s {dev:.2?} A; measured-current decoupling, last 0.5 s: {dev_measured:.0} A",
            s.current_ref_a[0], s.current_ref_a[1]
        );
        assert!(dev[1] < 8.0 && dev[5] < 2.0 && dev[9] < 1.0, "{dev:?}");
    }
}

/// The MUEV with the Alltrax controller under an open-loop pedal: `throttle` (fraction) held
/// from t = 0 for `seconds`, from rest; every step recorded.
fn alltrax_pedal_run(throttle: f64, seconds: u32) -> (Vec<StepRecord>, tractive::sim::Summary) {
    alltrax_pedal_run_on(throttle, seconds, 0.0, &[])
}

/// As [`alltrax_pedal_run`] on a constant grade (rad), with `edits` (from, to) to the vehicle file.
fn alltrax_pedal_run_on(
    throttle: f64,
    seconds: u32,
    grade_rad: f64,
    edits: &[(&str, &str)],
) -> (Vec<StepRecord>, tractive::sim::Summary) {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("pedals.csv"),
        format!("time_s,throttle\n0,{throttle}\n{seconds},{throttle}\n"),
    )
    .unwrap();
    let mut text = std::fs::read_to_string(example("muev-alltrax.toml")).unwrap()
        + "\n[driver]\nmodel = \"open_loop\"\nfile = \"pedals.csv\"\n";
    for (from, to) in edits {
        assert!(text.contains(from), "{from}");
        text = text.replace(from, to);
    }
    let v = Vehicle::from_toml_str(&text, "muev-alltrax+pedals", Some(dir.path())).unwrap();
    let t: Vec<f64> = (0..=seconds).map(f64::from).collect();
    let n = t.len();
    let cycle = DriveCycle::new("pedal", t, vec![0.0; n], vec![grade_rad; n]).unwrap();
    let mut sim = dynamic(&v);
    let dt = sim.recommended_dt_s();
    let mut rows = Rows::default();
    sim.run(&cycle, &DynamicOptions::new(dt, dt).unwrap(), &mut rows).unwrap();
    let s = sim.summary(&cycle);
    (rows.0, s)
}

#[test]
fn alltrax_full_throttle_from_rest_honours_the_battery_and_field_limits() {
    // 000 Fig. 15: 100 % throttle for 10 s from rest. The pack is limited to 300 A (000
    // §III.D.2, `battery.max_discharge_current_a`), the field to 17.4 A
    // (`motor_controller.max_field_current_a`, Table 2's largest), the armature to 600 A
    // (`motor_controller.max_armature_current_a`, the DC-X 600's 2-minute rating). Before the
    // correction the duties followed the pedal law alone: 554.6 A from the pack, 22.2 A in the
    // field, no limit flagged.
    let (rows, s) = alltrax_pedal_run(1.0, 10);
    let peak = |f: fn(&StepRecord) -> f64| rows.iter().map(f).fold(f64::NEG_INFINITY, f64::max);
    let battery_a = peak(|r| r.battery_current_a);
    let field_a = peak(|r| r.winding_current_2_a);
    let armature_a = peak(|r| r.winding_current_1_a);
    eprintln!(
        "MUEV + Alltrax, 100 % throttle 10 s: battery {battery_a:.1} A (summary {:.1} A), field {field_a:.2} A, armature {armature_a:.1} A, battery-limited {:.3} s, motor-limited {:.3} s, {:.2} m/s at 10 s, audit {:.2e}",
        s.peak_discharge_current_a,
        s.battery_limited_s,
        s.motor_limited_s,
        rows.last().unwrap().speed_mps,
        s.audit_residual_fraction
    );
    // Tolerance: the limit loop acts once per control step (the duty is held over a step of
    // ~0.1 ms), so the current may overshoot by what it moves in one step, and the loop's
    // integrator settles within a few milliseconds: 1 % of the limit.
    assert!(battery_a <= 300.0 * 1.01, "battery {battery_a} A");
    assert!(s.peak_discharge_current_a <= 300.0 * 1.01, "{}", s.peak_discharge_current_a);
    assert!(field_a <= 17.4 * 1.01, "field {field_a} A");
    assert!(armature_a <= 600.0 * 1.01, "armature {armature_a} A");
    // The limit is used, not undercut: the pack delivers its 300 A at launch.
    assert!(battery_a >= 300.0 * 0.99, "battery {battery_a} A");
    // And flagged, in the summary and in the records.
    assert!(s.battery_limited_s > 0.1, "battery-limited {} s", s.battery_limited_s);
    assert!(rows.iter().any(|r| r.limits.contains(tractive::sim::Limits::BATTERY)));
    assert!(s.audit_residual_fraction < 5e-3, "audit {}", s.audit_residual_fraction);

    // With two strings (a 600 A pack) the bus no longer sags enough to hold the field down: the
    // law's field duty (1 above ≈ 340 A at full throttle) drove 19.6 A into the field and 760 A
    // through the armature before the correction. The field and armature limits hold now, flagged
    // as motor-limited time.
    let (rows, s) = alltrax_pedal_run_on(
        1.0,
        10,
        0.0,
        &[
            ("strings_in_parallel = 1", "strings_in_parallel = 2"),
            ("max_discharge_current_a = 300.0", "max_discharge_current_a = 600.0"),
        ],
    );
    let peak = |f: fn(&StepRecord) -> f64| rows.iter().map(f).fold(f64::NEG_INFINITY, f64::max);
    let (battery_a, field_a, armature_a) =
        (peak(|r| r.battery_current_a), peak(|r| r.winding_current_2_a), peak(|r| r.winding_current_1_a));
    eprintln!(
        "MUEV + Alltrax, two strings, 100 % throttle 10 s: battery {battery_a:.1} A, field {field_a:.3} A, armature {armature_a:.1} A, battery-limited {:.3} s, motor-limited {:.3} s",
        s.battery_limited_s, s.motor_limited_s
    );
    assert!(field_a <= 17.4 * 1.001, "field {field_a} A");
    assert!(field_a >= 17.4 * 0.999, "field {field_a} A");
    assert!(armature_a <= 600.0 * 1.01, "armature {armature_a} A");
    assert!(battery_a <= 600.0 * 1.01, "battery {battery_a} A");
    assert!(s.motor_limited_s > 0.1, "motor-limited {} s", s.motor_limited_s);
    assert!(s.audit_residual_fraction < 5e-3, "audit {}", s.audit_residual_fraction);
}

#[test]
fn parcar_dynamic_field_follows_001s_base_speed_weakening() {
    // The parcar cruising with its motor at 2500 and 3000 rpm, above 001's 2000 rpm base speed:
    // the dynamic drive's field current settles on 10 A·(2000/n)^(1/0.7) (K = K_m·I_f^0.7 held at
    // K(10 A)·ω_b/ω), and both modes take the same electrical power. Before the correction the
    // field stayed at 10 A at both speeds (the supply voltage was never reached at cruise).
    let v = Vehicle::load("parcar").unwrap();
    for rpm in [2500.0, 3000.0] {
        let speed = rpm * std::f64::consts::PI / 30.0 * v.body.wheel_radius_m / v.driveline.gear_ratio;
        let (d, q) = cruise_both_modes(&v, speed);
        let i_f = 10.0 * (2000.0 / rpm).powf(1.0 / 0.7);
        eprintln!(
            "parcar at {rpm} rpm: field {:.6} A (closed form {i_f:.6} A), P_e {:.3} W dynamic, {:.3} W quasi-static",
            d.winding_current_2_a, d.power_motor_electrical_w, q.power_motor_electrical_w
        );
        assert!(rel(d.winding_current_2_a, i_f) < 1e-6, "{rpm} rpm: {}", d.winding_current_2_a);
        assert!(rel(d.power_motor_electrical_w, q.power_motor_electrical_w) < 1e-6);
    }
}
