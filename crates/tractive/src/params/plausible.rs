//! Plausible ranges for every physical key of a vehicle file: the values an EV engineer would
//! accept for anything from a kick scooter to a 40 t bus, plus the idealisations tests use (a
//! loss switched off is 0, an efficiency 1). A component's own check says what is *possible*
//! (`> 0`, `(0, 1]`); this table says what is *believable*, so a typo of 1e-9 Ah or 1e300 kg is
//! refused with the key, the value and the range instead of driving a run to an SOC of −2e7.
//!
//! One table, [`VEHICLE`], read three ways: by [`check_vehicle_tree`] when a file is validated,
//! by [`markdown_table`] which `docs/vehicle-file.md` holds verbatim (a test compares them), and
//! by a test that every numeric key of every preset and example has a rule.
//!
//! A rule's `key` is a dotted suffix of the key's path (array indices left out): `resistance_ohm`
//! matches every resistance, `cell.resistance_ohm` only the battery cell's; the rule with the
//! most segments wins. Arrays are checked element by element (`motor.map.torque_nm[3]`).

use super::{Number, ParamError};

/// The believable values of one kind of key: `min <= v <= max`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plausible {
    /// A dotted suffix of the key path, e.g. `body.curb_mass_kg` or `resistance_ohm`.
    pub key: &'static str,
    /// Smallest believable value, in the key's unit.
    pub min: f64,
    /// Largest believable value, in the key's unit.
    pub max: f64,
    /// Why these bounds (the extremes they admit).
    pub why: &'static str,
}

const fn r(key: &'static str, min: f64, max: f64, why: &'static str) -> Plausible {
    Plausible { key, min, max, why }
}

