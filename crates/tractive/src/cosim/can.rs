//! CAN frames for the co-simulation's exchanged signals (the vehicle and driver slaves), as
//! `docs/xil.dbc` states them: standard 11-bit identifiers, 8 data bytes, each signal an integer
//! of `length` bits starting at `start_bit`, little-endian (Intel, DBC byte order `1`), with
//! `physical = raw · factor + offset`. [`dbc_text`] renders the DBC from [`MESSAGES`], and a test
//! holds the committed file equal to it, so the file and the code cannot drift apart.
//!
//! A value outside a signal's raw range is saturated to it and flagged in the encoder's bit mask
//! (never silently); a value that is not finite is refused. With the cargo feature `socketcan`,
//! [`bus::CanBus`] sends and receives these frames on a Linux SocketCAN interface (untested
//! here: this machine's kernel has no vcan).

/// One signal of a CAN message (Intel byte order).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CanSignal {
    /// The signal's name, as the slave names it.
    pub name: &'static str,
    /// First bit (LSB), 0 … 63.
    pub start_bit: u32,
    /// Length in bits, 1 … 32.
    pub length: u32,
    /// Two's-complement signed.
    pub signed: bool,
    /// Physical units per raw count.
    pub factor: f64,
    /// Physical value at raw 0.
    pub offset: f64,
    /// Unit text.
    pub unit: &'static str,
}

impl CanSignal {
    /// The raw range `(min, max)`.
    pub fn raw_range(&self) -> (i64, i64) {
        if self.signed {
            (-(1i64 << (self.length - 1)), (1i64 << (self.length - 1)) - 1)
        } else {
            (0, (1i64 << self.length) - 1)
        }
    }

    /// The physical range `(min, max)`.
    pub fn physical_range(&self) -> (f64, f64) {
        let (lo, hi) = self.raw_range();
        (lo as f64 * self.factor + self.offset, hi as f64 * self.factor + self.offset)
    }
}

/// One CAN message.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CanMessage {
    /// Standard identifier (11 bits).
    pub id: u16,
    /// The message's name.
    pub name: &'static str,
    /// The sending node.
    pub sender: &'static str,
    /// Its signals.
    pub signals: &'static [CanSignal],
}

const fn sig(name: &'static str, start_bit: u32, signed: bool, factor: f64, unit: &'static str) -> CanSignal {
    CanSignal { name, start_bit, length: 16, signed, factor, offset: 0.0, unit }
}

/// The driver/VCU's commands to the vehicle (every exchange).
pub const DRIVER_COMMAND: CanMessage = CanMessage {
    id: 0x100,
    name: "XIL_DRIVER_COMMAND",
    sender: "DRIVER",
    signals: &[
        sig("torque_request_nm", 0, true, 0.1, "N*m"),
        sig("friction_brake_torque_nm", 16, false, 1.0, "N*m"),
        sig("throttle", 32, false, 1e-4, "1"),
        sig("brake", 48, false, 1e-4, "1"),
    ],
};

/// The driver's cycle data for the vehicle (every exchange).
pub const DRIVER_CYCLE: CanMessage = CanMessage {
    id: 0x101,
    name: "XIL_DRIVER_CYCLE",
    sender: "DRIVER",
    signals: &[sig("grade_rad", 0, true, 1e-4, "rad"), sig("speed_ref_mps", 16, false, 0.01, "m/s")],
};

/// The vehicle's state for the driver/VCU (every exchange).
pub const VEHICLE_STATE: CanMessage = CanMessage {
    id: 0x200,
    name: "XIL_VEHICLE_STATE",
    sender: "VEHICLE",
    signals: &[
        sig("speed_mps", 0, true, 0.01, "m/s"),
        sig("torque_max_nm", 16, true, 0.1, "N*m"),
        sig("torque_min_nm", 32, true, 0.1, "N*m"),
        sig("soc", 48, false, 2e-5, "1"),
    ],
};

/// Every message, in identifier order.
pub const MESSAGES: &[CanMessage] = &[DRIVER_COMMAND, DRIVER_CYCLE, VEHICLE_STATE];

