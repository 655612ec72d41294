//! The co-simulation master (`cosim/`): connections checked at build, the Jacobi exchange and
//! its one-step delay against the recurrence it implies, micro-steps and input reconstruction
//! against closed forms, the overrun policies on a deliberately slow slave, the wall-clock
//! statistics, the vehicle and driver slaves against `Dynamic`.

use std::time::Duration;

use tractive::cosim::{
    Clock, MasterBuilder, MasterError, MasterOptions, MemoryLog, OverrunPolicy, Reconstruction, SignalSpec,
    Slave, SlaveError, SlaveOptions, WallClockOptions,
};

/// `ẋ = u`, integrated exactly over a step with `u` held: `x += u·h`. Also counts its steps and
/// can sleep in each (a deliberately slow slave).
struct Integrator {
    name: String,
    inputs: Vec<SignalSpec>,
    outputs: Vec<SignalSpec>,
    u: f64,
    x: f64,
    steps: u64,
    sleep: Option<Duration>,
}

impl Integrator {
    fn new(name: &str, x0: f64) -> Self {
        Self {
            name: name.into(),
            inputs: vec![SignalSpec::new("u", "m/s")],
            outputs: vec![SignalSpec::new("x_m", "m")],
            u: 0.0,
            x: x0,
            steps: 0,
            sleep: None,
        }
    }
}

impl Slave for Integrator {
    fn name(&self) -> &str {
        &self.name
    }
    fn inputs(&self) -> &[SignalSpec] {
        &self.inputs
    }
    fn outputs(&self) -> &[SignalSpec] {
        &self.outputs
    }
    fn set_input(&mut self, _: usize, v: f64) {
        self.u = v;
    }
    fn do_step(&mut self, _t: f64, h: f64) -> Result<(), SlaveError> {
        if let Some(d) = self.sleep {
            std::thread::sleep(d);
        }
        self.x += self.u * h;
        self.steps += 1;
        Ok(())
    }
    fn output(&self, _: usize) -> f64 {
        self.x
    }
}

/// `u = −a·x` of the input at its last step (a discrete controller: output held over the step).
struct Gain {
    a: f64,
    x: f64,
    u: f64,
    inputs: Vec<SignalSpec>,
    outputs: Vec<SignalSpec>,
}

impl Gain {
    fn new(a: f64) -> Self {
        Self {
            a,
            x: 0.0,
            u: 0.0,
            inputs: vec![SignalSpec::new("x_m", "m")],
            outputs: vec![SignalSpec::new("u", "m/s")],
        }
    }
}

impl Slave for Gain {
    fn name(&self) -> &str {
        "gain"
    }
    fn inputs(&self) -> &[SignalSpec] {
        &self.inputs
    }
    fn outputs(&self) -> &[SignalSpec] {
        &self.outputs
    }
    fn set_input(&mut self, _: usize, v: f64) {
        self.x = v;
    }
    fn do_step(&mut self, _t: f64, _h: f64) -> Result<(), SlaveError> {
        self.u = -self.a * self.x;
        Ok(())
    }
    fn output(&self, _: usize) -> f64 {
        self.u
    }
}

/// Outputs `t²` at the end of each step (a ramp's integral's shape to extrapolate).
struct Square {
    t: f64,
    outputs: Vec<SignalSpec>,
}

impl Slave for Square {
    fn name(&self) -> &str {
        "square"
    }
    fn inputs(&self) -> &[SignalSpec] {
        &[]
    }
    fn outputs(&self) -> &[SignalSpec] {
        &self.outputs
    }
    fn set_input(&mut self, _: usize, _: f64) {}
    fn do_step(&mut self, t: f64, h: f64) -> Result<(), SlaveError> {
        self.t = t + h;
        Ok(())
    }
    fn output(&self, _: usize) -> f64 {
        self.t * self.t
    }
}

fn opts(h: f64) -> MasterOptions {
    MasterOptions::new(h, 0.0).unwrap()
}

