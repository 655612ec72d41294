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

/// 000 Fig. 15: the SOC drop in 10 s at full throttle, Alltrax law and torque control.
fn muev_fig15() -> Measured {
    let alltrax = std::fs::read_to_string(root().join("../../examples/vehicles/muev-alltrax.toml")).unwrap();
    let drop = |rows: &[StepRecord]| (rows[0].soc - rows.last().unwrap().soc) * 100.0;
    let (rows, s) = pedal_run(&alltrax, 1.0, 10, 0.01);
    let law = drop(&rows);
    // The 300 A limit honoured and flagged.
    assert!(s.peak_discharge_current_a <= 303.0, "{}", s.peak_discharge_current_a);
    assert!(s.battery_limited_s > 0.1, "{}", s.battery_limited_s);
    let (heavy_rows, _) =
        pedal_run(&edit(&alltrax, "payload_mass_kg = 75.0", "payload_mass_kg = 140.6"), 1.0, 10, 0.01);
    let heavy = drop(&heavy_rows);
    let (tc_rows, tc_s) = pedal_run(&preset("muev"), 1.0, 10, 0.01);
    let torque_control = drop(&tc_rows);
    // The pack held near its limit after launch: the mean current from 1 s to 10 s within 2 % of
    // 300 A.
    let after: Vec<f64> = tc_rows.iter().filter(|r| r.time_s > 1.0).map(|r| r.battery_current_a).collect();
    let mean = after.iter().sum::<f64>() / after.len() as f64;
    assert!((mean - 300.0).abs() < 6.0, "{mean}");
    let ceiling = 300.0 * 10.0 / 3600.0 / 44.0 * 100.0;
    // The evidence of the explanation: 1.5 % between the two controls, outside ±10 % of both.
    assert!(law * 1.1 < 1.5 && heavy * 1.1 < 1.5, "{law} {heavy}");
    assert!(torque_control > 1.5 * 1.1 && torque_control <= ceiling, "{torque_control}");
    vec![
        ("Alltrax law (000 Tables 5–6), one driver".into(), law, ""),
        ("Alltrax law, 140.6 kg payload (the frame's 310 lb capacity)".into(), heavy, ""),
        ("torque control near the 300 A pack limit (muev preset)".into(), torque_control, ""),
        ("torque control: peak battery current (limit 300 A)".into(), tc_s.peak_discharge_current_a, "A"),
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
