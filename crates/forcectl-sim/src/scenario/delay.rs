//! The effective force-loop delay of the split timing (Nemec & Zlajpah 1994 §3), measured
//! on the core's [`AxisLink`] under the [scheduler](crate::scheduler).
//!
//! Nemec & Zlajpah 1994: "Due to the interpolation algorithm and data exchange between the
//! main and the axis CPU a delay of 0.02 s appears in the force feedback
//! loop." Two measurements, both at the axis CPU's own ticks:
//!
//! - **step**: the main CPU's set-point steps by 1 rad at a main tick `t_s`;
//!   the delay is the time from `t_s` to the first axis tick at which the
//!   axis set-point has reached the new value. The axis set-point reaches it
//!   at `t_s + (d + 1) T_m` ([`TimingConfig::loop_delay_ns`]); the first
//!   axis tick at or after that instant sees it, so the measured delay lies
//!   in `[(d + 1) T_m, (d + 1) T_m + T_axis)`. The 10 ms and 1.6 ms clocks
//!   realign every 40 ms, so the step is made at each main tick of one
//!   realignment period and every phase is reported.
//! - **ramp**: the main set-point is a ramp of 1 rad/s; once the first
//!   segments are played, the axis set-point at every axis tick equals the
//!   main set-point of `lag` earlier; `lag` is measured at every axis tick.

use forcectl::ConfigError;
use forcectl::timing::{AxisLink, AxisLinkConfig, KnotVelocity, SetPoint, TimingConfig};
use nalgebra::Vector1;

use super::step::EXCHANGE_CAPACITY;
use crate::scheduler::{Scheduler, SchedulerConfig};
use crate::trace::Trace;

/// Trace columns of [`DelayMeasurement::trace`].
pub const DELAY_COLUMNS: [&str; 4] = ["time_s", "main_setpoint_rad", "axis_setpoint_rad", "axis_tick"];

/// The delay of one step.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct StepDelay {
    /// Main tick of the step, ns.
    pub step_at_ns: u64,
    /// First axis tick at which the axis set-point has reached the step, ns.
    pub reached_at_ns: u64,
}

impl StepDelay {
    /// `reached_at_ns − step_at_ns`.
    pub const fn delay_ns(&self) -> u64 {
        self.reached_at_ns - self.step_at_ns
    }
}

/// The measured delays of one timing configuration.
#[derive(Clone, Debug, PartialEq)]
pub struct DelayMeasurement {
    /// The timing measured.
    pub timing: TimingConfig,
    /// The delay the configuration implies, `(d + 1) T_m`, ns.
    pub nominal_ns: u64,
    /// One step per main tick of a realignment period (at most 64).
    pub steps: Vec<StepDelay>,
    /// Mean lag of the axis set-point behind a 1 rad/s ramp, ns.
    pub ramp_lag_ns: f64,
    /// Largest deviation of the ramp lag from its mean over the axis ticks, ns.
    pub ramp_lag_spread_ns: f64,
    /// The first step's run: the main and axis set-points at every tick.
    pub trace: Trace,
}

impl DelayMeasurement {
    /// The smallest and largest step delay, ns.
    pub fn step_range_ns(&self) -> (u64, u64) {
        let d = self.steps.iter().map(StepDelay::delay_ns);
        (d.clone().min().unwrap_or(0), d.max().unwrap_or(0))
    }
}

fn gcd(a: u64, b: u64) -> u64 {
    if b == 0 { a } else { gcd(b, a % b) }
}

