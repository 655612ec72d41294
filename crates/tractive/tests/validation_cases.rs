//! The documents' figures that a whole vehicle reproduces, as data: `validation/figures/<case>/
//! case.toml` gives the document, where in it, the figure, its tolerance and where that comes
//! from, what tractive runs to measure it (`measure`, one function here each), and whether the
//! figure passes or is explained (`explanation`, with the evidence this test holds). The test
//! runs every case, checks a passing one against the document within its tolerance and an
//! explained one's evidence (inside its measure function), then renders `docs/validation.md` from
//! the cases and the measured values and fails if the file differs — so every figure in it comes
//! from the code. `TRACTIVE_UPDATE_DOCS=1` rewrites the file.

use std::path::{Path, PathBuf};

use serde::Deserialize;
use tractive::cycle::DriveCycle;
use tractive::sim::{Dynamic, DynamicOptions, Limits, QuasiStatic, Recorder, RunOptions, StepRecord};
use tractive::vehicle::Vehicle;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Case {
    document: String,
    #[serde(rename = "where")]
    where_: String,
    figure: String,
    unit: String,
    document_value: f64,
    tolerance_absolute: Option<f64>,
    tolerance_fraction: Option<f64>,
    tolerance_source: String,
    decimals: usize,
    measure: String,
    result: String,
    how: String,
    explanation: Option<String>,
    data: Option<String>,
}

impl Case {
    /// The tolerance, in the figure's unit.
    fn tolerance(&self) -> f64 {
        match (self.tolerance_absolute, self.tolerance_fraction) {
            (Some(a), None) => a,
            (None, Some(f)) => f * self.document_value.abs(),
            _ => panic!("{}: give one of tolerance_absolute, tolerance_fraction", self.figure),
        }
    }

    fn tolerance_text(&self) -> String {
        match (self.tolerance_absolute, self.tolerance_fraction) {
            (Some(a), _) => format!("±{a} {}", self.unit),
            (_, Some(f)) => format!("±{} %", f * 100.0),
            _ => unreachable!(),
        }
    }
}

/// Measured values with their labels and units (`""`: the case's unit); the first is the case's.
type Measured = Vec<(String, f64, &'static str)>;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

#[derive(Default)]
struct Rows(Vec<StepRecord>);

impl Recorder for Rows {
    fn record(&mut self, s: &StepRecord) {
        self.0.push(*s);
    }
}

/// `text` (a vehicle file) with an open-loop pedal holding `throttle` from rest for `seconds`,
/// run in the dynamic mode, recorded every `sample_s`.
fn pedal_run(
    text: &str,
    throttle: f64,
    seconds: u32,
    sample_s: f64,
) -> (Vec<StepRecord>, tractive::sim::Summary) {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("pedals.csv"),
        format!("time_s,throttle\n0,{throttle}\n{seconds},{throttle}\n"),
    )
    .unwrap();
    let text = text.to_owned() + "\n[driver]\nmodel = \"open_loop\"\nfile = \"pedals.csv\"\n";
    let v = Vehicle::from_toml_str(&text, "pedal run", Some(dir.path())).unwrap();
    let t: Vec<f64> = (0..=seconds).map(f64::from).collect();
    let n = t.len();
    let cycle = DriveCycle::new("pedal", t, vec![0.0; n], vec![0.0; n]).unwrap();
    let mut sim = Dynamic::new(v.clone(), v.dynamic_parts().unwrap(), None).unwrap();
    let dt = sim.recommended_dt_s();
    let mut rows = Rows::default();
    sim.run(&cycle, &DynamicOptions::new(dt, sample_s).unwrap(), &mut rows).unwrap();
    let s = sim.summary(&cycle);
    (rows.0, s)
}

fn preset(name: &str) -> String {
    tractive::presets::vehicle_toml(name).unwrap().to_owned()
}

fn edit(text: &str, from: &str, to: &str) -> String {
    assert!(text.contains(from), "{from}");
    text.replace(from, to)
}

/// The quasi-static step at constant speed `v` (m/s) on the level, at the initial SOC.
fn steady_step(v: &Vehicle, speed_mps: f64) -> StepRecord {
    let mut qs = QuasiStatic::new(v.clone(), None).unwrap();
    qs.reset_motion(0.0, speed_mps);
    qs.step(speed_mps, 0.0, 1.0)
}

/// The fastest constant speed on the level whose quasi-static step no limit flags, m/s (to 1e-6).
fn steady_top_speed_mps(v: &Vehicle) -> f64 {
    let flagged = |r: &StepRecord| {
        r.limits.contains(Limits::MOTOR_TORQUE)
            || r.limits.contains(Limits::MOTOR_SPEED)
            || r.limits.contains(Limits::BATTERY)
    };
    let (mut lo, mut hi) = (0.5, 100.0);
    assert!(!flagged(&steady_step(v, lo)) && flagged(&steady_step(v, hi)));
    while hi - lo > 1e-6 {
        let mid = 0.5 * (lo + hi);
        if flagged(&steady_step(v, mid)) { hi = mid } else { lo = mid }
    }
    lo
}

