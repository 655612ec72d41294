//! A permanent-magnet DC motor identified from whichever of its tests are given, in the order
//! 002 §4.1 runs them, each later test using what the earlier ones found:
//! locked rotor → R (steady segments) and L (transient) · back-EMF → K · steady states →
//! friction per direction (needs K, and R when the file has no current) · voltage step, current
//! step or coast-down → J (needs R, L, K and friction). A value not measured can be given
//! ([`Given`]); a given value has no uncertainty.

use serde::Serialize;

use super::back_emf::fit_back_emf;
use super::data::{SteadyOptions, TestData};
use super::error::FitError;
use super::friction::{FrictionInputs, fit_friction};
use super::inductance::{CircuitDrive, InductanceOptions, fit_inductance};
use super::inertia::{
    CurrentStepOptions, InertiaFit, MotorConstants, inertia_from_coast_down, inertia_from_current_step,
    inertia_from_voltage_step,
};
use super::resistance::fit_resistance;
use super::stats::Estimate;

/// The test files of a DC motor (each optional).
#[derive(Debug, Clone, Default)]
pub struct DcMotorTests {
    /// Locked rotor: `time_s, armature_voltage_v, armature_current_a` (R and L).
    pub locked_rotor: Option<TestData>,
    /// Back-EMF: `speed_radps|speed_rpm, armature_voltage_v` at zero current.
    pub back_emf: Option<TestData>,
    /// Steady states: one row per point, `speed_*` and `armature_current_a` (or `_voltage_v`).
    pub steady_state: Option<TestData>,
    /// Voltage step: `time_s, speed_*`, optional `armature_voltage_v`.
    pub step: Option<TestData>,
    /// Current step: `time_s, armature_current_a, speed_*`.
    pub current_step: Option<TestData>,
    /// Unpowered coast-down: `time_s, speed_*` (or the open-circuit `armature_voltage_v`).
    pub coast_down: Option<TestData>,
}

/// Values known beforehand (used where no test gives them).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Given {
    /// R, Ω.
    pub armature_resistance_ohm: Option<f64>,
    /// L, H.
    pub armature_inductance_h: Option<f64>,
    /// K, V·s/rad.
    pub flux_constant_v_s_per_rad: Option<f64>,
    /// T_c, N·m.
    pub coulomb_torque_nm: Option<f64>,
    /// d_m, N·m·s/rad.
    pub viscous_nm_s_per_rad: Option<f64>,
    /// J, kg·m².
    pub rotor_inertia_kgm2: Option<f64>,
}

/// Options of the whole identification.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DcMotorOptions {
    /// Steady-segment detection of the locked-rotor test.
    pub steady: SteadyOptions,
    /// How the inductance model is driven.
    pub drive: CircuitDrive,
    /// The current-step window.
    pub current_step: CurrentStepOptions,
}

impl Default for DcMotorOptions {
    fn default() -> Self {
        Self {
            steady: SteadyOptions::default(),
            drive: CircuitDrive::Voltage,
            current_step: CurrentStepOptions::default(),
        }
    }
}

/// One value of the machine file with where it came from.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Sourced {
    /// The value and its uncertainty.
    #[serde(flatten)]
    pub estimate: Estimate,
    /// `fit` or `given`.
    pub origin: &'static str,
    /// The file and method (`a.csv, steady segments V/I`), or `--armature-resistance-ohm`.
    pub source: String,
}

/// The identified machine under the vehicle file's key names.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct DcMotorFit {
    /// R, Ω.
    pub armature_resistance_ohm: Option<Sourced>,
    /// L, H.
    pub armature_inductance_h: Option<Sourced>,
    /// K, V·s/rad.
    pub flux_constant_v_s_per_rad: Option<Sourced>,
    /// J, kg·m².
    pub rotor_inertia_kgm2: Option<Sourced>,
    /// `[motor.friction]` keys.
    pub friction: FrictionKeys,
    /// Every inertia estimate made, in the order current step, voltage step, coast-down, each with
    /// the uncertainty of the constants it used (R, L, K, T_c, d_m) added to its own. The file
    /// takes the one with the smallest standard error. (002 §4.1.5 prefers its current step
    /// because its voltage source limited the current and biased the voltage-step τ; the current
    /// step's J = (K·i − T_c)/acc carries T_c's whole error, since K·i − T_c is small, so give
    /// only the current step to have it written.)
    pub inertia_estimates: Vec<Sourced>,
    /// NRMSE of the inductance fit, fraction.
    pub inductance_nrmse: Option<f64>,
}

