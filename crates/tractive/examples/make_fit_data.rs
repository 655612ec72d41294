//! Writes the example test records of `examples/fit/` (one per `tractive fit` routine) from the
//! documents' identified parameters, with Gaussian noise (fixed seed) and a data logger's
//! quantisation, so every fit command can be tried:
//!
//! ```text
//! cargo run -p tractive --example make_fit_data -- examples/fit
//! ```
//!
//! The motor is 002's rig motor (R = 0.46 Ω, L = 3.1 mH, K = 0.1286 V·s/rad, friction of Table 2,
//! J = 6.032e-3 kg·m²); the no-load runs and the R_a table are 000's printed Tables 1 and 2; the
//! potentiometer follows 000 eq. A-1; the vehicle coast-down is ELBA's estimated road load
//! (`presets/elba.toml`: m_e ≈ 230 kg, C_d·A = 0.30 m², C_rr = 0.002). Each record is the
//! closed-form (or finely integrated) response, sampled, plus noise, then rounded to the
//! logger's resolution.

use std::fmt::Write as _;
use std::path::PathBuf;

const R: f64 = 0.46;
const L: f64 = 3.1e-3;
const K: f64 = 0.1286;
const DM: f64 = 8.362e-4;
const TC: f64 = 0.1086;
const DM_REV: f64 = 7.397e-4;
const TC_REV: f64 = 0.1350;
const J: f64 = 6.032e-3;

/// xorshift64* and Box–Muller, seeded: the same files on every run.
struct Noise(u64);

