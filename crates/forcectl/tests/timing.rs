//! The split timing of Nemec & Zlajpah 1994 §3 on integer time: the 20 ms loop delay
//! measured on simulated main (10 ms) and axis (1.6 ms) ticks, the delay
//! line, and the interpolator's exactness and continuity.

mod common;

use common::SplitMix64;
use forcectl::timing::{
    AxisLink, AxisLinkConfig, DelayLine, DelayLineConfig, Interpolator, InterpolatorConfig, KnotVelocity, SetPoint,
    TimingConfig,
};
use forcectl::{ConfigError, Rule, Scalar};
use nalgebra::{SVector, Vector1, Vector2};
use proptest::prelude::*;

const MS: u64 = 1_000_000;

/// Runs main ticks at `k main_period` and axis ticks at `j axis_period`, both
/// from `t0`, in time order up to `t0 + duration` (a main tick first when both
/// fall on the same instant, as a hand-over precedes the read). `main(k)` is
/// the set-point of main tick `k`. Returns every axis tick's time (relative
/// to `t0`) and set-point.
fn simulate<T: Scalar, const N: usize>(
    cfg: AxisLinkConfig,
    t0: u64,
    duration: u64,
    mut main: impl FnMut(u64) -> SetPoint<T, N>,
) -> Vec<(u64, SetPoint<T, N>)> {
    let mut link = AxisLink::<T, N, 8>::new(cfg).unwrap();
    link.reset(t0, &main(0).position);
    let (tm, ta) = (cfg.timing.main_period_ns, cfg.timing.axis_period_ns);
    let (mut k, mut j) = (0u64, 0u64);
    let mut out = Vec::new();
    loop {
        let (next_main, next_axis) = (k * tm, j * ta);
        if next_main.min(next_axis) > duration {
            return out;
        }
        if next_main <= next_axis {
            link.main_tick(t0 + next_main, &main(k));
            k += 1;
        } else {
            out.push((next_axis, link.axis_tick(t0 + next_axis)));
            j += 1;
        }
    }
}

/// The delay from a unit step of the main set-point at main tick `step_tick`
/// to the first axis tick whose set-point has reached it.
fn measured_step_delay(cfg: AxisLinkConfig, step_tick: u64) -> u64 {
    let t_step = step_tick * cfg.timing.main_period_ns;
    let trace = simulate::<f64, 1>(cfg, 0, t_step + 10 * cfg.timing.loop_delay_ns(), |k| {
        SetPoint::at_rest(Vector1::new(if k >= step_tick { 1.0 } else { 0.0 }))
    });
    // Nothing moves before the delayed set-point starts its segment.
    let segment_start = t_step + cfg.timing.loop_delay_ns() - cfg.timing.main_period_ns;
    for (t, s) in &trace {
        if *t <= segment_start {
            assert_eq!(s.position[0], 0.0, "moved at {t} ns, before the delayed segment");
        }
    }
    let (t, _) = trace.iter().find(|(_, s)| s.position[0] >= 1.0 - 1e-12).expect("the step is never reached");
    t - t_step
}

#[test]
fn default_timing_is_nemec1994() {
    let t = TimingConfig::default();
    assert_eq!(t.main_period_ns, 10 * MS);
    assert_eq!(t.axis_period_ns, 1_600_000);
    assert_eq!(t.exchange_delay, 1);
    assert_eq!(t.loop_delay_ns(), 20 * MS);
    // 10 ms and 1.6 ms meet every 40 ms: 4 main ticks, 25 axis ticks.
    assert_eq!(t.realignment_ns(), Some(40 * MS));
    let t2 = TimingConfig { main_period_ns: 8 * MS, axis_period_ns: 1_600_000, exchange_delay: 2 };
    assert_eq!((t2.loop_delay_ns(), t2.realignment_ns()), (24 * MS, Some(8 * MS)));
    let t3 = TimingConfig { main_period_ns: 10 * MS, axis_period_ns: 3 * MS, exchange_delay: 0 };
    assert_eq!((t3.loop_delay_ns(), t3.realignment_ns()), (10 * MS, Some(30 * MS)));
}

