//! DC-DC chopper feeding one machine winding from the battery bus, in two forms: **averaged**
//! (for simulations whose steps are much longer than the PWM period) and **switched** (a PWM
//! carrier with the devices as on/off elements, for short windows and ripple studies).
//!
//! ```text
//! averaged, ideal (001 eq. 1–2; 003 §2.1.2 eq. 8 and V_M = D·V_B):
//!     V_out = D·V_bus,   I_bus = D·I_out,   D ∈ [0, 1]
//! averaged, with conduction losses (devices: threshold + slope resistance, on for a fraction):
//!     I_out > 0:  V_out = D·V_bus − D·(V_s0 + r_s·I) − (1 − D)·(V_d0 + r_d·I)    S1 on, D2 freewheels
//!     I_out < 0:  V_out = D·V_bus + D·(V_d0 + r_d·|I|) + (1 − D)·(V_s0 + r_s·|I|)  D1 returns, S2 on
//!     P_bus = V_bus·I_bus = V_out·I_out + P_switch + P_diode      (losses ≥ 0 either way)
//! switched, trailing-edge PWM at f_sw:  gate on for t ∈ [kT, kT + D·T), T = 1/f_sw
//!     gate on:  winding sees V_bus − V_s0 − r_s·i  (i > 0, S1)    V_bus + V_d0 + r_d·|i|  (i < 0, D1)
//!     gate off: winding sees −V_d0 − r_d·i  (i > 0, D2 freewheels)  V_s0 + r_s·|i|  (i < 0, S2)
//! ```
//!
//! Topologies ([`Topology`]): the **two-quadrant** chopper (003's "bidirectional" ports; 001's
//! ideal converters with duties m and n) is a half bridge — upper switch S1 with antiparallel
//! diode D1, lower switch S2 with antiparallel diode D2, switched complementarily — so the
//! winding current may reverse and regenerative current flows back to the bus (`I_bus = D·I_out`
//! < 0). The **one-quadrant** chopper (003 Fig. 3: source, switch S, freewheeling diode D) has
//! only S1 and D2: the current cannot reverse, and when it falls to zero during the off time the
//! diode blocks — discontinuous conduction — and the winding sees its own back-emf until the next
//! on edge.
//!
//! The **linear** stage (`topology = "linear"`) is not a chopper but what a converter without
//! switching does: a series-pass element (a transistor in its active region, or the rheostat of
//! a resistor controller) between the bus and the winding, set so the winding sees the same
//! fraction `D` of the bus voltage, averaged only in name:
//!
//! ```text
//!     V_out = D·V_bus − (V_s0 + r_s·I),   I_bus = I_out,   I_out ≥ 0
//!     P_pass = V_bus·I_bus − V_out·I_out = (1 − D)·V_bus·I + (V_s0 + r_s·I)·I   (≥ 0)
//! ```
//!
//! The bus current is the winding current whatever the duty, so a current limit held by a linear
//! stage burns the voltage it does not pass (000 §III.D.2: its Simulink model saturates the
//! armature current at 300 A with the armature on the battery at full throttle, and the "total
//! battery current rises above 300 (A)" — the armature's plus the field's). `V_s0 + r_s·I` is
//! the pass element's least drop (fully on); it has no freewheeling diode (its keys must be 0),
//! no carrier (`model = "averaged"` only, `switching_frequency_hz` left out) and one quadrant.
//!
//! The switched model here integrates an R-L-E load ([`RleLoad`]: `L·di/dt = v − R·i − E`, with
//! `E = E₀ + k_E·i` covering a separately excited winding at fixed speed, `k_E = 0`, and a series
//! motor, `E₀ = 0`, `k_E = L_af·ω`) **exactly**: between events the circuit is linear, so
//! `i(t) = i_∞ + (i₀ − i_∞)·e^{−t/τ}` in closed form; the events are the carrier edges (computed
//! as `k·T` and `(k + D)·T` from the period count, so they never drift) and the current zero
//! crossings (solved in closed form, `t* = τ·ln((i₀ − i_∞)/(−i_∞))`). At `i = 0` the conducting
//! path is chosen from the sign of `di/dt` each path would give; at most one path can conduct,
//! and if none can the current stays at zero — so there is no chattering at the zero crossing.
//! Energies per interval are exact integrals of the exponential pieces.
//!
//! Steady-state CCM ripple of the ideal chopper on an R-L(-E) load, `τ = L/R`:
//! `Δi_pp = (V_bus/R)·(1 − e^{−D·T/τ})·(1 − e^{−(1−D)·T/τ})/(1 − e^{−T/τ})`
//! ([`ccm_ripple_pp_a`]; → `V_bus·D·(1 − D)·T/L` for `T ≪ τ`).
//!
//! Not modelled: switching (turn-on/turn-off, reverse-recovery) losses, dead time, device
//! capacitances, current-dependent thresholds beyond the linear slope, the bus capacitor and
//! input ripple (`V_bus` is an ideal source within a window), thermal limits. The averaged form
//! assumes a ripple-free current, so its conduction loss misses the small `r·Δi²/12` ripple term.

