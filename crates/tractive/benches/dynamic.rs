//! Dynamic-mode benchmarks: the MUEV preset (separately excited DC machine, armature and field
//! currents as states, averaged choppers, PI current loops, PI + anticipative driver, Shepherd
//! battery) at a 0.1 ms fixed RK4 step:
//!
//! - `muev_udds_0p1ms_13.7M_steps`: the whole UDDS (1369 s, 13.69 M steps) — the figure,
//!   goal faster than 1000× real time on one core. The MUEV cannot follow UDDS's 91 km/h: from
//!   about 200 s to 300 s it runs at full throttle, field weakened, on its battery's limit, where
//!   the drive backs its torque off every millisecond — the costly part of the cycle.
//! - `muev_udds_first_100s_0p1ms_1M_steps`: its first 100 s (no limit reached), the per-step cost
//!   of the plant and the current loops alone.
//! - `muev_udds_exp_midpoint_0p32ms_4.3M_steps`: the whole UDDS with the exponential midpoint
//!   rule at the MUEV's own 0.32 ms step (`--solver exp-midpoint`; its errors against the
//!   0.01 ms reference: BENCHMARKS.md, "work-precision").

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use std::time::Duration;
use tractive::cycle::DriveCycle;
use tractive::sim::{Dynamic, DynamicOptions, Solver};
use tractive::vehicle::Vehicle;

fn benches(c: &mut Criterion) {
    let vehicle = Vehicle::load("muev").expect("preset");
    let udds = DriveCycle::builtin("udds").expect("cycle");
    let n = 101;
    let first_100s = DriveCycle::new(
        "udds-100s",
        udds.time_s()[..n].to_vec(),
        udds.speed_mps()[..n].to_vec(),
        vec![0.0; n],
    )
    .expect("cycle");
    let opts = DynamicOptions::new(1e-4, 1.0).expect("options");
    let fresh = Dynamic::new(vehicle.clone(), vehicle.dynamic_parts().expect("parts"), None).expect("sim");
    let mut group = c.benchmark_group("dynamic");
    group.sample_size(10);
    group.bench_function("muev_udds_first_100s_0p1ms_1M_steps", |b| {
        b.iter(|| {
            let mut sim = fresh.clone();
            sim.run(black_box(&first_100s), &opts, &mut ()).expect("run");
            black_box(sim.soc())
        })
    });
    group.measurement_time(Duration::from_secs(70));
    group.bench_function("muev_udds_0p1ms_13.7M_steps", |b| {
        b.iter(|| {
            let mut sim = fresh.clone();
            sim.run(black_box(&udds), &opts, &mut ()).expect("run");
            black_box(sim.soc())
        })
    });
    let exp =
        DynamicOptions::new(0.32e-3, 1.0).and_then(|o| o.with_solver(Solver::ExpMidpoint)).expect("options");
    group.bench_function("muev_udds_exp_midpoint_0p32ms_4.3M_steps", |b| {
        b.iter(|| {
            let mut sim = fresh.clone();
            sim.run(black_box(&udds), &exp, &mut ()).expect("run");
            black_box(sim.soc())
        })
    });
    group.finish();
}

criterion_group!(dynamic, benches);
criterion_main!(dynamic);
