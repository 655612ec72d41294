//! The control layer of the dynamic mode: drivers following standard cycles on a point-mass
//! vehicle, anti-windup, the VCU's regenerative/friction split and the controller current limit
//! with time ratings (000's Alltrax DC-X 600).

use std::path::Path;

use tractive::control::driver::{
    Driver, DriverConfig, DriverInputs, DriverOutput, DriverState, FeedForwardPiConfig, OpenLoop,
    PedalGainsConfig, PedalReversals, PiAnticipativeConfig,
};
use tractive::control::regen::{RegenConfig, RegenPolicy};
use tractive::control::vcu::{Vcu, VcuConfig, VcuInputs};
use tractive::cycle::DriveCycle;
use tractive::power::current_limit::{CurrentLimit, CurrentLimitConfig, CurrentLimitState, CurrentRating};

const DT: f64 = 0.01;

/// docs/control.md, whose tables and figures the tests here check against what they compute.
fn control_doc() -> String {
    std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/control.md")).unwrap()
}

/// A signed figure as the docs print it (U+2212 for minus).
fn signed(s: String) -> String {
    s.replace('-', "−")
}

/// Fails unless docs/control.md contains `s`.
fn doc_has(doc: &str, s: &str) {
    assert!(doc.contains(s), "docs/control.md should read: {s}");
}

/// The test plant: m_e·v' = F_t(v)·u_t − F_b·u_b − (f0 + f2·v² + F_grade), forward only, held at
/// rest while the drive force does not overcome the road load; F_t(v) = min(F_t, P/v).
#[derive(Clone, Copy)]
struct PointMass {
    mass_kg: f64,
    traction_n: f64,
    power_w: f64,
    brake_n: f64,
    f0_n: f64,
    f2_n_per_mps2: f64,
    /// m·g·sin θ, N (negative downhill).
    grade_n: f64,
}

impl PointMass {
    /// A 1300 kg car, the `bmw-i3` preset's figures: m_e ≈ 1350 kg, 270 N·m × 9.665 / 0.3396 m
    /// = 7684 N up to 75 kW, full brake = 9 m/s² of friction + full regeneration.
    fn car() -> Self {
        Self {
            mass_kg: 1350.0,
            traction_n: 7684.0,
            power_w: 75_000.0,
            brake_n: 9.0 * 1350.0 + 7684.0,
            f0_n: 127.0,
            f2_n_per_mps2: 0.41,
            grade_n: 0.0,
        }
    }

    /// A 250 kg light EV, the `muev` go-kart preset's figures: m_e ≈ 265 kg, 47 N·m × 4 / 0.2032 m
    /// = 925 N up to 12.7 kW (enough for the NEDC's 120 km/h), 5 m/s² of friction + regeneration.
    fn light() -> Self {
        Self {
            mass_kg: 265.0,
            traction_n: 925.0,
            power_w: 12_677.0,
            brake_n: 5.0 * 265.0 + 925.0,
            f0_n: 37.5,
            f2_n_per_mps2: 0.21,
            grade_n: 0.0,
        }
    }

    fn traction_at(&self, v: f64) -> f64 {
        self.traction_n.min(self.power_w / v.max(1e-3))
    }

    fn road_load_n(&self, v: f64) -> f64 {
        self.f0_n + self.f2_n_per_mps2 * v * v + self.grade_n
    }

    fn step(&self, v: f64, out: &DriverOutput) -> f64 {
        let drive = self.traction_at(v) * out.throttle - self.brake_n * out.brake;
        if v <= 0.0 && drive <= self.f0_n + self.grade_n {
            return 0.0;
        }
        (v + DT * (drive - self.road_load_n(v)) / self.mass_kg).max(0.0)
    }

    /// The recommended tuning of `docs/control.md`: pedal-to-acceleration gain b = F/m_e,
    /// closed loop s² + b·k_p·s + b·k_i with ω = 1 rad/s, ζ = 1, and K_a = 1/b.
    fn pi_anticipative(&self) -> DriverConfig {
        let gains = |force: f64| {
            let b = force / self.mass_kg;
            PedalGainsConfig { kp_s_per_m: 2.0 / b, ki_per_m: 1.0 / b, ka_s2_per_m: 1.0 / b }
        };
        DriverConfig::PiAnticipative(PiAnticipativeConfig {
            preview_s: 0.1,
            switch_threshold: 0.05,
            throttle: gains(self.traction_n),
            brake: gains(self.brake_n),
        })
    }

    fn feed_forward(&self) -> DriverConfig {
        let b = self.traction_n / self.mass_kg;
        DriverConfig::FeedForwardPi(FeedForwardPiConfig {
            filter_pole_radps: 6.0,
            preview_s: 1.0 / 6.0,
            kp_s_per_m: 2.0 / b,
            ki_per_m: 1.0 / b,
            switch_threshold: 0.05,
        })
    }

