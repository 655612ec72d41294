//! Planning an emulation offline, from the cycle alone (`tractive rig plan`): the force, torque and
//! current the load motor needs over the cycle, split by cause; how much of the time and energy
//! lies beyond each capability level (driver limit, motor rated current, its short-time overload:
//! 002 §4.3, Figure 34); peak and RMS current over sliding windows; driver ratings to recommend.
//!
//! The cycle is taken interval by interval: on `[t_{k−1}, t_k]` the speed is the mean of the two
//! samples, the acceleration `Δv/Δt` and the grade the mean — the true values, no sensor (the
//! controller's sampling and filtering belong to the closed-loop simulation). Each interval goes
//! through [`Emulation::command`], so the plan and the controller cannot disagree. Shares are
//! weighted by interval length; the energy of an interval is `|F_m·v|·Δt` (what the motor must
//! absorb or give); the energy beyond a level counts whole intervals, the unmet energy only the
//! part `(|F_m| − F_level)·|v|·Δt`.
//!
//! Recommended ratings: continuous = the largest RMS demand current over any `continuous_window_s`
//! window (thermal), peak = the peak demand current, each times `1 + margin`, rounded up to 1 A.

use serde::Serialize;

use super::config::Rig;
use super::controller::{Emulation, EmulationInputs};
use crate::cycle::DriveCycle;
use crate::params::{self, ParamError};
use crate::units;
use crate::vehicle::Vehicle;

/// 002's own figures for the ELBA rig (§4.3, §6.1), printed beside the plan's.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Reference002 {
    /// Level 1, the ESCON driver's ±15 A, as a force, N (§4.3: 63.2891 N).
    pub driver_limit_force_n: f64,
    /// Level 2, the motor's rated current, as a force, N (§4.3, as printed: 122.65 N).
    pub rated_force_n: f64,
    /// Level 3, twice level 2, N.
    pub overload_force_n: f64,
    /// The motor's rated current, A (§4.3, Motion Dynamics: 26.7 A).
    pub rated_current_a: f64,
    /// Recommended continuous driver current, A (§6.1: "around 30A").
    pub recommended_continuous_a: f64,
    /// Recommended peak driver current, A (§6.1: "55A as maximum").
    pub recommended_peak_a: f64,
}

/// 002's figures.
pub const REFERENCE_002: Reference002 = Reference002 {
    driver_limit_force_n: 63.2891,
    rated_force_n: 122.65,
    overload_force_n: 245.3,
    rated_current_a: 26.7,
    recommended_continuous_a: 30.0,
    recommended_peak_a: 55.0,
};

/// Options of a plan.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanOptions {
    /// The equivalent mass to emulate, kg (default: the vehicle's `m_e`). Rolling and grade keep
    /// the vehicle's test mass (002 §5.2 lowers only the equivalent mass).
    pub emulated_mass_kg: Option<f64>,
    /// Headroom on the recommended ratings, 0 … 10 (0.2 = 20 %).
    pub margin: f64,
    /// Sliding windows for the peak RMS current, s, each > 0.
    pub windows_s: Vec<f64>,
    /// The window of the continuous rating, s, > 0.
    pub continuous_window_s: f64,
}

impl Default for PlanOptions {
    fn default() -> Self {
        Self {
            emulated_mass_kg: None,
            margin: 0.2,
            windows_s: vec![1.0, 10.0, 60.0],
            continuous_window_s: 60.0,
        }
    }
}

/// Time and energy beyond one capability level.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LevelShare {
    /// `driver_limit`, `motor_rated`, `motor_overload`.
    pub level: String,
    /// The level's current, A.
    pub current_a: f64,
    /// The level as a force at the roller surface, from the rig file, N.
    pub force_n: f64,
    /// 002's figure for the level, N.
    pub force_002_n: f64,
    /// Share of the time the demand exceeds it.
    pub time_fraction: f64,
    /// Share of the rig's energy `Σ|F_m·v|Δt` in those intervals.
    pub energy_fraction: f64,
    /// Share of that energy the level cannot deliver, `Σ(|F_m| − F_level)⁺·|v|·Δt`.
    pub unmet_energy_fraction: f64,
}

/// The worst RMS current over a sliding window.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WindowRms {
    /// Window length, s (the whole cycle where it is shorter).
    pub window_s: f64,
    /// Largest RMS demand current over any such window, A.
    pub peak_rms_a: f64,
    /// Where that window ends, s.
    pub at_s: f64,
}

