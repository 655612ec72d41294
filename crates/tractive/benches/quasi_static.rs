//! Quasi-static benchmarks: one UDDS run of the default vehicle (BMW i3 preset) at 1 s steps with
//! and without recording, the same with a FASTSim-class dense motor map (72 × 96 points,
//! `examples/vehicles/bmw-i3-dense-map.toml`), and a batch of 1000 runs with varied mass and drag
//! on all cores — one simulation per rayon task, and through `sim::QuasiStaticBatch` (chunks
//! stepped side by side). The simulations are built once and `reset` between runs, as a sweep
//! would; `udds_bmw_i3_reference_kernel` is the first run through the reference step at every
//! step (`Kernel::Reference`), against the lean kernel a run without a recorder takes. Goals (issue 13): a UDDS run ≤ 40 µs on `bmw-i3`, ≤ 60 µs on the dense map; ≥ 3 M runs
//! per minute on 2 cores (the 1000-run batch ≤ 20 ms).

use criterion::{Criterion, criterion_group, criterion_main};
use rayon::prelude::*;
use std::hint::black_box;
use tractive::cycle::DriveCycle;
use tractive::sim::{Kernel, QuasiStatic, QuasiStaticBatch, QuasiStaticOptions, TimeSeries};
use tractive::vehicle::keys::{Integers, Template};
use tractive::vehicle::{RoadLoadConfig, Vehicle};

fn varied(base: &Vehicle, i: usize) -> Vehicle {
    let mut c = base.config.clone();
    c.body.payload_mass_kg += (i % 10) as f64 * 20.0;
    if let RoadLoadConfig::Physical { drag_coefficient, .. } = &mut c.road_load {
        *drag_coefficient *= 0.9 + 0.02 * (i % 11) as f64;
    }
    Vehicle::from_config(&c, None).expect("varied preset is valid")
}

fn benches(c: &mut Criterion) {
    let vehicle = Vehicle::load("bmw-i3").expect("preset");
    let udds = DriveCycle::builtin("udds").expect("cycle");
    let fresh = QuasiStatic::new(vehicle.clone(), None).expect("sim");

    let mut reused = fresh.clone();
    c.bench_function("udds_bmw_i3_no_recording", |b| {
        b.iter(|| {
            reused.reset(None).expect("valid SOC");
            reused.run(black_box(&udds), &mut ());
            black_box(reused.state().battery.soc)
        })
    });
    // The same run through the reference step at every step (`Kernel::Reference`, what a recorded
    // run takes), to compare with the lean kernel above in one bench run.
    let mut reference = fresh.clone();
    reference.set_options(QuasiStaticOptions { kernel: Kernel::Reference });
    c.bench_function("udds_bmw_i3_reference_kernel", |b| {
        b.iter(|| {
            reference.reset(None).expect("valid SOC");
            reference.run(black_box(&udds), &mut ());
            black_box(reference.state().battery.soc)
        })
    });
    let dense =
        Vehicle::load(concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/vehicles/bmw-i3-dense-map.toml"))
            .expect("example vehicle");
    let mut dense_sim = QuasiStatic::new(dense, None).expect("sim");
    c.bench_function("udds_dense_map_no_recording", |b| {
        b.iter(|| {
            dense_sim.reset(None).expect("valid SOC");
            dense_sim.run(black_box(&udds), &mut ());
            black_box(dense_sim.state().battery.soc)
        })
    });
    c.bench_function("udds_bmw_i3_recording", |b| {
        b.iter(|| {
            let mut sim = fresh.clone();
            let mut ts = TimeSeries::with_capacity(udds.len());
            sim.run(black_box(&udds), &mut ts);
            black_box(ts.len())
        })
    });
    let mut sims: Vec<QuasiStatic> =
        (0..1000).map(|i| QuasiStatic::new(varied(&vehicle, i), None).expect("sim")).collect();
    c.bench_function("batch_1000_udds_rayon", |b| {
        b.iter(|| {
            let socs: Vec<f64> = sims
                .par_iter_mut()
                .map(|sim| {
                    sim.reset(None).expect("valid SOC");
                    sim.run(&udds, &mut ());
                    sim.state().battery.soc
                })
                .collect();
            black_box(socs)
        })
    });
    // A sweep run's vehicle: the file's whole way (what every run took before `vehicle/keys.rs`'s
    // fast path: a validated config with the value set, through `Vehicle::from_config`) and the
    // fast path (only the key's section).
    let mut config = vehicle.config.clone();
    c.bench_function("sweep_vehicle_from_config", |b| {
        b.iter(|| {
            config.body.curb_mass_kg = black_box(1250.0);
            black_box(Vehicle::from_config(&config, None).expect("valid").body.mass_kg)
        })
    });
    let template = Template::new(&vehicle, &["body.curb_mass_kg".to_owned()]).expect("key");
    c.bench_function("sweep_vehicle_template", |b| {
        b.iter(|| {
            black_box(template.vehicle(&[black_box(1250.0)], Integers::Refuse).expect("valid").body.mass_kg)
        })
    });
    let mut batch =
        QuasiStaticBatch::new((0..1000).map(|i| varied(&vehicle, i)).collect(), None).expect("batch");
    c.bench_function("batch_1000_udds_side_by_side", |b| {
        b.iter(|| {
            batch.run(black_box(&udds));
            black_box(batch.sims()[999].state().battery.soc)
        })
    });
}

criterion_group!(quasi_static, benches);
criterion_main!(quasi_static);
