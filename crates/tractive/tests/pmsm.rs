//! The PMSM of the dynamic mode, its field-oriented control and the averaged inverter
//! (issue 3 acceptance): closed forms, energy balance along a transient, FOC limits, 004's bench
//! figures, inverter power balance, and the BMW i3-scale parameter set.

use std::f64::consts::{PI, SQRT_2};

use tractive::control::{CurrentControlInputs, CurrentController, CurrentControllerState};
use tractive::machines::pmsm::{
    FocRegion, Pmsm, PmsmConfig, PmsmInputs, PmsmState, abc_to_dq, dq_to_abc, flux,
};
use tractive::power::inverter::{Inverter, InverterConfig, linear_modulation_limit_v};
use tractive::units::rpm_to_radps;

/// 004 Table 1, with ψ from K_t (peak-phase-current reading of 004 eq. 7); the current limit is
/// 004 Table 2's 279 mN·m over K_t; friction from Table 2's with/without-friction columns.
const BENCH: &str = r#"
pole_pairs = 4
stator_resistance_ohm = 0.36
d_axis_inductance_h = 0.201e-3
q_axis_inductance_h = 0.201e-3
torque_constant_nm_per_a = 0.04533
max_phase_current_peak_a = 6.155
max_speed_rpm = 6000.0
rotor_inertia_kgm2 = 7.0e-6
current_loop_bandwidth_hz = 1000.0
[friction]
coulomb_torque_nm = 0.016
viscous_nm_s_per_rad = 2.646e-5
"#;

/// The BMW i3-scale estimate of docs/machines-pmsm.md (p = 6 public, the rest derived there).
const I3: &str = r#"
pole_pairs = 6
stator_resistance_ohm = 0.0394
d_axis_inductance_h = 0.187e-3
q_axis_inductance_h = 0.375e-3
flux_linkage_wb = 0.0658
max_phase_current_peak_a = 351.0
max_speed_rpm = 11600.0
rotor_inertia_kgm2 = 0.04
current_loop_bandwidth_hz = 500.0
[friction]
coulomb_torque_nm = 0.0
viscous_nm_s_per_rad = 0.0
"#;

const BENCH_BUS_V: f64 = 37.3;
const I3_BUS_V: f64 = 360.0;

fn machine(toml_text: &str) -> Pmsm {
    Pmsm::from_config(&toml::from_str::<PmsmConfig>(toml_text).unwrap(), "motor").unwrap()
}

fn bench() -> Pmsm {
    machine(BENCH)
}

fn i3() -> Pmsm {
    machine(I3)
}

/// One classical RK4 step of `x' = f(t, x)`.
fn rk4<const N: usize>(f: &impl Fn(f64, &[f64; N]) -> [f64; N], t: f64, x: &[f64; N], h: f64) -> [f64; N] {
    let add = |a: &[f64; N], b: &[f64; N], k: f64| std::array::from_fn::<f64, N, _>(|i| a[i] + k * b[i]);
    let k1 = f(t, x);
    let k2 = f(t + h / 2.0, &add(x, &k1, h / 2.0));
    let k3 = f(t + h / 2.0, &add(x, &k2, h / 2.0));
    let k4 = f(t + h, &add(x, &k3, h));
    std::array::from_fn(|i| x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]))
}

fn state(x: &[f64]) -> PmsmState {
    PmsmState { d_current_a: x[0], q_current_a: x[1] }
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-300)
}

fn voltage(m: &Pmsm, id: f64, iq: f64, w: f64) -> f64 {
    let (vd, vq) = m.steady_voltages_v(id, iq, w);
    vd.hypot(vq)
}

// ---------------------------------------------------------------- machine: closed forms

#[test]
fn steady_state_matches_the_hand_solved_2x2_system() {
    let m = i3();
    let (vd, vq, w) = (-120.0, 150.0, rpm_to_radps(3000.0));
    // By hand: ω_e = 6·314.159… ; [R, −ω_e·L_q; ω_e·L_d, R]·[i_d; i_q] = [v_d; v_q − ω_e·ψ].
    let we = 6.0 * 3000.0 * PI / 30.0;
    let (r, ld, lq, psi) = (0.0394, 0.187e-3, 0.375e-3, 0.0658);
    let (a11, a12, a21, a22) = (r, -we * lq, we * ld, r);
    let (b1, b2) = (vd, vq - we * psi);
    let det = a11 * a22 - a12 * a21;
    let id = (b1 * a22 - a12 * b2) / det;
    let iq = (a11 * b2 - a21 * b1) / det;
    let torque = 1.5 * 6.0 * (psi * iq + (ld - lq) * id * iq);

    let x = m.steady_state(vd, vq, w);
    assert!(rel(x.d_current_a, id) < 1e-6 && rel(x.q_current_a, iq) < 1e-6, "{x:?} vs ({id}, {iq})");
    let u = PmsmInputs { d_voltage_v: vd, q_voltage_v: vq, speed_radps: w };
    let out = m.outputs(&x, &u);
    assert!(
        rel(out.electromagnetic_torque_nm, torque) < 1e-6,
        "{} vs {torque}",
        out.electromagnetic_torque_nm
    );
    // An equilibrium indeed: the derivatives vanish (relative to R·i/L), and a long transient reaches it.
    let dx = m.derivatives(&x, &u);
    assert!(
        dx.d_current_a.abs() < 1e-9 * r * id.abs() / ld && dx.q_current_a.abs() < 1e-9 * r * iq.abs() / lq
    );
    let f = |_t: f64, s: &[f64; 2]| {
        let d = m.derivatives(&state(s), &u);
        [d.d_current_a, d.q_current_a]
    };
    let (mut s, h) = ([0.0; 2], 1e-6);
    for k in 0..100_000 {
        s = rk4(&f, k as f64 * h, &s, h);
    }
    assert!(rel(s[0], id) < 1e-6 && rel(s[1], iq) < 1e-6, "{s:?}");
}