use serde::{Deserialize, Serialize};

use crate::params::{self, ParamError};

/// The chopper's topology.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Topology {
    /// Switch S1 + freewheeling diode D2: motoring only, discontinuous conduction possible.
    OneQuadrant,
    /// Half bridge S1/D1 + S2/D2: the current may reverse (regeneration into the bus).
    TwoQuadrant,
    /// A series-pass (linear) stage, not switched: `V_out = D·V_bus − drop`, `I_bus = I_out`,
    /// motoring only; the pass element dissipates what it does not pass (module header).
    Linear,
}

impl Topology {
    /// Whether the winding current may reverse through the stage (two-quadrant only).
    #[inline(always)]
    pub fn reverses(self) -> bool {
        self == Self::TwoQuadrant
    }

    /// The bus current per ampere of winding current at `duty` (a fraction in [0, 1]): `D` for a
    /// chopper, 1 for a linear stage.
    #[inline(always)]
    pub fn bus_ratio(self, duty: f64) -> f64 {
        if self == Self::Linear { 1.0 } else { duty }
    }
}

/// How the dynamic mode runs a chopper.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ChopperModel {
    /// The PWM-period average (`V = D·V_bus`): steps much longer than the carrier period.
    #[default]
    Averaged,
    /// The devices switched by a trailing-edge carrier, the duty sampled once per period (regular
    /// sampling): the winding current ripples; the dynamic step is cut to 1/200 of the period.
    Switched,
}

/// A chopper in the vehicle file (one per winding: `[motor_controller.armature_chopper]`,
/// `[motor_controller.field_chopper]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ChopperConfig {
    /// `"averaged"` (default) or `"switched"`.
    #[serde(default)]
    pub model: ChopperModel,
    /// `"one_quadrant"`, `"two_quadrant"` or `"linear"`.
    pub topology: Topology,
    /// PWM carrier frequency f_sw, Hz, > 0 (a chopper; a linear stage has none: leave it out).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub switching_frequency_hz: Option<f64>,
    /// Switch on-state slope resistance r_s (MOSFET R_ds,on), Ω, ≥ 0.
    pub switch_resistance_ohm: f64,
    /// Switch on-state threshold V_s0 (IGBT V_ce0; 0 for a MOSFET), V, ≥ 0.
    pub switch_threshold_v: f64,
    /// Diode slope resistance r_d, Ω, ≥ 0.
    pub diode_resistance_ohm: f64,
    /// Diode forward threshold V_d0, V, ≥ 0.
    pub diode_forward_v: f64,
}

/// A validated chopper. `Copy`; every method is allocation-free.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Chopper {
    /// Averaged or switched.
    pub model: ChopperModel,
    /// The topology.
    pub topology: Topology,
    /// f_sw, Hz (a linear stage: 0, unused).
    pub switching_frequency_hz: f64,
    /// r_s, Ω.
    pub switch_resistance_ohm: f64,
    /// V_s0, V.
    pub switch_threshold_v: f64,
    /// r_d, Ω.
    pub diode_resistance_ohm: f64,
    /// V_d0, V.
    pub diode_forward_v: f64,
}

/// Where the chopper's power goes (averaged model), W. `bus_input_w = output_w + losses`.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ChopperPowerBalance {
    /// `V_bus·I_bus`, W (negative when regenerating).
    pub bus_input_w: f64,
    /// `V_out·I_out` into the winding, W.
    pub output_w: f64,
    /// Conduction loss in the switches, W (≥ 0).
    pub switch_conduction_loss_w: f64,
    /// Conduction loss in the diodes, W (≥ 0).
    pub diode_conduction_loss_w: f64,
    /// A linear stage's pass loss beyond its least drop, `(1 − D)·V_bus·I`, W (≥ 0; 0 for a
    /// chopper).
    pub pass_loss_w: f64,
}

impl ChopperPowerBalance {
    /// The sum of the losses, W.
    pub fn losses_w(&self) -> f64 {
        self.switch_conduction_loss_w + self.diode_conduction_loss_w + self.pass_loss_w
    }

    /// `input − output − losses`, W: zero to rounding.
    pub fn residual_w(&self) -> f64 {
        self.bus_input_w - self.output_w - self.losses_w()
    }
}

