//! # forcectl-link: the seam between the core's main tick and a robot
//!
//! Position-controlled robots take corrections from an external computer at
//! their own period. This crate speaks their protocols and the force
//! sensor's:
//!
//! - [`rsi`]: KUKA RobotSensorInterface, XML over UDP, 4 or 12 ms;
//! - [`egm`]: ABB Externally Guided Motion, protobuf over UDP, 4 ms;
//! - [`netft`]: the ATI Net F/T's RDT stream, UDP port 49152.
//!
//! [`posture`] keeps the corrections inside the arm's joint limits and away
//! from singular poses, from its URDF.
//!
//! The driver loop and the robot emulators build on these codecs.

pub mod egm;
pub mod emulate;
pub mod link;
pub mod netft;
pub mod pose;
pub mod posture;
pub mod rsi;
pub mod stats;
pub mod transport;

/// A packet that could not be read (or written).
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
pub enum DecodeError {
    /// Not the protocol's syntax.
    #[error("malformed packet: {0}")]
    Malformed(&'static str),
    /// A required field is absent.
    #[error("missing field {0}")]
    Missing(&'static str),
    /// A field with a value out of its range or not a number.
    #[error("bad value in {0}")]
    Field(&'static str),
    /// Longer than the decoder accepts.
    #[error("packet of {len} bytes, more than {max}")]
    TooLong {
        /// Bytes.
        len: usize,
        /// The limit.
        max: usize,
    },
    /// Not the fixed length.
    #[error("packet of {len} bytes, expected {expected}")]
    Length {
        /// Bytes.
        len: usize,
        /// Expected.
        expected: usize,
    },
}

/// A configuration value refused, with the field, the value and what is
/// expected.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{field} = {value}: expected {expected}")]
pub struct ConfigError {
    /// The field.
    pub field: &'static str,
    /// The value given.
    pub value: String,
    /// What it must be.
    pub expected: &'static str,
}

impl ConfigError {
    /// `field` = `value` refused; `expected` says what it must be.
    pub fn new(field: &'static str, value: &str, expected: &'static str) -> Self {
        Self { field, value: value.to_owned(), expected }
    }
}