const KMH: f64 = 3.6;
const MPH: f64 = 3600.0 / 1609.344;

// ------------------------------------------------------------------------------- the measures

/// 003: the golf cart at full demand (governed), dynamic and quasi-static.
fn golf_cart_top_speed() -> Measured {
    let (rows, s) = pedal_run(&preset("golf-cart"), 1.0, 120, 0.5);
    let end = rows.last().unwrap();
    // Settled: the last 10 s move by less than the tolerance.
    let ten_s_before = &rows[rows.len() - 21];
    assert!((end.speed_mps - ten_s_before.speed_mps).abs() * KMH < 1e-4, "not settled");
    assert!(end.limits.contains(Limits::MOTOR_SPEED), "governor not flagged: {:?}", end.limits);
    assert!(s.audit_residual_fraction < 5e-3, "audit {}", s.audit_residual_fraction);
    // Without the governor the series motor runs well past 003's reference.
    let free = edit(&preset("golf-cart"), "max_speed_rpm = 3300.0", "max_speed_rpm = 5000.0");
    let start = free.find("[motor_controller.speed_governor]").unwrap();
    let stop = free[start..].find("\n\n").unwrap() + start;
    let free = format!("{}{}", &free[..start], &free[stop..]);
    let (free_rows, _) = pedal_run(&free, 1.0, 120, 1.0);
    let free_kmh = free_rows.last().unwrap().speed_mps * KMH;
    assert!(free_kmh > 25.0, "{free_kmh}");
    let v = Vehicle::load("golf-cart").unwrap();
    vec![
        ("dynamic, full throttle, 120 s".into(), end.speed_mps * KMH, ""),
        ("quasi-static steady state".into(), steady_top_speed_mps(&v) * KMH, ""),
        ("dynamic, without the governor".into(), free_kmh, ""),
    ]
}

/// 001: the parcar's peak shaft power.
fn parcar_peak_power() -> Measured {
    let v = Vehicle::load("parcar").unwrap();
    // The closed form at base speed from the preset's own numbers (K = K_m·I_f^α, friction).
    let text = preset("parcar");
    let cfg: toml::Value = toml::from_str(&text).unwrap();
    let m = &cfg["motor"];
    let k = m["flux"]["coefficient_v_s_per_rad"].as_float().unwrap()
        * 10f64.powf(m["flux"]["exponent"].as_float().unwrap());
    let w_b = 2000.0 * std::f64::consts::PI / 30.0;
    let t_f = m["friction"]["coulomb_torque_nm"].as_float().unwrap()
        + m["friction"]["viscous_nm_s_per_rad"].as_float().unwrap() * w_b;
    let closed = (k * 400.0 - t_f) * w_b / 1000.0;
    vec![
        ("envelope peak (`tractive vehicles`)".into(), v.machine.envelope.max_power_w / 1000.0, ""),
        ("closed form at the 2000 rpm base speed".into(), closed, ""),
    ]
}

/// The parcar on 001's route in the dynamic mode (the causal DC model: driver, field and
/// armature current loops, the machine's ODEs), recorded every 0.1 s; run once for both 001 cases.
fn parcar_causal_lap() -> &'static (Vec<StepRecord>, tractive::sim::Summary) {
    static RUN: std::sync::OnceLock<(Vec<StepRecord>, tractive::sim::Summary)> = std::sync::OnceLock::new();
    RUN.get_or_init(|| {
        let v = Vehicle::load("parcar").unwrap();
        let cycle = DriveCycle::builtin("euv-route").unwrap();
        let mut sim = Dynamic::new(v.clone(), v.dynamic_parts().unwrap(), None).unwrap();
        let dt = sim.recommended_dt_s();
        let mut rows = Rows::default();
        sim.run(&cycle, &DynamicOptions::new(dt, 0.1).unwrap(), &mut rows).unwrap();
        let s = sim.summary(&cycle);
        (rows.0, s)
    })
}

