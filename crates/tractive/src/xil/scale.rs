//! 004 §5: the vehicle's traction motor scaled onto the bench's motor under test by dimensionless
//! groups, both torque–speed envelopes on normalised axes (004 Fig. 10), and a drive cycle's
//! operating points mapped onto the bench with the overload listed.
//!
//! ```text
//! π1 = ω/ω_max,   π2 = τ/τ_max,   π3 = P_max/(ω_max·τ_max)                         004 §5
//! k_τ = τ̃_max/τ_max,   k_ω = ω̃_max/ω_max   (the bench's ratings without friction, Table 2)
//! k_P = k_τ·k_ω                             (power and energy of an operating point)
//! envelope:  π2_max(π1) = τ_max(π1·ω_max)/τ_max = min(1, π3/π1) for a torque/power-limited motor
//! bench with friction (004 eq. 5):  π2̃_max(π1) = (τ̃_rated(ω̃) − τ̃_f(ω̃))/τ̃_max,   ω̃ = π1·ω̃_max
//! ```
//!
//! The operating points are the motor speed and shaft torque of every step of a quasi-static run
//! of the vehicle over the cycle (`QuasiStatic` with a `TimeSeries`), each mapped to
//! `ω̃ = k_ω·ω`, `τ̃ = k_τ·τ`. The bench gives the vehicle a shaft torque `τ̃` when its
//! electromagnetic torque is `τ̃_e = τ̃ + τ̃_f(ω̃)` (004 §2.3: `τ̃_e = τ̃_l + τ̃_f`); a point is
//! **overload** — outside the bench's continuous envelope — where `|τ̃_e| > τ̃_rated(|ω̃|)` or
//! `|ω̃| > ω̃_max`. Motoring, that is `π2` above the with-friction curve of Fig. 10; braking, the
//! friction helps, and the bench may take up to `τ̃_rated + τ̃_f`. Each step counts with its
//! duration (the row's interval), so the overload is given as a share of the points and of the time.
//!
//! π3 is not matched (004: "the shapes of the curves do not match"), so `k_P ≠ P̃_max/P_max`; both
//! are reported (`power_scale`, `max_power_ratio`).

use serde::Serialize;

use super::config::{Rating, XilBench};
use crate::cycle::DriveCycle;
use crate::params::ParamError;
use crate::sim::{QuasiStatic, TimeSeries};
use crate::vehicle::Vehicle;

/// Relative slack on the envelope checks (rounding, not a margin).
const SLACK: f64 = 1e-9;

/// The scale factors between the vehicle's motor and the bench's motor under test.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ScaleFactors {
    /// `k_τ = τ̃_max/τ_max`.
    pub torque_scale: f64,
    /// `k_ω = ω̃_max/ω_max`.
    pub speed_scale: f64,
    /// `k_P = k_τ·k_ω`: an operating point's power (and a cycle's energy) on the bench over the
    /// vehicle's.
    pub power_scale: f64,
    /// `P̃_max/P_max`, the ratio of the rated powers (≠ `power_scale` where π3 differs).
    pub max_power_ratio: f64,
    /// The vehicle motor's π3.
    pub vehicle_pi3: f64,
    /// The bench motor's π3 (without friction).
    pub bench_pi3: f64,
}

impl ScaleFactors {
    /// The factors that make π1 and π2 equal on both machines (004 §5).
    pub fn new(vehicle: &Rating, bench: &Rating) -> Self {
        let torque_scale = bench.max_torque_nm / vehicle.max_torque_nm;
        let speed_scale = bench.max_speed_radps / vehicle.max_speed_radps;
        Self {
            torque_scale,
            speed_scale,
            power_scale: torque_scale * speed_scale,
            max_power_ratio: bench.max_power_w / vehicle.max_power_w,
            vehicle_pi3: vehicle.pi3(),
            bench_pi3: bench.pi3(),
        }
    }
}

/// The vehicle motor's ratings: its envelope's peak torque, peak power and top speed.
pub fn vehicle_rating(vehicle: &Vehicle) -> Rating {
    let e = &vehicle.machine.envelope;
    Rating { max_torque_nm: e.max_torque_nm, max_power_w: e.max_power_w, max_speed_radps: e.max_speed_radps }
}

