//! Road load: rolling resistance, aerodynamic drag and grade force.
//!
//! Physical form (002 eq. 1–3, 003 eq. 9–11, 004 eq. 4):
//! - rolling `F_R = C_rr(v)·m·g·cos θ`, with `C_rr` constant or `C_rr = a + b·v` (004 eq. 4);
//! - drag `F_D = ½·ρ·C_d·A·(v + v_w)·|v + v_w|` with head wind `v_w`;
//! - grade `F_G = m·g·sin θ`, θ positive uphill (`grade_force = "exact"`, the default), or
//!   FASTSim's small-angle form `F_G = m·g·G` with `G = tan θ` the grade as a fraction, and
//!   `cos θ ≈ 1` in the rolling term (`grade_force = "small_angle"`, [`GradeForce`]): at 10 %
//!   the grade force is 0.5 % higher than the exact one (`1/cos(atan 0.1) = 1.005`), at 30 % 4.4 %.
//!
//! Coast-down form, as test labs publish it: `F = f0 + f1·v + f2·v²` on the flat without wind.
//! Here `f0` is scaled by `cos θ` (it is mostly rolling resistance) and `f2·v²` becomes
//! `f2·(v + v_w)·|v + v_w|`; the grade force is added as above.
//!
//! Rolling resistance acts only while the vehicle moves (`v > 0`); at standstill the optional
//! static-friction coefficient (000) sets a breakaway force `μ_s·m·g·cos θ` the powertrain must
//! exceed to move off. Static friction does no work, so it appears in no energy term.

use serde::{Deserialize, Serialize};

use super::environment::Environment;
use crate::params::{self, ParamError};

/// `[road_load]` in the vehicle file.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(tag = "model", rename_all = "snake_case", deny_unknown_fields)]
pub enum RoadLoadConfig {
    /// Rolling resistance and drag from physical coefficients.
    Physical {
        /// Drag coefficient C_d.
        drag_coefficient: f64,
        /// Frontal area A, m².
        frontal_area_m2: f64,
        /// Static-friction (breakaway) coefficient μ_s, optional.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        static_friction_coefficient: Option<f64>,
        /// Rolling-resistance law.
        rolling: RollingConfig,
        /// The grade-force form (default exact).
        #[serde(default, skip_serializing_if = "GradeForce::is_exact")]
        grade_force: GradeForce,
    },
    /// `F = f0 + f1·v + f2·v²` from a coast-down test.
    CoastDown {
        /// Constant term, N.
        f0_n: f64,
        /// Linear term, N/(m/s).
        f1_n_per_mps: f64,
        /// Quadratic term, N/(m/s)².
        f2_n_per_mps2: f64,
        /// The grade-force form (default exact).
        #[serde(default, skip_serializing_if = "GradeForce::is_exact")]
        grade_force: GradeForce,
    },
}

/// How the grade enters the road load (`road_load.grade_force`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum GradeForce {
    /// `F_G = m·g·sin θ`, rolling `·cos θ` (θ = atan G).
    #[default]
    Exact,
    /// FASTSim's form: `F_G = m·g·G` with `G = tan θ`, rolling `·1`.
    SmallAngle,
}

impl GradeForce {
    /// Whether this is the default form (for serialising presets unchanged).
    pub fn is_exact(&self) -> bool {
        *self == Self::Exact
    }

    /// The `(sin θ, cos θ)` factors the road load uses for a grade θ (rad) in this form.
    #[inline]
    pub fn factors(self, grade_rad: f64) -> (f64, f64) {
        match self {
            Self::Exact => grade_sin_cos(grade_rad),
            Self::SmallAngle if grade_rad == 0.0 => (0.0, 1.0),
            Self::SmallAngle => (grade_rad.tan(), 1.0),
        }
    }
}

/// `[road_load.rolling]`.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(tag = "model", rename_all = "snake_case", deny_unknown_fields)]
pub enum RollingConfig {
    /// Constant C_rr.
    Constant {
        /// C_rr.
        coefficient: f64,
    },
    /// `C_rr = a + b·v` (004 eq. 4).
    SpeedLinear {
        /// Constant part of C_rr.
        a: f64,
        /// Speed coefficient, s/m.
        b_s_per_m: f64,
    },
}

/// The road-load forces at one operating point, N. Each is positive when it opposes motion.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct RoadForces {
    /// Rolling resistance, N.
    pub rolling_n: f64,
    /// Aerodynamic drag, N (negative with a tail wind faster than the vehicle).
    pub aero_n: f64,
    /// Grade force, N (negative downhill).
    pub grade_n: f64,
}

impl RoadForces {
    /// The sum of the three.
    #[inline]
    pub fn total_n(&self) -> f64 {
        self.rolling_n + self.aero_n + self.grade_n
    }
}

/// `(sin θ, cos θ)` of a grade θ (rad): exactly `(0, 1)` on the flat road most cycles are, with no
/// trigonometry there.
#[inline]
pub fn grade_sin_cos(grade_rad: f64) -> (f64, f64) {
    if grade_rad == 0.0 { (0.0, 1.0) } else { grade_rad.sin_cos() }
}