#[test]
fn rl_step_response_of_i_d_at_standstill() {
    let m = bench();
    let (v, r, l) = (1.0, 0.36, 0.201e-3);
    let tau = l / r;
    let u = PmsmInputs { d_voltage_v: v, q_voltage_v: 0.0, speed_radps: 0.0 };
    let f = |_t: f64, s: &[f64; 2]| {
        let d = m.derivatives(&state(s), &u);
        [d.d_current_a, d.q_current_a]
    };
    let h = tau / 2000.0;
    let mut s = [0.0; 2];
    for k in 1..=10_000 {
        s = rk4(&f, (k - 1) as f64 * h, &s, h);
        if k % 1000 == 0 {
            let t = k as f64 * h;
            let exact = v / r * (1.0 - (-t / tau).exp());
            assert!((s[0] - exact).abs() < 1e-6 * v / r, "t = {t}: {} vs {exact}", s[0]);
            assert_eq!(s[1], 0.0);
        }
    }
    // No torque at standstill with i_q = 0, and all input power goes to copper and field energy.
    let out = m.outputs(&state(&s), &u);
    assert_eq!(out.electromagnetic_torque_nm, 0.0);
    assert!(rel(out.power.input_w, out.power.copper_loss_w + out.power.stored_rate_w) < 1e-12);
}

#[test]
fn energy_balance_along_a_transient() {
    // Salient machine with iron loss and friction; speed ramp; rotating voltage vector.
    let mut m = machine(
        &I3.replace("coulomb_torque_nm = 0.0", "coulomb_torque_nm = 0.5")
            .replace("viscous_nm_s_per_rad = 0.0", "viscous_nm_s_per_rad = 2e-3"),
    );
    m.iron_loss_resistance_ohm = Some(25.0);
    let speed = |t: f64| 50.0 + 4000.0 * t; // rad/s, 50 → 250 over 50 ms
    let volts = |t: f64| {
        let a = 0.3 + 40.0 * t;
        PmsmInputs { d_voltage_v: -60.0 * a.sin(), q_voltage_v: 200.0 * a.cos(), speed_radps: speed(t) }
    };
    // x = [i_d, i_q, ∫P_in, ∫P_cu, ∫T_em·ω, ∫P_fe, ∫P_f, ∫P_shaft]
    let f = |t: f64, x: &[f64; 8]| {
        let u = volts(t);
        let s = state(x);
        let d = m.derivatives(&s, &u);
        let p = m.outputs(&s, &u).power;
        [
            d.d_current_a,
            d.q_current_a,
            p.input_w,
            p.copper_loss_w,
            p.air_gap_w,
            p.iron_loss_w,
            p.friction_loss_w,
            p.output_w,
        ]
    };
    let (mut x, h, steps) = ([0.0; 8], 1e-6, 50_000);
    for k in 0..steps {
        x = rk4(&f, k as f64 * h, &x, h);
    }
    let stored = m.stored_energy_j(&state(&x));
    let (e_in, e_cu, e_gap, e_fe, e_f, e_out) = (x[2], x[3], x[4], x[5], x[6], x[7]);
    assert!(e_in.abs() > 100.0 && e_gap.abs() > 10.0 && stored > 1.0 && e_fe > 0.1, "{x:?}");
    assert!(
        (e_in - (e_cu + e_gap + stored)).abs() < 1e-6 * e_in.abs(),
        "{e_in} vs {}",
        e_cu + e_gap + stored
    );
    assert!((e_gap - (e_fe + e_f + e_out)).abs() < 1e-6 * e_gap.abs());
}

#[test]
fn park_transform_is_amplitude_invariant_and_004_eq7_is_k_t_times_peak_current() {
    let (amp, phase, theta) = (5.0, 0.7, 1.234);
    let i_abc: [f64; 3] = std::array::from_fn(|k| amp * (theta + phase - k as f64 * 2.0 * PI / 3.0).cos());
    let v_abc: [f64; 3] = std::array::from_fn(|k| 20.0 * (theta + 0.2 - k as f64 * 2.0 * PI / 3.0).cos());
    let (id, iq) = abc_to_dq(i_abc, theta);
    let (vd, vq) = abc_to_dq(v_abc, theta);
    assert!((id.hypot(iq) - amp).abs() < 1e-12, "peak phase current = |i_dq|");
    let p_abc: f64 = (0..3).map(|k| v_abc[k] * i_abc[k]).sum();
    assert!((p_abc - 1.5 * (vd * id + vq * iq)).abs() < 1e-10);
    let back = dq_to_abc(id, iq, theta);
    assert!((0..3).all(|k| (back[k] - i_abc[k]).abs() < 1e-12));
    // 004 eq. 6–7: i_rms = √(Σi²/3), τ = K_t·√2·i_rms — equals the model's torque for i_d = 0.
    let m = bench();
    let i = dq_to_abc(0.0, 3.0, theta);
    let i_rms = ((i[0] * i[0] + i[1] * i[1] + i[2] * i[2]) / 3.0).sqrt();
    let tau_004 = 0.04533 * SQRT_2 * i_rms;
    assert!(rel(m.electromagnetic_torque_nm(0.0, 3.0), tau_004) < 1e-12);
}

