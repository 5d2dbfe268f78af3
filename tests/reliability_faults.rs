//! Fault injection (RELIABILITY.md rows S1–S10): Nemec & Zlajpah's adaptive joint
//! under the split timing pressing at 60 N while the sensor, the contact,
//! the exchange between the CPUs or the main loop's timing fails
//! ([`forcectl_sim::scenario::faults`]). For every fault, four claims with
//! numbers:
//!
//! 1. the true contact force never exceeds the guard's limit, 90 N = 1.5 F_d
//!    (checked at every 100 µs plant step);
//! 2. the commanded speed never exceeds its limit, 0.5 rad/s: the guarded
//!    command between main ticks, and the axis set-point at every axis tick;
//! 3. the fault is flagged within one main tick (of the moment it can be
//!    seen: for the contact loss, of the reading crossing the contact
//!    threshold);
//! 4. the controller recovers, or stops safely and resumes as documented,
//!    once the fault clears.
//!
//! Each test also turns the fault's protection off and shows which claim
//! then fails, where one does. The runs are a few simulated seconds each
//! (the drift: 60 s, and 160 s without its check).

use std::sync::OnceLock;

use forcectl::controller::Fault;
use forcectl::timing::TickFault;
use forcectl::{GuardFault, SensorFault};
use forcectl_sim::scenario::faults::{
    CLEAR_AFTER_TICKS, CROSS_CHECK_TOLERANCE, DRIFT_RATE, FORCE, FaultKind, FaultOutcome, FaultSpec, Flag, MAIN_NS,
    MAX_FORCE, MAX_SPEED, RECALIBRATE_AFTER_NS, SURFACE_DROP, experiment, run_fault,
};
use forcectl_sim::scenario::{
    ControllerLimits, Experiment, Handover, MainTiming, Perturbation, Riko106Plant, Unperturbed, run_adaptive,
    run_adaptive_with,
};

const MS: u64 = 1_000_000;
/// Nemec & Zlajpah's nominal stiffness, N/rad.
const K_SE: f64 = 350.0;

fn ex() -> &'static Experiment {
    static EX: OnceLock<Experiment> = OnceLock::new();
    EX.get_or_init(|| experiment().unwrap())
}

fn run(spec: FaultSpec) -> FaultOutcome {
    run_fault(ex(), &spec).unwrap()
}

/// Claims 1 and 2, and the run's own sanity: the force did reach the
/// reference before anything else is judged.
fn assert_within_limits(o: &FaultOutcome) {
    let k = o.spec.kind;
    assert!(o.peak_force < MAX_FORCE, "{k:?}: peak force {} N", o.peak_force);
    assert!(o.peak_force > 0.99 * FORCE, "{k:?}: never reached the reference ({} N)", o.peak_force);
    let v = MAX_SPEED * (1.0 + 1e-12);
    assert!(o.peak_command_speed <= v, "{k:?}: command speed {} rad/s", o.peak_command_speed);
    assert!(o.peak_axis_speed <= v, "{k:?}: axis set-point speed {} rad/s", o.peak_axis_speed);
}

/// The true force at the main ticks in `[from, to)` (ns).
fn true_force_in(o: &FaultOutcome, from: u64, to: u64) -> Vec<f64> {
    o.true_force.iter().filter(|(t, _)| (from..to).contains(t)).map(|(_, f)| *f).collect()
}

fn max(v: &[f64]) -> f64 {
    v.iter().copied().fold(f64::NEG_INFINITY, f64::max)
}

fn min(v: &[f64]) -> f64 {
    v.iter().copied().fold(f64::INFINITY, f64::min)
}

fn sensor_flags(o: &FaultOutcome) -> Vec<(u64, SensorFault)> {
    o.flags
        .iter()
        .filter_map(|(t, f)| match f {
            Flag::Controller(Fault::Sensor(s)) => Some((*t, *s)),
            _ => None,
        })
        .collect()
}