/// Validated road-load model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RoadLoad {
    /// `f0` (or `C_rr0·m·g`), N on the flat.
    f0_n: f64,
    /// Linear term, N/(m/s), on the flat.
    f1_n_per_mps: f64,
    /// Quadratic (aero) term, N/(m/s)²: `½ρC_dA` or the coast-down `f2`.
    f2_n_per_mps2: f64,
    /// `m·g`, N.
    weight_n: f64,
    /// Breakaway force on the flat, N (0 when not modelled).
    breakaway_n: f64,
    /// Head wind, m/s.
    wind_mps: f64,
    /// The grade-force form.
    grade_force: GradeForce,
}

impl RoadLoad {
    /// Validates `[road_load]` for a vehicle of test mass `mass_kg`.
    pub fn from_config(c: &RoadLoadConfig, mass_kg: f64, env: &Environment) -> Result<Self, ParamError> {
        let weight_n = mass_kg * env.gravity_mps2;
        let (f0, f1, f2, breakaway) = match c {
            RoadLoadConfig::Physical {
                drag_coefficient,
                frontal_area_m2,
                static_friction_coefficient,
                rolling,
                ..
            } => {
                let cd = params::non_negative("road_load.drag_coefficient", *drag_coefficient)?;
                let a = params::non_negative("road_load.frontal_area_m2", *frontal_area_m2)?;
                let (c0, c1) = match rolling {
                    RollingConfig::Constant { coefficient } => {
                        (params::within("road_load.rolling.coefficient", *coefficient, 0.0, 1.0)?, 0.0)
                    }
                    RollingConfig::SpeedLinear { a, b_s_per_m } => (
                        params::within("road_load.rolling.a", *a, 0.0, 1.0)?,
                        params::within("road_load.rolling.b_s_per_m", *b_s_per_m, 0.0, 0.1)?,
                    ),
                };
                let mu_s = match static_friction_coefficient {
                    Some(mu) => params::within("road_load.static_friction_coefficient", *mu, 0.0, 2.0)?,
                    None => 0.0,
                };
                (c0 * weight_n, c1 * weight_n, 0.5 * env.air_density_kg_m3 * cd * a, mu_s * weight_n)
            }
            RoadLoadConfig::CoastDown { f0_n, f1_n_per_mps, f2_n_per_mps2, .. } => (
                params::non_negative("road_load.f0_n", *f0_n)?,
                params::non_negative("road_load.f1_n_per_mps", *f1_n_per_mps)?,
                params::non_negative("road_load.f2_n_per_mps2", *f2_n_per_mps2)?,
                0.0,
            ),
        };
        Ok(Self {
            f0_n: f0,
            f1_n_per_mps: f1,
            f2_n_per_mps2: f2,
            weight_n,
            breakaway_n: breakaway,
            wind_mps: env.wind_speed_mps,
            grade_force: match c {
                RoadLoadConfig::Physical { grade_force, .. }
                | RoadLoadConfig::CoastDown { grade_force, .. } => *grade_force,
            },
        })
    }

    /// The `(sin θ, cos θ)` factors of grade θ (rad) in this road load's grade-force form
    /// ([`GradeForce::factors`]), for [`Self::forces_on`] and [`Self::breakaway_force_on`].
    #[inline]
    pub fn grade_factors(&self, grade_rad: f64) -> (f64, f64) {
        self.grade_force.factors(grade_rad)
    }

    /// The road-load forces at speed `v` (m/s, ≥ 0) on grade `θ` (rad).
    #[inline]
    pub fn forces(&self, speed_mps: f64, grade_rad: f64) -> RoadForces {
        self.forces_on(speed_mps, self.grade_factors(grade_rad))
    }

    /// As [`Self::forces`], with the grade given as `(sin θ, cos θ)` (held over a step, so the
    /// trigonometry runs once per step, not once per integrator stage).
    #[inline]
    pub fn forces_on(&self, speed_mps: f64, grade_sin_cos: (f64, f64)) -> RoadForces {
        let (sin, cos) = grade_sin_cos;
        let grade_n = self.weight_n * sin;
        if speed_mps <= 0.0 {
            return RoadForces { rolling_n: 0.0, aero_n: 0.0, grade_n };
        }
        let w = speed_mps + self.wind_mps;
        RoadForces {
            rolling_n: (self.f0_n + self.f1_n_per_mps * speed_mps) * cos,
            aero_n: self.f2_n_per_mps2 * w * w.abs(),
            grade_n,
        }
    }

    /// The force the powertrain must exceed to move off from standstill on grade `θ`: static
    /// friction plus the grade force, N. Zero when no static friction is modelled and the road is
    /// flat or downhill.
    #[inline]
    pub fn breakaway_force_n(&self, grade_rad: f64) -> f64 {
        self.breakaway_force_on(self.grade_factors(grade_rad))
    }

