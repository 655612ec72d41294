//! 004's virtual bench (issue 11): the motor under test in torque mode and the load machine in
//! speed mode on one compliant shaft, with the bench friction, its feed-forward and the torque
//! estimate from the phase currents — against closed forms, and its energy ledger.

use tractive::bench::Bench;
use tractive::machines::pmsm::dq::dq_to_abc;
use tractive::mechanics::CompliantCoupling;
use tractive::xil::torque_estimate::{DC_CURRENT_FILTER_HZ, measured_phase_currents_a, rms_current_a};
use tractive::xil::{
    BenchFriction, BenchLedger, FrictionCompensation, TorqueEstimator, VirtualBench, VirtualBenchParams,
    speed_loop_for_bandwidth,
};

/// 004 Table 1 (stated again here so no expected value comes from the code under test).
const K_T: f64 = 0.04533;
const R_S: f64 = 0.36;
const J_ROTOR: f64 = 7e-6;
const V_BUS: f64 = 37.3;
/// 004 Table 2: 279 mN·m without friction, 263 with: τ_f0 = 16 mN·m; 171.7 W and 151.2 W at
/// 6 krpm: τ_f(628.3 rad/s) = 20.5 W / 628.3 rad/s = 32.6 mN·m, K_f = 16.6e-3/628.3.
const TAU_F0: f64 = 0.016;
const K_F: f64 =
    (20.5 / (6000.0 * std::f64::consts::PI / 30.0) - 0.016) / (6000.0 * std::f64::consts::PI / 30.0);
/// A small jaw coupling.
const K_COUPLING: f64 = 20.0;
const C_COUPLING: f64 = 1e-3;

fn bench_pmsm_drive() -> tractive::drive::Drive {
    let i_max = 0.279 / K_T;
    let text = format!(
        r#"
name = "004 bench PMSM"
[motor]
model = "pmsm"
pole_pairs = 4
stator_resistance_ohm = {R_S}
d_axis_inductance_h = 0.201e-3
q_axis_inductance_h = 0.201e-3
torque_constant_nm_per_a = {K_T}
max_phase_current_peak_a = {i_max}
max_speed_rpm = 6000.0
rotor_inertia_kgm2 = {J_ROTOR}
[motor.friction]
coulomb_torque_nm = 0.0
viscous_nm_s_per_rad = 0.0
[motor_controller]
max_armature_current_a = {i_max}
max_speed_rpm = 6000.0
current_loop_bandwidth_hz = 500.0
[bench]
load_inertia_kgm2 = 0.0
supply_voltage_v = {V_BUS}
"#
    );
    Bench::from_toml_str(&text, "004 bench", None).unwrap().controlled.unwrap().0
}

fn params(compensation: FrictionCompensation) -> VirtualBenchParams {
    let drive = bench_pmsm_drive();
    VirtualBenchParams {
        motor: drive.clone(),
        load: drive,
        motor_inertia_kgm2: J_ROTOR,
        load_inertia_kgm2: J_ROTOR,
        coupling: CompliantCoupling { stiffness_nm_per_rad: K_COUPLING, damping_nm_s_per_rad: C_COUPLING },
        friction: BenchFriction::new("friction", TAU_F0, K_F).unwrap(),
        compensation,
        supply_voltage_v: V_BUS,
        supply_resistance_ohm: 0.0,
        speed_loop: speed_loop_for_bandwidth(2.0 * J_ROTOR, 50.0, 0.279).unwrap(),
        dc_filter_hz: DC_CURRENT_FILTER_HZ,
    }
}

fn run(bench: &mut VirtualBench, seconds: f64, h: f64) {
    for _ in 0..(seconds / h).round() as usize {
        bench.advance(h).unwrap();
    }
}

fn friction(w: f64) -> f64 {
    w.signum() * (TAU_F0 + K_F * w.abs())
}