impl Noise {
    fn gauss(&mut self) -> f64 {
        let mut u = || {
            self.0 ^= self.0 >> 12;
            self.0 ^= self.0 << 25;
            self.0 ^= self.0 >> 27;
            ((self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 + 0.5) / (1u64 << 53) as f64
        };
        let (a, b) = (u(), u());
        (-2.0 * a.ln()).sqrt() * (2.0 * std::f64::consts::PI * b).cos()
    }
}

/// A column: values, noise σ (absolute), quantum.
struct Col {
    values: Vec<f64>,
    sigma: f64,
    quantum: f64,
}

fn write(dir: &std::path::Path, name: &str, comment: &str, header: &str, cols: &[Col], noise: &mut Noise) {
    let mut s = String::new();
    for l in comment.lines() {
        let _ = writeln!(s, "# {l}");
    }
    let _ = writeln!(s, "{header}");
    for k in 0..cols[0].values.len() {
        let row: Vec<String> = cols
            .iter()
            .map(|c| {
                let v = c.values[k] + c.sigma * noise.gauss();
                let q = (v / c.quantum).round() * c.quantum;
                let digits = (-c.quantum.log10()).ceil().max(0.0) as usize;
                format!("{q:.digits$}")
            })
            .collect();
        let _ = writeln!(s, "{}", row.join(","));
    }
    std::fs::write(dir.join(name), s).expect("write the example file");
}

fn main() {
    let dir = PathBuf::from(std::env::args().nth(1).unwrap_or_else(|| "examples/fit".into()));
    std::fs::create_dir_all(&dir).expect("create the output folder");
    let mut n = Noise(0x5eed_2026);
    let exact = |v: Vec<f64>, q: f64| Col { values: v, sigma: 0.0, quantum: q };

    // Locked rotor: trapezoidal voltage, exact R-L current on each linear piece.
    let corners = [
        (0.0, 0.0),
        (0.02, 0.0),
        (0.04, 3.0),
        (0.24, 3.0),
        (0.26, 6.0),
        (0.46, 6.0),
        (0.49, 1.5),
        (0.69, 1.5),
    ];
    let (mut t, mut v, mut i) = (Vec::new(), Vec::new(), Vec::new());
    let mut i_start = 0.0;
    for w in corners.windows(2) {
        let ((ta, va), (tb, vb)) = (w[0], w[1]);
        let s = (vb - va) / (tb - ta);
        let ip = |x: f64| (va + s * (x - ta) - s * L / R) / R;
        for k in 0..((tb - ta) / 1e-3_f64).round() as usize {
            let x = ta + k as f64 * 1e-3;
            t.push(x);
            v.push(va + s * (x - ta));
            i.push(ip(x) + (i_start - ip(ta)) * (-(x - ta) * R / L).exp());
        }
        i_start = ip(tb) + (i_start - ip(ta)) * (-(tb - ta) * R / L).exp();
    }
    write(
        &dir,
        "locked_rotor.csv",
        "002 §4.1.2: rotor locked, trapezoidal armature voltage, 1 kHz. 002's motor: R = 0.46 Ω, L = 3.1 mH.\nCurrent noise σ = 0.13 A (1 % of 13 A), 10 mA resolution; voltage 5 mV resolution.",
        "time_s,armature_voltage_v,armature_current_a",
        &[exact(t, 1e-3), exact(v, 0.005), Col { values: i, sigma: 0.13, quantum: 0.01 }],
        &mut n,
    );

    // Back-EMF at zero current: V = K·ω.
    let w: Vec<f64> = (1..=25).map(|k| 12.0 * k as f64).collect();
    let v: Vec<f64> = w.iter().map(|w| K * w).collect();
    write(
        &dir,
        "back_emf.csv",
        "002 §4.1.3: open-circuit armature voltage at 25 speeds; K_emf = 0.1286 V·s/rad.\nVoltage noise σ = 0.39 V (1 % of 38.6 V), 10 mV resolution.",
        "speed_radps,armature_voltage_v",
        &[exact(w, 0.01), Col { values: v, sigma: 0.386, quantum: 0.01 }],
        &mut n,
    );

    // Steady states, both directions.
    let mut w: Vec<f64> = (1..=40).map(|k| 9.0 * k as f64).collect();
    w.extend((1..=40).map(|k| -9.0 * k as f64));
    let i: Vec<f64> = w
        .iter()
        .map(|w| if *w > 0.0 { (TC + DM * w) / K } else { -(TC_REV + DM_REV * w.abs()) / K })
        .collect();
    write(
        &dir,
        "steady_state.csv",
        "002 §4.1.4, Table 2: steady speed and current at 80 constant voltages (40 a direction, 9 rad/s apart); K·I = T_c + d_m·ω per direction.\nCurrent noise σ = 0.03 A, 1 mA resolution.",
        "speed_radps,armature_current_a",
        &[exact(w, 0.01), Col { values: i, sigma: 0.03, quantum: 0.001 }],
        &mut n,
    );

    // Current step of 1.35 A (002 §4.1.5): ω = ω∞·(1 − e^{−t·d_m/J}).
    let winf = (K * 1.35 - TC) / DM;
    let t: Vec<f64> = (0..400).map(|k| k as f64 * 0.01).collect();
    let w: Vec<f64> = t.iter().map(|t| winf * (1.0 - (-t * DM / J).exp())).collect();
    write(
        &dir,
        "current_step.csv",
        "002 §4.1.5, eq. 26: a 1.35 A current step from rest; J = 6.032e-3 kg·m².\nSpeed noise σ = 0.3 rad/s, 0.01 rad/s resolution; current 5 mA noise.",
        "time_s,armature_current_a,speed_radps",
        &[
            exact(t.clone(), 0.01),
            Col { values: vec![1.35; t.len()], sigma: 0.005, quantum: 0.001 },
            Col { values: w, sigma: 0.3, quantum: 0.01 },
        ],
        &mut n,
    );

    // A 5 V step from rest (002 §4.1.4–4.1.5, Figure 21), 002 eq. 9–10 and 14 integrated by RK4
    // at 10 µs with the rotor held until K·i exceeds T_c; sampled every 5 ms.
    let u = 5.0;
    let f = |i: f64, w: f64| {
        let t_net = K * i - TC - DM * w;
        ((u - R * i - K * w) / L, if w <= 0.0 && t_net <= 0.0 { 0.0 } else { t_net / J })
    };
    let (mut i, mut w, h) = (0.0_f64, 0.0_f64, 1e-5);
    let (mut ts, mut us, mut ws) = (Vec::new(), Vec::new(), Vec::new());
    for k in 0..=120_000_usize {
        if k % 500 == 0 {
            ts.push(k as f64 * h);
            us.push(u);
            ws.push(w);
        }
        let (a1, b1) = f(i, w);
        let (a2, b2) = f(i + 0.5 * h * a1, w + 0.5 * h * b1);
        let (a3, b3) = f(i + 0.5 * h * a2, w + 0.5 * h * b2);
        let (a4, b4) = f(i + h * a3, w + h * b3);
        i += h / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4);
        w = (w + h / 6.0 * (b1 + 2.0 * b2 + 2.0 * b3 + b4)).max(0.0);
    }
    write(
        &dir,
        "voltage_step.csv",
        "002 §4.1.5, eq. 18 and 25: a 5 V step from rest, speed sampled every 5 ms.\nSpeed noise σ = 0.35 rad/s (1 % of 35 rad/s), 0.01 rad/s resolution.",
        "time_s,armature_voltage_v,speed_radps",
        &[exact(ts, 0.001), exact(us, 0.005), Col { values: ws, sigma: 0.35, quantum: 0.01 }],
        &mut n,
    );

