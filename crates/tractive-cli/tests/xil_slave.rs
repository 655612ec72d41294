//! `tractive xil slave`: a slave in a second process gives the same result as the in-memory one,
//! bit for bit (offline master); bad arguments exit 2; malformed frames are answered with `Error`
//! frames and the process keeps serving; nothing listening is a clear error on the master side.

use std::io::{BufRead, BufReader};
use std::net::UdpSocket;
use std::process::{Child, ChildStdout, Command, Stdio};
use std::time::{Duration, Instant};

use tractive::cosim::frame::{self, Header, Kind, Payload};
use tractive::cosim::transport::{RemoteOptions, RemoteSlave};
use tractive::cosim::udp::UdpTransport;
use tractive::cosim::{Clock, MasterBuilder, MasterOptions, MemoryLog, Slave, SlaveOptions};
use tractive::cycle::DriveCycle;
use tractive::sim::dynamic::{DriverSlave, VehicleSlave};
use tractive::vehicle::Vehicle;

/// Starts `tractive xil slave ARGS --listen 127.0.0.1:0` and reads the address it prints.
fn spawn(args: &[&str]) -> (Child, BufReader<ChildStdout>, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_tractive"))
        .args(["xil", "slave", "--listen", "127.0.0.1:0", "--idle-timeout", "30"])
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the binary runs");
    let mut out = BufReader::new(child.stdout.take().unwrap());
    let mut line = String::new();
    out.read_line(&mut line).unwrap();
    let addr = line
        .strip_prefix("listening on udp ")
        .and_then(|r| r.split_whitespace().next())
        .unwrap_or_else(|| panic!("first line: {line:?}"))
        .to_owned();
    (child, out, addr)
}

/// The first 30 s of NEDC.
fn short() -> DriveCycle {
    let c = DriveCycle::builtin("nedc").unwrap();
    let n = c.time_s().iter().take_while(|&&t| t <= 30.0).count();
    DriveCycle::new(
        "nedc-30",
        c.time_s()[..n].to_vec(),
        c.speed_mps()[..n].to_vec(),
        c.grade_rad()[..n].to_vec(),
    )
    .unwrap()
}

fn run_with(driver: impl Slave, vehicle: impl Slave) -> MemoryLog {
    let mut m = MasterBuilder::new()
        .slave(driver, SlaveOptions::default())
        .slave(vehicle, SlaveOptions::default())
        .connect_all(&tractive::sim::dynamic::driver_slave::VEHICLE_TO_DRIVER)
        .connect_all(&tractive::sim::dynamic::driver_slave::DRIVER_TORQUE_TO_VEHICLE)
        .connect_all(&tractive::sim::dynamic::driver_slave::DRIVER_TO_VEHICLE)
        .build(MasterOptions::new(1e-2, 0.0).unwrap())
        .unwrap();
    let mut log = MemoryLog::default();
    m.run(30.0, &Clock::Offline, &mut log).unwrap();
    log
}

fn bits(log: &MemoryLog) -> Vec<Vec<u64>> {
    log.rows.iter().map(|r| r.iter().map(|v| v.to_bits()).collect()).collect()
}

#[test]
fn a_vehicle_slave_in_a_second_process_equals_the_in_memory_one_bit_for_bit() {
    let i3 = Vehicle::load("bmw-i3").unwrap();
    let driver = || DriverSlave::new("driver", i3.clone(), i3.dynamic_parts().unwrap(), short());
    let local = run_with(driver(), VehicleSlave::new("vehicle", i3.clone(), None, 1e-2).unwrap());
    assert_eq!(local.rows.len(), 3001);
    let v = local.column("vehicle.speed_mps").unwrap();
    assert!(v.iter().cloned().fold(0.0, f64::max) > 4.0, "the vehicle moved");

    let (mut child, mut out, addr) =
        spawn(&["--slave", "vehicle", "--vehicle", "bmw-i3", "--plant-step", "0.01"]);
    let mut remote =
        RemoteSlave::connect(UdpTransport::connect(&addr).unwrap(), RemoteOptions::default()).unwrap();
    assert_eq!(remote.name(), "vehicle");
    let udp = run_with(driver(), &mut remote);
    remote.close().unwrap();
    let status = child.wait().unwrap();
    let mut last = String::new();
    out.read_line(&mut last).unwrap();
    assert!(status.success(), "{status:?}");
    assert_eq!(last.trim(), "closed by the master: 3000 steps served, 0 malformed frames, 0 failed requests");
    assert_eq!(bits(&udp), bits(&local));
}