#[test]
fn step_reaches_the_axis_20_ms_later_within_one_axis_tick() {
    let cfg = AxisLinkConfig::default();
    // Steps at four consecutive main ticks meet the axis clock at four phases.
    let mut seen = Vec::new();
    for step_tick in 10..14 {
        let d = measured_step_delay(cfg, step_tick);
        assert!((20 * MS..20 * MS + 1_600_000).contains(&d), "step at tick {step_tick}: delay {d} ns");
        seen.push(d);
    }
    // The phases differ (10 ms is not a multiple of 1.6 ms): the set-point
    // is reached at 120, 130, 140, 150 ms, seen at the next axis tick, 75 x
    // 1.6 = 120, 82 x 1.6 = 131.2, 88 x 1.6 = 140.8 and 94 x 1.6 = 150.4 ms.
    assert_eq!(seen, [20_000_000, 21_200_000, 20_800_000, 20_400_000]);
}

#[test]
fn measured_delay_follows_the_configuration() {
    let cases = [
        (TimingConfig { main_period_ns: 8 * MS, axis_period_ns: 1_600_000, exchange_delay: 2 }, 24 * MS),
        (TimingConfig { main_period_ns: 10 * MS, axis_period_ns: 1_600_000, exchange_delay: 0 }, 10 * MS),
        (TimingConfig { main_period_ns: 5 * MS, axis_period_ns: 700_000, exchange_delay: 3 }, 20 * MS),
        (TimingConfig { main_period_ns: 10 * MS, axis_period_ns: 1_600_000, exchange_delay: 8 }, 90 * MS),
    ];
    for (timing, expected) in cases {
        assert_eq!(timing.loop_delay_ns(), expected);
        for velocity in [KnotVelocity::Backward1, KnotVelocity::Supplied] {
            for step_tick in 5..9 {
                let d = measured_step_delay(AxisLinkConfig { timing, velocity }, step_tick);
                assert!(
                    (expected..expected + timing.axis_period_ns).contains(&d),
                    "{timing:?} {velocity:?} step at {step_tick}: {d} ns, expected {expected} ns"
                );
            }
        }
    }
}

#[test]
fn ramp_is_shifted_by_exactly_the_loop_delay_even_after_100_hours() {
    // Start 100 h into the run: only time differences ever become floats.
    let t0 = 100 * 3600 * 1_000 * MS;
    let rate = 0.3; // rad/s
    for timing in
        [TimingConfig::default(), TimingConfig { main_period_ns: 8 * MS, axis_period_ns: 1_600_000, exchange_delay: 2 }]
    {
        let tm = timing.main_period_ns;
        let trace =
            simulate::<f64, 1>(AxisLinkConfig { timing, velocity: KnotVelocity::Backward1 }, t0, 2_000 * MS, |k| {
                SetPoint::at_rest(Vector1::new(rate * (k * tm) as f64 * 1e-9))
            });
        let delay = timing.loop_delay_ns();
        let mut checked = 0;
        for (t, s) in &trace {
            // After the ramp has filled the exchange and the difference history.
            if *t >= delay + 2 * tm {
                let expected = rate * (*t - delay) as f64 * 1e-9;
                assert!((s.position[0] - expected).abs() < 1e-12, "t={t}: {} vs {expected}", s.position[0]);
                assert!((s.velocity[0] - rate).abs() < 1e-9, "t={t}: velocity {}", s.velocity[0]);
                checked += 1;
            }
        }
        assert!(checked > 1000);
    }
}

