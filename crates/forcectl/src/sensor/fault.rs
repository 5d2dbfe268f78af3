//! What can be wrong with one sensor sample.

use core::fmt;

/// A fault the [`Conditioner`](crate::sensor::Conditioner) (or the
/// [`CrossCheck`](crate::sensor::CrossCheck)) found in a sensor sample,
/// naming the channel (0-based) where it was found.
///
/// A faulted sample never reaches a force law: the conditioner holds its last
/// good output and reports the fault, and the caller decides whether to stop.
///
/// ```
/// use forcectl::sensor::SensorFault;
/// let f = SensorFault::Stuck { channel: 2 };
/// assert_eq!(f.channel(), 2);
/// assert_eq!(f.to_string(), "sensor channel 2 is stuck (identical readings)");
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum SensorFault {
    /// The reading is NaN or infinite (or, after bias and tool-gravity
    /// compensation, the conditioned value is).
    NotFinite {
        /// 0-based channel index.
        channel: usize,
    },
    /// `|reading|` exceeds the channel's measuring range.
    OutOfRange {
        /// 0-based channel index.
        channel: usize,
    },
    /// The channel has returned the identical value for the configured
    /// number of consecutive samples: a frozen converter or a dead link.
    Stuck {
        /// 0-based channel index.
        channel: usize,
    },
    /// The sample is not new: its sequence number is the one of the previous
    /// sample ([`Conditioner::step_sequenced`](crate::sensor::Conditioner::step_sequenced)).
    /// The sensor delivered nothing since the last tick (a dropout of the
    /// link or the driver) and the reading is the old one again. Every
    /// channel is stale; as for any fault found on several channels, the
    /// first one, 0, is named.
    Stale {
        /// 0-based channel index (always 0: the whole sample is stale).
        channel: usize,
    },
    /// The channel disagrees with an independent estimate of the same force
    /// beyond the tolerance ([`CrossCheck`](crate::sensor::CrossCheck)): a
    /// drifting bias or gain, which no check of the signal alone can see.
    Inconsistent {
        /// 0-based channel index.
        channel: usize,
    },
}

impl SensorFault {
    /// The 0-based channel the fault was found on.
    pub const fn channel(&self) -> usize {
        match *self {
            SensorFault::NotFinite { channel }
            | SensorFault::OutOfRange { channel }
            | SensorFault::Stuck { channel }
            | SensorFault::Stale { channel }
            | SensorFault::Inconsistent { channel } => channel,
        }
    }
}

impl fmt::Display for SensorFault {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SensorFault::NotFinite { channel } => write!(f, "sensor channel {channel} is not finite"),
            SensorFault::OutOfRange { channel } => write!(f, "sensor channel {channel} is out of range"),
            SensorFault::Stuck { channel } => write!(f, "sensor channel {channel} is stuck (identical readings)"),
            SensorFault::Stale { .. } => f.write_str("sensor sample is stale (no new sample since the last one)"),
            SensorFault::Inconsistent { channel } => {
                write!(f, "sensor channel {channel} disagrees with the independent force estimate")
            }
        }
    }
}

impl core::error::Error for SensorFault {}
