//! `tractive::perf` against the steady-state equations, computed here from the presets' own
//! numbers (the TOML text, not the validated vehicle): top speed and gradeability of `golf-cart`
//! (003's series motor in closed form) and `muev` (000's road load against its Shepherd battery's
//! maximum power, eq. 19–20), acceleration monotone in mass, requirement pass/fail, and the
//! requirements table moving no simulated figure.

use tractive::cycle::DriveCycle;
use tractive::perf::{self, PerfOptions};
use tractive::sim::{Limits, QuasiStatic, RunOptions, run_quasi_static};
use tractive::units::kmh_to_mps;
use tractive::vehicle::Vehicle;

fn preset(name: &str) -> toml::Table {
    tractive::presets::vehicle(name).unwrap().toml.parse().unwrap()
}

fn num(t: &toml::Table, path: &str) -> f64 {
    let mut v: &toml::Value = &t[path.split('.').next().unwrap()];
    for k in path.split('.').skip(1) {
        v = &v[k];
    }
    v.as_float().or_else(|| v.as_integer().map(|i| i as f64)).unwrap_or_else(|| panic!("{path}"))
}

fn vehicle_from(t: &toml::Table) -> Vehicle {
    Vehicle::from_toml_str(&toml::to_string(t).unwrap(), "test", None).unwrap()
}

fn options_with_grades(kmh: &[f64]) -> PerfOptions {
    PerfOptions { grade_speeds_mps: kmh.iter().map(|&v| kmh_to_mps(v)).collect(), ..PerfOptions::default() }
}

/// Steepest grade (tan θ) for a wheel force F against `W·(sin θ + c·cos θ) + F_D`, exact:
/// `θ = asin((F − F_D)/(W·√(1 + c²))) − atan c`.
fn grade_closed_form(f: f64, f_aero: f64, weight: f64, c_rr: f64) -> f64 {
    (((f - f_aero) / (weight * (1.0 + c_rr * c_rr).sqrt())).asin() - c_rr.atan()).tan()
}

/// 003's golf cart: the series motor's steady state `i = V/(R_A + R_S + L_af·ω)`, at most the
/// controller's current, `T = L_af·i²` (003 eq. 9, Table 4), V the pack's open-circuit voltage at
/// full charge (6 × 6.366 V, the preset's OCV table); and at most the current whose electrical
/// power `(R + L_af·ω)·i²` the Rint pack delivers through the converter: `η_c·(V − I_b·R_b)·I_b` at
/// its 200 A limit (003 eq. 7).
struct GolfCart {
    mass: f64,
    r: f64,
    n: f64,
    eta: f64,
    c_rr: f64,
    half_rho_cda: f64,
    r_total: f64,
    l_af: f64,
    i_max: f64,
    v_supply: f64,
    w_max: f64,
    p_electrical_max: f64,
}

impl GolfCart {
    fn new() -> Self {
        let t = preset("golf-cart");
        let ocv = t["battery"]["cell"]["ocv"]["voltage_v"].as_array().unwrap();
        Self {
            mass: num(&t, "body.curb_mass_kg") + num(&t, "requirements.payload_kg"),
            r: num(&t, "body.wheel_radius_m"),
            n: num(&t, "driveline.gear_ratio"),
            eta: num(&t, "driveline.efficiency_motoring"),
            c_rr: num(&t, "road_load.rolling.coefficient"),
            half_rho_cda: 0.5
                * num(&t, "environment.air_density_kg_m3")
                * num(&t, "road_load.drag_coefficient")
                * num(&t, "road_load.frontal_area_m2"),
            r_total: num(&t, "motor.armature_resistance_ohm") + num(&t, "motor.field_resistance_ohm"),
            l_af: num(&t, "motor.mutual_inductance_h"),
            i_max: num(&t, "motor_controller.max_armature_current_a"),
            v_supply: num(&t, "battery.cells_in_series") * ocv.last().unwrap().as_float().unwrap(),
            w_max: num(&t, "motor_controller.max_speed_rpm") * std::f64::consts::PI / 30.0,
            p_electrical_max: {
                let s = num(&t, "battery.cells_in_series");
                let i_b = num(&t, "battery.max_discharge_current_a");
                let v_oc = s * ocv.last().unwrap().as_float().unwrap();
                num(&t, "converter.efficiency")
                    * (v_oc - i_b * s * num(&t, "battery.cell.resistance_ohm"))
                    * i_b
            },
        }
    }
    /// The wheel force at `v`, and whether the battery (not the motor) bounds it.
    fn force_and_bound(&self, v: f64) -> (f64, bool) {
        let w = self.n * v / self.r;
        let z = self.r_total + self.l_af * w;
        let i_motor = (self.v_supply / z).min(self.i_max);
        let i_battery = (self.p_electrical_max / z).sqrt();
        let i = i_motor.min(i_battery);
        (self.l_af * i * i * self.n * self.eta / self.r, i_battery < i_motor)
    }
    fn wheel_force(&self, v: f64) -> f64 {
        self.force_and_bound(v).0
    }
}