/// `[motor.friction]`.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct FrictionKeys {
    /// T_c for ω > 0, N·m.
    pub coulomb_torque_nm: Option<Sourced>,
    /// d_m for ω > 0, N·m·s/rad.
    pub viscous_nm_s_per_rad: Option<Sourced>,
    /// T_c for ω < 0, N·m.
    pub reverse_coulomb_torque_nm: Option<Sourced>,
    /// d_m for ω < 0, N·m·s/rad.
    pub reverse_viscous_nm_s_per_rad: Option<Sourced>,
}

fn fitted(e: Estimate, source: String) -> Option<Sourced> {
    Some(Sourced { estimate: e, origin: "fit", source })
}

fn given(v: Option<f64>, flag: &str) -> Option<Sourced> {
    v.map(|v| Sourced { estimate: Estimate::given(v), origin: "given", source: flag.to_owned() })
}

fn need(v: &Option<Sourced>, key: &str, why: &str) -> Result<f64, FitError> {
    v.as_ref().map(|s| s.estimate.value).ok_or_else(|| {
        FitError::invalid(key, f64::NAN, format!("{why}: give the test that measures it or the value itself"))
    })
}

/// `fit`'s inertia with the uncertainty of the motor constants it used added to its own, to first
/// order: each constant with a standard error (`se`, 0 for a given one) is moved by ± that error,
/// the fit re-run on the same record, and the half-differences added in quadrature to the fit's
/// own standard error (the constants come from other, independent records). The interval keeps
/// the fit's degrees of freedom.
fn with_constants_uncertainty(
    fit: impl Fn(&MotorConstants) -> Result<InertiaFit, FitError>,
    m: &MotorConstants,
    se: &MotorConstants,
) -> Result<InertiaFit, FitError> {
    let mut j = fit(m)?;
    type Field = fn(&mut MotorConstants) -> &mut f64;
    let fields: [(Field, f64); 5] = [
        (|c| &mut c.armature_resistance_ohm, se.armature_resistance_ohm),
        (|c| &mut c.armature_inductance_h, se.armature_inductance_h),
        (|c| &mut c.flux_constant_v_s_per_rad, se.flux_constant_v_s_per_rad),
        (|c| &mut c.coulomb_torque_nm, se.coulomb_torque_nm),
        (|c| &mut c.viscous_nm_s_per_rad, se.viscous_nm_s_per_rad),
    ];
    let mut variance = j.rotor_inertia_kgm2.std_error.powi(2);
    for (field, sigma) in fields {
        if sigma <= 0.0 {
            continue;
        }
        let (mut up, mut down) = (*m, *m);
        *field(&mut up) += sigma;
        *field(&mut down) -= sigma;
        let half = 0.5 * (fit(&up)?.rotor_inertia_kgm2.value - fit(&down)?.rotor_inertia_kgm2.value);
        variance += half * half;
    }
    let e = j.rotor_inertia_kgm2;
    j.rotor_inertia_kgm2 = Estimate::new(e.value, variance.sqrt(), e.dof);
    Ok(j)
}