// ---------------------------------------------------------------- FOC

#[test]
fn mtpa_at_low_speed_gives_zero_d_current_for_equal_inductances() {
    let m = bench();
    for t in [0.05, 0.2, -0.15] {
        let r = m.current_reference(t, rpm_to_radps(1000.0), BENCH_BUS_V);
        assert_eq!(r.region, FocRegion::Mtpa);
        assert_eq!(r.d_current_a, 0.0);
        assert!((r.torque_nm - t).abs() < 1e-12 * t.abs(), "{r:?}");
        assert!((r.q_current_a - t / 0.04533).abs() < 1e-12);
    }
}

#[test]
fn mtpa_of_a_salient_machine_matches_its_closed_form() {
    // ψ = L_d·I and L_q = 2·L_d make the MTPA point at current I exactly i_d = −I/2, i_q = √3/2·I,
    // T = 1.5·p·ψ·I·3√3/4.
    let mut m = i3();
    let i = 351.0;
    m.d_inductance_h = m.flux_linkage_wb / i;
    m.q_inductance_h = 2.0 * m.d_inductance_h;
    let t = 1.5 * 6.0 * m.flux_linkage_wb * i * 3.0 * 3f64.sqrt() / 4.0;
    let (id, iq) = m.mtpa_currents(t);
    assert!((id + i / 2.0).abs() < 1e-9 * i && (iq - 3f64.sqrt() / 2.0 * i).abs() < 1e-9 * i, "({id}, {iq})");
    // At 500 rpm the voltage is far from the limit: the reference is the MTPA point, torque = request.
    let r = m.current_reference(0.6 * t, rpm_to_radps(500.0), I3_BUS_V);
    assert_eq!(r.region, FocRegion::Mtpa);
    assert!((r.torque_nm - 0.6 * t).abs() < 1e-9 * t);
    // MTPA is the most torque at its current: ±1° around it gives less.
    let mag = r.d_current_a.hypot(r.q_current_a);
    let gamma = r.d_current_a.atan2(r.q_current_a);
    for dg in [-0.0175, 0.0175] {
        let (d, q) = (mag * (gamma + dg).sin(), mag * (gamma + dg).cos());
        assert!(m.electromagnetic_torque_nm(d, q) < r.torque_nm);
    }
}

#[test]
fn current_limit_holds_and_caps_the_torque() {
    for m in [bench(), i3()] {
        let bus = if m.pole_pairs == 4 { BENCH_BUS_V } else { I3_BUS_V };
        let w = 0.1 * m.max_speed_radps;
        let r = m.current_reference(1e6, w, bus);
        assert_eq!(r.region, FocRegion::Limited);
        assert!((r.d_current_a.hypot(r.q_current_a) - m.max_current_a).abs() < 1e-9 * m.max_current_a);
        assert!((r.torque_nm - m.max_torque_nm(w, bus)).abs() < 1e-12);
        assert!(voltage(&m, r.d_current_a, r.q_current_a, w) <= linear_modulation_limit_v(bus));
        // Generating mirrors it.
        let g = m.current_reference(-1e6, w, bus);
        assert!((g.d_current_a.hypot(g.q_current_a) - m.max_current_a).abs() < 1e-9 * m.max_current_a);
        assert!((g.torque_nm + m.max_regen_torque_nm(w, bus)).abs() < 1e-12);
    }
}

/// The largest torque over a polar grid of the current disk with |v| ≤ V_max — an independent check.
fn brute_force_max_torque(m: &Pmsm, w: f64, bus: f64, sign: f64) -> f64 {
    let v_max = linear_modulation_limit_v(bus);
    let mut best: f64 = 0.0;
    for a in 0..=2000 {
        let gamma = PI * a as f64 / 2000.0;
        for k in 0..=400 {
            let i = m.max_current_a * k as f64 / 400.0;
            let (id, iq) = (i * gamma.cos(), sign * i * gamma.sin());
            if voltage(m, id, iq, w) <= v_max {
                best = best.max(sign * m.electromagnetic_torque_nm(id, iq));
            }
        }
    }
    best
}

