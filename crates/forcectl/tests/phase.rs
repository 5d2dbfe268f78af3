//! Task phases: a full synthetic run tick by tick, the contact threshold and
//! the loss hysteresis, contact loss and re-approach against a spring
//! surface, the depart distance, non-finite input, properties over arbitrary
//! force sequences, f32/f64 agreement and configuration errors.

use forcectl::{
    ConfigError, DEFAULT_CONTACT_THRESHOLD, Interval, Phase, PhaseCommand, PhaseConfig, PhaseEvent, PhaseFault,
    PhaseInput, PhaseMachine, PhaseOutput, PhaseReason, PhaseSignal, Rule, Scalar,
};
use proptest::prelude::*;

use Phase::{Approach, Depart, Done, Idle, Impact, Lost, Tracking};
use PhaseCommand as Cmd;

const T_S: f64 = 0.01; // s
const F_D: f64 = 5.0; // N

/// The configuration most tests use. Every threshold is exactly
/// representable in f32, so f32 and f64 see the same comparisons.
/// Depart: 0.01 m at 0.05 m/s in 0.01 s ticks = 20 ticks of 0.5 mm.
fn cfg<T: Scalar>() -> PhaseConfig<T> {
    PhaseConfig {
        period: T::of(T_S),
        contact_threshold: T::of(1.0),
        loss_threshold: T::of(0.5),
        loss_ticks: 3,
        reach_band: T::of(0.5),
        impact_gain_scale: T::of(0.25),
        approach_speed: T::of(0.02),
        reapproach_speed: T::of(0.01),
        depart_speed: T::of(0.05),
        depart_distance: T::of(0.01),
    }
}

fn machine() -> PhaseMachine<f64> {
    PhaseMachine::new(cfg()).unwrap()
}

fn input<T: Scalar>(force: f64, command: Option<Cmd>) -> PhaseInput<T> {
    PhaseInput { force: T::of(force), force_ref: T::of(F_D), command }
}

fn tick(m: &mut PhaseMachine<f64>, force: f64, command: Option<Cmd>) -> PhaseOutput<f64> {
    m.step(&input(force, command))
}

/// Drives a fresh machine into `phase` with clean inputs.
fn machine_in(phase: Phase) -> PhaseMachine<f64> {
    let mut m = machine();
    let route: &[(f64, Option<Cmd>)] = match phase {
        Idle => &[],
        Approach => &[(0.0, Some(Cmd::Approach))],
        Impact => &[(0.0, Some(Cmd::Approach)), (2.0, None)],
        Tracking => &[(0.0, Some(Cmd::Approach)), (2.0, None), (5.0, None)],
        Lost => &[(0.0, Some(Cmd::Approach)), (2.0, None), (5.0, None), (0.0, None), (0.0, None), (0.0, None)],
        Depart => &[(0.0, Some(Cmd::Depart))],
        Done => &[(0.0, Some(Cmd::Depart))],
    };
    for &(f, c) in route {
        tick(&mut m, f, c);
    }
    if phase == Done {
        for _ in 0..20 {
            tick(&mut m, 0.0, None);
        }
    }
    assert_eq!(m.phase(), phase);
    m
}

// ---------------------------------------------------------------------------
// The full synthetic run
// ---------------------------------------------------------------------------

/// The profile of the full run (f_d = 5 N throughout) and, tick by tick, the
/// phase expected after it, worked out by hand from the rules:
/// contact `|F| > 1`, reach `F >= 5 − 0.5 = 4.5`, loss `|F| < 0.5` for 3
/// ticks in a row, depart 20 ticks.
fn profile() -> Vec<(f64, Option<Cmd>, Phase)> {
    let mut p = vec![
        (0.0, None, Idle),                    // 0
        (0.0, Some(Cmd::Approach), Approach), // 1: commanded
        (0.5, None, Approach),                // 2
        (1.0, None, Approach),                // 3: exactly the threshold: not contact
        (1.25, None, Impact),                 // 4: contact
        (3.0, None, Impact),                  // 5
        (4.25, None, Impact),                 // 6: below 4.5
        (4.5, None, Tracking),                // 7: reached (within the 0.5 N band)
        (5.0, None, Tracking),                // 8
        (0.75, None, Tracking),               // 9: between the thresholds: still in contact
        (5.5, None, Tracking),                // 10
        (0.25, None, Tracking),               // 11: below, 1
        (0.25, None, Tracking),               // 12: below, 2
        (5.0, None, Tracking),                // 13: count restarts
        (0.0, None, Tracking),                // 14: below, 1
        (0.0, None, Tracking),                // 15: below, 2
        (0.0, None, Lost),                    // 16: below, 3: lost
        (0.0, None, Lost),                    // 17
        (0.75, None, Lost),                   // 18: between the thresholds: not contact
        (2.0, None, Impact),                  // 19: re-contact, through Impact again
        (6.0, None, Tracking),                // 20: overshoot counts as reached
        (5.0, Some(Cmd::Depart), Depart),     // 21: commanded; motion ticks 21..=40
    ];
    p.extend((22..=40).map(|_| (0.0, None, Depart)));
    p.push((0.0, None, Done)); // 41: 20 motion ticks done
    p.push((0.0, None, Done)); // 42
    p
}

