//! A watchdog on the main loop's timing: a main tick that comes late (an
//! overrun of the loop) or early.

use core::fmt;

use crate::error::{ConfigError, Rule};
use crate::validate::Check;

const CHECK: Check = Check::new("TickMonitor");

/// Configuration of a [`TickMonitor`]. Integer nanoseconds, as all of the
/// [timing](super).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TickMonitorConfig {
    /// The nominal main period `T_m` in ns (Nemec & Zlajpah 1994: 10 ms), `> 0`.
    pub period_ns: u64,
    /// The jitter accepted either side of `T_m`, in ns, `< period_ns`.
    pub tolerance_ns: u64,
}

impl TickMonitorConfig {
    /// Nemec & Zlajpah's main period (10 ms) with `tolerance_ns` of accepted jitter.
    pub const fn main_10ms(tolerance_ns: u64) -> Self {
        Self { period_ns: 10_000_000, tolerance_ns }
    }
}

/// A main tick whose interval from the previous one left
/// `T_m ± tolerance`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum TickFault {
    /// The tick came more than `tolerance` after its due time: the loop
    /// overran (the previous tick's work took too long, or the task was
    /// pre-empted). `interval_ns / period_ns − 1` whole ticks were skipped.
    Late {
        /// Time since the previous tick, ns.
        interval_ns: u64,
    },
    /// The tick came more than `tolerance` before its due time (a loop
    /// catching up after an overrun, or a clock that did not advance: a
    /// timestamp at or before the previous one gives `interval_ns = 0`).
    Early {
        /// Time since the previous tick, ns (0 if the clock went backwards).
        interval_ns: u64,
    },
}

impl TickFault {
    /// The interval since the previous tick, ns.
    pub const fn interval_ns(&self) -> u64 {
        match *self {
            TickFault::Late { interval_ns } | TickFault::Early { interval_ns } => interval_ns,
        }
    }
}

impl fmt::Display for TickFault {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            TickFault::Late { interval_ns } => write!(f, "main tick late: {interval_ns} ns since the previous one"),
            TickFault::Early { interval_ns } => write!(f, "main tick early: {interval_ns} ns since the previous one"),
        }
    }
}

impl core::error::Error for TickFault {}

/// Checks the timestamps of the main ticks: call [`tick`](Self::tick) at
/// the start of every main tick with the time the tick actually started
/// (the caller's clock, ns). With `Δ` the time since the previous tick:
///
/// ```text
/// Δ > T_m + tolerance   ->  TickFault::Late  { interval_ns: Δ }   (overrun)
/// Δ < T_m − tolerance   ->  TickFault::Early { interval_ns: Δ }
/// otherwise             ->  None
/// ```
///
/// The fault is reported on the late (or early) tick itself, so an overrun
/// is flagged on the first tick after it. The first tick after
/// construction or [`reset`](Self::reset) has nothing to compare with and
/// is never a fault. The monitor judges intervals, not a fixed schedule: a
/// loop whose phase slipped once and then runs at `T_m` again is flagged
/// once; a loop that catches up after an overrun (the next tick on its
/// original schedule) is flagged `Early` on the catching-up tick too.
///
/// What the controller does is the caller's decision, and the
/// [`ForceController`](crate::ForceController) needs none: a late tick is
/// an ordinary tick on a fresh sample (the law runs, its step is bounded by
/// the guard per tick, so a late tick commands *less* speed, never more);
/// the axis side was starved meanwhile and held the last set-point
/// ([`AxisLink::starved_ns`](super::AxisLink::starved_ns)). An early tick
/// lets the guard's per-tick step happen in less time than `T_m`: a caller
/// that must bound the speed strictly holds the command on it.
///
/// ```
/// use forcectl::timing::{TickFault, TickMonitor, TickMonitorConfig};
/// let ms = 1_000_000u64;
/// let mut m = TickMonitor::new(TickMonitorConfig::main_10ms(ms)).unwrap();
/// assert_eq!(m.tick(0), None);
/// assert_eq!(m.tick(10 * ms + 500_000), None); // 0.5 ms of jitter
/// // The tick due at 20 ms starts at 26 ms: an overrun of 5.5 ms.
/// assert_eq!(m.tick(26 * ms), Some(TickFault::Late { interval_ns: 15_500_000 }));
/// // Back on the original schedule: the catching-up tick is early.
/// assert_eq!(m.tick(30 * ms), Some(TickFault::Early { interval_ns: 4 * ms }));
/// assert_eq!(m.tick(40 * ms), None);
/// ```
#[derive(Clone, Copy, Debug)]
pub struct TickMonitor {
    period_ns: u64,
    tolerance_ns: u64,
    last: Option<u64>,
}

impl TickMonitor {
    /// Validates the configuration (`period_ns > 0`, `tolerance_ns <
    /// period_ns`); no tick seen yet.
    pub fn new(cfg: TickMonitorConfig) -> Result<Self, ConfigError> {
        CHECK.positive("period_ns", cfg.period_ns as f64)?;
        if cfg.tolerance_ns >= cfg.period_ns {
            return Err(CHECK.error("tolerance_ns", cfg.tolerance_ns as f64, Rule::BelowField("period_ns")));
        }
        Ok(Self { period_ns: cfg.period_ns, tolerance_ns: cfg.tolerance_ns, last: None })
    }

    /// A main tick that started at `t_ns`: its timing fault, if any.
    #[inline]
    pub fn tick(&mut self, t_ns: u64) -> Option<TickFault> {
        let last = self.last.replace(t_ns)?;
        let interval_ns = t_ns.saturating_sub(last);
        // tolerance < period, so neither bound wraps below zero; the upper
        // one saturates for periods near u64::MAX.
        if interval_ns > self.period_ns.saturating_add(self.tolerance_ns) {
            Some(TickFault::Late { interval_ns })
        } else if interval_ns < self.period_ns - self.tolerance_ns {
            Some(TickFault::Early { interval_ns })
        } else {
            None
        }
    }

    /// Forgets the previous tick (e.g. when the loop is restarted): the next
    /// tick is not judged.
    pub fn reset(&mut self) {
        self.last = None;
    }

    /// The start of the previous tick, ns (`None` before the first).
    pub const fn last_tick_ns(&self) -> Option<u64> {
        self.last
    }

    /// The configuration in force.
    pub const fn config(&self) -> TickMonitorConfig {
        TickMonitorConfig { period_ns: self.period_ns, tolerance_ns: self.tolerance_ns }
    }
}