#[test]
fn axis_link_with_supplied_velocities_reproduces_a_cubic_trajectory() {
    let p = |t: f64| 0.2 - 0.5 * t + 1.5 * t * t - 0.8 * t * t * t;
    let dp = |t: f64| -0.5 + 3.0 * t - 2.4 * t * t;
    let cfg = AxisLinkConfig { timing: TimingConfig::default(), velocity: KnotVelocity::Supplied };
    let trace = simulate::<f64, 1>(cfg, 0, 1_500 * MS, |k| {
        let t = (k * 10 * MS) as f64 * 1e-9;
        SetPoint::new(Vector1::new(p(t)), Vector1::new(dp(t)))
    });
    for (t, s) in trace.iter().filter(|(t, _)| *t >= 40 * MS) {
        let tau = (*t - 20 * MS) as f64 * 1e-9;
        assert!((s.position[0] - p(tau)).abs() < 1e-12, "t={t}");
        assert!((s.velocity[0] - dp(tau)).abs() < 1e-10, "t={t}");
    }
}

/// Knots `q(k T)` pushed at `k T` for k = 1..; the interpolator started at
/// rest at `q(0)`. Returns the largest error of position and velocity against
/// `q(t - T)`, `q'(t - T)` at 37 arbitrary times in each segment from the
/// sixth on (the history has filled by then).
fn reproduction_error(velocity: KnotVelocity, q: impl Fn(f64) -> f64, dq: impl Fn(f64) -> f64) -> (f64, f64) {
    let period = 10 * MS;
    let mut ip = Interpolator::<f64, 1>::new(InterpolatorConfig { period_ns: period, velocity }).unwrap();
    ip.reset(0, &Vector1::new(q(0.0)));
    let secs = |t: u64| t as f64 * 1e-9;
    let mut rng = SplitMix64::new(7);
    let (mut ep, mut ev) = (0.0_f64, 0.0_f64);
    for k in 1..60u64 {
        let tk = k * period;
        let t = secs(tk);
        ip.push(tk, &SetPoint::new(Vector1::new(q(t)), Vector1::new(dq(t))));
        if k < 6 {
            continue;
        }
        for _ in 0..37 {
            let te = tk + rng.next_u64() % (period + 1); // anywhere in [t_k, t_k + T]
            let s = ip.evaluate(te);
            ep = ep.max((s.position[0] - q(secs(te - period))).abs());
            ev = ev.max((s.velocity[0] - dq(secs(te - period))).abs());
        }
    }
    (ep, ev)
}

#[test]
fn interpolator_reproduces_polynomials_of_its_order_at_arbitrary_times() {
    let line = (|t: f64| 0.7 - 2.0 * t, |_: f64| -2.0);
    let parabola = (|t: f64| 0.1 + 0.4 * t - 3.0 * t * t, |t: f64| 0.4 - 6.0 * t);
    let cubic = (|t: f64| -0.3 + 0.5 * t + 2.0 * t * t - 1.7 * t * t * t, |t: f64| 0.5 + 4.0 * t - 5.1 * t * t);
    let cases: [(KnotVelocity, (f64, f64)); 4] = [
        (KnotVelocity::Backward1, reproduction_error(KnotVelocity::Backward1, line.0, line.1)),
        (KnotVelocity::Backward2, reproduction_error(KnotVelocity::Backward2, parabola.0, parabola.1)),
        (KnotVelocity::Backward3, reproduction_error(KnotVelocity::Backward3, cubic.0, cubic.1)),
        (KnotVelocity::Supplied, reproduction_error(KnotVelocity::Supplied, cubic.0, cubic.1)),
    ];
    for (mode, (ep, ev)) in cases {
        // Values are O(1) rad, velocities O(1) rad/s.
        assert!(ep < 1e-12 && ev < 1e-10, "{mode:?}: position error {ep}, velocity error {ev}");
    }
    // One degree above its order, each estimate is no longer exact: the test
    // can tell.
    let (ep1, _) = reproduction_error(KnotVelocity::Backward1, parabola.0, parabola.1);
    let (ep2, _) = reproduction_error(KnotVelocity::Backward2, cubic.0, cubic.1);
    assert!(ep1 > 1e-7 && ep2 > 1e-8, "{ep1} {ep2}");
}

