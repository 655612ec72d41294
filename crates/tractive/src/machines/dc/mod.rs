//! DC traction machines for the dynamic (causal) mode, with the steady-state inverse the
//! quasi-static mode uses, so one vehicle file runs in both modes with one loss model.
//!
//! | `[motor] model =` | file | states | source |
//! |---|---|---|---|
//! | `separately_excited_dc` | [`separately_excited`] | i_a, i_f | 000 eq. 4–7, Tables 1–2; 001 eq. 3–8, 15–18 |
//! | `series_dc` | [`series`] | i | 003 eq. 9, Tables 3–4 |
//! | `shunt_dc` | [`shunt`] | i_a, i_f | the separately excited equations with V_f = V_a |
//! | `permanent_magnet_dc` | [`permanent_magnet`] | i_a | 002 eq. 9–10, 14, Table 2 |
//!
//! Shared parts: [`flux`] (K(I_f)), [`resistance`] (R_a(I_a), L_a), [`friction`] (Coulomb +
//! viscous, smoothed), [`config`] (the file's tables). Keys and results: `docs/machines-dc.md`.
//!
//! **Contract** (ADR 0004): each model is an immutable parameter struct (`from_config`), a
//! plain-data state of its currents, and pure functions `derivatives(&x, &u)`, `outputs(&x, &u)`,
//! `steady_state(&u)`, `magnetic_energy_j(&x)` and the quasi-static inverse
//! `operating_point_for_torque(T, ω, &limits)`. The shaft speed ω is an **input**: it is a state of
//! the drivetrain (rotor inertia plus the vehicle referred to the shaft), which the simulation
//! integrates with the machine's [`DcOutputs::shaft_torque_nm`]; `rotor_inertia_kgm2()` is
//! reported for that.
//!
//! **Signs** (`docs/conventions.md`): motor (load) convention at the terminals — power into the
//! machine positive; motoring torque positive; the friction torque opposes ω. The shaft torque is
//! `T_e − T_f`, and `mechanical_output_w = T_shaft·ω`.
//!
//! **Power balance** ([`DcPowerBalance`]): input = shaft output + armature copper + field copper
//! \+ friction + d/dt(magnetic energy), at every state to rounding; the brush drop is inside
//! 000's chord resistance R_a(I_a); iron losses are not modelled.

pub mod config;
pub mod flux;
pub mod friction;
pub mod permanent_magnet;
pub mod resistance;
pub mod separately_excited;
pub mod series;
pub mod shunt;

pub use config::{
    ArmatureInductanceConfig, ArmatureResistanceConfig, DcMachineConfig, FluxConfig, FrictionConfig,
    PermanentMagnetConfig, SeriesConfig, WoundFieldConfig,
};
pub use flux::FluxConstant;
pub use friction::Friction;
pub use permanent_magnet::{PermanentMagnet, PermanentMagnetState};
pub use resistance::ArmatureCircuit;
pub use separately_excited::{SeparatelyExcited, SeparatelyExcitedInputs, SeparatelyExcitedState};
pub use series::{Series, SeriesState};
pub use shunt::{Shunt, ShuntState};

use crate::params::ParamError;

/// Terminal inputs of a machine with one supply (series, shunt, permanent magnet).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct DcInputs {
    /// Terminal voltage (averaged converter output), V.
    pub voltage_v: f64,
    /// Shaft speed, rad/s.
    pub speed_radps: f64,
}

/// Power balance of a DC machine by mechanism, W. `electrical_input_w = mechanical_output_w +
/// losses + magnetic_stored_rate_w`.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct DcPowerBalance {
    /// Power into all terminals (armature and field), W.
    pub electrical_input_w: f64,
    /// Shaft power `T_shaft·ω`, W.
    pub mechanical_output_w: f64,
    /// Armature copper (and, inside a chord R_a, brush) loss `R_a·i_a²`, W.
    pub armature_copper_loss_w: f64,
    /// Field copper loss `R_f·i_f²` (series: `R_s·i²`), W.
    pub field_copper_loss_w: f64,
    /// Friction loss `T_f·ω`, W, ≥ 0.
    pub friction_loss_w: f64,
    /// `d/dt` of the magnetic energy in the winding inductances, W (zero at steady state).
    pub magnetic_stored_rate_w: f64,
}