#[test]
fn jacobi_loop_follows_its_delayed_recurrence() {
    // x_{k+1} = x_k − a·H·x_{k−1}: the gain's output at t_k is its answer to x_{k−1}.
    let (a, h, x0) = (2.0, 0.05, 1.0);
    let mut plant = Integrator::new("plant", x0);
    let mut gain = Gain::new(a);
    let mut log = MemoryLog::default();
    {
        let mut m = MasterBuilder::new()
            .slave(&mut plant, SlaveOptions::default())
            .slave(&mut gain, SlaveOptions::default())
            .connect("plant.x_m", "gain.x_m")
            .connect("gain.u", "plant.u")
            .build(opts(h))
            .unwrap();
        let r = m.run(1.0, &Clock::Offline, &mut log).unwrap();
        assert_eq!(r.exchanges, 20);
        assert_eq!(r.overrun.overruns, 0);
        assert!(r.jitter.is_none());
    }
    let mut x = vec![x0, x0]; // x_0, x_1 (u_0 = 0: the gain has not stepped)
    for k in 1..20 {
        x.push(x[k] - a * h * x[k - 1]);
    }
    let logged = log.column("plant.x_m").unwrap();
    assert_eq!(logged.len(), 21);
    for (k, (got, want)) in logged.iter().zip(&x).enumerate() {
        assert!((got - want).abs() < 1e-14, "k = {k}: {got} vs {want}");
    }
    assert_eq!(plant.steps, 20);
    let t = log.column("time_s").unwrap();
    assert!((t[20] - 1.0).abs() < 1e-12);
}

#[test]
fn micro_steps_and_reconstruction_against_closed_forms() {
    // The integrator's input is y(t) = t² sampled at the exchanges t_k = k·H. Over exchange k,
    // with n micro-steps of h = H/n: hold gives Δx = H·t_k²; linear extrapolation at the
    // micro-steps' midpoints gives Δx = H·(y_k + (y_k − y_{k−1})/2) (Σ over m of (m+½)/n = n/2).
    let (h, n, steps) = (0.1, 4u32, 10);
    for recon in [Reconstruction::ZeroOrderHold, Reconstruction::LinearExtrapolation] {
        let mut sq = Square { t: 0.0, outputs: vec![SignalSpec::new("y", "m/s")] };
        let mut int = Integrator::new("int", 0.0);
        {
            let mut m = MasterBuilder::new()
                .slave(&mut sq, SlaveOptions::default())
                .slave(&mut int, SlaveOptions { micro_steps: n, reconstruction: recon })
                .connect("square.y", "int.u")
                .build(opts(h))
                .unwrap();
            m.run(steps as f64 * h, &Clock::Offline, &mut ()).unwrap();
        }
        let mut want = 0.0;
        for k in 0..steps {
            let y = |j: i64| ((j.max(0)) as f64 * h).powi(2);
            let yk = y(k);
            let prev = if k == 0 { yk } else { y(k - 1) };
            want += match recon {
                Reconstruction::ZeroOrderHold => h * yk,
                Reconstruction::LinearExtrapolation => h * (yk + 0.5 * (yk - prev)),
            };
        }
        assert!((int.x - want).abs() < 1e-12, "{recon:?}: {} vs {want}", int.x);
        assert_eq!(int.steps, u64::from(n) * steps as u64);
    }
}