#[test]
fn golf_cart_top_speed_is_the_governed_speed_and_the_motor_could_go_faster() {
    let gc = GolfCart::new();
    let p = perf::evaluate(&Vehicle::load("golf-cart").unwrap(), &PerfOptions::default()).unwrap();
    // 003 §3: 3300 rpm through 12.5:1 on 0.215 m = 21.398 km/h.
    let v_governed = gc.w_max * gc.r / gc.n;
    assert!((p.top_speed.speed_mps - v_governed).abs() < 1e-12 * v_governed, "{:?}", p.top_speed);
    assert!((p.top_speed.speed_mps * 3.6 - 21.398).abs() < 1e-3);
    assert_eq!(p.top_speed.limits, Limits::MOTOR_SPEED);
    // The series motor alone still has force to spare there (the preset's note: 30 km/h at full duty).
    let g = 9.80665;
    let load = gc.c_rr * gc.mass * g + gc.half_rho_cda * v_governed * v_governed;
    assert!(gc.wheel_force(v_governed) > 1.5 * load, "{} vs {load}", gc.wheel_force(v_governed));
}

#[test]
fn golf_cart_gradeability_is_the_series_motor_closed_form() {
    let gc = GolfCart::new();
    let veh = Vehicle::load("golf-cart").unwrap();
    let g = veh.environment.gravity_mps2;
    let weight = gc.mass * g;
    // Speeds on the envelope's 64-point grid (k/63 of the top speed: the table is exact there,
    // to the tabulation's bisection), and two between its points (linear interpolation of a
    // 1/(R + L·ω)² curve: a few 1e-4 relative at most).
    let v_top = gc.w_max * gc.r / gc.n;
    let grid: Vec<(f64, f64)> = [7.0, 21.0, 40.0, 55.0].iter().map(|k| (k / 63.0 * v_top, 1e-7)).collect();
    let between = [(kmh_to_mps(10.0), 2e-3), (kmh_to_mps(20.0), 2e-3)];
    let speeds: Vec<(f64, f64)> = grid.into_iter().chain(between).collect();
    let kmh: Vec<f64> = speeds.iter().map(|(v, _)| v * 3.6).collect();
    let p = perf::evaluate(&veh, &options_with_grades(&kmh)).unwrap();
    for (v, tol) in speeds {
        let got = p.gradeability.iter().find(|x| (x.speed_mps - v).abs() < 1e-9).unwrap();
        let (f, battery_bound) = gc.force_and_bound(v);
        let want = grade_closed_form(f, gc.half_rho_cda * v * v, weight, gc.c_rr);
        let got_grade = got.grade_pct().unwrap() / 100.0;
        assert!((got_grade - want).abs() <= tol * want, "at {:.3} km/h: {got_grade} vs {want}", v * 3.6);
        let bound = if battery_bound { Limits::BATTERY } else { Limits::MOTOR_TORQUE };
        assert_eq!(got.limits, bound, "at {:.3} km/h", v * 3.6);
    }
    // Start-off (v = 0, no static friction in 003): the controller's 200 A stall torque against
    // m·g·sin θ alone.
    let p0 = perf::evaluate(&veh, &options_with_grades(&[0.0])).unwrap();
    let f0 = gc.l_af * gc.i_max * gc.i_max * gc.n * gc.eta / gc.r;
    let want = (f0 / weight).asin().tan();
    let got = p0.gradeability[0].grade_pct().unwrap() / 100.0;
    assert!((got - want).abs() < 1e-9 * want, "{got} vs {want}");
}