/// Consecutive intervals at the driver limit.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SaturationEpisode {
    /// Start, s.
    pub start_s: f64,
    /// End, s.
    pub end_s: f64,
    /// Largest demand in it, A (signed).
    pub peak_demand_a: f64,
    /// Largest excess over the limit, A.
    pub peak_excess_a: f64,
    /// Largest force not applied, N.
    pub peak_force_shortfall_n: f64,
}

/// Per-cause figures, N or Wh.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct ByCause {
    /// Rolling of the wheels not on the rollers.
    pub rolling: f64,
    /// Aerodynamic drag.
    pub aero: f64,
    /// Grade.
    pub grade: f64,
    /// Vehicle inertia `m_e·a`.
    pub inertia: f64,
    /// The rig's own inertia `−m_rig·a`.
    pub rig_inertia: f64,
    /// The rig's friction.
    pub rig_friction: f64,
}

/// `summary.json` of a plan.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PlanSummary {
    /// Vehicle name.
    pub vehicle: String,
    /// Rig name.
    pub rig: String,
    /// Cycle name.
    pub cycle: String,
    /// Cycle duration, s.
    pub duration_s: f64,
    /// Emulated equivalent mass, kg.
    pub emulated_mass_kg: f64,
    /// The rig's rotating mass at the roller surface, kg.
    pub rig_equivalent_mass_kg: f64,
    /// `r_eq = r_roller/n_m2r`, m.
    pub equivalent_radius_m: f64,
    /// Newtons at the roller per ampere, `K_T/r_eq`.
    pub force_per_current_n_per_a: f64,
    /// Largest |F_m|, N.
    pub peak_force_n: f64,
    /// Largest |F_m| by cause (each cause's own peak), N.
    pub peak_force_by_cause_n: ByCause,
    /// Largest |demand current|, A.
    pub peak_current_a: f64,
    /// RMS demand current over the cycle, A.
    pub rms_current_a: f64,
    /// Largest |motor torque|, N·m.
    pub peak_torque_nm: f64,
    /// Share of the time the demand exceeds the driver limit.
    pub saturated_time_fraction: f64,
    /// Time and energy beyond each level.
    pub levels: Vec<LevelShare>,
    /// Worst RMS over sliding windows.
    pub windows: Vec<WindowRms>,
    /// Recommended continuous driver current, A.
    pub recommended_continuous_a: f64,
    /// Recommended peak driver current, A.
    pub recommended_peak_a: f64,
    /// The margin used.
    pub margin: f64,
    /// The continuous rating's window, s.
    pub continuous_window_s: f64,
    /// Energy `Σ F·v·Δt` by cause, Wh (positive: the rig absorbs it).
    pub energy_by_cause_wh: ByCause,
    /// Share of the time the motor would run faster than the driver permits.
    pub over_speed_time_fraction: f64,
    /// Largest motor speed, rpm.
    pub peak_motor_speed_rpm: f64,
    /// Saturation episodes (the first 1000).
    pub saturations: Vec<SaturationEpisode>,
    /// How many episodes there are.
    pub saturation_count: usize,
    /// 002's figures, for comparison.
    pub reference_002: Reference002,
}

/// The plan's columns, one row per cycle interval (at its midpoint).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PlanSeries {
    /// Column names.
    pub names: Vec<&'static str>,
    /// Columns, same order.
    pub columns: Vec<Vec<f64>>,
}

/// A plan.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// The summary.
    pub summary: PlanSummary,
    /// The time series.
    pub series: PlanSeries,
}

const COLUMNS: [&str; 17] = [
    "time_s",
    "speed_mps",
    "acceleration_mps2",
    "rolling_n",
    "aero_n",
    "grade_n",
    "inertia_n",
    "rig_inertia_n",
    "rig_friction_n",
    "motor_force_n",
    "motor_torque_nm",
    "current_demand_a",
    "current_ref_a",
    "applied_force_n",
    "pwm_duty",
    "saturated",
    "motor_speed_rpm",
];

