//! The periods of the two CPUs and the exchange delay between them.

use crate::error::{ConfigError, Rule};
use crate::validate::Check;

const CHECK: Check = Check::new("TimingConfig");

/// The split-controller timing of Nemec & Zlajpah 1994 §3: the main CPU (force loop,
/// trajectory generation) every [`main_period_ns`](Self::main_period_ns), the
/// axis CPU (position loop, interpolation) every
/// [`axis_period_ns`](Self::axis_period_ns), and the set-point exchange
/// between them delayed by [`exchange_delay`](Self::exchange_delay) main
/// ticks. All times are integer nanoseconds.
///
/// ```
/// use forcectl::timing::TimingConfig;
/// let t = TimingConfig::default();
/// assert_eq!((t.main_period_ns, t.axis_period_ns, t.exchange_delay), (10_000_000, 1_600_000, 1));
/// assert_eq!(t.loop_delay_ns(), 20_000_000); // Nemec & Zlajpah 1994 §3: 0.02 s
/// assert_eq!(t.realignment_ns(), Some(40_000_000));
/// assert!(t.validate(4).is_ok());
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TimingConfig {
    /// Main-CPU period `T_m` in ns (Nemec & Zlajpah 1994: 0.01 s). Also the duration of one
    /// interpolation segment.
    pub main_period_ns: u64,
    /// Axis-CPU period in ns (Nemec & Zlajpah 1994: 0.0016 s); must be below the main
    /// period. Need not divide it.
    pub axis_period_ns: u64,
    /// Main ticks a set-point spends in the exchange before the axis CPU uses
    /// it (Nemec & Zlajpah 1994: 1, the shared-memory hand-over).
    pub exchange_delay: usize,
}

impl Default for TimingConfig {
    /// Nemec & Zlajpah 1994 §3: 10 ms main period, 1.6 ms axis period, one main tick of
    /// exchange delay.
    fn default() -> Self {
        Self { main_period_ns: 10_000_000, axis_period_ns: 1_600_000, exchange_delay: 1 }
    }
}

impl TimingConfig {
    /// Checks the configuration for an exchange of `capacity` set-points
    /// (the `CAP` of the [`DelayLine`](super::DelayLine) that will carry it):
    /// both periods non-zero, the axis period below the main period, the
    /// exchange delay at most `capacity`.
    pub fn validate(&self, capacity: usize) -> Result<(), ConfigError> {
        CHECK.positive("main_period_ns", self.main_period_ns as f64)?;
        CHECK.positive("axis_period_ns", self.axis_period_ns as f64)?;
        if self.axis_period_ns >= self.main_period_ns {
            return Err(CHECK.error("axis_period_ns", self.axis_period_ns as f64, Rule::BelowField("main_period_ns")));
        }
        if self.exchange_delay > capacity {
            return Err(CHECK.error("exchange_delay", self.exchange_delay as f64, Rule::AtMost(capacity as f64)));
        }
        Ok(())
    }

    /// The effective delay of the force loop in ns: the exchange delay plus
    /// one main period of interpolation, `(d + 1) T_m` (Nemec & Zlajpah 1994 §3: 20 ms with
    /// the defaults). Saturates at `u64::MAX`.
    pub const fn loop_delay_ns(&self) -> u64 {
        (self.exchange_delay as u64).saturating_add(1).saturating_mul(self.main_period_ns)
    }

    /// The time after which main and axis ticks coincide again, the least
    /// common multiple of the two periods (40 ms with the defaults), or
    /// `None` if a period is zero or the multiple overflows `u64`.
    pub const fn realignment_ns(&self) -> Option<u64> {
        let (a, b) = (self.main_period_ns, self.axis_period_ns);
        if a == 0 || b == 0 {
            return None;
        }
        // Euclid: at most ~93 iterations for u64 operands.
        let (mut x, mut y) = (a, b);
        while y != 0 {
            let r = x % y;
            x = y;
            y = r;
        }
        (a / x).checked_mul(b)
    }
}