/// The vehicle motor's normalised envelope: `π2_max` at `π1` (motoring).
pub fn vehicle_envelope_pi2(vehicle: &Vehicle, pi1: f64) -> f64 {
    let r = vehicle_rating(vehicle);
    vehicle.machine.max_motoring_torque_nm(pi1 * r.max_speed_radps) / r.max_torque_nm
}

/// The bench's normalised envelope: `π2̃_max` at `π1`, without or with its friction (motoring).
pub fn bench_envelope_pi2(bench: &XilBench, pi1: f64, with_friction: bool) -> f64 {
    let r = &bench.rating;
    let w = pi1 * r.max_speed_radps;
    let f = if with_friction { bench.friction_torque_nm(w) } else { 0.0 };
    (r.torque_at_nm(w) - f) / r.max_torque_nm
}

/// The bench's ratings with its friction (004 Table 2, "with friction").
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct WithFriction {
    /// The shaft torque just above standstill, `τ̃_max − τ_f0`, N·m (004: 263 mN·m).
    pub max_torque_nm: f64,
    /// The shaft power at the rated speed, W (004: 151.2 W).
    pub power_at_max_speed_w: f64,
    /// The largest shaft power over the speed range (at the base speed, where the power limit
    /// begins), W.
    pub max_power_w: f64,
    /// The speed of that largest power, rad/s.
    pub max_power_speed_radps: f64,
}

impl WithFriction {
    /// From the bench's rating and friction.
    pub fn of(bench: &XilBench) -> Self {
        let r = &bench.rating;
        let shaft = |w: f64| r.torque_at_nm(w) - bench.friction_torque_nm(w);
        let w_max = r.max_speed_radps;
        // (τ_rated − τ_f)·ω is concave in ω on each side of the base speed ω_b = P/τ: its maximum
        // is at ω_b, at ω_max, or where d/dω[(τ_max − τ_f0)·ω − K_f·ω²] = 0 below ω_b.
        let w_base = (r.max_power_w / r.max_torque_nm).min(w_max);
        let (t0, kf) = bench.friction_coefficients();
        let w_vertex =
            if kf > 0.0 { ((r.max_torque_nm - t0) / (2.0 * kf)).clamp(0.0, w_base) } else { w_base };
        let (max_power_speed_radps, max_power_w) = [w_vertex, w_base, w_max]
            .into_iter()
            .map(|w| (w, shaft(w) * w))
            .fold((0.0, f64::NEG_INFINITY), |a, b| if b.1 > a.1 { b } else { a });
        Self {
            max_torque_nm: r.max_torque_nm - t0,
            power_at_max_speed_w: shaft(w_max) * w_max,
            max_power_w,
            max_power_speed_radps,
        }
    }
}

/// Both envelopes on normalised axes (004 Fig. 10), sampled at the same `π1`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Envelopes {
    /// `π1` from 0 to 1 (uniform, with both base speeds inserted).
    pub pi1: Vec<f64>,
    /// The vehicle motor's `π2_max`.
    pub vehicle: Vec<f64>,
    /// The bench motor's `π2_max` without friction.
    pub bench: Vec<f64>,
    /// The bench motor's `π2_max` with friction.
    pub bench_with_friction: Vec<f64>,
}

impl Envelopes {
    /// Samples both envelopes at `n + 1` uniform `π1` plus the two base speeds.
    pub fn sample(vehicle: &Vehicle, bench: &XilBench, n: usize) -> Self {
        let n = n.max(2);
        let mut pi1: Vec<f64> = (0..=n).map(|k| k as f64 / n as f64).collect();
        pi1.push(vehicle_rating(vehicle).pi3().min(1.0));
        pi1.push(bench.rating.pi3().min(1.0));
        pi1.sort_by(f64::total_cmp);
        pi1.dedup();
        Self {
            vehicle: pi1.iter().map(|&x| vehicle_envelope_pi2(vehicle, x)).collect(),
            bench: pi1.iter().map(|&x| bench_envelope_pi2(bench, x, false)).collect(),
            bench_with_friction: pi1.iter().map(|&x| bench_envelope_pi2(bench, x, true)).collect(),
            pi1,
        }
    }
}

