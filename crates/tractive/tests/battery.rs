//! Acceptance tests of the battery models against the source documents: 000 (Bradley MUEV,
//! eq. 19–20, Shepherd lead-acid) and 003 (Vidal-Bravo et al., eq. 7, Rint), of the
//! `[battery]` schema in `docs/vehicle-file.md` (all five models, read from the document's
//! examples), and of the quasi-static equivalents of the dynamic stores (Thevenin 1-RC / 2-RC,
//! supercapacitor) against the stores' own steady state.

use std::path::Path;

use serde::{Deserialize, Serialize};
use tractive::battery::dynamic::{DynamicPack, Store, StoreState};
use tractive::battery::{
    BatteryConfig, BatteryLimit, BatteryModel, Pack, PackState, PowerSolution, dynamic_store,
};
use tractive::params::ParamError;

/// A vehicle file cut down to its battery.
#[derive(Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
struct File {
    battery: BatteryConfig,
}

#[derive(Debug)]
enum LoadError {
    Toml(toml::de::Error),
    Param(ParamError),
}

fn load(text: &str) -> Result<Pack, LoadError> {
    let f: File = toml::from_str(text).map_err(LoadError::Toml)?;
    Pack::from_config(&f.battery).map_err(LoadError::Param)
}

fn load_dynamic(text: &str) -> Result<Option<DynamicPack>, LoadError> {
    let f: File = toml::from_str(text).map_err(LoadError::Toml)?;
    dynamic_store(&f.battery).map_err(LoadError::Param)
}

fn param_error(text: &str) -> ParamError {
    match load(text) {
        Err(LoadError::Param(e)) => e,
        other => panic!("expected a parameter error, got {other:?}"),
    }
}

/// The parameter error of `text` from both constructors, which must agree.
fn param_error_both(text: &str) -> ParamError {
    let e = param_error(text);
    match load_dynamic(text) {
        Err(LoadError::Param(d)) => assert_eq!(d, e, "Pack::from_config and dynamic_store disagree"),
        other => panic!("dynamic_store: expected a parameter error, got {other:?}"),
    }
    e
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol
}

const RINT: &str = r#"
[battery]
model = "rint"
cells_in_series = 3
strings_in_parallel = 1
soc_min = 0.2
soc_max = 1.0
max_discharge_current_a = 300.0
max_charge_current_a = 100.0
[battery.cell]
capacity_ah = 44.0
resistance_ohm = 0.01
[battery.cell.ocv]
soc = [0.0, 0.5, 1.0]
voltage_v = [11.6, 12.2, 12.7]
"#;

/// 000 eq. 20: the MUEV pack (3 × 12 V, 44 Ah) as one 36 V unit, K = 0.04, Q = 44 Ah, current
/// saturated at 300 A as in 000's Simulink model.
const MUEV_ONE_UNIT: &str = r#"
[battery]
model = "shepherd"
cells_in_series = 1
strings_in_parallel = 1
soc_min = 0.0
soc_max = 1.0
max_discharge_current_a = 300.0
max_charge_current_a = 100.0
[battery.cell]
capacity_ah = 44.0
e0_v = 36.0
polarization_ohm = 0.04
"#;

fn muev_one_unit() -> Pack {
    load(MUEV_ONE_UNIT).unwrap()
}

/// The same pack as three 12 V modules in series: E₀ = 12 V and K = 0.04/3 per module.
fn muev_three_modules() -> Pack {
    let t = MUEV_ONE_UNIT
        .replace("cells_in_series = 1", "cells_in_series = 3")
        .replace("e0_v = 36.0", "e0_v = 12.0")
        .replace("polarization_ohm = 0.04", &format!("polarization_ohm = {}", 0.04 / 3.0));
    load(&t).unwrap()
}

/// 000 eq. 20 as printed.
fn eq20(i: f64, it: f64) -> f64 {
    36.0 - 0.04 * 44.0 / (44.0 - it) * i - 0.04 * 44.0 / (44.0 - it) * it
}

fn rint(series: u32, parallel: u32, resistance_ohm: f64) -> Pack {
    let t = RINT
        .replace("cells_in_series = 3", &format!("cells_in_series = {series}"))
        .replace("strings_in_parallel = 1", &format!("strings_in_parallel = {parallel}"))
        .replace("resistance_ohm = 0.01", &format!("resistance_ohm = {resistance_ohm}"));
    load(&t).unwrap()
}

// ---------------------------------------------------------------- the vehicle-file examples

fn vehicle_doc() -> String {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    for d in dir.ancestors() {
        if let Ok(t) = std::fs::read_to_string(d.join("docs/vehicle-file.md")) {
            return t;
        }
    }
    panic!("docs/vehicle-file.md not found above {}", dir.display());
}

/// The `[battery]` lines of the example in the document, up to the next top-level table.
fn doc_battery_block(doc: &str) -> Vec<&str> {
    let lines: Vec<&str> = doc.lines().collect();
    let start =
        lines.iter().position(|l| l.trim_start().starts_with("[battery]")).expect("a [battery] table");
    let end = lines[start + 1..]
        .iter()
        .position(|l| {
            let t = l.trim_start();
            t.starts_with('[') && !t.starts_with("[battery")
        })
        .map_or(lines.len(), |e| start + 1 + e);
    lines[start..end].to_vec()
}

/// Whether `line` is a `key = value` line (a bare key before ` = `), not prose that has a ` = `.
fn is_key_line(line: &str) -> bool {
    line.split_once(" = ").is_some_and(|(k, _)| {
        !k.is_empty() && k.chars().all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_')
    })
}

/// The variant of the example that its commented `[battery.cell]` for `model` describes: the
/// `[battery]` keys as written with that model, then the commented block's tables and keys.
fn doc_variant(block: &[&str], model: &str) -> String {
    let cell_at = block.iter().position(|l| l.trim_start().starts_with("[battery.cell]")).unwrap();
    let mut text: Vec<String> = block[..cell_at]
        .iter()
        .map(|l| l.replacen("model = \"rint\"", &format!("model = \"{model}\""), 1))
        .collect();
    let header = format!("model = \"{model}\"");
    let commented = block
        .iter()
        .position(|l| l.trim_start().starts_with("# [battery.cell]") && l.contains(&header))
        .unwrap_or_else(|| panic!("the commented {model} [battery.cell]"));
    for l in &block[commented..] {
        let Some(u) = l.trim_start().strip_prefix("# ") else {
            break;
        };
        if u.starts_with('[') || is_key_line(u) {
            text.push(u.to_owned());
        }
    }
    text.join("\n")
}

