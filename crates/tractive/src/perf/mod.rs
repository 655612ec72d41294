//! Performance figures and requirement checks: top speed, acceleration times, gradeability and
//! range of a vehicle, each against `[requirements]` (`vehicle/requirements.rs`) — what
//! `tractive perf` prints and `tractive optimize` holds as constraints.
//!
//! All figures come from one force limit, the most wheel force at a steady speed
//! ([`force`]: the machine's envelope through the driveline, the battery's discharge capability
//! at its state, the adhesion limit), set against the road load of `vehicle/road_load.rs`:
//!
//! | figure | equation | file |
//! |---|---|---|
//! | top speed | `F_max(v) = C_rr·m·g + ½·ρ·C_d·A·v²` (000 eq. 14, 17, 18 at `a_x = 0`, θ = 0), or the motor's top speed `ω_max·r_w/N` | [`top_speed`] |
//! | gradeability | `F_max(v, θ) = m·g·(sin θ + C_rr·cos θ) + ½·ρ·C_d·A·v²` (000 eq. 14; 002 eq. 1–3), exact in θ | [`gradeability`] |
//! | acceleration | `m_e·dv/dt = F_max(v) − F_road(v)`, `m_e = M + (J_m·N² + J_w)/r_w²` (000 eq. 15–16), by the quasi-static step from standstill | [`acceleration`] |
//! | range | the cycle repeated to the cut-off SOC (`sim::range`) | [`range`] |
//! | checks | margin `achieved − required` (at least) or `required − achieved` (at most) | [`requirements`] |
//!
//! The figures are taken at the **load case** of the requirements: the vehicle with
//! `requirements.payload_kg` in place of `body.payload_mass_kg` (000 asks for two passengers;
//! the MUEV preset simulates one driver). The battery is at its initial SOC (or `soc0`), the
//! auxiliaries at their `t = 0` draw.
//!
//! Validity: steady state for top speed and gradeability (no transient limit: a current limit
//! with a time rating is taken at its highest rating, as the quasi-static envelope takes it);
//! the supply voltage of a physical machine's envelope is the battery's open-circuit voltage at
//! the initial SOC (`machines/physical.rs`).

pub mod acceleration;
pub mod force;
pub mod gradeability;
pub mod range;
pub mod requirements;
pub mod top_speed;

use serde::Serialize;

pub use acceleration::AccelerationTime;
pub use force::{TractionLimit, limit_names, max_wheel_force};
pub use gradeability::Gradeability;
pub use range::RangeFigure;
pub use requirements::Check;
pub use top_speed::TopSpeed;

use crate::cycle::DriveCycle;
use crate::params::ParamError;
use crate::units::{kmh_to_mps, mps_to_kmh};
use crate::vehicle::{Requirements, Vehicle};

/// What to compute besides the requirements' own figures.
#[derive(Debug, Clone, Default)]
pub struct PerfOptions {
    /// Initial SOC (default: the file's).
    pub soc0: Option<f64>,
    /// Extra gradeability speeds, m/s.
    pub grade_speeds_mps: Vec<f64>,
    /// Extra acceleration pairs `(from, to)`, m/s.
    pub accel_pairs_mps: Vec<(f64, f64)>,
    /// The range cycle when the file states no range requirement.
    pub range_cycle: Option<DriveCycle>,
    /// Add the standard figures: 0–50 km/h, 0 to 90 % of top speed, grades at 0, 10, 20 km/h.
    pub standard_figures: bool,
}

impl PerfOptions {
    /// The standard figures and the requirements' own.
    pub fn standard() -> Self {
        Self { standard_figures: true, ..Self::default() }
    }
}

/// A vehicle's performance figures and its requirement checks.
#[derive(Debug, Clone)]
pub struct Performance {
    /// Vehicle name.
    pub vehicle: String,
    /// Test mass of the load case, kg.
    pub test_mass_kg: f64,
    /// Payload of the load case, kg.
    pub payload_kg: f64,
    /// SOC the figures start from.
    pub soc0: f64,
    /// Top speed on the flat.
    pub top_speed: TopSpeed,
    /// Acceleration times.
    pub acceleration: Vec<AccelerationTime>,
    /// Gradeability at each speed.
    pub gradeability: Vec<Gradeability>,
    /// Range on the requirement's (or the given) cycle.
    pub range: Option<RangeFigure>,
    /// The requirements as stated.
    pub requirements_stated: Requirements,
    /// Each requirement checked.
    pub checks: Vec<Check>,
}

