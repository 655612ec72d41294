//! Real-time scheduling of the thread that runs a wall-clock master: `SCHED_FIFO` at a given
//! priority (`thread-priority`) and pinning to one CPU (`core_affinity`), each only when asked
//! for and when the system permits it. Refusal is not an error: the run goes on under the normal
//! scheduler and the refusal comes back as a warning in the run's report (the library prints
//! nothing). Unix only for `SCHED_FIFO`; elsewhere it is reported as not available.

/// What the caller asks of the scheduler for a wall-clock run.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct RealTimeRequest {
    /// `SCHED_FIFO` at this priority (1 … 99), if set.
    pub fifo_priority: Option<u8>,
    /// Pin the thread to this CPU index, if set.
    pub cpu: Option<usize>,
}

/// What was granted.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct RealTimeStatus {
    /// `SCHED_FIFO` at this priority was set.
    pub fifo_priority: Option<u8>,
    /// The thread was pinned to this CPU.
    pub cpu: Option<usize>,
    /// What was asked for and refused, in words.
    pub warnings: Vec<String>,
}

/// Applies `req` to the calling thread; what is refused becomes a warning.
pub fn apply(req: &RealTimeRequest) -> RealTimeStatus {
    let mut status = RealTimeStatus::default();
    if let Some(p) = req.fifo_priority {
        match set_fifo(p) {
            Ok(()) => status.fifo_priority = Some(p),
            Err(e) => status.warnings.push(format!(
                "SCHED_FIFO at priority {p} was refused ({e}); running under the normal scheduler"
            )),
        }
    }
    if let Some(cpu) = req.cpu {
        let ids = core_affinity::get_core_ids().unwrap_or_default();
        match ids.iter().find(|c| c.id == cpu) {
            Some(&id) if core_affinity::set_for_current(id) => status.cpu = Some(cpu),
            Some(_) => {
                status.warnings.push(format!("pinning to CPU {cpu} was refused; the thread may migrate"))
            }
            None => status.warnings.push(format!(
                "no CPU {cpu} (this machine has {} CPUs, 0 … {}); the thread is not pinned",
                ids.len(),
                ids.len().saturating_sub(1)
            )),
        }
    }
    status
}

/// Puts the calling thread back under the normal scheduler (after a run that set `SCHED_FIFO`).
pub fn restore(status: &RealTimeStatus) {
    #[cfg(unix)]
    if status.fifo_priority.is_some() {
        use thread_priority::unix::{
            NormalThreadSchedulePolicy, ThreadSchedulePolicy, set_thread_priority_and_policy,
            thread_native_id,
        };
        use thread_priority::{ThreadPriority, ThreadPriorityValue};
        if let Ok(v) = ThreadPriorityValue::try_from(0u8) {
            // Best effort: a thread allowed SCHED_FIFO is allowed SCHED_OTHER.
            let back = set_thread_priority_and_policy(
                thread_native_id(),
                ThreadPriority::Crossplatform(v),
                ThreadSchedulePolicy::Normal(NormalThreadSchedulePolicy::Other),
            );
            debug_assert!(back.is_ok(), "{back:?}");
        }
    }
    #[cfg(not(unix))]
    let _ = status;
}

#[cfg(unix)]
fn set_fifo(priority: u8) -> Result<(), String> {
    use thread_priority::unix::{
        RealtimeThreadSchedulePolicy, ThreadSchedulePolicy, set_thread_priority_and_policy, thread_native_id,
    };
    use thread_priority::{ThreadPriority, ThreadPriorityValue};
    if !(1..=99).contains(&priority) {
        return Err(format!("priority {priority} is outside 1 … 99"));
    }
    let value = ThreadPriorityValue::try_from(priority).map_err(|e| e.to_string())?;
    set_thread_priority_and_policy(
        thread_native_id(),
        ThreadPriority::Crossplatform(value),
        ThreadSchedulePolicy::Realtime(RealtimeThreadSchedulePolicy::Fifo),
    )
    .map_err(|e| format!("{e:?}"))
}

#[cfg(not(unix))]
fn set_fifo(_priority: u8) -> Result<(), String> {
    Err("SCHED_FIFO exists only on Unix".into())
}
