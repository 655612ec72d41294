//! The open plant's gear stage and wheel-on-roller contact (issue 8's build list; the rig of 002):
//! each against its closed form and by its energy balance (the ledger closes).
//!
//! The drive in every case is ELBA's constant-efficiency BLDC on an ideal supply in torque mode,
//! whose shaft torque is its reference exactly, so each node's acceleration is a closed form.

use tractive::drive::{Drive, drive_for};
use tractive::mechanics::{Gear, LoadTorque, Shaft, SlipLaw, WheelOnRoller};
use tractive::plant::{Channel, DriveMode, Initial, Plant, PlantBuilder, Store};
use tractive::vehicle::{Auxiliaries, Vehicle};

fn bldc() -> Drive {
    let v = Vehicle::load("elba").unwrap();
    drive_for(&v.machine, v.motor_controller.as_ref(), v.converter).unwrap()
}

fn supply() -> PlantBuilder {
    PlantBuilder::new()
        .bus("supply", Store::Ideal { voltage_v: 48.0, resistance_ohm: 0.01 }, Auxiliaries::none())
        .unwrap()
}

fn run(p: &mut Plant, h: f64, t: f64) {
    for _ in 0..(t / h).round() as usize {
        p.step(h).unwrap();
    }
}

/// A drive through a 24/11 chain (η 0.9 motoring, 0.8 generating) on a frictionless shaft.
fn geared(j: f64) -> Plant {
    let mut b = supply();
    let s = b.shaft("roller", Shaft::new("j", j, None).unwrap(), None).unwrap();
    let gear = Gear::new("chain", 24.0 / 11.0, 0.9, 0.8).unwrap();
    b.drive_geared("motor", bldc(), s, DriveMode::Torque, gear).unwrap();
    b.build(&Initial::default()).unwrap()
}

#[test]
fn a_chain_stage_passes_t_n_eta_motoring_and_t_n_over_eta_generating() {
    let (j, n, t) = (0.05, 24.0 / 11.0, 2.0);
    // Motoring from rest: α = T·n·η_m/J; the loss (1 − η_m)·T·n·ω integrates to (1 − η_m)·T·n·α·t²/2.
    let mut p = geared(j);
    p.set_input("motor.torque_ref_nm", t).unwrap();
    run(&mut p, 1e-3, 1.0);
    let alpha = t * n * 0.9 / j;
    let w = p.output("roller.speed_radps").unwrap();
    assert!((w / alpha - 1.0).abs() < 1e-9, "{w} vs {alpha}");
    assert!((p.output("motor.motor_speed_radps").unwrap() - n * w).abs() < 1e-9 * w);
    let loss = p.channel_j(Channel::GearLoss);
    assert!((loss / (0.1 * t * n * alpha * 0.5) - 1.0).abs() < 1e-9, "{loss}");
    assert!(p.audit().residual_fraction < 1e-9, "{:?}", p.audit());

    // Generating from 40 rad/s (still turning forward after 0.2 s): the shaft is braked by T·n/η_g, the drive gets T·n·ω less the loss
    // (1/η_g − 1)·|T|·n·ω.
    let mut p = geared(j);
    p.set_initial_motion(0.0, 0, 40.0);
    p.set_input("motor.torque_ref_nm", -t).unwrap();
    run(&mut p, 1e-3, 0.2);
    let alpha = -t * n / 0.8 / j;
    let w = p.output("roller.speed_radps").unwrap();
    assert!(w > 0.0 && (w - (40.0 + alpha * 0.2)).abs() < 1e-9 * 40.0, "{w}");
    let mean_w = 40.0 + 0.5 * alpha * 0.2;
    let loss = p.channel_j(Channel::GearLoss);
    assert!((loss / ((1.0 / 0.8 - 1.0) * t * n * mean_w * 0.2) - 1.0).abs() < 1e-9, "{loss}");
    assert!(p.audit().residual_fraction < 1e-9, "{:?}", p.audit());
}

#[test]
fn a_gear_stage_on_a_vehicle_node_is_refused() {
    let v = Vehicle::load("elba").unwrap();
    let mut b = supply();
    let node = b
        .vehicle(
            "vehicle",
            tractive::plant::VehicleBody {
                body: v.body.clone(),
                road_load: v.road_load,
                driveline: v.driveline,
            },
        )
        .unwrap();
    let gear = Gear::ideal("chain", 2.0).unwrap();
    let e = b.drive_geared("motor", bldc(), node, DriveMode::Torque, gear).unwrap_err();
    assert!(e.to_string().contains("driveline"), "{e}");
}