#[test]
fn above_base_speed_the_voltage_limit_holds_and_the_torque_is_the_most_possible() {
    let m = i3();
    let v_max = linear_modulation_limit_v(I3_BUS_V);
    for rpm in [4000.0, 6000.0, 9000.0, 11600.0] {
        let w = rpm_to_radps(rpm);
        // Beyond the envelope: the envelope point.
        let r = m.current_reference(1e6, w, I3_BUS_V);
        let v = voltage(&m, r.d_current_a, r.q_current_a, w);
        assert_eq!(r.region, FocRegion::Limited);
        assert!(v <= v_max * (1.0 + 1e-9), "{rpm} rpm: |v| = {v} > {v_max}");
        assert!(r.d_current_a.hypot(r.q_current_a) <= m.max_current_a * (1.0 + 1e-12));
        let t_max = m.max_torque_nm(w, I3_BUS_V);
        assert_eq!(r.torque_nm, t_max);
        let grid = brute_force_max_torque(&m, w, I3_BUS_V, 1.0);
        assert!(t_max >= grid * (1.0 - 1e-9), "{rpm} rpm: {t_max} < grid {grid}");
        assert!(t_max <= grid * (1.0 + 5e-3), "{rpm} rpm: {t_max} ≫ grid {grid}");
        // Generating: its own envelope (slacker: R·i_q now lowers v_q), same checks.
        let g = m.current_reference(-1e6, w, I3_BUS_V);
        assert!(voltage(&m, g.d_current_a, g.q_current_a, w) <= v_max * (1.0 + 1e-9));
        assert!(g.d_current_a.hypot(g.q_current_a) <= m.max_current_a * (1.0 + 1e-12));
        let g_grid = brute_force_max_torque(&m, w, I3_BUS_V, -1.0);
        assert!(
            -g.torque_nm >= g_grid * (1.0 - 1e-9) && -g.torque_nm <= g_grid * (1.0 + 5e-3),
            "{g:?} vs {g_grid}"
        );
        assert!(-g.torque_nm > t_max, "{rpm} rpm: regen {} vs motoring {t_max}", -g.torque_nm);
        let shaft =
            m.operating_point_for_torque(-m.max_regen_shaft_torque_nm(w, I3_BUS_V), w, I3_BUS_V).unwrap();
        assert!(rel(shaft.electromagnetic_torque_nm, g.torque_nm) < 1e-9);
        // Within the envelope: field weakening meets the request on the voltage limit, with the
        // least current of all voltage-feasible points on that torque curve.
        for frac in [0.3, 0.7, 0.95] {
            let t = frac * t_max;
            let r = m.current_reference(t, w, I3_BUS_V);
            assert!((r.torque_nm - t).abs() < 1e-9 * t);
            let v = voltage(&m, r.d_current_a, r.q_current_a, w);
            assert!(v <= v_max * (1.0 + 1e-9), "{v}");
            if r.region == FocRegion::Mtpa {
                // Only where the magnet voltage alone fits (ψ·ω_e < V_max below 5000 rpm) …
                assert!(rpm < 5000.0 && m.flux_linkage_wb * 6.0 * w < v_max, "{rpm} rpm, {t} N·m: {r:?}");
                continue;
            }
            // … otherwise field weakening, on the voltage limit.
            assert_eq!(r.region, FocRegion::FieldWeakening, "{rpm} rpm, {t} N·m");
            assert!(v >= v_max * (1.0 - 1e-9), "{v}");
            let i_ref = r.d_current_a.hypot(r.q_current_a);
            assert!(i_ref <= m.max_current_a);
            for k in 0..=2000 {
                let id = -m.max_current_a * k as f64 / 2000.0;
                let iq = t / (1.5 * 6.0 * (m.flux_linkage_wb + (m.d_inductance_h - m.q_inductance_h) * id));
                if voltage(&m, id, iq, w) <= v_max {
                    assert!(id.hypot(iq) >= i_ref * (1.0 - 1e-9), "{id}, {iq} uses less current than {r:?}");
                }
            }
        }
    }
}

#[test]
fn field_weakening_envelope_matches_the_closed_form_without_resistance() {
    // R → 0, L_d = L_q: circles i_d² + i_q² = I² and (ψ + L·i_d)² + (L·i_q)² = (V/ω_e)² meet at
    // i_d = ((V/ω_e)² − ψ² − L²·I²)/(2·ψ·L).
    let mut m = bench();
    m.stator_resistance_ohm = 1e-9;
    m.max_current_a = 20.0;
    let (psi, l, i) = (m.flux_linkage_wb, m.d_inductance_h, 20.0);
    let v = linear_modulation_limit_v(BENCH_BUS_V);
    for rpm in [6500.0, 8000.0, 10000.0] {
        let we = 4.0 * rpm_to_radps(rpm);
        let id = ((v / we).powi(2) - psi * psi - l * l * i * i) / (2.0 * psi * l);
        let iq = (i * i - id * id).sqrt();
        let t = 1.5 * 4.0 * psi * iq;
        let t_model = m.max_torque_nm(rpm_to_radps(rpm), BENCH_BUS_V);
        assert!(rel(t_model, t) < 1e-6, "{rpm} rpm: {t_model} vs {t}");
    }
}

