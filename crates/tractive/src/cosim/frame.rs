//! The frame layout of the co-simulation transports, version 1 (`docs/xil-frames.md`): every
//! field little-endian, one frame per datagram or message.
//!
//! | offset | size | field |
//! |---|---|---|
//! | 0 | 4 | magic `TXIL` (0x54 0x58 0x49 0x4C) |
//! | 4 | 1 | version, 1 |
//! | 5 | 1 | kind ([`Kind`]) |
//! | 6 | 2 | reserved, 0 |
//! | 8 | 4 | sequence number (u32): a reply carries its request's |
//! | 12 | 4 | slave id (u32) |
//! | 16 | 8 | time, s (f64): a step's start; a reply's, the time its outputs describe |
//! | 24 | 8 | step, s (f64): a step's length; 0 otherwise |
//! | 32 | 4 | count (u32): values (f64) or, for a text kind, bytes of UTF-8 |
//! | 36 | 8·count or count | the values, f64 little-endian, or the text |
//! | 36 + payload | 4 | CRC-32 (IEEE 802.3, as zlib's) of every byte before it |
//!
//! Decoding checks, in this order: the length against the 40-byte minimum, the magic, the
//! version, the kind, the reserved field, the length the count implies, the checksum, the text's
//! UTF-8. Each failure is its own [`FrameError`], in words.

/// The magic at the start of every frame.
pub const MAGIC: [u8; 4] = *b"TXIL";
/// The version this code writes and reads.
pub const VERSION: u8 = 1;
/// Bytes before the payload.
pub const HEADER_BYTES: usize = 36;
/// Bytes of the checksum after it.
pub const CHECKSUM_BYTES: usize = 4;
/// The largest frame: a UDP datagram's payload over IPv4.
pub const MAX_FRAME_BYTES: usize = 65_507;
/// The most values a frame carries.
pub const MAX_VALUES: usize = (MAX_FRAME_BYTES - HEADER_BYTES - CHECKSUM_BYTES) / 8;

/// What a frame is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u8)]
pub enum Kind {
    /// Request: tell your name, id and signals. No payload.
    Describe = 1,
    /// Reply to [`Kind::Describe`]: text, first line the slave's name, then one line per signal,
    /// `in NAME UNIT` or `out NAME UNIT`, in index order.
    Description = 2,
    /// Request: set the inputs (the values, in index order) and step from `time` by `step`.
    Step = 3,
    /// Reply to [`Kind::Step`] or [`Kind::Read`]: the outputs, in index order.
    Outputs = 4,
    /// Request: the outputs as they are now. No payload.
    Read = 5,
    /// Reply to any request that failed: text, what went wrong.
    Error = 6,
    /// Request: end the session. No payload.
    Close = 7,
    /// Reply to [`Kind::Close`]. No payload.
    Closed = 8,
}

impl Kind {
    /// The kind of byte `b`, if any.
    pub fn from_byte(b: u8) -> Option<Self> {
        Some(match b {
            1 => Self::Describe,
            2 => Self::Description,
            3 => Self::Step,
            4 => Self::Outputs,
            5 => Self::Read,
            6 => Self::Error,
            7 => Self::Close,
            8 => Self::Closed,
            _ => return None,
        })
    }

    /// Whether the payload is text (else f64 values).
    pub fn is_text(self) -> bool {
        matches!(self, Self::Description | Self::Error)
    }
}

/// The fixed fields of a frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Header {
    /// The kind.
    pub kind: Kind,
    /// Sequence number.
    pub sequence: u32,
    /// Slave id.
    pub slave_id: u32,
    /// Time, s.
    pub time_s: f64,
    /// Step, s.
    pub step_s: f64,
}