/// Plans the emulation of `vehicle` on `rig` over `cycle`.
pub fn plan(vehicle: &Vehicle, rig: &Rig, cycle: &DriveCycle, o: &PlanOptions) -> Result<Plan, ParamError> {
    let margin = params::within("margin", o.margin, 0.0, 10.0)?;
    for w in &o.windows_s {
        params::within("windows_s", *w, 1e-6, 1e7)?;
    }
    let continuous_window_s = params::within("continuous_window_s", o.continuous_window_s, 1e-6, 1e7)?;
    let m_e = o.emulated_mass_kg.unwrap_or(vehicle.body.equivalent_mass_kg);
    let emulation = Emulation::new(rig, vehicle.road_load, m_e)?;
    let (t, v, g) = (cycle.time_s(), cycle.speed_mps(), cycle.grade_rad());
    let limit = rig.driver.current_limit_a;
    let level_currents = [
        ("driver_limit", limit, REFERENCE_002.driver_limit_force_n),
        ("motor_rated", rig.rated_current_a, REFERENCE_002.rated_force_n),
        ("motor_overload", rig.overload_factor * rig.rated_current_a, REFERENCE_002.overload_force_n),
    ];
    let mut cols: Vec<Vec<f64>> = vec![Vec::with_capacity(t.len()); COLUMNS.len()];
    let mut dts = Vec::with_capacity(t.len());
    let mut ends = Vec::with_capacity(t.len());
    let mut sq = Vec::with_capacity(t.len());
    let (mut peak_force, mut peak_current, mut peak_torque, mut peak_rpm) =
        (0.0_f64, 0.0_f64, 0.0_f64, 0.0_f64);
    let (mut sat_time, mut over_speed_time, mut energy_total) = (0.0, 0.0, 0.0);
    let mut peaks = ByCause::default();
    let mut energy = ByCause::default();
    let mut beyond = [(0.0, 0.0, 0.0); 3];
    let mut episodes: Vec<SaturationEpisode> = Vec::new();
    let mut episode_count = 0;
    let mut in_episode = false;
    for k in 1..t.len() {
        let dt = t[k] - t[k - 1];
        let speed = 0.5 * (v[k] + v[k - 1]);
        let accel = (v[k] - v[k - 1]) / dt;
        let mid = 0.5 * (t[k] + t[k - 1]);
        let c = emulation.command(&EmulationInputs {
            time_s: mid,
            speed_mps: speed,
            acceleration_mps2: accel,
            grade_rad: 0.5 * (g[k] + g[k - 1]),
        });
        let f = c.forces;
        let rpm = rig.motor_speed_radps(speed) / units::RADPS_PER_RPM;
        let row = [
            mid,
            speed,
            accel,
            f.rolling_n,
            f.aero_n,
            f.grade_n,
            f.inertia_n,
            f.rig_inertia_n,
            f.rig_friction_n,
            c.motor_force_n,
            c.motor_torque_nm,
            c.current_demand_a,
            c.current_ref_a,
            c.applied_force_n,
            c.pwm_duty,
            if c.saturation.is_some() { 1.0 } else { 0.0 },
            rpm,
        ];
        for (col, x) in cols.iter_mut().zip(row) {
            col.push(x);
        }
        dts.push(dt);
        ends.push(t[k]);
        sq.push(c.current_demand_a * c.current_demand_a * dt);
        peak_force = peak_force.max(c.motor_force_n.abs());
        peak_current = peak_current.max(c.current_demand_a.abs());
        peak_torque = peak_torque.max(c.motor_torque_nm.abs());
        peak_rpm = peak_rpm.max(rpm);
        for (p, x) in [
            (&mut peaks.rolling, f.rolling_n),
            (&mut peaks.aero, f.aero_n),
            (&mut peaks.grade, f.grade_n),
            (&mut peaks.inertia, f.inertia_n),
            (&mut peaks.rig_inertia, f.rig_inertia_n),
            (&mut peaks.rig_friction, f.rig_friction_n),
        ] {
            *p = f64::max(*p, x.abs());
        }
        let wh = speed * dt / units::J_PER_WH;
        energy.rolling += f.rolling_n * wh;
        energy.aero += f.aero_n * wh;
        energy.grade += f.grade_n * wh;
        energy.inertia += f.inertia_n * wh;
        energy.rig_inertia += f.rig_inertia_n * wh;
        energy.rig_friction += f.rig_friction_n * wh;
        let e = (c.motor_force_n * speed).abs() * dt;
        energy_total += e;
        for (b, (_, current, _)) in beyond.iter_mut().zip(level_currents) {
            if c.current_demand_a.abs() > current {
                let level_force = rig.force_for_current_n(current);
                b.0 += dt;
                b.1 += e;
                b.2 += (c.motor_force_n.abs() - level_force) * speed.abs() * dt;
            }
        }
        if rig.motor_speed_radps(speed) > rig.driver.max_speed_radps {
            over_speed_time += dt;
        }
        match c.saturation {
            Some(s) => {
                sat_time += dt;
                if !in_episode {
                    episode_count += 1;
                    if episodes.len() < 1000 {
                        episodes.push(SaturationEpisode {
                            start_s: t[k - 1],
                            end_s: t[k],
                            peak_demand_a: s.demand_a,
                            peak_excess_a: s.excess_a,
                            peak_force_shortfall_n: s.force_shortfall_n,
                        });
                    }
                    in_episode = true;
                } else if episodes.len() == episode_count {
                    let ep = episodes.last_mut().expect("an open episode");
                    ep.end_s = t[k];
                    if s.excess_a > ep.peak_excess_a {
                        ep.peak_excess_a = s.excess_a;
                        ep.peak_demand_a = s.demand_a;
                        ep.peak_force_shortfall_n = s.force_shortfall_n;
                    }
                }
            }
            None => in_episode = false,
        }
    }
    let duration = cycle.duration_s();
    let share = |x: f64, of: f64| if of > 0.0 { x / of } else { 0.0 };
    let levels = level_currents
        .iter()
        .zip(beyond)
        .map(|((name, current, doc), (time, e, unmet))| LevelShare {
            level: (*name).to_owned(),
            current_a: *current,
            force_n: rig.force_for_current_n(*current),
            force_002_n: *doc,
            time_fraction: share(time, duration),
            energy_fraction: share(e, energy_total),
            unmet_energy_fraction: share(unmet, energy_total),
        })
        .collect();
    let windows = o.windows_s.iter().map(|w| window_rms(&ends, &dts, &sq, *w)).collect();
    let continuous = window_rms(&ends, &dts, &sq, continuous_window_s);
    let rms = (sq.iter().sum::<f64>() / duration).sqrt();
    let round_up = |x: f64| (x * (1.0 + margin) - 1e-9).ceil().max(0.0);
    let summary = PlanSummary {
        vehicle: vehicle.name.clone(),
        rig: rig.name.clone(),
        cycle: cycle.name().to_owned(),
        duration_s: duration,
        emulated_mass_kg: emulation.emulated_mass_kg(),
        rig_equivalent_mass_kg: rig.equivalent_mass_kg(),
        equivalent_radius_m: rig.equivalent_radius_m(),
        force_per_current_n_per_a: rig.force_for_current_n(1.0),
        peak_force_n: peak_force,
        peak_force_by_cause_n: peaks,
        peak_current_a: peak_current,
        rms_current_a: rms,
        peak_torque_nm: peak_torque,
        saturated_time_fraction: share(sat_time, duration),
        levels,
        windows,
        recommended_continuous_a: round_up(continuous.peak_rms_a),
        recommended_peak_a: round_up(peak_current),
        margin,
        continuous_window_s,
        energy_by_cause_wh: energy,
        over_speed_time_fraction: share(over_speed_time, duration),
        peak_motor_speed_rpm: peak_rpm,
        saturations: episodes,
        saturation_count: episode_count,
        reference_002: REFERENCE_002,
    };
    Ok(Plan { summary, series: PlanSeries { names: COLUMNS.to_vec(), columns: cols } })
}

/// The largest RMS over windows of whole intervals ending at each interval's end and reaching
/// back at most `window_s` (the whole cycle where it is shorter).
fn window_rms(ends: &[f64], dts: &[f64], sq: &[f64], window_s: f64) -> WindowRms {
    let (mut best, mut at) = (0.0_f64, 0.0);
    let (mut start, mut sum_sq, mut sum_dt) = (0, 0.0, 0.0);
    for k in 0..ends.len() {
        sum_sq += sq[k];
        sum_dt += dts[k];
        while start < k && sum_dt - dts[start] >= window_s - 1e-9 {
            sum_sq -= sq[start];
            sum_dt -= dts[start];
            start += 1;
        }
        // Only full windows count, unless the cycle is shorter than one.
        if sum_dt >= window_s - 1e-9 || k + 1 == ends.len() && best == 0.0 {
            let rms = (sum_sq.max(0.0) / sum_dt).sqrt();
            if rms > best {
                best = rms;
                at = ends[k];
            }
        }
    }
    let total: f64 = dts.iter().sum();
    WindowRms { window_s: window_s.min(total), peak_rms_a: best, at_s: at }
}