fn run<T: Scalar>() -> Vec<PhaseOutput<T>> {
    let mut m = PhaseMachine::<T>::new(cfg()).unwrap();
    profile().iter().map(|&(f, c, _)| m.step(&input(f, c))).collect()
}

#[test]
fn full_run_gives_the_hand_worked_phases_and_event_ticks() {
    let outs = run::<f64>();
    for (k, (out, &(_, _, want))) in outs.iter().zip(profile().iter()).enumerate() {
        assert_eq!(out.phase, want, "tick {k}");
        assert_eq!((out.fault, out.rejected), (None, None), "tick {k}");
    }
    let events: Vec<(usize, PhaseEvent)> =
        outs.iter().enumerate().filter_map(|(k, o)| o.event.map(|e| (k, e))).collect();
    let ev = |from, to, reason| PhaseEvent { from, to, reason };
    let expected = vec![
        (1, ev(Idle, Approach, PhaseReason::Commanded(Cmd::Approach))),
        (4, ev(Approach, Impact, PhaseReason::Contact)),
        (7, ev(Impact, Tracking, PhaseReason::ReferenceReached)),
        (16, ev(Tracking, Lost, PhaseReason::ContactLost)),
        (19, ev(Lost, Impact, PhaseReason::Contact)),
        (20, ev(Impact, Tracking, PhaseReason::ReferenceReached)),
        (21, ev(Tracking, Depart, PhaseReason::Commanded(Cmd::Depart))),
        (41, ev(Depart, Done, PhaseReason::Departed)),
    ];
    assert_eq!(events, expected);
}

#[test]
fn full_run_outputs_follow_the_phase_table() {
    let outs = run::<f64>();
    for (k, o) in outs.iter().enumerate() {
        let (gain, v, path) = match o.phase {
            Idle | Done => (0.0, 0.0, false),
            Approach => (0.0, 0.02, false),
            Impact => (0.25, 0.0, false),
            Tracking => (1.0, 0.0, true),
            Lost => (0.0, 0.01, false),
            Depart => (0.0, -0.05, false),
        };
        assert_eq!((o.gain_scale, o.velocity, o.path_may_advance), (gain, v, path), "tick {k}: {:?}", o.phase);
    }
    // The depart commanded 20 × 0.05 m/s × 0.01 s = 10 mm.
    let travelled: f64 = outs.iter().map(|o| -o.velocity * T_S).filter(|d| *d > 0.0).sum();
    assert!((travelled - 0.01).abs() < 1e-15, "{travelled}");
}

#[test]
fn f32_and_f64_give_the_same_phases_and_outputs() {
    let (a, b) = (run::<f32>(), run::<f64>());
    assert_eq!(a.len(), b.len());
    for (k, (a, b)) in a.iter().zip(b.iter()).enumerate() {
        assert_eq!((a.phase, a.event, a.path_may_advance), (b.phase, b.event, b.path_may_advance), "tick {k}");
        assert!((a.gain_scale.to_f64() - b.gain_scale).abs() < 1e-7, "tick {k}");
        // Velocities within f32 rounding: 1e-7 of 0.05 m/s, except that the
        // last depart tick takes up the rounding of the f32 configuration
        // over the whole depart (20 ticks; f32 computes 19 full ticks and one
        // of 0.0499999858 m/s where f64 computes 20 full ones).
        let tol = if k == 40 { 20.0 * 1.2e-7 * 0.05 } else { 1.2e-7 * 0.05 };
        assert!((a.velocity.to_f64() - b.velocity).abs() < tol, "tick {k}: {} vs {}", a.velocity, b.velocity);
    }
    // The distances agree within f32 rounding of the 10 mm.
    let travel = |v: &mut dyn Iterator<Item = f64>| -> f64 { v.filter(|v| *v < 0.0).map(|v| -v * T_S).sum() };
    let (d32, d64) = (travel(&mut a.iter().map(|o| o.velocity.to_f64())), travel(&mut b.iter().map(|o| o.velocity)));
    assert!((d32 - d64).abs() < 1e-7 * 0.01, "{d32} vs {d64}");
    let m32 = PhaseMachine::<f32>::new(cfg()).unwrap();
    assert_eq!((m32.depart_ticks(), machine().depart_ticks()), (20, 20));
}