/// A frame's payload.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Payload<'a> {
    /// f64 values.
    Values(&'a [f64]),
    /// UTF-8 text.
    Text(&'a str),
}

/// Why bytes are not a valid frame.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum FrameError {
    /// Fewer bytes than a frame's header and checksum.
    #[error("short frame: {len} bytes, a frame has at least {min}")]
    Short {
        /// Bytes received.
        len: usize,
        /// The minimum.
        min: usize,
    },
    /// Not `TXIL`.
    #[error("not a tractive frame: magic {found:02x?}, expected {MAGIC:02x?} (\"TXIL\")")]
    Magic {
        /// The first four bytes.
        found: [u8; 4],
    },
    /// Another version.
    #[error("frame version {found}, this build speaks version {VERSION}")]
    Version {
        /// The version byte.
        found: u8,
    },
    /// An unknown kind byte.
    #[error("unknown frame kind {0} (kinds 1 … 8)")]
    Kind(u8),
    /// The reserved field is not zero.
    #[error("reserved field is {0:#06x}, must be 0")]
    Reserved(u16),
    /// The count does not match the length.
    #[error("frame length {len} bytes, but its count {count} implies {expected}")]
    Length {
        /// Bytes received.
        len: usize,
        /// The count field.
        count: u32,
        /// The length the count implies.
        expected: usize,
    },
    /// The checksum does not match.
    #[error("checksum mismatch: frame says {found:#010x}, bytes give {computed:#010x}")]
    Checksum {
        /// The checksum field.
        found: u32,
        /// The CRC-32 of the bytes.
        computed: u32,
    },
    /// Text that is not UTF-8.
    #[error("text payload is not UTF-8")]
    Text,
    /// Too many values or too much text for one frame.
    #[error("payload of {0} items is too large for one frame (at most {MAX_VALUES} values)")]
    TooLarge(usize),
}

/// Writes a frame into `out` (cleared first; no allocation once it has the capacity).
pub fn encode(header: &Header, payload: Payload<'_>, out: &mut Vec<u8>) -> Result<(), FrameError> {
    let count = match payload {
        Payload::Values(v) if v.len() <= MAX_VALUES => v.len(),
        Payload::Text(t) if t.len() <= MAX_FRAME_BYTES - HEADER_BYTES - CHECKSUM_BYTES => t.len(),
        Payload::Values(v) => return Err(FrameError::TooLarge(v.len())),
        Payload::Text(t) => return Err(FrameError::TooLarge(t.len())),
    };
    out.clear();
    out.extend_from_slice(&MAGIC);
    out.push(VERSION);
    out.push(header.kind as u8);
    out.extend_from_slice(&0u16.to_le_bytes());
    out.extend_from_slice(&header.sequence.to_le_bytes());
    out.extend_from_slice(&header.slave_id.to_le_bytes());
    out.extend_from_slice(&header.time_s.to_le_bytes());
    out.extend_from_slice(&header.step_s.to_le_bytes());
    out.extend_from_slice(&(count as u32).to_le_bytes());
    match payload {
        Payload::Values(v) => v.iter().for_each(|x| out.extend_from_slice(&x.to_le_bytes())),
        Payload::Text(t) => out.extend_from_slice(t.as_bytes()),
    }
    let crc = crc32fast::hash(out);
    out.extend_from_slice(&crc.to_le_bytes());
    Ok(())
}

/// A decoded frame: the header, and the text of a text kind (values go to the caller's buffer).
#[derive(Debug, Clone, PartialEq)]
pub struct Decoded {
    /// The header.
    pub header: Header,
    /// The text payload of [`Kind::Description`] or [`Kind::Error`].
    pub text: Option<String>,
}

fn u32_at(b: &[u8], at: usize) -> u32 {
    u32::from_le_bytes([b[at], b[at + 1], b[at + 2], b[at + 3]])
}

fn f64_at(b: &[u8], at: usize) -> f64 {
    let mut a = [0u8; 8];
    a.copy_from_slice(&b[at..at + 8]);
    f64::from_le_bytes(a)
}

