//! The summary's figures as a sweep table's columns: every `summary.json` key
//! (`docs/summary.md`), `losses_kwh` flattened to `losses_kwh.battery`, …, in the order of the
//! JSON. A test holds this list equal to the keys a real summary serialises to in both modes, so
//! a new summary figure cannot be left out of the sweep table.

use crate::sim::Summary;

/// One cell of a summary column.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Cell<'a> {
    /// A number (`None`: the summary's `null`).
    Number(Option<f64>),
    /// A count.
    Count(Option<u64>),
    /// A name (`mode`, `vehicle`, `cycle`, `range_stop`).
    Text(Option<&'a str>),
}

/// The type of a column's cells.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// `Float64`.
    Number,
    /// `UInt64`.
    Count,
    /// UTF-8 text.
    Text,
}

/// A summary figure as a column.
#[derive(Debug, Clone, Copy)]
pub struct Column {
    /// The column name: the `summary.json` key (`losses_kwh.motor` for the nested ones).
    pub name: &'static str,
    /// The cell type.
    pub kind: Kind,
    /// The cell of a summary.
    pub get: fn(&Summary) -> Cell<'_>,
}

const fn num(name: &'static str, get: fn(&Summary) -> Cell<'_>) -> Column {
    Column { name, kind: Kind::Number, get }
}

fn loss<'a>(s: &'a Summary, k: &str) -> Cell<'a> {
    Cell::Number(s.losses_kwh.get(k).copied())
}