#[test]
fn a_driver_slave_in_a_second_process_equals_the_in_memory_one_bit_for_bit() {
    let i3 = Vehicle::load("bmw-i3").unwrap();
    let vehicle = || VehicleSlave::new("vehicle", i3.clone(), None, 1e-2).unwrap();
    let local =
        run_with(DriverSlave::new("driver", i3.clone(), i3.dynamic_parts().unwrap(), short()), vehicle());
    // The process reads the whole NEDC; the first 30 s are the same samples.
    let (mut child, _out, addr) = spawn(&["--slave", "driver", "--vehicle", "bmw-i3", "--cycle", "nedc"]);
    let mut remote =
        RemoteSlave::connect(UdpTransport::connect(&addr).unwrap(), RemoteOptions::default()).unwrap();
    let udp = run_with(&mut remote, vehicle());
    remote.close().unwrap();
    assert!(child.wait().unwrap().success());
    assert_eq!(bits(&udp), bits(&local));
}

#[test]
fn malformed_frames_are_answered_and_the_slave_keeps_serving() {
    let (mut child, mut out, addr) = spawn(&["--slave", "vehicle"]);
    let raw = UdpSocket::bind("127.0.0.1:0").unwrap();
    raw.set_read_timeout(Some(Duration::from_secs(5))).unwrap();
    let mut buf = [0u8; 4096];
    let mut ask = |bytes: &[u8]| {
        raw.send_to(bytes, &addr).unwrap();
        let (n, _) = raw.recv_from(&mut buf).unwrap();
        frame::decode(&buf[..n], &mut Vec::new()).unwrap()
    };
    let e = ask(b"not a frame at all, but long enough to pass the length check");
    assert_eq!(e.header.kind, Kind::Error);
    assert!(e.text.unwrap().contains("not a tractive frame: magic"));
    let mut read = Vec::new();
    let h = Header { kind: Kind::Read, sequence: 4, slave_id: 0, time_s: 0.0, step_s: 0.0 };
    frame::encode(&h, Payload::Values(&[]), &mut read).unwrap();
    let mut wrong_crc = read.clone();
    let n = wrong_crc.len();
    wrong_crc[n - 2] ^= 1;
    assert!(ask(&wrong_crc).text.unwrap().contains("checksum mismatch"));
    // Still serving: a good request gets its outputs (the vehicle at rest).
    let d = ask(&read);
    assert_eq!((d.header.kind, d.header.sequence), (Kind::Outputs, 4));
    let mut close = Vec::new();
    frame::encode(&Header { kind: Kind::Close, ..h }, Payload::Values(&[]), &mut close).unwrap();
    assert_eq!(ask(&close).header.kind, Kind::Closed);
    assert!(child.wait().unwrap().success());
    let mut last = String::new();
    out.read_line(&mut last).unwrap();
    assert_eq!(last.trim(), "closed by the master: 0 steps served, 2 malformed frames, 0 failed requests");
}

#[test]
fn bad_arguments_exit_2_and_an_idle_slave_stops() {
    let run = |args: &[&str]| Command::new(env!("CARGO_BIN_EXE_tractive")).args(args).output().unwrap();
    let o = run(&["xil", "slave", "--listen", "127.0.0.1:0", "--slave", "bench"]);
    assert_eq!(o.status.code(), Some(2));
    let o = run(&["xil", "slave", "--listen", "not-an-address", "--slave", "vehicle"]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("`--listen not-an-address`"), "{err}");
    let o =
        run(&["xil", "slave", "--listen", "127.0.0.1:0", "--slave", "vehicle", "--vehicle", "no-such-car"]);
    assert_eq!(o.status.code(), Some(2));
    let o = run(&["xil", "slave", "--listen", "127.0.0.1:0", "--slave", "vehicle", "--idle-timeout=-1"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--idle-timeout"));
    // Nobody sends anything: it stops after its idle timeout, exit 1, saying why.
    let t0 = Instant::now();
    let o = run(&["xil", "slave", "--listen", "127.0.0.1:0", "--slave", "vehicle", "--idle-timeout", "0.3"]);
    assert!(t0.elapsed() < Duration::from_secs(20));
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("no request within 0.3 s"), "{err}");
    // No panic anywhere.
    assert!(!err.contains("panicked"));
}

#[test]
fn a_master_with_no_slave_listening_gets_a_clear_error_soon() {
    let addr = UdpSocket::bind("127.0.0.1:0").unwrap().local_addr().unwrap().to_string();
    let t0 = Instant::now();
    let opts = RemoteOptions { timeout: Duration::from_millis(500) };
    let e = RemoteSlave::connect(UdpTransport::connect(&addr).unwrap(), opts).unwrap_err().to_string();
    assert!(t0.elapsed() < Duration::from_secs(3));
    assert!(e.contains(&addr), "{e}");
}