#[test]
fn interpolator_is_c1_across_segment_boundaries() {
    // Random knots, O(1) rad every 10 ms: velocities O(100) rad/s,
    // accelerations O(1e5) rad/s². One nanosecond either side of a boundary,
    // position must match the knot to first order (residual a δ²/2 ≈ 1e-13)
    // and velocity to a δ ≈ 1e-4.
    let period = 10 * MS;
    let delta = 1u64;
    for velocity in [KnotVelocity::Backward1, KnotVelocity::Backward2, KnotVelocity::Backward3, KnotVelocity::Supplied]
    {
        let mut ip = Interpolator::<f64, 1>::new(InterpolatorConfig { period_ns: period, velocity }).unwrap();
        let mut rng = SplitMix64::new(11);
        let mut worst = (0.0_f64, 0.0_f64);
        for k in 0..500u64 {
            let tb = (k + 1) * period;
            let knot = SetPoint::new(Vector1::new(rng.range(-1.0, 1.0)), Vector1::new(rng.range(-100.0, 100.0)));
            ip.push(k * period, &knot);
            let end = *ip.last_knot();
            let (q, v) = (end.position[0], end.velocity[0]);
            let left = ip.evaluate(tb - delta);
            // The next knot arrives on time; the new segment starts at tb.
            let next = SetPoint::new(Vector1::new(rng.range(-1.0, 1.0)), Vector1::new(rng.range(-100.0, 100.0)));
            let mut after = ip;
            after.push(tb, &next);
            let right = after.evaluate(tb + delta);
            let d = delta as f64 * 1e-9;
            worst.0 = worst.0.max((left.position[0] - (q - v * d)).abs()).max((right.position[0] - (q + v * d)).abs());
            worst.1 = worst.1.max((left.velocity[0] - v).abs()).max((right.velocity[0] - v).abs());
            // At the boundary itself both segments give the knot.
            assert_eq!(ip.evaluate(tb), end);
            assert_eq!(after.evaluate(tb), end);
        }
        assert!(worst.0 < 1e-11, "{velocity:?}: position mismatch {}", worst.0);
        assert!(worst.1 < 1e-3, "{velocity:?}: velocity mismatch {}", worst.1);
    }
}

#[test]
fn without_a_new_knot_the_set_point_holds_with_zero_velocity() {
    let mut ip = Interpolator::<f64, 2>::new(InterpolatorConfig::default()).unwrap();
    for k in 0..4u64 {
        ip.push(k * 10 * MS, &SetPoint::at_rest(Vector2::new(0.1 * k as f64, -0.2 * k as f64)));
    }
    // The last segment ends at 40 ms with velocity (10, -20) rad/s.
    let end = ip.evaluate(40 * MS);
    assert_eq!(end.position, Vector2::new(0.30000000000000004, -0.6000000000000001));
    assert!((end.velocity - Vector2::new(10.0, -20.0)).norm() < 1e-12);
    for t in [40 * MS + 1, 41 * MS, 3_600_000 * MS, u64::MAX] {
        let s = ip.evaluate(t);
        assert_eq!(s.position, end.position, "t={t}");
        assert_eq!(s.velocity, Vector2::zeros(), "t={t}");
    }
    // Times before the segment give its start.
    assert_eq!(ip.evaluate(0), ip.evaluate(30 * MS));
    // A late knot starts from the held position, at rest: position continuous.
    ip.push(55 * MS, &SetPoint::at_rest(Vector2::new(1.0, 1.0)));
    assert_eq!(ip.evaluate(55 * MS), SetPoint::at_rest(end.position));
}