/// Runs every test given, in dependency order.
pub fn fit_dc_motor(tests: &DcMotorTests, g: &Given, opts: &DcMotorOptions) -> Result<DcMotorFit, FitError> {
    let mut out = DcMotorFit::default();
    if let Some(d) = &tests.locked_rotor {
        let r = fit_resistance(d, &opts.steady)?;
        out.armature_resistance_ohm = fitted(
            r.resistance_ohm,
            format!("{}: V/I on {} steady segments (002 §4.1.2)", d.file, r.segments),
        );
        let l = fit_inductance(
            d,
            &InductanceOptions {
                drive: opts.drive,
                fixed_resistance_ohm: Some(r.resistance_ohm.value),
                initial_inductance_h: g.armature_inductance_h,
            },
        )?;
        out.inductance_nrmse = Some(l.nrmse);
        out.armature_inductance_h = fitted(
            l.inductance_h,
            format!(
                "{}: R-L circuit simulated and fitted by Levenberg-Marquardt, NRMSE {:.3} % (002 §4.1.2)",
                d.file,
                100.0 * l.nrmse
            ),
        );
    } else {
        out.armature_resistance_ohm = given(g.armature_resistance_ohm, "--armature-resistance-ohm");
        out.armature_inductance_h = given(g.armature_inductance_h, "--armature-inductance-h");
    }
    out.flux_constant_v_s_per_rad = match &tests.back_emf {
        Some(d) => {
            let k = fit_back_emf(d)?;
            fitted(
                k.flux_constant_v_s_per_rad,
                format!("{}: V = K·ω through the origin, {} points (002 §4.1.3)", d.file, k.points),
            )
        }
        None => given(g.flux_constant_v_s_per_rad, "--flux-constant-v-s-per-rad"),
    };
    if let Some(d) = &tests.steady_state {
        let k =
            need(&out.flux_constant_v_s_per_rad, "flux_constant_v_s_per_rad", "the friction fit needs K")?;
        let r = out.armature_resistance_ohm.as_ref().map(|s| s.estimate.value);
        let f =
            fit_friction(d, &FrictionInputs { flux_constant_v_s_per_rad: k, armature_resistance_ohm: r })?;
        let src = |dir: &str, n: usize| {
            format!("{}: K·I = T_c + d_m·ω, {n} points {dir} (002 §4.1.4, eq. 15)", d.file)
        };
        out.friction.coulomb_torque_nm = fitted(f.forward.coulomb_torque_nm, src("ω > 0", f.forward.points));
        out.friction.viscous_nm_s_per_rad =
            fitted(f.forward.viscous_nm_s_per_rad, src("ω > 0", f.forward.points));
        if let Some(rev) = f.reverse {
            out.friction.reverse_coulomb_torque_nm = fitted(rev.coulomb_torque_nm, src("ω < 0", rev.points));
            out.friction.reverse_viscous_nm_s_per_rad =
                fitted(rev.viscous_nm_s_per_rad, src("ω < 0", rev.points));
        }
    } else {
        out.friction.coulomb_torque_nm = given(g.coulomb_torque_nm, "--coulomb-torque-nm");
        out.friction.viscous_nm_s_per_rad = given(g.viscous_nm_s_per_rad, "--viscous-nm-s-per-rad");
    }
    let any_inertia = tests.step.is_some() || tests.current_step.is_some() || tests.coast_down.is_some();
    if any_inertia {
        let why = "the inertia fits need it";
        let m = MotorConstants {
            armature_resistance_ohm: need(&out.armature_resistance_ohm, "armature_resistance_ohm", why)?,
            armature_inductance_h: out.armature_inductance_h.as_ref().map_or(0.0, |s| s.estimate.value),
            flux_constant_v_s_per_rad: need(
                &out.flux_constant_v_s_per_rad,
                "flux_constant_v_s_per_rad",
                why,
            )?,
            coulomb_torque_nm: need(&out.friction.coulomb_torque_nm, "friction.coulomb_torque_nm", why)?,
            viscous_nm_s_per_rad: need(
                &out.friction.viscous_nm_s_per_rad,
                "friction.viscous_nm_s_per_rad",
                why,
            )?,
        };
        let se_of = |v: &Option<Sourced>| v.as_ref().map_or(0.0, |s| s.estimate.std_error);
        let se = MotorConstants {
            armature_resistance_ohm: se_of(&out.armature_resistance_ohm),
            armature_inductance_h: se_of(&out.armature_inductance_h),
            flux_constant_v_s_per_rad: se_of(&out.flux_constant_v_s_per_rad),
            coulomb_torque_nm: se_of(&out.friction.coulomb_torque_nm),
            viscous_nm_s_per_rad: se_of(&out.friction.viscous_nm_s_per_rad),
        };
        if let Some(d) = &tests.current_step {
            let j =
                with_constants_uncertainty(|m| inertia_from_current_step(d, m, &opts.current_step), &m, &se)?;
            out.inertia_estimates.push(Sourced {
                estimate: j.rotor_inertia_kgm2,
                origin: "fit",
                source: format!(
                    "{}: J = (K_T·i − T_c)/acc, acc = {:.4} rad/s² (002 eq. 26)",
                    d.file, j.intermediate.value
                ),
            });
        }
        if let Some(d) = &tests.step {
            let j = with_constants_uncertainty(|m| inertia_from_voltage_step(d, m), &m, &se)?;
            out.inertia_estimates.push(Sourced {
                estimate: j.rotor_inertia_kgm2,
                origin: "fit",
                source: format!(
                    "{}: step response τ = {:.4} s, J = τ·(d_m·R + K_T·K_emf)/R (002 eq. 18, 25)",
                    d.file, j.intermediate.value
                ),
            });
        }
        if let Some(d) = &tests.coast_down {
            let j = with_constants_uncertainty(|m| inertia_from_coast_down(d, m), &m, &se)?;
            out.inertia_estimates.push(Sourced {
                estimate: j.rotor_inertia_kgm2,
                origin: "fit",
                source: format!(
                    "{}: coast-down τ = {:.4} s, J = b·τ (000 eq. 3)",
                    d.file, j.intermediate.value
                ),
            });
        }
        // The most precise estimate (the constants' uncertainty included), the earlier on a tie.
        out.rotor_inertia_kgm2 = out
            .inertia_estimates
            .iter()
            .reduce(|best, e| if e.estimate.std_error < best.estimate.std_error { e } else { best })
            .cloned();
    } else {
        out.rotor_inertia_kgm2 = given(g.rotor_inertia_kgm2, "--rotor-inertia-kgm2");
    }
    Ok(out)
}
