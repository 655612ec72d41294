//! Wall-clock jitter of the co-simulation master on this machine: the driver and vehicle slaves
//! (bmw-i3, NEDC from t = 0) in closed loop at 1 kHz and 10 kHz for `TRACTIVE_JITTER_S` seconds
//! each (default 20), under the normal scheduler and with `SCHED_FIFO` 50 pinned to the last
//! CPU (when permitted; refusals printed). Prints one Markdown row per run for BENCHMARKS.md.
//!
//! `cargo bench -p tractive --bench cosim_jitter` (`TRACTIVE_JITTER_S=5` for shorter runs).

use tractive::cosim::{
    Clock, MasterBuilder, MasterOptions, OverrunPolicy, RealTimeRequest, SlaveOptions, WallClockOptions,
};
use tractive::cycle::DriveCycle;
use tractive::sim::dynamic::{DriverSlave, VehicleSlave};
use tractive::vehicle::Vehicle;

fn main() {
    let seconds: f64 = std::env::var("TRACTIVE_JITTER_S").ok().and_then(|s| s.parse().ok()).unwrap_or(20.0);
    let i3 = Vehicle::load("bmw-i3").unwrap();
    let nedc = DriveCycle::builtin("nedc").unwrap();
    let cpus = std::thread::available_parallelism().map_or(1, |n| n.get());
    println!(
        "| rate | scheduler | exchanges | jitter mean µs | p50 µs | p99 µs | max µs | exchange mean µs | max µs | overruns |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|");
    for rate_hz in [1_000.0, 10_000.0] {
        for rt in [false, true] {
            let h = 1.0 / rate_hz;
            let veh = VehicleSlave::new("vehicle", i3.clone(), None, h).unwrap();
            let drv = DriverSlave::new("driver", i3.clone(), i3.dynamic_parts().unwrap(), nedc.clone());
            let mut m = MasterBuilder::new()
                .slave(drv, SlaveOptions::default())
                .slave(veh, SlaveOptions::default())
                .connect_all(&tractive::sim::dynamic::driver_slave::VEHICLE_TO_DRIVER)
                .connect_all(&tractive::sim::dynamic::driver_slave::DRIVER_TORQUE_TO_VEHICLE)
                .connect_all(&tractive::sim::dynamic::driver_slave::DRIVER_TO_VEHICLE)
                .build(MasterOptions::new(h, 0.0).unwrap())
                .unwrap();
            let realtime = if rt {
                RealTimeRequest { fifo_priority: Some(50), cpu: Some(cpus - 1) }
            } else {
                RealTimeRequest::default()
            };
            let clock = Clock::WallClock(WallClockOptions {
                overrun: OverrunPolicy::Skip,
                realtime,
                ..WallClockOptions::default()
            });
            let r = m.run(seconds, &clock, &mut ()).unwrap();
            for w in &r.warnings {
                eprintln!("warning: {w}");
            }
            let j = r.jitter.unwrap();
            let us = |s: f64| s * 1e6;
            let sched = match (r.realtime.fifo_priority, r.realtime.cpu) {
                (Some(p), Some(c)) => format!("SCHED_FIFO {p}, CPU {c}"),
                (Some(p), None) => format!("SCHED_FIFO {p}"),
                (None, Some(c)) => format!("normal, CPU {c}"),
                (None, None) => "normal".into(),
            };
            println!(
                "| {} kHz | {sched} | {} | {:.1} | {:.0} | {:.0} | {:.0} | {:.1} | {:.0} | {} |",
                rate_hz / 1e3,
                r.exchanges,
                us(j.mean_s),
                us(j.p50_s),
                us(j.p99_s),
                us(j.max_s),
                us(r.exchange_time.mean_s),
                us(r.exchange_time.max_s),
                r.overrun.overruns
            );
        }
    }
}