/// 001 §III, Fig. 8: the causal DC model against an efficiency-map model of the same vehicle
/// after one lap, SOC points apart. tractive's map is tabulated from the parcar's own machine
/// under its controller (`machines::efficiency_map_of`, 41 × 41), run in the quasi-static mode;
/// 001's PSAT map was a generic table "scaled to appropriate torque and speed limits".
fn parcar_lap_soc() -> Measured {
    use tractive::machines::{MapGrid, MotorConfig, efficiency_map_of};
    let v = Vehicle::load("parcar").unwrap();
    let cycle = DriveCycle::builtin("euv-route").unwrap();
    let (_, causal) = parcar_causal_lap();
    let mut c = v.config.clone();
    c.motor = MotorConfig::EfficiencyMap(efficiency_map_of(&v.machine, MapGrid::default()).unwrap());
    c.motor_controller = None;
    let mapped = Vehicle::from_config(&c, None).unwrap();
    let o = RunOptions::default();
    let map = tractive::sim::run_quasi_static(&mapped, &cycle, &o).unwrap().summary;
    let physical = tractive::sim::run_quasi_static(&v, &cycle, &o).unwrap().summary;
    let used = |s: &tractive::sim::Summary| 100.0 * (s.soc_initial - s.soc_final);
    let (u_causal, u_map, u_phys) = (used(causal), used(&map), used(&physical));
    let points = u_causal - u_map;
    // The field's standing loss, R_f·I_f² = 3.0 Ω × (10 A)² = 300 W (the preset's
    // field_resistance_ohm, max_field_current_a) over the lap's standstill, which a map of shaft
    // operating points cannot hold, in SOC points of the 215 Ah, 48 V pack.
    let cfg: toml::Value = toml::from_str(&preset("parcar")).unwrap();
    let r_f = cfg["motor"]["field_resistance_ohm"].as_float().unwrap();
    let standstill_s = cycle
        .speed_mps()
        .windows(2)
        .zip(cycle.time_s().windows(2))
        .filter(|(v, _)| v[0] == 0.0 && v[1] == 0.0)
        .map(|(_, t)| t[1] - t[0])
        .sum::<f64>();
    // The evidence: both models use the same order of SOC on the lap, the causal one more, and
    // their difference is well short of 001's 0.75 points; the same physical machine run
    // quasi-static is closer to the causal model than the map is (the map's share is the
    // standing loss it cannot hold, the rest is the method's).
    assert!(u_causal > 0.5 && u_map > 0.5, "{u_causal} {u_map}");
    assert!(points > 0.0 && points < 0.75 * 0.9, "{points}");
    assert!(u_map < u_phys && (u_phys - u_causal).abs() < points, "{u_map} {u_phys} {u_causal}");
    vec![
        ("causal (dynamic) minus map (quasi-static), SOC points".into(), points, ""),
        ("SOC used on the lap, causal DC model (dynamic)".into(), u_causal, ""),
        ("SOC used on the lap, its efficiency map (quasi-static)".into(), u_map, ""),
        ("SOC used on the lap, the physical DC model quasi-static".into(), u_phys, ""),
        ("the physical DC model, quasi-static minus causal".into(), u_phys - u_causal, ""),
        ("the difference as a share of the causal model's use".into(), 100.0 * points / u_causal, "%"),
        ("001's 0.75 points as a share of the causal model's use".into(), 100.0 * 0.75 / u_causal, "%"),
        ("standstill on the route (the field's 300 W standing loss then)".into(), standstill_s, "s"),
        ("field resistance of the preset".into(), r_f, "Ω"),
    ]
}

/// 001 §II.C: the field at 10 A below the 2000 rpm base speed and weakened above it (Fig. 3:
/// constant torque, then constant power), identified from the causal model's field current on
/// 001's route.
fn parcar_field_weakening() -> Measured {
    let (rows, _) = parcar_causal_lap();
    let cfg: toml::Value = toml::from_str(&preset("parcar")).unwrap();
    let alpha = cfg["motor"]["flux"]["exponent"].as_float().unwrap();
    let v = Vehicle::load("parcar").unwrap();
    let rpm = |r: &StepRecord| r.motor_speed_radps * 30.0 / std::f64::consts::PI;
    // Above base speed the controller holds the back-EMF at K(10 A)·ω_b (K = K_m·I_f^α, 001
    // eq. 3), so each settled row gives the base speed as ω·(I_f/10 A)^α. Settled: cruising
    // (|a| < 0.05 m/s²) well above any candidate base speed (2200 rpm).
    let mut base: Vec<f64> = rows
        .iter()
        .filter(|r| rpm(r) > 2200.0 && r.acceleration_mps2.abs() < 0.05)
        .map(|r| rpm(r) * (r.winding_current_2_a / 10.0).powf(alpha))
        .collect();
    assert!(base.len() > 50, "{} cruising rows above 2200 rpm", base.len());
    base.sort_by(f64::total_cmp);
    let median = base[base.len() / 2];
    let spread = base[base.len() - 1] - base[0];
    // Below base speed the field holds 10 A: the rows under 1900 rpm (the motor turning), by the
    // most any departs from it.
    let below: Vec<f64> =
        rows.iter().filter(|r| rpm(r) > 100.0 && rpm(r) < 1900.0).map(|r| r.winding_current_2_a).collect();
    let below_dev = below.iter().map(|i| (i - 10.0).abs()).fold(0.0, f64::max);
    let top = rows.iter().map(rpm).fold(0.0, f64::max);
    // Fig. 3's constant power above base speed: the envelope's shaft power at 3000 and 4000 rpm
    // against the closed form 400 A·K(10 A)·ω_b − T_f(ω)·ω from the preset's K_m, α, friction.
    let k10 = cfg["motor"]["flux"]["coefficient_v_s_per_rad"].as_float().unwrap() * 10f64.powf(alpha);
    let (tc, b) = (
        cfg["motor"]["friction"]["coulomb_torque_nm"].as_float().unwrap(),
        cfg["motor"]["friction"]["viscous_nm_s_per_rad"].as_float().unwrap(),
    );
    let w_b = 2000.0 * std::f64::consts::PI / 30.0;
    let mut out = vec![
        ("base speed from the field current at cruise above 2200 rpm (median)".into(), median, ""),
        ("spread of that base speed over the cruising rows".into(), spread, ""),
        ("cruising rows used".into(), base.len() as f64, "rows"),
        ("the field's largest departure from 10 A below 1900 rpm".into(), below_dev, "A"),
        ("top motor speed on the route".into(), top, ""),
    ];
    for n in [3000.0, 4000.0] {
        let w = n * std::f64::consts::PI / 30.0;
        let env = v.machine.max_motoring_torque_nm(w) * w / 1000.0;
        let closed = (400.0 * k10 * w_b - (tc * w.tanh() + b * w) * w) / 1000.0;
        assert!((env - closed).abs() < 0.01 * closed, "{n} rpm: {env} vs {closed}");
        out.push((format!("envelope shaft power at {n} rpm (closed form {closed:.3} kW)"), env, "kW"));
    }
    // The evidence of the rest: the field stays at 10 A below base speed (to the loop's tracking,
    // 1 % of it) and the route reaches above base speed.
    assert!(below_dev < 0.1, "{below_dev} A");
    assert!(top > 2500.0, "{top}");
    out
}