#[test]
fn connections_are_checked_when_built() {
    let build =
        |b: MasterBuilder<'static>| b.build(opts(1e-3)).err().map(|e| e.to_string()).unwrap_or_default();
    let two = || {
        MasterBuilder::new()
            .slave(Integrator::new("plant", 0.0), SlaveOptions::default())
            .slave(Gain::new(1.0), SlaveOptions::default())
    };
    let e = build(two().connect("plant.x_m", "gain.x_m"));
    assert!(e.contains("inputs fed by nothing: plant.u"), "{e}");
    let e = build(two().connect("plant.x", "gain.x_m").connect("gain.u", "plant.u"));
    assert!(e.contains("slave `plant` has no output `x`") && e.contains("outputs: x_m"), "{e}");
    let e = build(two().connect("plnt.x_m", "gain.x_m"));
    assert!(e.contains("no slave `plnt`") && e.contains("plant, gain"), "{e}");
    let e =
        build(two().connect("plant.x_m", "gain.x_m").connect("gain.u", "plant.u").constant("plant.u", 1.0));
    assert!(e.contains("input `plant.u` is fed twice"), "{e}");
    let e = build(two().connect("plant.x_m", "gain.x_m").connect("plant.x_m", "plant.u"));
    assert!(e.contains("`plant.x_m` [m] → `plant.u` [m/s]: the units differ"), "{e}");
    let e = build(two().connect("plant", "gain.x_m"));
    assert!(e.contains("`plant` is not a signal reference"), "{e}");
    let e = build(two().slave(Gain::new(2.0), SlaveOptions::default()).connect("plant.x_m", "gain.x_m"));
    assert!(e.contains("two slaves are named `gain`"), "{e}");
    let e = build(
        MasterBuilder::new()
            .slave(Integrator::new("p", 0.0), SlaveOptions { micro_steps: 0, ..SlaveOptions::default() })
            .constant("p.u", 1.0),
    );
    assert!(e.contains("p.micro_steps"), "{e}");
    let e = MasterBuilder::new()
        .slave(Integrator::new("p", 0.0), SlaveOptions::default())
        .constant("p.u", 1.0)
        .build(MasterOptions { step_s: 0.0, start_s: 0.0 });
    assert!(matches!(e, Err(MasterError::Param(_))));
}

/// A plant that sleeps 3 ms per step under a 1 ms master step: every exchange overruns.
fn slow_run(policy: OverrunPolicy) -> (Result<tractive::cosim::RunReport, MasterError>, f64) {
    let mut slow = Integrator::new("slow", 0.0);
    slow.sleep = Some(Duration::from_millis(3));
    let clock = Clock::WallClock(WallClockOptions { overrun: policy, ..WallClockOptions::default() });
    let mut m = MasterBuilder::new()
        .slave(&mut slow, SlaveOptions::default())
        .constant("slow.u", 1.0)
        .build(opts(1e-3))
        .unwrap();
    let r = m.run(10e-3, &clock, &mut ());
    drop(m);
    (r, slow.x)
}

#[test]
fn a_slow_slave_triggers_each_overrun_policy() {
    let (skip, x_skip) = slow_run(OverrunPolicy::Skip);
    let skip = skip.unwrap();
    assert_eq!(skip.overrun.policy, OverrunPolicy::Skip);
    assert_eq!((skip.exchanges, skip.overrun.overruns), (10, 10));
    // Each 3 ms exchange lets at least two further releases pass.
    assert!(skip.overrun.skipped_releases >= 20, "{:?}", skip.overrun);
    assert!(skip.overrun.max_late_s >= 1e-3);
    // Simulated time never jumps: the values are the offline ones (x = 10 · 1 ms · 1).
    assert!((x_skip - 0.01).abs() < 1e-15);

    let (ext, x_ext) = slow_run(OverrunPolicy::Extend);
    let ext = ext.unwrap();
    assert_eq!((ext.overrun.overruns, ext.overrun.skipped_releases), (10, 0));
    assert!(ext.overrun.extended_s >= 10.0 * 1e-3, "{:?}", ext.overrun);
    assert!((x_ext - 0.01).abs() < 1e-15);

    let (abort, x_abort) = slow_run(OverrunPolicy::Abort);
    let e = abort.unwrap_err();
    assert!(matches!(e, MasterError::Overrun { exchange: 0, .. }), "{e}");
    let msg = e.to_string();
    assert!(msg.contains("overrun at exchange 0") && msg.contains("policy abort"), "{msg}");
    // It stopped after the first exchange.
    assert!((x_abort - 1e-3).abs() < 1e-15);
}