/// The example as written (rint), and the shepherd variant its comments describe.
fn doc_examples() -> (String, String) {
    let doc = vehicle_doc();
    let block = doc_battery_block(&doc);
    (block.join("\n"), doc_variant(&block, "shepherd"))
}

/// The documented dynamic stores: thevenin_2rc as written, thevenin_1rc (the same without the
/// `rc2_` keys, as its comment says) and supercapacitor.
fn doc_dynamic_examples() -> (String, String, String) {
    let doc = vehicle_doc();
    let block = doc_battery_block(&doc);
    let two = doc_variant(&block, "thevenin_2rc");
    let one: Vec<&str> = two.lines().filter(|l| !l.trim_start().starts_with("rc2_")).collect();
    let one = one.join("\n").replacen("model = \"thevenin_2rc\"", "model = \"thevenin_1rc\"", 1);
    (one, two, doc_variant(&block, "supercapacitor"))
}

#[test]
fn the_documented_examples_parse_for_both_models() {
    let (rint_text, shepherd_text) = doc_examples();
    let r = load(&rint_text).unwrap_or_else(|e| panic!("{e:?}\n{rint_text}"));
    assert_eq!(r.model(), BatteryModel::Rint);
    assert_eq!((r.series(), r.parallel()), (3, 1));
    assert_eq!(r.capacity_ah(), 44.0);
    assert_eq!(r.min_voltage_v(), Some(30.0));
    let full = r.initial_state(None).unwrap();
    assert!(close(r.open_circuit_voltage_v(&full), 3.0 * 12.7, 1e-12));
    let s = load(&shepherd_text).unwrap_or_else(|e| panic!("{e:?}\n{shepherd_text}"));
    assert_eq!(s.model(), BatteryModel::Shepherd);
    assert!(close(s.open_circuit_voltage_v(&s.initial_state(None).unwrap()), 36.0, 1e-12));
    assert!(close(s.nominal_energy_j(), 3.0 * 12.0 * 44.0 * 3600.0, 1e-6));
}

#[test]
fn a_config_prints_back_and_reparses_to_the_same() {
    let (rint_text, shepherd_text) = doc_examples();
    let (one_rc, two_rc, supercap) = doc_dynamic_examples();
    for text in [rint_text, shepherd_text, MUEV_ONE_UNIT.to_owned(), one_rc, two_rc, supercap] {
        let f: File = toml::from_str(&text).unwrap();
        let printed = toml::to_string(&f).unwrap();
        let back: File = toml::from_str(&printed).unwrap_or_else(|e| panic!("{e}\n{printed}"));
        assert_eq!(back, f, "{printed}");
    }
}

// ---------------------------------------------------------------- config errors

#[test]
fn an_unknown_key_is_a_parse_error_naming_it() {
    for (from, to, key) in [
        ("capacity_ah = 44.0", "capacity_a = 44.0", "capacity_a"),
        ("soc_min = 0.2", "soc_min = 0.2\nsoc_floor = 0.1", "soc_floor"),
        ("voltage_v = [", "volts = [1.0]\nvoltage_v = [", "volts"),
    ] {
        match load(&RINT.replace(from, to)) {
            Err(LoadError::Toml(e)) => {
                let m = e.to_string();
                assert!(m.contains(&format!("unknown field `{key}`")), "{m}");
                assert!(e.span().is_some(), "the parser points at the line");
            }
            other => panic!("{key}: {other:?}"),
        }
    }
    let e = load(&RINT.replace("model = \"rint\"", "model = \"lithium\"")).unwrap_err();
    assert!(format!("{e:?}").contains("unknown variant `lithium`"), "{e:?}");
}

#[test]
fn bad_values_are_rejected_naming_the_dotted_key() {
    let cases: &[(&str, &str, &str)] = &[
        ("capacity_ah = 44.0", "capacity_ah = -44.0", "battery.cell.capacity_ah"),
        ("capacity_ah = 44.0", "capacity_ah = nan", "battery.cell.capacity_ah"),
        ("resistance_ohm = 0.01", "resistance_ohm = -0.01", "battery.cell.resistance_ohm"),
        ("soc_min = 0.2", "soc_min = 1.0", "battery.soc_min"),
        ("soc_max = 1.0", "soc_max = 0.2", "battery.soc_max"),
        ("soc_max = 1.0", "soc_max = 1.0\nsoc_initial = 0.1", "battery.soc_initial"),
        ("cells_in_series = 3", "cells_in_series = 0", "battery.cells_in_series"),
        ("max_charge_current_a = 100.0", "max_charge_current_a = 0.0", "battery.max_charge_current_a"),
        (
            "max_discharge_current_a = 300.0",
            "max_discharge_current_a = inf",
            "battery.max_discharge_current_a",
        ),
        ("soc_max = 1.0", "soc_max = 1.0\nmin_voltage_v = 40.0", "battery.min_voltage_v"),
        ("soc = [0.0, 0.5, 1.0]", "soc = [0.0, 0.5, 1.2]", "battery.cell.ocv.soc[2]"),
        ("soc = [0.0, 0.5, 1.0]", "soc = [0.0, 0.6, 0.5]", "battery.cell.ocv"),
        (
            "[battery.cell.ocv]\nsoc = [0.0, 0.5, 1.0]\nvoltage_v = [11.6, 12.2, 12.7]\n",
            "",
            "battery.cell.ocv",
        ),
        ("resistance_ohm = 0.01", "e0_v = 12.0\nresistance_ohm = 0.01", "battery.cell.e0_v"),
        (
            "resistance_ohm = 0.01",
            "polarization_ohm = 0.04\nresistance_ohm = 0.01",
            "battery.cell.polarization_ohm",
        ),
        (
            "resistance_ohm = 0.01",
            "resistance_ohm = 0.01\npeukert_exponent = 1.2",
            "battery.cell.peukert_reference_current_a",
        ),
    ];
    for (from, to, field) in cases {
        let text = RINT.replace(from, to);
        assert_ne!(text, RINT, "{from}");
        let e = param_error(&text);
        assert_eq!(e.field(), *field, "{to}: {e}");
        assert!(e.to_string().contains(field), "{e}");
    }
    // A NaN is reported as not finite, not as out of range.
    assert!(matches!(
        param_error(&RINT.replace("capacity_ah = 44.0", "capacity_ah = nan")),
        ParamError::NotFinite { .. }
    ));
    // Shepherd without its keys, and with the other model's table.
    let e = param_error(&MUEV_ONE_UNIT.replace("e0_v = 36.0\n", ""));
    assert_eq!(e.field(), "battery.cell.e0_v");
    let e = param_error(&format!("{MUEV_ONE_UNIT}[battery.cell.ocv]\nsoc = [0.0]\nvoltage_v = [12.0]\n"));
    assert_eq!(e.field(), "battery.cell.ocv");
    assert!(e.to_string().contains("rint"), "{e}");
}

