//! A dynamic run's state as bytes (`sim/state_bytes.rs`): saved mid-run and restored into a run
//! built afresh from the same file, it steps on bit for bit as the original; a truncated, altered
//! or foreign buffer is refused with an error and leaves the run as it was.

use tractive::sim::Dynamic;
use tractive::sim::state_bytes::StateError;
use tractive::vehicle::Vehicle;

fn fresh(name: &str) -> Dynamic {
    let v = Vehicle::load(name).unwrap();
    Dynamic::new(v.clone(), v.dynamic_parts().unwrap(), None).unwrap()
}

/// `n` steps of `dt` of a reference rising at 1 m/s², from step `k0`; each record's bits.
fn drive(sim: &mut Dynamic, k0: u32, n: u32, dt: f64) -> Vec<String> {
    (k0..k0 + n)
        .map(|k| {
            let t = f64::from(k) * dt;
            let r = sim.step(t.min(8.0), (t + 0.1).min(8.0), (t + dt).min(8.0), 0.01, dt).unwrap();
            // `{:?}` prints every f64 in its shortest exact form: equal text, equal bits.
            format!("{r:?}")
        })
        .collect()
}

#[test]
fn a_restored_run_steps_on_bit_for_bit() {
    for name in ["muev", "bmw-i3"] {
        let mut a = fresh(name);
        let dt = a.recommended_dt_s().min(1e-3);
        // Mid-run: the driver's integrators, the drive's loops and clocks all away from rest.
        drive(&mut a, 0, 4000, dt);
        let bytes = a.save_state().unwrap();
        let ahead = drive(&mut a, 4000, 3000, dt);
        let mut b = fresh(name);
        b.restore_state(&bytes).unwrap();
        assert_eq!(drive(&mut b, 4000, 3000, dt), ahead, "{name}");
        assert_eq!(format!("{:?}", a.stats()), format!("{:?}", b.stats()), "{name}");
        assert_eq!(a.ledger(), b.ledger(), "{name}");
        // And restored into the run it came from, after it went on: the same again.
        a.restore_state(&bytes).unwrap();
        assert_eq!(drive(&mut a, 4000, 3000, dt), ahead, "{name}");
    }
}

#[test]
fn a_short_altered_or_foreign_state_is_refused_and_changes_nothing() {
    let mut a = fresh("muev");
    let dt = a.recommended_dt_s();
    drive(&mut a, 0, 500, dt);
    let bytes = a.save_state().unwrap();
    let mut b = fresh("muev");
    let before = format!("{:?}", b.plant().state());
    for n in [0, 7, 39, 40, bytes.len() - 8, bytes.len() - 1] {
        assert!(matches!(b.restore_state(&bytes[..n]), Err(StateError::Truncated { .. })), "{n} bytes");
    }
    let mut longer = bytes.clone();
    longer.push(0);
    assert!(matches!(b.restore_state(&longer), Err(StateError::Corrupt(_))));
    let mut altered = bytes.clone();
    altered[100] ^= 4;
    assert!(matches!(b.restore_state(&altered), Err(StateError::Corrupt(_))));
    let mut other_version = bytes.clone();
    other_version[8] = 2;
    assert!(matches!(b.restore_state(&other_version), Err(StateError::Foreign(_))));
    assert!(matches!(
        b.restore_state(b"not a state at all, just text long enough"),
        Err(StateError::Foreign(_))
    ));
    // Another vehicle's state, and the muev's with another mass, are of another model.
    let i3 = fresh("bmw-i3").save_state().unwrap();
    assert!(matches!(b.restore_state(&i3), Err(StateError::OtherModel { .. })));
    let mut heavy = Vehicle::load("muev").unwrap();
    heavy.body.curb_mass_kg += 1.0;
    heavy.body.equivalent_mass_kg += 1.0;
    let mut c = Dynamic::new(heavy.clone(), heavy.dynamic_parts().unwrap(), None).unwrap();
    assert!(matches!(c.restore_state(&bytes), Err(StateError::OtherModel { .. })));
    // A plant's state is not a run's.
    let plant_state = a.plant().save_state().unwrap();
    assert!(matches!(b.restore_state(&plant_state), Err(StateError::Foreign(_))));
    assert_eq!(format!("{:?}", b.plant().state()), before, "a refused state changed the run");
}
