//! A parameter's unit from its key's suffix (`mass_kg` → kg), as the file format names units
//! (`docs/vehicle-file.md`, `docs/timeseries.md`). A key with no known suffix has no unit.

/// Suffixes and their units, longest first where one ends another.
const SUFFIXES: &[(&str, &str)] = &[
    ("_nm_s_per_rad", "N*m*s/rad"),
    ("_v_s_per_rad", "V*s/rad"),
    ("_kg_m3", "kg/m^3"),
    ("_kgm2", "kg*m^2"),
    ("_mps2", "m/s^2"),
    ("_radps", "rad/s"),
    ("_kmh", "km/h"),
    ("_mps", "m/s"),
    ("_rpm", "rpm"),
    ("_ohm", "Ohm"),
    ("_kwh", "kW*h"),
    ("_ah", "A*h"),
    ("_kw", "kW"),
    ("_nm", "N*m"),
    ("_hz", "Hz"),
    ("_m2", "m^2"),
    ("_rad", "rad"),
    ("_kg", "kg"),
    ("_deg", "deg"),
    ("_pct", "%"),
    ("_m", "m"),
    ("_s", "s"),
    ("_v", "V"),
    ("_a", "A"),
    ("_h", "H"),
    ("_w", "W"),
    ("_n", "N"),
    ("_j", "J"),
    ("_f", "F"),
    ("_k", "K"),
    ("_c", "degC"),
];

/// The unit a key's suffix names, if any (`battery.cell.capacity_ah` → `A*h`).
pub fn of_key(key: &str) -> Option<&'static str> {
    let last = key.rsplit('.').next().unwrap_or(key);
    SUFFIXES.iter().find(|(s, _)| last.ends_with(s)).map(|(_, u)| *u)
}

#[cfg(test)]
mod tests {
    use super::of_key;

    #[test]
    fn suffixes_name_units() {
        assert_eq!(of_key("body.curb_mass_kg"), Some("kg"));
        assert_eq!(of_key("motor.rotor_inertia_kgm2"), Some("kg*m^2"));
        assert_eq!(of_key("motor.friction.viscous_nm_s_per_rad"), Some("N*m*s/rad"));
        assert_eq!(of_key("environment.air_density_kg_m3"), Some("kg/m^3"));
        assert_eq!(of_key("battery.cells_in_series"), None);
    }
}