/// Reads a frame from `bytes`; its values (if a value kind) into `values` (cleared first).
pub fn decode(bytes: &[u8], values: &mut Vec<f64>) -> Result<Decoded, FrameError> {
    let min = HEADER_BYTES + CHECKSUM_BYTES;
    if bytes.len() < min {
        return Err(FrameError::Short { len: bytes.len(), min });
    }
    let magic = [bytes[0], bytes[1], bytes[2], bytes[3]];
    if magic != MAGIC {
        return Err(FrameError::Magic { found: magic });
    }
    if bytes[4] != VERSION {
        return Err(FrameError::Version { found: bytes[4] });
    }
    let kind = Kind::from_byte(bytes[5]).ok_or(FrameError::Kind(bytes[5]))?;
    let reserved = u16::from_le_bytes([bytes[6], bytes[7]]);
    if reserved != 0 {
        return Err(FrameError::Reserved(reserved));
    }
    let count = u32_at(bytes, 32);
    let payload = if kind.is_text() { count as usize } else { (count as usize).saturating_mul(8) };
    let expected = HEADER_BYTES.saturating_add(payload).saturating_add(CHECKSUM_BYTES);
    if bytes.len() != expected {
        return Err(FrameError::Length { len: bytes.len(), count, expected });
    }
    let end = HEADER_BYTES + payload;
    let found = u32_at(bytes, end);
    let computed = crc32fast::hash(&bytes[..end]);
    if found != computed {
        return Err(FrameError::Checksum { found, computed });
    }
    let header = Header {
        kind,
        sequence: u32_at(bytes, 8),
        slave_id: u32_at(bytes, 12),
        time_s: f64_at(bytes, 16),
        step_s: f64_at(bytes, 24),
    };
    values.clear();
    let text = if kind.is_text() {
        Some(std::str::from_utf8(&bytes[HEADER_BYTES..end]).map_err(|_| FrameError::Text)?.to_owned())
    } else {
        values.extend(bytes[HEADER_BYTES..end].chunks_exact(8).map(|c| f64_at(c, 0)));
        None
    };
    Ok(Decoded { header, text })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn step_frame() -> Vec<u8> {
        let h = Header { kind: Kind::Step, sequence: 7, slave_id: 2, time_s: 1.5, step_s: 1e-3 };
        let mut out = Vec::new();
        encode(&h, Payload::Values(&[1.0, -0.0, f64::MIN_POSITIVE, 1e300]), &mut out).unwrap();
        out
    }

    #[test]
    fn the_layout_is_the_documented_one() {
        let b = step_frame();
        assert_eq!(b.len(), 36 + 4 * 8 + 4);
        assert_eq!(&b[0..4], b"TXIL");
        assert_eq!((b[4], b[5], b[6], b[7]), (1, 3, 0, 0));
        assert_eq!(&b[8..12], &7u32.to_le_bytes());
        assert_eq!(&b[12..16], &2u32.to_le_bytes());
        assert_eq!(&b[16..24], &1.5f64.to_le_bytes());
        assert_eq!(&b[24..32], &1e-3f64.to_le_bytes());
        assert_eq!(&b[32..36], &4u32.to_le_bytes());
        assert_eq!(&b[36..44], &1.0f64.to_le_bytes());
        // CRC-32 of "123456789" is 0xCBF43926 (the standard check value).
        assert_eq!(crc32fast::hash(b"123456789"), 0xCBF4_3926);
        assert_eq!(&b[68..72], &crc32fast::hash(&b[..68]).to_le_bytes());
    }

    #[test]
    fn values_round_trip_bit_for_bit() {
        let mut v = Vec::new();
        let d = decode(&step_frame(), &mut v).unwrap();
        assert_eq!(d.header.sequence, 7);
        assert_eq!(d.header.kind, Kind::Step);
        let bits: Vec<u64> = v.iter().map(|x| x.to_bits()).collect();
        let want: Vec<u64> =
            [1.0, -0.0, f64::MIN_POSITIVE, 1e300].iter().map(|x: &f64| x.to_bits()).collect();
        assert_eq!(bits, want);
        let mut t = Vec::new();
        let h = Header { kind: Kind::Error, sequence: 1, slave_id: 0, time_s: 0.0, step_s: 0.0 };
        encode(&h, Payload::Text("no such input: é"), &mut t).unwrap();
        assert_eq!(decode(&t, &mut v).unwrap().text.as_deref(), Some("no such input: é"));
    }

    #[test]
    fn every_malformation_has_its_error() {
        let good = step_frame();
        let mut v = Vec::new();
        let bad = |f: &dyn Fn(&mut Vec<u8>)| {
            let mut b = good.clone();
            f(&mut b);
            decode(&b, &mut Vec::new()).unwrap_err()
        };
        assert_eq!(bad(&|b| b.truncate(10)), FrameError::Short { len: 10, min: 40 });
        assert!(matches!(bad(&|b| b[0] = b'X'), FrameError::Magic { .. }));
        assert_eq!(bad(&|b| b[4] = 2), FrameError::Version { found: 2 });
        assert_eq!(bad(&|b| b[5] = 99), FrameError::Kind(99));
        assert_eq!(bad(&|b| b[6] = 1), FrameError::Reserved(1));
        assert!(matches!(bad(&|b| b.truncate(60)), FrameError::Length { len: 60, count: 4, expected: 72 }));
        assert!(matches!(bad(&|b| b[40] ^= 1), FrameError::Checksum { .. }));
        // A count so large it would overflow does not panic.
        assert!(matches!(
            bad(&|b| b[32..36].copy_from_slice(&u32::MAX.to_le_bytes())),
            FrameError::Length { .. }
        ));
        let e = bad(&|b| b[4] = 9).to_string();
        assert_eq!(e, "frame version 9, this build speaks version 1");
        assert!(decode(&good, &mut v).is_ok());
    }
}
