//! The split main-CPU / axis-CPU timing of Nemec & Zlajpah 1994 §3.
//!
//! On the RIKO 106 the force loop runs on the main CPU every 10 ms; the
//! set-point travels to the axis CPU through shared VME memory; the axis CPU
//! runs the position loop every 1.6 ms and generates its set-points "by
//! polynomial interpolation" between the main-loop set-points. Interpolation
//! and exchange together put 20 ms of delay into the force loop (Nemec & Zlajpah 1994 §3).
//! The pieces, each usable alone:
//!
//! - [`TimingConfig`]: the two periods and the exchange delay, with the
//!   resulting loop delay ([`TimingConfig::loop_delay_ns`]);
//! - [`DelayLine`]: the fixed-capacity main → axis exchange;
//! - [`Interpolator`]: the axis-CPU cubic (Hermite) interpolation, evaluated at
//!   arbitrary times;
//! - [`AxisLink`]: the three composed as on the robot, with the axis
//!   side's starvation ([`AxisLink::starved_ns`]: a set-point lost or late);
//! - [`TickMonitor`]: the main loop's watchdog (a tick late or early).
//!
//! # Time base
//!
//! Time is an integer count of nanoseconds (`u64`) everywhere: a tick of
//! either CPU is an exact integer, so hours of simulated time never drift and
//! the two clocks realign exactly (10 ms and 1.6 ms every 40 ms,
//! [`TimingConfig::realignment_ns`]). Only the position of an evaluation
//! time inside its segment, a difference of at most one main period, is ever
//! converted to the scalar `T`; `u64` nanoseconds last 584 years.
//!
//! # Delay semantics
//!
//! A set-point computed by the main CPU at main tick `k` (time `k T_m`) is
//! pushed into the delay line; it leaves the line `d` main ticks later
//! (`d` = [`TimingConfig::exchange_delay`]), when it becomes the end knot of
//! the next interpolation segment, played over one main period. The axis
//! set-point therefore reaches it at `(k + d + 1) T_m`: the loop delay is
//! `(d + 1) T_m`, 20 ms with the defaults (d = 1, T_m = 10 ms). For a ramp the
//! axis set-point is the main set-point shifted by exactly this delay.

mod config;
mod delay;
mod interp;
mod link;
mod monitor;

pub use config::TimingConfig;
pub use delay::{DelayLine, DelayLineConfig};
pub use interp::{Interpolator, InterpolatorConfig, KnotVelocity, SetPoint};
pub use link::{AxisLink, AxisLinkConfig};
pub use monitor::{TickFault, TickMonitor, TickMonitorConfig};