// ---------------------------------------------------------------------------
// Contact threshold and hysteresis
// ---------------------------------------------------------------------------

#[test]
fn contact_needs_a_force_strictly_above_the_threshold() {
    let mut m = machine_in(Approach);
    for _ in 0..50 {
        assert_eq!(tick(&mut m, 1.0, None).phase, Approach);
    }
    let out = tick(&mut m, 1.0f64.next_up(), None);
    assert_eq!(out.phase, Impact);
    assert_eq!(out.event.map(|e| e.reason), Some(PhaseReason::Contact));
    // |F|: a pull beyond the threshold is contact too.
    let mut m = machine_in(Approach);
    assert_eq!(tick(&mut m, -1.0, None).phase, Approach);
    assert_eq!(tick(&mut m, -1.5, None).phase, Impact);
}

#[test]
fn default_contact_threshold_is_perez_ubeda2020_one_newton() {
    assert_eq!(DEFAULT_CONTACT_THRESHOLD, 1.0);
    let c = PhaseConfig::<f64>::new(0.008, 0.01, 0.01);
    assert_eq!(c.contact_threshold, 1.0);
    let mut m = PhaseMachine::new(c).unwrap();
    tick(&mut m, 0.0, Some(Cmd::Approach));
    assert_eq!(tick(&mut m, 1.0, None).phase, Approach);
    assert_eq!(tick(&mut m, 1.01, None).phase, Impact);
}

#[test]
fn a_dip_between_the_thresholds_does_not_lose_contact() {
    let mut m = machine_in(Tracking);
    for f in [0.75, 0.5, 0.99, 1.0] {
        for _ in 0..100 {
            let out = tick(&mut m, f, None);
            assert_eq!(out.phase, Tracking, "F = {f}");
            assert_eq!(m.loss_count(), 0, "F = {f}: not below the loss threshold");
        }
    }
    // The same in Impact: the reach test is the only way out upwards.
    let mut m = machine_in(Impact);
    for _ in 0..100 {
        assert_eq!(tick(&mut m, 0.5, None).phase, Impact);
    }
}

#[test]
fn fewer_than_loss_ticks_below_does_not_lose_contact() {
    for loss_ticks in [1u32, 2, 3, 7] {
        let mut m = PhaseMachine::new(PhaseConfig { loss_ticks, ..cfg() }).unwrap();
        tick(&mut m, 0.0, Some(Cmd::Approach));
        tick(&mut m, 2.0, None);
        tick(&mut m, 5.0, None);
        assert_eq!(m.phase(), Tracking);
        // loss_ticks − 1 below, then one at the loss threshold (not below), repeatedly.
        for _ in 0..5 {
            for j in 1..loss_ticks {
                assert_eq!(tick(&mut m, 0.4999, None).phase, Tracking, "loss_ticks {loss_ticks}");
                assert_eq!(m.loss_count(), j);
            }
            assert_eq!(tick(&mut m, 0.5, None).phase, Tracking);
            assert_eq!(m.loss_count(), 0);
        }
        // loss_ticks below in a row: lost on exactly the last of them.
        for j in 1..=loss_ticks {
            let out = tick(&mut m, -0.25, None);
            let want = if j == loss_ticks { Lost } else { Tracking };
            assert_eq!(out.phase, want, "loss_ticks {loss_ticks}, below tick {j}");
        }
    }
}

#[test]
fn contact_lost_during_impact_is_detected_too() {
    let mut m = machine_in(Impact);
    let phases: Vec<Phase> = [0.1, 0.1, 0.1].iter().map(|&f| tick(&mut m, f, None).phase).collect();
    assert_eq!(phases, [Impact, Impact, Lost]);
}

#[test]
fn loss_is_looked_at_before_reach_in_impact() {
    // A reference of 0.25 N (reached by any force above −0.25 N with the
    // 0.5 N band) and a force of 0.3 N, below the loss threshold.
    let low = PhaseInput { force: 0.3, force_ref: 0.25, command: None };
    // With 3 loss ticks, the first such tick reaches the reference.
    let mut m = machine_in(Impact);
    let out = m.step(&low);
    assert_eq!(out.event.map(|e| e.reason), Some(PhaseReason::ReferenceReached));
    // With 1 loss tick, the same tick loses contact first.
    let mut m = PhaseMachine::new(PhaseConfig { loss_ticks: 1, ..cfg() }).unwrap();
    tick(&mut m, 0.0, Some(Cmd::Approach));
    tick(&mut m, 2.0, None);
    let out = m.step(&low);
    assert_eq!(out.event.map(|e| e.reason), Some(PhaseReason::ContactLost));
}

