//! The library in a dozen lines: the BMW i3 preset on UDDS, its consumption and the energy audit.
//! `cargo run --release -p tractive --example udds_energy [REPEATS] [VEHICLE]` — REPEATS > 1 reruns
//! the simulation (for profiling, e.g. under `valgrind --tool=callgrind`); VEHICLE is a preset or a
//! file (default `bmw-i3`; `examples/vehicles/bmw-i3-dense-map.toml` for the 72 × 96 map).

use tractive::cycle::DriveCycle;
use tractive::sim::{QuasiStatic, Summary};
use tractive::vehicle::Vehicle;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let repeats: usize = std::env::args().nth(1).map_or(Ok(1), |s| s.parse())?;
    let vehicle = Vehicle::load(&std::env::args().nth(2).unwrap_or_else(|| "bmw-i3".into()))?;
    let cycle = DriveCycle::builtin("udds")?;
    let mut sim = QuasiStatic::new(vehicle, None)?;
    for _ in 0..repeats {
        sim.reset(None)?;
        sim.run(&cycle, &mut ());
    }
    let s = Summary::new(&sim, &cycle, None);
    println!(
        "{} on {}: {:.1} Wh/km, SOC {:.4} → {:.4}",
        s.vehicle, s.cycle, s.battery_net_wh_per_km, s.soc_initial, s.soc_final
    );
    // Physics the example stands for: the books close and the figure is an EV's.
    assert!(s.audit_residual_fraction < 1e-9, "audit residual {}", s.audit_residual_fraction);
    assert!((60.0..200.0).contains(&s.battery_net_wh_per_km));
    Ok(())
}