/// What the averaged chopper gives for a duty, bus voltage and winding current.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ChopperOutputs {
    /// The duty applied, clamped to [0, 1] (NaN → 0).
    pub duty: f64,
    /// Average voltage at the winding, V.
    pub output_voltage_v: f64,
    /// Average current drawn from the bus, A (`D·I_out` for a chopper, `I_out` for a linear
    /// stage; conduction losses appear as a lower output voltage).
    pub bus_current_a: f64,
    /// `true` for a one-quadrant chopper asked for a negative current: it cannot conduct it; the
    /// outputs are those at zero current and the caller must hold the winding current at 0.
    pub blocked: bool,
    /// The power balance.
    pub power_balance: ChopperPowerBalance,
}

/// The averaged chopper at a duty and winding current, before the bus voltage is known
/// ([`Chopper::conduction`]): the bus current `D·i` does not depend on it, the output voltage does.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Conduction {
    /// The duty, clamped to [0, 1] (NaN → 0).
    pub duty: f64,
    /// Bus current per ampere of winding current: the duty for a chopper, 1 for a linear stage
    /// ([`Topology::bus_ratio`]).
    pub bus_ratio: f64,
    /// The current that flows, A (0 where blocked).
    pub current_a: f64,
    /// The mean device drop, V, in the direction of the current.
    pub drop_v: f64,
    /// Switch conduction loss, W.
    pub switch_loss_w: f64,
    /// Diode conduction loss, W.
    pub diode_loss_w: f64,
    /// A one-quadrant chopper asked for a negative current.
    pub blocked: bool,
}

impl Conduction {
    /// Mean current drawn from the bus, A: `D·i` (a linear stage: `i`).
    #[inline(always)]
    pub fn bus_current_a(&self) -> f64 {
        self.bus_ratio * self.current_a
    }

    /// Mean output voltage at bus voltage `v_bus`, V: `D·V_bus − drop`.
    #[inline(always)]
    pub fn output_voltage_v(&self, v_bus: f64) -> f64 {
        self.duty * v_bus - self.drop_v
    }

    /// The full outputs at bus voltage `v_bus`.
    #[inline(always)]
    pub fn at_bus(&self, v_bus: f64) -> ChopperOutputs {
        let (v_out, i_bus) = (self.output_voltage_v(v_bus), self.bus_current_a());
        ChopperOutputs {
            duty: self.duty,
            output_voltage_v: v_out,
            bus_current_a: i_bus,
            blocked: self.blocked,
            power_balance: ChopperPowerBalance {
                bus_input_w: v_bus * i_bus,
                output_w: v_out * self.current_a,
                switch_conduction_loss_w: self.switch_loss_w,
                diode_conduction_loss_w: self.diode_loss_w,
                pass_loss_w: (self.bus_ratio - self.duty) * v_bus * self.current_a,
            },
        }
    }
}

/// An R-L-E load: `L·di/dt = v − R·i − E`, `E = E₀ + k_E·i` (see the module documentation).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RleLoad {
    /// R, Ω, > 0 (armature + series field, brushes).
    pub resistance_ohm: f64,
    /// L, H, > 0.
    pub inductance_h: f64,
    /// E₀, V: the current-independent back-emf (separately excited: `K·ω`).
    pub emf_v: f64,
    /// k_E, Ω: back-emf per ampere (series motor: `L_af·ω`), ≥ 0.
    pub emf_per_ampere_ohm: f64,
}

/// Energy totals of a switched window, J. `bus_j = load_resistive_j + emf_j + inductor_delta_j +
/// switch_loss_j + diode_loss_j`.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct WindowEnergy {
    /// `∫V_bus·i_bus dt`.
    pub bus_j: f64,
    /// `∫R·i² dt`.
    pub load_resistive_j: f64,
    /// `∫E·i dt` (converted to mechanical power by the machine).
    pub emf_j: f64,
    /// `½L·(i_end² − i_start²)`.
    pub inductor_delta_j: f64,
    /// Switch conduction loss.
    pub switch_loss_j: f64,
    /// Diode conduction loss.
    pub diode_loss_j: f64,
}

impl WindowEnergy {
    /// `bus − load − emf − inductor − losses`, J: zero to rounding.
    pub fn residual_j(&self) -> f64 {
        self.bus_j
            - self.load_resistive_j
            - self.emf_j
            - self.inductor_delta_j
            - self.switch_loss_j
            - self.diode_loss_j
    }
}

/// What a switched window gives.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct SwitchedWindow {
    /// `∫i dt / duration`, A.
    pub mean_current_a: f64,
    /// `∫i_bus dt / duration`, A.
    pub mean_bus_current_a: f64,
    /// Current at the end of the window, A.
    pub final_current_a: f64,
    /// Peak-to-peak current over the last complete PWM period of the window, A.
    pub ripple_pp_a: f64,
    /// Mean current over that last complete period, A.
    pub last_period_mean_current_a: f64,
    /// Smallest and largest current over the window, A.
    pub min_current_a: f64,
    /// Largest current over the window, A.
    pub max_current_a: f64,
    /// PWM periods in which the current stood at zero for part of the time.
    pub discontinuous_periods: usize,
    /// Closed-form pieces integrated (carrier intervals split at zero crossings).
    pub pieces: usize,
    /// The energy totals.
    pub energy: WindowEnergy,
}