/// Why values could not be encoded.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum CanError {
    /// Not as many values as signals.
    #[error("message {message}: {given} values for {expected} signals")]
    Count {
        /// The message.
        message: &'static str,
        /// Values given.
        given: usize,
        /// Signals it has.
        expected: usize,
    },
    /// A value that is not finite.
    #[error("message {message}: signal `{signal}` is not finite")]
    NotFinite {
        /// The message.
        message: &'static str,
        /// The signal.
        signal: &'static str,
    },
}

/// Encodes `values` (one per signal, in order) into 8 data bytes. Returns the bytes and a bit
/// mask of the signals that were saturated to their raw range (bit `k` for signal `k`).
pub fn encode(msg: &CanMessage, values: &[f64]) -> Result<([u8; 8], u64), CanError> {
    if values.len() != msg.signals.len() {
        return Err(CanError::Count { message: msg.name, given: values.len(), expected: msg.signals.len() });
    }
    let mut word = 0u64;
    let mut saturated = 0u64;
    for (k, (s, &v)) in msg.signals.iter().zip(values).enumerate() {
        if !v.is_finite() {
            return Err(CanError::NotFinite { message: msg.name, signal: s.name });
        }
        let (lo, hi) = s.raw_range();
        let raw = ((v - s.offset) / s.factor).round();
        let clamped = raw.clamp(lo as f64, hi as f64) as i64;
        if raw < lo as f64 || raw > hi as f64 {
            saturated |= 1 << k;
        }
        let mask = (1u64 << s.length) - 1;
        word |= ((clamped as u64) & mask) << s.start_bit;
    }
    Ok((word.to_le_bytes(), saturated))
}

/// Decodes 8 data bytes into `out` (one per signal, in order; resized).
pub fn decode(msg: &CanMessage, data: &[u8; 8], out: &mut Vec<f64>) {
    let word = u64::from_le_bytes(*data);
    out.clear();
    for s in msg.signals {
        let mask = (1u64 << s.length) - 1;
        let bits = (word >> s.start_bit) & mask;
        let raw = if s.signed && bits >> (s.length - 1) == 1 {
            bits as i64 - (1i64 << s.length)
        } else {
            bits as i64
        };
        out.push(raw as f64 * s.factor + s.offset);
    }
}

/// The DBC text of [`MESSAGES`] (`docs/xil.dbc`).
pub fn dbc_text() -> String {
    let mut s = String::from("VERSION \"tractive-xil 1\"\n\nNS_ :\n\nBS_:\n\nBU_: DRIVER VEHICLE\n");
    for m in MESSAGES {
        s.push_str(&format!("\nBO_ {} {}: 8 {}\n", m.id, m.name, m.sender));
        let receiver = if m.sender == "DRIVER" { "VEHICLE" } else { "DRIVER" };
        for g in m.signals {
            let (lo, hi) = g.physical_range();
            // The range to the factor's decimals (no binary-fraction tails).
            let prec = (-g.factor.log10()).ceil().max(0.0) as usize;
            s.push_str(&format!(
                " SG_ {} : {}|{}@1{} ({},{}) [{:.prec$}|{:.prec$}] \"{}\" {}\n",
                g.name,
                g.start_bit,
                g.length,
                if g.signed { '-' } else { '+' },
                g.factor,
                g.offset,
                lo,
                hi,
                g.unit,
                receiver
            ));
        }
    }
    s.push_str(
        "\nCM_ \"Co-simulation signals of tractive's vehicle and driver slaves; docs/xil-frames.md.\";\n",
    );
    s
}

/// SocketCAN I/O of [`MESSAGES`] (feature `socketcan`, Linux).
#[cfg(feature = "socketcan")]
pub mod bus {
    use std::time::Duration;

    use socketcan::{CanFrame, CanSocket, EmbeddedFrame, Id, Socket, StandardId};

    use super::CanMessage;

    /// A raw CAN socket on one interface (`can0`, `vcan0`).
    #[derive(Debug)]
    pub struct CanBus {
        socket: CanSocket,
        name: String,
    }

    impl CanBus {
        /// Opens `interface`.
        pub fn open(interface: &str) -> Result<Self, String> {
            let socket =
                CanSocket::open(interface).map_err(|e| format!("CAN interface `{interface}`: {e}"))?;
            Ok(Self { socket, name: interface.to_owned() })
        }