#[test]
fn no_current_holds_the_voltage_when_the_back_emf_exceeds_the_bus() {
    let m = bench(); // ψ/L_d = 37.6 A ≫ I_max: no torque is left above ≈ 8100 rpm
    let w = rpm_to_radps(20_000.0);
    assert_eq!(m.max_torque_nm(w, BENCH_BUS_V), 0.0);
    let r = m.current_reference(0.1, w, BENCH_BUS_V);
    assert_eq!(r.region, FocRegion::Uncontrollable);
    assert_eq!((r.q_current_a, r.torque_nm), (0.0, 0.0));
    assert!((r.d_current_a + m.max_current_a).abs() < 1e-12);
    assert!(m.operating_point_for_torque(0.1, w.min(m.max_speed_radps), 1.0).is_none());
}

// ---------------------------------------------------------------- 004's bench figures

#[test]
fn bench_constants_disagree_by_sqrt_two_thirds() {
    // 004 Table 1: K_e = 4.75 V/krpm read as line-to-line RMS, and K_t = 0.04533 N·m/A read as
    // per peak phase ampere (004 eq. 7), give two fluxes a factor √(2/3) apart.
    let psi_t = flux::flux_linkage_from_torque_constant(0.04533, 4);
    let psi_e = flux::flux_linkage_from_back_emf_constant(4.75, 4);
    assert!((psi_t - 7.555e-3).abs() < 1e-6 && (psi_e - 9.259e-3).abs() < 1e-6, "{psi_t} {psi_e}");
    let ratio = psi_t / psi_e;
    assert!((ratio / (2.0f64 / 3.0).sqrt() - 1.0).abs() < 1e-3, "ratio {ratio}");
    // Because K_t ≈ K_e expressed in V·s/rad (the brushless-DC habit): 4.75/104.72 = 0.04536.
    assert!(rel(4.75 / flux::RADPS_PER_KRPM, 0.04533) < 1e-3);

    // Which reading do 004's own figures support? No-load speed at the 37.3 V bus (SVPWM, i = 0):
    let v_max = linear_modulation_limit_v(BENCH_BUS_V);
    let n0 = |psi: f64| v_max / (4.0 * psi) * 30.0 / PI;
    assert!((n0(psi_t) - 6805.0).abs() < 1.0, "{}", n0(psi_t)); // above Table 2's 6 krpm
    assert!((n0(psi_e) - 5553.0).abs() < 1.0, "{}", n0(psi_e)); // below it: 6 krpm unreachable without field weakening
    // The K_e reading, even with field weakening (which 004 §5 says the bench did not use), at the
    // current that gives 279 mN·m: far from 171.7 W at 6 krpm.
    let mut ke = bench();
    ke.flux_linkage_wb = psi_e;
    ke.max_current_a = 0.279 / ke.torque_constant_nm_per_a();
    let w = rpm_to_radps(6000.0);
    let p_ke = ke.max_torque_nm(w, BENCH_BUS_V) * w;
    let grid = brute_force_max_torque(&ke, w, BENCH_BUS_V, 1.0) * w;
    assert!(rel(p_ke, grid) < 5e-3 && (p_ke - 52.5).abs() < 0.5, "{p_ke} W (grid {grid} W)");
    println!("K_e reading: {p_ke:.1} W at 6 krpm vs 171.7 W ({:+.1} %)", (p_ke / 171.7 - 1.0) * 100.0);
}

#[test]
fn bench_rated_point_is_reproduced_with_the_torque_constant_reading() {
    let m = bench();
    let w = rpm_to_radps(6000.0);
    let v_max = linear_modulation_limit_v(BENCH_BUS_V);
    // Table 2 without friction: 279 mN·m, 171.7 W at 6 krpm.
    let t = m.max_torque_nm(w, BENCH_BUS_V);
    let op = m.operating_point_for_torque(t - m.friction.torque_nm(w), w, BENCH_BUS_V).unwrap();
    assert_eq!(op.d_current_a, 0.0, "current-limited, no field weakening needed at 6 krpm");
    assert!(rel(t, 0.279) < 1e-4, "{t}");
    let v = op.d_voltage_v.hypot(op.q_voltage_v);
    assert!(v < v_max && v > 0.99 * v_max, "the voltage limit is just reached at 6 krpm: {v} of {v_max}");
    // With i_d = 0 the voltage limit alone would allow (R·i + ω_e·ψ)² + (ω_e·L·i)² = V² →
    let (r, l, we, psi) = (0.36, 0.201e-3, 4.0 * w, m.flux_linkage_wb);
    let (a, b, c) = (r * r + (we * l).powi(2), 2.0 * r * we * psi, (we * psi).powi(2) - v_max * v_max);
    let i_v = (-b + (b * b - 4.0 * a * c).sqrt()) / (2.0 * a);
    assert!((1.5 * 4.0 * psi * i_v - 0.290).abs() < 1e-3, "{}", 1.5 * 4.0 * psi * i_v);
    let p = op.power.air_gap_w;
    let err = p / 171.7 - 1.0;
    println!(
        "rated point: {:.1} mN·m, {p:.1} W at 6 krpm vs 279 mN·m, 171.7 W ({:+.2} %)",
        t * 1e3,
        err * 100.0
    );
    // 279 mN·m × 628.3 rad/s = 175.3 W: Table 2's torque and power are not one point; 2.1 % apart.
    assert!((err - 0.021).abs() < 1e-3, "{err}");
    // Table 2 with friction: 263 mN·m (at low speed) and 151.2 W at 6 krpm.
    // At 100 rpm (10.5 rad/s, well outside the friction's 1 rad/s smoothing band) the viscous
    // part is 0.28 mN·m: 279 − 16 − 0.28 mN·m (I_max rounded to 6.155 A).
    let w_low = rpm_to_radps(100.0);
    let low = m.max_shaft_torque_nm(w_low, BENCH_BUS_V);
    assert!((low - (0.263 - 2.646e-5 * w_low)).abs() < 5e-5, "{low}");
    let p_f = m.max_shaft_torque_nm(w, BENCH_BUS_V) * w;
    let err_f = p_f / 151.2 - 1.0;
    println!("with friction: {p_f:.1} W vs 151.2 W ({:+.2} %)", err_f * 100.0);
    assert!((err_f - 0.024).abs() < 1e-3, "{err_f}");
    assert!(rel(op.power.friction_loss_w, 171.7 - 151.2) < 1e-3, "Table 2's friction power at 6 krpm");
}