impl Performance {
    /// Whether every requirement holds (true when none is stated).
    pub fn all_pass(&self) -> bool {
        self.checks.iter().all(|c| c.pass)
    }
}

/// The vehicle of the requirements' load case: `requirements.payload_kg` in place of the body's
/// payload (the vehicle itself when the file gives none).
pub fn load_case(veh: &Vehicle) -> Result<Vehicle, ParamError> {
    match veh.requirements.payload_kg {
        Some(p) if p != veh.body.payload_mass_kg => {
            let mut c = veh.config.clone();
            c.body.payload_mass_kg = p;
            Vehicle::from_config(&c, veh.base_dir.as_deref())
                .map_err(|e| ParamError::invalid("requirements.payload_kg", e.to_string()))
        }
        _ => Ok(veh.clone()),
    }
}

fn push_unique(v: &mut Vec<f64>, x: f64) {
    if !v.iter().any(|y| (y - x).abs() < 1e-9) {
        v.push(x);
    }
}

/// Every figure `opts` and the requirements ask for, at the requirements' load case, and the
/// checks.
pub fn evaluate(vehicle: &Vehicle, opts: &PerfOptions) -> Result<Performance, ParamError> {
    let veh = load_case(vehicle)?;
    let req = vehicle.requirements.clone();
    let battery = veh.battery.initial_state(opts.soc0)?;
    let p_aux = veh.auxiliaries.power_w(0.0);
    let top = top_speed::top_speed(&veh, &battery, p_aux);

    let mut pairs: Vec<(f64, f64)> = Vec::new();
    let mut add_pair = |p: (f64, f64)| {
        if !pairs.iter().any(|q| (q.0 - p.0).abs() < 1e-9 && (q.1 - p.1).abs() < 1e-9) {
            pairs.push(p);
        }
    };
    if opts.standard_figures {
        add_pair((0.0, kmh_to_mps(50.0)));
        let v90 = (0.9 * mps_to_kmh(top.speed_mps)).floor();
        if v90 >= 1.0 && (v90 - 50.0).abs() > 1e-9 {
            add_pair((0.0, kmh_to_mps(v90)));
        }
    }
    for &p in &opts.accel_pairs_mps {
        add_pair(p);
    }
    for a in &req.acceleration {
        add_pair((a.from_mps, a.to_mps));
    }
    let acceleration = acceleration::acceleration_times(&veh, opts.soc0, &pairs, top.speed_mps)?;

    let mut speeds = Vec::new();
    if opts.standard_figures {
        for kmh in [0.0, 10.0, 20.0] {
            push_unique(&mut speeds, kmh_to_mps(kmh));
        }
    }
    for &v in &opts.grade_speeds_mps {
        push_unique(&mut speeds, v);
    }
    for g in &req.gradeability {
        push_unique(&mut speeds, g.speed_mps);
    }
    speeds.sort_by(f64::total_cmp);
    let gradeability = speeds.iter().map(|&v| gradeability::gradeability(&veh, &battery, p_aux, v)).collect();

    let range = match (&req.range, &opts.range_cycle) {
        (Some(r), _) => {
            let cycle = DriveCycle::builtin(&r.cycle)
                .map_err(|e| ParamError::invalid("requirements.range_cycle", e.to_string()))?;
            Some(range::range_on(&veh, &cycle, r.soc_cutoff)?)
        }
        (None, Some(cycle)) => Some(range::range_on(&veh, cycle, None)?),
        (None, None) => None,
    };
    let mut perf = Performance {
        vehicle: veh.name.clone(),
        test_mass_kg: veh.body.mass_kg,
        payload_kg: veh.body.payload_mass_kg,
        soc0: battery.soc,
        top_speed: top,
        acceleration,
        gradeability,
        range,
        requirements_stated: req,
        checks: Vec::new(),
    };
    perf.checks = requirements::check(&perf);
    Ok(perf)
}