/// The vehicle file's plausible ranges (docs/vehicle-file.md, "Plausible ranges").
pub const VEHICLE: &[Plausible] = &[
    // Body.
    r("curb_mass_kg", 5.0, 60_000.0, "kick scooter to an articulated bus"),
    r("payload_mass_kg", 0.0, 40_000.0, "none to a full bus or truck load"),
    r("wheel_radius_m", 0.04, 1.5, "scooter castor to a mining-truck tyre"),
    r("wheels_kgm2", 0.0, 500.0, "all wheels and axles of a bus"),
    r("rotating_inertia.factor", 1.0, 3.0, "δ of a car in top gear to a low first gear"),
    r("rotating_inertia.a", 0.0, 1.0, "002 eq. 8: δ = 1 + a + b·N²"),
    r("rotating_inertia.b", 0.0, 0.1, "002 eq. 8"),
    // Road load.
    r("drag_coefficient", 0.0, 2.0, "0 switches aero off; a flat plate is 1.2"),
    r("frontal_area_m2", 0.0, 15.0, "a rider to a double-deck bus"),
    r("rolling.coefficient", 0.0, 0.1, "rail 0.001, car tyre 0.01, soft tyre on gravel 0.05"),
    r("rolling.a", 0.0, 0.1, "as rolling.coefficient"),
    r("rolling.b_s_per_m", 0.0, 0.01, "004 eq. 4: 0.0002 for a car"),
    r("static_friction_coefficient", 0.0, 0.2, "breakaway, above rolling"),
    r("f0_n", 0.0, 20_000.0, "coast-down f0 of a 40 t vehicle"),
    r("f1_n_per_mps", 0.0, 1_000.0, "coast-down f1"),
    r("f2_n_per_mps2", 0.0, 20.0, "coast-down f2: ½·ρ·CdA of CdA 15 m² at ρ 1.3 is 10"),
    // Environment.
    r("air_density_kg_m3", 0.5, 1.5, "5000 m altitude to −30 °C at sea level"),
    r("gravity_mps2", 9.7, 9.9, "anywhere on Earth's surface"),
    r("wind_speed_mps", -40.0, 40.0, "a storm, head or tail"),
    // Driveline, brakes, converter.
    r("gear_ratio", 0.2, 50.0, "overdrive to a hub-less scooter reduction"),
    r("efficiency_motoring", 0.3, 1.0, "a worn chain drive to ideal"),
    r("efficiency_regen", 0.3, 1.0, "a worn chain drive to ideal"),
    r("max_deceleration_mps2", 0.5, 15.0, "a trailer brake to 1.5 g"),
    r("converter.efficiency", 0.3, 1.0, "a resistor controller to ideal"),
    // Motor (map, constant efficiency, DC and PMSM machines).
    r("motor.efficiency", 0.3, 1.0, "a small brushed motor to ideal"),
    r("map.efficiency", 0.01, 1.0, "a map's corner at low load (a tabulated machine's floor)"),
    r("map.speed_rpm", 0.0, 50_000.0, "as max_speed_rpm"),
    r("map.torque_nm", 0.0, 20_000.0, "as max_torque_nm"),
    r("max_torque_nm", 0.05, 20_000.0, "a hub motor of a toy to a bus's central motor"),
    r("regen_max_torque_nm", 0.0, 20_000.0, "as max_torque_nm"),
    r("max_power_w", 10.0, 2.0e6, "a 10 W toy to a 2 MW mining truck"),
    r("regen_max_power_w", 0.0, 2.0e6, "as max_power_w"),
    r("max_speed_rpm", 100.0, 50_000.0, "a direct-drive hub motor to a high-speed PMSM"),
    r("base_speed_rpm", 10.0, 50_000.0, "as max_speed_rpm"),
    r("rotor_inertia_kgm2", 0.0, 50.0, "a 1 MW rotor is about 10 kg·m²"),
    r("resistance_ohm", 0.0, 100.0, "a winding, field or table entry"),
    r("armature_resistance_ohm", 0.0, 100.0, "a small DC motor's armature is about 1 Ω"),
    r("field_resistance_ohm", 0.0, 1_000.0, "a shunt field winding"),
    r("stator_resistance_ohm", 0.0, 100.0, "a PMSM phase"),
    r("armature_resistance.current_a", 0.0, 10_000.0, "a table of R_a(I_a)"),
    r("armature_inductance_h", 1e-7, 10.0, "0.1 µH to a 10 H field coil"),
    r("field_inductance_h", 1e-7, 100.0, "a shunt field's inductance"),
    r("mutual_inductance_h", 1e-7, 10.0, "a wound field's mutual inductance"),
    r("d_axis_inductance_h", 1e-7, 1.0, "a PMSM's L_d"),
    r("q_axis_inductance_h", 1e-7, 1.0, "a PMSM's L_q"),
    r("time_constant_s", 1e-6, 10.0, "an armature's L/R"),
    r("flux_linkage_wb", 1e-4, 10.0, "a PMSM's ψ_m"),
    r("flux.coefficient_v_s_per_rad", 1e-4, 50.0, "K of a toy to a bus DC machine"),
    r("flux.coefficients_v_s_per_rad", -50.0, 50.0, "polynomial coefficients of K(I_f)"),
    r("flux.exponent", 0.0, 2.0, "a power law K = c·I_f^n"),
    r("flux.max_field_current_a", 0.01, 1_000.0, "the power law's upper current"),
    r("flux.field_current_a", 0.0, 1_000.0, "a table of K(I_f)"),
    r("flux.k_v_s_per_rad", 0.0, 50.0, "a table of K(I_f)"),
    r("pole_pairs", 1.0, 50.0, "a two-pole machine to an outer-rotor hub motor"),
    r("max_phase_current_peak_a", 0.1, 10_000.0, "a PMSM's current limit"),
    r("coulomb_torque_nm", 0.0, 1_000.0, "friction of a machine"),
    r("viscous_nm_s_per_rad", 0.0, 10.0, "viscous friction"),
    r("reverse_coulomb_torque_nm", 0.0, 1_000.0, "friction of a machine"),
    r("reverse_viscous_nm_s_per_rad", 0.0, 10.0, "viscous friction"),
    // Motor controller.
    r("max_armature_current_a", 0.1, 10_000.0, "a scooter controller to a bus's"),
    r("max_field_current_a", 0.01, 1_000.0, "a wound field's"),
    r("motor_controller.max_speed_rpm", 100.0, 50_000.0, "as the motor's"),
    r("speed_governor.proportional_band_rpm", 1.0, 5_000.0, "a tight limiter to a soft droop"),
    r("speed_governor.integral_time_s", 0.01, 100.0, "a drive's speed loop to a vehicle's"),
    r("current_loop_bandwidth_hz", 1.0, 20_000.0, "below the switching frequency"),
    r("switching_frequency_hz", 100.0, 200_000.0, "an IGBT bus drive to a GaN stage"),
    r("switch_resistance_ohm", 0.0, 10.0, "a device's slope resistance"),
    r("diode_resistance_ohm", 0.0, 10.0, "a device's slope resistance"),
    r("device_resistance_ohm", 0.0, 10.0, "a device's slope resistance"),
    r("switch_threshold_v", 0.0, 10.0, "an IGBT's V_ce0"),
    r("diode_forward_v", 0.0, 10.0, "a diode's forward drop"),
    r("device_threshold_voltage_v", 0.0, 10.0, "an IGBT's V_ce0"),
    r("switching_energy_j", 0.0, 10.0, "E_on + E_off of a module"),
    r("switching_reference_current_a", 0.1, 10_000.0, "the data sheet's test current"),
    r("switching_reference_voltage_v", 1.0, 5_000.0, "the data sheet's test voltage"),
    r("current_limit.current_a", 0.1, 10_000.0, "a time rating's current"),
    r("current_limit.duration_s", 0.1, 1.0e6, "a time rating's duration"),
    r("throttle_fraction", 0.0, 1.0, "a pedal position"),
    r("duty_fraction", 0.0, 1.0, "a duty cycle"),
    r("field_duty_bands.coefficients", -100.0, 100.0, "000's fitted polynomial"),
    // Battery.
    r("cells_in_series", 1.0, 2_000.0, "one module to a 1500 V string"),
    r("strings_in_parallel", 1.0, 2_000.0, "one string to a cylindrical-cell pack"),
    r("capacity_ah", 0.01, 5_000.0, "a coin cell to a bus's pack modelled as one cell"),
    r("cell.resistance_ohm", 0.0, 10.0, "a 0.1 mΩ prismatic cell to a small pack modelled as one cell"),
    r("polarization_ohm", 0.0, 10.0, "Shepherd's K, as resistance_ohm"),
    r("rc1_resistance_ohm", 1e-7, 10.0, "an RC branch, as resistance_ohm"),
    r("rc2_resistance_ohm", 1e-7, 10.0, "an RC branch, as resistance_ohm"),
    r("rc1_capacitance_f", 1e-3, 1.0e8, "an RC branch's C"),
    r("rc2_capacitance_f", 1e-3, 1.0e8, "an RC branch's C"),
    r("capacitance_f", 0.1, 1.0e6, "a supercapacitor module or cell"),
    r("leakage_resistance_ohm", 1.0, 1.0e9, "self-discharge across C"),
    r("e0_v", 0.5, 1_500.0, "a cell to a pack modelled as one cell"),
    r("ocv.voltage_v", 0.0, 1_500.0, "a cell to a pack modelled as one cell"),
    r("rated_voltage_v", 0.5, 1_500.0, "a supercapacitor cell to a module string"),
    r("min_voltage_v", 0.0, 1_500.0, "a pack's floor"),
    r("max_discharge_current_a", 0.01, 10_000.0, "a scooter's pack to a bus's"),
    r("max_charge_current_a", 0.01, 10_000.0, "a scooter's pack to a bus's"),
    r("peukert_exponent", 1.0, 2.0, "lead-acid is 1.1–1.4"),
    r("peukert_reference_current_a", 0.001, 10_000.0, "the rated-capacity current"),
    r("ocv.soc", 0.0, 1.0, "a state of charge"),
    r("soc_initial", 0.0, 1.0, "a state of charge"),
    r("soc_min", 0.0, 1.0, "a state of charge"),
    r("soc_max", 0.0, 1.0, "a state of charge"),
    // Regeneration, auxiliaries, VCU.
    r("min_speed_kmh", 0.0, 500.0, "a vehicle speed"),
    r("max_speed_kmh", 0.0, 500.0, "a vehicle speed"),
    r("regen.max_soc", 0.0, 1.0, "a state of charge"),
    r("power_w", 0.0, 1.0e6, "a light to a 1 MW load bank on a test bus"),
    r("time_s", 0.0, 1.0e7, "a schedule's time (four months)"),
    r("regen_fraction", 0.0, 1.0, "a share"),
    // Requirements (`[requirements]`: checked by `perf`, held by `optimize`; not simulated).
    r("requirements.passengers", 1.0, 200.0, "a single seat to a full bus"),
    r("requirements.payload_kg", 0.0, 40_000.0, "as payload_mass_kg"),
    r("requirements.top_speed_kmh_min", 1.0, 500.0, "a vehicle speed"),
    r("requirements.range_km_min", 0.1, 100_000.0, "a test lap to a lifetime"),
    r("requirements.range_soc_cutoff", 0.0, 0.99, "a state of charge below full"),
    r("acceleration.from_kmh", 0.0, 500.0, "a vehicle speed"),
    r("acceleration.to_kmh", 1.0, 500.0, "a vehicle speed"),
    r("acceleration.time_s_max", 0.1, 3_600.0, "a sprint to an hour"),
    r("gradeability.speed_kmh", 0.0, 500.0, "a vehicle speed (0: start-off)"),
    r("gradeability.grade_pct_min", 0.0, 100.0, "flat to 45°"),
];