        /// Sends `msg` with `values`; returns the saturation mask of [`super::encode`].
        pub fn send(&self, msg: &CanMessage, values: &[f64]) -> Result<u64, String> {
            let (data, saturated) = super::encode(msg, values).map_err(|e| e.to_string())?;
            let id =
                StandardId::new(msg.id).ok_or_else(|| format!("identifier {:#x} is not 11 bits", msg.id))?;
            let frame = CanFrame::new(id, &data).ok_or("a CAN frame of 8 bytes")?;
            self.socket.write_frame(&frame).map_err(|e| format!("{}: {e}", self.name))?;
            Ok(saturated)
        }

        /// Waits at most `timeout` for a data frame; returns its identifier and data.
        pub fn recv(&self, timeout: Duration) -> Result<(u16, [u8; 8]), String> {
            let f = self.socket.read_frame_timeout(timeout).map_err(|e| format!("{}: {e}", self.name))?;
            let id = match f.id() {
                Id::Standard(s) => s.as_raw(),
                Id::Extended(e) => {
                    return Err(format!("{}: extended identifier {:#x}", self.name, e.as_raw()));
                }
            };
            let mut data = [0u8; 8];
            let d = f.data();
            data[..d.len().min(8)].copy_from_slice(&d[..d.len().min(8)]);
            Ok((id, data))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_within_half_a_count_and_saturation_is_flagged() {
        let v = [123.46, 2500.0, 0.5, 0.25];
        let (data, sat) = encode(&DRIVER_COMMAND, &v).unwrap();
        assert_eq!(sat, 0);
        // 123.46 / 0.1 = 1234.6 → 1235 = 0x04D3 in bytes 0-1, least significant first.
        assert_eq!(&data[0..2], &[0xD3, 0x04]);
        let mut out = Vec::new();
        decode(&DRIVER_COMMAND, &data, &mut out);
        for ((s, a), b) in DRIVER_COMMAND.signals.iter().zip(&v).zip(&out) {
            assert!((a - b).abs() <= 0.5 * s.factor + 1e-12, "{}: {a} vs {b}", s.name);
        }
        // Negative torque, two's complement.
        let (data, _) = encode(&DRIVER_COMMAND, &[-10.0, 0.0, 0.0, 0.0]).unwrap();
        assert_eq!(&data[0..2], &(-100i16).to_le_bytes());
        decode(&DRIVER_COMMAND, &data, &mut out);
        assert!((out[0] + 10.0).abs() < 1e-12);
        // 5000 N·m is beyond ±3276.7: saturated and flagged.
        let (data, sat) = encode(&DRIVER_COMMAND, &[5000.0, -1.0, 0.0, 0.0]).unwrap();
        assert_eq!(sat, 0b11);
        decode(&DRIVER_COMMAND, &data, &mut out);
        assert!((out[0] - 3276.7).abs() < 1e-9 && out[1] == 0.0);
        assert!(matches!(
            encode(&VEHICLE_STATE, &[f64::NAN, 0.0, 0.0, 0.0]),
            Err(CanError::NotFinite { .. })
        ));
        assert!(matches!(encode(&VEHICLE_STATE, &[0.0]), Err(CanError::Count { .. })));
    }

    #[test]
    fn the_committed_dbc_is_the_rendered_one() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../docs/xil.dbc");
        let rendered = dbc_text();
        if std::env::var_os("TRACTIVE_UPDATE_DOCS").is_some() {
            std::fs::write(path, &rendered).unwrap();
        }
        let committed = std::fs::read_to_string(path).unwrap();
        assert_eq!(committed, rendered, "docs/xil.dbc is stale: TRACTIVE_UPDATE_DOCS=1 rewrites it");
        assert!(
            rendered.contains(" SG_ torque_request_nm : 0|16@1- (0.1,0) [-3276.8|3276.7] \"N*m\" VEHICLE\n")
        );
    }

    #[test]
    fn signals_do_not_overlap_and_fit_eight_bytes() {
        for m in MESSAGES {
            let mut used = 0u64;
            for s in m.signals {
                assert!(s.start_bit + s.length <= 64, "{}.{}", m.name, s.name);
                let bits = ((1u64 << s.length) - 1) << s.start_bit;
                assert_eq!(used & bits, 0, "{}.{} overlaps", m.name, s.name);
                used |= bits;
            }
            assert!(m.id < 0x800);
        }
    }
}