/// The conducting path during a piece of a PWM interval.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Path {
    /// S1 (gate on, i > 0).
    UpperSwitch,
    /// D1 (gate on, i < 0).
    UpperDiode,
    /// D2 (gate off, i > 0).
    LowerDiode,
    /// S2 (gate off, i < 0).
    LowerSwitch,
    /// Nothing conducts; i = 0.
    Blocked,
}

impl Chopper {
    /// Validates a `[…chopper]` table; `field` is its dotted path (e.g. `converter.armature`).
    pub fn from_config(c: &ChopperConfig, field: &str) -> Result<Self, ParamError> {
        let k = |key: &str| format!("{field}.{key}");
        let switching_frequency_hz = match (c.topology, c.switching_frequency_hz) {
            (Topology::Linear, None) => 0.0,
            (Topology::Linear, Some(_)) => {
                return Err(ParamError::invalid(
                    k("switching_frequency_hz"),
                    "a linear stage does not switch: leave the key out",
                ));
            }
            (_, Some(f)) => params::positive(&k("switching_frequency_hz"), f)?,
            (_, None) => {
                return Err(ParamError::invalid(
                    k("switching_frequency_hz"),
                    "a chopper needs its PWM carrier frequency, Hz (> 0)",
                ));
            }
        };
        if c.topology == Topology::Linear {
            if c.model == ChopperModel::Switched {
                return Err(ParamError::invalid(
                    k("model"),
                    "a linear stage does not switch: use \"averaged\"",
                ));
            }
            for (key, v) in
                [("diode_resistance_ohm", c.diode_resistance_ohm), ("diode_forward_v", c.diode_forward_v)]
            {
                if v != 0.0 {
                    return Err(ParamError::invalid(
                        k(key),
                        format!("a linear stage has no freewheeling diode: give 0, not {v}"),
                    ));
                }
            }
        }
        Ok(Self {
            model: c.model,
            topology: c.topology,
            switching_frequency_hz,
            switch_resistance_ohm: params::non_negative(
                &k("switch_resistance_ohm"),
                c.switch_resistance_ohm,
            )?,
            switch_threshold_v: params::non_negative(&k("switch_threshold_v"), c.switch_threshold_v)?,
            diode_resistance_ohm: params::non_negative(&k("diode_resistance_ohm"), c.diode_resistance_ohm)?,
            diode_forward_v: params::non_negative(&k("diode_forward_v"), c.diode_forward_v)?,
        })
    }

    /// A lossless chopper (001's ideal converter).
    pub fn ideal(topology: Topology, switching_frequency_hz: f64) -> Self {
        Self {
            model: ChopperModel::Averaged,
            topology,
            switching_frequency_hz,
            switch_resistance_ohm: 0.0,
            switch_threshold_v: 0.0,
            diode_resistance_ohm: 0.0,
            diode_forward_v: 0.0,
        }
    }

    /// Whether the devices are lossless (no threshold, no resistance).
    #[inline(always)]
    pub fn is_ideal(&self) -> bool {
        self.switch_resistance_ohm == 0.0
            && self.switch_threshold_v == 0.0
            && self.diode_resistance_ohm == 0.0
            && self.diode_forward_v == 0.0
    }

    /// The share of `[t0, t1]` a switched chopper's gate is on, for the duty latched at the
    /// period's start: on for `t ∈ [kT, kT + D·T)`, off after (trailing-edge carrier). A step
    /// inside an on or off interval gives 1 or 0; one that holds an edge gives the part before or
    /// after it, so the winding sees the period's exact volt-seconds whatever the step.
    #[inline]
    pub fn gate_share(&self, latched_duty: f64, t0_s: f64, t1_s: f64) -> f64 {
        let (f, d) = (self.switching_frequency_hz, clamp_duty(latched_duty));
        let span = t1_s - t0_s;
        if span <= 0.0 {
            return if (t0_s * f).fract() < d { 1.0 } else { 0.0 };
        }
        let (k0, k1) = ((t0_s * f).floor(), (t1_s * f).floor());
        let mut on = 0.0;
        let mut k = k0;
        while k <= k1 {
            let (a, b) = (k / f, (k + d) / f);
            on += (t1_s.min(b) - t0_s.max(a)).max(0.0);
            k += 1.0;
        }
        (on / span).clamp(0.0, 1.0)
    }

    /// The carrier period `t_s` falls in, `⌊t·f_sw⌋`.
    #[inline]
    pub fn period_index(&self, t_s: f64) -> f64 {
        (t_s * self.switching_frequency_hz).floor()
    }

