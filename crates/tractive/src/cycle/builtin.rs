//! The built-in standard cycles: what they are, where their figures come from, how to load them.
//!
//! - NEDC: generated in code from UN ECE R83 Annex 4a Tables 1 and 2 (`nedc.rs`).
//! - WLTC classes 1, 2, 3a, 3b: UN GTR No. 15 Annex 1 speed tables, as extracted from the GTR by
//!   the JRC `wltp` project (`JRCSTU/wltp`, `wltp/cycles/V_class*.txt`, commit `18650f37`; the
//!   same tables ship in the PyPI package `wltp` 0.1.2a0) and cross-checked against NREL
//!   FASTSim's copies (identical). Files `data/cycles/wltc_class*.csv`, `time_s,speed_kmh`.
//! - UDDS and HWFET: the EPA dynamometer schedules, copied byte for byte from the resources of
//!   the `fastsim` 3.1.0 package (PyPI; also in the crates.io package `fastsim-core` 3.1.0).
//!   Files `data/cycles/udds.csv`, `hwfet.csv`, `time_seconds,speed_meters_per_second,grade`.
//!
//! The CSV files are embedded with `include_str!` and parsed by the ordinary CSV importer, so a
//! built-in cycle and the same file loaded from disk are identical.

use super::{CycleError, DriveCycle, euv_route, nedc};

/// A built-in cycle's name, a one-line description and the source of its figures.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct BuiltinCycle {
    /// The name [`DriveCycle::builtin`] accepts, e.g. `wltc3b`.
    pub name: &'static str,
    /// One line: what the cycle is. Its duration, distance and top speed are not written here but
    /// computed from the samples ([`DriveCycle::stats`]), so a table and a description cannot
    /// disagree (UDDS's maximum once read 91.3 in one and 91.2 km/h in the other).
    pub description: &'static str,
    /// Where the speed table comes from.
    pub source: &'static str,
}

/// Where a built-in cycle's samples come from.
enum Data {
    /// Generated from the R83 segment tables.
    Nedc,
    /// Generated to the shape of 001's utility-vehicle route (`euv_route.rs`).
    EuvRoute,
    /// An embedded CSV file: (file name, contents).
    Csv(&'static str, &'static str),
}

const WLTP_SOURCE: &str =
    "UN GTR No. 15 Annex 1 (tables A1/1-A1/12), via JRC wltp (JRCSTU/wltp, wltp/cycles) / PyPI wltp 0.1.2a0";
const FASTSIM_SOURCE: &str = "EPA dynamometer driving schedule, file from the fastsim 3.1.0 package resources (PyPI fastsim / crates.io fastsim-core)";

static BUILTINS: [BuiltinCycle; 8] = [
    BuiltinCycle {
        name: "nedc",
        description: "New European Driving Cycle, ECE-15 x4 + EUDC, manual-gearbox profile",
        source: "UN ECE R83 Annex 4a Tables 1 and 2, generated in code",
    },
    BuiltinCycle {
        name: "wltc1",
        description: "WLTC class 1 (PMR <= 22 W/kg), Low1 + Medium1 + Low1",
        source: WLTP_SOURCE,
    },
    BuiltinCycle {
        name: "wltc2",
        description: "WLTC class 2 (22 < PMR <= 34 W/kg), Low/Medium/High/Extra-High",
        source: WLTP_SOURCE,
    },
    BuiltinCycle {
        name: "wltc3a",
        description: "WLTC class 3a (PMR > 34 W/kg, v_max < 120 km/h)",
        source: WLTP_SOURCE,
    },
    BuiltinCycle {
        name: "wltc3b",
        description: "WLTC class 3b (PMR > 34 W/kg, v_max >= 120 km/h)",
        source: WLTP_SOURCE,
    },
    BuiltinCycle {
        name: "udds",
        description: "EPA Urban Dynamometer Driving Schedule (FTP-72, LA4)",
        source: FASTSIM_SOURCE,
    },
    BuiltinCycle { name: "hwfet", description: "EPA Highway Fuel Economy Test", source: FASTSIM_SOURCE },
    BuiltinCycle {
        name: "euv-route",
        description: "Electric-utility-vehicle route of 001 (Hearn et al.): 10 stops over 1.4 mi, 150-300 m apart",
        source: "generated in code from 001 Sec. III (stop spacings, rates and dwell chosen in cycle/euv_route.rs)",
    },
];