    /// The driver's inputs; its model of the vehicle (for the feed-forward) is off on purpose:
    /// mass +10 %, road load −20 %.
    fn inputs(&self, t: f64, v: f64, vr: f64, vr_ahead: f64) -> DriverInputs {
        DriverInputs {
            time_s: t,
            speed_mps: v,
            reference_mps: vr,
            preview_reference_mps: vr_ahead,
            equivalent_mass_kg: 1.1 * self.mass_kg,
            road_load_n: if vr > 0.0 { 0.8 * self.road_load_n(vr) } else { 0.0 },
            road_load_slope_n_s_per_m: 0.8 * 2.0 * self.f2_n_per_mps2 * vr,
            max_traction_force_n: self.traction_at(v),
            max_brake_force_n: self.brake_n,
        }
    }
}

/// A speed trace, linear between samples, clamped at its ends.
fn speed_at(time: &[f64], speed: &[f64], t: f64) -> f64 {
    let k = time.partition_point(|&x| x <= t);
    if k == 0 {
        return speed[0];
    }
    if k == time.len() {
        return speed[k - 1];
    }
    let w = (t - time[k - 1]) / (time[k] - time[k - 1]);
    speed[k - 1] + w * (speed[k] - speed[k - 1])
}

struct Run {
    /// Shortest time between two pedal reversals, s.
    min_reversal_gap_s: f64,
    rms_error_mps: f64,
    max_error_mps: f64,
    reversals_per_min: f64,
    speed: Vec<f64>,
    pedals: Vec<DriverOutput>,
}

fn follow(plant: &PointMass, driver: &Driver, time: &[f64], speed: &[f64]) -> Run {
    let duration = time[time.len() - 1] - time[0];
    let steps = (duration / DT).round() as usize;
    let mut s = driver.initial_state(speed[0]);
    let (mut v, mut sq, mut max, mut rev) = (speed[0], 0.0, 0.0_f64, PedalReversals::default());
    let (mut trace, mut pedals) = (Vec::with_capacity(steps), Vec::with_capacity(steps));
    let (mut last_reversal, mut min_gap) = (f64::NEG_INFINITY, f64::INFINITY);
    for k in 0..steps {
        let t = time[0] + k as f64 * DT;
        let vr = speed_at(time, speed, t);
        let u = plant.inputs(t, v, vr, speed_at(time, speed, t + driver.preview_s()));
        let (ns, out) = driver.update(&s, &u, DT);
        s = ns;
        assert!(!(out.throttle > 0.0 && out.brake > 0.0), "both pedals at t = {t}: {out:?}");
        assert!((0.0..=1.0).contains(&out.throttle) && (0.0..=1.0).contains(&out.brake), "{out:?}");
        let count = rev.count;
        rev = rev.record(&out);
        if rev.count > count {
            min_gap = min_gap.min(t - last_reversal);
            last_reversal = t;
        }
        v = plant.step(v, &out);
        let e = speed_at(time, speed, t + DT) - v;
        sq += e * e;
        max = max.max(e.abs());
        trace.push(v);
        pedals.push(out);
    }
    Run {
        min_reversal_gap_s: min_gap,
        rms_error_mps: (sq / steps as f64).sqrt(),
        max_error_mps: max,
        reversals_per_min: rev.per_minute(duration),
        speed: trace,
        pedals,
    }
}

/// Pedal changes an ideal driver needs, per minute: the sign changes of the force the reference
/// asks for, F = m_e·a + F_rl(v) over each 1 s sample, ignoring forces under 2 % of full pedal.
fn needed_reversals_per_min(plant: &PointMass, c: &DriveCycle) -> f64 {
    let (t, v) = (c.time_s(), c.speed_mps());
    let (mut last, mut n) = (0i8, 0);
    for k in 1..t.len() {
        let a = (v[k] - v[k - 1]) / (t[k] - t[k - 1]);
        let vm = (v[k] + v[k - 1]) / 2.0;
        let f = plant.mass_kg * a + if vm > 0.0 { plant.road_load_n(vm) } else { 0.0 };
        let now = if f > 0.02 * plant.traction_n {
            1
        } else if f < -0.02 * plant.brake_n {
            -1
        } else {
            0
        };
        if now != 0 && last != 0 && now != last {
            n += 1;
        }
        if now != 0 {
            last = now;
        }
    }
    n as f64 * 60.0 / c.duration_s()
}