/// Runs the main → axis exchange for `duration_ns` with the main set-point
/// `setpoint(t)` and calls `axis(t, main, axis)` at every axis tick.
fn run(
    cfg: AxisLinkConfig,
    duration_ns: u64,
    setpoint: impl Fn(u64) -> f64,
    mut record: impl FnMut(u64, f64, f64, bool),
) -> Result<(), ConfigError> {
    let t = cfg.timing;
    let step = gcd(t.main_period_ns, t.axis_period_ns);
    let sched = Scheduler::new(SchedulerConfig {
        plant_step_ns: step,
        axis_period_ns: t.axis_period_ns,
        main_period_ns: t.main_period_ns,
    })?;
    let mut link = AxisLink::<f64, 1, EXCHANGE_CAPACITY>::new(cfg)?;
    link.reset(0, &Vector1::new(setpoint(0)));
    let mut main = setpoint(0);
    for tick in sched.take_while(|k| k.time_ns < duration_ns) {
        if tick.main {
            main = setpoint(tick.time_ns);
            link.main_tick(tick.time_ns, &SetPoint::at_rest(Vector1::new(main)));
        }
        let axis = link.axis_tick(tick.time_ns).position[0];
        record(tick.time_ns, main, axis, tick.axis);
    }
    Ok(())
}

/// Measures the loop delay of `timing` with knot velocities `velocity`.
///
/// Errors: those of [`AxisLink::new`] (block `"TimingConfig"`: periods,
/// exchange delay at most [`EXCHANGE_CAPACITY`]) and of the
/// [`Scheduler`].
///
/// ```
/// use forcectl::timing::{KnotVelocity, TimingConfig};
/// use forcectl_sim::scenario::delay::measure_delay;
/// let m = measure_delay(TimingConfig::default(), KnotVelocity::Backward1).unwrap();
/// assert_eq!(m.nominal_ns, 20_000_000);
/// let (lo, hi) = m.step_range_ns();
/// assert!(lo >= 20_000_000 && hi < 21_600_000);
/// assert!((m.ramp_lag_ns - 20e6).abs() < 1.0);
/// ```
pub fn measure_delay(timing: TimingConfig, velocity: KnotVelocity) -> Result<DelayMeasurement, ConfigError> {
    let cfg = AxisLinkConfig { timing, velocity };
    timing.validate(EXCHANGE_CAPACITY)?;
    let nominal_ns = timing.loop_delay_ns();
    let period = timing.realignment_ns().unwrap_or(timing.main_period_ns);
    let phases = (period / timing.main_period_ns).clamp(1, 64);
    // Settle first: steps start after one realignment period and two loop delays.
    let start = (period + 2 * nominal_ns).div_ceil(timing.main_period_ns) * timing.main_period_ns;
    let mut steps = Vec::new();
    let mut trace = Trace::new(&DELAY_COLUMNS);
    for k in 0..phases {
        let t_s = start + k * timing.main_period_ns;
        let duration = t_s + nominal_ns + 2 * timing.main_period_ns + timing.axis_period_ns;
        let mut reached = None;
        run(
            cfg,
            duration,
            |t| if t >= t_s { 1.0 } else { 0.0 },
            |t, main, axis, is_axis| {
                if k == 0 {
                    trace.push(&[t as f64 * 1e-9, main, axis, if is_axis { 1.0 } else { 0.0 }]);
                }
                if is_axis && t >= t_s && reached.is_none() && axis >= 1.0 - 1e-12 {
                    reached = Some(t);
                }
            },
        )?;
        // The run lasts past t_s + nominal + one axis period: always reached.
        steps.push(StepDelay { step_at_ns: t_s, reached_at_ns: reached.unwrap_or(duration) });
    }
    let mut lags = Vec::new();
    let warm = 2 * nominal_ns + 2 * timing.main_period_ns;
    run(
        cfg,
        warm + period * 4,
        |t| t as f64 * 1e-9,
        |t, _, axis, is_axis| {
            if is_axis && t >= warm {
                lags.push(t as f64 - axis * 1e9);
            }
        },
    )?;
    let ramp_lag_ns = lags.iter().sum::<f64>() / lags.len().max(1) as f64;
    let ramp_lag_spread_ns = lags.iter().map(|l| (l - ramp_lag_ns).abs()).fold(0.0, f64::max);
    Ok(DelayMeasurement { timing, nominal_ns, steps, ramp_lag_ns, ramp_lag_spread_ns, trace })
}