#[test]
fn reach_band_zero_means_reaching_or_crossing_the_reference() {
    let mut m = PhaseMachine::new(PhaseConfig { reach_band: 0.0, ..cfg() }).unwrap();
    tick(&mut m, 0.0, Some(Cmd::Approach));
    tick(&mut m, 2.0, None);
    assert_eq!(tick(&mut m, 5.0f64.next_down(), None).phase, Impact);
    assert_eq!(tick(&mut m, 5.0, None).phase, Tracking);
}

// ---------------------------------------------------------------------------
// Contact loss and re-approach against a spring surface
// ---------------------------------------------------------------------------

/// A unilateral spring surface `F = k max(0, x − s)`, `k = 5000 N/m`, and a
/// robot that moves exactly as commanded, `x(t+1) = x(t) + v(t) T`: the
/// machine's velocity when the law is not in charge; in Impact/Tracking a P
/// law on a velocity loop, `v = g K_p (f_d − F)` with `K_p = 0.002 m/(N s)`
/// and `g` the gain scale (the caller's side). Per tick the force error then
/// shrinks by `1 − k K_p T g`: 0.975 at impact (g = 0.25), 0.9 tracking.
///
/// Hand-worked ticks:
/// - approach from x = 0 at 0.2 mm per tick, surface at 4.1 mm: penetration
///   at tick t is `0.2 t − 4.1` mm; 0.1 mm (0.5 N) at t = 21, 0.3 mm (1.5 N)
///   at t = 22: contact at 22;
/// - impact from 1.5 N: error `3.5 · 0.975^n` is first <= 0.5 N at n = 77
///   (0.498; 0.511 at n = 76): tracking at 99;
/// - at tick 300 the surface drops by 3.05 mm (the workpiece's shape
///   changes). The robot pressed in by F/k = 1 mm, so the penetration is
///   `−2.05 + 0.1 (t − 300)` mm: the tracking law at F = 0 moves 0.1 mm per
///   tick, and so does the re-approach at 0.01 m/s. Zero force at 300, 301,
///   302: lost at 302; 0.15 mm (0.75 N) at 322, 0.25 mm (1.25 N) at 323:
///   re-contact at 323;
/// - impact from 1.25 N: `3.75 · 0.975^n <= 0.5` first at n = 80 (0.495;
///   0.507 at 79): tracking at 403.
#[test]
fn contact_loss_re_approaches_at_the_bounded_speed_and_re_enters_through_impact() {
    let (k, kp) = (5000.0, 0.002);
    let (mut x, mut s): (f64, f64) = (0.0, 0.0041);
    let mut m = machine();
    let mut trace = Vec::new();
    for t in 0..500 {
        if t == 300 {
            s += 0.00305;
        }
        let f = k * (x - s).max(0.0);
        let out = tick(&mut m, f, (t == 0).then_some(Cmd::Approach));
        let v = if out.gain_scale > 0.0 { out.gain_scale * kp * (F_D - f) } else { out.velocity };
        x += v * T_S;
        trace.push(out);
    }
    let events: Vec<(usize, Phase, Phase)> =
        trace.iter().enumerate().filter_map(|(t, o)| o.event.map(|e| (t, e.from, e.to))).collect();
    assert_eq!(
        events,
        [
            (0, Idle, Approach),
            (22, Approach, Impact),
            (99, Impact, Tracking),
            (302, Tracking, Lost),
            (323, Lost, Impact),
            (403, Impact, Tracking),
        ]
    );
    for (t, o) in trace.iter().enumerate().take(323).skip(302) {
        assert_eq!(o.phase, Lost, "tick {t}");
        assert_eq!(o.gain_scale, 0.0, "tick {t}: the law is frozen while lost");
        assert!(o.velocity > 0.0 && o.velocity <= 0.01, "tick {t}: re-approach at {} m/s", o.velocity);
        assert!(!o.path_may_advance, "tick {t}");
    }
    // Re-contact goes through Impact at the reduced gain, the path waits.
    for o in &trace[323..403] {
        assert_eq!((o.phase, o.gain_scale, o.velocity, o.path_may_advance), (Impact, 0.25, 0.0, false));
    }
    assert!(trace[403..].iter().all(|o| o.phase == Tracking && o.path_may_advance));
}

// ---------------------------------------------------------------------------
// Depart
// ---------------------------------------------------------------------------