#[test]
fn drivers_follow_udds_and_nedc_within_0_3_mps_rms() {
    let doc = control_doc();
    for (class, plant, short) in
        [("car 1350 kg", PointMass::car(), "car"), ("light EV 265 kg", PointMass::light(), "light EV")]
    {
        for (model, config) in
            [("pi_anticipative", plant.pi_anticipative()), ("feed_forward_pi", plant.feed_forward())]
        {
            let driver = Driver::from_config(&config, Path::new(".")).unwrap();
            let mut row = format!("| {short} | {model} |");
            for name in ["udds", "nedc"] {
                let c = DriveCycle::builtin(name).unwrap();
                let run = follow(&plant, &driver, c.time_s(), c.speed_mps());
                let needed = needed_reversals_per_min(&plant, &c);
                println!(
                    "{class:16} {model:16} {name:5}: RMS {:.3} m/s, max {:.2} m/s, {:.2} pedal reversals/min \
                     (needed {:.2}/min), ≥ {:.1} s apart",
                    run.rms_error_mps,
                    run.max_error_mps,
                    run.reversals_per_min,
                    needed,
                    run.min_reversal_gap_s
                );
                assert!(run.rms_error_mps < 0.3, "{class} {model} {name}: RMS {}", run.rms_error_mps);
                assert!(run.max_error_mps < 1.5, "{class} {model} {name}: max {}", run.max_error_mps);
                // No limit cycling: at most 1.5× the reversals the reference itself needs.
                assert!(
                    run.reversals_per_min <= 1.5 * needed,
                    "{class} {model} {name}: {} reversals/min, {needed} needed",
                    run.reversals_per_min
                );
                row += &format!(
                    " {:.3} / {:.2} m/s | {:.2} |",
                    run.rms_error_mps, run.max_error_mps, run.reversals_per_min
                );
            }
            // The page's table is these runs.
            doc_has(&doc, &row);
        }
    }
    // The reversals the cycles themselves need, as the page gives them.
    let needed = |p: &PointMass, c: &str| needed_reversals_per_min(p, &DriveCycle::builtin(c).unwrap());
    let (car, light) = (PointMass::car(), PointMass::light());
    doc_has(
        &doc,
        &format!(
            "It is {:.2}/min (car) and {:.2}/min\n(light EV) on UDDS, and {:.2}/min on NEDC.",
            needed(&car, "udds"),
            needed(&light, "udds"),
            needed(&car, "nedc")
        ),
    );
    assert!((needed(&car, "nedc") - needed(&light, "nedc")).abs() < 0.005);
}

/// docs/control.md's recommended gains: each class's figures (the point masses above) and the
/// gains `k_p = 2/b`, `k_i = K_a = 1/b` (b = F/m_e) they give; the car's from the `bmw-i3`
/// preset's envelope torque, gear and wheel radius (the light EV's 47 N·m is the `muev` preset
/// as first written, which the page says).
#[test]
fn docs_control_gains_table_is_the_point_masses() {
    let doc = control_doc();
    let gains = |f: f64, m: f64| {
        let b = f / m;
        format!("{:.2} / {:.2} / {:.2}", 2.0 / b, 1.0 / b, 1.0 / b)
    };
    let (car, light) = (PointMass::car(), PointMass::light());
    for (p, brake_a, torque, gear, radius) in
        [(light, 5.0, 47.0, 4.0, 0.2032), (car, 9.0, 270.0, 9.665, 0.3396)]
    {
        assert!((torque * gear / radius - p.traction_n).abs() < 0.5, "{}", p.traction_n);
        assert!((brake_a * p.mass_kg + p.traction_n - p.brake_n).abs() < 1e-9);
        doc_has(
            &doc,
            &format!(
                "| {:.0} kg | {:.0} N ({torque:.0} N·m × {gear} / {radius} m) | {:.0} N ({brake_a:.0} m/s² + regen) | {} | {} |",
                p.mass_kg,
                p.traction_n,
                p.brake_n,
                gains(p.traction_n, p.mass_kg),
                gains(p.brake_n, p.mass_kg)
            ),
        );
    }
    let i3 = tractive::vehicle::Vehicle::load("bmw-i3").unwrap();
    assert_eq!(i3.machine.envelope.max_torque_nm, 270.0);
    assert_eq!((i3.driveline.gear_ratio, i3.body.wheel_radius_m), (9.665, 0.3396));
    // The car's m_e: the preset's, rounded to the 50 kg of a class figure.
    assert!((i3.body.equivalent_mass_kg - car.mass_kg).abs() < 25.0, "{}", i3.body.equivalent_mass_kg);
    // What the muev preset gives now: the most wheel force at 0.5 m/s (its pack's 300 A), as a
    // motor torque through the driveline.
    let muev = tractive::vehicle::Vehicle::load("muev").unwrap();
    let s = muev.battery.initial_state(None).unwrap();
    let f = tractive::perf::force::max_wheel_force(&muev, &s, 0.0, 0.5, 0.0).force_n;
    let t = f * muev.body.wheel_radius_m / (muev.driveline.gear_ratio * muev.driveline.efficiency_motoring);
    doc_has(&doc, &format!("its physical motor on the 300 A pack gives {t:.0} N·m at low speed"));
    // The 004 driver downhill coasts until −e = threshold/k_p,b.
    doc_has(&doc, &format!("({:.2} m/s for the car)", 0.05 * car.brake_n / (2.0 * car.mass_kg)));
}