// ---------------------------------------------------------------- Shepherd, 000 eq. 19–20

#[test]
fn shepherd_reproduces_000_eq_20_as_one_unit_and_as_three_modules() {
    let packs = [muev_one_unit(), muev_three_modules()];
    // (i [A], it [Ah], E [V]); the first two worked by hand:
    // 36 − 0.04·1·10 = 35.6 and 36 − 0.04·2·100 − 0.04·2·22 = 26.24.
    let points = [
        (10.0, 0.0, 35.6),
        (100.0, 22.0, 26.24),
        (0.0, 0.0, 36.0),
        (300.0, 0.0, 24.0),
        (50.0, 11.0, eq20(50.0, 11.0)),
        (300.0, 33.0, eq20(300.0, 33.0)),
        (-50.0, 11.0, eq20(-50.0, 11.0)),
        (0.0, 22.0, 36.0 - 0.04 * 2.0 * 22.0),
    ];
    for (i, it, e) in points {
        assert!(close(eq20(i, it), e, 1e-12), "eq20({i}, {it})");
        for p in &packs {
            let s = p.state_at_soc(1.0 - it / 44.0);
            assert_eq!(s.extracted_ah, it);
            let v = p.terminal_voltage_v(&s, i);
            assert!(close(v, e, 1e-12), "{} cells: E({i} A, {it} Ah) = {v}, want {e}", p.series());
            assert!(close(p.open_circuit_voltage_v(&s), eq20(0.0, it), 1e-12));
        }
    }
}

#[test]
fn shepherd_extracted_charge_comes_from_coulomb_counting() {
    // 100 A for 792 s extracts 22 Ah; the voltage is then 000's (i = 100, it = 22) point.
    for p in [muev_one_unit(), muev_three_modules()] {
        let mut s = p.initial_state(None).unwrap();
        for _ in 0..792 {
            s = p.advance(&s, 100.0, 1.0);
        }
        assert!(close(s.extracted_ah, 22.0, 1e-12), "{}", s.extracted_ah);
        assert!(close(s.soc, 0.5, 1e-12));
        assert!(close(p.terminal_voltage_v(&s, 100.0), 26.24, 1e-11));
    }
    // 000 §III.D.2: 10 s at the 300 A saturation current is 0.833 Ah, 1.89 % of 44 Ah (000
    // reports a 1.5 % drop for its run, whose current first has to rise to 300 A).
    let p = muev_one_unit();
    let s = p.advance(&p.initial_state(None).unwrap(), 300.0, 10.0);
    assert!(close(1.0 - s.soc, 300.0 * 10.0 / 3600.0 / 44.0, 1e-15));
}

// ---------------------------------------------------------------- Rint, 003 eq. 7

#[test]
fn rint_current_solve_inverts_p_equals_v_times_i() {
    for (series, parallel, r) in [(3, 1, 0.01), (6, 2, 0.005), (1, 1, 0.0), (96, 3, 0.0015)] {
        let p = rint(series, parallel, r);
        for k in 1..=20 {
            let s = p.state_at_soc(f64::from(k) / 20.0);
            let (p_dis, p_chg) = (p.max_discharge_power_w(&s), p.max_charge_power_w(&s));
            assert!(p_dis > 0.0 && p_chg > 0.0);
            for j in -40..=40 {
                let demand = if j < 0 { p_chg } else { p_dis } * (f64::from(j) / 40.0);
                let sol = p.solve_power(&s, demand);
                assert_eq!(sol.limit, None, "{series}s{parallel}p soc {k}/20, P = {demand}");
                // V from the cell equation, independently of the solve.
                let v = p.terminal_voltage_v(&s, sol.current_a);
                let tol = 1e-12 * demand.abs();
                assert!(close(v * sol.current_a, demand, tol), "P = {demand}: V·I = {}", v * sol.current_a);
                assert!(close(sol.power_w, demand, tol));
                assert!(close(sol.voltage_v, v, 1e-12 * v));
                assert_eq!((sol.current_a > 0.0, sol.current_a < 0.0), (demand > 0.0, demand < 0.0));
            }
        }
    }
}

#[test]
fn rint_maximum_power_is_ocv_squared_over_4r() {
    // 3 × 12.7 V, 0.01 Ω: a = 38.1 V, b = 0.03 Ω ⇒ P_max = 38.1²/0.12 = 12 096.75 W at 635 A.
    let p =
        load(&RINT.replace("max_discharge_current_a = 300.0", "max_discharge_current_a = 1000.0")).unwrap();
    let s = p.initial_state(None).unwrap();
    assert!(close(p.max_discharge_power_w(&s), 38.1 * 38.1 / 0.12, 1e-9));
    let sol = p.solve_power(&s, 20_000.0);
    assert_eq!(sol.limit, Some(BatteryLimit::MaxPower));
    assert!(close(sol.current_a, 635.0, 1e-9));
    assert!(close(sol.voltage_v, 38.1 / 2.0, 1e-9));
    // Exactly the maximum is met without a flag; a hair above it is flagged.
    let at = p.solve_power(&s, p.max_discharge_power_w(&s));
    assert_eq!(at.limit, None);
    assert!(close(at.current_a, 635.0, 1e-4), "{at:?}");
    assert!(p.solve_power(&s, p.max_discharge_power_w(&s) * (1.0 + 1e-9)).limit.is_some());
}

// ---------------------------------------------------------------- limits