    /// The PWM period T = 1/f_sw, s.
    pub fn period_s(&self) -> f64 {
        1.0 / self.switching_frequency_hz
    }

    /// The averaged chopper at `duty`, bus voltage `v_bus` and winding current `i_out`
    /// (motoring positive).
    #[inline(always)]
    pub fn averaged(&self, duty: f64, v_bus: f64, i_out: f64) -> ChopperOutputs {
        self.conduction(duty, i_out).at_bus(v_bus)
    }

    /// The part of the averaged model that does not depend on the bus voltage: the conducting
    /// current, the mean device drop and the conduction losses (lossless devices: zeros, at the
    /// cost of a few comparisons).
    #[inline(always)]
    pub fn conduction(&self, duty: f64, i_out: f64) -> Conduction {
        let d = clamp_duty(duty);
        let blocked = !self.topology.reverses() && i_out < 0.0;
        let i = if blocked || i_out.is_nan() { 0.0 } else { i_out };
        if self.is_ideal() {
            return Conduction {
                duty: d,
                bus_ratio: self.topology.bus_ratio(d),
                current_a: i,
                blocked,
                ..Conduction::default()
            };
        }
        self.lossy_conduction(d, i, blocked)
    }

    /// [`Self::conduction`] for a chopper known to be ideal ([`Self::is_ideal`], checked once by
    /// the caller): the current the topology lets through, no drop, no loss.
    #[inline(always)]
    pub fn ideal_conduction(&self, duty: f64, i_out: f64) -> Conduction {
        debug_assert!(self.is_ideal());
        let blocked = !self.topology.reverses() && i_out < 0.0;
        let i = if blocked || i_out.is_nan() { 0.0 } else { i_out };
        let d = clamp_duty(duty);
        Conduction {
            duty: d,
            bus_ratio: self.topology.bus_ratio(d),
            current_a: i,
            blocked,
            ..Conduction::default()
        }
    }

    #[inline(always)]
    fn lossy_conduction(&self, d: f64, i: f64, blocked: bool) -> Conduction {
        let (rs, vs, rd, vd) = (
            self.switch_resistance_ohm,
            self.switch_threshold_v,
            self.diode_resistance_ohm,
            self.diode_forward_v,
        );
        let j = i.abs();
        // Conduction: (fraction on) × (threshold + r·|i|) per device, the losses that times |i|.
        // A linear stage's pass element is in the path all the time, and there is no diode.
        let (u_switch, u_diode) = (vs + rs * j, vd + rd * j);
        let (f_switch, f_diode) = match (self.topology, i >= 0.0) {
            (Topology::Linear, _) => (1.0, 0.0),
            (_, true) => (d, 1.0 - d),
            (_, false) => (1.0 - d, d),
        };
        // The mean drop opposes the current: (p_switch + p_diode)/i.
        let drop_v = if i == 0.0 { 0.0 } else { (f_switch * u_switch + f_diode * u_diode).copysign(i) };
        Conduction {
            duty: d,
            bus_ratio: self.topology.bus_ratio(d),
            current_a: i,
            drop_v,
            switch_loss_w: f_switch * u_switch * j,
            diode_loss_w: f_diode * u_diode * j,
            blocked,
        }
    }

    /// The averaged steady state on an R-L-E load: the current where `V_out(i) = R·i + E(i)`,
    /// A (0 where no current can flow, e.g. a one-quadrant chopper against a higher back-emf).
    pub fn averaged_steady_current_a(&self, load: &RleLoad, duty: f64, v_bus: f64) -> f64 {
        let d = clamp_duty(duty);
        let (rs, vs, rd, vd) = (
            self.switch_resistance_ohm,
            self.switch_threshold_v,
            self.diode_resistance_ohm,
            self.diode_forward_v,
        );
        let r = load.resistance_ohm + load.emf_per_ampere_ohm;
        let pos = if self.topology == Topology::Linear {
            (d * v_bus - vs - load.emf_v) / (r + rs)
        } else {
            (d * v_bus - d * vs - (1.0 - d) * vd - load.emf_v) / (r + d * rs + (1.0 - d) * rd)
        };
        if pos > 0.0 {
            return pos;
        }
        if self.topology == Topology::TwoQuadrant {
            let neg = (d * v_bus + d * vd + (1.0 - d) * vs - load.emf_v) / (r + d * rd + (1.0 - d) * rs);
            if neg < 0.0 {
                return neg;
            }
        }
        0.0
    }

    /// The path's terminal voltage as `V_m − r_m·i` and its device: `(V_m, r_m, is_switch)`.
    fn path_voltage(&self, path: Path, v_bus: f64) -> (f64, f64, bool) {
        let (rs, vs, rd, vd) = (
            self.switch_resistance_ohm,
            self.switch_threshold_v,
            self.diode_resistance_ohm,
            self.diode_forward_v,
        );
        match path {
            Path::UpperSwitch => (v_bus - vs, rs, true),
            Path::UpperDiode => (v_bus + vd, rd, false),
            Path::LowerDiode => (-vd, rd, false),
            Path::LowerSwitch => (vs, rs, true),
            Path::Blocked => (0.0, 0.0, false),
        }
    }