/// `tractive perf --json`: the figures in the units of the vehicle file.
#[derive(Debug, Clone, Serialize)]
pub struct PerfReport {
    /// Vehicle name.
    pub vehicle: String,
    /// Test mass of the load case, kg.
    pub test_mass_kg: f64,
    /// Payload of the load case, kg.
    pub payload_kg: f64,
    /// Occupants the requirements name.
    pub passengers: Option<u32>,
    /// SOC the figures start from.
    pub soc_initial: f64,
    /// Top speed on the flat, km/h.
    pub top_speed_kmh: f64,
    /// What bounds the top speed.
    pub top_speed_limited_by: Vec<&'static str>,
    /// Acceleration times.
    pub accel: Vec<AccelReport>,
    /// Gradeability per speed.
    pub gradeability: Vec<GradeReport>,
    /// Range, km (`None`: not asked, or none reached).
    pub range_km: Option<f64>,
    /// The range run.
    pub range: Option<RangeReport>,
    /// Each requirement.
    pub requirements: Vec<Check>,
    /// Whether every requirement holds.
    pub requirements_pass: bool,
}

/// One acceleration time in the report.
#[derive(Debug, Clone, Serialize)]
pub struct AccelReport {
    /// Start, km/h.
    pub from_kmh: f64,
    /// End, km/h.
    pub to_kmh: f64,
    /// Time, s (`None`: not reached).
    pub time_s: Option<f64>,
}

/// One gradeability figure in the report.
#[derive(Debug, Clone, Serialize)]
pub struct GradeReport {
    /// Speed, km/h.
    pub speed_kmh: f64,
    /// Steepest grade, percent (`None`: the speed is not held on the flat).
    pub grade_pct: Option<f64>,
    /// The same as an angle, degrees.
    pub angle_deg: Option<f64>,
    /// At least this (the search ends at 100 %).
    pub at_search_limit: bool,
    /// What bounds the force.
    pub limited_by: Vec<&'static str>,
}

/// The range run in the report.
#[derive(Debug, Clone, Serialize)]
pub struct RangeReport {
    /// Cycle.
    pub cycle: String,
    /// Cut-off SOC.
    pub soc_cutoff: f64,
    /// Range, km.
    pub range_km: Option<f64>,
    /// Why the estimate stopped.
    pub stop: &'static str,
    /// One lap's net battery energy, Wh/km.
    pub wh_per_km: f64,
}

impl Performance {
    /// The report in file units.
    pub fn report(&self) -> PerfReport {
        PerfReport {
            vehicle: self.vehicle.clone(),
            test_mass_kg: self.test_mass_kg,
            payload_kg: self.payload_kg,
            passengers: self.requirements_stated.passengers,
            soc_initial: self.soc0,
            top_speed_kmh: mps_to_kmh(self.top_speed.speed_mps),
            top_speed_limited_by: limit_names(self.top_speed.limits),
            accel: self
                .acceleration
                .iter()
                .map(|a| AccelReport {
                    from_kmh: mps_to_kmh(a.from_mps),
                    to_kmh: mps_to_kmh(a.to_mps),
                    time_s: a.time_s,
                })
                .collect(),
            gradeability: self
                .gradeability
                .iter()
                .map(|g| GradeReport {
                    speed_kmh: mps_to_kmh(g.speed_mps),
                    grade_pct: g.grade_pct(),
                    angle_deg: g.grade_rad.map(f64::to_degrees),
                    at_search_limit: g.at_search_limit,
                    limited_by: limit_names(g.limits),
                })
                .collect(),
            range_km: self.range.as_ref().and_then(|r| r.range_m).map(|m| m / 1000.0),
            range: self.range.as_ref().map(|r| RangeReport {
                cycle: r.cycle.clone(),
                soc_cutoff: r.soc_cutoff,
                range_km: r.range_m.map(|m| m / 1000.0),
                stop: r.stop.as_str(),
                wh_per_km: r.wh_per_km,
            }),
            requirements: self.checks.clone(),
            requirements_pass: self.all_pass(),
        }
    }
}