/// The i3 scaled onto 004's bench, with the NEDC mapped.
fn i3_on_bench_pmsm() -> (tractive::xil::XilBench, tractive::xil::Scaling) {
    use tractive::xil::{XilBench, scale};
    let v = Vehicle::load("bmw-i3").unwrap();
    let b = XilBench::load("bench-pmsm").unwrap();
    let s = scale::scale(&v, &b, &[DriveCycle::builtin("nedc").unwrap()]).unwrap();
    (b, s)
}

/// 004 §5, Table 2: the torque scale factor τ̃_max/τ_max.
fn xil_torque_scale() -> Measured {
    let (b, s) = i3_on_bench_pmsm();
    let model = b.motor.machine.max_motoring_torque_nm(0.0) / s.vehicle_rating.max_torque_nm;
    vec![
        ("ratings (`xil scale`)".into(), s.factors.torque_scale, ""),
        ("the bench motor's own standstill torque on its bus, over 270 N·m".into(), model, ""),
    ]
}

/// 004 §5, Table 2: the speed scale factor ω̃_max/ω_max.
fn xil_speed_scale() -> Measured {
    let (_, s) = i3_on_bench_pmsm();
    vec![
        ("ratings (`xil scale`)".into(), s.factors.speed_scale, ""),
        (
            "NEDC steps outside the bench's envelope with friction".into(),
            s.cycles[0].points_outside_envelope_fraction,
            "",
        ),
    ]
}

/// A linear stage (`power/chopper.rs`, `topology = "linear"`) for `[motor_controller.<table>]`.
fn linear_stage(table: &str) -> String {
    format!(
        "\n[motor_controller.{table}]\ntopology = \"linear\"\nswitch_resistance_ohm = 0.0\n\
         switch_threshold_v = 0.0\ndiode_resistance_ohm = 0.0\ndiode_forward_v = 0.0\n"
    )
}

/// `text` with `tables` inserted before its `[converter]`.
fn with_tables(text: &str, tables: &str) -> String {
    edit(text, "\n[converter]", &format!("{tables}\n[converter]"))
}