#[test]
fn default_knot_velocity_overshoots_a_step_once_by_4_27_and_higher_orders_ring() {
    // A unit step; T = 9 ms so that T/3, where the bump peaks, is whole ns.
    let period = 9 * MS;
    let run = |velocity| {
        let mut ip = Interpolator::<f64, 1>::new(InterpolatorConfig { period_ns: period, velocity }).unwrap();
        let mut trace = Vec::new();
        for k in 0..10u64 {
            ip.push(k * period, &SetPoint::at_rest(Vector1::new(if k >= 2 { 1.0 } else { 0.0 })));
            for j in 0..period / 1000 {
                trace.push(ip.evaluate(k * period + j * 1000).position[0]); // every µs
            }
        }
        trace
    };
    assert_eq!(KnotVelocity::default(), KnotVelocity::Backward1);
    let trace = run(KnotVelocity::Backward1);
    let max = trace.iter().cloned().fold(f64::MIN, f64::max);
    let min_after_step = trace[3 * 9000..].iter().cloned().fold(f64::MAX, f64::min);
    // q(u) = 1 + u (1 - u)² on the segment after the step: 1 + 4/27 at u = 1/3.
    assert!((max - (1.0 + 4.0 / 27.0)).abs() < 1e-12, "max {max}");
    assert!(min_after_step >= 1.0 - 1e-15, "undershoot {min_after_step}");

    for (velocity, over, under) in [(KnotVelocity::Backward2, 0.26, 0.07), (KnotVelocity::Backward3, 0.37, 0.19)] {
        let trace = run(velocity);
        let max = trace.iter().cloned().fold(f64::MIN, f64::max);
        let min_after_peak = trace[3 * 9000..].iter().cloned().fold(f64::MAX, f64::min);
        assert!(max > 1.0 + over && min_after_peak < 1.0 - under, "{velocity:?}: {max}, {min_after_peak}");
    }
}

#[test]
fn delay_line_returns_what_was_pushed_d_pushes_ago() {
    fn check<const CAP: usize>() {
        for d in 0..=CAP {
            let fill = Vector2::new(-1.0, -2.0);
            let mut line = DelayLine::<f64, 2, CAP>::new(DelayLineConfig { delay: d, fill }).unwrap();
            assert_eq!((line.delay(), line.capacity()), (d, CAP));
            let input = |n: usize| Vector2::new(n as f64, 1000.0 + n as f64);
            for n in 0..5 * CAP + 3 {
                let out = line.push(&input(n));
                let expected = if n >= d { input(n - d) } else { fill };
                assert_eq!(out, expected, "CAP={CAP} d={d} push {n}");
            }
            line.reset(&Vector2::new(7.0, 8.0));
            for n in 0..d {
                assert_eq!(line.push(&input(n)), Vector2::new(7.0, 8.0));
            }
        }
    }
    check::<1>();
    check::<2>();
    check::<5>();
    check::<16>();
    // NaN is carried, not interpreted.
    let mut line = DelayLine::<f64, 1, 3>::new(DelayLineConfig { delay: 1, fill: Vector1::new(0.0) }).unwrap();
    line.push(&Vector1::new(f64::NAN));
    assert!(line.push(&Vector1::new(1.0))[0].is_nan());
}

fn err(e: ConfigError) -> (&'static str, &'static str, f64, Rule) {
    (e.block, e.field, e.value, e.rule)
}