#[test]
fn wall_clock_at_1_khz_reports_jitter_statistics() {
    let mut m = MasterBuilder::new()
        .slave(Integrator::new("plant", 0.0), SlaveOptions::default())
        .slave(Gain::new(1.0), SlaveOptions::default())
        .connect("plant.x_m", "gain.x_m")
        .connect("gain.u", "plant.u")
        .build(opts(1e-3))
        .unwrap();
    let mut log = MemoryLog::default();
    let r = m.run(0.2, &Clock::WallClock(WallClockOptions::default()), &mut log).unwrap();
    let j = r.jitter.expect("wall-clock runs report jitter");
    assert_eq!(j.samples, 200);
    for v in [j.mean_s, j.p50_s, j.p99_s, j.max_s] {
        assert!(v.is_finite() && v >= 0.0, "{j:?}");
    }
    assert!(j.p50_s <= j.p99_s && j.p99_s <= j.max_s + 1e-6, "{j:?}");
    assert!(j.mean_s <= j.max_s);
    assert_eq!(r.jitter_histogram_10us.iter().sum::<u64>(), 200);
    // No timing threshold here: the values still equal an offline run's, bit for bit.
    let mut offline = MemoryLog::default();
    let mut m2 = MasterBuilder::new()
        .slave(Integrator::new("plant", 0.0), SlaveOptions::default())
        .slave(Gain::new(1.0), SlaveOptions::default())
        .connect("plant.x_m", "gain.x_m")
        .connect("gain.u", "plant.u")
        .build(opts(1e-3))
        .unwrap();
    m2.run(0.2, &Clock::Offline, &mut offline).unwrap();
    assert_eq!(log, offline);
}

mod vehicle_and_driver {
    use tractive::cosim::{Clock, MasterBuilder, MasterOptions, MemoryLog, SlaveOptions};
    use tractive::cycle::DriveCycle;
    use tractive::sim::dynamic::{DriverSlave, VehicleSlave};
    use tractive::sim::{Dynamic, DynamicOptions, Recorder, StepRecord};
    use tractive::vehicle::Vehicle;

    struct Speeds(Vec<(f64, f64)>);
    impl Recorder for Speeds {
        fn record(&mut self, s: &StepRecord) {
            self.0.push((s.time_s, s.speed_mps));
        }
    }

    /// The driver and vehicle slaves on `cycle` at master step `h`, the log of every exchange.
    pub fn cosim(vehicle: &Vehicle, cycle: &DriveCycle, h: f64, plant_step: f64) -> MemoryLog {
        let mut veh = VehicleSlave::new("vehicle", vehicle.clone(), None, plant_step).unwrap();
        let drv =
            DriverSlave::new("driver", vehicle.clone(), vehicle.dynamic_parts().unwrap(), cycle.clone());
        let mut m = MasterBuilder::new()
            .slave(drv, SlaveOptions::default())
            .slave(&mut veh, SlaveOptions::default())
            .connect_all(&tractive::sim::dynamic::driver_slave::VEHICLE_TO_DRIVER)
            .connect_all(&tractive::sim::dynamic::driver_slave::DRIVER_TORQUE_TO_VEHICLE)
            .connect_all(&tractive::sim::dynamic::driver_slave::DRIVER_TO_VEHICLE)
            .build(MasterOptions::new(h, cycle.time_s()[0]).unwrap())
            .unwrap();
        let mut log = MemoryLog::default();
        m.run(cycle.duration_s() + cycle.time_s()[0], &Clock::Offline, &mut log).unwrap();
        log
    }

    /// The first `seconds` of `cycle`.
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