fn depart_velocities(m: &mut PhaseMachine<f64>) -> Vec<f64> {
    let mut v = Vec::new();
    let first = tick(m, 5.0, Some(Cmd::Depart));
    assert_eq!(first.phase, Depart);
    v.push(first.velocity);
    loop {
        let out = tick(m, 0.0, None);
        if out.phase != Depart {
            assert_eq!(out.phase, Done);
            assert_eq!(out.event.map(|e| e.reason), Some(PhaseReason::Departed));
            assert_eq!(out.velocity, 0.0);
            return v;
        }
        v.push(out.velocity);
        assert!(v.len() < 10_000);
    }
}

#[test]
fn depart_covers_the_configured_distance_and_ends() {
    let mut m = machine_in(Tracking);
    let v = depart_velocities(&mut m);
    assert_eq!(v.len(), 20);
    assert!(v.iter().all(|&v| v == -0.05));
    let d: f64 = v.iter().map(|v| -v * T_S).sum();
    assert!((d - 0.01).abs() < 1e-15);
    // A distance that is not a whole number of ticks: 12.3 mm at 0.5 mm per
    // tick is 24 full ticks and a last one of 0.3 mm (0.03 m/s).
    let mut m = PhaseMachine::new(PhaseConfig { depart_distance: 0.0123, ..cfg() }).unwrap();
    assert_eq!(m.depart_ticks(), 25);
    let v = depart_velocities(&mut m);
    assert_eq!(v.len(), 25);
    assert!(v[..24].iter().all(|&v| v == -0.05));
    assert!((v[24] + 0.03).abs() < 1e-12, "{}", v[24]);
    let d: f64 = v.iter().map(|v| -v * T_S).sum();
    assert!((d - 0.0123).abs() < 1e-15, "{d}");
    // Nemec & Zlajpah 1994 Fig. 8, DEPART FOR 0 -10 0 at SPEED-bounded 10 mm/s in 10 ms
    // ticks: 100 ticks.
    let m = PhaseMachine::new(PhaseConfig { depart_speed: 0.01, ..cfg() }).unwrap();
    assert_eq!(m.depart_ticks(), 100);
}

#[test]
fn done_accepts_a_new_approach() {
    let mut m = machine_in(Done);
    let out = tick(&mut m, 0.0, Some(Cmd::Approach));
    assert_eq!((out.phase, out.rejected), (Approach, None));
}

#[test]
fn a_held_tick_during_depart_does_not_count_as_travel() {
    // NaN force on every 4th tick: held, no motion. The 20 motion ticks are
    // 0–3, 5–7, 9–11, 13–15, 17–19, 21–23, 25; Done at 26.
    let mut m = machine_in(Idle);
    let mut d = 0.0;
    let mut motion = Vec::new();
    for t in 0..40 {
        let f = if t % 4 == 0 && t > 0 { f64::NAN } else { 0.0 };
        let out = tick(&mut m, f, (t == 0).then_some(Cmd::Depart));
        if f.is_nan() {
            assert_eq!((out.phase, out.velocity, out.fault.is_some()), (Depart, 0.0, true), "tick {t}");
        }
        if out.velocity != 0.0 {
            motion.push(t);
        }
        d -= out.velocity * T_S;
        if out.phase == Done {
            assert_eq!(t, 26);
            break;
        }
    }
    let want: Vec<i32> = (0..26).filter(|t| t % 4 != 0 || *t == 0).collect();
    assert_eq!(motion, want);
    assert!((d - 0.01).abs() < 1e-15, "{d}");
}

// ---------------------------------------------------------------------------
// Commands
// ---------------------------------------------------------------------------

#[test]
fn commands_are_accepted_exactly_where_documented() {
    let all = [Idle, Approach, Impact, Tracking, Lost, Depart, Done];
    for &p in &all {
        for c in [Cmd::Approach, Cmd::Depart, Cmd::Abort] {
            let mut m = machine_in(p);
            // A force that triggers no automatic rule in any phase.
            let force = if p.law_active() { 3.0 } else { 0.75 };
            let out = tick(&mut m, force, Some(c));
            let want = match (c, p) {
                (Cmd::Approach, Idle | Done) => Some(Approach),
                (Cmd::Approach, _) => None,
                (Cmd::Depart, Depart) => None,
                (Cmd::Depart, _) => Some(Depart),
                (Cmd::Abort, Idle) => Some(Idle),
                (Cmd::Abort, _) => Some(Idle),
            };
            match want {
                Some(to) => {
                    assert_eq!(out.phase, to, "{c:?} in {p:?}");
                    assert_eq!(out.rejected, None, "{c:?} in {p:?}");
                    let ev = if to == p {
                        None
                    } else {
                        Some(PhaseEvent { from: p, to, reason: PhaseReason::Commanded(c) })
                    };
                    assert_eq!(out.event, ev, "{c:?} in {p:?}");
                }
                None => {
                    assert_eq!((out.phase, out.event, out.rejected), (p, None, Some(c)), "{c:?} in {p:?}");
                }
            }
        }
    }
}

