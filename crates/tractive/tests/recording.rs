//! The recording rule (`docs/timeseries.md`): a row at `t_k` describes the interval
//! `(t_{k−1}, t_k]`; its power columns are the interval's means in both modes, so `Σ P·Δt` over
//! the rows equals the energy ledger — in the dynamic mode too, whatever the recording interval.

use tractive::cycle::DriveCycle;
use tractive::sim::{Dynamic, DynamicOptions, EnergyLedger, QuasiStatic, TimeSeries};
use tractive::vehicle::Vehicle;

/// The first `seconds` of UDDS.
fn udds_start(seconds: usize) -> DriveCycle {
    let udds = DriveCycle::builtin("udds").unwrap();
    let n = seconds + 1;
    DriveCycle::new("udds-start", udds.time_s()[..n].to_vec(), udds.speed_mps()[..n].to_vec(), vec![0.0; n])
        .unwrap()
}

/// `Σ column·Δt` over the rows after the first, J.
fn integral(ts: &TimeSeries, column: &str) -> f64 {
    let t = ts.column("time_s").unwrap();
    let p = ts.column(column).unwrap();
    (1..t.len()).map(|k| p[k] * (t[k] - t[k - 1])).sum()
}

/// Each power column and the ledger energy it integrates to, J.
fn expected(l: &EnergyLedger) -> Vec<(&'static str, f64)> {
    let battery = l.battery_discharge_j - l.battery_regen_j;
    let dc = battery - l.auxiliary_j;
    let electrical = dc - l.converter_loss_j;
    let wheel = l.wheel_positive_j - l.wheel_braking_j;
    vec![
        ("power_battery_w", battery),
        ("power_auxiliary_w", l.auxiliary_j),
        ("power_dc_bus_w", dc),
        ("power_motor_electrical_w", electrical),
        ("power_motor_shaft_w", wheel + l.friction_brake_j + l.driveline_loss_j),
        ("power_wheel_w", wheel),
        ("power_friction_brake_w", l.friction_brake_j),
    ]
}

fn check(what: &str, ts: &TimeSeries, ledger: &EnergyLedger) {
    let scale = ledger.battery_discharge_j.max(ledger.battery_regen_j);
    for (column, energy_j) in expected(ledger) {
        let sum = integral(ts, column);
        let err = (sum - energy_j).abs() / scale;
        eprintln!(
            "{what}: Σ {column}·Δt = {sum:.6} J, ledger {energy_j:.6} J ({err:.1e} of the battery energy)"
        );
        assert!(err < 1e-9, "{what}: {column}: Σ P·Δt = {sum} J vs ledger {energy_j} J ({err:.2e})");
    }
}

#[test]
fn power_columns_integrate_to_the_ledger_in_both_modes_at_any_sampling() {
    let cycle = udds_start(120);
    for name in ["bmw-i3", "muev"] {
        let v = Vehicle::load(name).unwrap();

        let mut qs = QuasiStatic::new(v.clone(), None).unwrap();
        let mut ts = TimeSeries::with_capacity(cycle.len());
        qs.run(&cycle, &mut ts);
        check(&format!("{name} quasi-static"), &ts, &qs.state().ledger);

        for sample_s in [1.0, 0.37] {
            let mut sim = Dynamic::new(v.clone(), v.dynamic_parts().unwrap(), None).unwrap();
            let dt = sim.recommended_dt_s().min(1e-3);
            let mut ts = TimeSeries::dynamic(200);
            sim.run(&cycle, &DynamicOptions::new(dt, sample_s).unwrap(), &mut ts).unwrap();
            check(&format!("{name} dynamic, dt {dt:.1e} s, sample {sample_s} s"), &ts, &sim.ledger());
        }
    }
}

#[test]
fn dynamic_rows_hold_the_end_state_and_the_step_record_means_its_own_step() {
    let v = Vehicle::load("muev").unwrap();
    let mut sim = Dynamic::new(v.clone(), v.dynamic_parts().unwrap(), None).unwrap();
    let dt = sim.recommended_dt_s();
    let mut before = sim.ledger();
    for k in 0..2000 {
        let v_ref = 0.004 * k as f64;
        let r = *sim.step(v_ref, v_ref, v_ref + 0.004, 0.0, dt).unwrap();
        let after = sim.ledger();
        // States at the end of the step.
        assert_eq!(r.speed_mps, sim.speed_mps());
        assert_eq!(r.soc, sim.soc());
        assert_eq!(r.time_s, sim.time_s());
        // Powers: the step's mean, from the ledger's integrated channels.
        let battery = (after.battery_discharge_j - after.battery_regen_j)
            - (before.battery_discharge_j - before.battery_regen_j);
        let scale = r.power_battery_w.abs().max(1.0);
        assert!((r.power_battery_w * dt - battery).abs() <= 1e-9 * scale * dt, "step {k}");
        before = after;
    }
}