/// 000 Fig. 15: the SOC drop in 10 s at full throttle, in 000's Simulink configuration — its
/// controller model (000 Fig. 11: armature duty from Table 5, field duty from Table 6's fits),
/// the armature current saturated at 300 A with the armature on the battery, the battery giving
/// the armature's current plus the field's (§III.D.2) — and the earlier brackets.
fn muev_fig15() -> Measured {
    let alltrax = std::fs::read_to_string(root().join("../../examples/vehicles/muev-alltrax.toml")).unwrap();
    let drop = |rows: &[StepRecord]| (rows[0].soc - rows.last().unwrap().soc) * 100.0;
    // 000 §III.D.2: "The current being drawn from the armature is saturated, in Simulink, to 300
    // (A)" and "the total battery current rises above 300 (A)": the 300 A is the armature's, not
    // the pack's, and the pack gives the armature current itself (a saturation, not a chopper
    // lowering its duty: at 100 % throttle Table 5's duty is 1) — the armature on a linear stage
    // whose current limit is 300 A. The field keeps its PWM chopper (000 §III.B.2: "two PWM
    // signals"). The pack's own limit is lifted to the controller's 600 A rating (000 §III.B,
    // "600 A for 2 minutes"), above the most this drive can draw — the armature's 300 A and the
    // field's 17.4 A limit through the converter's efficiency — so that only the armature
    // saturation acts (checked below; the pack's limit is applied as its power at the bus
    // voltage, so a limit just above that sum would still bind).
    let cfg: toml::Value = toml::from_str(&alltrax).unwrap();
    let eta = cfg["converter"]["efficiency"].as_float().unwrap();
    let i_f_max = cfg["motor_controller"]["max_field_current_a"].as_float().unwrap();
    let most_a = (300.0 + i_f_max) / eta;
    let simulink = edit(&alltrax, "max_armature_current_a = 600.0", "max_armature_current_a = 300.0");
    let simulink = edit(&simulink, "max_discharge_current_a = 300.0", "max_discharge_current_a = 600.0");
    let armature_linear = with_tables(&simulink, &linear_stage("armature_chopper"));
    let (rows, s) = pedal_run(&armature_linear, 1.0, 10, 0.01);
    let described = drop(&rows);
    // The configuration as 000 describes it: the armature at its 300 A saturation, the battery
    // current above 300 A (the armature's plus the field's), and the pack never the limit.
    let peak_ia = rows.iter().map(|r| r.winding_current_1_a).fold(0.0, f64::max);
    let saturated_s = rows.iter().filter(|r| r.winding_current_1_a > 299.0).count() as f64 * 0.01;
    assert!(peak_ia <= 303.0 && saturated_s > 1.0, "{peak_ia} A, {saturated_s} s at 300 A");
    assert!(s.peak_discharge_current_a > 300.0 && s.peak_discharge_current_a < most_a, "{s:?}");
    // Never battery-limited but for the first four control steps (1.3 ms), where the drive
    // divides the pack's maximum power (8.1 kW at 450 A, eq. 20's E_0²/4K) by the bus voltage
    // before it has sagged.
    assert!(s.battery_limited_s < 2e-3, "{s:?}");
    assert!(s.audit_residual_fraction < 1e-5, "audit {}", s.audit_residual_fraction);
    // While saturated, the pack gives the armature's 300 A itself, not D·300 A.
    let sat = rows.iter().find(|r| r.time_s > 0.5 && r.winding_current_1_a > 299.0).unwrap();
    assert!(sat.battery_current_a * eta > 299.0, "{}", sat.battery_current_a);
    // The field on a linear stage too: the battery current is then I_a + I_f exactly (the
    // literal sum), through the converter.
    let both = with_tables(&simulink, &(linear_stage("armature_chopper") + &linear_stage("field_chopper")));
    let (both_rows, _) = pedal_run(&both, 1.0, 10, 0.01);
    let sum_rows = both_rows.iter().filter(|r| r.time_s > 0.5);
    for r in sum_rows {
        let sum = (r.winding_current_1_a + r.winding_current_2_a) / eta;
        assert!((r.battery_current_a - sum).abs() < 1e-6 * sum, "{} vs {sum}", r.battery_current_a);
    }
    let both_drop = drop(&both_rows);
    // Payload: 000 gives the vehicle alone (§III.C.2, 180 kg) and makes the passenger an input
    // without a value (§III.E); the case keeps the preset's one 75 kg driver, and shows the
    // vehicle alone and the frame's 310 lb (140.6 kg) capacity (§III.C).
    let payload = |kg: f64| {
        let t = edit(&armature_linear, "payload_mass_kg = 75.0", &format!("payload_mass_kg = {kg}"));
        drop(&pedal_run(&t, 1.0, 10, 0.01).0)
    };
    let (alone, full) = (payload(0.0), payload(140.6));
    // The payload at which the drop enters 000's ±10 % (1.35 %): the secant between one driver
    // and the frame's capacity (the drop is close to linear in mass), checked by a run there.
    let entering_kg = 75.0 + (1.5 * 0.9 - described) / (full - described) * (140.6 - 75.0);
    let at_entering = payload(entering_kg);
    assert!((at_entering - 1.5 * 0.9).abs() < 0.01, "{entering_kg} kg: {at_entering}");
    // 000's Simulink has no controller loss (§III.B.2: the duties times the battery voltage).
    let lossless = edit(&armature_linear, "efficiency = 0.95", "efficiency = 1.0");
    let lossless = drop(&pedal_run(&lossless, 1.0, 10, 0.01).0);
    // The field held at its 17.4 A limit instead of Table 6's law (a full-field controller).
    let full_field = edit(
        &armature_linear,
        "coefficients = [0.08209956221, -0.0002969146574, 8.621285509e-06]",
        "coefficients = [1.0]",
    );
    let full_field = drop(&pedal_run(&full_field, 1.0, 10, 0.01).0);
    // 000's own range for the driveline efficiency, eq. 13 "η ≈ 0.8 to 0.9" (the preset takes
    // the midpoint): its ends.
    let eta_at = |e: &str| {
        drop(
            &pedal_run(
                &edit(&armature_linear, "efficiency_motoring = 0.85", &format!("efficiency_motoring = {e}")),
                1.0,
                10,
                0.01,
            )
            .0,
        )
    };
    let (eta_low, eta_high) = (eta_at("0.8"), eta_at("0.9"));

    // The earlier brackets: 000's law with the pack held at 300 A by the chopper…
    let (law_rows, law_s) = pedal_run(&alltrax, 1.0, 10, 0.01);
    let law = drop(&law_rows);
    assert!(law_s.peak_discharge_current_a <= 303.0, "{}", law_s.peak_discharge_current_a);
    assert!(law_s.battery_limited_s > 0.1, "{}", law_s.battery_limited_s);
    // …and torque control near the 300 A pack limit.
    let (tc_rows, tc_s) = pedal_run(&preset("muev"), 1.0, 10, 0.01);
    let torque_control = drop(&tc_rows);
    // The pack held near its limit after launch: the mean current from 1 s to 10 s within 2 % of
    // 300 A.
    let after: Vec<f64> = tc_rows.iter().filter(|r| r.time_s > 1.0).map(|r| r.battery_current_a).collect();
    let mean = after.iter().sum::<f64>() / after.len() as f64;
    assert!((mean - 300.0).abs() < 6.0, "{mean}");
    let ceiling = 300.0 * 10.0 / 3600.0 / 44.0 * 100.0;
    // The evidence of the explanation: 000's configuration with one driver, with or without the
    // field on the stage or the controller loss, with full field, and the vehicle alone, stays
    // more than 10 % short of 1.5 %; it enters the tolerance only with more than 1.5 drivers'
    // payload, as at the frame's full capacity; holding the pack at 300 A (torque control)
    // overshoots it.
    for (what, v) in [
        ("described", described),
        ("field linear", both_drop),
        ("vehicle alone", alone),
        ("lossless", lossless),
        ("full field", full_field),
        ("driveline η = 0.8", eta_low),
        ("driveline η = 0.9", eta_high),
        ("law, pack at 300 A", law),
    ] {
        assert!(v < 1.5 * 0.9, "{what}: {v}");
    }
    assert!((full - 1.5).abs() <= 0.1 * 1.5, "310 lb: {full}");
    assert!(entering_kg > 1.5 * 75.0 && entering_kg < 140.6, "{entering_kg}");
    assert!(torque_control > 1.5 * 1.1 && torque_control <= ceiling, "{torque_control}");
    vec![
        ("000's configuration: Table 5–6 law, armature saturated at 300 A on a linear stage, one 75 kg driver".into(), described, ""),
        ("its armature current at 300 A for".into(), saturated_s, "s"),
        (format!("its peak battery current (I_a + D_f·I_f through η = {eta})"), s.peak_discharge_current_a, "A"),
        ("the field on a linear stage too (battery current I_a + I_f)".into(), both_drop, ""),
        ("the vehicle alone, 180 kg (000 §III.C.2)".into(), alone, ""),
        ("with the frame's 310 lb (140.6 kg) payload (§III.C)".into(), full, ""),
        ("the payload from which it is within ±10 % (secant, checked to 0.01 %)".into(), entering_kg, "kg"),
        ("no controller loss (η = 1, 000 §III.B.2)".into(), lossless, ""),
        ("full field (held at its 17.4 A limit) instead of Table 6's law".into(), full_field, ""),
        ("driveline η = 0.8, the low end of 000 eq. 13's range".into(), eta_low, ""),
        ("driveline η = 0.9, its high end".into(), eta_high, ""),
        ("Table 5–6 law with the pack held at 300 A by the chopper".into(), law, ""),
        ("torque control near the 300 A pack limit (muev preset)".into(), torque_control, ""),
        ("its peak battery current (limit 300 A)".into(), tc_s.peak_discharge_current_a, "A"),
        ("closed-form ceiling, 300 A for 10 s".into(), ceiling, ""),
    ]
}