/// Every summary figure, in `summary.json` order.
pub const SUMMARY_COLUMNS: &[Column] = &[
    Column { name: "mode", kind: Kind::Text, get: |s| Cell::Text(Some(s.mode)) },
    Column { name: "vehicle", kind: Kind::Text, get: |s| Cell::Text(Some(&s.vehicle)) },
    Column { name: "cycle", kind: Kind::Text, get: |s| Cell::Text(Some(&s.cycle)) },
    num("distance_km", |s| Cell::Number(Some(s.distance_km))),
    num("cycle_distance_km", |s| Cell::Number(Some(s.cycle_distance_km))),
    num("duration_s", |s| Cell::Number(Some(s.duration_s))),
    num("battery_discharge_kwh", |s| Cell::Number(Some(s.battery_discharge_kwh))),
    num("battery_regen_kwh", |s| Cell::Number(Some(s.battery_regen_kwh))),
    num("battery_net_kwh", |s| Cell::Number(Some(s.battery_net_kwh))),
    num("battery_net_wh_per_km", |s| Cell::Number(Some(s.battery_net_wh_per_km))),
    num("battery_discharge_wh_per_km", |s| Cell::Number(Some(s.battery_discharge_wh_per_km))),
    num("wheel_positive_kwh", |s| Cell::Number(Some(s.wheel_positive_kwh))),
    num("wheel_braking_kwh", |s| Cell::Number(Some(s.wheel_braking_kwh))),
    num("regen_recovery_fraction", |s| Cell::Number(Some(s.regen_recovery_fraction))),
    num("losses_kwh.aerodynamic", |s| loss(s, "aerodynamic")),
    num("losses_kwh.auxiliary", |s| loss(s, "auxiliary")),
    num("losses_kwh.battery", |s| loss(s, "battery")),
    num("losses_kwh.converter", |s| loss(s, "converter")),
    num("losses_kwh.driveline", |s| loss(s, "driveline")),
    num("losses_kwh.friction_brakes", |s| loss(s, "friction_brakes")),
    num("losses_kwh.motor", |s| loss(s, "motor")),
    num("losses_kwh.rolling_resistance", |s| loss(s, "rolling_resistance")),
    num("kinetic_delta_kwh", |s| Cell::Number(Some(s.kinetic_delta_kwh))),
    num("potential_delta_kwh", |s| Cell::Number(Some(s.potential_delta_kwh))),
    num("stored_delta_kwh", |s| Cell::Number(Some(s.stored_delta_kwh))),
    num("soc_initial", |s| Cell::Number(Some(s.soc_initial))),
    num("soc_final", |s| Cell::Number(Some(s.soc_final))),
    num("range_km", |s| Cell::Number(s.range_km)),
    Column { name: "range_laps", kind: Kind::Count, get: |s| Cell::Count(s.range_laps.map(|n| n as u64)) },
    Column { name: "range_stop", kind: Kind::Text, get: |s| Cell::Text(s.range_stop) },
    num("range_extrapolated_km", |s| Cell::Number(s.range_extrapolated_km)),
    num("soc_min_reached_s", |s| Cell::Number(s.soc_min_reached_s)),
    num("battery_empty_at_s", |s| Cell::Number(s.battery_empty_at_s)),
    num("trace_miss_s", |s| Cell::Number(Some(s.trace_miss_s))),
    num("trace_miss_max_mps", |s| Cell::Number(Some(s.trace_miss_max_mps))),
    num("battery_limited_s", |s| Cell::Number(Some(s.battery_limited_s))),
    num("motor_limited_s", |s| Cell::Number(Some(s.motor_limited_s))),
    num("peak_discharge_current_a", |s| Cell::Number(Some(s.peak_discharge_current_a))),
    num("peak_charge_current_a", |s| Cell::Number(Some(s.peak_charge_current_a))),
    num("peak_discharge_power_kw", |s| Cell::Number(Some(s.peak_discharge_power_kw))),
    num("peak_charge_power_kw", |s| Cell::Number(Some(s.peak_charge_power_kw))),
    num("peak_motor_power_kw", |s| Cell::Number(Some(s.peak_motor_power_kw))),
    num("peak_motor_torque_nm", |s| Cell::Number(Some(s.peak_motor_torque_nm))),
    num("min_battery_voltage_v", |s| Cell::Number(Some(s.min_battery_voltage_v))),
    num("audit_residual_kwh", |s| Cell::Number(Some(s.audit_residual_kwh))),
    num("audit_residual_fraction", |s| Cell::Number(Some(s.audit_residual_fraction))),
    num("speed_rms_error_mps", |s| Cell::Number(s.speed_rms_error_mps)),
    num("pedal_reversals_per_min", |s| Cell::Number(s.pedal_reversals_per_min)),
];

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cycle::DriveCycle;
    use crate::sim::RunOptions;
    use crate::vehicle::Vehicle;

    /// The flattened keys of a serialised summary, `losses_kwh.*` nested.
    fn flat_keys(s: &Summary) -> Vec<String> {
        let serde_json::Value::Object(m) = serde_json::to_value(s).unwrap() else { panic!() };
        let mut out = Vec::new();
        for (k, v) in m {
            match v {
                serde_json::Value::Object(inner) => out.extend(inner.keys().map(|i| format!("{k}.{i}"))),
                _ => out.push(k),
            }
        }
        out
    }

    #[test]
    fn the_columns_are_every_summary_key_and_their_values() {
        let v = Vehicle::load("muev").unwrap();
        let c = DriveCycle::load("euv-route").unwrap();
        let q = crate::sim::run_quasi_static(&v, &c, &RunOptions { range: true, ..RunOptions::default() })
            .unwrap()
            .summary;
        let d = crate::sim::run_dynamic(&v, &c, &RunOptions::default()).unwrap().summary;
        let names: Vec<&str> = SUMMARY_COLUMNS.iter().map(|c| c.name).collect();
        let mut want = flat_keys(&d);
        want.sort();
        let mut have = names.clone();
        have.sort();
        assert_eq!(have, want, "a summary key without a sweep column, or the other way round");
        // Each cell is the summary's own value, by key.
        for s in [&q, &d] {
            let json = serde_json::to_value(s).unwrap();
            for col in SUMMARY_COLUMNS {
                let expected = match col.name.split_once('.') {
                    Some((a, b)) => &json[a][b],
                    None => json.get(col.name).unwrap_or(&serde_json::Value::Null),
                };
                let got = match (col.get)(s) {
                    Cell::Number(x) => serde_json::json!(x),
                    Cell::Count(x) => serde_json::json!(x),
                    Cell::Text(x) => serde_json::json!(x),
                };
                assert_eq!(&got, expected, "{}", col.name);
            }
        }
    }
}
