//! Range on a cycle to a cut-off SOC, and the energy per kilometre on one lap: the quasi-static
//! run and its bounded range estimate (`sim::range`, `estimate_range`), with the battery's SOC
//! floor set to the cut-off (the floor is only where the estimate stops; it enters no equation of
//! the step).

use crate::cycle::DriveCycle;
use crate::params::ParamError;
use crate::sim::{QuasiStatic, RangeStop, RunOptions, estimate_range, run_quasi_static};
use crate::vehicle::Vehicle;

/// A range figure.
#[derive(Debug, Clone, PartialEq)]
pub struct RangeFigure {
    /// The cycle's name.
    pub cycle: String,
    /// The cut-off SOC.
    pub soc_cutoff: f64,
    /// Range, m (`None`: the estimate stopped without one, see `stop`).
    pub range_m: Option<f64>,
    /// Why the estimate stopped.
    pub stop: RangeStop,
    /// Net battery energy over one lap, Wh/km.
    pub wh_per_km: f64,
}

/// The range of `veh` on `cycle` from its initial SOC to `soc_cutoff` (`None`: the battery's
/// `soc_min`), and one lap's Wh/km.
pub fn range_on(
    veh: &Vehicle,
    cycle: &DriveCycle,
    soc_cutoff: Option<f64>,
) -> Result<RangeFigure, ParamError> {
    let veh = match soc_cutoff {
        Some(cut) => {
            let mut c = veh.config.clone();
            c.battery.soc_min = cut;
            Vehicle::from_config(&c, veh.base_dir.as_deref())
                .map_err(|e| ParamError::invalid("requirements.range_soc_cutoff", e.to_string()))?
        }
        None => veh.clone(),
    };
    let lap = run_quasi_static(&veh, cycle, &RunOptions::default())?;
    let est = estimate_range(&QuasiStatic::new(veh.clone(), None)?, cycle);
    Ok(RangeFigure {
        cycle: cycle.name().to_owned(),
        soc_cutoff: veh.battery.soc_min(),
        range_m: est.range_m,
        stop: est.stop,
        wh_per_km: lap.summary.battery_net_wh_per_km,
    })
}