/// The shaft held at standstill by the load machine: the coupling's twist carries the torque
/// (θ = τ/k), no friction, and each machine's DC power is its copper loss `1.5·R·(τ/K_t)²`. Eq. 7
/// takes its sign from the DC current, which at standstill is the copper loss, always drawn: the
/// estimate is `+|τ|` whatever the torque's direction (004's estimate cannot tell at 0 rpm).
#[test]
fn locked_shaft_carries_the_torque_in_the_coupling_twist() {
    for tau in [0.12, -0.12] {
        let mut b = VirtualBench::new(&params(FrictionCompensation::FeedForward), None).unwrap();
        b.set_speed_reference_radps(0.0).unwrap();
        b.set_torque_request_nm(tau).unwrap();
        run(&mut b, 1.5, 1e-4);
        let o = *b.outputs();
        let twist = b.plant().output("coupling.twist_rad").unwrap();
        let p_cu = 1.5 * R_S * (tau / K_T).powi(2);
        eprintln!(
            "locked, τ = {tau}: twist {twist:.6e} rad (τ/k {:.6e}), ω {:.2e}, P_dc mut {:.5} / load {:.5} W (1.5·R·i² {p_cu:.5}), τ̂ {:.5}",
            tau / K_COUPLING,
            o.motor_speed_radps,
            o.motor_dc_power_w,
            o.load_dc_power_w,
            o.estimated_torque_nm
        );
        assert!((twist - tau / K_COUPLING).abs() < 1e-3 * (tau / K_COUPLING).abs(), "twist {twist}");
        assert!(o.motor_speed_radps.abs() < 1e-3, "speed {}", o.motor_speed_radps);
        assert!((o.coupling_torque_nm - tau).abs() < 1e-3 * tau.abs());
        assert!((o.load_torque_nm + tau).abs() < 1e-3 * tau.abs(), "load {}", o.load_torque_nm);
        assert!((o.motor_dc_power_w - p_cu).abs() < 1e-3 * p_cu, "mut P_dc {}", o.motor_dc_power_w);
        assert!((o.load_dc_power_w - p_cu).abs() < 1e-3 * p_cu, "load P_dc {}", o.load_dc_power_w);
        assert!((o.estimated_torque_nm - tau.abs()).abs() < 1e-3 * tau.abs(), "τ̂ {}", o.estimated_torque_nm);
    }
}

/// At a steady speed the friction law holds: the motor under test gives the request plus
/// τ_f(ω) (the feed-forward), the load takes exactly the request, the feedback torque is the
/// request, the friction dissipates `τ_f(ω)·ω`, and the DC power is `τ_em·ω + 1.5·R·(τ_em/K_t)²`.
/// Without the feed-forward the load takes the request less the friction.
#[test]
fn steady_speed_with_friction_follows_eq_5_and_its_feed_forward() {
    let w = 300.0;
    for (tau, comp) in [
        (0.1, FrictionCompensation::FeedForward),
        (-0.08, FrictionCompensation::FeedForward),
        (0.1, FrictionCompensation::Off),
    ] {
        let mut b = VirtualBench::new(&params(comp), None).unwrap();
        b.set_speed_reference_radps(w).unwrap();
        b.set_torque_request_nm(tau).unwrap();
        run(&mut b, 2.0, 1e-4);
        let o = *b.outputs();
        let tf = friction(w);
        let t_em = match comp {
            FrictionCompensation::FeedForward => tau + tf,
            FrictionCompensation::Off => tau,
        };
        let p_dc = t_em * w + 1.5 * R_S * (t_em / K_T).powi(2);
        eprintln!(
            "steady {w} rad/s, τ {tau} ({comp:?}): τ_em {:.6} ({t_em:.6}), load {:.6}, friction {:.6} ({tf:.6}), τ̂ {:.6}, fb {:.6}, P_dc {:.5} ({p_dc:.5})",
            o.motor_electromagnetic_torque_nm,
            o.load_torque_nm,
            o.friction_torque_nm,
            o.estimated_torque_nm,
            o.feedback_torque_nm,
            o.motor_dc_power_w
        );
        assert!((o.load_speed_radps - w).abs() < 1e-3 * w, "speed {}", o.load_speed_radps);
        assert!((o.friction_torque_nm - tf).abs() < 1e-9, "friction {}", o.friction_torque_nm);
        assert!((o.motor_electromagnetic_torque_nm - t_em).abs() < 1e-3 * t_em.abs(), "τ_em");
        assert!((o.load_torque_nm + (t_em - tf)).abs() < 1e-3 * t_em.abs(), "load {}", o.load_torque_nm);
        assert!((o.motor_dc_power_w - p_dc).abs() < 1e-3 * p_dc.abs(), "P_dc {}", o.motor_dc_power_w);
        // Eq. 7 at speed: the DC current has the torque's sign.
        assert!((o.estimated_torque_nm - t_em).abs() < 1e-3 * t_em.abs(), "τ̂ {}", o.estimated_torque_nm);
        if comp == FrictionCompensation::FeedForward {
            assert!((o.feedback_torque_nm - tau).abs() < 1e-3 * tau.abs(), "fb {}", o.feedback_torque_nm);
        }
        // The friction's energy over a steady second is τ_f·ω·t.
        let before = BenchLedger::of(&b).friction_loss_j;
        run(&mut b, 1.0, 1e-4);
        let e = BenchLedger::of(&b).friction_loss_j - before;
        assert!((e - tf * w).abs() < 1e-4 * tf * w, "friction energy {e} vs {}", tf * w);
    }
}

