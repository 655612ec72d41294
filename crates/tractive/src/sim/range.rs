//! Range estimate: the cycle driven back to back from the run's initial SOC until the battery
//! reaches its SOC floor; the range is the distance at that moment (interpolated within the step).
//!
//! Bounded: at most [`MAX_REPETITIONS`] laps, and after each lap the laps still needed are
//! predicted from that lap's SOC drop, `n = (SOC − SOC_min)/ΔSOC_lap`; when the prediction already
//! exceeds the cap, the estimate gives up at once instead of driving ten thousand laps (a pack
//! whose every step is at a limit costs microseconds per step). Why it stopped is in
//! [`RangeEstimate::stop`]. A [`RangeObserver`] hears every lap (the CLI's progress bar; the
//! library draws nothing).

use serde::Serialize;

use super::quasi_static::QuasiStatic;
use crate::cycle::DriveCycle;

/// Most repetitions driven before the range is reported as beyond the estimate.
pub const MAX_REPETITIONS: usize = 10_000;

/// Why a range estimate stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum RangeStop {
    /// The SOC reached its floor: the range is the distance there.
    SocFloor,
    /// The battery could not finish a step before the SOC floor (a floor of 0): the range is the
    /// distance there.
    BatteryEmpty,
    /// The pack reached its cut-off (voltage floor or power peak below the vehicle's standing
    /// load, `RunStats::battery_cutoff_at_s`) before the SOC floor: the range is the distance there.
    BatteryCutoff,
    /// A lap ended with the SOC no lower than it started (net regeneration): no range.
    NotDepleting,
    /// The laps still needed, predicted from the last lap's SOC drop, exceed
    /// [`MAX_REPETITIONS`]: no range.
    BeyondLapLimit,
}

impl RangeStop {
    /// The `summary.json` word (`soc_floor`, `battery_empty`, `battery_cutoff`, `not_depleting`, `beyond_lap_limit`).
    pub fn as_str(self) -> &'static str {
        match self {
            Self::SocFloor => "soc_floor",
            Self::BatteryEmpty => "battery_empty",
            Self::BatteryCutoff => "battery_cutoff",
            Self::NotDepleting => "not_depleting",
            Self::BeyondLapLimit => "beyond_lap_limit",
        }
    }
}

/// The outcome of a range estimate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RangeEstimate {
    /// Distance until the SOC floor, m; `None` when the cycle does not deplete the battery
    /// (net regeneration) or would need more than [`MAX_REPETITIONS`] repetitions.
    pub range_m: Option<f64>,
    /// Number of cycle repetitions driven (the last one partly).
    pub repetitions: usize,
    /// Why it stopped.
    pub stop: RangeStop,
}

/// One finished lap of a range estimate, as a [`RangeObserver`] hears it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RangeLap {
    /// Laps driven so far (1 after the first).
    pub lap: usize,
    /// Laps still needed, predicted from this lap's SOC drop (∞ when the SOC did not fall).
    pub laps_left: f64,
    /// SOC now.
    pub soc: f64,
    /// The SOC floor.
    pub soc_floor: f64,
    /// Distance so far, m.
    pub distance_m: f64,
}

/// Hears each lap of a range estimate (a progress bar). `()` hears nothing.
pub trait RangeObserver {
    /// Called after every lap.
    fn lap(&mut self, lap: &RangeLap);
}

impl RangeObserver for () {
    #[inline]
    fn lap(&mut self, _: &RangeLap) {}
}

/// A recorder paired with an observer (a streamed time series and a progress bar): the second
/// hears the laps.
impl<A, B: RangeObserver> RangeObserver for (&mut A, &mut B) {
    fn lap(&mut self, lap: &RangeLap) {
        self.1.lap(lap);
    }
}

/// Drives `cycle` repeatedly with a copy of `sim` (which should be fresh) until SOC reaches the
/// floor.
pub fn estimate_range(sim: &QuasiStatic, cycle: &DriveCycle) -> RangeEstimate {
    estimate_range_observed(sim, cycle, &mut ())
}

