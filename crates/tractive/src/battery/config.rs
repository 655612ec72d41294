//! The `[battery]` and `[battery.cell]` tables of the vehicle file (`docs/vehicle-file.md`), as
//! written, and the checks that tie the cell keys to the chosen model.
//!
//! serde parses the tables with `deny_unknown_fields`, so a misspelt key is a parse error that
//! names the key and its line. The five cell models share one `[battery.cell]` table type whose
//! model-specific keys are optional; [`BatteryConfig::check_model_keys`] then requires the keys of
//! the chosen model and rejects those that belong only to other models, naming the dotted key and
//! the models it belongs to (`battery.cell.e0_v`, "shepherd"). Ranges are checked when the config
//! becomes a [`super::Pack`] or a [`super::dynamic::DynamicPack`].
//!
//! | key | rint | shepherd | thevenin_1rc | thevenin_2rc | supercapacitor |
//! |---|---|---|---|---|---|
//! | `capacity_ah` | required | required (Q) | required | required | rejected (C·V_rated/3600) |
//! | `resistance_ohm` | required | optional, default 0 | required (R0) | required (R0) | required (ESR) |
//! | `ocv` (`soc`, `voltage_v`) | required | rejected | required | required | rejected |
//! | `e0_v`, `polarization_ohm` | rejected | required | rejected | rejected | rejected |
//! | `rc1_resistance_ohm`, `rc1_capacitance_f` | rejected | rejected | required | required | rejected |
//! | `rc2_resistance_ohm`, `rc2_capacitance_f` | rejected | rejected | rejected | required | rejected |
//! | `capacitance_f`, `rated_voltage_v` | rejected | rejected | rejected | rejected | required |
//! | `leakage_resistance_ohm` | rejected | rejected | rejected | rejected | optional (∞) |
//! | `peukert_exponent`, `peukert_reference_current_a` | optional | optional | optional | optional | rejected |
//!
//! `round_trip_efficiency` (quasi-static only, `round_trip.rs`) requires `capacity_ah`,
//! `nominal_voltage_v` and one of `round_trip_efficiency` (a constant) and
//! `round_trip_efficiency_table` (over SOC), and rejects every other cell key; those three keys
//! belong to it alone.

use serde::{Deserialize, Serialize};

use crate::params::ParamError;

/// `[battery]`: the pack, its limits and (in `cell`) one cell.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BatteryConfig {
    /// Which cell model `[battery.cell]` describes.
    pub model: BatteryModel,
    /// Cells (or modules) in series in one string, ≥ 1.
    pub cells_in_series: u32,
    /// Identical strings in parallel, ≥ 1.
    pub strings_in_parallel: u32,
    /// State of charge at the start of a run, in `[soc_min, soc_max]`; `None` means `soc_max`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub soc_initial: Option<f64>,
    /// The usable floor, in `[0, 1)`: a range estimate stops here.
    pub soc_min: f64,
    /// The usable ceiling, in `(soc_min, 1]`.
    pub soc_max: f64,
    /// Pack terminal current limit on discharge, A, > 0.
    pub max_discharge_current_a: f64,
    /// Pack terminal current limit on charge (magnitude), A, > 0.
    pub max_charge_current_a: f64,
    /// Pack terminal voltage floor under load, V, > 0; `None`: no floor.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min_voltage_v: Option<f64>,
    /// `[battery.charge_taper]`: a charge-power limit that falls to zero at `soc_max`; `None`:
    /// the charge current limit alone.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub charge_taper: Option<super::limits::ChargeTaperConfig>,
    /// `[battery.cell]`: one cell (or module).
    pub cell: CellConfig,
}