    /// Driver + vehicle slaves through the master against `Dynamic` at the same 1 kHz control
    /// rate. The Jacobi exchange delays the driver's torque by one master step H, so the
    /// co-simulated speed is Dynamic's shifted by H: |Δv| ≤ max|a|·H. Bound: 1.5 × the cycle's
    /// largest acceleration (from its own samples) × H; the 1.5 leaves room for the driver's
    /// overshoot of the trace's acceleration. Measured on the whole NEDC: 1.11 mm/s against
    /// 1.04 m/s² × 1 ms = 1.04 mm/s (rms 0.18 mm/s). The whole NEDC in release builds, its first
    /// ECE segment (195 s) in debug builds.
    #[test]
    fn driver_and_vehicle_slaves_follow_dynamic_on_nedc() {
        let i3 = Vehicle::load("bmw-i3").unwrap();
        let full = DriveCycle::builtin("nedc").unwrap();
        let nedc = if cfg!(debug_assertions) { head(&full, 195.0) } else { full };
        let h: f64 = 1e-3;
        let mut sim = Dynamic::new(i3.clone(), i3.dynamic_parts().unwrap(), None).unwrap();
        let dt = h.min(sim.recommended_dt_s());
        let mut rec = Speeds(Vec::new());
        sim.run(&nedc, &DynamicOptions::new(dt, 1.0).unwrap(), &mut rec).unwrap();
        let log = cosim(&i3, &nedc, h, dt);
        let t = log.column("time_s").unwrap();
        let v = log.column("vehicle.speed_mps").unwrap();
        let (ct, cv) = (nedc.time_s(), nedc.speed_mps());
        let a_max =
            (1..ct.len()).map(|i| ((cv[i] - cv[i - 1]) / (ct[i] - ct[i - 1])).abs()).fold(0.0, f64::max);
        // R83 Annex 4a: the ECE part's largest is 3.75 km/h/s (1.0417 m/s², the debug build's
        // first 195 s); over the whole cycle it is the EUDC's final deceleration, 5 km/h/s (1.3889).
        let a_expected = if cfg!(debug_assertions) { 3.75 / 3.6 } else { 5.0 / 3.6 };
        assert!((a_max - a_expected).abs() < 1e-3, "NEDC's largest |acceleration| {a_expected}: {a_max}");
        let bound = 1.5 * a_max * h;
        let mut max = 0.0f64;
        let mut sq = 0.0;
        for &(ts, vd) in &rec.0 {
            let k = (ts / h).round() as usize;
            assert!((t[k] - ts).abs() < 1e-6, "{} vs {ts}", t[k]);
            let d = (v[k] - vd).abs();
            max = max.max(d);
            sq += d * d;
        }
        let rms = (sq / rec.0.len() as f64).sqrt();
        eprintln!(
            "bmw-i3 NEDC, H = {h} s, dt = {dt} s: max |Δv| = {max:.3e} m/s, rms {rms:.3e} m/s over {} rows",
            rec.0.len()
        );
        assert!(max < bound, "max |Δv| {max} m/s above {bound} m/s");
        // Not trivially equal either: the delay is there.
        assert!(max > 1e-2 * bound, "{max}");
    }
}

mod transports {
    use std::net::UdpSocket;
    use std::time::{Duration, Instant};

    use tractive::cosim::frame::{self, Header, Kind, Payload};
    use tractive::cosim::transport::{RemoteOptions, RemoteSlave, ServeOptions, memory_pair, serve};
    use tractive::cosim::udp::UdpTransport;
    use tractive::cosim::{Clock, MasterBuilder, MasterOptions, MemoryLog, Slave, SlaveOptions};
    use tractive::cycle::DriveCycle;
    use tractive::sim::dynamic::{DriverSlave, VehicleSlave};
    use tractive::vehicle::Vehicle;

    /// The first 40 s of NEDC (a launch, a cruise, a stop).
    fn short() -> DriveCycle {
        let c = DriveCycle::builtin("nedc").unwrap();
        let n = c.time_s().iter().take_while(|&&t| t <= 40.0).count();
        DriveCycle::new(
            "nedc-40",
            c.time_s()[..n].to_vec(),
            c.speed_mps()[..n].to_vec(),
            c.grade_rad()[..n].to_vec(),
        )
        .unwrap()
    }

    /// Driver (local) + `vehicle` (any slave named `vehicle`) on the short cycle at H = 10 ms.
    fn run_with(vehicle: impl Slave) -> MemoryLog {
        let i3 = Vehicle::load("bmw-i3").unwrap();
        let drv = DriverSlave::new("driver", i3.clone(), i3.dynamic_parts().unwrap(), short());
        let mut m = MasterBuilder::new()
            .slave(drv, SlaveOptions::default())
            .slave(vehicle, SlaveOptions::default())
            .connect_all(&tractive::sim::dynamic::driver_slave::VEHICLE_TO_DRIVER)
            .connect_all(&tractive::sim::dynamic::driver_slave::DRIVER_TORQUE_TO_VEHICLE)
            .connect_all(&tractive::sim::dynamic::driver_slave::DRIVER_TO_VEHICLE)
            .build(MasterOptions::new(1e-2, 0.0).unwrap())
            .unwrap();
        let mut log = MemoryLog::default();
        m.run(40.0, &Clock::Offline, &mut log).unwrap();
        log
    }