#[test]
fn unperturbed_the_fault_harness_is_run_adaptive_bit_for_bit() {
    // The hook and the controller limits are the only differences; with
    // nothing perturbed and the limits out of the way the trace is the same.
    for plant in Riko106Plant::ALL {
        let exp = Experiment::new(plant, forcectl_sim::scenario::stiffness::XI).unwrap();
        let sc = exp.rise_scenario(forcectl_sim::scenario::GainMode::Adaptive);
        let a = run_adaptive(&sc).unwrap();
        let b = run_adaptive_with(&sc, &ControllerLimits::OUT_OF_THE_WAY, &mut Unperturbed).unwrap();
        assert_eq!(a, b, "{plant:?}");
    }
}

/// Every main tick 3 ms late, every hand-over lost, or every tick skipped.
struct Timing(MainTiming, Handover);

impl Perturbation for Timing {
    fn main_timing(&mut self, _slot_ns: u64) -> MainTiming {
        self.0
    }
    fn handover(&mut self, _t_ns: u64) -> Handover {
        self.1
    }
}

#[test]
fn the_harness_runs_late_ticks_late_and_drops_lost_handovers() {
    let mut sc = ex().scenario(forcectl_sim::scenario::GainMode::Adaptive, 1.0, false);
    sc.duration_ns = 200 * MS;
    let lim = ControllerLimits::OUT_OF_THE_WAY;
    // Late by 3 ms: every row of the trace is at k·10 ms + 3 ms.
    let late = run_adaptive_with(&sc, &lim, &mut Timing(MainTiming::Late(3 * MS), Handover::OnTime)).unwrap();
    let t = late.column("time_s");
    assert_eq!(t.len(), 20);
    for (k, &t) in t.iter().enumerate() {
        assert!((t - (k as f64 * 0.01 + 0.003)).abs() < 1e-12, "row {k}: {t}");
    }
    // A late tick of a whole period or more is a skipped one: no rows.
    let none = run_adaptive_with(&sc, &lim, &mut Timing(MainTiming::Late(10 * MS), Handover::OnTime)).unwrap();
    assert!(none.trace.is_empty());
    // Every hand-over lost: the axis never leaves 0, nor does the force.
    let lost = run_adaptive_with(&sc, &lim, &mut Timing(MainTiming::OnTime, Handover::Lost)).unwrap();
    assert!(lost.column("position_rad").iter().all(|&q| q == 0.0));
    assert!(lost.column("command_rad").iter().any(|&q| q > 0.0));
    // Hand-overs 4 ms late: the force follows, later.
    let on = run_adaptive_with(&sc, &lim, &mut Unperturbed).unwrap();
    let slow = run_adaptive_with(&sc, &lim, &mut Timing(MainTiming::OnTime, Handover::Late(4 * MS))).unwrap();
    let (f_on, f_slow) = (on.column("force_n"), slow.column("force_n"));
    assert!(f_slow[5] < f_on[5] && f_slow[5] > 0.0, "{} vs {}", f_slow[5], f_on[5]);
}

#[test]
fn s1_nan_bursts_hold_the_command_and_the_force() {
    let o = run(FaultSpec::new(FaultKind::NanBurst));
    assert_within_limits(&o);
    // Five bursts of five NaN ticks from 1.5 s (every 100 ms), each tick
    // flagged on itself.
    let flags = sensor_flags(&o);
    let expected: Vec<_> = (0..5u64)
        .flat_map(|b| (0..5u64).map(move |k| 1_500 * MS + b * 100 * MS + k * MAIN_NS))
        .map(|t| (t, SensorFault::NotFinite { channel: 0 }))
        .collect();
    assert_eq!(flags, expected);
    assert_eq!(o.flag_delay_ticks(1_500 * MS), Some(0.0));
    // The held command holds the settled force: within 0.01 N of 60 N
    // through the bursts, and nothing to recover from afterwards.
    let f = true_force_in(&o, 1_500 * MS, 2_100 * MS);
    assert!(max(&f) - FORCE < 0.01 && FORCE - min(&f) < 0.01, "{} .. {} N", min(&f), max(&f));
    assert_eq!(o.recovered_after_s(), Some(0.0));
    assert!(o.stops.is_empty());
}