    /// The path that conducts from `i` (at `i = 0`: the one whose `di/dt` agrees with its sign,
    /// if any) with the gate `on`.
    fn path(&self, on: bool, i: f64, v_bus: f64, load: &RleLoad) -> Path {
        let two = self.topology == Topology::TwoQuadrant;
        let (pos, neg) =
            if on { (Path::UpperSwitch, Path::UpperDiode) } else { (Path::LowerDiode, Path::LowerSwitch) };
        if i > 0.0 {
            return pos;
        }
        if i < 0.0 && two {
            return neg;
        }
        // i = 0 (or negative in a one-quadrant chopper, which cannot happen from i ≥ 0).
        if self.path_voltage(pos, v_bus).0 - load.emf_v > 0.0 {
            pos
        } else if two && self.path_voltage(neg, v_bus).0 - load.emf_v < 0.0 {
            neg
        } else {
            Path::Blocked
        }
    }

    /// Simulates the switched chopper on an R-L-E `load` for `duration_s` from current `i0_a` at
    /// constant `duty` and bus voltage `v_bus`, exactly (see the module documentation). The
    /// window starts at a carrier period start. `observe(t, i, gate_on)` is called at every
    /// piece boundary (the waveform's corners), starting at `t = 0`.
    pub fn simulate_rle<O>(
        &self,
        load: &RleLoad,
        duty: f64,
        v_bus: f64,
        i0_a: f64,
        duration_s: f64,
        mut observe: O,
    ) -> Result<SwitchedWindow, ParamError>
    where
        O: FnMut(f64, f64, bool),
    {
        if self.topology == Topology::Linear {
            return Err(ParamError::invalid(
                "topology",
                "a linear stage does not switch: use the averaged model",
            ));
        }
        params::positive("load.resistance_ohm", load.resistance_ohm)?;
        params::positive("load.inductance_h", load.inductance_h)?;
        params::non_negative("load.emf_per_ampere_ohm", load.emf_per_ampere_ohm)?;
        params::positive("duration_s", duration_s)?;
        let d = clamp_duty(duty);
        let period = self.period_s();
        let mut i = if self.topology.reverses() { i0_a } else { i0_a.max(0.0) };
        let mut w = SwitchedWindow { min_current_a: i, max_current_a: i, ..Default::default() };
        w.energy.inductor_delta_j = -0.5 * load.inductance_h * i * i;
        observe(0.0, i, d > 0.0);
        let (mut int_i, mut int_bus) = (0.0, 0.0);
        let mut k: u64 = 0;
        // (peak-to-peak, mean) of the last complete period.
        let mut last: Option<(f64, f64)> = None;
        loop {
            let t_start = k as f64 * period;
            if t_start >= duration_s {
                break;
            }
            let t_edge = (k as f64 + d) * period;
            let t_next = (k as f64 + 1.0) * period;
            let (mut lo, mut hi, mut p_int, mut zero_time) = (i, i, 0.0, 0.0);
            for (on, ta, tb) in [(true, t_start, t_edge), (false, t_edge, t_next)] {
                let tb = tb.min(duration_s);
                let mut t = ta;
                while t < tb {
                    let path = self.path(on, i, v_bus, load);
                    let piece = self.piece(path, i, tb - t, v_bus, load, &mut w.energy);
                    int_i += piece.int_i;
                    p_int += piece.int_i;
                    if on {
                        int_bus += piece.int_i;
                    }
                    if path == Path::Blocked {
                        zero_time += piece.dt;
                    }
                    i = piece.i_end;
                    t = if piece.dt >= tb - t { tb } else { t + piece.dt };
                    lo = lo.min(i);
                    hi = hi.max(i);
                    w.pieces += 1;
                    observe(t, i, on);
                }
            }
            if zero_time > 0.0 {
                w.discontinuous_periods += 1;
            }
            w.min_current_a = w.min_current_a.min(lo);
            w.max_current_a = w.max_current_a.max(hi);
            if t_next <= duration_s {
                last = Some((hi - lo, p_int / period));
            }
            k += 1;
        }
        w.energy.inductor_delta_j += 0.5 * load.inductance_h * i * i;
        w.energy.bus_j = v_bus * int_bus;
        w.mean_current_a = int_i / duration_s;
        w.mean_bus_current_a = int_bus / duration_s;
        w.final_current_a = i;
        if let Some((pp, mean)) = last {
            w.ripple_pp_a = pp;
            w.last_period_mean_current_a = mean;
        }
        Ok(w)
    }