#[test]
fn abort_stops_from_tracking() {
    let mut m = machine_in(Tracking);
    let out = tick(&mut m, 5.0, Some(Cmd::Abort));
    assert_eq!((out.phase, out.gain_scale, out.velocity, out.path_may_advance), (Idle, 0.0, 0.0, false));
    // Idle stays idle whatever the force.
    assert_eq!(tick(&mut m, 50.0, None).phase, Idle);
}

// ---------------------------------------------------------------------------
// Non-finite input
// ---------------------------------------------------------------------------

#[test]
fn non_finite_force_never_causes_a_transition_and_is_reported() {
    let all = [Idle, Approach, Impact, Tracking, Lost, Depart, Done];
    for &p in &all {
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let mut m = machine_in(p);
            for _ in 0..10 {
                let out = tick(&mut m, bad, None);
                assert_eq!((out.phase, out.event), (p, None), "{bad} in {p:?}");
                assert_eq!(out.fault, Some(PhaseFault::NotFinite { signal: PhaseSignal::Force }), "{bad} in {p:?}");
                assert_eq!((out.gain_scale, out.velocity, out.path_may_advance), (0.0, 0.0, false), "{bad} in {p:?}");
            }
            // Commands other than Abort are rejected on a faulted tick.
            for c in [Cmd::Approach, Cmd::Depart] {
                let out = tick(&mut m, bad, Some(c));
                assert_eq!((out.phase, out.event, out.rejected), (p, None, Some(c)), "{c:?}, {bad} in {p:?}");
            }
            let out = tick(&mut m, bad, Some(Cmd::Abort));
            assert_eq!(out.phase, Idle);
            assert_eq!(out.fault, Some(PhaseFault::NotFinite { signal: PhaseSignal::Force }));
        }
    }
}

#[test]
fn non_finite_reference_is_a_fault_only_where_it_is_read() {
    for &p in &[Impact, Tracking] {
        let mut m = machine_in(p);
        // A force that would reach any finite reference (and is far from lost).
        let out = m.step(&PhaseInput { force: 100.0, force_ref: f64::NAN, command: None });
        assert_eq!((out.phase, out.event), (p, None));
        assert_eq!(out.fault, Some(PhaseFault::NotFinite { signal: PhaseSignal::ForceRef }));
        assert_eq!(out.gain_scale, 0.0, "the law is frozen on a held tick");
    }
    let mut m = machine_in(Approach);
    let out = m.step(&PhaseInput { force: 2.0, force_ref: f64::NAN, command: None });
    assert_eq!((out.phase, out.fault), (Impact, None));
}

#[test]
fn a_faulted_tick_holds_the_loss_count() {
    let mut m = machine_in(Tracking);
    tick(&mut m, 0.0, None);
    tick(&mut m, 0.0, None);
    assert_eq!(m.loss_count(), 2);
    for _ in 0..5 {
        tick(&mut m, f64::NAN, None);
        assert_eq!((m.phase(), m.loss_count()), (Tracking, 2));
    }
    assert_eq!(tick(&mut m, 0.0, None).phase, Lost);
}

#[test]
fn messages_name_the_phases_and_the_reason() {
    let e = PhaseEvent { from: Approach, to: Impact, reason: PhaseReason::Contact };
    assert_eq!(e.to_string(), "approach -> impact (contact force above threshold)");
    let e = PhaseEvent { from: Tracking, to: Idle, reason: PhaseReason::Commanded(Cmd::Abort) };
    assert_eq!(e.to_string(), "tracking -> idle (abort command)");
    assert_eq!(PhaseFault::NotFinite { signal: PhaseSignal::Force }.to_string(), "normal force is not finite");
}

// ---------------------------------------------------------------------------
// Properties over arbitrary force sequences
// ---------------------------------------------------------------------------

fn wild_force() -> impl Strategy<Value = f64> {
    prop_oneof![
        6 => -2.0..8.0f64,
        2 => prop_oneof![Just(0.0), Just(0.5), Just(1.0), Just(4.5), Just(5.0)],
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(f64::NEG_INFINITY),
        1 => prop_oneof![Just(1e308), Just(-1e308), Just(f64::MIN_POSITIVE)],
    ]
}

fn wild_ref() -> impl Strategy<Value = f64> {
    prop_oneof![8 => 0.0..10.0f64, 1 => Just(f64::NAN), 1 => Just(f64::INFINITY), 1 => Just(-1e308)]
}