const R_W: f64 = 0.28;
const R_R: f64 = 0.0665;

/// ELBA's wheel on a roller: its BLDC through a final drive of 10 (η 0.95) on the wheel, the
/// wheel (with `slip` or without) on a roller of inertia `j_r` with an optional viscous load.
fn on_roller(j_r: f64, j_w: f64, rolling: [f64; 2], slip: Option<SlipLaw>, load: Option<[f64; 3]>) -> Plant {
    let mut b = supply();
    let load = load.map(|c| LoadTorque { coefficients: c });
    let roller = b.shaft("roller", Shaft::new("j", j_r, None).unwrap(), load).unwrap();
    let contact = WheelOnRoller::new("contact", R_W, R_R, j_w, rolling, slip).unwrap();
    let wheel = b.wheel_on_roller("wheel", contact, roller).unwrap();
    let gear = Gear::new("final_drive", 10.0, 0.95, 0.95).unwrap();
    b.drive_geared("bldc", bldc(), wheel, DriveMode::Torque, gear).unwrap();
    b.build(&Initial::default()).unwrap()
}

#[test]
fn a_wheel_on_a_roller_without_slip_is_one_inertia_with_the_wheel_reflected() {
    // α_r = (T·N·η·r_r/r_w − c0·r_r)/(J_r + J_w·(r_r/r_w)²), from 10 rad/s (beyond the sign band)
    // for 0.5 s (the BLDC stays below its 3000 rpm and 1 kW).
    let (j_r, j_w, c0, t) = (0.01, 0.4, 3.0, 1.5);
    let k = R_R / R_W;
    let mut p = on_roller(j_r, j_w, [c0, 0.0], None, None);
    assert_eq!(p.state_names().iter().filter(|n| n.ends_with("speed_radps")).count(), 1, "one node state");
    p.set_initial_motion(0.0, 0, 10.0);
    p.set_input("bldc.torque_ref_nm", t).unwrap();
    run(&mut p, 1e-3, 0.5);
    let alpha = (t * 10.0 * 0.95 * k - c0 * R_R) / (j_r + j_w * k * k);
    let o = |n: &str| p.output(n).unwrap();
    let w_r = o("roller.speed_radps");
    assert!((w_r - (10.0 + 0.5 * alpha)).abs() < 1e-9 * w_r, "{w_r} vs {}", 10.0 + 0.5 * alpha);
    assert!((o("wheel_contact.wheel_speed_radps") - w_r * k).abs() < 1e-12 * w_r);
    assert!((o("bldc.motor_speed_radps") - 10.0 * w_r * k).abs() < 1e-9 * w_r);
    assert!((o("roller.acceleration_radps2") - alpha).abs() < 1e-9 * alpha);
    // The wheel pushes the roller with what its torque leaves after its own inertia.
    let f = (t * 10.0 * 0.95 - j_w * alpha * k) / R_W;
    assert!((o("wheel_contact.force_n") - f).abs() < 1e-9 * f, "{} vs {f}", o("wheel_contact.force_n"));
    assert!((o("wheel_contact.rolling_force_n") - c0).abs() < 1e-12);
    // Rolling loss c0·∫v dt over the run; kinetic energy of the merged inertia; the ledger closes.
    let distance = (10.0 * 0.5 + 0.5 * alpha * 0.25) * R_R;
    let rolling = p.channel_j(Channel::ContactRolling);
    assert!((rolling / (c0 * distance) - 1.0).abs() < 1e-6, "{rolling} vs {}", c0 * distance);
    assert_eq!(p.channel_j(Channel::SlipLoss), 0.0);
    let audit = p.audit();
    assert!(audit.residual_fraction < 1e-9, "{audit:?}");
    let ke = 0.5 * (j_r + j_w * k * k) * (w_r * w_r - 100.0);
    assert!((audit.stored_delta_j / ke - 1.0).abs() < 1e-9, "{audit:?} vs {ke}");
}