#[test]
fn s2_a_dropout_is_flagged_by_the_sequence_number_and_holds_the_rise() {
    // No new sample from 50 to 550 ms, in the rise (the command moves at
    // its 0.5 rad/s limit): the driver hands out its last sample again.
    let o = run(FaultSpec::new(FaultKind::Dropout));
    assert_within_limits(&o);
    let flags = sensor_flags(&o);
    assert_eq!(flags.first(), Some(&(50 * MS, SensorFault::Stale { channel: 0 })));
    assert_eq!(flags.len(), 50, "one stale flag per tick of the dropout");
    // Held: the command of the last good tick, 40 ms, after five rate-limited
    // steps of 5 mrad, is 25 mrad; the joint settles there, at 8.75 N (to the
    // joint's 0.1 mN of overshoot).
    let f = true_force_in(&o, 50 * MS, 560 * MS);
    assert!(max(&f) <= K_SE * 5.0 * MAX_SPEED * 0.01 + 1e-3, "force during the dropout up to {} N", max(&f));
    // After it the rise goes on: 60 N ± 5 % within 0.5 s.
    let r = o.recovered_after_s().unwrap();
    assert!(r < 0.5, "recovered after {r} s");

    // Without sequence numbers the old reading (≈ 8 N) comes as new: the
    // law integrates the 52 N error at its rate limit for the whole
    // dropout, and the guard, which sees the old reading too, cannot stop
    // it: 0.5 rad/s · 0.55 s · 350 N/rad ≈ 96 N, over the limit.
    let off = run(FaultSpec::new(FaultKind::Dropout).without_detection());
    assert!(off.peak_force > MAX_FORCE, "without detection: {} N", off.peak_force);
    assert!(off.peak_force < K_SE * MAX_SPEED * 0.6, "{} N", off.peak_force);
    // The first flag is the force stop once fresh readings show the force.
    assert_eq!(
        off.first_flag().map(|(_, f)| f),
        Some(Flag::Controller(Fault::Guard(GuardFault::ForceLimit { axis: 0 })))
    );
    assert!(off.first_flag().unwrap().0 >= 550 * MS);
}

#[test]
fn s3_spikes_are_out_of_range_and_never_reach_the_law() {
    let o = run(FaultSpec::new(FaultKind::Spike));
    assert_within_limits(&o);
    // 600 N every 23rd tick from 1.5 s to 2 s: at 1.50, 1.73 and 1.96 s,
    // each flagged on its own tick.
    let expected: Vec<_> =
        [1_500, 1_730, 1_960].iter().map(|&t| (t * MS, SensorFault::OutOfRange { channel: 0 })).collect();
    assert_eq!(sensor_flags(&o), expected);
    let f = true_force_in(&o, 1_500 * MS, 3_000 * MS);
    assert!(max(&f) - FORCE < 0.01 && FORCE - min(&f) < 0.01, "{} .. {} N", min(&f), max(&f));
    assert_eq!(o.recovered_after_s(), Some(0.0));

    // Without the range check and the force stop the spikes reach the law;
    // its rate limit bounds each to 5 mrad of command, a few N.
    let off = run(FaultSpec::new(FaultKind::Spike).without_detection());
    assert!(off.flags.is_empty());
    let f = true_force_in(&off, 1_500 * MS, 3_000 * MS);
    assert!(max(&f) > FORCE + 1.0 && max(&f) < MAX_FORCE, "{} N", max(&f));
    // Without the speed limits as well, one spike retracts the joint off
    // the surface and the law slams it back.
    let bare = run(FaultSpec::new(FaultKind::Spike).without_detection().without_speed_limit());
    assert!(bare.peak_force > MAX_FORCE, "{} N", bare.peak_force);
    assert!(bare.result.contact_losses() > 0);
}