/// 000 Table 2: the smallest excess of the armature current 000's friction requires at no load.
fn muev_table2_currents(case: &Case, dir: &Path) -> Measured {
    let text = preset("muev");
    let cfg: toml::Value = toml::from_str(&text).unwrap();
    let m = &cfg["motor"];
    let t_cf = m["friction"]["coulomb_torque_nm"].as_float().unwrap();
    let b = m["friction"]["viscous_nm_s_per_rad"].as_float().unwrap();
    assert_eq!((t_cf, b), (0.746694, 0.00589), "000 eq. 1's friction");
    let ra = m["armature_resistance"]["resistance_ohm"].as_array().unwrap();
    // Table 2's currents lie below Table 1's range: R_a held at its first entry (clamped).
    let r_a = ra[0].as_float().unwrap();
    let data = std::fs::read_to_string(dir.join(case.data.as_ref().unwrap())).unwrap();
    let mut excess = Vec::new();
    for line in data.lines().skip(1) {
        let f: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
        let (va, ia, rpm) = (f[0], f[2], f[4]);
        let w = rpm * std::f64::consts::PI / 30.0;
        let k = (va - r_a * ia) / w;
        excess.push(((t_cf + b * w) / k / ia - 1.0) * 100.0);
    }
    let min = excess.iter().copied().fold(f64::INFINITY, f64::min);
    let max = excess.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    // The evidence: every row beyond ±10 %.
    assert!(min > 10.0, "{min}");
    vec![
        ("smallest excess over the 13 rows, 000's T_CF and b".into(), min, ""),
        ("largest excess".into(), max, ""),
    ]
}