// ---------------------------------------------------------------- both modes

#[test]
fn quasi_static_operating_point_closes_its_power_balance() {
    let mut m = machine(&I3.replace("viscous_nm_s_per_rad = 0.0", "viscous_nm_s_per_rad = 1e-3"));
    m.iron_loss_resistance_ohm = Some(30.0);
    for (t, rpm) in [(150.0, 2000.0), (-80.0, 3000.0), (60.0, 8000.0), (0.0, 10_000.0)] {
        let w = rpm_to_radps(rpm);
        let op = m.operating_point_for_torque(t, w, I3_BUS_V).unwrap();
        assert!((op.shaft_torque_nm - t).abs() < 1e-9 * 270.0, "{op:?}");
        let p = op.power;
        let sum = p.copper_loss_w + p.iron_loss_w + p.friction_loss_w + p.output_w;
        assert!((p.input_w - sum).abs() < 1e-9 * p.input_w.abs().max(1.0), "{p:?}");
        assert!(p.iron_loss_w > 0.0 && p.copper_loss_w > 0.0);
        // The dynamic model held at the quasi-static voltages sits at the quasi-static currents.
        let x = m.steady_state(op.d_voltage_v, op.q_voltage_v, w);
        assert!((x.d_current_a - op.d_current_a).abs() < 1e-9 * 351.0);
        assert!((x.q_current_a - op.q_current_a).abs() < 1e-9 * 351.0);
    }
    assert!(m.operating_point_for_torque(400.0, rpm_to_radps(1000.0), I3_BUS_V).is_none());
    assert!(m.operating_point_for_torque(10.0, rpm_to_radps(12_000.0), I3_BUS_V).is_none());
}

/// Closed loop: FOC references → PI current loops → inverter → machine (RK4), at fixed speed.
fn closed_loop(m: &Pmsm, inv: &Inverter, torque: f64, w: f64, bus: f64, t_end: f64) -> (PmsmState, f64) {
    let ctl = CurrentController::from_machine(m).unwrap();
    let r = m.current_reference(torque, w, bus);
    let (mut x, mut c, dt) = ([0.0; 2], CurrentControllerState::default(), 5e-6);
    let mut p_dc = 0.0;
    let v_max = linear_modulation_limit_v(bus);
    for k in 0..(t_end / dt) as usize {
        let u = CurrentControlInputs {
            d_current_ref_a: r.d_current_a,
            q_current_ref_a: r.q_current_a,
            d_current_a: x[0],
            q_current_a: x[1],
            speed_radps: w,
            dc_voltage_v: bus,
        };
        let (nc, out) = ctl.update(&c, &u, dt);
        c = nc;
        let v = inv.modulate(out.d_voltage_ref_v, out.q_voltage_ref_v, bus);
        assert!(v.d_voltage_v.hypot(v.q_voltage_v) <= v_max * (1.0 + 1e-12));
        let inp = PmsmInputs { d_voltage_v: v.d_voltage_v, q_voltage_v: v.q_voltage_v, speed_radps: w };
        let f = |_t: f64, s: &[f64; 2]| {
            let d = m.derivatives(&state(s), &inp);
            [d.d_current_a, d.q_current_a]
        };
        x = rk4(&f, k as f64 * dt, &x, dt);
        p_dc = inv.dc_side(v.d_voltage_v, v.q_voltage_v, x[0], x[1], bus).dc_power_w;
    }
    (state(&x), p_dc)
}

fn i3_inverter() -> Inverter {
    Inverter::from_config(&InverterConfig {
        switching_frequency_hz: 10_000.0,
        device_threshold_voltage_v: 0.8,
        device_resistance_ohm: 1.5e-3,
        switching_energy_j: 0.030,
        switching_reference_current_a: 400.0,
        switching_reference_voltage_v: 300.0,
    })
    .unwrap()
}