#[test]
fn a_constant_reference_settles_without_pedal_chatter() {
    // Cruise at 50 km/h for 5 min after a ramp, on the flat and on slopes where the road load
    // at 50 km/h is +5 N or −5 N: the worst case for chatter, as the pedal needed is ≈ 0.
    // Downhill the car coasts, gaining speed until the brake demand k_p,b·(−e) passes the
    // threshold (e = −0.05/0.136 = −0.37 m/s for the 004 driver), then brakes and settles.
    let time = vec![0.0, 20.0, 320.0];
    let speed = vec![0.0, 13.89, 13.89];
    let flat = PointMass::car();
    let at_cruise = flat.road_load_n(13.89);
    for (slope, grade_n) in [("flat", 0.0), ("+5 N", 5.0 - at_cruise), ("−5 N", -5.0 - at_cruise)] {
        let plant = PointMass { grade_n, ..flat };
        for config in [plant.pi_anticipative(), plant.feed_forward()] {
            let driver = Driver::from_config(&config, Path::new(".")).unwrap();
            let run = follow(&plant, &driver, &time, &speed);
            let settled = (60.0 / DT) as usize;
            let spread = run.speed[settled..].iter().fold(0.0_f64, |m, v| m.max((v - 13.89).abs()));
            let tail = run.pedals[settled..].iter().fold(PedalReversals::default(), |r, o| r.record(o));
            let last = run.pedals.last().unwrap();
            println!("{slope}: spread {spread:.4} m/s, {} reversals after 60 s, last {last:?}", tail.count);
            assert_eq!(tail.count, 0, "{slope}");
            let allowed =
                if grade_n < -at_cruise { 0.05 / (2.0 * plant.mass_kg / plant.brake_n) + 0.01 } else { 0.01 };
            assert!(spread < allowed, "{slope}: {spread}");
            assert!((run.speed.last().unwrap() - 13.89).abs() < 0.01, "{slope}");
            if slope == "flat" {
                // Road load at 13.89 m/s: 127 + 0.41·13.89² = 206.1 N over F_t = 75 kW/13.89 m/s.
                assert!((last.throttle - 206.1 / 5399.6).abs() < 1e-4, "{last:?}");
            }
        }
    }
}

#[test]
fn anti_windup_after_a_long_saturation() {
    // A weak car (1000 N, tuned for it) asked for a step to 20 m/s: full throttle for ~30 s, then
    // it must come off without overshoot. The same PI integrating through the saturation (no
    // anti-windup, computed alongside) overshoots by metres per second.
    let plant = PointMass { traction_n: 1000.0, ..PointMass::car() };
    let time = vec![0.0, 0.01, 120.0];
    let speed = vec![0.0, 20.0, 20.0];
    let b = plant.traction_n / plant.mass_kg;
    let (kp, ki) = (2.0 / b, 1.0 / b);
    for (model, config) in
        [("pi_anticipative", plant.pi_anticipative()), ("feed_forward_pi", plant.feed_forward())]
    {
        let driver = Driver::from_config(&config, Path::new(".")).unwrap();
        let mut s = driver.initial_state(0.0);
        let (mut v, mut saturated_s, mut peak) = (0.0, 0.0, 0.0_f64);
        for k in 0..(120.0 / DT) as usize {
            let t = k as f64 * DT;
            let vr = speed_at(&time, &speed, t);
            let (ns, out) = driver.update(
                &s,
                &plant.inputs(t, v, vr, speed_at(&time, &speed, t + driver.preview_s())),
                DT,
            );
            s = ns;
            if out.throttle >= 1.0 {
                saturated_s += DT;
            }
            let integral = match s {
                DriverState::PiAnticipative(s) => s.throttle.integral,
                DriverState::FeedForwardPi(s) => s.pi.integral,
                DriverState::OpenLoop => unreachable!(),
            };
            assert!(integral <= 1.0 + 1e-9, "{model}: integrator wound up to {integral} at t = {t}");
            v = plant.step(v, &out);
            peak = peak.max(v);
        }
        println!("{model}: saturated {saturated_s:.1} s, peak {peak:.3} m/s, final {v:.3} m/s");
        assert!(saturated_s > 25.0, "{saturated_s}");
        assert!(peak < 20.1, "{model}: overshoot to {peak}");
        assert!((v - 20.0).abs() < 0.01, "{v}");
    }
    // The same gains without anti-windup.
    let (mut v, mut xi, mut peak) = (0.0, 0.0, 0.0_f64);
    for _ in 0..(120.0 / DT) as usize {
        let e = 20.0 - v;
        let throttle = (kp * e + xi).clamp(0.0, 1.0);
        xi += ki * e * DT;
        v = plant.step(v, &DriverOutput { throttle, brake: 0.0 });
        peak = peak.max(v);
    }
    println!("without anti-windup: peak {peak:.2} m/s");
    assert!(peak > 22.0, "{peak}");
}