/// 000's MUEV at the requirements' load case: road load `C_rr·m·g + ½·ρ·C_d·A·v²` (000 eq. 17–18,
/// with θ: eq. 14) and the Shepherd pack's most power at full charge, `(E0 − K·I)·I` at the 300 A
/// limit (000 eq. 19–20 at it = 0: 3 × 12 V, K = 3 × 0.01333 Ω).
struct Muev {
    mass: f64,
    c_rr: f64,
    half_rho_cda: f64,
    p_batt_max: f64,
}

impl Muev {
    fn new() -> Self {
        let t = preset("muev");
        let s = num(&t, "battery.cells_in_series");
        let i = num(&t, "battery.max_discharge_current_a");
        let e0 = s * num(&t, "battery.cell.e0_v");
        let k = s * num(&t, "battery.cell.polarization_ohm");
        Self {
            mass: num(&t, "body.curb_mass_kg") + num(&t, "requirements.payload_kg"),
            c_rr: num(&t, "road_load.rolling.coefficient"),
            half_rho_cda: 0.5
                * num(&t, "environment.air_density_kg_m3")
                * num(&t, "road_load.drag_coefficient")
                * num(&t, "road_load.frontal_area_m2"),
            p_batt_max: (e0 - k * i) * i,
        }
    }
}

/// One steady step at `v` on grade `theta` from the load-case vehicle: the wheel force and the
/// battery power it takes, and whether a limit bound.
fn steady_step(veh: &Vehicle, v: f64, theta: f64) -> tractive::sim::StepRecord {
    let mut sim = QuasiStatic::new(veh.clone(), None).unwrap();
    sim.reset_motion(0.0, v);
    sim.step(v, theta, 1.0)
}

#[test]
fn muev_top_speed_is_where_the_road_load_takes_the_batterys_most_power() {
    let m = Muev::new();
    let veh = perf::load_case(&Vehicle::load("muev").unwrap()).unwrap();
    assert!((veh.body.mass_kg - m.mass).abs() < 1e-12, "two passengers aboard (000 §I)");
    let p = perf::evaluate(&Vehicle::load("muev").unwrap(), &PerfOptions::default()).unwrap();
    let v = p.top_speed.speed_mps;
    assert_eq!(p.top_speed.limits, Limits::BATTERY);
    let rec = steady_step(&veh, v, 0.0);
    let g = veh.environment.gravity_mps2;
    let load = m.c_rr * m.mass * g + m.half_rho_cda * v * v;
    assert!((rec.force_wheel_n - load).abs() < 1e-9 * load, "{} vs {load}", rec.force_wheel_n);
    assert!((rec.power_battery_w - m.p_batt_max).abs() < 1e-6 * m.p_batt_max, "{} W", rec.power_battery_w);
    assert!((rec.speed_mps - v).abs() < 1e-12, "held");
    // 0.1 % faster is out of reach, the battery the limit.
    let faster = steady_step(&veh, v * 1.001, 0.0);
    assert!(faster.speed_mps < v * 1.001 - 1e-6 && faster.limits.contains(Limits::BATTERY));
}