/// 004 eq. 6–7 on a balanced sinusoidal set: `K_t·√2·i_rms = K_t·|i_q|` for `i_d = 0`, at every
/// angle, with the sign of the (filtered) DC current; the two-sensor reading `i_c = −i_a − i_b`
/// is the third phase of a balanced set.
#[test]
fn torque_estimate_of_a_balanced_set_is_k_t_times_i_q() {
    let dt = 1e-4;
    for (iq, idc) in [(3.0, 0.8), (-2.5, -0.6)] {
        let mut e = TorqueEstimator::new(K_T, DC_CURRENT_FILTER_HZ, dt).unwrap();
        let w_e = 2.0 * std::f64::consts::PI * 200.0;
        let mut last = 0.0;
        for k in 0..20_000 {
            let th = w_e * k as f64 * dt;
            // The balanced set by hand: i_k = −i_q·sin(θ − k·2π/3).
            let by_hand: Vec<f64> =
                (0..3).map(|p| -iq * (th - p as f64 * 2.0 * std::f64::consts::FRAC_PI_3).sin()).collect();
            let abc = measured_phase_currents_a(0.0, iq, th);
            for p in 0..3 {
                assert!((abc[p] - by_hand[p]).abs() < 1e-12);
            }
            assert!((rms_current_a(abc) - iq.abs() / 2f64.sqrt()).abs() < 1e-12);
            last = e.update(abc, idc, dt).torque_nm;
            if k > 100 {
                assert!((last - K_T * iq).abs() < 1e-12, "{k}: {last} vs {}", K_T * iq);
            }
        }
        assert!((last - K_T * iq).abs() < 1e-12);
        // A d current adds to the RMS: eq. 7 then reads K_t·|i| (an over-estimate).
        let rms = rms_current_a(dq_to_abc(-1.0, iq, 0.3));
        assert!((K_T * 2f64.sqrt() * rms - K_T * 1f64.hypot(iq)).abs() < 1e-12);
    }
}

/// The ledger closes along a transient with motoring, regeneration and reversals of the torque:
/// what the two inverters took (measured) equals the losses, the bench friction, the damping and
/// the change of the stored energy (the plant's channels and states).
#[test]
fn bench_energy_ledger_closes_along_a_transient() {
    let mut b = VirtualBench::new(&params(FrictionCompensation::FeedForward), None).unwrap();
    let h = 1e-4;
    for k in 0..30_000 {
        let t = k as f64 * h;
        // Up to 400 rad/s and back to 50, with the torque reversing twice.
        let w = 50.0 + 350.0 * (std::f64::consts::PI * t / 3.0).sin().max(0.0);
        let tau = if t < 1.0 {
            0.15
        } else if t < 2.0 {
            -0.1
        } else {
            0.05
        };
        b.set_speed_reference_radps(w).unwrap();
        b.set_torque_request_nm(tau).unwrap();
        b.advance(h).unwrap();
    }
    let l = BenchLedger::of(&b);
    let audit = b.plant().audit();
    eprintln!("bench ledger: {l:#?}\nplant audit residual {:.2e}", audit.residual_fraction);
    assert!(l.residual_fraction < 5e-3, "ledger residual {}", l.residual_fraction);
    assert!(l.residual_fraction < 1e-4, "in practice: {}", l.residual_fraction);
    assert!(audit.residual_fraction < 1e-6, "plant audit {}", audit.residual_fraction);
    // The supply delivered what both inverters drew, plus its own (zero-resistance) loss.
    assert!(
        (l.supply_j - (l.motor_dc_j + l.load_dc_j)).abs() < 1e-4 * (l.motor_dc_j.abs() + l.load_dc_j.abs())
    );
    let e = b.energy();
    assert!(e.load_dc_gross_j > l.load_dc_j.abs() + 1.0, "the load motored and regenerated: {e:?}");
    assert!(l.friction_loss_j > 0.0 && l.motor_loss_j > 0.0 && l.load_loss_j > 0.0);
}

mod closed_loop {
    use tractive::cosim::Clock;
    use tractive::cycle::DriveCycle;
    use tractive::vehicle::Vehicle;
    use tractive::xil::XilBench;
    use tractive::xil::closed_loop::{ClosedLoopOptions, ClosedLoopRun, run_closed_loop};