    fn vehicle() -> VehicleSlave {
        VehicleSlave::new("vehicle", Vehicle::load("bmw-i3").unwrap(), None, 1e-2).unwrap()
    }

    fn bits(log: &MemoryLog) -> Vec<Vec<u64>> {
        log.rows.iter().map(|r| r.iter().map(|v| v.to_bits()).collect()).collect()
    }

    #[test]
    fn memory_and_udp_remote_slaves_equal_the_local_one_bit_for_bit() {
        let local = run_with(vehicle());
        assert_eq!(local.rows.len(), 4001);
        let v_end = local.column("vehicle.speed_mps").unwrap();
        assert!(v_end.iter().cloned().fold(0.0, f64::max) > 4.0, "the vehicle moved");

        let (client, mut server) = memory_pair();
        let host = std::thread::spawn(move || {
            let mut v = vehicle();
            serve(&mut v, &mut server, &ServeOptions::default())
        });
        let remote = RemoteSlave::connect(client, RemoteOptions::default()).unwrap();
        assert_eq!(remote.name(), "vehicle");
        let in_memory = run_with(remote);
        let report = host.join().unwrap();
        // The master dropped its proxy without Close: the server sees the channel closed.
        assert!(report.is_err());
        assert_eq!(bits(&in_memory), bits(&local));

        let mut listener = UdpTransport::listen("127.0.0.1:0").unwrap();
        let addr = listener.local_addr().unwrap().to_string();
        let host = std::thread::spawn(move || {
            let mut v = vehicle();
            serve(&mut v, &mut listener, &ServeOptions::default())
        });
        let remote =
            RemoteSlave::connect(UdpTransport::connect(&addr).unwrap(), RemoteOptions::default()).unwrap();
        let mut remote = remote;
        let udp = run_with(&mut remote);
        remote.close().unwrap();
        let report = host.join().unwrap().unwrap();
        assert_eq!(report.steps, 4000);
        assert_eq!((report.malformed, report.failed), (0, 0));
        assert_eq!(bits(&udp), bits(&local));
    }

    fn free_port() -> String {
        let s = UdpSocket::bind("127.0.0.1:0").unwrap();
        s.local_addr().unwrap().to_string()
    }

    #[test]
    fn a_missing_slave_is_an_error_within_the_timeout() {
        // Nothing listens: the connected socket hears "port unreachable" at once, or the
        // timeout (0.3 s) ends the wait; either way an error well within 2 s.
        let addr = free_port();
        let t0 = Instant::now();
        let opts = RemoteOptions { timeout: Duration::from_millis(300) };
        let e = RemoteSlave::connect(UdpTransport::connect(&addr).unwrap(), opts).unwrap_err().to_string();
        assert!(t0.elapsed() < Duration::from_secs(2), "{:?}", t0.elapsed());
        assert!(e.contains(&addr), "{e}");
        assert!(e.contains("nothing is listening") || e.contains("within 0.3 s"), "{e}");

        // Something listens but never answers: the timeout.
        let mute = UdpSocket::bind("127.0.0.1:0").unwrap();
        let addr = mute.local_addr().unwrap().to_string();
        let t0 = Instant::now();
        let e = RemoteSlave::connect(UdpTransport::connect(&addr).unwrap(), opts).unwrap_err().to_string();
        assert!(t0.elapsed() < Duration::from_secs(2), "{:?}", t0.elapsed());
        assert!(e.contains("no reply to Describe") && e.contains("within 0.3 s"), "{e}");

        // The in-memory transport too: a server that went away.
        let (client, server) = memory_pair();
        drop(server);
        let e = RemoteSlave::connect(client, opts).unwrap_err().to_string();
        assert!(e.contains("the other end was dropped"), "{e}");
    }