    // Unpowered coast-down from 300 rad/s (000 eq. 3 with the Coulomb term).
    let t: Vec<f64> = (0..800).map(|k| k as f64 * 0.01).collect();
    let w: Vec<f64> = t.iter().map(|t| (300.0 + TC / DM) * (-t * DM / J).exp() - TC / DM).collect();
    write(
        &dir,
        "motor_coast_down.csv",
        "000 §III.A.1, eq. 3 (with T_c): 002's motor coasting from 300 rad/s.\nSpeed noise σ = 3 rad/s (1 %), 0.1 rad/s resolution.",
        "time_s,speed_radps",
        &[exact(t, 0.01), Col { values: w, sigma: 3.0, quantum: 0.1 }],
        &mut n,
    );

    // Vehicle coast-down, ELBA estimates: m_e = 230 kg, f0 = C_rr·m·g, f2 = ½ρC_dA.
    let (m, f0, f1, f2) = (230.0_f64, 0.002 * 178.0 * 9.81, 0.0_f64, 0.5 * 1.2 * 0.30 * 1.0);
    // f1 = 0 in ELBA's preset; a small tyre term makes the example exercise all three.
    let f1 = f1 + 0.5;
    let (mut ts, mut vs) = (Vec::new(), Vec::new());
    let mut vel = 8.5_f64;
    let h = 1e-3;
    for k in 0..=400_000 {
        if k % 100 == 0 {
            ts.push(k as f64 * h);
            vs.push(vel);
        }
        if vel < 0.5 {
            break;
        }
        let a = |v: f64| -(f0 + f1 * v + f2 * v * v) / m;
        let (k1, k2) = (a(vel), a(vel + 0.5 * h * a(vel)));
        let k3 = a(vel + 0.5 * h * k2);
        let k4 = a(vel + h * k3);
        vel += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    }
    write(
        &dir,
        "vehicle_coast_down.csv",
        &format!(
            "Vehicle coast-down, ELBA's estimated road load (presets/elba.toml): m_e = 230 kg,\nf0 = {f0:.4} N, f1 = {f1} N/(m/s), f2 = {f2:.4} N/(m/s)². 10 Hz, speed noise σ = 0.02 m/s, 0.01 m/s resolution."
        ),
        "time_s,speed_mps",
        &[exact(ts, 0.1), Col { values: vs, sigma: 0.02, quantum: 0.01 }],
        &mut n,
    );

    // Potentiometer (000 eq. A-1).
    let x: Vec<f64> = (0..=20).map(|k| 0.2 * k as f64).collect();
    let y: Vec<f64> = x.iter().map(|x| 4.324469 * x * x + 25.015076 * x - 2.218747).collect();
    write(
        &dir,
        "potentiometer.csv",
        "000 eq. A-1: throttle % = 4.324469·X² + 25.015076·X − 2.218747, X the potentiometer voltage.\nThrottle noise σ = 0.2 %, 0.01 % resolution; voltage read to 1 mV.",
        "potentiometer_v,throttle_pct",
        &[exact(x, 0.001), Col { values: y, sigma: 0.2, quantum: 0.01 }],
        &mut n,
    );
    println!("wrote {}", dir.display());
}