#[test]
fn muev_gradeability_is_where_the_grade_load_takes_the_batterys_most_power() {
    let m = Muev::new();
    let vehicle = Vehicle::load("muev").unwrap();
    let veh = perf::load_case(&vehicle).unwrap();
    let g = veh.environment.gravity_mps2;
    let p = perf::evaluate(&vehicle, &options_with_grades(&[10.0, 20.0, 40.0])).unwrap();
    for kmh in [10.0, 20.0, 40.0] {
        let v = kmh_to_mps(kmh);
        let fig = p.gradeability.iter().find(|x| (x.speed_mps - v).abs() < 1e-9).unwrap();
        let theta = fig.grade_rad.unwrap();
        assert_eq!(fig.limits, Limits::BATTERY, "{kmh} km/h");
        let rec = steady_step(&veh, v, theta);
        // 000 eq. 14 at a_x = 0, exact in θ.
        let load = m.mass * g * (theta.sin() + m.c_rr * theta.cos()) + m.half_rho_cda * v * v;
        assert!(
            (rec.force_wheel_n - load).abs() < 1e-9 * load,
            "{kmh} km/h: {} vs {load}",
            rec.force_wheel_n
        );
        assert!(
            (rec.power_battery_w - m.p_batt_max).abs() < 1e-6 * m.p_batt_max,
            "{kmh} km/h: {} W",
            rec.power_battery_w
        );
        let steeper = steady_step(&veh, v, theta * 1.01);
        assert!(steeper.speed_mps < v - 1e-6, "{kmh} km/h: a 1 % steeper grade is not held");
    }
}

fn without_requirements(name: &str, payload_kg: f64) -> Vehicle {
    let mut t = preset(name);
    t.remove("requirements");
    t["body"].as_table_mut().unwrap().insert("payload_mass_kg".into(), toml::Value::Float(payload_kg));
    vehicle_from(&t)
}

#[test]
fn acceleration_time_grows_with_mass() {
    let opts = PerfOptions { accel_pairs_mps: vec![(0.0, kmh_to_mps(50.0))], ..PerfOptions::default() };
    let times: Vec<f64> = [0.0, 75.0, 150.0, 300.0]
        .iter()
        .map(|&p| {
            perf::evaluate(&without_requirements("muev", p), &opts).unwrap().acceleration[0].time_s.unwrap()
        })
        .collect();
    assert!(times.windows(2).all(|w| w[1] > w[0] * 1.02), "{times:?}");
    // 000 eq. 16's lower bound: at most the standstill force all the way, t ≥ m_e·v/F_max(0).
    let veh = without_requirements("muev", 150.0);
    let f0 = perf::max_wheel_force(&veh, &veh.battery.initial_state(None).unwrap(), 0.0, 0.0, 0.0).force_n;
    assert!(times[2] > veh.body.equivalent_mass_kg * kmh_to_mps(50.0) / f0);
}

#[test]
fn requirements_pass_and_fail_with_signed_margins() {
    let p = perf::evaluate(&Vehicle::load("golf-cart").unwrap(), &PerfOptions::default()).unwrap();
    assert!(p.all_pass() && p.checks.len() == 1 && p.checks[0].margin.unwrap() >= 0.0);
    // 000's MUEV as built misses both 55 mph and 50 miles (one 44 Ah string, 36 V).
    let p = perf::evaluate(&Vehicle::load("muev").unwrap(), &PerfOptions::default()).unwrap();
    let names: Vec<(&str, bool)> = p.checks.iter().map(|c| (c.name.as_str(), c.pass)).collect();
    assert_eq!(names, [("top speed", false), ("range on udds to SOC 0.2", false)]);
    assert!(p.checks.iter().all(|c| c.margin.unwrap() < 0.0 && c.violation() > 0.0));
    // A constructed table on the golf cart: each requirement just above and just below what it does.
    let base = perf::evaluate(
        &Vehicle::load("golf-cart").unwrap(),
        &PerfOptions { accel_pairs_mps: vec![(0.0, kmh_to_mps(15.0))], ..options_with_grades(&[10.0]) },
    )
    .unwrap();
    let t15 = base.acceleration[0].time_s.unwrap();
    let g10 = base.gradeability[0].grade_pct().unwrap();
    for (delta, pass) in [(0.05, true), (-0.05, false)] {
        let mut t = preset("golf-cart");
        let req = t["requirements"].as_table_mut().unwrap();
        let entry = |pairs: &[(&str, f64)]| {
            let mut e = toml::Table::new();
            for (k, v) in pairs {
                e.insert((*k).into(), toml::Value::Float(*v));
            }
            toml::Value::Array(vec![toml::Value::Table(e)])
        };
        req.insert(
            "acceleration".into(),
            entry(&[("from_kmh", 0.0), ("to_kmh", 15.0), ("time_s_max", t15 + delta)]),
        );
        req.insert("gradeability".into(), entry(&[("speed_kmh", 10.0), ("grade_pct_min", g10 - delta)]));
        let p = perf::evaluate(&vehicle_from(&t), &PerfOptions::default()).unwrap();
        let c: Vec<_> = p.checks.iter().filter(|c| c.name != "top speed").collect();
        assert_eq!(c.len(), 2);
        for check in c {
            assert_eq!(check.pass, pass, "{check:?}");
            assert!((check.margin.unwrap() - delta).abs() < 1e-9, "{check:?}");
        }
    }
}

