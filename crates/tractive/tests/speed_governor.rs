//! `[motor_controller.speed_governor]` in a vehicle file: refused where it cannot act, its keys
//! checked by name (the law itself: `control/speed_governor.rs`'s unit tests; the golf cart at
//! 003's 21.398 km/h: `tests/validation_cases.rs`).

use std::path::Path;

use tractive::presets::vehicle_toml;
use tractive::vehicle::Vehicle;

fn error(text: &str) -> String {
    Vehicle::from_toml_str(text, "edited", None).unwrap_err().to_string()
}

#[test]
fn governor_keys_are_checked_by_name() {
    let gc = vehicle_toml("golf-cart").unwrap();
    let e = error(&gc.replace("proportional_band_rpm = 100.0", "proportional_band_rpm = 4000.0"));
    assert!(e.contains("motor_controller.speed_governor.proportional_band_rpm"), "{e}");
    let e = error(&gc.replace("integral_time_s = 2.0", "integral_time_s = 0.0"));
    assert!(e.contains("motor_controller.speed_governor.integral_time_s"), "{e}");
    let e = error(&gc.replace("integral_time_s = 2.0", "integral_time_s = 2.0\ngain = 1.0"));
    assert!(e.contains("gain"), "{e}");
}

#[test]
fn governor_is_refused_where_it_cannot_act() {
    let block = "\n[motor_controller.speed_governor]\nproportional_band_rpm = 100.0\nintegral_time_s = 1.0\n";
    let alltrax = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/vehicles/muev-alltrax.toml"),
    )
    .unwrap();
    let e = error(&alltrax.replace("\n[converter]", &format!("{block}\n[converter]")));
    assert!(e.contains("motor_controller.speed_governor") && e.contains("Alltrax"), "{e}");
    let pmsm = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/vehicles/bmw-i3-pmsm.toml"),
    )
    .unwrap();
    let e = error(&pmsm.replace("\n[converter]", &format!("{block}\n[converter]")));
    assert!(e.contains("motor_controller.speed_governor") && e.contains("DC drives"), "{e}");
}