#[test]
fn bad_timing_is_refused_naming_field_and_value() {
    let ok = TimingConfig::default();
    let cases = [
        (TimingConfig { main_period_ns: 0, ..ok }, ("TimingConfig", "main_period_ns", 0.0, Rule::Positive)),
        (TimingConfig { axis_period_ns: 0, ..ok }, ("TimingConfig", "axis_period_ns", 0.0, Rule::Positive)),
        (
            TimingConfig { axis_period_ns: 10 * MS, ..ok },
            ("TimingConfig", "axis_period_ns", 1e7, Rule::BelowField("main_period_ns")),
        ),
        (TimingConfig { exchange_delay: 5, ..ok }, ("TimingConfig", "exchange_delay", 5.0, Rule::AtMost(4.0))),
    ];
    for (timing, expected) in cases {
        assert_eq!(err(timing.validate(4).unwrap_err()), expected);
        let link = AxisLink::<f64, 1, 4>::new(AxisLinkConfig { timing, velocity: KnotVelocity::Backward1 });
        assert_eq!(err(link.unwrap_err()), expected);
    }
    let e = TimingConfig { exchange_delay: 5, ..ok }.validate(4).unwrap_err();
    assert_eq!(e.to_string(), "TimingConfig: `exchange_delay` = 5 must be <= 4");
    assert!(
        AxisLink::<f64, 1, 5>::new(AxisLinkConfig {
            timing: TimingConfig { exchange_delay: 5, ..ok },
            ..Default::default()
        })
        .is_ok()
    );

    let line = DelayLine::<f64, 1, 3>::new(DelayLineConfig { delay: 4, fill: Vector1::zeros() });
    assert_eq!(err(line.unwrap_err()), ("DelayLine", "delay", 4.0, Rule::AtMost(3.0)));
    let ip = Interpolator::<f64, 1>::new(InterpolatorConfig { period_ns: 0, velocity: KnotVelocity::Backward1 });
    assert_eq!(err(ip.unwrap_err()), ("Interpolator", "period_ns", 0.0, Rule::Positive));
}

#[test]
fn f32_and_f64_axis_links_agree_within_f32_tolerance() {
    let q = |k: u64| 0.5 * (0.07 * k as f64).sin() + 0.1 * (0.31 * k as f64).cos();
    for velocity in [KnotVelocity::Backward1, KnotVelocity::Backward3] {
        let cfg = AxisLinkConfig { timing: TimingConfig::default(), velocity };
        let a = simulate::<f64, 2>(cfg, 0, 3_000 * MS, |k| SetPoint::at_rest(Vector2::new(q(k), -q(k + 5))));
        let b =
            simulate::<f32, 2>(cfg, 0, 3_000 * MS, |k| SetPoint::at_rest(Vector2::new(q(k) as f32, -q(k + 5) as f32)));
        assert_eq!(a.len(), b.len());
        for ((t, x), (_, y)) in a.iter().zip(&b) {
            for i in 0..2 {
                let (px, py) = (x.position[i], y.position[i].to_f64());
                let (vx, vy) = (x.velocity[i], y.velocity[i].to_f64());
                assert!((px - py).abs() < 1e-5, "t={t}: {px} vs {py}");
                // Velocities are O(3) rad/s, differences of O(0.6) values over 10 ms.
                assert!((vx - vy).abs() < 1e-3, "t={t}: {vx} vs {vy}");
            }
        }
    }
}

fn any_value() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => -10.0..10.0f64,
        1 => proptest::num::f64::ANY,
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(f64::NEG_INFINITY),
        1 => Just(f64::MAX),
        1 => Just(-f64::MAX),
    ]
}