/// 000's requirement: top speed with two passengers, and the steady 40 mph draw.
fn muev_top_speed() -> Measured {
    let two = Vehicle::from_toml_str(
        &edit(&preset("muev"), "payload_mass_kg = 75.0", "payload_mass_kg = 150.0"),
        "muev, two passengers",
        None,
    )
    .unwrap();
    let one = Vehicle::load("muev").unwrap();
    let qs_two = steady_top_speed_mps(&two) * MPH;
    let qs_one = steady_top_speed_mps(&one) * MPH;
    // Full throttle until the speed settles, the motor on the sagging pack.
    let (rows, _) =
        pedal_run(&edit(&preset("muev"), "payload_mass_kg = 75.0", "payload_mass_kg = 150.0"), 1.0, 120, 1.0);
    // The pack sags as it empties (000 eq. 20's K·Q/(Q − it) term) at its 300 A limit, so the
    // speed peaks and then falls: the top speed is the peak.
    let top = rows.iter().max_by(|a, b| a.speed_mps.total_cmp(&b.speed_mps)).unwrap();
    let top_two = top.speed_mps * MPH;
    eprintln!(
        "muev two passengers full throttle: peak {top_two:.3} mph at {:.0} s, {:.1} A at {:.2} V; quasi-static {qs_two:.2} / {qs_one:.2}",
        top.time_s, top.battery_current_a, top.battery_voltage_v
    );
    assert!(top.time_s < 115.0 && (top.battery_current_a - 300.0).abs() < 6.0, "not at the pack limit");
    let at40 = steady_step(&two, 40.0 / MPH);
    let wh_per_mile = at40.power_battery_w / (40.0 / MPH) * 1609.344 / 3600.0;
    // The evidence: short of 55 mph by more than the tolerance; the range needs several times
    // what the pack holds per mile of the goal (1.58 kWh / 50 miles).
    assert!(top_two < 55.0 * 0.9, "{top_two}");
    let goal = 36.0 * 44.0 / 50.0;
    assert!(wh_per_mile > 2.5 * goal && wh_per_mile < 3.5 * goal, "{wh_per_mile}");
    vec![
        ("two passengers (330 kg), dynamic, full throttle: the peak in 120 s".into(), top_two, ""),
        ("two passengers, quasi-static envelope at the open-circuit voltage".into(), qs_two, ""),
        ("one driver (255 kg, the preset), quasi-static".into(), qs_one, ""),
        ("battery draw at a steady 40 mph, two passengers".into(), wh_per_mile, "Wh/mile"),
        ("terminal voltage at the peak speed".into(), top.battery_voltage_v, "V"),
        ("battery current at the peak speed".into(), top.battery_current_a, "A"),
    ]
}

/// 004: the i3 over the NEDC at the terminals, full regeneration and 004's 57 % split.
fn bmw_i3_nedc() -> Measured {
    let v = Vehicle::load("bmw-i3").unwrap();
    let nedc = DriveCycle::load("nedc").unwrap();
    let qs = tractive::sim::run_quasi_static(&v, &nedc, &RunOptions::default()).unwrap().summary;
    let split =
        Vehicle::from_toml_str(&(preset("bmw-i3") + "\n[vcu]\nregen_fraction = 0.57\n"), "i3 57 %", None)
            .unwrap();
    let dy = tractive::sim::run_dynamic(&split, &nedc, &RunOptions::default()).unwrap().summary;
    // The evidence: both below the claim, and the split costs energy.
    assert!(qs.battery_net_wh_per_km < dy.battery_net_wh_per_km && dy.battery_net_wh_per_km < 143.0);
    vec![
        ("quasi-static, terminals, full regeneration".into(), qs.battery_net_wh_per_km, ""),
        ("dynamic, terminals, regen_fraction = 0.57".into(), dy.battery_net_wh_per_km, ""),
    ]
}