impl DcPowerBalance {
    /// The sum of the losses, W.
    pub fn losses_w(&self) -> f64 {
        self.armature_copper_loss_w + self.field_copper_loss_w + self.friction_loss_w
    }

    /// `input − output − losses − stored rate`, W: zero to rounding.
    pub fn residual_w(&self) -> f64 {
        self.electrical_input_w - self.mechanical_output_w - self.losses_w() - self.magnetic_stored_rate_w
    }
}

/// What a DC machine gives at a state and inputs.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct DcOutputs {
    /// Electromagnetic torque T_e, N·m.
    pub electromagnetic_torque_nm: f64,
    /// Friction torque T_f (opposing positive ω), N·m.
    pub friction_torque_nm: f64,
    /// Shaft torque `T_e − T_f`, N·m.
    pub shaft_torque_nm: f64,
    /// Back emf `E = K·ω`, V.
    pub back_emf_v: f64,
    /// Armature current, A.
    pub armature_current_a: f64,
    /// Field current, A (series: the armature current; permanent magnet: 0).
    pub field_current_a: f64,
    /// Current at the (armature) supply terminal, A: shunt `i_a + i_f`; separately excited `i_a`
    /// (the field has its own supply).
    pub terminal_current_a: f64,
    /// The power balance.
    pub power: DcPowerBalance,
}

/// The supply limits a quasi-static operating point must respect.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DcLimits {
    /// Highest terminal voltage, V (bus voltage × highest duty); voltages lie in `[0, max]`
    /// (two-quadrant choppers, 001: duties in [0, 1]).
    pub max_voltage_v: f64,
    /// Highest armature current magnitude, A (001: 400 A; 000: 600 A for 2 min).
    pub max_armature_current_a: f64,
    /// Separately excited only: the field current held below base speed and the most the field
    /// may take, A (001: 10 A). Ignored by the other models.
    pub max_field_current_a: f64,
    /// Separately excited only: the base speed, rad/s, above which the controller weakens the
    /// field to hold the back-EMF at its base-speed value, `K(I_f)·ω = K(I_f,max)·ω_base` (001:
    /// 2000 rpm); `f64::INFINITY`: no base speed (the field is weakened only where the voltage
    /// limit requires it). Ignored by the other models.
    pub base_speed_radps: f64,
}

impl DcLimits {
    fn valid(&self) -> bool {
        self.max_voltage_v > 0.0 && self.max_armature_current_a > 0.0 && self.max_voltage_v.is_finite()
    }
}

/// A steady operating point: what the supply must give for a shaft torque at a speed.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct DcOperatingPoint {
    /// Shaft speed, rad/s.
    pub speed_radps: f64,
    /// Shaft torque, N·m.
    pub shaft_torque_nm: f64,
    /// Electromagnetic torque (shaft torque + friction), N·m.
    pub electromagnetic_torque_nm: f64,
    /// Armature terminal voltage, V (shunt, series, permanent magnet: the terminal voltage).
    pub armature_voltage_v: f64,
    /// Armature current, A.
    pub armature_current_a: f64,
    /// Field voltage, V (series: the field winding's drop; permanent magnet: 0).
    pub field_voltage_v: f64,
    /// Field current, A.
    pub field_current_a: f64,
    /// Whether the field is below its full value (separately excited above base speed).
    pub field_weakened: bool,
    /// The power balance (stored rate zero).
    pub power: DcPowerBalance,
}

/// The electrical side of a steady operating point, for [`DcOperatingPoint::steady`].
#[derive(Debug, Clone, Copy)]
pub(crate) struct SteadyWindings {
    /// Armature (or terminal) voltage and current, V and A.
    pub armature_v_a: (f64, f64),
    /// Field voltage and current, V and A (zeros for a permanent magnet).
    pub field_v_a: (f64, f64),
    /// Copper losses of the armature and the field circuit, W.
    pub copper_loss_w: (f64, f64),
}