#[test]
fn open_loop_replays_recorded_pedals_exactly() {
    // Record the 004 driver's pedals over the first 200 s of UDDS, write them as CSV (throttle in
    // %), replay them open loop on the same plant: the speed trace is reproduced.
    let plant = PointMass::car();
    let c = DriveCycle::builtin("udds").unwrap();
    let n = 201;
    let (time, speed) = (&c.time_s()[..n], &c.speed_mps()[..n]);
    let driver = Driver::from_config(&plant.pi_anticipative(), Path::new(".")).unwrap();
    let run = follow(&plant, &driver, time, speed);
    let mut csv = String::from("# recorded\ntime [s],throttle [%],brake\n");
    for (k, o) in run.pedals.iter().enumerate() {
        csv.push_str(&format!("{},{},{}\n", k as f64 * DT, o.throttle * 100.0, o.brake));
    }
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("pedals.csv"), &csv).unwrap();
    let config: DriverConfig = toml::from_str("model = \"open_loop\"\nfile = \"pedals.csv\"\n").unwrap();
    let replay = Driver::from_config(&config, dir.path()).unwrap();
    assert_eq!(replay.preview_s(), 0.0);
    let (mut v, mut worst) = (0.0, 0.0_f64);
    let mut s = replay.initial_state(0.0);
    for (k, recorded) in run.speed.iter().enumerate() {
        let (ns, out) =
            replay.update(&s, &DriverInputs { time_s: k as f64 * DT, ..DriverInputs::default() }, DT);
        s = ns;
        v = plant.step(v, &out);
        worst = worst.max((v - recorded).abs());
    }
    assert!(worst < 1e-9, "{worst}");
    // Between samples the pedals are linear.
    let d =
        OpenLoop::from_csv_reader("p.csv", &b"time_s,throttle,brake_pct\n0,0.2,0\n4,0.6,40\n"[..]).unwrap();
    let o = d.at(1.0);
    assert!((o.throttle - 0.3).abs() < 1e-15 && (o.brake - 0.1).abs() < 1e-15, "{o:?}");
    // A missing file names itself.
    let bad: DriverConfig = toml::from_str("model = \"open_loop\"\nfile = \"nope.csv\"\n").unwrap();
    let e = Driver::from_config(&bad, dir.path()).unwrap_err();
    assert!(e.to_string().contains("nope.csv: cannot read the file"), "{e}");
}

fn vcu(toml_regen: &str) -> Vcu {
    let regen: RegenConfig = toml::from_str(toml_regen).unwrap();
    let c: VcuConfig = toml::from_str("regen_fraction = 0.57").unwrap();
    // Gear ratio 10, friction brakes 2000 N·m at the wheels = 200 N·m at the motor.
    Vcu::new(&c, RegenPolicy::from_config(&regen).unwrap(), 10.0, 2000.0).unwrap()
}

const REGEN: &str = "min_speed_kmh = 5.0\nmax_speed_kmh = 150.0\nmax_soc = 0.95\n";

