//! A dynamic run's mutable state as bytes ([`crate::sim::state_bytes`], kind 2): the plant's
//! ([`Plant::save_state`](crate::plant::Plant::save_state)'s words), then the driver's state and
//! held pedals, the VCU's held request, the limits and the clock of the last vehicle-control
//! update, the run's statistics, the initial values the summary and the audit start from, what
//! the last step held, the ledger at the last record, and pedals given from outside. The last
//! record itself is not state: the next step writes it anew.

use super::{Dynamic, DynamicStats, LastStep, RecordMark};
use crate::sim::state_bytes::{self, FNV_SEED, StateError, Visit, Visitor, fields, fnv1a};

/// The kind word of a dynamic run's state.
pub const DYNAMIC_STATE_KIND: u32 = 2;

impl Dynamic {
    /// What this run's state is a state of: FNV-1a of the plant's id, the vehicle, the driver
    /// and the VCU.
    pub fn model_id(&self) -> u64 {
        let text = format!("{:x}|{:?}|{:?}|{:?}", self.plant.model_id(), self.vehicle, self.driver, self.vcu);
        fnv1a(FNV_SEED, text.as_bytes())
    }

    /// The run's state as bytes (the format of [`crate::sim::state_bytes`]): restored into a
    /// run built from the same vehicle file ([`Self::restore_state`]), it steps on bit for bit as
    /// this one would.
    pub fn save_state(&self) -> Result<Vec<u8>, StateError> {
        state_bytes::save(self, DYNAMIC_STATE_KIND, self.model_id(), Self::visit_state)
    }

    /// Restores a state [`Self::save_state`] wrote, from a run of the same model; on an error
    /// the run is as it was.
    pub fn restore_state(&mut self, bytes: &[u8]) -> Result<(), StateError> {
        state_bytes::restore(self, bytes, DYNAMIC_STATE_KIND, self.model_id(), Self::visit_state)
    }

    fn visit_state(&mut self, v: &mut dyn Visitor) -> Result<(), StateError> {
        self.plant.visit_state(v)?;
        fields!(
            v,
            self,
            driver_state,
            pedals,
            request,
            torque_limits_nm,
            adhesion_torque_nm,
            control_elapsed_s,
            stats,
            dyn_stats,
            initial_soc,
            initial_speed_mps,
            initial_stored_j,
            last,
            mark,
            given_pedals,
        );
        Ok(())
    }
}

impl Visit for DynamicStats {
    fn visit(&mut self, v: &mut dyn Visitor) {
        fields!(v, self, speed_error_sq_s, reversals);
    }
}

impl Visit for LastStep {
    fn visit(&mut self, v: &mut dyn Visitor) {
        fields!(v, self, limits, pedals, v_ref_end, grade_rad);
    }
}

impl Visit for RecordMark {
    fn visit(&mut self, v: &mut dyn Visitor) {
        fields!(v, self, time_s, ledger);
    }
}