/// One step of the vehicle's run, on both scales.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MappedPoint {
    /// End of the step, s.
    pub time_s: f64,
    /// The step's duration, s.
    pub duration_s: f64,
    /// The vehicle motor's speed, rad/s.
    pub motor_speed_radps: f64,
    /// The vehicle motor's shaft torque, N·m.
    pub motor_torque_nm: f64,
    /// `π1 = ω/ω_max`.
    pub pi1: f64,
    /// `π2 = τ/τ_max`.
    pub pi2: f64,
    /// The bench speed `ω̃ = k_ω·ω`, rad/s.
    pub bench_speed_radps: f64,
    /// The bench shaft torque `τ̃ = k_τ·τ`, N·m.
    pub bench_torque_nm: f64,
    /// The bench motor's electromagnetic torque that gives it, `τ̃ + τ̃_f(ω̃)`, N·m.
    pub bench_electromagnetic_torque_nm: f64,
    /// The bench motor's rated torque at `ω̃`, N·m (0 above the rated speed).
    pub bench_limit_nm: f64,
    /// Outside the bench's continuous envelope.
    pub overload: bool,
}

/// Maps one operating point of the vehicle's motor onto the bench.
pub fn map_point(
    bench: &XilBench,
    factors: &ScaleFactors,
    vehicle: &Rating,
    speed_radps: f64,
    torque_nm: f64,
) -> MappedPoint {
    let w = factors.speed_scale * speed_radps;
    let t = factors.torque_scale * torque_nm;
    let t_e = t + bench.friction_torque_nm(w);
    let r = &bench.rating;
    let limit = r.torque_at_nm(w);
    let overload = w.abs() > r.max_speed_radps * (1.0 + SLACK) || t_e.abs() > limit * (1.0 + SLACK);
    MappedPoint {
        time_s: 0.0,
        duration_s: 0.0,
        motor_speed_radps: speed_radps,
        motor_torque_nm: torque_nm,
        pi1: speed_radps / vehicle.max_speed_radps,
        pi2: torque_nm / vehicle.max_torque_nm,
        bench_speed_radps: w,
        bench_torque_nm: t,
        bench_electromagnetic_torque_nm: t_e,
        bench_limit_nm: limit,
        overload,
    }
}

/// One cycle's operating points on the bench.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CycleScaling {
    /// The cycle's name.
    pub cycle: String,
    /// Steps mapped.
    pub points: usize,
    /// Their total duration, s.
    pub duration_s: f64,
    /// Steps outside the bench's continuous envelope.
    pub points_outside_envelope: usize,
    /// Their share of the steps.
    pub points_outside_envelope_fraction: f64,
    /// Their total duration, s.
    pub time_outside_envelope_s: f64,
    /// Their share of the time.
    pub time_outside_envelope_fraction: f64,
    /// Largest `π1` of the cycle.
    pub max_pi1: f64,
    /// Largest `π2` (motoring).
    pub max_pi2: f64,
    /// Smallest `π2` (braking).
    pub min_pi2: f64,
    /// Smallest headroom `(τ̃_rated(ω̃) − |τ̃_e|)/τ̃_max` over the steps (negative: overload).
    pub min_margin_pi2: f64,
    /// The overload steps, listed.
    pub overload: Vec<MappedPoint>,
    /// Every step (not serialised: the plot's data).
    #[serde(skip)]
    pub mapped: Vec<MappedPoint>,
}

