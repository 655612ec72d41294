//! Where the process is in its simulation, for the last line a signal leaves on stderr
//! (`stopped by SIGINT at t = 412.3 s of 1369 s (MUEV go-kart on udds, dynamic), during the
//! simulation: …`; `outputs::clean_up_on_signals`).
//!
//! A run says what it simulates ([`start`]), then its simulated time at every recorded row
//! ([`at`], one relaxed atomic store: nothing in the hot loop waits), the laps of a range
//! estimate ([`range_lap`]) and its end ([`finish`]). The signal handler reads it with
//! [`describe`]. Several runs in one command (`compare`'s two modes, `rig simulate`'s passes)
//! each start their own.

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Mutex, PoisonError};

/// The simulated time of the latest row, as `f64` bits.
static TIME_S: AtomicU64 = AtomicU64::new(0);

/// What runs, and in which phase.
static RUN: Mutex<Option<Run>> = Mutex::new(None);

struct Run {
    /// `MUEV go-kart on udds, dynamic`.
    what: String,
    /// The simulated span, s.
    start_s: f64,
    end_s: f64,
    phase: Phase,
}

#[derive(Clone, Copy, PartialEq)]
enum Phase {
    Simulating,
    Range { lap: usize },
    Done,
}

fn run() -> std::sync::MutexGuard<'static, Option<Run>> {
    RUN.lock().unwrap_or_else(PoisonError::into_inner)
}

/// A simulation of `what` over `start_s … end_s` (s of simulated time) begins.
pub fn start(what: &str, start_s: f64, end_s: f64) {
    TIME_S.store(start_s.to_bits(), Ordering::Relaxed);
    *run() = Some(Run { what: what.to_owned(), start_s, end_s, phase: Phase::Simulating });
}

/// The simulation has reached `time_s`, s.
#[inline]
pub fn at(time_s: f64) {
    TIME_S.store(time_s.to_bits(), Ordering::Relaxed);
}

/// The range estimate drives lap `lap`.
pub fn range_lap(lap: usize) {
    if let Some(r) = run().as_mut() {
        r.phase = Phase::Range { lap };
    }
}

/// The simulation is over (what follows is writing and printing).
pub fn finish() {
    if let Some(r) = run().as_mut() {
        r.phase = Phase::Done;
    }
}

/// Where the process is: `at t = 412.3 s of 1369 s (…), during the simulation`, or `None`
/// before any simulation began.
pub fn describe() -> Option<String> {
    let g = run();
    let r = g.as_ref()?;
    let t = f64::from_bits(TIME_S.load(Ordering::Relaxed));
    let span = r.end_s - r.start_s;
    Some(match r.phase {
        Phase::Simulating => {
            format!("at t = {:.1} s of {span:.0} s ({}), during the simulation", t - r.start_s, r.what)
        }
        Phase::Range { lap } => {
            format!("during the range estimate (lap {lap}), after the run's {span:.0} s ({})", r.what)
        }
        Phase::Done => format!("after the simulation ({}, {span:.0} s)", r.what),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn says_the_simulated_time_and_the_phase() {
        start("muev on udds, dynamic", 0.0, 1369.0);
        at(412.34);
        assert_eq!(
            describe().unwrap(),
            "at t = 412.3 s of 1369 s (muev on udds, dynamic), during the simulation"
        );
        range_lap(12);
        assert_eq!(
            describe().unwrap(),
            "during the range estimate (lap 12), after the run's 1369 s (muev on udds, dynamic)"
        );
        finish();
        assert_eq!(describe().unwrap(), "after the simulation (muev on udds, dynamic, 1369 s)");
    }
}