/// The rule for a key path (indices left out), if any: the one whose dotted suffix has most
/// segments.
pub fn rule_for(path: &str) -> Option<&'static Plausible> {
    let segments: Vec<&str> = path.split('.').map(|s| s.split('[').next().unwrap_or(s)).collect();
    VEHICLE
        .iter()
        .filter(|p| {
            let k: Vec<&str> = p.key.split('.').collect();
            k.len() <= segments.len() && segments[segments.len() - k.len()..] == k[..]
        })
        .max_by_key(|p| p.key.split('.').count())
}

/// `v` against its rule: the same [`ParamError::OutOfRange`] as the components' own checks.
pub fn check(field: &str, v: f64, rule: &Plausible) -> Result<f64, ParamError> {
    super::within(field, v, rule.min, rule.max)
}

/// Every number in `tree` (a vehicle file as TOML, its paths dotted, arrays indexed) against
/// its rule; numbers without one are left to their component's own check.
pub fn check_vehicle_tree(tree: &toml::Value) -> Result<(), ParamError> {
    let mut first = Ok(());
    walk_numbers(tree, &mut String::new(), &mut |path, v| {
        if first.is_ok()
            && let Some(rule) = rule_for(path)
            && let Err(e) = check(path, v, rule)
        {
            first = Err(e);
        }
    });
    first
}