#[test]
fn demands_beyond_the_limits_are_limited_flagged_and_finite() {
    let p = muev_one_unit();
    let full = p.state_at_soc(1.0);
    let half = p.state_at_soc(0.5);
    // Full: a = 36 V, b = 0.04 Ω, the peak is at 450 A, so 300 A binds: 300·(36 − 12) = 7200 W.
    assert!(close(p.max_discharge_power_w(&full), 7200.0, 1e-9));
    let sol = p.solve_power(&full, 10_000.0);
    assert_eq!(sol.limit, Some(BatteryLimit::DischargeCurrent));
    assert_eq!(sol.current_a, 300.0);
    assert!(close(sol.power_w, 7200.0, 1e-9));
    // Half (it = 22): a = 34.24 V, b = 0.08 Ω, the peak at 214 A comes first: 34.24²/0.32 W.
    let sol = p.solve_power(&half, 10_000.0);
    assert_eq!(sol.limit, Some(BatteryLimit::MaxPower));
    assert!(close(sol.current_a, 214.0, 1e-9));
    assert!(close(sol.power_w, 34.24 * 34.24 / 0.32, 1e-9));
    assert!(close(sol.voltage_v, 17.12, 1e-12));
    // Charging at half: 100 A into 34.24 + 0.08·100 = 42.24 V.
    assert!(close(p.max_charge_power_w(&half), 4224.0, 1e-9));
    let sol = p.solve_power(&half, -10_000.0);
    assert_eq!(sol.limit, Some(BatteryLimit::ChargeCurrent));
    assert_eq!(sol.current_a, -100.0);
    assert!(close(sol.power_w, -4224.0, 1e-9));
    // A 30 V floor: (36 − 30)/0.04 = 150 A, 4500 W.
    let floor = load(&MUEV_ONE_UNIT.replace("soc_max = 1.0", "soc_max = 1.0\nmin_voltage_v = 30.0")).unwrap();
    let sol = floor.solve_power(&full, 5000.0);
    assert_eq!(sol.limit, Some(BatteryLimit::MinVoltage));
    assert!(close(sol.current_a, 150.0, 1e-9) && close(sol.voltage_v, 30.0, 1e-12));
    assert!(close(floor.max_discharge_power_w(&full), 4500.0, 1e-9));
    // Where the open-circuit voltage is already at the floor nothing can be drawn.
    let low = floor.state_at_soc(0.1);
    assert!(floor.open_circuit_voltage_v(&low) < 30.0);
    let sol = floor.solve_power(&low, 100.0);
    assert_eq!((sol.current_a, sol.power_w, sol.limit), (0.0, 0.0, Some(BatteryLimit::MinVoltage)));
    // Empty cells deliver nothing but can be charged.
    for soc in [0.0, -0.01] {
        let empty = p.state_at_soc(soc);
        assert!(empty.is_depleted());
        assert_eq!(p.max_discharge_power_w(&empty), 0.0);
        let sol = p.solve_power(&empty, 1000.0);
        assert_eq!((sol.current_a, sol.limit), (0.0, Some(BatteryLimit::Depleted)));
        let sol = p.solve_power(&empty, -100.0);
        assert!(sol.current_a < 0.0 && close(sol.power_w, -100.0, 1e-9), "{sol:?}");
    }
    // Infinite and NaN demands.
    for demand in [f64::INFINITY, f64::NEG_INFINITY, f64::NAN, f64::MAX, -f64::MAX] {
        for s in [full, half, p.state_at_soc(0.0)] {
            let sol = p.solve_power(&s, demand);
            assert!(finite(&sol), "{demand}: {sol:?}");
            assert!(sol.limit.is_some());
        }
    }
    assert_eq!(p.solve_power(&full, f64::NAN).limit, Some(BatteryLimit::InvalidDemand));
}

fn finite(s: &PowerSolution) -> bool {
    [s.current_a, s.voltage_v, s.power_w, s.open_circuit_voltage_v, s.loss_w].iter().all(|v| v.is_finite())
}

// ---------------------------------------------------------------- closed form vs bracketed solver

#[test]
fn closed_form_and_bracketed_solver_agree() {
    let peukert = MUEV_ONE_UNIT.replace(
        "polarization_ohm = 0.04",
        "polarization_ohm = 0.04\nresistance_ohm = 0.005\npeukert_exponent = 1.2\npeukert_reference_current_a = 2.2",
    );
    let packs =
        [muev_one_unit(), muev_three_modules(), load(&peukert).unwrap(), rint(3, 2, 0.01), rint(1, 1, 0.0)];
    let mut compared = 0;
    for p in &packs {
        for k in 0..=40 {
            let s = p.state_at_soc(f64::from(k) / 40.0);
            let (p_dis, p_chg) = (p.max_discharge_power_w(&s), p.max_charge_power_w(&s));
            for j in -25..=25 {
                let demand = if j < 0 { p_chg } else { p_dis } * (f64::from(j) / 20.0);
                let a = p.solve_power(&s, demand);
                let b = p.solve_power_iterative(&s, demand);
                assert_eq!(a.limit, b.limit, "{:?} soc {k}/40, P = {demand}", p.model());
                // Next to the peak of P(I) the current is ill-conditioned (dI/dP → ∞), so there
                // the currents agree to √ε only; the powers agree everywhere.
                let near_peak = (demand - p_dis).abs() <= 1e-9 * p_dis;
                let tol = if near_peak { 1e-6 } else { 1e-12 };
                assert!(
                    close(a.current_a, b.current_a, tol * a.current_a.abs().max(1.0)),
                    "P = {demand}: {a:?} vs {b:?}"
                );
                assert!(
                    close(a.power_w, b.power_w, 1e-12 * demand.abs().max(1.0)),
                    "P = {demand}: {a:?} vs {b:?}"
                );
                assert!(
                    close(a.voltage_v, b.voltage_v, tol * a.voltage_v.abs().max(1.0)),
                    "P = {demand}: {a:?} vs {b:?}"
                );
                compared += 1;
            }
        }
    }
    assert_eq!(compared, 5 * 41 * 51);
}

// ---------------------------------------------------------------- coulomb counting and Peukert