#[test]
fn a_dynamic_run_held_at_steady_state_equals_the_quasi_static_answer() {
    let m = i3();
    let inv = i3_inverter();
    for (t, rpm) in [(200.0, 1500.0), (100.0, 6000.0)] {
        let w = rpm_to_radps(rpm);
        let op = m.operating_point_for_torque(t, w, I3_BUS_V).unwrap();
        let (x, p_dc) = closed_loop(&m, &inv, t, w, I3_BUS_V, 0.2);
        assert!((x.d_current_a - op.d_current_a).abs() < 1e-6 * 351.0, "{x:?} vs {op:?}");
        assert!((x.q_current_a - op.q_current_a).abs() < 1e-6 * 351.0, "{x:?} vs {op:?}");
        let qs = inv.dc_side(op.d_voltage_v, op.q_voltage_v, op.d_current_a, op.q_current_a, I3_BUS_V);
        assert!(rel(p_dc, qs.dc_power_w) < 1e-6, "{p_dc} vs {}", qs.dc_power_w);
    }
}

#[test]
fn current_loop_is_first_order_at_its_bandwidth() {
    let m = bench(); // 1 kHz
    let ctl = CurrentController::from_machine(&m).unwrap();
    let tau = 1.0 / (2.0 * PI * 1000.0);
    let (mut x, mut c, dt) = ([0.0; 2], CurrentControllerState::default(), tau / 400.0);
    let w = rpm_to_radps(2000.0);
    let steps = 400;
    for k in 0..steps {
        let u = CurrentControlInputs {
            d_current_ref_a: 0.0,
            q_current_ref_a: 2.0,
            d_current_a: x[0],
            q_current_a: x[1],
            speed_radps: w,
            dc_voltage_v: BENCH_BUS_V,
        };
        let (nc, out) = ctl.update(&c, &u, dt);
        assert!(!out.saturated);
        c = nc;
        let inp =
            PmsmInputs { d_voltage_v: out.d_voltage_ref_v, q_voltage_v: out.q_voltage_ref_v, speed_radps: w };
        let f = |_t: f64, s: &[f64; 2]| {
            let d = m.derivatives(&state(s), &inp);
            [d.d_current_a, d.q_current_a]
        };
        x = rk4(&f, k as f64 * dt, &x, dt);
    }
    // After one time constant: 1 − e^{−1} of the step (sampled loop: within 1 %); i_d stays ≈ 0.
    let expect = 2.0 * (1.0 - (-1.0f64).exp());
    assert!(rel(x[1], expect) < 1e-2, "{} vs {expect}", x[1]);
    assert!(x[0].abs() < 2e-2 * 2.0, "{}", x[0]);
    assert!(
        CurrentController::from_machine(&machine(&I3.replace("current_loop_bandwidth_hz = 500.0", "")))
            .is_err()
    );
}

// ---------------------------------------------------------------- inverter

#[test]
fn inverter_power_balance_and_loss_formulas() {
    let inv = i3_inverter();
    for (vd, vq, id, iq) in
        [(-80.0, 180.0, -150.0, 250.0), (-60.0, 150.0, -100.0, -200.0), (0.0, 0.0, 0.0, 0.0)]
    {
        let p = inv.dc_side(vd, vq, id, iq, I3_BUS_V);
        assert!(p.losses.conduction_w >= 0.0 && p.losses.switching_w >= 0.0);
        assert!(
            (p.dc_power_w - (p.ac_power_w + p.losses.total_w())).abs() < 1e-9 * p.dc_power_w.abs().max(1.0)
        );
        assert!((p.dc_current_a * I3_BUS_V - p.dc_power_w).abs() < 1e-9 * p.dc_power_w.abs().max(1.0));
        assert!((p.ac_power_w - 1.5 * (vd * id + vq * iq)).abs() < 1e-9);
    }
    let zero = inv.losses(0.0, 0.0, I3_BUS_V);
    assert_eq!((zero.conduction_w, zero.switching_w), (0.0, 0.0));

    // The averaged formulas against a numerical average over one electrical period of the
    // three phase currents (each conducting through V_0 + r·|i|, switching E·|i|/I_ref·V/V_ref).
    let (id, iq) = (-120.0, 300.0);
    let n = 100_000;
    let (mut cond, mut sw) = (0.0, 0.0);
    for k in 0..n {
        let th = 2.0 * PI * (k as f64 + 0.5) / n as f64;
        for i in dq_to_abc(id, iq, th) {
            cond += inv.device_threshold_voltage_v * i.abs() + inv.device_resistance_ohm * i * i;
            sw += inv.switching_frequency_hz * inv.switching_energy_j * i.abs()
                / inv.switching_reference_current_a
                * I3_BUS_V
                / inv.switching_reference_voltage_v;
        }
    }
    let l = inv.losses(id, iq, I3_BUS_V);
    assert!(rel(l.conduction_w, cond / n as f64) < 1e-6, "{} vs {}", l.conduction_w, cond / n as f64);
    assert!(rel(l.switching_w, sw / n as f64) < 1e-6);
    // Order of magnitude for this estimate set at the i3 corner (75 kW): about 2 % of the power.
    let corner = inv.losses(-175.5, 304.0, I3_BUS_V).total_w();
    assert!(corner > 1000.0 && corner < 2000.0, "{corner}");
}