/// Calls `f(path, value)` for every number in `v`, tables in key order, paths as the errors name them
/// (`auxiliary[1].power_w`, `motor.map.efficiency[2][3]`).
pub fn walk_numbers(v: &toml::Value, path: &mut String, f: &mut impl FnMut(&str, f64)) {
    match v {
        toml::Value::Integer(i) => f(path, *i as f64),
        toml::Value::Float(x) => f(path, *x),
        toml::Value::Table(t) => {
            for (k, x) in t {
                let len = path.len();
                if !path.is_empty() {
                    path.push('.');
                }
                path.push_str(k);
                walk_numbers(x, path, f);
                path.truncate(len);
            }
        }
        toml::Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                let len = path.len();
                path.push_str(&format!("[{i}]"));
                walk_numbers(x, path, f);
                path.truncate(len);
            }
        }
        _ => {}
    }
}

/// The table in `docs/vehicle-file.md` ("Plausible ranges"), generated from [`VEHICLE`].
pub fn markdown_table() -> String {
    let mut s = String::from("| key (dotted suffix) | min | max | admits |\n|---|---|---|---|\n");
    for p in VEHICLE {
        s.push_str(&format!("| `{}` | {} | {} | {} |\n", p.key, Number(p.min), Number(p.max), p.why));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_longest_suffix_wins() {
        assert_eq!(rule_for("battery.cell.resistance_ohm").unwrap().key, "cell.resistance_ohm");
        assert_eq!(rule_for("motor.armature_resistance.resistance_ohm").unwrap().key, "resistance_ohm");
        assert_eq!(rule_for("motor.map.efficiency[2][3]").unwrap().key, "map.efficiency");
        assert_eq!(rule_for("auxiliary[1].power_w").unwrap().key, "power_w");
        assert_eq!(rule_for("motor_controller.max_speed_rpm").unwrap().key, "motor_controller.max_speed_rpm");
        assert!(rule_for("name").is_none());
    }

    #[test]
    fn a_tree_is_refused_by_key_value_and_range() {
        let t: toml::Value =
            toml::from_str("[battery.cell]\ncapacity_ah = 1e-9\nresistance_ohm = 0.01\n").unwrap();
        let e = check_vehicle_tree(&t).unwrap_err();
        assert_eq!(e.to_string(), "`battery.cell.capacity_ah` = 1e-9 is out of range; allowed: [0.01, 5000]");
        let t: toml::Value = toml::from_str("[[auxiliary]]\npower_w = 1e9\n").unwrap();
        assert_eq!(check_vehicle_tree(&t).unwrap_err().field(), "auxiliary[0].power_w");
    }

    #[test]
    fn every_rule_is_an_interval() {
        for p in VEHICLE {
            assert!(p.min < p.max && p.min.is_finite() && p.max.is_finite(), "{}", p.key);
        }
    }

    /// Every number of every preset and example vehicle file has a rule (a new key gets a range
    /// with it) and lies in it.
    #[test]
    fn every_number_of_every_shipped_vehicle_has_a_rule_and_keeps_it() {
        let examples = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/vehicles");
        let mut files: Vec<(String, String)> =
            crate::presets::VEHICLES.iter().map(|p| (p.name.to_owned(), p.toml.to_owned())).collect();
        for e in std::fs::read_dir(&examples).unwrap() {
            let path = e.unwrap().path();
            if path.extension().is_some_and(|x| x == "toml") {
                files.push((path.display().to_string(), std::fs::read_to_string(&path).unwrap()));
            }
        }
        assert!(files.len() >= 7);
        let mut missing = Vec::new();
        for (name, text) in &files {
            let tree: toml::Value = toml::from_str(text).unwrap();
            walk_numbers(&tree, &mut String::new(), &mut |path, _| {
                if rule_for(path).is_none() {
                    missing.push(format!("{name}: {path}"));
                }
            });
            check_vehicle_tree(&tree).unwrap_or_else(|e| panic!("{name}: {e}"));
        }
        assert!(missing.is_empty(), "keys without a plausible range: {missing:#?}");
    }

    /// docs/vehicle-file.md holds the table this module generates.
    #[test]
    fn the_docs_hold_the_table() {
        let doc = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/vehicle-file.md");
        let doc = std::fs::read_to_string(doc).unwrap();
        assert!(
            doc.contains(&markdown_table()),
            "docs/vehicle-file.md's plausible-range table differs from params::plausible::VEHICLE; \
             paste markdown_table()'s output:\n{}",
            markdown_table()
        );
    }
}