#[test]
fn one_hour_at_one_c_moves_soc_by_one() {
    for parallel in [1, 2] {
        let p = rint(3, parallel, 0.01);
        let i = 44.0 * f64::from(parallel);
        let start = p.initial_state(None).unwrap();
        let mut s = start;
        for _ in 0..3600 {
            s = p.advance(&s, i, 1.0);
        }
        assert!(close(start.soc - s.soc, 1.0, 1e-12), "{parallel}p: {}", s.soc);
        let one_step = p.advance(&start, i, 3600.0);
        assert!(close(start.soc - one_step.soc, 1.0, 1e-12));
        // And back: charging at C for an hour refills it.
        let back = p.advance(&one_step, -i, 3600.0);
        assert!(close(back.soc, start.soc, 1e-12));
    }
    let p = rint(3, 1, 0.01);
    let s = p.initial_state(Some(0.9)).unwrap();
    assert!(close(s.soc - p.advance(&s, 44.0, 3600.0).soc, 1.0, 1e-12));
    // Non-finite inputs leave the state alone rather than poisoning it.
    assert_eq!(p.advance(&s, f64::NAN, 1.0), s);
    assert_eq!(p.advance(&s, 10.0, f64::INFINITY), s);
}

#[test]
fn peukert_drains_faster_above_the_reference_current_and_equally_at_it() {
    let with = |k: &str| {
        load(&RINT.replace(
            "resistance_ohm = 0.01",
            &format!("resistance_ohm = 0.01\npeukert_exponent = {k}\npeukert_reference_current_a = 2.2"),
        ))
        .unwrap()
    };
    let (plain, peukert) = (with("1.0"), with("1.2"));
    assert_eq!(peukert.peukert_exponent(), 1.2);
    let s0 = plain.initial_state(None).unwrap();
    let drop = |p: &Pack, i: f64| s0.soc - p.advance(&s0, i, 3600.0).soc;
    assert_eq!(drop(&peukert, 2.2), drop(&plain, 2.2));
    assert!(close(drop(&plain, 2.2), 2.2 / 44.0, 1e-15));
    for i in [4.4, 22.0, 44.0, 300.0] {
        let ratio = drop(&peukert, i) / drop(&plain, i);
        assert!(ratio > 1.0);
        assert!(close(ratio, (i / 2.2f64).powf(0.2), 1e-12), "{i} A: {ratio}");
    }
    assert!(drop(&peukert, 1.0) < drop(&plain, 1.0));
    assert_eq!(drop(&peukert, -20.0), drop(&plain, -20.0));
    // Peukert run time at 22 A: t = 20 h·(44/(22·20))^1.2.
    let t_h = 44.0 / (44.0 * drop(&peukert, 22.0));
    assert!(close(t_h, 20.0 * (44.0f64 / (22.0 * 20.0)).powf(1.2), 1e-12));
}

// ---------------------------------------------------------------- properties

#[test]
fn every_solution_is_finite_lossy_and_consistent() {
    let floor = MUEV_ONE_UNIT.replace("soc_max = 1.0", "soc_max = 1.0\nmin_voltage_v = 28.0");
    let packs =
        [muev_one_unit(), muev_three_modules(), load(&floor).unwrap(), rint(3, 1, 0.01), rint(2, 3, 0.0)];
    let socs = [-0.05, 0.0, 1e-9, 1e-4, 0.001, 0.03, 0.2, 0.5, 0.77, 0.999, 1.0];
    let mut n = 0;
    for p in &packs {
        for &soc in &socs {
            let s: PackState = p.state_at_soc(soc);
            for e in -6..=6 {
                for sign in [-1.0, 1.0] {
                    for mantissa in [1.0, 2.5, 7.3] {
                        let demand = sign * mantissa * 10f64.powi(e);
                        let sol = p.solve_power(&s, demand);
                        n += 1;
                        assert!(finite(&sol), "{sol:?}");
                        assert!(sol.loss_w >= 0.0, "{sol:?}");
                        assert!(close(sol.power_w, sol.voltage_v * sol.current_a, 1e-12 * sol.power_w.abs()));
                        let balance = sol.open_circuit_voltage_v * sol.current_a;
                        assert!(close(balance, sol.power_w + sol.loss_w, 1e-9 * balance.abs().max(1.0)));
                        assert!(
                            sol.current_a <= p.max_discharge_current_a()
                                && sol.current_a >= -p.max_charge_current_a()
                        );
                        if sol.limit.is_none() {
                            assert!(close(sol.power_w, demand, 1e-12 * demand.abs()), "{demand}: {sol:?}");
                        } else {
                            assert!(sol.power_w.abs() <= demand.abs() * (1.0 + 1e-12), "{demand}: {sol:?}");
                        }
                        if let (Some(v_min), true) = (p.min_voltage_v(), sol.current_a > 0.0) {
                            assert!(sol.voltage_v >= v_min - 1e-9, "{sol:?}");
                        }
                        // Never more than the advertised maxima.
                        assert!(sol.power_w <= p.max_discharge_power_w(&s) * (1.0 + 1e-12) + 1e-12);
                        assert!(-sol.power_w <= p.max_charge_power_w(&s) * (1.0 + 1e-12) + 1e-12);
                        let next = p.advance(&s, sol.current_a, 1.0);
                        assert!(next.soc.is_finite() && next.extracted_ah.is_finite());
                    }
                }
            }
        }
    }
    assert_eq!(n, packs.len() * socs.len() * 13 * 2 * 3);
}

// ---------------------------------------------------------------- 003's pack

#[test]
fn the_003_pack_as_printed_is_an_almost_ideal_source() {
    // 003 Table 2: six 6 V lead-acid batteries in series, 225 Ah (20 h), R_int printed as
    // 66 × 10⁻⁶ Ω per battery; no OCV curve is given, so a flat 6 V stands in for it.
    let t = RINT
        .replace("cells_in_series = 3", "cells_in_series = 6")
        .replace("capacity_ah = 44.0", "capacity_ah = 225.0")
        .replace("resistance_ohm = 0.01", "resistance_ohm = 66e-6")
        .replace("soc = [0.0, 0.5, 1.0]", "soc = [0.0]")
        .replace("voltage_v = [11.6, 12.2, 12.7]", "voltage_v = [6.0]");
    let p = load(&t).unwrap();
    let s = p.initial_state(None).unwrap();
    assert!(close(p.nominal_energy_j(), 6.0 * 6.0 * 225.0 * 3600.0, 1e-6));
    // At the motor's rated 52 A (003 Table 3) the pack sags by 6·66 µΩ·52 A = 20.6 mV, 0.06 %.
    let sag = p.open_circuit_voltage_v(&s) - p.terminal_voltage_v(&s, 52.0);
    assert!(close(sag, 6.0 * 66e-6 * 52.0, 1e-12));
    assert!(sag / 36.0 < 1e-3);
    // Its P(I) peak, 36²/(4·396 µΩ) ≈ 818 kW, is far beyond any current limit.
    let huge = load(&t.replace("max_discharge_current_a = 300.0", "max_discharge_current_a = 1e6")).unwrap();
    assert!(close(huge.max_discharge_power_w(&s), 36.0 * 36.0 / (4.0 * 6.0 * 66e-6), 1e-3));
}

