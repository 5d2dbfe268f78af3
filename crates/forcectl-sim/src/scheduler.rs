//! Multi-rate scheduler of the split robot controller (Nemec & Zlajpah 1994 §3) on
//! integer time.
//!
//! Three clocks run on one time axis counted in integer nanoseconds from 0:
//! the plant's fine step `h` (e.g. 100 µs), the axis CPU every 1.6 ms and the
//! main CPU every 10 ms. Every time is an exact integer multiple of its
//! period (`k · period`, reached by integer additions, no floating point
//! anywhere), so there is no drift however long the run: after 10 h the main
//! CPU has run exactly 3 600 000 times, at exactly `k · 10 ms`.
//!
//! The scheduler yields, in time order, every instant at which a CPU runs
//! ([`Tick`]): which CPUs run at that instant, and how many fine plant steps
//! follow before the next such instant. The plant runs at every fine step,
//! so it is not listed instant by instant: between two ticks at `t₁ < t₂`
//! the plant makes `(t₂ − t₁)/h` steps, at `t₁, t₁ + h, …`.
//!
//! # Order inside one instant
//!
//! At an instant `t`: **main CPU, then axis CPU, then the plant**.
//! - Both CPUs sample the plant's state at `t` before the plant moves on,
//!   so what they measure is the state at `t` (a sampler reads the
//!   signal at the sampling instant).
//! - Main before axis: at a common instant (every 40 ms with the defaults)
//!   the main CPU's new set-point is written into the shared memory before
//!   the axis CPU reads it. Whether the axis CPU *uses* that set-point at
//!   once or later is the exchange delay of the timing model (the core's
//!   delay line), not an accident of the order of calls.
//! - The plant last: it integrates from `t` to `t + h` with the commands
//!   computed at `t` held (the zero-order hold of the D/A converters).

use forcectl::validate::Check;
use forcectl::{ConfigError, Rule};

const CHECK: Check = Check::new("Scheduler");

/// Periods of the three clocks, in nanoseconds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SchedulerConfig {
    /// Fine plant step `h` (> 0); must divide both CPU periods.
    pub plant_step_ns: u64,
    /// Axis-CPU period (Nemec & Zlajpah 1994: 1.6 ms).
    pub axis_period_ns: u64,
    /// Main-CPU period (Nemec & Zlajpah 1994: `T_s` = 10 ms).
    pub main_period_ns: u64,
}

impl SchedulerConfig {
    /// Nemec & Zlajpah's controller: plant at 100 µs, axis CPU at 1.6 ms, main CPU at 10 ms.
    pub const fn riko106() -> Self {
        Self { plant_step_ns: 100_000, axis_period_ns: 1_600_000, main_period_ns: 10_000_000 }
    }
}

impl Default for SchedulerConfig {
    fn default() -> Self {
        Self::riko106()
    }
}

/// One instant at which at least one CPU runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Tick {
    /// Time of the instant, ns since the start.
    pub time_ns: u64,
    /// The main CPU runs (first).
    pub main: bool,
    /// The axis CPU runs (after the main CPU).
    pub axis: bool,
    /// Fine plant steps from this instant to the next tick (≥ 1); the plant
    /// runs last at this instant.
    pub plant_steps: u64,
}

/// The scheduler: an endless iterator of [`Tick`]s (take what you need, e.g.
/// with `take_while`).
///
/// ```
/// use forcectl_sim::scheduler::{Scheduler, SchedulerConfig};
/// let s = Scheduler::new(SchedulerConfig::riko106()).unwrap();
/// let t: Vec<_> = s.take(3).map(|t| (t.time_ns, t.main, t.axis, t.plant_steps)).collect();
/// assert_eq!(t, [(0, true, true, 16), (1_600_000, false, true, 16), (3_200_000, false, true, 16)]);
/// ```
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Scheduler {
    cfg: SchedulerConfig,
    next_main: u64,
    next_axis: u64,
}

impl Scheduler {
    /// Validates: every period > 0, and the plant step divides both CPU
    /// periods (field named, [`Rule::MultipleOf`]`("plant_step_ns")`).
    pub fn new(cfg: SchedulerConfig) -> Result<Self, ConfigError> {
        CHECK.positive("plant_step_ns", cfg.plant_step_ns as f64)?;
        CHECK.positive("axis_period_ns", cfg.axis_period_ns as f64)?;
        CHECK.positive("main_period_ns", cfg.main_period_ns as f64)?;
        if !cfg.axis_period_ns.is_multiple_of(cfg.plant_step_ns) {
            return Err(CHECK.error("axis_period_ns", cfg.axis_period_ns as f64, Rule::MultipleOf("plant_step_ns")));
        }
        if !cfg.main_period_ns.is_multiple_of(cfg.plant_step_ns) {
            return Err(CHECK.error("main_period_ns", cfg.main_period_ns as f64, Rule::MultipleOf("plant_step_ns")));
        }
        Ok(Self { cfg, next_main: 0, next_axis: 0 })
    }

    /// The configuration.
    pub fn config(&self) -> &SchedulerConfig {
        &self.cfg
    }
}

impl Iterator for Scheduler {
    type Item = Tick;

    fn next(&mut self) -> Option<Tick> {
        let t = self.next_main.min(self.next_axis);
        let main = self.next_main == t;
        let axis = self.next_axis == t;
        // Exact integer times: k · period, advanced by one period at a time.
        if main {
            self.next_main = self.next_main.checked_add(self.cfg.main_period_ns)?;
        }
        if axis {
            self.next_axis = self.next_axis.checked_add(self.cfg.axis_period_ns)?;
        }
        let next = self.next_main.min(self.next_axis);
        Some(Tick { time_ns: t, main, axis, plant_steps: (next - t) / self.cfg.plant_step_ns })
    }
}