/// The cell model named by `battery.model`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BatteryModel {
    /// Open-circuit voltage from a table plus a series resistance (003 eq. 7).
    Rint,
    /// Shepherd / SimPowerSystems lead-acid discharge curve (000 eq. 19–20).
    Shepherd,
    /// Rint plus one RC branch (`dynamic/thevenin.rs`); quasi-static: Rint with `R0 + R1`.
    #[serde(rename = "thevenin_1rc")]
    Thevenin1Rc,
    /// Rint plus two RC branches (`dynamic/thevenin.rs`); quasi-static: Rint with `R0 + R1 + R2`.
    #[serde(rename = "thevenin_2rc")]
    Thevenin2Rc,
    /// Capacitance with ESR and optional leakage (`dynamic/supercap.rs`); quasi-static: Rint with
    /// `OCV = SOC·V_rated` and `R = ESR`.
    Supercapacitor,
    /// FASTSim's energy store: constant round-trip efficiency, `√η` each way (`round_trip.rs`);
    /// quasi-static mode only.
    RoundTripEfficiency,
}

impl BatteryModel {
    /// Every model, in the order of the columns of the key table (module documentation).
    pub const ALL: [BatteryModel; 6] = [
        Self::Rint,
        Self::Shepherd,
        Self::Thevenin1Rc,
        Self::Thevenin2Rc,
        Self::Supercapacitor,
        Self::RoundTripEfficiency,
    ];

    /// The name as written in the file.
    pub fn name(self) -> &'static str {
        match self {
            Self::Rint => "rint",
            Self::Shepherd => "shepherd",
            Self::Thevenin1Rc => "thevenin_1rc",
            Self::Thevenin2Rc => "thevenin_2rc",
            Self::Supercapacitor => "supercapacitor",
            Self::RoundTripEfficiency => "round_trip_efficiency",
        }
    }

    /// Whether the model has states beyond the SOC and needs a dynamic store in the dynamic mode
    /// (`thevenin_1rc`, `thevenin_2rc`, `supercapacitor`).
    pub fn is_dynamic(self) -> bool {
        matches!(self, Self::Thevenin1Rc | Self::Thevenin2Rc | Self::Supercapacitor)
    }
}

/// `[battery.cell]`: the keys of every model; which are required depends on `battery.model`
/// (the table in the module documentation).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CellConfig {
    /// Rated capacity, Ah, > 0 (Shepherd: Q): required by every model but the supercapacitor,
    /// whose capacity is `capacitance_f·rated_voltage_v/3600`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub capacity_ah: Option<f64>,
    /// Series resistance, Ω, ≥ 0 (Thevenin: R0; supercapacitor: ESR): required, except for
    /// shepherd (optional, default 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub resistance_ohm: Option<f64>,
    /// Shepherd only: constant voltage E₀, V, > 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub e0_v: Option<f64>,
    /// Shepherd only: polarisation constant K, Ω (V/A; per Ah of extracted charge it is V/Ah), ≥ 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub polarization_ohm: Option<f64>,
    /// Thevenin only: R1 of the first RC branch, Ω, > 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rc1_resistance_ohm: Option<f64>,
    /// Thevenin only: C1 of the first RC branch, F, > 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rc1_capacitance_f: Option<f64>,
    /// `thevenin_2rc` only: R2 of the second RC branch, Ω, > 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rc2_resistance_ohm: Option<f64>,
    /// `thevenin_2rc` only: C2 of the second RC branch, F, > 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rc2_capacitance_f: Option<f64>,
    /// Supercapacitor only: capacitance C, F, > 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub capacitance_f: Option<f64>,
    /// Supercapacitor only: the voltage at SOC 1, V, > 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rated_voltage_v: Option<f64>,
    /// Supercapacitor only, optional: self-discharge resistance across C, Ω, > 0 (`None`: no
    /// leakage).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub leakage_resistance_ohm: Option<f64>,
    /// Peukert exponent k ≥ 1; `None` or 1: no rate effect. Not for the supercapacitor.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub peukert_exponent: Option<f64>,
    /// Cell current at which the rated capacity holds (e.g. C/20), A, > 0; required when k > 1.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub peukert_reference_current_a: Option<f64>,
    /// Rint and Thevenin: `[battery.cell.ocv]`, the open-circuit voltage curve.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ocv: Option<OcvConfig>,
    /// `round_trip_efficiency` only: the internal voltage `V_n`, V, > 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub nominal_voltage_v: Option<f64>,
    /// `round_trip_efficiency` only: `η_rt` in (0, 1] (or the table below, not both).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub round_trip_efficiency: Option<f64>,
    /// `round_trip_efficiency` only: `[battery.cell.round_trip_efficiency_table]`, `η_rt` over SOC
    /// (FASTSim 3's tabulated form, here over SOC alone), instead of the constant.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub round_trip_efficiency_table: Option<RoundTripTableConfig>,
}