impl DcOperatingPoint {
    /// A steady point at shaft speed ω with shaft torque `torque_nm`, electromagnetic torque `te`
    /// and friction loss `friction_loss_w`: the balance `V_a·I_a + V_f·I_f = T·ω + losses`, no
    /// stored rate.
    pub(crate) fn steady(
        speed_radps: f64,
        torque_nm: f64,
        te: f64,
        windings: SteadyWindings,
        friction_loss_w: f64,
        field_weakened: bool,
    ) -> Self {
        let SteadyWindings { armature_v_a: (va, ia), field_v_a: (vf, i_f), copper_loss_w } = windings;
        Self {
            speed_radps,
            shaft_torque_nm: torque_nm,
            electromagnetic_torque_nm: te,
            armature_voltage_v: va,
            armature_current_a: ia,
            field_voltage_v: vf,
            field_current_a: i_f,
            field_weakened,
            power: DcPowerBalance {
                electrical_input_w: va * ia + vf * i_f,
                mechanical_output_w: torque_nm * speed_radps,
                armature_copper_loss_w: copper_loss_w.0,
                field_copper_loss_w: copper_loss_w.1,
                friction_loss_w,
                magnetic_stored_rate_w: 0.0,
            },
        }
    }
}

impl DcLimits {
    /// Whether an operating point may be asked for at all: valid limits, finite torque and speed.
    pub(crate) fn admit(&self, torque_nm: f64, speed_radps: f64) -> bool {
        self.valid() && torque_nm.is_finite() && speed_radps.is_finite()
    }
}

/// A validated DC machine of any model, for the quasi-static mode and the vehicle file.
#[derive(Debug, Clone, PartialEq)]
pub enum DcMachine {
    /// `separately_excited_dc`.
    SeparatelyExcited(SeparatelyExcited),
    /// `series_dc`.
    Series(Series),
    /// `shunt_dc`.
    Shunt(Shunt),
    /// `permanent_magnet_dc`.
    PermanentMagnet(PermanentMagnet),
}

impl DcMachine {
    /// Validates a `[motor]` table; `field` is its dotted path (`motor`).
    pub fn from_config(c: &DcMachineConfig, field: &str) -> Result<Self, ParamError> {
        Ok(match c {
            DcMachineConfig::SeparatelyExcitedDc(w) => {
                Self::SeparatelyExcited(SeparatelyExcited::from_config(w, field)?)
            }
            DcMachineConfig::SeriesDc(s) => Self::Series(Series::from_config(s, field)?),
            DcMachineConfig::ShuntDc(w) => Self::Shunt(Shunt::from_config(w, field)?),
            DcMachineConfig::PermanentMagnetDc(p) => {
                Self::PermanentMagnet(PermanentMagnet::from_config(p, field)?)
            }
        })
    }

    /// The steady operating point giving `torque_nm` at the shaft at `speed_radps`, or `None`
    /// where the limits do not allow it.
    pub fn operating_point_for_torque(
        &self,
        torque_nm: f64,
        speed_radps: f64,
        limits: &DcLimits,
    ) -> Option<DcOperatingPoint> {
        match self {
            Self::SeparatelyExcited(m) => m.operating_point_for_torque(torque_nm, speed_radps, limits),
            Self::Series(m) => m.operating_point_for_torque(torque_nm, speed_radps, limits),
            Self::Shunt(m) => m.operating_point_for_torque(torque_nm, speed_radps, limits),
            Self::PermanentMagnet(m) => m.operating_point_for_torque(torque_nm, speed_radps, limits),
        }
    }

    /// Rotor inertia, kg·m².
    pub fn rotor_inertia_kgm2(&self) -> f64 {
        match self {
            Self::SeparatelyExcited(m) => m.rotor_inertia_kgm2(),
            Self::Series(m) => m.rotor_inertia_kgm2(),
            Self::Shunt(m) => m.rotor_inertia_kgm2(),
            Self::PermanentMagnet(m) => m.rotor_inertia_kgm2(),
        }
    }
}