// ---------------------------------------------------------------- the dynamic stores from the file

/// Removes the `key = …` line (or, for `ocv`, the whole `[battery.cell.ocv]` table).
fn without_key(text: &str, key: &str) -> String {
    let lines: Vec<&str> = text.lines().collect();
    let kept: Vec<&str> = if key == "ocv" {
        let at = lines.iter().position(|l| l.starts_with("[battery.cell.ocv]")).expect("an OCV table");
        lines.iter().enumerate().filter(|(i, _)| !(at..at + 3).contains(i)).map(|(_, l)| *l).collect()
    } else {
        lines.iter().copied().filter(|l| !l.trim_start().starts_with(&format!("{key} "))).collect()
    };
    assert_eq!(kept.len(), lines.len() - if key == "ocv" { 3 } else { 1 }, "{key} in\n{text}");
    kept.join("\n")
}

/// Adds `key` (or, for `ocv`, an OCV table) to `[battery.cell]`.
fn with_key(text: &str, key: &str) -> String {
    if key == "ocv" {
        format!("{text}\n[battery.cell.ocv]\nsoc = [0.0, 1.0]\nvoltage_v = [10.0, 16.0]\n")
    } else {
        let t = text.replacen("[battery.cell]", &format!("[battery.cell]\n{key} = 2.5"), 1);
        assert_ne!(t, text);
        t
    }
}

#[test]
fn the_documented_dynamic_stores_parse_and_validate() {
    let (one_rc, two_rc, supercap) = doc_dynamic_examples();
    for (text, model, states) in [
        (&one_rc, BatteryModel::Thevenin1Rc, 2),
        (&two_rc, BatteryModel::Thevenin2Rc, 3),
        (&supercap, BatteryModel::Supercapacitor, 1),
    ] {
        let qs = load(text).unwrap_or_else(|e| panic!("{e:?}\n{text}"));
        assert_eq!(qs.model(), model);
        assert_eq!((qs.series(), qs.parallel(), qs.min_voltage_v()), (3, 1, Some(30.0)));
        let dy = load_dynamic(text).unwrap().unwrap_or_else(|| panic!("{model:?} has a dynamic store"));
        assert_eq!(dy.state_len(), states);
        assert_eq!((dy.series(), dy.parallel(), dy.soc_min(), dy.soc_max()), (3, 1, 0.2, 1.0));
        assert_eq!(dy.initial_state(None).unwrap(), StoreState::at_rest(1.0));
        // Both modes hold the same charge and energy.
        assert!(close(qs.capacity_ah(), dy.capacity_ah(), 1e-12));
        assert!(close(qs.nominal_energy_j(), dy.nominal_energy_j(), 1e-6), "{model:?}");
    }
    let thevenin = load_dynamic(&two_rc).unwrap().unwrap();
    let Store::Thevenin(cell) = thevenin.store() else { panic!("{:?}", thevenin.store()) };
    let taus: Vec<f64> = cell.branches().iter().map(|b| b.time_constant_s()).collect();
    assert_eq!((cell.series_resistance_ohm(), cell.capacity_ah()), (0.006, 44.0));
    assert!(close(taus[0], 10.0, 1e-12) && close(taus[1], 100.0, 1e-12), "{taus:?}");
    let sc = load_dynamic(&supercap).unwrap().unwrap();
    let Store::Supercap(cell) = sc.store() else { panic!("{:?}", sc.store()) };
    assert_eq!(
        (cell.capacitance_f(), cell.rated_voltage_v(), cell.series_resistance_ohm()),
        (500.0, 16.0, 0.0021)
    );
    assert_eq!(cell.leakage_resistance_ohm(), 3200.0);
    // 3 × ½·500 F·(16 V)² = 192 kJ; 500 F·16 V = 8000 C = 2.222 Ah.
    assert!(close(sc.nominal_energy_j(), 3.0 * 0.5 * 500.0 * 256.0, 1e-9));
    assert!(close(load(&supercap).unwrap().capacity_ah(), 8000.0 / 3600.0, 1e-12));
    // rint and shepherd have no dynamic store: the dynamic mode runs their Pack.
    let (rint_text, shepherd_text) = doc_examples();
    assert!(load_dynamic(&rint_text).unwrap().is_none());
    assert!(load_dynamic(&shepherd_text).unwrap().is_none());
}

#[test]
fn each_model_requires_its_keys_by_dotted_name() {
    let (one_rc, two_rc, supercap) = doc_dynamic_examples();
    let (rint_text, shepherd_text) = doc_examples();
    let cases: [(&str, &str, &[&str]); 5] = [
        ("rint", &rint_text, &["capacity_ah", "resistance_ohm", "ocv"]),
        ("shepherd", &shepherd_text, &["capacity_ah", "e0_v", "polarization_ohm"]),
        (
            "thevenin_1rc",
            &one_rc,
            &["capacity_ah", "resistance_ohm", "rc1_resistance_ohm", "rc1_capacitance_f", "ocv"],
        ),
        (
            "thevenin_2rc",
            &two_rc,
            &[
                "capacity_ah",
                "resistance_ohm",
                "rc1_resistance_ohm",
                "rc1_capacitance_f",
                "rc2_resistance_ohm",
                "rc2_capacitance_f",
                "ocv",
            ],
        ),
        ("supercapacitor", &supercap, &["capacitance_f", "rated_voltage_v", "resistance_ohm"]),
    ];
    for (model, text, keys) in cases {
        for key in keys {
            let e = param_error_both(&without_key(text, key));
            assert_eq!(e.field(), format!("battery.cell.{key}"), "{model}: {e}");
            assert_eq!(
                e.to_string(),
                format!("`battery.cell.{key}`: is required for battery model \"{model}\"")
            );
        }
    }
    // The optional keys may go.
    for (text, key) in [(&supercap, "leakage_resistance_ohm"), (&shepherd_text, "resistance_ohm")] {
        load(&without_key(text, key)).unwrap();
    }
    let no_leak = load_dynamic(&without_key(&supercap, "leakage_resistance_ohm")).unwrap().unwrap();
    let Store::Supercap(cell) = no_leak.store() else { panic!() };
    assert_eq!(cell.leakage_resistance_ohm(), f64::INFINITY);
}