#[test]
fn modulation_limit_is_the_svpwm_linear_range() {
    let inv = i3_inverter();
    let v_max = linear_modulation_limit_v(I3_BUS_V);
    assert!(rel(v_max, 360.0 / 3f64.sqrt()) < 1e-15);
    let m = inv.modulate(300.0, 400.0, I3_BUS_V);
    assert!(m.saturated && m.modulation_index == 1.0);
    assert!((m.d_voltage_v.hypot(m.q_voltage_v) - v_max).abs() < 1e-9);
    assert!(rel(m.q_voltage_v / m.d_voltage_v, 400.0 / 300.0) < 1e-12, "angle kept");
    // At the limit the line-to-line peak equals the bus voltage: what SVPWM can make without overmodulation.
    let mut peak: f64 = 0.0;
    for k in 0..3600 {
        let v = dq_to_abc(m.d_voltage_v, m.q_voltage_v, 2.0 * PI * k as f64 / 3600.0);
        peak = peak.max((v[0] - v[1]).abs());
    }
    assert!(peak <= 360.0 * (1.0 + 1e-9) && peak > 360.0 * (1.0 - 1e-5), "{peak}");
    let ok = inv.modulate(50.0, 100.0, I3_BUS_V);
    assert!(!ok.saturated && ok.d_voltage_v == 50.0 && ok.q_voltage_v == 100.0);
    assert_eq!(inv.modulate(10.0, 10.0, 0.0).d_voltage_v, 0.0);
}

// ---------------------------------------------------------------- BMW i3-scale set

#[test]
fn i3_parameter_set_produces_the_004_envelope_at_360_v() {
    let m = i3();
    let v_max = linear_modulation_limit_v(I3_BUS_V);
    let base = 75_000.0 / 270.0; // 004 Table 2 corner, rad/s (2653 rpm)
    for rpm in [0.0, 500.0, 1000.0, 2000.0, 2600.0] {
        let w = rpm_to_radps(rpm);
        let t = m.max_torque_nm(w, I3_BUS_V);
        assert!(rel(t, 270.0) < 2e-3, "{rpm} rpm: {t} N·m");
    }
    let mut p_min: f64 = f64::MAX;
    let mut p_peak: f64 = 0.0;
    for k in 0..=40 {
        let w = base + (m.max_speed_radps - base) * k as f64 / 40.0;
        let r = m.current_reference(1e6, w, I3_BUS_V);
        assert!(voltage(&m, r.d_current_a, r.q_current_a, w) <= v_max * (1.0 + 1e-9));
        let p = r.torque_nm * w;
        p_min = p_min.min(p);
        p_peak = p_peak.max(p);
    }
    println!(
        "i3 set: {:.1} N·m to base, {:.1}–{:.1} kW from 2653 to 11 600 rpm",
        m.max_torque_nm(0.0, I3_BUS_V),
        p_min / 1e3,
        p_peak / 1e3
    );
    assert!(p_min >= 75_000.0 * (1.0 - 2e-3), "{p_min}");
    assert!(p_peak <= 125_000.0, "{p_peak}");
    // The flux, inductance and current make an "infinite-speed" design: ψ ≈ L_d·I_max.
    assert!(rel(m.flux_linkage_wb, m.d_inductance_h * m.max_current_a) < 5e-3);
}

#[test]
fn config_errors_name_the_key() {
    let two = BENCH.replace(
        "torque_constant_nm_per_a = 0.04533",
        "torque_constant_nm_per_a = 0.04533\nflux_linkage_wb = 0.0075",
    );
    let e = Pmsm::from_config(&toml::from_str::<PmsmConfig>(&two).unwrap(), "motor").unwrap_err();
    assert_eq!(e.field(), "motor.flux_linkage_wb");
    let none = BENCH.replace("torque_constant_nm_per_a = 0.04533", "");
    assert!(Pmsm::from_config(&toml::from_str::<PmsmConfig>(&none).unwrap(), "motor").is_err());
    let neg = BENCH.replace("stator_resistance_ohm = 0.36", "stator_resistance_ohm = -0.36");
    let e = Pmsm::from_config(&toml::from_str::<PmsmConfig>(&neg).unwrap(), "motor").unwrap_err();
    assert_eq!(e.field(), "motor.stator_resistance_ohm");
    let zero = BENCH.replace("pole_pairs = 4", "pole_pairs = 0");
    assert_eq!(
        Pmsm::from_config(&toml::from_str::<PmsmConfig>(&zero).unwrap(), "motor").unwrap_err().field(),
        "motor.pole_pairs"
    );
    assert!(toml::from_str::<PmsmConfig>(&format!("{BENCH}\ncolour = 1\n")).is_err());
    // The back-EMF key gives the K_e reading.
    let ke = BENCH.replace("torque_constant_nm_per_a = 0.04533", "back_emf_line_rms_v_per_krpm = 4.75");
    assert!(rel(machine(&ke).flux_linkage_wb, 9.2589e-3) < 1e-4);
    let e = Inverter::from_config(&InverterConfig {
        switching_frequency_hz: 1e4,
        device_threshold_voltage_v: 0.8,
        device_resistance_ohm: 1e-3,
        switching_energy_j: 0.03,
        switching_reference_current_a: 0.0,
        switching_reference_voltage_v: 300.0,
    })
    .unwrap_err();
    assert_eq!(e.field(), "inverter.switching_reference_current_a");
}