#[test]
fn vcu_splits_braking_57_percent_regen_then_motor_limit_then_friction() {
    let v = vcu(REGEN);
    let u = VcuInputs { speed_mps: 15.0, soc: 0.6, max_motor_torque_nm: 250.0, min_motor_torque_nm: -100.0 };
    // Throttle: τ_r = 0.4 × 250 = 100 N·m, no friction.
    let r = v.split(0.4, 0.0, &u);
    assert_eq!((r.motor_torque_nm, r.friction_brake_torque_nm), (100.0, 0.0));
    // Brake 0.5: τ_r = 0.5 × (−100 − 200) = −150; motor 0.57 × −150 = −85.5; friction
    // (150 − 85.5) × 10 = 645 N·m at the wheels.
    let r = v.split(0.0, 0.5, &u);
    assert!((r.requested_torque_nm + 150.0).abs() < 1e-12);
    assert!((r.motor_torque_nm + 85.5).abs() < 1e-12, "{r:?}");
    assert!((r.friction_brake_torque_nm - 645.0).abs() < 1e-9, "{r:?}");
    // The motor reaches its limit at 0.57·τ_r = −100: τ_r = −175.44, brake = 0.5848.
    let knee = 100.0 / 0.57 / 300.0;
    let r = v.split(0.0, knee, &u);
    assert!((r.motor_torque_nm + 100.0).abs() < 1e-9 && (r.friction_brake_torque_nm - 754.386).abs() < 1e-3);
    // Brake 0.8: τ_r = −240; motor held at −100; friction 140 × 10 = 1400.
    let r = v.split(0.0, 0.8, &u);
    assert_eq!(r.motor_torque_nm, -100.0);
    assert!((r.friction_brake_torque_nm - 1400.0).abs() < 1e-9, "{r:?}");
    // Full brake: full regeneration and full friction.
    let r = v.split(0.0, 1.0, &u);
    assert_eq!((r.motor_torque_nm, r.friction_brake_torque_nm), (-100.0, 2000.0));
    // docs/control.md's worked example is these splits.
    let doc = control_doc();
    for (brake, label, note) in [
        (0.5, "0.5".to_string(), " (57 %)"),
        (knee, format!("{knee:.4}"), " (limit reached)"),
        (0.8, "0.8".into(), ""),
        (1.0, "1.0".into(), ""),
    ] {
        let r = v.split(0.0, brake, &u);
        let num = |x: f64| {
            let t = format!("{x:.2}");
            let t = t.trim_end_matches('0').trim_end_matches('.');
            signed(t.to_string())
        };
        let num1 = |x: f64| {
            let t = format!("{x:.1}");
            t.trim_end_matches(".0").to_string()
        };
        let row = format!(
            "| {label} | {} | {}{note} | {} |",
            num(r.requested_torque_nm),
            num(r.motor_torque_nm),
            num1(r.friction_brake_torque_nm)
        );
        doc_has(&doc, &row);
    }
    // Pedals outside [0, 1] (or NaN) are clamped.
    assert_eq!(v.split(f64::NAN, 7.0, &u), r);
    // Torque balance at the shaft, whenever regeneration is allowed: τ_r = τ_e + (−τ_b/r).
    for k in 0..=100 {
        let b = k as f64 / 100.0;
        let r = v.split(0.0, b, &u);
        assert!(
            (r.requested_torque_nm - (r.motor_torque_nm - r.friction_brake_torque_nm / 10.0)).abs() < 1e-9
        );
        assert!(r.motor_torque_nm >= -100.0 && r.friction_brake_torque_nm >= 0.0);
    }
}

#[test]
fn regeneration_is_inhibited_outside_its_speeds_and_above_its_soc() {
    let v = vcu(REGEN);
    let u = VcuInputs { speed_mps: 15.0, soc: 0.6, max_motor_torque_nm: 250.0, min_motor_torque_nm: -100.0 };
    for (why, inputs) in [
        ("below 5 km/h", VcuInputs { speed_mps: 1.0, ..u }),
        ("above 150 km/h", VcuInputs { speed_mps: 45.0, ..u }),
        ("SOC above 0.95", VcuInputs { soc: 0.97, ..u }),
    ] {
        // Brake 0.5: τ_r = −150 at the motor, all of it by friction: 1500 N·m at the wheels.
        let r = v.split(0.0, 0.5, &inputs);
        assert!(!r.regen_allowed, "{why}");
        assert_eq!(r.motor_torque_nm, 0.0, "{why}");
        assert!((r.friction_brake_torque_nm - 1500.0).abs() < 1e-9, "{why}: {r:?}");
        // Full brake: friction saturates at its 2000 N·m; the rest of τ_r = −300 is not available.
        assert_eq!(v.split(0.0, 1.0, &inputs).friction_brake_torque_nm, 2000.0, "{why}");
    }
    // At the thresholds themselves regeneration is allowed.
    let at = VcuInputs { speed_mps: 5.0 / 3.6, soc: 0.95, ..u };
    assert!((v.split(0.0, 0.5, &at).motor_torque_nm + 85.5).abs() < 1e-12);
    // Validation names the key.
    let regen = RegenPolicy::from_config(&toml::from_str(REGEN).unwrap()).unwrap();
    let e = Vcu::new(&VcuConfig { regen_fraction: 1.2 }, regen, 10.0, 2000.0).unwrap_err();
    assert_eq!(e.field(), "vcu.regen_fraction");
}

fn alltrax(loss_exponent: Option<f64>) -> CurrentLimit {
    let r = |current_a, duration_s| CurrentRating { current_a, duration_s };
    CurrentLimit::fit(&[r(600.0, 120.0), r(350.0, 300.0), r(250.0, 3600.0)], loss_exponent, 1.0).unwrap()
}

/// Time a constant `current` stays allowed from cold, stepping the model at `dt`.
fn time_allowed(lim: &CurrentLimit, current: f64, dt: f64, t_end: f64) -> f64 {
    let mut s = CurrentLimitState::default();
    let mut t = 0.0;
    while t < t_end {
        if lim.allowed_current_a(&s) < current * (1.0 - 1e-12) {
            return t;
        }
        s = lim.update(&s, current, dt).0;
        t += dt;
    }
    f64::INFINITY
}

