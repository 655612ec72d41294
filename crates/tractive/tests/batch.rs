//! The batch API (`sim::batch`): many vehicles through one cycle, stepped side by side on all
//! cores, give each vehicle's summary exactly as its own run does — every figure bit for bit
//! (compared as JSON, which writes each number in its shortest exact form), a run the battery
//! stops and a vehicle that cannot start included.

use tractive::cycle::DriveCycle;
use tractive::presets::{VEHICLES, vehicle_toml};
use tractive::sim::{QuasiStaticBatch, RunOptions, Summary, run_quasi_static, run_quasi_static_batch};
use tractive::vehicle::Vehicle;

fn json(s: &Summary) -> String {
    serde_json::to_string(s).unwrap()
}

/// Every preset, a MUEV with a pack that stops on UDDS (10 Ah: cut off at its power peak), and
/// the BMW i3 at a lower mass.
fn vehicles() -> Vec<Vehicle> {
    let mut out: Vec<Vehicle> = VEHICLES.iter().map(|p| Vehicle::load(p.name).unwrap()).collect();
    let small = vehicle_toml("muev").unwrap().replacen("capacity_ah = 44.0", "capacity_ah = 10.0", 1);
    out.push(Vehicle::from_toml_str(&small, "small.toml", None).unwrap());
    let light = vehicle_toml("bmw-i3").unwrap().replacen("curb_mass_kg = 1195.0", "curb_mass_kg = 900.0", 1);
    out.push(Vehicle::from_toml_str(&light, "light.toml", None).unwrap());
    out
}

#[test]
fn a_batch_gives_every_vehicle_its_own_runs_summary() {
    let cycle = DriveCycle::builtin("udds").unwrap();
    let vehicles = vehicles();
    for range in [false, true] {
        let opts = RunOptions { range, ..RunOptions::default() };
        let alone: Vec<String> =
            vehicles.iter().map(|v| json(&run_quasi_static(v, &cycle, &opts).unwrap().summary)).collect();
        let together = run_quasi_static_batch(vehicles.clone(), &cycle, &opts);
        assert_eq!(together.len(), vehicles.len());
        for ((a, b), v) in alone.iter().zip(&together).zip(&vehicles) {
            assert_eq!(a, &json(b.as_ref().unwrap()), "{} (range: {range})", v.name);
        }
    }
    let stopped =
        run_quasi_static_batch(vec![vehicles[vehicles.len() - 2].clone()], &cycle, &RunOptions::default());
    assert!(stopped[0].as_ref().unwrap().battery_cutoff_at_s.is_some(), "the small pack stops the run");
}

#[test]
fn a_vehicle_that_cannot_start_is_its_own_error() {
    let cycle = DriveCycle::builtin("udds").unwrap();
    let v = Vehicle::load("bmw-i3").unwrap();
    // The i3's SOC window is [0.08, 0.95]: 0.99 is refused, the other runs are not affected.
    let opts = RunOptions { soc0: Some(0.99), ..RunOptions::default() };
    let out = run_quasi_static_batch(vec![v.clone()], &cycle, &opts);
    assert_eq!(out[0].as_ref().unwrap_err().field(), "battery.soc_initial");
    let mut batch = QuasiStaticBatch::new(vec![v.clone(), v.clone()], Some(0.5)).unwrap();
    batch.run(&cycle);
    batch.run(&cycle);
    let want = json(
        &run_quasi_static(&v, &cycle, &RunOptions { soc0: Some(0.5), ..RunOptions::default() })
            .unwrap()
            .summary,
    );
    for s in batch.summaries(&cycle) {
        assert_eq!(json(&s), want, "a batch run twice starts each time from the initial state");
    }
}

/// The step's pack at one state (`Pack::at`, worked out once per step) answers every demand as the
/// pack itself does, bit for bit: every preset's pack, across its SOC window, discharging,
/// charging, at and beyond its limits.
#[test]
fn the_pack_at_a_state_answers_as_the_pack() {
    for p in VEHICLES {
        let pack = Vehicle::load(p.name).unwrap().battery;
        for k in 0..=20 {
            let soc = pack.soc_min() + (pack.soc_max() - pack.soc_min()) * f64::from(k) / 20.0;
            let s = pack.state_at_soc(soc);
            let at = pack.at(&s);
            assert_eq!(
                at.max_charge_power_w().to_bits(),
                pack.max_charge_power_w(&s).to_bits(),
                "{}",
                p.name
            );
            assert_eq!(
                at.max_discharge_power_w().to_bits(),
                pack.max_discharge_power_w(&s).to_bits(),
                "{}",
                p.name
            );
            let p_max = pack.max_discharge_power_w(&s);
            for demand in [0.0, 1.0, 0.3 * p_max, p_max, 2.0 * p_max + 1.0, -1.0, -5e3, -1e9, f64::NAN] {
                let (a, b) = (at.solve_power(demand), pack.solve_power(&s, demand));
                assert_eq!(format!("{a:?}"), format!("{b:?}"), "{} at SOC {soc}, {demand} W", p.name);
            }
        }
    }
}
