//! Top speed on the flat: the lowest speed at which the most wheel force ([`super::force`])
//! no longer exceeds the road load, or the motor's top speed if the force still does there.
//!
//! ```text
//! g(v) = F_max(v) − [C_rr·m·g + ½·ρ·C_d·A·v²]        (000 eq. 14 at a_x = 0, θ = 0; eq. 17–18)
//! v_top = min{ v : g(v) = 0 }  or  ω_max·r_w/N  when g(ω_max·r_w/N) ≥ 0
//! ```
//!
//! (the road load in the vehicle's own form, `vehicle/road_load.rs`: coast-down `f0 + f1·v +
//! f2·v²`, wind). The first crossing from standstill up is bracketed by a geometric scan and
//! found by `numeric::root` to rounding; the end returned is the one where the force still
//! suffices, so the vehicle holds `v_top` on the quasi-static step unflagged.

use super::force::{TractionLimit, max_wheel_force};
use crate::battery::PackState;
use crate::numeric::root::{find_root, first_sign_change};
use crate::sim::Limits;
use crate::vehicle::Vehicle;

/// A top speed and what bounds it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TopSpeed {
    /// Top speed, m/s (0 when the vehicle cannot hold even a crawl).
    pub speed_mps: f64,
    /// What bounds it (`MOTOR_SPEED` at the motor's top speed; else the force limit's bits).
    pub limits: Limits,
}

/// The top speed on the flat with the battery at `battery` and auxiliaries drawing `p_aux_w`.
pub fn top_speed(veh: &Vehicle, battery: &PackState, p_aux_w: f64) -> TopSpeed {
    let excess = |v: f64| {
        let TractionLimit { force_n, .. } = max_wheel_force(veh, battery, p_aux_w, v, 0.0);
        force_n - veh.road_load.forces(v, 0.0).total_n()
    };
    let v_cap = veh.machine.max_speed_radps() * veh.body.wheel_radius_m / veh.driveline.gear_ratio;
    if excess(v_cap) >= 0.0 {
        return TopSpeed { speed_mps: v_cap, limits: Limits::MOTOR_SPEED };
    }
    const CRAWL_MPS: f64 = 1e-3;
    if excess(CRAWL_MPS) < 0.0 {
        return TopSpeed {
            speed_mps: 0.0,
            limits: max_wheel_force(veh, battery, p_aux_w, CRAWL_MPS, 0.0).limits,
        };
    }
    // A sign change exists between the crawl (excess ≥ 0) and v_cap (excess < 0).
    let (a, b) = first_sign_change(&excess, CRAWL_MPS, v_cap, 256).unwrap_or((CRAWL_MPS, v_cap));
    let v = find_root(excess, b, a);
    TopSpeed { speed_mps: v, limits: max_wheel_force(veh, battery, p_aux_w, v, 0.0).limits }
}