#[test]
fn alltrax_ratings_are_reproduced_from_cold() {
    // 000: 600 A for 2 min, 350 A for 5 min, 250 A for 1 h.
    let lim = alltrax(None);
    println!(
        "fit: I_c = {:.4} A, τ = {:.2} s, n = {:.4}, peak {} A",
        lim.continuous_current_a(),
        lim.time_constant_s(),
        lim.loss_exponent(),
        lim.peak_current_a()
    );
    assert!((lim.loss_exponent() - 1.14).abs() < 0.01, "{}", lim.loss_exponent());
    assert!((lim.time_constant_s() - 263.0).abs() < 1.5, "{}", lim.time_constant_s());
    assert!((lim.continuous_current_a() - 250.0).abs() < 0.01);
    for (current, rating) in [(600.0, 120.0), (350.0, 300.0), (250.0, 3600.0)] {
        let closed = lim.time_allowed_from_cold_s(current);
        let stepped = time_allowed(&lim, current, DT, 7200.0);
        println!("{current} A: rated {rating} s, model {closed:.2} s (stepped {stepped:.2} s)");
        assert!((closed / rating - 1.0).abs() < 1e-3, "{current} A: {closed}");
        assert!((stepped - closed).abs() <= DT + 1e-6 * closed, "{current} A: {stepped} vs {closed}");
    }
    // docs/control.md's table: the fitted figures and each rating's time under both fits.
    let doc = control_doc();
    let i2t = alltrax(Some(2.0));
    doc_has(
        &doc,
        &format!(
            "| DC-X 600 rating | n fitted: n = {:.3}, I_c = {:.1} A, τ = {:.1} s | n = 2 (I²t): I_c = {:.1} A, τ = {:.1} s |",
            lim.loss_exponent(),
            lim.continuous_current_a(),
            lim.time_constant_s(),
            i2t.continuous_current_a(),
            i2t.time_constant_s()
        ),
    );
    for (current, rating, d2) in [(600.0, 120.0, 1), (350.0, 300.0, 1), (250.0, 3600.0, 2)] {
        let t1 = lim.time_allowed_from_cold_s(current);
        let t2 = i2t.time_allowed_from_cold_s(current);
        let pct = |t: f64, d: usize| {
            let e = 100.0 * (t / rating - 1.0);
            let e = if e.abs() < 0.5 * 10f64.powi(-(d as i32)) { 0.0 } else { e };
            if e == 0.0 { format!("{e:.d$} %") } else { signed(format!("{e:+.d$} %")).replace("+−", "−") }
        };
        doc_has(
            &doc,
            &format!(
                "| {current:.0} A, {rating:.0} s | {t1:.1} s ({}) | {t2:.1} s ({}) |",
                pct(t1, 2),
                pct(t2, d2)
            ),
        );
    }
    doc_has(&doc, &format!("(I_c = {:.4} A)", lim.continuous_current_a()));
    // With I²t (n = 2) the three ratings cannot all be met: −18.6 %, +22.7 %, −0.04 %.
    println!("n = 2 fit: I_c = {:.2} A, τ = {:.1} s", i2t.continuous_current_a(), i2t.time_constant_s());
    for (current, rating, error) in [(600.0, 120.0, -0.186), (350.0, 300.0, 0.227), (250.0, 3600.0, -0.0004)]
    {
        let e = i2t.time_allowed_from_cold_s(current) / rating - 1.0;
        println!("n = 2: {current} A: {:.1} s ({:+.1} %)", i2t.time_allowed_from_cold_s(current), 100.0 * e);
        assert!((e - error).abs() < 0.005, "{current} A: {e}");
    }
}

