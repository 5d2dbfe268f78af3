//! ATI Net F/T Raw Data Transfer (RDT): the force sensor's UDP stream.
//!
//! The client sends an 8-byte request to the sensor's UDP port 49152
//! (big-endian: `u16` header 0x1234, `u16` command, `u32` sample count, 0 for
//! an endless stream); the sensor answers each sample with a 36-byte record
//! (big-endian): `u32 rdt_sequence` (counts every record sent), `u32
//! ft_sequence` (counts the sensor's internal samples), `u32 status` (0 when
//! healthy) and six `i32` counts `Fx Fy Fz Tx Ty Tz`. Forces are counts over
//! *counts per force* (N), torques counts over *counts per torque* (N m):
//! both are the sensor's calibration (its web page's `cfgcpf` / `cfgcpt`, often
//! 1 000 000 per N and per N m).

use crate::{ConfigError, DecodeError};

/// The sensor's RDT port.
pub const RDT_PORT: u16 = 49152;
/// Bytes of a request.
pub const REQUEST_LEN: usize = 8;
/// Bytes of a record.
pub const RECORD_LEN: usize = 36;
/// The request's header word.
pub const REQUEST_HEADER: u16 = 0x1234;

/// An RDT command.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Command {
    /// 0x0000: stop streaming.
    Stop,
    /// 0x0002: start real-time streaming (`count` records, 0 endless).
    StartRealtime,
    /// 0x0003: start buffered streaming.
    StartBuffered,
    /// 0x0041: reset the threshold latch.
    ResetLatch,
    /// 0x0042: set the software bias (tare) to the current reading.
    SetBias,
}

impl Command {
    /// Its code.
    pub const fn code(self) -> u16 {
        match self {
            Command::Stop => 0x0000,
            Command::StartRealtime => 0x0002,
            Command::StartBuffered => 0x0003,
            Command::ResetLatch => 0x0041,
            Command::SetBias => 0x0042,
        }
    }

    /// The command of `code`.
    pub const fn from_code(code: u16) -> Option<Self> {
        Some(match code {
            0x0000 => Command::Stop,
            0x0002 => Command::StartRealtime,
            0x0003 => Command::StartBuffered,
            0x0041 => Command::ResetLatch,
            0x0042 => Command::SetBias,
            _ => return None,
        })
    }
}

/// A request: a command and a sample count.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Request {
    /// The command.
    pub command: Command,
    /// Records to send, 0 endless (start commands).
    pub count: u32,
}

impl Request {
    /// The request's 8 bytes.
    pub fn encode(&self) -> [u8; REQUEST_LEN] {
        let mut b = [0; REQUEST_LEN];
        b[0..2].copy_from_slice(&REQUEST_HEADER.to_be_bytes());
        b[2..4].copy_from_slice(&self.command.code().to_be_bytes());
        b[4..8].copy_from_slice(&self.count.to_be_bytes());
        b
    }

    /// A request from its bytes (the sensor's side).
    pub fn decode(b: &[u8]) -> Result<Self, DecodeError> {
        if b.len() != REQUEST_LEN {
            return Err(DecodeError::Length { len: b.len(), expected: REQUEST_LEN });
        }
        if u16::from_be_bytes([b[0], b[1]]) != REQUEST_HEADER {
            return Err(DecodeError::Field("RDT request header"));
        }
        let command = Command::from_code(u16::from_be_bytes([b[2], b[3]])).ok_or(DecodeError::Field("RDT command"))?;
        Ok(Self { command, count: u32::from_be_bytes([b[4], b[5], b[6], b[7]]) })
    }
}

/// One record as sent.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Record {
    /// Counts every record sent.
    pub rdt_sequence: u32,
    /// Counts the sensor's internal samples.
    pub ft_sequence: u32,
    /// The sensor's status word (0: healthy).
    pub status: u32,
    /// Fx Fy Fz Tx Ty Tz in counts.
    pub counts: [i32; 6],
}

impl Record {
    /// The record's 36 bytes.
    pub fn encode(&self) -> [u8; RECORD_LEN] {
        let mut b = [0; RECORD_LEN];
        b[0..4].copy_from_slice(&self.rdt_sequence.to_be_bytes());
        b[4..8].copy_from_slice(&self.ft_sequence.to_be_bytes());
        b[8..12].copy_from_slice(&self.status.to_be_bytes());
        for (i, c) in self.counts.iter().enumerate() {
            b[12 + 4 * i..16 + 4 * i].copy_from_slice(&c.to_be_bytes());
        }
        b
    }

