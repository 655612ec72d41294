//! Gradeability: the steepest grade held at a steady speed — exact in θ, not small-angle.
//!
//! ```text
//! F_max(v, θ) = m·g·(sin θ + C_rr·cos θ) + ½·ρ·C_d·A·v²     (000 eq. 14 at a_x = 0, eq. 17–18;
//!                                                            002 eq. 1–3)
//! ```
//!
//! With `F' = F_max − F_D` and a force limit independent of θ the closed form is
//! `θ = asin(F'/(m·g·√(1 + C_rr²))) − atan(C_rr)`; here the road load is taken in the vehicle's own
//! form (coast-down `f0·cos θ`, FASTSim's small-angle option, wind) and the force limit may fall
//! with `cos θ` (adhesion), so θ is the root of `F_max(v, θ) − F_road(v, θ)` on `[0, 45°]`
//! (`numeric::root`), its end on the side where the force suffices. The grade is reported as
//! `100·tan θ` percent. At `v = 0` the load is the breakaway force `μ_s·m·g·cos θ + m·g·sin θ`
//! (static friction, 000) — the grade the vehicle can start off on.

use super::force::max_wheel_force;
use crate::battery::PackState;
use crate::numeric::root::find_root;
use crate::sim::Limits;
use crate::vehicle::Vehicle;

/// The steepest grade the search reports, rad (45°, 100 %).
pub const MAX_GRADE_RAD: f64 = std::f64::consts::FRAC_PI_4;

/// A gradeability figure.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gradeability {
    /// Speed, m/s.
    pub speed_mps: f64,
    /// Steepest grade held, rad; `None` when even the flat road is too much at this speed.
    pub grade_rad: Option<f64>,
    /// The grade is at least [`MAX_GRADE_RAD`] (the search's end).
    pub at_search_limit: bool,
    /// What bounds the force there.
    pub limits: Limits,
}

impl Gradeability {
    /// The grade in percent (`100·tan θ`).
    pub fn grade_pct(&self) -> Option<f64> {
        self.grade_rad.map(|t| 100.0 * t.tan())
    }
}

/// The steepest grade held at `speed_mps` with the battery at `battery` and auxiliaries drawing
/// `p_aux_w`.
pub fn gradeability(veh: &Vehicle, battery: &PackState, p_aux_w: f64, speed_mps: f64) -> Gradeability {
    let excess = |theta: f64| {
        let f = max_wheel_force(veh, battery, p_aux_w, speed_mps, theta).force_n;
        let load = if speed_mps > 0.0 {
            veh.road_load.forces(speed_mps, theta).total_n()
        } else {
            veh.road_load.breakaway_force_n(theta)
        };
        f - load
    };
    let limits = |theta: f64| max_wheel_force(veh, battery, p_aux_w, speed_mps, theta).limits;
    let out =
        |grade_rad, at_search_limit, l| Gradeability { speed_mps, grade_rad, at_search_limit, limits: l };
    if excess(0.0) < 0.0 {
        return out(None, false, limits(0.0));
    }
    if excess(MAX_GRADE_RAD) >= 0.0 {
        return out(Some(MAX_GRADE_RAD), true, limits(MAX_GRADE_RAD));
    }
    let theta = find_root(excess, MAX_GRADE_RAD, 0.0);
    out(Some(theta), false, limits(theta))
}