#[test]
fn the_limit_folds_back_to_the_continuous_rating_and_recovers() {
    let lim = alltrax(None);
    let ic = lim.continuous_current_a();
    // Demand 600 A for 30 min, carrying what is allowed: the limit never drops below I_c, the
    // state never passes 1, and after the budget is spent the current settles on I_c.
    let mut s = CurrentLimitState::default();
    let mut min_allowed = f64::INFINITY;
    for _ in 0..(1800.0 / DT) as usize {
        let i = lim.allowed_current_a(&s).min(600.0);
        min_allowed = min_allowed.min(i);
        s = lim.update(&s, i, DT).0;
        assert!(s.thermal_load <= 1.0 + 1e-9, "{}", s.thermal_load);
    }
    assert!(min_allowed >= ic, "{min_allowed}");
    assert!((lim.allowed_current_a(&s) - ic).abs() < 1e-6 * ic && (s.thermal_load - 1.0).abs() < 1e-6);
    // Cooling at zero current follows θ·e^(−t/τ): after τ·ln 2 the load has halved.
    let half = lim.time_constant_s() * 2f64.ln();
    let cooled = lim.update(&s, 0.0, half).0;
    assert!((cooled.thermal_load - 0.5 * s.thermal_load).abs() < 1e-12);
    // Stepped heating equals the closed form θ(t) = x·(1 − e^(−t/τ)).
    let x = lim.steady_state(350.0).thermal_load;
    let mut s = CurrentLimitState::default();
    for _ in 0..10_000 {
        s = lim.update(&s, -350.0, DT).0; // charging heats like discharging
    }
    let closed = x * (1.0 - (-100.0 / lim.time_constant_s()).exp());
    assert!((s.thermal_load - closed).abs() < 1e-9, "{} vs {closed}", s.thermal_load);
    assert!(
        (lim.derivatives(&CurrentLimitState::default(), 350.0).thermal_load - x / lim.time_constant_s())
            .abs()
            < 1e-15
    );
    // From a `[current_limit]` table.
    let c: CurrentLimitConfig = toml::from_str(
        "model = \"time_ratings\"\nfoldback_s = 1.0\nratings = [\n  { current_a = 600.0, duration_s = 120.0 },\n  \
         { current_a = 350.0, duration_s = 300.0 },\n  { current_a = 250.0, duration_s = 3600.0 },\n]\n",
    )
    .unwrap();
    assert_eq!(CurrentLimit::from_config(&c).unwrap(), lim);
}

#[test]
fn loading_a_vehicle_reads_no_pedal_file_the_dynamic_run_does() {
    // Vehicle::from_config reads no files: an open-loop driver's pedal CSV is a run input.
    let text = tractive::presets::vehicle_toml("bmw-i3").unwrap().to_owned()
        + "\n[driver]\nmodel = \"open_loop\"\nfile = \"missing-pedals.csv\"\n";
    let dir = tempfile::tempdir().unwrap();
    let v = tractive::vehicle::Vehicle::from_toml_str(&text, "car.toml", Some(dir.path())).unwrap();
    let e = v.dynamic_parts().unwrap_err().to_string();
    assert!(e.contains("missing-pedals.csv"), "{e}");
    // A bad [driver] value is still reported at load, with its key.
    let bad = tractive::presets::vehicle_toml("bmw-i3").unwrap().to_owned()
        + "\n[driver]\nmodel = \"pi_anticipative\"\npreview_s = -1.0\nswitch_threshold = 0.05\n[driver.throttle]\nkp_s_per_m = 1.0\nki_per_m = 1.0\nka_s2_per_m = 1.0\n[driver.brake]\nkp_s_per_m = 1.0\nki_per_m = 1.0\nka_s2_per_m = 1.0\n";
    let e = tractive::vehicle::Vehicle::from_toml_str(&bad, "car.toml", None).unwrap_err().to_string();
    assert!(e.contains("driver.preview_s"), "{e}");
}

/// docs/control.md's rates: the DC presets' current-loop steps (the dynamic mode's recommended
/// step, one loop update each) and the MUEV's speed error over UDDS's first 100 s at 0.1 ms.
#[test]
fn docs_control_rates_are_the_presets() {
    use tractive::sim::{Dynamic, DynamicOptions};
    use tractive::vehicle::Vehicle;
    let doc = control_doc();
    let dt = |name: &str| {
        let v = Vehicle::load(name).unwrap();
        Dynamic::new(v.clone(), v.dynamic_parts().unwrap(), None).unwrap().recommended_dt_s()
    };
    let steps: Vec<f64> = ["muev", "parcar", "golf-cart"].iter().map(|n| dt(n) * 1e3).collect();
    let (lo, hi) = steps.iter().fold((f64::INFINITY, 0.0f64), |(a, b), s| (a.min(*s), b.max(*s)));
    eprintln!("DC presets' steps: {steps:?} ms");
    doc_has(&doc, &format!("({lo:.1}–{hi:.1} ms for the DC\npresets)"));
    let v = Vehicle::load("muev").unwrap();
    let udds = DriveCycle::builtin("udds").unwrap();
    let t: Vec<f64> = udds.time_s().iter().copied().take_while(|t| *t <= 100.0).collect();
    let n = t.len();
    let first = DriveCycle::new("udds 100 s", t, udds.speed_mps()[..n].to_vec(), vec![0.0; n]).unwrap();
    let mut sim = Dynamic::new(v.clone(), v.dynamic_parts().unwrap(), None).unwrap();
    sim.run(&first, &DynamicOptions::new(1e-4, 1.0).unwrap(), &mut ()).unwrap();
    let rms = sim.summary(&first).speed_rms_error_mps.unwrap();
    doc_has(&doc, &format!("UDDS at 0.1 ms is {rms:.3} m/s RMS"));
}
