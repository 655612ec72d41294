//! A vehicle's wheel standing on a roller (002 §3.1: the driven wheel of ELBA on the rig's two
//! rollers): the tyre's rolling resistance at the contact, and either no slip (the default) or a
//! traction-vs-slip force law.
//!
//! Surface speeds `v_w = ω_w·r_w` (wheel) and `v_r = ω_r·r_r` (roller).
//!
//! - **No slip** (rigid): `v_w = v_r`, so the wheel turns at `ω_w = ω_r·r_r/r_w` and is no node of
//!   its own. The plant merges it into the roller ([`crate::plant::PlantBuilder::wheel_on_roller`]):
//!   the wheel side's inertia `J_w` joins the roller's as `J_w·(r_r/r_w)²`, a torque `T` at the
//!   wheel reaches the roller as `T·r_r/r_w`, and a drive on the wheel through gear `N` turns at
//!   `ω_d = N·ω_r·r_r/r_w`.
//! - **Slip** ([`SlipLaw`], state-free): wheel and roller are two nodes, joined by the traction
//!   force `F(s)` with the slip `s = (v_w − v_r)/max(|v_w|, |v_r|, v_0)`:
//!
//!   `F = F_n·clamp(k·s, −μ, μ)`
//!
//!   linear with the slip stiffness `k` (traction coefficient per unit slip) up to the adhesion
//!   limit `μ`, then sliding at `μ·F_n`; `v_0` keeps the slip finite at standstill. `−F·r_w` acts
//!   on the wheel, `+F·r_r` on the roller; the slip loss `F·(v_w − v_r) ≥ 0`.
//!
//! Rolling resistance at the contact: `F_rr = sign(v)·(c0 + c1·|v|)` at the tyre's surface speed
//! (the roller's when rigid, the wheel's with slip), the sign faded in over `SIGN_BAND_MPS`
//! (the contact, unlike a vehicle, may turn backwards). It opposes the tyre's rolling: on the roller
//! when rigid (`−F_rr·r_r`), on the wheel with slip (`−F_rr·r_w`); the loss `F_rr·v`.
//! Assumptions: a flat-road tyre law on a curved roller (002 §3.5 takes the wheel's own rolling
//! resistance from the contact as on the road); no tyre compliance beyond the slip law.

use crate::params::{self, ParamError};

/// The band over which the rolling resistance's sign fades in, m/s.
pub const SIGN_BAND_MPS: f64 = 0.01;

/// The traction law of a slipping contact (module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SlipLaw {
    /// `F_n`, the wheel load on the roller, N (> 0).
    pub normal_force_n: f64,
    /// `k`, traction coefficient per unit slip (> 0; a tyre's longitudinal stiffness over `F_n`,
    /// typically 10–30).
    pub slip_stiffness: f64,
    /// `μ`, the adhesion limit (> 0).
    pub adhesion_coefficient: f64,
    /// `v_0`, m/s (> 0).
    pub speed_floor_mps: f64,
}

impl SlipLaw {
    /// Validates the law; `field` names its keys in errors.
    pub fn new(
        field: &str,
        normal_force_n: f64,
        slip_stiffness: f64,
        adhesion_coefficient: f64,
        speed_floor_mps: f64,
    ) -> Result<Self, ParamError> {
        let key = |k: &str| format!("{field}.{k}");
        Ok(Self {
            normal_force_n: params::within(&key("normal_force_n"), normal_force_n, 1e-6, 1e7)?,
            slip_stiffness: params::within(&key("slip_stiffness"), slip_stiffness, 1e-6, 1e4)?,
            adhesion_coefficient: params::within(
                &key("adhesion_coefficient"),
                adhesion_coefficient,
                1e-6,
                10.0,
            )?,
            speed_floor_mps: params::within(&key("speed_floor_mps"), speed_floor_mps, 1e-6, 100.0)?,
        })
    }

    /// The slip `s` at surface speeds `v_w`, `v_r` (m/s).
    #[inline]
    pub fn slip(&self, wheel_mps: f64, roller_mps: f64) -> f64 {
        (wheel_mps - roller_mps) / wheel_mps.abs().max(roller_mps.abs()).max(self.speed_floor_mps)
    }

    /// The traction force the wheel puts on the roller, N.
    #[inline]
    pub fn force_n(&self, wheel_mps: f64, roller_mps: f64) -> f64 {
        let mu = self.adhesion_coefficient;
        self.normal_force_n * (self.slip_stiffness * self.slip(wheel_mps, roller_mps)).clamp(-mu, mu)
    }
}