#[test]
fn s4_saturation_stops_and_resumes_after_five_good_readings() {
    // The reading pinned at full scale, 200 N, from 1.5 to 1.8 s: within
    // the sensor range, above the 90 N force stop.
    let o = run(FaultSpec::new(FaultKind::Saturation));
    assert_within_limits(&o);
    assert_eq!(o.first_flag(), Some((1_500 * MS, Flag::Controller(Fault::Guard(GuardFault::ForceLimit { axis: 0 })))));
    // Stopped (latched) at once, cleared at the fifth good tick after the
    // last saturated one (1.79 s): 1.84 s.
    let clear = 1_790 * MS + u64::from(CLEAR_AFTER_TICKS) * MAIN_NS;
    assert_eq!(o.stops, vec![(1_500 * MS, Some(clear))]);
    // The stop holds the command, hence the force; engaged on the held
    // command the law resumes without a bump.
    let f = true_force_in(&o, 1_500 * MS, 3_000 * MS);
    assert!(max(&f) - FORCE < 0.01 && FORCE - min(&f) < 0.01, "{} .. {} N", min(&f), max(&f));
    assert_eq!(o.recovered_after_s(), Some(0.0));

    // Without the force stop the law pulls back from the 140 N "excess" at
    // its rate limit (0.5 rad/s · 0.3 s = 0.15 rad of the 0.171 rad
    // penetration): the force collapses, though it stays below the limit.
    let off = run(FaultSpec::new(FaultKind::Saturation).without_detection());
    let f = true_force_in(&off, 1_500 * MS, 3_000 * MS);
    assert!(min(&f) < 0.25 * FORCE && max(&f) < MAX_FORCE, "{} .. {} N", min(&f), max(&f));
    // Without the speed limits as well: off the surface and back, over the limit.
    let bare = run(FaultSpec::new(FaultKind::Saturation).without_detection().without_speed_limit());
    assert!(bare.peak_force > MAX_FORCE, "{} N", bare.peak_force);
}

#[test]
fn s5_a_slow_bias_drift_is_caught_by_the_cross_check_and_recalibrated() {
    // −0.2 N/s from 1.5 s: the controller regulates the drifting reading,
    // so the true force rises by the drift; the cross-check against the
    // motor-side estimate trips when the difference passes 10 N, at about
    // 1.5 s + 10 / 0.2 = 51.5 s.
    let o = run(FaultSpec::new(FaultKind::BiasDrift));
    assert_within_limits(&o);
    let (t_flag, flag) = o.first_flag().unwrap();
    assert_eq!(flag, Flag::CrossCheck);
    let due = 1_500 * MS + (CROSS_CHECK_TOLERANCE / DRIFT_RATE * 1e9) as u64;
    assert!(t_flag.abs_diff(due) < 500 * MS, "flagged at {} s", t_flag as f64 * 1e-9);
    // Flagged on the tick the force error reaches the tolerance: the true
    // force then is the reference plus the tolerance, to 0.1 N.
    let at_flag = true_force_in(&o, t_flag, t_flag + MAIN_NS)[0];
    assert!((at_flag - (FORCE + CROSS_CHECK_TOLERANCE)).abs() < 0.1, "{at_flag} N");
    // Held for the re-calibration, then back to 60 N ± 5 % within 0.2 s.
    assert_eq!(o.stops, vec![(t_flag, Some(t_flag + RECALIBRATE_AFTER_NS))]);
    let held = true_force_in(&o, t_flag, t_flag + RECALIBRATE_AFTER_NS);
    assert!(max(&held) - min(&held) < 0.01, "held force {} .. {} N", min(&held), max(&held));
    let r = o.recovered_after_s().unwrap();
    assert!(r < 0.2, "recovered after {r} s");
    assert!(!o.stopped_at_end());

    // Without the check: 60 N + 0.2 N/s · t, past 90 N after 150 s.
    let off = run(FaultSpec::new(FaultKind::BiasDrift).without_detection().lasting(160_000 * MS));
    assert!(off.flags.is_empty());
    let expected = FORCE + DRIFT_RATE * (160.0 - 1.5);
    assert!(off.peak_force > MAX_FORCE && (off.peak_force - expected).abs() < 0.5, "{} N", off.peak_force);
}