    /// One closed-form piece from current `i0` on `path`, at most `dt_max` long: it ends at
    /// `dt_max` or where the current reaches zero. Adds the piece's energies to `e` (except the
    /// bus energy, which the caller totals from `int_i`).
    fn piece(
        &self,
        path: Path,
        i0: f64,
        dt_max: f64,
        v_bus: f64,
        load: &RleLoad,
        e: &mut WindowEnergy,
    ) -> Piece {
        if path == Path::Blocked {
            return Piece { dt: dt_max, i_end: 0.0, int_i: 0.0 };
        }
        let (vm, rm, is_switch) = self.path_voltage(path, v_bus);
        let g = rm + load.resistance_ohm + load.emf_per_ampere_ohm;
        let tau = load.inductance_h / g;
        let i_inf = (vm - load.emf_v) / g;
        // Does the current reach zero within the piece?
        let mut dt = dt_max;
        let mut to_zero = false;
        if i0 != 0.0 && i_inf.signum() != i0.signum() && i_inf != 0.0 {
            let tz = tau * ((i0 - i_inf) / -i_inf).ln();
            if tz < dt_max {
                dt = tz;
                to_zero = true;
            }
        }
        let b = i0 - i_inf;
        let x = dt / tau;
        let one_minus = -(-x).exp_m1(); // 1 − e^{−x}
        let one_minus2 = -(-2.0 * x).exp_m1(); // 1 − e^{−2x}
        let int_i = i_inf * dt + b * tau * one_minus;
        let int_i2 = i_inf * i_inf * dt + 2.0 * i_inf * b * tau * one_minus + b * b * 0.5 * tau * one_minus2;
        let i_end = if to_zero { 0.0 } else { i_inf + b * (-x).exp() };
        let sign = if i0 > 0.0 || (i0 == 0.0 && i_inf > 0.0) { 1.0 } else { -1.0 };
        let threshold = match path {
            Path::UpperSwitch | Path::LowerSwitch => self.switch_threshold_v,
            _ => self.diode_forward_v,
        };
        let loss = threshold * sign * int_i + rm * int_i2;
        if is_switch {
            e.switch_loss_j += loss;
        } else {
            e.diode_loss_j += loss;
        }
        e.load_resistive_j += load.resistance_ohm * int_i2;
        e.emf_j += load.emf_v * int_i + load.emf_per_ampere_ohm * int_i2;
        Piece { dt, i_end, int_i }
    }
}

/// One closed-form piece: its length, end current and `∫i dt`.
struct Piece {
    dt: f64,
    i_end: f64,
    int_i: f64,
}

/// The duty clamped to [0, 1]; NaN → 0.
#[inline]
fn clamp_duty(d: f64) -> f64 {
    if d.is_nan() { 0.0 } else { d.clamp(0.0, 1.0) }
}