fn measure(case: &Case, dir: &Path) -> Measured {
    match case.measure.as_str() {
        "golf_cart_top_speed" => golf_cart_top_speed(),
        "parcar_peak_power" => parcar_peak_power(),
        "muev_fig15" => muev_fig15(),
        "muev_table2_currents" => muev_table2_currents(case, dir),
        "muev_top_speed" => muev_top_speed(),
        "bmw_i3_nedc" => bmw_i3_nedc(),
        "xil_torque_scale" => xil_torque_scale(),
        "xil_speed_scale" => xil_speed_scale(),
        "parcar_lap_soc" => parcar_lap_soc(),
        "parcar_field_weakening" => parcar_field_weakening(),
        other => panic!("{}: no measure `{other}`", dir.display()),
    }
}

// ------------------------------------------------------------------------------- the document

fn render(cases: &[(String, Case, Measured, bool)]) -> String {
    let mut s = String::from(
        "# Validation: the documents' figures\n\n\
         Generated by `crates/tractive/tests/validation_cases.rs` from the cases in\n\
         `crates/tractive/validation/figures/*/case.toml` and the values tractive measures now; do not edit\n\
         by hand (`TRACTIVE_UPDATE_DOCS=1 cargo test -p tractive --test integration validation_cases::` rewrites it, and the\n\
         test fails when it is stale). A **PASS** is within the document's tolerance; an **explained**\n\
         figure is not reproduced, and its reason is stated with the evidence the test holds.\n\
         The component-level tables (000 Tables 1–6, 002's rig motor, 003's rated point) are in\n\
         `docs/machines-dc.md` (`tests/dc_machines.rs`).\n\n\
         | case | document | figure | document value | tolerance | tractive | result |\n\
         |---|---|---|---|---|---|---|\n",
    );
    for (name, c, m, pass) in cases {
        let result = match (c.result.as_str(), pass) {
            ("pass", true) => "**PASS**",
            ("pass", false) => "FAIL",
            _ => "explained",
        };
        s += &format!(
            "| `{name}` | {} | {} | {} {} | {} | {:.*} {} | {result} |\n",
            c.document,
            c.figure,
            c.document_value,
            c.unit,
            c.tolerance_text(),
            c.decimals,
            m[0].1,
            c.unit
        );
    }
    for (name, c, m, _) in cases {
        s += &format!("\n## {} — {} (`{name}`)\n\n", c.document, c.figure);
        s += &format!("- **Where**: {}\n", c.where_);
        s += &format!(
            "- **Document**: {} {}; tolerance {} ({})\n",
            c.document_value,
            c.unit,
            c.tolerance_text(),
            c.tolerance_source
        );
        s += &format!("- **Measured**: {}\n", c.how);
        s += "- **tractive**:\n";
        for (label, v, unit) in m {
            s += &format!(
                "  - {label}: {:.*} {}\n",
                c.decimals,
                v,
                if unit.is_empty() { c.unit.as_str() } else { unit }
            );
        }
        if let Some(e) = &c.explanation {
            s += &format!("\n{}\n", e.trim());
        }
    }
    s
}

#[test]
fn every_validation_case_passes_or_is_explained_and_the_doc_is_current() {
    let dir = root().join("validation/figures");
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .filter(|n| dir.join(n).join("case.toml").is_file())
        .collect();
    names.sort();
    let mut out = Vec::new();
    for name in names {
        let d = dir.join(&name);
        let case: Case = toml::from_str(&std::fs::read_to_string(d.join("case.toml")).unwrap())
            .unwrap_or_else(|e| panic!("{name}/case.toml: {e}"));
        let m = measure(&case, &d);
        let pass = (m[0].1 - case.document_value).abs() <= case.tolerance();
        eprintln!("{name}: {:?} → {}", m, if pass { "within" } else { "outside" });
        match case.result.as_str() {
            "pass" => assert!(pass, "{name}: {} vs {} ± {}", m[0].1, case.document_value, case.tolerance()),
            "explained" => {
                assert!(case.explanation.is_some(), "{name}: an explained case needs its explanation");
                assert!(!pass, "{name} is within tolerance now: mark it `pass`");
            }
            other => panic!("{name}: result `{other}` (pass | explained)"),
        }
        out.push((name, case, m, pass));
    }
    for must in [
        "000-fig15-soc",
        "001-peak-power",
        "003-top-speed",
        "000-table2-currents",
        "000-requirements",
        "004-nedc-energy",
        "001-lap-soc",
        "001-field-weakening",
    ] {
        assert!(out.iter().any(|(n, ..)| n == must), "case {must} missing");
    }
    let text = render(&out);
    let path = root().join("../../docs/validation.md");
    if std::env::var_os("TRACTIVE_UPDATE_DOCS").is_some() {
        std::fs::write(&path, &text).unwrap();
    }
    let on_disk = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        on_disk == text,
        "docs/validation.md differs from the cases and the measured values: rerun with TRACTIVE_UPDATE_DOCS=1 and review the diff"
    );
}