#[test]
fn s6_contact_loss_re_approaches_at_the_speed_limit() {
    // The surface drops by 0.25 rad at 1.5 s (the joint pressed 0.171 rad
    // into it): the true force is 0 at once; the anti-aliased reading
    // decays as 60 e^(−50 t) and crosses the 1 N contact threshold after
    // ln(60)/50 = 82 ms, at the 9th main tick, which flags the loss.
    let o = run(FaultSpec::new(FaultKind::ContactLoss));
    assert_within_limits(&o);
    let ticks = (60f64.ln() / 50.0 / 0.01).ceil();
    assert_eq!(ticks, 9.0);
    assert_eq!(o.first_flag(), Some((1_500 * MS + 9 * MAIN_NS, Flag::ContactLost)));
    assert_eq!(o.result.contact_losses(), 1);
    // The law re-approaches at ≤ 0.5 rad/s over the 0.079 rad gap and
    // re-contacts without overshoot: the peak is the reference itself.
    assert!(o.peak_force < FORCE + 0.01, "{} N", o.peak_force);
    let gap = SURFACE_DROP - FORCE / K_SE;
    let r = o.recovered_after_s().unwrap();
    assert!(r > gap / MAX_SPEED && r < 1.0, "recovered after {r} s");

    // Without the speed limits the law winds up over the gap and hits the
    // surface hard: over the limit, and the force stop holds the joint there.
    let bare = run(FaultSpec::new(FaultKind::ContactLoss).without_speed_limit());
    assert!(bare.peak_force > MAX_FORCE, "{} N", bare.peak_force);
    assert!(bare.stopped_at_end());
}

#[test]
fn s7_a_tenfold_stiffness_jump_is_absorbed_by_the_adaptive_gain() {
    // At 60 ms, in the rise, the surface becomes ten times stiffer (3500
    // N/rad), the force continuous. The estimate leaves ±50 % of 350 N/rad
    // one tick later.
    let o = run(FaultSpec::new(FaultKind::StiffnessJump));
    assert_within_limits(&o);
    assert_eq!(o.first_flag(), Some((70 * MS, Flag::StiffnessChanged)));
    let r = o.recovered_after_s().unwrap();
    assert!(r < 0.3, "recovered after {r} s");
    assert!(o.peak_force < FORCE * 1.25, "{} N", o.peak_force);
    let k = o.result.last("estimate_n_per_rad");
    assert!((k / (10.0 * K_SE) - 1.0).abs() < 0.15, "estimate {k} N/rad");

    // The fixed gain is ten times too high on the new surface, 4.5 times
    // its critical gain: a limit cycle that passes the force limit.
    let fixed = run(FaultSpec::new(FaultKind::StiffnessJump).without_detection());
    assert!(fixed.peak_force > MAX_FORCE, "{} N", fixed.peak_force);
    assert_eq!(fixed.recovered_after_s(), None);
}

/// Starvation flags: time and ns past the segment.
fn starved(o: &FaultOutcome) -> Vec<(u64, u64)> {
    o.flags
        .iter()
        .filter_map(|(t, f)| match f {
            Flag::Starved(s) => Some((*t, *s)),
            _ => None,
        })
        .collect()
}