#[test]
fn each_model_rejects_the_other_models_keys_naming_their_model() {
    let (one_rc, two_rc, supercap) = doc_dynamic_examples();
    let (rint_text, shepherd_text) = doc_examples();
    // (model, its example, foreign key, the models the key belongs to as the message says)
    let thevenin = "models \"rint\", \"thevenin_1rc\" and \"thevenin_2rc\"";
    let rc1 = "models \"thevenin_1rc\" and \"thevenin_2rc\"";
    let cases: &[(&str, &str, &str, &str)] = &[
        ("rint", &rint_text, "rc1_resistance_ohm", rc1),
        ("rint", &rint_text, "rc2_capacitance_f", "model \"thevenin_2rc\""),
        ("rint", &rint_text, "capacitance_f", "model \"supercapacitor\""),
        ("rint", &rint_text, "leakage_resistance_ohm", "model \"supercapacitor\""),
        ("rint", &rint_text, "e0_v", "model \"shepherd\""),
        ("shepherd", &shepherd_text, "rc1_capacitance_f", rc1),
        ("shepherd", &shepherd_text, "rated_voltage_v", "model \"supercapacitor\""),
        ("shepherd", &shepherd_text, "ocv", thevenin),
        ("thevenin_1rc", &one_rc, "rc2_resistance_ohm", "model \"thevenin_2rc\""),
        ("thevenin_1rc", &one_rc, "rc2_capacitance_f", "model \"thevenin_2rc\""),
        ("thevenin_1rc", &one_rc, "polarization_ohm", "model \"shepherd\""),
        ("thevenin_2rc", &two_rc, "e0_v", "model \"shepherd\""),
        ("thevenin_2rc", &two_rc, "capacitance_f", "model \"supercapacitor\""),
        ("thevenin_2rc", &two_rc, "rated_voltage_v", "model \"supercapacitor\""),
        ("thevenin_2rc", &two_rc, "leakage_resistance_ohm", "model \"supercapacitor\""),
        (
            "supercapacitor",
            &supercap,
            "capacity_ah",
            "models \"rint\", \"shepherd\", \"thevenin_1rc\", \"thevenin_2rc\" and \"round_trip_efficiency\"",
        ),
        ("supercapacitor", &supercap, "ocv", thevenin),
        ("supercapacitor", &supercap, "e0_v", "model \"shepherd\""),
        ("supercapacitor", &supercap, "rc1_resistance_ohm", rc1),
        ("supercapacitor", &supercap, "rc2_resistance_ohm", "model \"thevenin_2rc\""),
        (
            "supercapacitor",
            &supercap,
            "peukert_exponent",
            "models \"rint\", \"shepherd\", \"thevenin_1rc\" and \"thevenin_2rc\"",
        ),
    ];
    for (model, text, key, owners) in cases {
        let e = param_error_both(&with_key(text, key));
        assert_eq!(e.field(), format!("battery.cell.{key}"), "{model} + {key}: {e}");
        let m = e.to_string();
        let want = format!(
            "`battery.cell.{key}`: is a key of battery {owners}, but battery.model = \"{model}\"; remove it or change the model"
        );
        assert!(m.starts_with(&want), "{m}\nwant {want}");
    }
    // A bad value in a dynamic store's key is named as well, by both constructors.
    for (text, from, to, field) in [
        (&two_rc, "rc2_capacitance_f = 50000.0", "rc2_capacitance_f = 0.0", "battery.cell.rc2_capacitance_f"),
        (
            &one_rc,
            "rc1_resistance_ohm = 0.002",
            "rc1_resistance_ohm = -1.0",
            "battery.cell.rc1_resistance_ohm",
        ),
        (&supercap, "rated_voltage_v = 16.0", "rated_voltage_v = nan", "battery.cell.rated_voltage_v"),
        (
            &supercap,
            "leakage_resistance_ohm = 3200.0",
            "leakage_resistance_ohm = 0.0",
            "battery.cell.leakage_resistance_ohm",
        ),
        // 3 × 16 V = 48 V at soc_max: a 50 V floor could never be met.
        (&supercap, "min_voltage_v = 30.0", "min_voltage_v = 50.0", "battery.min_voltage_v"),
        (&two_rc, "soc_min = 0.2", "soc_min = 1.2", "battery.soc_min"),
    ] {
        let t = text.replace(from, to);
        assert_ne!(&t, text, "{from}");
        assert_eq!(param_error_both(&t).field(), field);
    }
}

// ---------------------------------------------------------------- quasi-static equivalents

/// One classical RK4 step of a dynamic pack at constant pack current `i`.
fn rk4(p: &DynamicPack, s: &StoreState, i: f64, h: f64) -> StoreState {
    let axpy = |x: &StoreState, k: &StoreState, a: f64| StoreState {
        soc: x.soc + a * k.soc,
        rc1_voltage_v: x.rc1_voltage_v + a * k.rc1_voltage_v,
        rc2_voltage_v: x.rc2_voltage_v + a * k.rc2_voltage_v,
    };
    let k1 = p.derivatives(s, i);
    let k2 = p.derivatives(&axpy(s, &k1, h / 2.0), i);
    let k3 = p.derivatives(&axpy(s, &k2, h / 2.0), i);
    let k4 = p.derivatives(&axpy(s, &k3, h), i);
    let k = StoreState {
        soc: (k1.soc + 2.0 * k2.soc + 2.0 * k3.soc + k4.soc) / 6.0,
        rc1_voltage_v: (k1.rc1_voltage_v
            + 2.0 * k2.rc1_voltage_v
            + 2.0 * k3.rc1_voltage_v
            + k4.rc1_voltage_v)
            / 6.0,
        rc2_voltage_v: (k1.rc2_voltage_v
            + 2.0 * k2.rc2_voltage_v
            + 2.0 * k3.rc2_voltage_v
            + k4.rc2_voltage_v)
            / 6.0,
    };
    axpy(s, &k, h)
}