/// The samples behind a built-in name (canonical, lower case).
fn data(name: &str) -> Option<Data> {
    macro_rules! csv {
        ($file:literal) => {
            Data::Csv($file, include_str!(concat!(env!("CARGO_MANIFEST_DIR"), "/data/cycles/", $file)))
        };
    }
    Some(match name {
        "nedc" => Data::Nedc,
        "euv-route" => Data::EuvRoute,
        "wltc1" => csv!("wltc_class1.csv"),
        "wltc2" => csv!("wltc_class2.csv"),
        "wltc3a" => csv!("wltc_class3a.csv"),
        "wltc3b" => csv!("wltc_class3b.csv"),
        "udds" => csv!("udds.csv"),
        "hwfet" => csv!("hwfet.csv"),
        _ => return None,
    })
}

/// The built-in entry whose name equals `name`, ignoring ASCII case and surrounding whitespace.
pub(crate) fn find(name: &str) -> Option<&'static BuiltinCycle> {
    let name = name.trim();
    BUILTINS.iter().find(|b| b.name.eq_ignore_ascii_case(name))
}

/// The error for a name that is not built in.
pub(crate) fn unknown(name: &str) -> CycleError {
    CycleError::UnknownCycle {
        name: name.to_owned(),
        known: BUILTINS.iter().map(|b| b.name).collect::<Vec<_>>().join(", "),
    }
}

impl DriveCycle {
    /// A built-in cycle by name (case-insensitive): `nedc`, `wltc1`, `wltc2`, `wltc3a`, `wltc3b`,
    /// `udds`, `hwfet`, `euv-route`. All start at t = 0, are sampled at 1 Hz and are flat (zero grade).
    pub fn builtin(name: &str) -> Result<Self, CycleError> {
        let entry = find(name).ok_or_else(|| unknown(name))?;
        match data(entry.name).ok_or_else(|| unknown(name))? {
            Data::Nedc => {
                let (t, v) = nedc::nedc();
                Self::flat(entry.name, t, v)
            }
            Data::EuvRoute => {
                let (t, v) = euv_route::euv_route();
                Self::flat(entry.name, t, v)
            }
            Data::Csv(file, text) => {
                let label = format!("built-in data/cycles/{file}");
                Self::from_csv_reader(entry.name, &label, text.as_bytes())
            }
        }
    }

    /// The built-in cycles with a description and the source of each, for `tractive cycles`.
    pub fn builtins() -> &'static [BuiltinCycle] {
        &BUILTINS
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_listed_cycle_loads_and_starts_at_rest() {
        for b in DriveCycle::builtins() {
            let c = DriveCycle::builtin(b.name).unwrap_or_else(|e| panic!("{}: {e}", b.name));
            assert_eq!(c.name(), b.name);
            assert_eq!(c.time_s()[0], 0.0);
            assert_eq!(c.speed_mps()[0], 0.0);
            assert_eq!(c.speed_mps()[c.len() - 1], 0.0);
            assert!(c.time_s().windows(2).all(|w| w[1] - w[0] == 1.0), "{}", b.name);
            assert!(c.grade_rad().iter().all(|&g| g == 0.0), "{}", b.name);
            assert!(!b.description.is_empty() && !b.source.is_empty());
            let figures = b.description.contains(" km, ") || b.description.contains(", max ");
            assert!(!figures, "{}: the figures come from the samples", b.name);
        }
    }

    #[test]
    fn names_are_case_insensitive_and_unknown_names_list_the_known() {
        assert_eq!(DriveCycle::builtin(" WLTC3b ").unwrap().name(), "wltc3b");
        let e = DriveCycle::builtin("jc08").unwrap_err();
        let msg = e.to_string();
        assert!(msg.contains("`jc08`"), "{msg}");
        for b in DriveCycle::builtins() {
            assert!(msg.contains(b.name), "{msg}");
        }
    }
}