/// As [`estimate_range`], telling `observer` about every lap.
pub fn estimate_range_observed<O: RangeObserver>(
    sim: &QuasiStatic,
    cycle: &DriveCycle,
    observer: &mut O,
) -> RangeEstimate {
    let mut sim = sim.clone();
    let floor = sim.vehicle().battery.soc_min();
    let mut soc_before = sim.state().battery.soc;
    for rep in 1..=MAX_REPETITIONS {
        sim.run(cycle, &mut ());
        let st = sim.state();
        let done = |range_m, stop| RangeEstimate { range_m, repetitions: rep, stop };
        if let Some(d) = st.stats.soc_min_reached_distance_m {
            return done(Some(d), RangeStop::SocFloor);
        }
        if st.stats.battery_empty_at_s.is_some() {
            return done(Some(st.stats.distance_m), RangeStop::BatteryEmpty);
        }
        if st.stats.battery_cutoff_at_s.is_some() {
            return done(Some(st.stats.distance_m), RangeStop::BatteryCutoff);
        }
        let soc = st.battery.soc;
        let drop = soc_before - soc;
        let laps_left = if drop > 0.0 { (soc - floor) / drop } else { f64::INFINITY };
        observer.lap(&RangeLap {
            lap: rep,
            laps_left,
            soc,
            soc_floor: floor,
            distance_m: st.stats.distance_m,
        });
        if drop <= 0.0 {
            return done(None, RangeStop::NotDepleting);
        }
        if rep as f64 + laps_left > MAX_REPETITIONS as f64 {
            return done(None, RangeStop::BeyondLapLimit);
        }
        soc_before = soc;
    }
    RangeEstimate { range_m: None, repetitions: MAX_REPETITIONS, stop: RangeStop::BeyondLapLimit }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vehicle::Vehicle;

    struct Laps(Vec<RangeLap>);
    impl RangeObserver for Laps {
        fn lap(&mut self, lap: &RangeLap) {
            self.0.push(*lap);
        }
    }

    #[test]
    fn a_range_hears_each_lap_and_stops_at_the_floor() {
        let v = Vehicle::load("muev").unwrap();
        let cycle = DriveCycle::load("udds").unwrap();
        let sim = QuasiStatic::new(v, None).unwrap();
        let mut laps = Laps(Vec::new());
        let r = estimate_range_observed(&sim, &cycle, &mut laps);
        assert_eq!(r.stop, RangeStop::SocFloor);
        // Every lap but the last (which reached the floor) was heard, in order, SOC falling.
        assert_eq!(laps.0.len(), r.repetitions - 1);
        assert!(laps.0.windows(2).all(|w| w[1].soc < w[0].soc && w[1].lap == w[0].lap + 1));
        // The first lap's prediction: the laps the estimate then drove, within one.
        let predicted = 1.0 + laps.0[0].laps_left;
        assert!((predicted - r.repetitions as f64).abs() <= 1.0, "{predicted} vs {}", r.repetitions);
    }

    #[test]
    fn a_range_that_would_need_more_than_the_cap_gives_up_after_one_lap() {
        // A pack 2000 times the MUEV's: thousands of UDDS laps of 12 km each.
        let mut c = crate::presets::vehicle("muev").unwrap().toml.parse::<toml::Table>().unwrap();
        let cell = c["battery"]["cell"].as_table().unwrap().clone();
        let mut cell = cell;
        cell.insert("capacity_ah".into(), toml::Value::Float(4000.0));
        c["battery"].as_table_mut().unwrap().insert("cell".into(), toml::Value::Table(cell));
        c["battery"].as_table_mut().unwrap().insert("strings_in_parallel".into(), toml::Value::Integer(400));
        let v = Vehicle::from_toml_str(&toml::to_string(&c).unwrap(), "big", None).unwrap();
        let sim = QuasiStatic::new(v, None).unwrap();
        let r = estimate_range(&sim, &DriveCycle::load("udds").unwrap());
        assert_eq!((r.stop, r.repetitions, r.range_m), (RangeStop::BeyondLapLimit, 1, None));
    }
}