    /// As [`Self::breakaway_force_n`], with the grade given as `(sin θ, cos θ)`.
    #[inline]
    pub fn breakaway_force_on(&self, grade_sin_cos: (f64, f64)) -> f64 {
        let (sin, cos) = grade_sin_cos;
        (self.breakaway_n * cos + self.weight_n * sin).max(0.0)
    }

    /// The quadratic (aerodynamic) coefficient, N/(m/s)².
    pub fn f2_n_per_mps2(&self) -> f64 {
        self.f2_n_per_mps2
    }

    /// The flat-road coast-down equivalent `(f0, f1, f2)` without wind.
    pub fn coast_down_coefficients(&self) -> (f64, f64, f64) {
        (self.f0_n, self.f1_n_per_mps, self.f2_n_per_mps2)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn env(wind: f64) -> Environment {
        Environment { air_density_kg_m3: 1.2, gravity_mps2: 9.81, wind_speed_mps: wind }
    }

    fn physical(rolling: RollingConfig) -> RoadLoadConfig {
        RoadLoadConfig::Physical {
            drag_coefficient: 0.5,
            frontal_area_m2: 0.7,
            static_friction_coefficient: Some(0.025),
            rolling,
            grade_force: GradeForce::Exact,
        }
    }

    #[test]
    fn physical_forces_match_hand_calculation() {
        let rl = RoadLoad::from_config(
            &physical(RollingConfig::Constant { coefficient: 0.015 }),
            270.0,
            &env(0.0),
        )
        .unwrap();
        let th = 0.05_f64.atan();
        let f = rl.forces(10.0, th);
        assert!((f.rolling_n - 0.015 * 270.0 * 9.81 * th.cos()).abs() < 1e-12);
        assert!((f.aero_n - 0.5 * 1.2 * 0.5 * 0.7 * 100.0).abs() < 1e-12);
        assert!((f.grade_n - 270.0 * 9.81 * th.sin()).abs() < 1e-12);
        assert_eq!(rl.forces(0.0, 0.0).total_n(), 0.0);
        assert!((rl.breakaway_force_n(0.0) - 0.025 * 270.0 * 9.81).abs() < 1e-12);
    }

    #[test]
    fn head_wind_adds_and_strong_tail_wind_pushes() {
        let cfg = physical(RollingConfig::SpeedLinear { a: 0.01, b_s_per_m: 0.001 });
        let head = RoadLoad::from_config(&cfg, 1000.0, &env(5.0)).unwrap().forces(10.0, 0.0);
        assert!((head.aero_n - 0.21 * 225.0).abs() < 1e-12);
        assert!((head.rolling_n - (0.01 + 0.001 * 10.0) * 9810.0).abs() < 1e-9);
        let tail = RoadLoad::from_config(&cfg, 1000.0, &env(-15.0)).unwrap().forces(10.0, 0.0);
        assert!((tail.aero_n + 0.21 * 25.0).abs() < 1e-12);
    }

    #[test]
    fn coast_down_form_is_f0_f1_f2() {
        let cfg = RoadLoadConfig::CoastDown {
            f0_n: 100.0,
            f1_n_per_mps: 2.0,
            f2_n_per_mps2: 0.4,
            grade_force: GradeForce::Exact,
        };
        let f = RoadLoad::from_config(&cfg, 1500.0, &env(0.0)).unwrap().forces(20.0, 0.0);
        assert!((f.total_n() - (100.0 + 40.0 + 160.0)).abs() < 1e-12);
    }

    #[test]
    fn small_angle_grade_is_m_g_grade() {
        let cfg = RoadLoadConfig::CoastDown {
            f0_n: 100.0,
            f1_n_per_mps: 0.0,
            f2_n_per_mps2: 0.0,
            grade_force: GradeForce::SmallAngle,
        };
        let rl = RoadLoad::from_config(&cfg, 1500.0, &env(0.0)).unwrap();
        // A 10 % grade: F_G = m·g·0.10 exactly, and f0 not scaled by cos θ.
        let f = rl.forces(20.0, 0.1_f64.atan());
        assert!((f.grade_n - 1500.0 * 9.81 * 0.10).abs() < 1e-9, "{}", f.grade_n);
        assert!((f.rolling_n - 100.0).abs() < 1e-12);
        // The exact form gives m·g·0.1/√1.01, 0.5 % less.
        let exact = RoadLoad::from_config(
            &RoadLoadConfig::CoastDown {
                f0_n: 100.0,
                f1_n_per_mps: 0.0,
                f2_n_per_mps2: 0.0,
                grade_force: GradeForce::Exact,
            },
            1500.0,
            &env(0.0),
        )
        .unwrap()
        .forces(20.0, 0.1_f64.atan());
        assert!((exact.grade_n - 1500.0 * 9.81 * 0.1 / 1.01_f64.sqrt()).abs() < 1e-9);
        // On the flat both are exactly zero.
        assert_eq!(rl.forces(20.0, 0.0).grade_n, 0.0);
    }
}