/// A wheel on a roller (module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WheelOnRoller {
    /// `r_w`, m (> 0).
    pub wheel_radius_m: f64,
    /// `r_r`, m (> 0).
    pub roller_radius_m: f64,
    /// `J_w`, the inertia turning with the wheel, at the wheel, kg·m² (> 0 with slip, ≥ 0 rigid):
    /// the wheel and, where the vehicle's drive sits on it, its driveline and rotor reflected.
    pub wheel_inertia_kgm2: f64,
    /// `[c0 N, c1 N·s/m]` of the tyre's rolling resistance, each ≥ 0.
    pub rolling: [f64; 2],
    /// The slip law (`None`: no slip).
    pub slip: Option<SlipLaw>,
}

impl WheelOnRoller {
    /// Validates the contact; `field` names its keys in errors.
    pub fn new(
        field: &str,
        wheel_radius_m: f64,
        roller_radius_m: f64,
        wheel_inertia_kgm2: f64,
        rolling: [f64; 2],
        slip: Option<SlipLaw>,
    ) -> Result<Self, ParamError> {
        let key = |k: &str| format!("{field}.{k}");
        let min_inertia = if slip.is_some() { 1e-9 } else { 0.0 };
        Ok(Self {
            wheel_radius_m: params::within(&key("wheel_radius_m"), wheel_radius_m, 1e-3, 10.0)?,
            roller_radius_m: params::within(&key("roller_radius_m"), roller_radius_m, 1e-3, 10.0)?,
            wheel_inertia_kgm2: params::within(
                &key("wheel_inertia_kgm2"),
                wheel_inertia_kgm2,
                min_inertia,
                1e5,
            )?,
            rolling: [
                params::within(&key("rolling[0]"), rolling[0], 0.0, 1e6)?,
                params::within(&key("rolling[1]"), rolling[1], 0.0, 1e6)?,
            ],
            slip,
        })
    }

    /// `r_r/r_w`: wheel speed per roller speed without slip.
    #[inline]
    pub fn ratio(&self) -> f64 {
        self.roller_radius_m / self.wheel_radius_m
    }

    /// The rolling resistance at surface speed `v` (m/s), N, opposing positive motion.
    #[inline]
    pub fn rolling_force_n(&self, speed_mps: f64) -> f64 {
        let s = speed_mps / SIGN_BAND_MPS;
        let sign = if s.abs() >= 19.0 { s.signum() } else { s.tanh() };
        sign * self.rolling[0] + self.rolling[1] * speed_mps
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_slip_law_is_linear_then_slides() {
        let law = SlipLaw::new("contact.slip", 500.0, 20.0, 0.8, 0.1).unwrap();
        // 2 % slip at 10 m/s: 500·20·0.02 = 200 N.
        assert!((law.slip(10.0, 9.8) - 0.02).abs() < 1e-12);
        assert!((law.force_n(10.0, 9.8) - 200.0).abs() < 1e-9);
        // 10 % slip saturates at μ·F_n = 400 N; braking the other way.
        assert!((law.force_n(10.0, 9.0) - 400.0).abs() < 1e-9);
        assert!((law.force_n(9.0, 10.0) + 400.0).abs() < 1e-9);
        // At standstill the floor keeps it finite: 0.001 m/s over 0.1 m/s.
        assert!((law.force_n(0.001, 0.0) - 500.0 * 20.0 * 0.01).abs() < 1e-9);
        // No slip, no force.
        assert_eq!(law.force_n(3.0, 3.0), 0.0);
    }

    #[test]
    fn rolling_resistance_opposes_either_direction() {
        let c = WheelOnRoller::new("contact", 0.28, 0.0665, 0.1, [3.0, 0.5], None).unwrap();
        assert!((c.rolling_force_n(2.0) - 4.0).abs() < 1e-12);
        assert!((c.rolling_force_n(-2.0) + 4.0).abs() < 1e-12);
        assert_eq!(c.rolling_force_n(0.0), 0.0);
        assert!((c.ratio() - 0.0665 / 0.28).abs() < 1e-15);
        let e = WheelOnRoller::new(
            "contact",
            0.28,
            0.0665,
            0.0,
            [0.0; 2],
            Some(SlipLaw::new("contact.slip", 1.0, 1.0, 1.0, 0.1).unwrap()),
        )
        .unwrap_err();
        assert_eq!(e.field(), "contact.wheel_inertia_kgm2");
    }
}
