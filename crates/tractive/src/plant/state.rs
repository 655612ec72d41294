//! The plant's mutable state as bytes ([`crate::sim::state_bytes`], kind 1): the state vector
//! (physical states and energy channels), the named inputs, the held commands, time, the
//! measured bus voltage, and each drive's controller (current loops, references and their clock,
//! bus filter, thermal budget), speed loop, commands and PWM latch. The integrator's stages and
//! the last step's evaluated values are not state: the next step rewrites them before reading.
//! An adaptive solver's step-size memory has no byte form: such a plant refuses to save.

use super::Plant;
use crate::sim::state_bytes::{self, FNV_SEED, StateError, Visit, Visitor, fields, fnv1a};

/// The kind word of a plant's state.
pub const PLANT_STATE_KIND: u32 = 1;

impl Plant {
    /// What this plant's state is a state of: FNV-1a of its parts' parameters and its layout
    /// (state, input and output names).
    pub fn model_id(&self) -> u64 {
        let p = &self.parts;
        let mut text = format!("{:?}|{:?}|{:?}|{:?}|", p.bus, p.nodes, p.couplings, p.contacts);
        for d in &p.drives {
            text += &format!(
                "{}|{:?}|{:?}|{}|{}|{:?}|",
                d.name, d.drive, d.mode, d.gear, d.radius, d.transmission
            );
        }
        text += &format!("{:?}|{:?}|{}", self.signals.state_names, self.input_names(), p.n);
        fnv1a(FNV_SEED, text.as_bytes())
    }

    /// The plant's state as bytes (the format of [`crate::sim::state_bytes`]).
    pub fn save_state(&self) -> Result<Vec<u8>, StateError> {
        state_bytes::save(self, PLANT_STATE_KIND, self.model_id(), Self::visit_state)
    }

    /// Restores a state [`Self::save_state`] wrote, from a plant of the same model; on an error
    /// the plant is as it was.
    pub fn restore_state(&mut self, bytes: &[u8]) -> Result<(), StateError> {
        state_bytes::restore(self, bytes, PLANT_STATE_KIND, self.model_id(), Self::visit_state)
    }

    /// Every word of the plant's state, in the format's order.
    pub(crate) fn visit_state(&mut self, v: &mut dyn Visitor) -> Result<(), StateError> {
        if self.adaptive.is_some() {
            return Err(StateError::Unsupported(
                "an adaptive solver's step-size memory has no byte form: save the state of a plant stepped with RK4".into(),
            ));
        }
        let n = self.parts.n;
        for x in &mut self.x[..n] {
            x.visit(v);
        }
        for x in &mut self.inputs {
            x.visit(v);
        }
        self.held.visit(v);
        fields!(v, self, time_s, bus_voltage_v, initial_stored_j);
        for d in &mut self.parts.drives {
            fields!(v, d, control, speed_loop, cmd, pwm_latch);
        }
        Ok(())
    }
}