#[test]
fn a_range_requirement_is_the_range_estimate_to_its_cutoff() {
    let mut t = preset("muev");
    t["requirements"].as_table_mut().unwrap().insert("range_soc_cutoff".into(), toml::Value::Float(0.5));
    let p = perf::evaluate(&vehicle_from(&t), &PerfOptions::default()).unwrap();
    let r = p.range.unwrap();
    assert_eq!((r.cycle.as_str(), r.soc_cutoff), ("udds", 0.5));
    // Half the 0.2 floor's SOC window: the distance to SOC 0.5 is 5/8 of that to 0.2, within a
    // lap's non-linearity (Shepherd's voltage falls with charge drawn).
    let p02 = perf::evaluate(&Vehicle::load("muev").unwrap(), &PerfOptions::default()).unwrap();
    let ratio = r.range_m.unwrap() / p02.range.unwrap().range_m.unwrap();
    assert!((ratio - 0.625).abs() < 0.05, "{ratio}");
}

#[test]
fn requirements_move_no_simulated_figure() {
    for name in ["muev", "golf-cart"] {
        let mut t = preset(name);
        assert!(t.remove("requirements").is_some());
        let without = vehicle_from(&t);
        let with = Vehicle::load(name).unwrap();
        let cycle = DriveCycle::builtin("udds").unwrap();
        let opts = RunOptions { range: true, ..RunOptions::default() };
        let a = serde_json::to_string(&run_quasi_static(&with, &cycle, &opts).unwrap().summary).unwrap();
        let b = serde_json::to_string(&run_quasi_static(&without, &cycle, &opts).unwrap().summary).unwrap();
        assert_eq!(a, b, "{name}");
    }
}

/// A constructed design problem with an analytic optimum: the i3 with a constant-efficiency
/// motor far from its power limit, so at 10 km/h the wheel force is `T·N·η/r` and the
/// requirement "30 % at 10 km/h" is `T·N ≥ K`, `K = r·F/η` with `F = m·g·(sin θ + C_rr(v)·cos θ)
/// + ½·ρ·C_d·A·v²`. Minimising `N + c·T` on that hyperbola gives `N* = √(c·K)`, `T* = √(K/c)`.
fn constructed() -> (Vehicle, f64) {
    let mut t = preset("bmw-i3");
    let mut motor = toml::Table::new();
    motor.insert("model".into(), "constant_efficiency".into());
    motor.insert("max_torque_nm".into(), toml::Value::Float(270.0));
    motor.insert("max_power_w".into(), toml::Value::Float(1.5e6));
    motor.insert("max_speed_rpm".into(), toml::Value::Float(11600.0));
    motor.insert("rotor_inertia_kgm2".into(), toml::Value::Float(0.04));
    motor.insert("efficiency".into(), toml::Value::Float(0.9));
    t.insert("motor".into(), toml::Value::Table(motor));
    let mut g = toml::Table::new();
    g.insert("speed_kmh".into(), toml::Value::Float(10.0));
    g.insert("grade_pct_min".into(), toml::Value::Float(30.0));
    let mut req = toml::Table::new();
    req.insert("gradeability".into(), toml::Value::Array(vec![toml::Value::Table(g)]));
    t.insert("requirements".into(), toml::Value::Table(req));
    let veh = vehicle_from(&t);
    let (grav, rho) = (veh.environment.gravity_mps2, veh.environment.air_density_kg_m3);
    let v = kmh_to_mps(10.0);
    let theta = 0.3_f64.atan();
    let mass = num(&t, "body.curb_mass_kg") + num(&t, "body.payload_mass_kg");
    let c_rr = num(&t, "road_load.rolling.a") + num(&t, "road_load.rolling.b_s_per_m") * v;
    let f = mass * grav * (theta.sin() + c_rr * theta.cos())
        + 0.5 * rho * num(&t, "road_load.drag_coefficient") * num(&t, "road_load.frontal_area_m2") * v * v;
    let k = num(&t, "body.wheel_radius_m") * f / num(&t, "driveline.efficiency_motoring");
    (veh, k)
}