/// Steady-state peak-to-peak current ripple of an ideal chopper (CCM) at `duty` and `f_sw` on a
/// load of resistance `r_ohm` (including any `k_E`) and inductance `l_h`, A; see the module
/// documentation. Independent of a constant back-emf.
pub fn ccm_ripple_pp_a(v_bus: f64, r_ohm: f64, l_h: f64, duty: f64, f_sw_hz: f64) -> f64 {
    let d = clamp_duty(duty);
    let (t, tau) = (1.0 / f_sw_hz, l_h / r_ohm);
    let f = |x: f64| -(-x).exp_m1();
    (v_bus / r_ohm) * f(d * t / tau) * f((1.0 - d) * t / tau) / f(t / tau)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn config_keys_are_named_and_checked() {
        let mut c = ChopperConfig {
            model: ChopperModel::Averaged,
            topology: Topology::TwoQuadrant,
            switching_frequency_hz: Some(18e3),
            switch_resistance_ohm: 0.005,
            switch_threshold_v: 0.0,
            diode_resistance_ohm: 0.003,
            diode_forward_v: 0.7,
        };
        assert!(Chopper::from_config(&c, "converter.armature").is_ok());
        c.switching_frequency_hz = Some(0.0);
        let e = Chopper::from_config(&c, "converter.armature").unwrap_err();
        assert_eq!(e.field(), "converter.armature.switching_frequency_hz");
        c.switching_frequency_hz = None;
        let e = Chopper::from_config(&c, "converter.armature").unwrap_err();
        assert_eq!(e.field(), "converter.armature.switching_frequency_hz");
        c.switching_frequency_hz = Some(1e3);
        c.diode_forward_v = -0.1;
        assert_eq!(Chopper::from_config(&c, "x").unwrap_err().field(), "x.diode_forward_v");
        let t: ChopperConfig = toml::from_str(
            "topology = \"one_quadrant\"\nswitching_frequency_hz = 1000.0\nswitch_resistance_ohm = 0.0\n\
             switch_threshold_v = 0.0\ndiode_resistance_ohm = 0.0\ndiode_forward_v = 0.0",
        )
        .unwrap();
        assert_eq!(t.topology, Topology::OneQuadrant);
    }

    #[test]
    fn ideal_averaged_chopper_is_a_transformer() {
        let c = Chopper::ideal(Topology::TwoQuadrant, 1e3);
        let o = c.averaged(0.4, 36.0, -50.0);
        assert!((o.output_voltage_v - 14.4).abs() < 1e-12);
        assert!((o.bus_current_a + 20.0).abs() < 1e-12);
        assert_eq!(o.power_balance.losses_w(), 0.0);
        assert_eq!(c.averaged(1.7, 36.0, 1.0).duty, 1.0);
        assert_eq!(c.averaged(f64::NAN, 36.0, 1.0).duty, 0.0);
        let one = Chopper::ideal(Topology::OneQuadrant, 1e3).averaged(0.5, 36.0, -5.0);
        assert!(one.blocked && one.bus_current_a == 0.0);
    }

    #[test]
    fn a_linear_stage_passes_the_winding_current_and_dissipates_the_rest() {
        let cfg = |extra: &str| -> ChopperConfig {
            toml::from_str(&format!(
                "topology = \"linear\"\nswitch_resistance_ohm = 0.01\nswitch_threshold_v = 0.2\n\
                 diode_resistance_ohm = 0.0\ndiode_forward_v = 0.0\n{extra}"
            ))
            .unwrap()
        };
        let c = Chopper::from_config(&cfg(""), "a").unwrap();
        // V_out = D·V_bus − (V_s0 + r_s·I), I_bus = I, P_pass = (1 − D)·V_bus·I + (V_s0 + r_s·I)·I.
        let (d, v, i) = (0.6, 36.0, 100.0);
        let o = c.averaged(d, v, i);
        assert!((o.output_voltage_v - (0.6 * 36.0 - 0.2 - 1.0)).abs() < 1e-12);
        assert_eq!(o.bus_current_a, 100.0);
        let b = o.power_balance;
        assert!((b.pass_loss_w - 0.4 * 36.0 * 100.0).abs() < 1e-9);
        assert!((b.switch_conduction_loss_w - 1.2 * 100.0).abs() < 1e-9);
        assert!(b.residual_w().abs() < 1e-9 && b.diode_conduction_loss_w == 0.0);
        // One quadrant: a reverse current is blocked.
        assert!(c.averaged(0.5, v, -5.0).blocked);
        // Steady state on R-L-E: (D·V − V_s0 − E)/(R + r_s).
        let load = RleLoad { resistance_ohm: 0.05, inductance_h: 1e-3, emf_v: 10.0, emf_per_ampere_ohm: 0.0 };
        let closed = (0.6 * 36.0 - 0.2 - 10.0) / 0.06;
        assert!((c.averaged_steady_current_a(&load, 0.6, v) - closed).abs() < 1e-9);
        assert!(c.simulate_rle(&load, 0.6, v, 0.0, 1e-3, |_, _, _| ()).is_err());
        // An ideal linear stage still burns (1 − D)·V·I.
        let ideal = Chopper::from_config(
            &toml::from_str::<ChopperConfig>(
                "topology = \"linear\"\nswitch_resistance_ohm = 0.0\nswitch_threshold_v = 0.0\n\
             diode_resistance_ohm = 0.0\ndiode_forward_v = 0.0",
            )
            .unwrap(),
            "a",
        )
        .unwrap();
        let k = ideal.ideal_conduction(0.25, 8.0);
        assert_eq!((k.bus_current_a(), k.output_voltage_v(36.0)), (8.0, 9.0));
        assert!((k.at_bus(36.0).power_balance.pass_loss_w - 0.75 * 36.0 * 8.0).abs() < 1e-12);
        // What a linear stage has not got is refused by key.
        let e = |x: &str| Chopper::from_config(&cfg(x), "a").unwrap_err().field().to_owned();
        assert_eq!(e("switching_frequency_hz = 1000.0"), "a.switching_frequency_hz");
        assert_eq!(e("model = \"switched\""), "a.model");
        let mut with_diode = cfg("");
        with_diode.diode_forward_v = 0.7;
        assert_eq!(Chopper::from_config(&with_diode, "a").unwrap_err().field(), "a.diode_forward_v");
    }

    #[test]
    fn ripple_formula_tends_to_the_small_period_limit() {
        // T ≪ τ: Δi → V·D(1 − D)·T/L.
        let r = ccm_ripple_pp_a(36.0, 0.117, 0.058, 0.5, 1e5);
        let lim = 36.0 * 0.25 * 1e-5 / 0.058;
        assert!((r / lim - 1.0).abs() < 1e-6, "{r} vs {lim}");
    }
}