/// Runs the vehicle quasi-statically over `cycle` and maps every step onto the bench.
pub fn map_cycle(
    vehicle: &Vehicle,
    bench: &XilBench,
    factors: &ScaleFactors,
    cycle: &DriveCycle,
) -> Result<CycleScaling, ParamError> {
    let mut sim = QuasiStatic::new(vehicle.clone(), None)?;
    let mut series = TimeSeries::with_capacity(cycle.time_s().len());
    sim.run(cycle, &mut series);
    let column = |name: &str| series.column(name).expect("a quasi-static series records every signal");
    let (t, w, tq) = (column("time_s"), column("motor_speed_radps"), column("motor_torque_nm"));
    let rating = vehicle_rating(vehicle);
    // Row 0 is the initial state; each later row describes the step that ends at its time.
    let mapped: Vec<MappedPoint> = (1..t.len())
        .map(|k| MappedPoint {
            time_s: t[k],
            duration_s: t[k] - t[k - 1],
            ..map_point(bench, factors, &rating, w[k], tq[k])
        })
        .collect();
    let duration_s = mapped.iter().fold(0.0, |a, p| a + p.duration_s);
    let overload: Vec<MappedPoint> = mapped.iter().filter(|p| p.overload).copied().collect();
    // Folded from +0.0: an empty `sum()` of f64 is −0.0.
    let time_outside_envelope_s = overload.iter().fold(0.0, |a, p| a + p.duration_s);
    let fold = |f: fn(&MappedPoint) -> f64, init: f64, pick: fn(f64, f64) -> f64| {
        mapped.iter().map(f).fold(init, pick)
    };
    let tau_max = bench.rating.max_torque_nm;
    let points = mapped.len();
    Ok(CycleScaling {
        cycle: cycle.name().to_owned(),
        points,
        duration_s,
        points_outside_envelope: overload.len(),
        points_outside_envelope_fraction: if points == 0 {
            0.0
        } else {
            overload.len() as f64 / points as f64
        },
        time_outside_envelope_s,
        time_outside_envelope_fraction: if duration_s > 0.0 {
            time_outside_envelope_s / duration_s
        } else {
            0.0
        },
        max_pi1: fold(|p| p.pi1, 0.0, f64::max),
        max_pi2: fold(|p| p.pi2, 0.0, f64::max),
        min_pi2: fold(|p| p.pi2, 0.0, f64::min),
        min_margin_pi2: mapped
            .iter()
            .map(|p| (p.bench_limit_nm - p.bench_electromagnetic_torque_nm.abs()) / tau_max)
            .fold(f64::INFINITY, f64::min),
        overload,
        mapped,
    })
}

/// The whole scaling study: factors, ratings, envelopes and the cycles mapped.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Scaling {
    /// The vehicle's name.
    pub vehicle: String,
    /// The bench's name.
    pub bench: String,
    /// The scale factors.
    #[serde(flatten)]
    pub factors: ScaleFactors,
    /// The vehicle motor's ratings.
    pub vehicle_rating: Rating,
    /// The bench motor's ratings without friction.
    pub bench_rating: Rating,
    /// The bench motor's ratings with friction.
    pub bench_with_friction: WithFriction,
    /// Both envelopes, normalised (not serialised: the plot's data).
    #[serde(skip)]
    pub envelopes: Envelopes,
    /// Each cycle mapped.
    pub cycles: Vec<CycleScaling>,
    /// Over all cycles: overload steps over all steps.
    pub points_outside_envelope_fraction: f64,
    /// Over all cycles: overload time over all time.
    pub time_outside_envelope_fraction: f64,
}

/// Scales `vehicle`'s motor onto `bench` and maps each of `cycles`.
pub fn scale(vehicle: &Vehicle, bench: &XilBench, cycles: &[DriveCycle]) -> Result<Scaling, ParamError> {
    let vehicle_rating = vehicle_rating(vehicle);
    let factors = ScaleFactors::new(&vehicle_rating, &bench.rating);
    let cycles: Vec<CycleScaling> =
        cycles.iter().map(|c| map_cycle(vehicle, bench, &factors, c)).collect::<Result<_, _>>()?;
    let points: usize = cycles.iter().map(|c| c.points).sum();
    let outside: usize = cycles.iter().map(|c| c.points_outside_envelope).sum();
    let duration = cycles.iter().fold(0.0, |a, c| a + c.duration_s);
    let time_outside = cycles.iter().fold(0.0, |a, c| a + c.time_outside_envelope_s);
    Ok(Scaling {
        vehicle: vehicle.name.clone(),
        bench: bench.name.clone(),
        factors,
        vehicle_rating,
        bench_rating: bench.rating,
        bench_with_friction: WithFriction::of(bench),
        envelopes: Envelopes::sample(vehicle, bench, 200),
        cycles,
        points_outside_envelope_fraction: if points == 0 { 0.0 } else { outside as f64 / points as f64 },
        time_outside_envelope_fraction: if duration > 0.0 { time_outside / duration } else { 0.0 },
    })
}