#[test]
fn a_slipping_wheel_settles_at_the_slip_its_force_needs() {
    // Steady state with a viscous roller load c1: F = T·N·η/r_w − c0, ω_r = F·r_r/c1, and the
    // slip s = F/(k·F_n) = (v_w − v_r)/v_w.
    let (c0, c1, t, f_n, k) = (1.0, 0.05, 2.0, 500.0, 20.0);
    let law = SlipLaw::new("slip", f_n, k, 0.8, 1.0).unwrap();
    let mut p = on_roller(0.01, 0.5, [c0, 0.0], Some(law), Some([0.0, c1, 0.0]));
    p.set_input("bldc.torque_ref_nm", t).unwrap();
    run(&mut p, 2e-4, 15.0);
    let f = t * 10.0 * 0.95 / R_W - c0;
    let (w_r, s) = (f * R_R / c1, f / (k * f_n));
    let w_w = w_r * R_R / (1.0 - s) / R_W;
    let o = |n: &str| p.output(n).unwrap();
    assert!((o("roller.speed_radps") / w_r - 1.0).abs() < 1e-6, "{} vs {w_r}", o("roller.speed_radps"));
    assert!((o("wheel.speed_radps") / w_w - 1.0).abs() < 1e-6, "{} vs {w_w}", o("wheel.speed_radps"));
    assert!((o("wheel_contact.slip") / s - 1.0).abs() < 1e-6, "{} vs {s}", o("wheel_contact.slip"));
    assert!((o("wheel_contact.force_n") / f - 1.0).abs() < 1e-6);
    // At steady state the slip loss runs at F·(v_w − v_r) = F·s·v_w.
    let audit = p.audit();
    assert!(audit.residual_fraction < 1e-6, "{audit:?}");
    assert!(p.channel_j(Channel::SlipLoss) > 0.0 && p.channel_j(Channel::ContactRolling) > 0.0);
}

#[test]
fn a_wheel_beyond_adhesion_slides_at_mu_times_the_load() {
    // Wheel at 20 rad/s on a roller at rest: the slip is 1, the force μ·F_n; the wheel accelerates
    // at (T·N·η − μ·F_n·r_w)/J_w, the roller at μ·F_n·r_r/J_r (no rolling resistance, no load).
    let (f_n, mu, t, j_w, j_r) = (20.0, 0.5, 2.0, 0.5, 0.1);
    let law = SlipLaw::new("slip", f_n, 20.0, mu, 1.0).unwrap();
    let mut b = supply();
    let roller = b.shaft("roller", Shaft::new("j", j_r, None).unwrap(), None).unwrap();
    let contact = WheelOnRoller::new("contact", R_W, R_R, j_w, [0.0, 0.0], Some(law)).unwrap();
    let wheel = b.wheel_on_roller("wheel", contact, roller).unwrap();
    let gear = Gear::new("final_drive", 5.0, 1.0, 1.0).unwrap();
    b.drive_geared("bldc", bldc(), wheel, DriveMode::Torque, gear).unwrap();
    let mut p = b.build(&Initial::default()).unwrap();
    p.set_initial_motion(0.0, 1, 20.0);
    p.set_input("bldc.torque_ref_nm", t).unwrap();
    run(&mut p, 1e-4, 0.5);
    let (a_w, a_r) = ((t * 5.0 - mu * f_n * R_W) / j_w, mu * f_n * R_R / j_r);
    let o = |n: &str| p.output(n).unwrap();
    assert!((o("wheel.speed_radps") - (20.0 + 0.5 * a_w)).abs() < 1e-9 * 20.0, "{}", o("wheel.speed_radps"));
    assert!((o("roller.speed_radps") - 0.5 * a_r).abs() < 1e-9, "{}", o("roller.speed_radps"));
    assert!((o("wheel_contact.force_n") - mu * f_n).abs() < 1e-12);
    // Slip loss μ·F_n·∫(v_w − v_r) dt, closed form for the two ramps.
    let dv = |t: f64| (20.0 * t + 0.5 * a_w * t * t) * R_W - 0.5 * a_r * t * t * R_R;
    let loss = p.channel_j(Channel::SlipLoss);
    assert!((loss / (mu * f_n * dv(0.5)) - 1.0).abs() < 1e-9, "{loss} vs {}", mu * f_n * dv(0.5));
    assert!(p.audit().residual_fraction < 1e-9, "{:?}", p.audit());
}