fn any_velocity() -> impl Strategy<Value = KnotVelocity> {
    prop_oneof![
        Just(KnotVelocity::Supplied),
        Just(KnotVelocity::Backward1),
        Just(KnotVelocity::Backward2),
        Just(KnotVelocity::Backward3),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn interpolator_outputs_are_finite_for_any_input(
        velocity in any_velocity(),
        period_ns in 1u64..100_000_000,
        knots in proptest::collection::vec((any::<u64>(), any_value(), any_value(), any_value()), 1..40),
        times in proptest::collection::vec(any::<u64>(), 1..20),
    ) {
        let mut ip = Interpolator::<f64, 2>::new(InterpolatorConfig { period_ns, velocity }).unwrap();
        for (t, a, b, v) in knots {
            ip.push(t, &SetPoint::new(SVector::from([a, b]), SVector::from([v, -v])));
            for &te in times.iter().chain([t, t.saturating_add(period_ns / 2), t.saturating_add(period_ns)].iter()) {
                let s = ip.evaluate(te);
                prop_assert!(s.position.iter().chain(s.velocity.iter()).all(|x| x.is_finite()), "{s:?} at {te}");
            }
        }
    }

    #[test]
    fn f32_axis_link_outputs_are_finite_for_any_input(
        velocity in any_velocity(),
        knots in proptest::collection::vec((any_value(), any_value()), 1..60),
    ) {
        let mut link = AxisLink::<f32, 1, 4>::new(AxisLinkConfig { timing: TimingConfig::default(), velocity }).unwrap();
        for (k, (q, v)) in knots.into_iter().enumerate() {
            let t = k as u64 * 10 * MS;
            link.main_tick(t, &SetPoint::new(Vector1::new(q as f32), Vector1::new(v as f32)));
            for j in 0..7 {
                let s = link.axis_tick(t + j * 1_600_000);
                prop_assert!(s.position[0].is_finite() && s.velocity[0].is_finite());
            }
        }
    }
}

// ------------------------------------------------ starvation and the watchdog

use forcectl::timing::{TickFault, TickMonitor, TickMonitorConfig};

#[test]
fn with_knots_every_period_the_axis_is_never_starved() {
    // 10 s of main ticks every 10 ms and axis ticks every 1.6 ms.
    let mut link = AxisLink::<f64, 1, 4>::new(AxisLinkConfig::default()).unwrap();
    link.reset(0, &Vector1::new(0.0));
    let (mut k, mut j) = (0u64, 0u64);
    let mut axis_ticks = 0;
    while k * 10 * MS <= 10_000 * MS {
        if k * 10 * MS <= j * 1_600_000 {
            link.main_tick(k * 10 * MS, &SetPoint::at_rest(Vector1::new((k as f64 * 0.1).sin())));
            k += 1;
        } else {
            assert_eq!(link.starved_ns(j * 1_600_000), None, "axis tick {j}");
            axis_ticks += 1;
            j += 1;
        }
    }
    assert_eq!(axis_ticks, 6_250);
}

#[test]
fn a_lost_set_point_starves_the_axis_from_the_end_of_its_segment() {
    // Main ticks at 0, 10, 20 ms; the one of 30 ms is lost, 40 ms comes.
    let mut link = AxisLink::<f64, 1, 4>::new(AxisLinkConfig::default()).unwrap();
    link.reset(0, &Vector1::new(0.0));
    for k in 0..3u64 {
        link.main_tick(k * 10 * MS, &SetPoint::at_rest(Vector1::new(k as f64)));
    }
    assert_eq!(link.interpolator().segment_end_ns(), 30 * MS);
    assert_eq!(link.starved_ns(30 * MS), None, "the segment's end itself");
    // The axis ticks after 30 ms: 30.4, 32.0, …, 38.4 ms (multiples of 1.6 ms).
    for j in 19..25u64 {
        let t = j * 1_600_000;
        assert_eq!(link.starved_ns(t), Some(t - 30 * MS), "at {t} ns");
        // Starved, the set-point holds the last knot at rest.
        assert_eq!(link.axis_tick(t), SetPoint::at_rest(Vector1::new(1.0)));
    }
    link.main_tick(40 * MS, &SetPoint::at_rest(Vector1::new(3.0)));
    assert_eq!(link.starved_ns(40 * MS), None);
    assert_eq!(link.starved_ns(50 * MS), None);
    assert_eq!(link.starved_ns(50 * MS + 1), Some(1));
}

#[test]
fn starvation_after_a_reset_and_near_the_end_of_time() {
    let mut ip = Interpolator::<f32, 2>::new(InterpolatorConfig::default()).unwrap();
    ip.reset(5 * MS, &Vector2::new(1.0, 2.0));
    assert_eq!(ip.starved_ns(15 * MS), None);
    assert_eq!(ip.starved_ns(15 * MS + 7), Some(7));
    // A segment ending past u64::MAX saturates: never starved.
    ip.push(u64::MAX - 5, &SetPoint::at_rest(Vector2::new(0.0, 0.0)));
    assert_eq!(ip.segment_end_ns(), u64::MAX);
    assert_eq!(ip.starved_ns(u64::MAX), None);
}

#[test]
fn the_watchdog_flags_late_and_early_ticks_on_the_tick_itself() {
    let mut m = TickMonitor::new(TickMonitorConfig { period_ns: 10 * MS, tolerance_ns: MS }).unwrap();
    assert_eq!(m.last_tick_ns(), None);
    // Starts: nothing to compare with, even at an odd time.
    assert_eq!(m.tick(3 * MS), None);
    // Within ±1 ms: 9 ms and 11 ms intervals are fine, the bounds included.
    assert_eq!(m.tick(12 * MS), None);
    assert_eq!(m.tick(23 * MS), None);
    // 11 ms + 1 ns late, 9 ms − 1 ns early.
    assert_eq!(m.tick(34 * MS + 1), Some(TickFault::Late { interval_ns: 11 * MS + 1 }));
    assert_eq!(m.tick(43 * MS), Some(TickFault::Early { interval_ns: 9 * MS - 1 }));
    // A stall of three periods: one late tick, then fine again.
    assert_eq!(m.tick(83 * MS), Some(TickFault::Late { interval_ns: 40 * MS }));
    assert_eq!(m.tick(93 * MS), None);
    // The same timestamp twice, and a clock going backwards: early, 0.
    assert_eq!(m.tick(93 * MS), Some(TickFault::Early { interval_ns: 0 }));
    assert_eq!(m.tick(90 * MS), Some(TickFault::Early { interval_ns: 0 }));
    assert_eq!(m.last_tick_ns(), Some(90 * MS));
    m.reset();
    assert_eq!(m.tick(0), None);
    assert_eq!(TickFault::Late { interval_ns: 5 }.interval_ns(), 5);
    assert_eq!(
        TickFault::Late { interval_ns: 15_500_000 }.to_string(),
        "main tick late: 15500000 ns since the previous one"
    );
    assert_eq!(m.config(), TickMonitorConfig { period_ns: 10 * MS, tolerance_ns: MS });
}

#[test]
fn the_watchdog_with_a_period_near_the_end_of_time_does_not_wrap() {
    let mut m = TickMonitor::new(TickMonitorConfig { period_ns: u64::MAX - 1, tolerance_ns: 10 }).unwrap();
    assert_eq!(m.tick(0), None);
    assert_eq!(m.tick(u64::MAX), None, "within the saturated upper bound");
    let mut m = TickMonitor::new(TickMonitorConfig { period_ns: 1, tolerance_ns: 0 }).unwrap();
    m.tick(0);
    assert_eq!(m.tick(1), None);
    assert_eq!(m.tick(3), Some(TickFault::Late { interval_ns: 2 }));
}

#[test]
fn a_bad_watchdog_is_refused_naming_field_and_value() {
    let e = TickMonitor::new(TickMonitorConfig { period_ns: 0, tolerance_ns: 0 }).unwrap_err();
    assert_eq!(err(e), ("TickMonitor", "period_ns", 0.0, Rule::Positive));
    let e = TickMonitor::new(TickMonitorConfig { period_ns: 10 * MS, tolerance_ns: 10 * MS }).unwrap_err();
    assert_eq!(err(e), ("TickMonitor", "tolerance_ns", 1e7, Rule::BelowField("period_ns")));
    assert_eq!(e.to_string(), "TickMonitor: `tolerance_ns` = 10000000 must be less than `period_ns`");
    assert!(TickMonitor::new(TickMonitorConfig::main_10ms(10 * MS - 1)).is_ok());
}