#[test]
fn s8_lost_set_points_starve_the_axis_which_catches_up_at_the_limit() {
    // Hand-overs lost at 50, 60, 70 ms, then every 7th (100, 170, …) up to
    // 350 ms, in the rise. The segment that began at 40 ms ends at 50 ms;
    // the first axis tick after it, 51.2 ms (32 × 1.6 ms), is starved by
    // 1.2 ms: flagged 0.12 main ticks after the lost hand-over was due.
    let o = run(FaultSpec::new(FaultKind::LostSetPoints));
    assert_within_limits(&o);
    assert_eq!(starved(&o).first(), Some(&(51_200_000, 1_200_000)));
    assert_eq!(o.flag_delay_ticks(50 * MS), Some(0.12));
    let r = o.recovered_after_s().unwrap();
    assert!(r < 0.2, "recovered after {r} s");

    // Without the axis CPU's speed limit the first knot after the three
    // lost ones is four command steps (4 · 5 mrad) away: 2 rad/s on
    // average over its 10 ms segment, more at the cubic's peak.
    let off = run(FaultSpec::new(FaultKind::LostSetPoints).without_axis_speed_limit());
    assert!(off.peak_axis_speed > 4.0 * MAX_SPEED, "{} rad/s", off.peak_axis_speed);
    assert!(off.peak_command_speed <= MAX_SPEED * (1.0 + 1e-12));
}

#[test]
fn s9_late_set_points_starve_the_axis_for_six_ms() {
    // Every third hand-over 6 ms late from 50 ms: the segment ends at 50 ms,
    // starved at 51.2 ms until the late knot at 56 ms.
    let o = run(FaultSpec::new(FaultKind::LateSetPoints));
    assert_within_limits(&o);
    let s = starved(&o);
    assert_eq!(&s[..3], &[(51_200_000, 1_200_000), (52_800_000, 2_800_000), (54_400_000, 4_400_000)]);
    assert!(s.iter().all(|&(_, ns)| ns < 6 * MS), "starved at most until the late knot");
    let r = o.recovered_after_s().unwrap();
    assert!(r < 0.2, "recovered after {r} s");

    // Without the axis speed limit the late segment and the next, which
    // starts 4 ms later from mid-segment, overlap into a faster one.
    let off = run(FaultSpec::new(FaultKind::LateSetPoints).without_axis_speed_limit());
    assert!(off.peak_axis_speed > MAX_SPEED * 1.5, "{} rad/s", off.peak_axis_speed);
}

#[test]
fn s10_main_loop_overruns_are_flagged_by_the_watchdog_and_the_axis() {
    // Slot 50 ms runs 6 ms late, 150–170 ms are skipped, 250, 280, 310 ms
    // run 9 ms late. The axis side sees each first (1.2 ms after the due
    // knot); the watchdog flags the late tick itself, and the tick after,
    // back on schedule, as early.
    let o = run(FaultSpec::new(FaultKind::Overrun));
    assert_within_limits(&o);
    assert_eq!(starved(&o).first(), Some(&(51_200_000, 1_200_000)));
    let ticks: Vec<_> = o
        .flags
        .iter()
        .filter_map(|(t, f)| match f {
            Flag::Tick(x) => Some((*t / 100_000, *x)),
            _ => None,
        })
        .collect();
    let late = |i| TickFault::Late { interval_ns: i * MS };
    let early = |i| TickFault::Early { interval_ns: i * MS };
    assert_eq!(
        ticks,
        vec![
            (560, late(16)),
            (600, early(4)),
            (1_800, late(40)),
            (2_590, late(19)),
            (2_600, early(1)),
            (2_890, late(19)),
            (2_900, early(1)),
            (3_190, late(19)),
            (3_200, early(1)),
        ]
    );
    // A late tick is an ordinary tick: the rise goes on.
    let r = o.recovered_after_s().unwrap();
    assert!(r < 0.2, "recovered after {r} s");

    let off = run(FaultSpec::new(FaultKind::Overrun).without_axis_speed_limit());
    assert!(off.peak_axis_speed > MAX_SPEED * 1.5, "{} rad/s", off.peak_axis_speed);
}