/// `[battery.cell.round_trip_efficiency_table]`: the round-trip efficiency against SOC, linear in
/// between, clamped outside.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RoundTripTableConfig {
    /// SOC breakpoints, strictly increasing, within `[0, 1]`.
    pub soc: Vec<f64>,
    /// `η_rt` at each breakpoint, in (0, 1].
    pub efficiency: Vec<f64>,
}

/// `[battery.cell.ocv]`: open-circuit voltage of one cell against SOC, linear in between,
/// clamped outside.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OcvConfig {
    /// SOC breakpoints, strictly increasing, within `[0, 1]`.
    pub soc: Vec<f64>,
    /// Cell open-circuit voltage at each breakpoint, V, > 0.
    pub voltage_v: Vec<f64>,
}

const CELL: &str = "battery.cell";

/// How a model uses a `[battery.cell]` key.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Use {
    /// The model needs it.
    Required,
    /// The model reads it if present.
    Optional,
    /// Not a key of this model: rejected.
    Foreign,
}

/// Every `[battery.cell]` key, whether `c` has it, and its use by each model (in the order of
/// [`BatteryModel::ALL`]). Checked in this order: the first foreign key, then the first missing one.
fn cell_keys(c: &CellConfig) -> [(&'static str, bool, [Use; 6]); 17] {
    use Use::{Foreign as F, Optional as O, Required as R};
    [
        ("capacity_ah", c.capacity_ah.is_some(), [R, R, R, R, F, R]),
        ("resistance_ohm", c.resistance_ohm.is_some(), [R, O, R, R, R, F]),
        ("ocv", c.ocv.is_some(), [R, F, R, R, F, F]),
        ("e0_v", c.e0_v.is_some(), [F, R, F, F, F, F]),
        ("polarization_ohm", c.polarization_ohm.is_some(), [F, R, F, F, F, F]),
        ("rc1_resistance_ohm", c.rc1_resistance_ohm.is_some(), [F, F, R, R, F, F]),
        ("rc1_capacitance_f", c.rc1_capacitance_f.is_some(), [F, F, R, R, F, F]),
        ("rc2_resistance_ohm", c.rc2_resistance_ohm.is_some(), [F, F, F, R, F, F]),
        ("rc2_capacitance_f", c.rc2_capacitance_f.is_some(), [F, F, F, R, F, F]),
        ("capacitance_f", c.capacitance_f.is_some(), [F, F, F, F, R, F]),
        ("rated_voltage_v", c.rated_voltage_v.is_some(), [F, F, F, F, R, F]),
        ("leakage_resistance_ohm", c.leakage_resistance_ohm.is_some(), [F, F, F, F, O, F]),
        ("peukert_exponent", c.peukert_exponent.is_some(), [O, O, O, O, F, F]),
        ("peukert_reference_current_a", c.peukert_reference_current_a.is_some(), [O, O, O, O, F, F]),
        ("nominal_voltage_v", c.nominal_voltage_v.is_some(), [F, F, F, F, F, R]),
        // One of the two (checked by `round_trip.rs`).
        ("round_trip_efficiency", c.round_trip_efficiency.is_some(), [F, F, F, F, F, O]),
        ("round_trip_efficiency_table", c.round_trip_efficiency_table.is_some(), [F, F, F, F, F, O]),
    ]
}

/// `model "a"`, `models "a" and "b"`, `models "a", "b" and "c"`.
fn quoted_names(models: &[BatteryModel]) -> String {
    let q: Vec<String> = models.iter().map(|m| format!("\"{}\"", m.name())).collect();
    match q.split_last() {
        Some((last, rest)) if !rest.is_empty() => format!("models {} and {last}", rest.join(", ")),
        _ => format!("model {}", q.concat()),
    }
}

/// The error for a required key that is missing: `battery.cell.<key> is required for battery
/// model "<model>"`.
pub(crate) fn missing_key(key: &str, model: BatteryModel) -> ParamError {
    ParamError::invalid(
        format!("{CELL}.{key}"),
        format!("is required for battery model \"{}\"", model.name()),
    )
}

/// The value of a required key, or [`missing_key`].
pub(crate) fn required(key: &str, value: Option<f64>, model: BatteryModel) -> Result<f64, ParamError> {
    value.ok_or_else(|| missing_key(key, model))
}

impl BatteryConfig {
    /// Requires the `[battery.cell]` keys of the chosen model and rejects the keys of the other
    /// models. Errors name the dotted key, e.g. `battery.cell.e0_v`, and for a foreign key the
    /// models it belongs to.
    pub fn check_model_keys(&self) -> Result<(), ParamError> {
        let model = self.model;
        let col = model as usize; // the column of `cell_keys`, as BatteryModel::ALL is in declaration order
        let keys = cell_keys(&self.cell);
        if let Some((key, _, uses)) =
            keys.iter().find(|(_, present, uses)| *present && uses[col] == Use::Foreign)
        {
            let owners: Vec<BatteryModel> = BatteryModel::ALL
                .iter()
                .zip(uses)
                .filter(|(_, u)| **u != Use::Foreign)
                .map(|(m, _)| *m)
                .collect();
            let hint = if model == BatteryModel::Supercapacitor && *key == "capacity_ah" {
                " (a supercapacitor's capacity is capacitance_f·rated_voltage_v/3600 Ah)"
            } else {
                ""
            };
            return Err(ParamError::invalid(
                format!("{CELL}.{key}"),
                format!(
                    "is a key of battery {}, but battery.model = \"{}\"; remove it or change the model{hint}",
                    quoted_names(&owners),
                    model.name()
                ),
            ));
        }
        if let Some((key, _, _)) =
            keys.iter().find(|(_, present, uses)| !*present && uses[col] == Use::Required)
        {
            return Err(missing_key(key, model));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cell() -> CellConfig {
        CellConfig {
            capacity_ah: Some(44.0),
            resistance_ohm: Some(0.01),
            e0_v: None,
            polarization_ohm: None,
            rc1_resistance_ohm: None,
            rc1_capacitance_f: None,
            rc2_resistance_ohm: None,
            rc2_capacitance_f: None,
            capacitance_f: None,
            rated_voltage_v: None,
            leakage_resistance_ohm: None,
            nominal_voltage_v: None,
            round_trip_efficiency: None,
            round_trip_efficiency_table: None,
            peukert_exponent: None,
            peukert_reference_current_a: None,
            ocv: Some(OcvConfig { soc: vec![0.0, 1.0], voltage_v: vec![11.6, 12.7] }),
        }
    }

    fn config(model: BatteryModel, cell: CellConfig) -> BatteryConfig {
        BatteryConfig {
            model,
            cells_in_series: 3,
            strings_in_parallel: 1,
            soc_initial: None,
            soc_min: 0.2,
            soc_max: 1.0,
            max_discharge_current_a: 300.0,
            max_charge_current_a: 100.0,
            min_voltage_v: None,
            charge_taper: None,
            cell,
        }
    }

    #[test]
    fn model_keys_are_required_and_foreign_keys_rejected() {
        assert!(config(BatteryModel::Rint, cell()).check_model_keys().is_ok());
        let e = config(BatteryModel::Shepherd, cell()).check_model_keys().unwrap_err();
        assert_eq!(e.field(), "battery.cell.ocv");
        assert_eq!(
            e.to_string(),
            "`battery.cell.ocv`: is a key of battery models \"rint\", \"thevenin_1rc\" and \"thevenin_2rc\", \
             but battery.model = \"shepherd\"; remove it or change the model"
        );
        let mut c = cell();
        c.ocv = None;
        c.e0_v = Some(12.0);
        let e = config(BatteryModel::Rint, c.clone()).check_model_keys().unwrap_err();
        assert_eq!(e.field(), "battery.cell.e0_v");
        assert!(e.to_string().contains("battery model \"shepherd\", but"), "{e}");
        let e = config(BatteryModel::Shepherd, c.clone()).check_model_keys().unwrap_err();
        assert_eq!(e.field(), "battery.cell.polarization_ohm");
        assert_eq!(
            e.to_string(),
            "`battery.cell.polarization_ohm`: is required for battery model \"shepherd\""
        );
        c.polarization_ohm = Some(0.04);
        c.resistance_ohm = None;
        assert!(config(BatteryModel::Shepherd, c).check_model_keys().is_ok());
    }

    #[test]
    fn the_dynamic_models_have_their_own_keys() {
        let mut c = cell();
        c.rc1_resistance_ohm = Some(0.002);
        c.rc1_capacitance_f = Some(5000.0);
        assert!(config(BatteryModel::Thevenin1Rc, c.clone()).check_model_keys().is_ok());
        let e = config(BatteryModel::Thevenin2Rc, c.clone()).check_model_keys().unwrap_err();
        assert_eq!(
            e.to_string(),
            "`battery.cell.rc2_resistance_ohm`: is required for battery model \"thevenin_2rc\""
        );
        let e = config(BatteryModel::Rint, c.clone()).check_model_keys().unwrap_err();
        assert_eq!(e.field(), "battery.cell.rc1_resistance_ohm");
        assert!(e.to_string().contains("battery models \"thevenin_1rc\" and \"thevenin_2rc\", but"), "{e}");
        c.rc2_resistance_ohm = Some(0.003);
        c.rc2_capacitance_f = Some(60_000.0);
        assert!(config(BatteryModel::Thevenin2Rc, c.clone()).check_model_keys().is_ok());
        let e = config(BatteryModel::Thevenin1Rc, c).check_model_keys().unwrap_err();
        assert_eq!(e.field(), "battery.cell.rc2_resistance_ohm");
        assert!(
            e.to_string().contains("battery model \"thevenin_2rc\", but battery.model = \"thevenin_1rc\"")
        );

        let mut s = cell();
        s.ocv = None;
        s.capacitance_f = Some(165.0);
        s.rated_voltage_v = Some(48.0);
        let e = config(BatteryModel::Supercapacitor, s.clone()).check_model_keys().unwrap_err();
        assert_eq!(e.field(), "battery.cell.capacity_ah");
        assert!(e.to_string().contains("capacitance_f·rated_voltage_v/3600"), "{e}");
        s.capacity_ah = None;
        assert!(config(BatteryModel::Supercapacitor, s.clone()).check_model_keys().is_ok());
        s.leakage_resistance_ohm = Some(1e5);
        assert!(config(BatteryModel::Supercapacitor, s.clone()).check_model_keys().is_ok());
        let e = config(BatteryModel::Rint, s.clone()).check_model_keys().unwrap_err();
        assert_eq!(e.field(), "battery.cell.capacitance_f");
        assert!(e.to_string().contains("battery model \"supercapacitor\", but battery.model = \"rint\""));
        s.peukert_exponent = Some(1.1);
        let e = config(BatteryModel::Supercapacitor, s).check_model_keys().unwrap_err();
        assert_eq!(e.field(), "battery.cell.peukert_exponent");
        // capacity_ah is required by every other model.
        let mut r = cell();
        r.capacity_ah = None;
        let e = config(BatteryModel::Rint, r).check_model_keys().unwrap_err();
        assert_eq!(e.to_string(), "`battery.cell.capacity_ah`: is required for battery model \"rint\"");
    }

    #[test]
    fn model_names_match_serde_and_the_key_table_columns() {
        for (col, m) in BatteryModel::ALL.into_iter().enumerate() {
            assert_eq!(serde_json::to_string(&m).unwrap(), format!("\"{}\"", m.name()));
            assert_eq!(m as usize, col);
            assert_eq!(m.is_dynamic(), (2..5).contains(&col));
        }
    }
}
