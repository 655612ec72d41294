//! The wall-clock schedule of a master run: exchange `j` of the schedule is released at the
//! absolute time `base + j·H` (absolute deadlines: a late exchange does not delay the grid, so
//! errors do not accumulate as they would with a relative `sleep(H)`). The master sleeps until
//! `spin_s` before the release, then spins on the monotonic clock; the lateness of the start
//! behind the release is the jitter. An exchange that ends after the next release is an overrun:
//! - `skip`: the releases that passed are dropped, the next exchange waits for the next release
//!   on the same grid;
//! - `extend`: the next exchange starts at once and the grid is re-based at that moment, so every
//!   later release shifts by the lateness;
//! - `abort`: the run stops with an error naming the exchange and the lateness.

use std::time::{Duration, Instant};

use super::jitter::Histogram;
use super::log::ExchangeLog;
use super::master::{Master, MasterError, OverrunPolicy, OverrunStats, WallClockOptions};

/// Waits until `release`: sleeps to `spin` before it, then spins.
#[inline]
fn wait_until(release: Instant, spin: Duration) {
    let now = Instant::now();
    if release > now + spin {
        std::thread::sleep(release - now - spin);
    }
    while Instant::now() < release {
        std::hint::spin_loop();
    }
}

/// Runs `steps` exchanges of `master` on the wall clock.
pub(super) fn run_wall_clock(
    master: &mut Master<'_>,
    steps: u64,
    opts: &WallClockOptions,
    log: &mut dyn ExchangeLog,
    jitter: &mut Histogram,
    exec: &mut Histogram,
    overrun: &mut OverrunStats,
) -> Result<(), MasterError> {
    let h = master.step_s();
    let period = Duration::from_secs_f64(h);
    let spin = Duration::from_secs_f64(opts.spin_s.clamp(0.0, 1.0));
    // The grid: release `j` at `base + j·H`.
    let mut base = Instant::now() + period;
    let mut j: u64 = 0;
    for _ in 0..steps {
        let release = base + period.mul_f64(j as f64);
        wait_until(release, spin);
        let start = Instant::now();
        jitter.record((start - release).as_secs_f64());
        let exchange = master.exchange_index();
        let time_s = master.time_s();
        master.exchange_once(log)?;
        let done = Instant::now();
        exec.record((done - start).as_secs_f64());
        let next = release + period;
        if done <= next {
            j += 1;
            continue;
        }
        let late = (done - next).as_secs_f64();
        overrun.overruns += 1;
        overrun.max_late_s = overrun.max_late_s.max(late);
        match opts.overrun {
            OverrunPolicy::Abort => {
                return Err(MasterError::Overrun { exchange, time_s, late_s: late, step_s: h });
            }
            OverrunPolicy::Skip => {
                // The first release after `done` on the same grid.
                let passed = ((done - base).as_secs_f64() / h).floor() as u64 + 1;
                overrun.skipped_releases += passed - (j + 1);
                j = passed;
            }
            OverrunPolicy::Extend => {
                overrun.extended_s += late;
                base = done;
                j = 0;
            }
        }
    }
    Ok(())
}
