//! Nemec & Zlajpah 1994 §3: "Due to the interpolation algorithm and data exchange between
//! the main and the axis CPU a delay of 0.02 s appears in the force feedback
//! loop." Measured on the core's AxisLink at the axis CPU's ticks: a
//! main-loop set-point step is reached 20 ms later within one 1.6 ms axis
//! tick, a ramp is followed exactly 20 ms late, and both follow the
//! configuration.

use forcectl::timing::{KnotVelocity, TimingConfig};
use forcectl_sim::scenario::delay::measure_delay;

const MS: u64 = 1_000_000;

#[test]
fn default_split_timing_delays_the_loop_by_20_ms() {
    let m = measure_delay(TimingConfig::default(), KnotVelocity::Backward1).unwrap();
    let (lo, hi) = m.step_range_ns();
    // Within one axis tick: the step is seen at the first axis tick at or
    // after 20 ms, over the four phases of the 40 ms realignment.
    assert_eq!(m.steps.len(), 4);
    assert!(lo >= 20 * MS && hi < 20 * MS + 1_600_000, "{lo}..{hi} ns");
    assert!((m.ramp_lag_ns - 20e6).abs() < 1.0, "ramp lag {} ns", m.ramp_lag_ns);
}

#[test]
fn the_delay_follows_the_configuration() {
    for (main, axis, exchange) in [(10 * MS, 1_600_000, 2usize), (10 * MS, 1_600_000, 0), (8 * MS, 2 * MS, 1)] {
        let timing = TimingConfig { main_period_ns: main, axis_period_ns: axis, exchange_delay: exchange };
        let m = measure_delay(timing, KnotVelocity::Backward1).unwrap();
        let want = (exchange as u64 + 1) * main;
        let (lo, hi) = m.step_range_ns();
        assert!(lo >= want && hi < want + axis, "{timing:?}: {lo}..{hi} ns, want {want}");
        assert!((m.ramp_lag_ns - want as f64).abs() < 1.0, "{timing:?}: ramp lag {}", m.ramp_lag_ns);
    }
}
