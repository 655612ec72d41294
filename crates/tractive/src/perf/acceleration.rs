//! Acceleration times at full throttle on the flat, by a forward simulation on the
//! quasi-static envelope.
//!
//! The quasi-static simulator (`sim::QuasiStatic`) is stepped from standstill towards a speed
//! it cannot reach; each step then delivers the highest end speed the powertrain allows
//! (`sim/step.rs`: the bisection when a limit binds), so the speed obeys
//!
//! ```text
//! m_e·(v₁ − v₀)/Δt = F_max(v̄) − F_road(v̄),   v̄ = (v₀ + v₁)/2      (000 eq. 15–16 at full torque)
//! ```
//!
//! — the implicit midpoint rule on `m_e·dv/dt = F_max(v) − F_road(v)`, second order in `Δt`,
//! with the breakaway test from standstill (000's static friction), the battery's state falling
//! step by step and every limit of the step (motor envelope, battery, adhesion). The time a speed
//! is first reached is interpolated linearly within its step.
//!
//! **Why the quasi-static envelope, not the dynamic mode:** the same force limit `F_max(v)` gives
//! the top speed and the gradeability ([`super::force`]), so the three figures agree with each
//! other and with `tractive run`'s quasi-static mode; it is deterministic and fast (a 0–50 km/h
//! time costs milliseconds, which `optimize` needs for hundreds of evaluations). The dynamic mode
//! adds the current loops' millisecond transients and a driver's throttle law, which move a
//! several-second acceleration time little; it does not model a "full throttle" request
//! separately from its driver (`tractive run --mode dynamic` on a step cycle gives that figure).

use crate::params::ParamError;
use crate::sim::QuasiStatic;
use crate::vehicle::Vehicle;

/// The step of the acceleration run, s.
pub const STEP_S: f64 = 0.02;
/// The longest acceleration run, s; a speed not reached by then is reported as not reached.
pub const MAX_TIME_S: f64 = 300.0;

/// One acceleration time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AccelerationTime {
    /// Start speed, m/s.
    pub from_mps: f64,
    /// End speed, m/s.
    pub to_mps: f64,
    /// Time from `from` to `to`, s; `None` when `to` is not reached within [`MAX_TIME_S`] or
    /// lies at or above `top_speed_mps`.
    pub time_s: Option<f64>,
}

/// The full-throttle times for each `(from, to)` pair (m/s), one run from standstill; speeds
/// at or above `top_speed_mps` are not attempted.
pub fn acceleration_times(
    veh: &Vehicle,
    soc0: Option<f64>,
    pairs: &[(f64, f64)],
    top_speed_mps: f64,
) -> Result<Vec<AccelerationTime>, ParamError> {
    let reachable = |v: f64| v < top_speed_mps;
    let v_goal = pairs.iter().flat_map(|&(a, b)| [a, b]).filter(|&v| reachable(v)).fold(0.0, f64::max);
    // The speed the run asks for: beyond reach, so every step is at full force.
    let v_ask = 2.0 * top_speed_mps + 10.0;
    // Times at which each speed of interest was first reached, s.
    let mut marks: Vec<(f64, Option<f64>)> =
        pairs.iter().flat_map(|&(a, b)| [a, b]).map(|v| (v, (v <= 0.0).then_some(0.0))).collect();
    if v_goal > 0.0 {
        let mut sim = QuasiStatic::new(veh.clone(), soc0)?;
        let (mut t, mut v) = (0.0, 0.0);
        while t < MAX_TIME_S && v < v_goal {
            let rec = sim.step(v_ask, 0.0, STEP_S);
            if sim.state().stats.battery_empty_at_s.is_some() {
                break;
            }
            let v1 = rec.speed_mps;
            for (target, at) in marks.iter_mut() {
                if at.is_none() && v1 >= *target && v1 > v {
                    *at = Some(t + STEP_S * (*target - v) / (v1 - v));
                }
            }
            t += STEP_S;
            v = v1;
        }
    }
    let at = |speed: f64| marks.iter().find(|(s, _)| *s == speed).and_then(|(_, t)| *t);
    Ok(pairs
        .iter()
        .map(|&(from, to)| AccelerationTime {
            from_mps: from,
            to_mps: to,
            time_s: match (reachable(to), at(from), at(to)) {
                (true, Some(a), Some(b)) => Some(b - a),
                _ => None,
            },
        })
        .collect())
}