    /// 004 Table 2 without friction: k_τ = 279 mN·m / 270 N·m, k_ω = 6 krpm / 11.6 krpm.
    const TORQUE_SCALE: f64 = 0.279 / 270.0;
    const SPEED_SCALE: f64 = 6.0 / 11.6;

    fn head(cycle: &DriveCycle, seconds: f64) -> DriveCycle {
        let n = cycle.time_s().iter().take_while(|&&t| t <= seconds).count();
        DriveCycle::new(
            "nedc-head",
            cycle.time_s()[..n].to_vec(),
            cycle.speed_mps()[..n].to_vec(),
            cycle.grade_rad()[..n].to_vec(),
        )
        .unwrap()
    }

    pub fn run(cycle: &DriveCycle, h: f64) -> ClosedLoopRun {
        let i3 = Vehicle::load("bmw-i3").unwrap();
        let bench = XilBench::load("bench-pmsm").unwrap();
        let opts = ClosedLoopOptions::new(h, Clock::Offline, 0.1).unwrap();
        let t = std::time::Instant::now();
        let r = run_closed_loop(&i3, &bench, cycle, TORQUE_SCALE, SPEED_SCALE, &opts, &mut ()).unwrap();
        eprintln!(
            "{} ({} s) at H = {h} s: {:.1} s wall, {} exchanges, bench micro-step {:.3e} s ({} steps); overruns {}; \
             speed rms error {:.4} km/h (max {:.3}); bench DC {:.4} Wh (air gap {:.4} Wh); upscaled {:.2} Wh/km, \
             vehicle model {:.2} Wh/km over {:.1} m; ledger residual {:.2e} (plant {:.2e}); saturated {}; capped {}",
            cycle.name(),
            cycle.duration_s(),
            t.elapsed().as_secs_f64(),
            r.report.exchanges,
            r.bench_micro_step_s,
            r.bench_micro_steps,
            r.report.overrun.overruns,
            3.6 * r.figures.speed_rms_error_mps,
            3.6 * r.figures.speed_max_error_mps,
            r.bench_energy_wh(),
            r.bench_energy.motor_air_gap_j / 3600.0,
            r.upscaled_wh_per_km(),
            r.vehicle_model_wh_per_km(),
            r.figures.distance_m,
            r.ledger.residual_fraction,
            r.plant_audit_residual_fraction,
            r.saturated_micro_steps,
            r.figures.upscaled.capped_samples,
        );
        r
    }

    /// The loop on NEDC's first seconds (the first acceleration to 15 km/h and its stop): it
    /// follows the trace, the bench's torque matches the request scaled down, and the ledger closes.
    #[test]
    fn closed_loop_follows_the_first_ece_hill() {
        let nedc = DriveCycle::builtin("nedc").unwrap();
        let seconds = if cfg!(debug_assertions) { 20.0 } else { 195.0 };
        let r = run(&head(&nedc, seconds), 1e-4);
        assert_eq!(r.report.overrun.overruns, 0);
        assert!(3.6 * r.figures.speed_rms_error_mps < 1.0, "speed rms {}", r.figures.speed_rms_error_mps);
        assert!(r.ledger.residual_fraction < 5e-3, "ledger {}", r.ledger.residual_fraction);
        assert!(r.bench_energy.motor_dc_j > 0.0);
    }
}

/// The checks of issue 11's acceptance run (`closed_loop_nedc_at_10_khz_meets_the_acceptance`) on
/// one cycle: no overrun, the vehicle within 1 km/h RMS of the trace, the bench's ledger within
/// 0.5 %, the distance within 50 m of `distance_m`.
fn assert_closed_loop_acceptance(
    r: &tractive::xil::closed_loop::ClosedLoopRun,
    exchanges: u64,
    distance_m: f64,
) {
    assert_eq!(r.report.exchanges, exchanges);
    assert_eq!(r.report.overrun.overruns, 0);
    assert!(
        3.6 * r.figures.speed_rms_error_mps < 1.0,
        "speed rms {} km/h",
        3.6 * r.figures.speed_rms_error_mps
    );
    assert!(r.ledger.residual_fraction < 5e-3, "ledger {}", r.ledger.residual_fraction);
    assert!((r.figures.distance_m - distance_m).abs() < 50.0, "distance {}", r.figures.distance_m);
}