#[test]
fn a_thevenin_packs_quasi_static_equivalent_is_its_steady_state() {
    let (one_rc, two_rc, _) = doc_dynamic_examples();
    let pack_2s3p = |t: &str| {
        t.replace("cells_in_series = 3", "cells_in_series = 2")
            .replace("strings_in_parallel = 1", "strings_in_parallel = 3")
            .replace("min_voltage_v = 30.0", "min_voltage_v = 20.0")
    };
    for text in [one_rc.clone(), two_rc.clone(), pack_2s3p(&one_rc), pack_2s3p(&two_rc)] {
        let (qs, dy) = (load(&text).unwrap(), load_dynamic(&text).unwrap().unwrap());
        let (s, p) = (f64::from(qs.series()), f64::from(qs.parallel()));
        // R0 + R1 (+ R2), per cell 0.008 (1-RC) or 0.010 Ω (2-RC), scaled by s/p.
        let r_cell = if dy.state_len() == 3 { 0.010 } else { 0.008 };
        for soc in [1.0, 0.9, 0.5, 0.25, 0.2] {
            let (a, b) = qs.thevenin_v_ohm(&qs.state_at_soc(soc));
            assert!(close(b, dy.quasi_static_resistance_ohm(), 1e-15), "{b}");
            assert!(close(b, s * r_cell / p, 1e-15), "{b}");
            assert!(close(a, dy.open_circuit_voltage_v(&StoreState::at_rest(soc)), 1e-12));
            for i in [-90.0, -10.0, 0.0, 5.0, 44.0, 150.0, 300.0] {
                let v_dyn = dy.terminal_voltage_v(&dy.steady_state(soc, i), i);
                let v_qs = qs.terminal_voltage_v(&qs.state_at_soc(soc), i);
                assert!(close(v_qs, v_dyn, 1e-9), "soc {soc}, {i} A: {v_qs} vs {v_dyn}");
            }
        }
    }
    // The 2-RC example settles to the rint example: R0 + R1 + R2 = 0.006 + 0.002 + 0.002 = 0.01 Ω.
    let (rint_text, _) = doc_examples();
    let (rint, thevenin) = (load(&rint_text).unwrap(), load(&two_rc).unwrap());
    for soc in [1.0, 0.6, 0.2] {
        let (x, y) = (rint.state_at_soc(soc), thevenin.state_at_soc(soc));
        for i in [-100.0, 120.0] {
            assert!(close(rint.terminal_voltage_v(&x, i), thevenin.terminal_voltage_v(&y, i), 1e-12));
        }
    }
}

#[test]
fn a_thevenin_pack_driven_at_constant_current_settles_to_the_quasi_static_voltage() {
    // From rest at SOC 0.9, 20 A (discharge) or 15 A (charge) for 3000 s = 300 τ1 = 30 τ2, RK4
    // with 0.25 s steps; the transients are then e^-30 ≈ 1e-13 of R_k·I.
    let (one_rc, two_rc, _) = doc_dynamic_examples();
    for text in [&one_rc, &two_rc] {
        let (qs, dy) = (load(text).unwrap(), load_dynamic(text).unwrap().unwrap());
        for (i, soc0) in [(20.0, 0.9), (-15.0, 0.3)] {
            let (h, t_end) = (0.25, 3000.0);
            let mut x = dy.initial_state(Some(soc0)).unwrap();
            let v_start = dy.terminal_voltage_v(&x, i);
            for _ in 0..(t_end / h) as usize {
                x = rk4(&dy, &x, i, h);
            }
            // Coulomb counting is the same in both modes.
            let q = qs.advance(&qs.state_at_soc(soc0), i, t_end);
            assert!(close(x.soc, q.soc, 1e-12), "{} vs {}", x.soc, q.soc);
            assert!(close(x.soc, soc0 - i * t_end / 3600.0 / 44.0, 1e-12));
            let v_dyn = dy.terminal_voltage_v(&x, i);
            let v_qs = qs.terminal_voltage_v(&q, i);
            assert!(close(v_dyn, v_qs, 1e-9), "{i} A: {v_dyn} vs {v_qs}");
            // At the start the RC branches carried no voltage: the dynamic pack sagged less.
            let rc_sag = 3.0 * (qs.thevenin_v_ohm(&q).1 / 3.0 - 0.006) * i;
            let v_qs_start = qs.terminal_voltage_v(&qs.state_at_soc(soc0), i);
            assert!(close(v_start - v_qs_start, rc_sag, 1e-12), "{} vs {rc_sag}", v_start - v_qs_start);
        }
    }
}

#[test]
fn a_supercapacitors_quasi_static_equivalent_is_linear_in_soc() {
    let (_, _, supercap) = doc_dynamic_examples();
    let (qs, dy) = (load(&supercap).unwrap(), load_dynamic(&supercap).unwrap().unwrap());
    // 3 × 16 V modules: V_oc(0.5) = 3·16/2 = 24 V, per cell V_rated/2 = 8 V.
    let half = qs.state_at_soc(0.5);
    assert!(close(qs.open_circuit_voltage_v(&half), 3.0 * 16.0 / 2.0, 1e-12));
    assert!(close(qs.thevenin_v_ohm(&half).1, 3.0 * 0.0021, 1e-15));
    for soc in [0.0, 0.2, 0.5, 0.625, 0.9, 1.0] {
        let (x, y) = (qs.state_at_soc(soc), StoreState::at_rest(soc));
        assert!(close(qs.open_circuit_voltage_v(&x), 48.0 * soc, 1e-12));
        assert!(close(qs.open_circuit_voltage_v(&x), dy.open_circuit_voltage_v(&y), 1e-12));
        for i in [-100.0, 0.0, 30.0, 300.0] {
            assert!(close(qs.terminal_voltage_v(&x, i), dy.terminal_voltage_v(&y, i), 1e-12), "{soc}, {i} A");
        }
    }
    // Coulomb counting: dSOC/dt = −I/(C·V_rated) in both, once the leakage is left out.
    let no_leak = load_dynamic(&without_key(&supercap, "leakage_resistance_ohm")).unwrap().unwrap();
    let d = no_leak.derivatives(&StoreState::at_rest(0.8), 40.0).soc;
    assert!(close(qs.soc_rate_per_s(40.0), -40.0 / (500.0 * 16.0), 1e-15));
    assert!(close(qs.soc_rate_per_s(40.0), d, 1e-15));
    // The power solve of the two is the same: both are a − b·I with the same a and b.
    for p in [-2000.0, 500.0, 5000.0] {
        let (a, b) = (qs.solve_power(&half, p), dy.solve_power(&StoreState::at_rest(0.5), p));
        assert!(close(a.current_a, b.current_a, 1e-9) && a.limit == b.limit, "{a:?} vs {b:?}");
    }
}