fn command() -> impl Strategy<Value = Option<Cmd>> {
    prop_oneof![
        40 => Just(None),
        2 => Just(Some(Cmd::Approach)),
        1 => Just(Some(Cmd::Depart)),
        1 => Just(Some(Cmd::Abort)),
    ]
}

fn check_invariants<T: Scalar>(
    m: &mut PhaseMachine<T>,
    steps: &[(f64, f64, Option<Cmd>)],
) -> Result<(), TestCaseError> {
    let c = *m.config();
    let (approach, reapproach, depart) = (c.approach_speed, c.reapproach_speed, c.depart_speed);
    let mut prev = m.phase();
    for &(f, fd, cmd) in steps {
        let out = m.step(&PhaseInput { force: T::of(f), force_ref: T::of(fd), command: cmd });
        prop_assert!(out.velocity.finite() && out.gain_scale.finite());
        prop_assert!(out.velocity <= approach && out.velocity >= -depart, "v = {}", out.velocity);
        prop_assert!(out.velocity.abs() <= approach || out.velocity < T::zero());
        prop_assert!(out.gain_scale >= T::zero() && out.gain_scale <= T::one());
        prop_assert_eq!(out.phase, m.phase());
        // Exactly one event per phase change, and none otherwise.
        match out.event {
            Some(e) => prop_assert!(e.from == prev && e.to == out.phase && e.from != e.to, "{:?}", e),
            None => prop_assert_eq!(out.phase, prev),
        }
        // Faulted ticks never transition, unless aborted.
        if out.fault.is_some() && cmd != Some(Cmd::Abort) {
            prop_assert!(out.event.is_none());
        }
        if out.fault.is_some() {
            prop_assert!(out.velocity == T::zero() && out.gain_scale == T::zero() && !out.path_may_advance);
        }
        // The law only runs in contact; into the surface only when approaching.
        prop_assert!(out.gain_scale == T::zero() || out.phase.law_active());
        prop_assert!(out.velocity <= T::zero() || matches!(out.phase, Approach | Lost));
        if out.phase == Lost {
            prop_assert!(out.velocity <= reapproach);
        }
        prop_assert!(!out.path_may_advance || out.phase == Tracking);
        prev = out.phase;
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn arbitrary_forces_keep_outputs_bounded_and_events_exact(
        steps in prop::collection::vec((wild_force(), wild_ref(), command()), 1..400),
    ) {
        check_invariants(&mut PhaseMachine::<f64>::new(cfg()).unwrap(), &steps)?;
        check_invariants(&mut PhaseMachine::<f32>::new(cfg()).unwrap(), &steps)?;
    }

    #[test]
    fn arbitrary_valid_configs_keep_outputs_bounded(
        contact in 0.01..10.0f64,
        loss_frac in 0.0..0.99f64,
        loss_ticks in 1u32..10,
        band in 0.0..2.0f64,
        scale in 0.001..1.0f64,
        approach in 1e-4..1.0f64,
        reapproach_frac in 0.01..1.0f64,
        depart in 1e-4..1.0f64,
        distance in 1e-4..0.05f64,
        steps in prop::collection::vec((wild_force(), wild_ref(), command()), 1..300),
    ) {
        let c = PhaseConfig {
            period: 0.008,
            contact_threshold: contact,
            loss_threshold: contact * loss_frac,
            loss_ticks,
            reach_band: band,
            impact_gain_scale: scale,
            approach_speed: approach,
            reapproach_speed: approach * reapproach_frac,
            depart_speed: depart,
            depart_distance: distance,
        };
        let mut m = PhaseMachine::new(c).unwrap();
        // Σ|v|T of a depart equals the distance (up to the dropped residue).
        let n = m.depart_ticks() as f64;
        prop_assert!(n * depart * 0.008 >= distance * (1.0 - 1e-6) - 1e-15);
        prop_assert!((n - 1.0) * depart * 0.008 < distance);
        check_invariants(&mut m, &steps)?;
    }
}

// ---------------------------------------------------------------------------
// Configuration errors: one per rule
// ---------------------------------------------------------------------------

fn refused(c: PhaseConfig<f64>) -> ConfigError {
    PhaseMachine::new(c).unwrap_err()
}

fn assert_err(e: ConfigError, field: &str, value: f64, rule: Rule) {
    assert_eq!(e.block, "PhaseMachine");
    assert_eq!((e.field, e.axis, e.rule), (field, None, rule), "{e}");
    assert!(e.value == value || (e.value.is_nan() && value.is_nan()), "{e}");
}

#[test]
fn period_must_be_positive_and_finite() {
    assert_err(refused(PhaseConfig { period: 0.0, ..cfg() }), "period", 0.0, Rule::Positive);
    assert_err(refused(PhaseConfig { period: f64::NAN, ..cfg() }), "period", f64::NAN, Rule::Finite);
}

#[test]
fn thresholds_must_be_non_negative() {
    assert_err(refused(PhaseConfig { contact_threshold: -1.0, ..cfg() }), "contact_threshold", -1.0, Rule::NonNegative);
    assert_err(refused(PhaseConfig { loss_threshold: -0.1, ..cfg() }), "loss_threshold", -0.1, Rule::NonNegative);
    assert_err(
        refused(PhaseConfig { contact_threshold: f64::INFINITY, ..cfg() }),
        "contact_threshold",
        f64::INFINITY,
        Rule::Finite,
    );
}

#[test]
fn loss_threshold_must_be_below_the_contact_threshold() {
    let rule = Rule::BelowField("contact_threshold");
    assert_err(refused(PhaseConfig { loss_threshold: 1.0, ..cfg() }), "loss_threshold", 1.0, rule);
    assert_err(refused(PhaseConfig { loss_threshold: 2.0, ..cfg() }), "loss_threshold", 2.0, rule);
    // Zero contact threshold leaves no room for a loss threshold.
    let c = PhaseConfig { contact_threshold: 0.0, loss_threshold: 0.0, ..cfg() };
    assert_err(refused(c), "loss_threshold", 0.0, rule);
    assert!(PhaseMachine::new(PhaseConfig { loss_threshold: 0.0, ..cfg() }).is_ok());
}

#[test]
fn loss_ticks_must_be_at_least_one() {
    assert_err(refused(PhaseConfig { loss_ticks: 0, ..cfg() }), "loss_ticks", 0.0, Rule::AtLeast(1.0));
}

#[test]
fn reach_band_must_be_non_negative() {
    assert_err(refused(PhaseConfig { reach_band: -0.5, ..cfg() }), "reach_band", -0.5, Rule::NonNegative);
}

#[test]
fn impact_gain_scale_must_lie_in_zero_one() {
    let rule = Rule::Within(Interval::open_closed(0.0, 1.0));
    assert_err(refused(PhaseConfig { impact_gain_scale: 0.0, ..cfg() }), "impact_gain_scale", 0.0, rule);
    assert_err(refused(PhaseConfig { impact_gain_scale: 1.5, ..cfg() }), "impact_gain_scale", 1.5, rule);
    assert!(PhaseMachine::new(PhaseConfig { impact_gain_scale: 1.0, ..cfg() }).is_ok());
}

#[test]
fn speeds_must_be_positive() {
    assert_err(refused(PhaseConfig { approach_speed: 0.0, ..cfg() }), "approach_speed", 0.0, Rule::Positive);
    assert_err(refused(PhaseConfig { reapproach_speed: -0.01, ..cfg() }), "reapproach_speed", -0.01, Rule::Positive);
    assert_err(refused(PhaseConfig { depart_speed: 0.0, ..cfg() }), "depart_speed", 0.0, Rule::Positive);
}

#[test]
fn reapproach_speed_must_not_exceed_the_approach_speed() {
    let c = PhaseConfig { reapproach_speed: 0.021, ..cfg() };
    assert_err(refused(c), "reapproach_speed", 0.021, Rule::AtMost(0.02));
    assert!(PhaseMachine::new(PhaseConfig { reapproach_speed: 0.02, ..cfg() }).is_ok());
}

#[test]
fn depart_distance_must_be_positive_and_reachable() {
    assert_err(refused(PhaseConfig { depart_distance: 0.0, ..cfg() }), "depart_distance", 0.0, Rule::Positive);
    // More than u32::MAX ticks of 0.5 mm.
    let max = 0.05 * 0.01 * f64::from(u32::MAX);
    assert_err(refused(PhaseConfig { depart_distance: 3e6, ..cfg() }), "depart_distance", 3e6, Rule::AtMost(max));
    // depart_speed · period overflows.
    let c = PhaseConfig { depart_speed: 1e300, period: 1e10, ..cfg() };
    assert_err(refused(c), "depart_speed", 1e300, Rule::AtMost(f64::MAX / 1e10));
}

#[test]
fn errors_read_well() {
    let e = refused(PhaseConfig { loss_threshold: 1.0, ..cfg() });
    assert_eq!(e.to_string(), "PhaseMachine: `loss_threshold` = 1 must be less than `contact_threshold`");
    let e = PhaseMachine::<f32>::new(PhaseConfig { impact_gain_scale: 0.0, ..cfg() }).unwrap_err();
    assert_eq!(e.to_string(), "PhaseMachine: `impact_gain_scale` = 0 must lie in (0, 1]");
}