/// `Σ column·Δt` over a bench run's rows after the first, J.
fn bench_integral(run: &tractive::bench::BenchRun, column: &str) -> f64 {
    let col = |name: &str| &run.columns[run.names.iter().position(|n| n == name).unwrap()];
    let (t, p) = (col("time_s"), col(column));
    (1..t.len()).map(|k| p[k] * (t[k] - t[k - 1])).sum()
}

#[test]
fn a_bench_records_its_powers_by_the_same_rule() {
    use tractive::bench::{Bench, BenchOptions, Profile, run_bench};
    use tractive::plant::Channel;
    use tractive::sim::SignalKind;
    let examples = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/bench");
    let text = std::fs::read_to_string(examples.join("pm-dc-rig-motor.toml")).unwrap();
    let at_terminals = Bench::from_toml_str(&text, "pm-dc", None).unwrap();
    let controlled = Bench::from_toml_str(
        &text.replace(
            "[bench]\n",
            "[motor_controller]\nmax_armature_current_a = 20.0\nmax_speed_rpm = 3000.0\n\n[bench]\nsupply_voltage_v = 24.0\n",
        ),
        "pm-dc + controller",
        None,
    )
    .unwrap();
    // A voltage step and reversal at the terminals; a torque step and reversal through the
    // controller; recorded every 1.3 ms of a 0.1 ms step.
    let cases = [
        (at_terminals, "time_s,armature_voltage_v\n0,12\n0.3,-6\n0.6,-6\n", Channel::TerminalInput),
        (controlled, "time_s,torque_ref_nm\n0,0.5\n0.3,-0.3\n0.6,-0.3\n", Channel::StoreDischarge),
    ];
    for (bench, csv, input) in cases {
        let profile = Profile::from_csv_str(csv, "p.csv").unwrap();
        let opts = BenchOptions { step_s: Some(1e-4), sample_s: Some(1.3e-3), ..BenchOptions::default() };
        let run = run_bench(&bench, &profile, &opts).unwrap();
        let e = |c: Channel| run.plant.channel_j(c);
        let supplied = if input == Channel::TerminalInput {
            e(Channel::TerminalInput)
        } else {
            e(Channel::StoreDischarge) - e(Channel::StoreRegen)
        };
        let electrical = supplied - e(Channel::ConverterLoss);
        let magnetic = run.plant.drives_stored_energy_j();
        let mut expected = vec![
            ("power_electrical_w", electrical),
            ("power_motor_loss_w", e(Channel::MotorLoss)),
            ("power_shaft_w", electrical - e(Channel::MotorLoss) - magnetic),
        ];
        if input == Channel::StoreDischarge {
            expected.push(("power_w", supplied));
            expected.push(("power_dc_w", supplied));
            expected.push(("power_converter_loss_w", e(Channel::ConverterLoss)));
        }
        let scale = e(Channel::MotorLoss).abs().max(electrical.abs());
        for (column, want) in expected {
            let k = run.names.iter().position(|n| n == column).unwrap();
            assert_eq!(run.kinds[k], SignalKind::Mean, "{column}");
            let got = bench_integral(&run, column);
            eprintln!("{}: Σ {column}·Δt = {got:.9} J, ledger {want:.9} J", bench.name);
            assert!((got - want).abs() <= 1e-9 * scale, "{}: {column}: {got} vs {want}", bench.name);
        }
        // States and flows are the row's instant.
        let k = run.names.iter().position(|n| n == "armature_current_a").unwrap();
        assert_eq!(run.kinds[k], SignalKind::State);
        assert_eq!(*run.columns[k].last().unwrap(), run.plant.drive_currents_a(0)[0]);
    }
}

#[test]
fn docs_timeseries_states_every_run_column_with_its_kind() {
    use tractive::sim::{DYNAMIC_SIGNALS, SIGNALS};
    let doc =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../docs/timeseries.md")).unwrap();
    let section = &doc[doc.find("## `run` and `compare`").unwrap()..doc.find("## `bench`").unwrap()];
    for s in SIGNALS.iter().chain(DYNAMIC_SIGNALS) {
        let row = section
            .lines()
            .find(|l| l.split('|').nth(1).is_some_and(|c| c.contains(&format!("`{}`", s.name))))
            .unwrap_or_else(|| panic!("docs/timeseries.md has no row for `{}`", s.name));
        let kind = row.split('|').nth(3).unwrap().trim();
        assert_eq!(kind, s.kind.name(), "`{}`: docs say {kind}, the recorder {}", s.name, s.kind.name());
    }
}