#[test]
fn optimize_finds_the_analytic_optimum_of_a_constructed_case() {
    use tractive::optimize::{Method, Objective, Problem, optimize};
    let (veh, k) = constructed();
    let c = 0.01;
    let (n_star, t_star) = ((c * k).sqrt(), (k / c).sqrt());
    let cost_star = n_star + c * t_star;
    let problem = Problem::new(
        veh.clone(),
        &[("driveline.gear_ratio".into(), 1.0, 12.0), ("motor.max_torque_nm".into(), 100.0, 800.0)],
        Objective::Cost {
            per_key: vec![("driveline.gear_ratio".into(), 1.0), ("motor.max_torque_nm".into(), c)],
            per_wh_per_km: 0.0,
        },
        None,
    )
    .unwrap();
    let out = optimize(&problem, Method::ParticleSwarm { particles: 16, iterations: 60, seed: 7 }).unwrap();
    let (n, t) = (out.best.values[0], out.best.values[1]);
    assert!(out.best.feasible, "{out:?}");
    // On the constraint (T·N ≥ K, within the penalty's pull) and at the optimum's cost to 0.5 %.
    assert!(t * n >= k * (1.0 - 1e-9), "T·N = {} < K = {k}", t * n);
    assert!(
        out.best.objective <= cost_star * 1.005,
        "{} vs {cost_star} (N = {n}, T = {t})",
        out.best.objective
    );
    assert!(
        (n - n_star).abs() < 0.05 * n_star && (t - t_star).abs() < 0.05 * t_star,
        "N {n} vs {n_star}, T {t} vs {t_star}"
    );

    // Nelder–Mead on the one-key version: the least gear ratio meeting the grade, N = K/270.
    let problem = Problem::new(
        veh,
        &[("driveline.gear_ratio".into(), 1.0, 12.0)],
        Objective::Cost { per_key: vec![("driveline.gear_ratio".into(), 1.0)], per_wh_per_km: 0.0 },
        None,
    )
    .unwrap();
    let out = optimize(&problem, Method::NelderMead { iterations: 200 }).unwrap();
    let n = out.best.values[0];
    assert!(out.best.feasible && (n - k / 270.0).abs() < 1e-3 * k / 270.0, "N {n} vs {}", k / 270.0);
}

#[test]
fn optimize_refuses_bad_problems_by_key() {
    use tractive::optimize::{Objective, Problem};
    let (veh, _) = constructed();
    let field = |vary: &[(String, f64, f64)], obj: Objective| {
        Problem::new(veh.clone(), vary, obj, None).unwrap_err().field().to_owned()
    };
    assert_eq!(field(&[("driveline.gear".into(), 1.0, 2.0)], Objective::WhPerKm), "driveline.gear");
    assert_eq!(
        field(&[("driveline.gear_ratio".into(), 3.0, 2.0)], Objective::WhPerKm),
        "driveline.gear_ratio"
    );
    // Wh/km needs a cycle; a cost key must be varied.
    assert_eq!(field(&[("driveline.gear_ratio".into(), 1.0, 2.0)], Objective::WhPerKm), "--cycle");
    let obj = Objective::Cost { per_key: vec![("motor.max_torque_nm".into(), 1.0)], per_wh_per_km: 0.0 };
    assert_eq!(field(&[("driveline.gear_ratio".into(), 1.0, 2.0)], obj), "motor.max_torque_nm");
}