    /// A record from exactly [`RECORD_LEN`] bytes.
    pub fn decode(b: &[u8]) -> Result<Self, DecodeError> {
        if b.len() != RECORD_LEN {
            return Err(DecodeError::Length { len: b.len(), expected: RECORD_LEN });
        }
        let w = |i: usize| [b[i], b[i + 1], b[i + 2], b[i + 3]];
        Ok(Self {
            rdt_sequence: u32::from_be_bytes(w(0)),
            ft_sequence: u32::from_be_bytes(w(4)),
            status: u32::from_be_bytes(w(8)),
            counts: std::array::from_fn(|i| i32::from_be_bytes(w(12 + 4 * i))),
        })
    }
}

/// The sensor's calibration: counts per N and per N m.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Scale {
    /// Counts per N (`cfgcpf`).
    pub counts_per_force: f64,
    /// Counts per N m (`cfgcpt`).
    pub counts_per_torque: f64,
}

impl Default for Scale {
    /// 1 000 000 counts per N and per N m.
    fn default() -> Self {
        Self { counts_per_force: 1e6, counts_per_torque: 1e6 }
    }
}

impl Scale {
    /// Checked: both finite and positive.
    pub fn new(counts_per_force: f64, counts_per_torque: f64) -> Result<Self, ConfigError> {
        for (name, v) in [("counts_per_force", counts_per_force), ("counts_per_torque", counts_per_torque)] {
            if !(v.is_finite() && v > 0.0) {
                return Err(ConfigError::new(name, &v.to_string(), "a finite number > 0 (the sensor's calibration)"));
            }
        }
        Ok(Self { counts_per_force, counts_per_torque })
    }

    /// Fx Fy Fz (N) Tx Ty Tz (N m) of `counts`.
    pub fn wrench(&self, counts: &[i32; 6]) -> [f64; 6] {
        std::array::from_fn(|i| {
            let per = if i < 3 { self.counts_per_force } else { self.counts_per_torque };
            f64::from(counts[i]) / per
        })
    }

    /// The counts of `wrench`, rounded and saturated at the `i32` range.
    pub fn counts(&self, wrench: &[f64; 6]) -> [i32; 6] {
        std::array::from_fn(|i| {
            let per = if i < 3 { self.counts_per_force } else { self.counts_per_torque };
            let c = (wrench[i] * per).round();
            if c.is_nan() { 0 } else { c.clamp(f64::from(i32::MIN), f64::from(i32::MAX)) as i32 }
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn the_documented_layout() {
        let r = Record { rdt_sequence: 1, ft_sequence: 0x0102_0304, status: 0x8000_0000, counts: [-1, 2, 0, 0, 0, 7] };
        let b = r.encode();
        assert_eq!(&b[0..12], &[0, 0, 0, 1, 1, 2, 3, 4, 0x80, 0, 0, 0]);
        assert_eq!(&b[12..16], &[0xff; 4]);
        assert_eq!(&b[32..36], &[0, 0, 0, 7]);
        assert_eq!(Request { command: Command::StartRealtime, count: 0 }.encode(), [0x12, 0x34, 0, 2, 0, 0, 0, 0]);
    }

    #[test]
    fn counts_per_unit() {
        let s = Scale::new(1e6, 1e3).unwrap();
        assert_eq!(s.wrench(&[70_000_000, 0, -500_000, 2_000, 0, 0]), [70.0, 0.0, -0.5, 2.0, 0.0, 0.0]);
        assert!(Scale::new(0.0, 1.0).is_err());
        assert!(Scale::new(1.0, f64::NAN).is_err());
    }

    proptest! {
        #[test]
        fn records_round_trip(a in any::<u32>(), b in any::<u32>(), s in any::<u32>(), c in any::<[i32; 6]>()) {
            let r = Record { rdt_sequence: a, ft_sequence: b, status: s, counts: c };
            prop_assert_eq!(Record::decode(&r.encode()), Ok(r));
        }

        #[test]
        fn requests_round_trip(code in prop::sample::select(vec![0u16, 2, 3, 0x41, 0x42]), count in any::<u32>()) {
            let r = Request { command: Command::from_code(code).unwrap(), count };
            prop_assert_eq!(Request::decode(&r.encode()), Ok(r));
        }

        #[test]
        fn arbitrary_bytes_never_panic(bytes in prop::collection::vec(any::<u8>(), 0..80)) {
            let r = Record::decode(&bytes);
            prop_assert_eq!(r.is_ok(), bytes.len() == RECORD_LEN);
            let _ = Request::decode(&bytes);
        }

        #[test]
        fn wrench_counts_round_trip(w in prop::array::uniform6(-2000.0..2000.0f64)) {
            let s = Scale::default();
            let back = s.wrench(&s.counts(&w));
            for i in 0..6 { prop_assert!((back[i] - w[i]).abs() <= 0.5 / 1e6); }
        }
    }
}