    /// A fake slave that answers any request with `reply`.
    fn fake(reply: Vec<u8>) -> String {
        let s = UdpSocket::bind("127.0.0.1:0").unwrap();
        let addr = s.local_addr().unwrap().to_string();
        std::thread::spawn(move || {
            let mut buf = [0u8; 2048];
            s.set_read_timeout(Some(Duration::from_secs(5))).unwrap();
            while let Ok((_, from)) = s.recv_from(&mut buf) {
                s.send_to(&reply, from).unwrap();
            }
        });
        addr
    }

    #[test]
    fn malformed_frames_get_clear_errors_on_both_sides() {
        let opts = RemoteOptions { timeout: Duration::from_millis(500) };
        let connect = |reply: Vec<u8>| {
            let addr = fake(reply);
            RemoteSlave::connect(UdpTransport::connect(&addr).unwrap(), opts).unwrap_err().to_string()
        };
        let e = connect(b"hello".to_vec());
        assert!(e.contains("malformed reply: short frame: 5 bytes"), "{e}");
        let mut good = Vec::new();
        let h = Header { kind: Kind::Description, sequence: 1, slave_id: 0, time_s: 0.0, step_s: 0.0 };
        frame::encode(&h, Payload::Text("vehicle\nout speed_mps m/s"), &mut good).unwrap();
        let mut v2 = good.clone();
        v2[4] = 2;
        let e = connect(v2);
        assert!(e.contains("frame version 2, this build speaks version 1"), "{e}");
        let mut crc = good.clone();
        let n = crc.len();
        crc[n - 1] ^= 0xff;
        assert!(connect(crc).contains("checksum mismatch"));
        let mut text = Vec::new();
        frame::encode(&h, Payload::Text("vehicle\nsideways x m"), &mut text).unwrap();
        let e = connect(text);
        assert!(e.contains("description line 2: `sideways`"), "{e}");

        // The other side: a serving slave answers garbage with an Error frame and keeps serving.
        let mut listener = UdpTransport::listen("127.0.0.1:0").unwrap();
        let addr = listener.local_addr().unwrap();
        let host = std::thread::spawn(move || {
            let mut v = VehicleSlave::new("vehicle", Vehicle::load("bmw-i3").unwrap(), None, 1e-2).unwrap();
            serve(&mut v, &mut listener, &ServeOptions::default())
        });
        let raw = UdpSocket::bind("127.0.0.1:0").unwrap();
        raw.set_read_timeout(Some(Duration::from_secs(2))).unwrap();
        let mut buf = [0u8; 4096];
        let mut ask = |bytes: &[u8]| {
            raw.send_to(bytes, addr).unwrap();
            let (n, _) = raw.recv_from(&mut buf).unwrap();
            let mut vals = Vec::new();
            frame::decode(&buf[..n], &mut vals).unwrap()
        };
        let d = ask(b"\x00\x01garbage");
        assert_eq!(d.header.kind, Kind::Error);
        assert!(d.text.unwrap().contains("malformed frame: short frame"));
        let mut step = Vec::new();
        let s = Header { kind: Kind::Step, sequence: 9, slave_id: 0, time_s: 0.0, step_s: 1e-2 };
        frame::encode(&s, Payload::Values(&[1.0, 2.0]), &mut step).unwrap();
        let d = ask(&step);
        assert_eq!((d.header.kind, d.header.sequence), (Kind::Error, 9));
        assert!(d.text.unwrap().contains("step with 2 inputs, slave `vehicle` has 5"));
        let mut bad_version = step.clone();
        bad_version[4] = 7;
        assert!(ask(&bad_version).text.unwrap().contains("frame version 7"));
        let mut close = Vec::new();
        frame::encode(&Header { kind: Kind::Close, ..s }, Payload::Values(&[]), &mut close).unwrap();
        assert_eq!(ask(&close).header.kind, Kind::Closed);
        let report = host.join().unwrap().unwrap();
        assert_eq!((report.malformed, report.failed, report.steps), (2, 1, 0));
    }
}