/// Issue 11's acceptance: the whole NEDC closed on the virtual bench, offline, at a 10 kHz master
/// step. 11.8 M exchanges of four slaves take about 150 s in a release build, so the suite runs
/// the NEDC's two different parts instead (the first ECE hill above, four times in the NEDC, and
/// the EUDC below), and this run is asked for:
/// `cargo test --release -p tractive --test integration xil_bench -- --ignored`.
#[test]
#[ignore = "the whole NEDC at 10 kHz (about 150 s in release): run with --ignored; the suite runs its ECE and EUDC parts"]
fn closed_loop_nedc_at_10_khz_meets_the_acceptance() {
    let nedc = tractive::cycle::DriveCycle::builtin("nedc").unwrap();
    let r = closed_loop::run(&nedc, 1e-4);
    // NEDC's distance, 11.02 km (R83), within the driver's tracking.
    assert_closed_loop_acceptance(&r, 11_800_000, 11_023.0);
}

/// The NEDC's extra-urban part (EUDC, from rest at 780 s to 1180 s: to 120 km/h, the bench's
/// highest speed and power) closed at 10 kHz meets the acceptance run's checks.
#[test]
#[cfg_attr(debug_assertions, ignore = "release build only: 4 M exchanges of four slaves")]
fn closed_loop_eudc_at_10_khz_meets_the_acceptance_checks() {
    let nedc = tractive::cycle::DriveCycle::builtin("nedc").unwrap();
    let from = nedc.time_s().partition_point(|&t| t < 780.0);
    let t0 = nedc.time_s()[from];
    assert_eq!((t0, nedc.speed_mps()[from]), (780.0, 0.0), "the EUDC starts from rest at 780 s");
    let eudc = tractive::cycle::DriveCycle::new(
        "eudc",
        nedc.time_s()[from..].iter().map(|t| t - t0).collect(),
        nedc.speed_mps()[from..].to_vec(),
        nedc.grade_rad()[from..].to_vec(),
    )
    .unwrap();
    // The EUDC's distance, 6.955 km (R83 Annex 4a, part two).
    let want: f64 = eudc
        .time_s()
        .windows(2)
        .zip(eudc.speed_mps().windows(2))
        .map(|(t, v)| (t[1] - t[0]) * (v[0] + v[1]) / 2.0)
        .sum();
    assert!((want - 6955.0).abs() < 10.0, "the trace's own distance {want} m");
    let r = closed_loop::run(&eudc, 1e-4);
    assert_closed_loop_acceptance(&r, 4_000_000, 6955.0);
}

/// The upscaling's bench map at a grid point against its closed form for the preset's ideal
/// inverter: `η̃ = τ̃·ω̃ / (τ_em·ω̃ + 1.5·R·(τ_em/K_t)²)`, `τ_em = τ̃ + τ_f(ω̃)`; the EV map is it
/// plus 0.15 at the scaled point, and the battery power `P/(η·0.95)` motoring, `P·η·0.95` braking.
#[test]
fn upscaling_map_is_the_bench_map_plus_15_points_through_a_95_percent_converter() {
    use tractive::xil::XilBench;
    use tractive::xil::upscale::Upscaler;
    let b = XilBench::load("bench-pmsm").unwrap();
    let p = VirtualBenchParams::from_bench(&b).unwrap();
    let (kt, kw) = (0.279 / 270.0, 6.0 / 11.6);
    let up =
        Upscaler::new(&b.motor.drive, &p.friction, 37.3, 0.279, 6000.0 * std::f64::consts::PI / 30.0, kt, kw)
            .unwrap();
    // Grid point 30 of 60 in speed, 20 of 40 in torque.
    let (w, t) = (3000.0 * std::f64::consts::PI / 30.0, 0.1395);
    // The preset's friction (its input figures; K_f = 2.646e-5 as the file rounds it).
    let f = &b.config.friction;
    let t_em = t + f.coulomb_torque_nm + f.viscous_nm_s_per_rad * w;
    let eta = t * w / (t_em * w + 1.5 * R_S * (t_em / K_T).powi(2));
    assert!((up.bench_efficiency(w, t) - eta).abs() < 1e-9, "{} vs {eta}", up.bench_efficiency(w, t));
    let (w_ev, t_ev) = (w / kw, t / kt);
    let (e, capped) = up.vehicle_efficiency(w_ev, t_ev);
    assert!(!capped && (e - (eta + 0.15)).abs() < 1e-9, "{e}");
    let (p_m, _) = up.battery_power_w(t_ev, w_ev);
    assert!((p_m - t_ev * w_ev / ((eta + 0.15) * 0.95)).abs() < 1e-6 * p_m);
    let (p_g, _) = up.battery_power_w(-t_ev, w_ev);
    assert!((p_g + t_ev * w_ev * (eta + 0.15) * 0.95).abs() < 1e-6 * p_m);
    assert_eq!(up.bench_efficiency(0.0, 0.1), 0.0);
}
