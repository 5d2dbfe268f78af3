//! The `phase` target: the task phase machine under arbitrary configurations
//! and inputs.
//!
//! The input decodes into a [`PhaseConfig`] (plausible or wild, see
//! [`super::decode`]), `f32` or `f64`, then a sequence of ticks: forces that
//! hold, drift, jump, sit exactly on a threshold or are wild; force
//! references mostly constant, sometimes wild; commands now and then.
//!
//! # Claims checked on every tick
//!
//! The documentation of [`PhaseMachine`] is the oracle:
//!
//! 1. Nothing panics; `gain_scale` and `velocity` are finite.
//! 2. The fault is reported exactly when the force, or in Impact/Tracking the
//!    reference, is not finite; a faulted tick outputs a stop (gain 0,
//!    velocity 0, no path advance) and makes no automatic transition.
//! 3. Commands: Abort goes to Idle from any other phase, faulted or not;
//!    Approach is accepted only in Idle and Done, Depart everywhere but in
//!    Depart, neither on a faulted tick; a command not carried out is
//!    reported in `rejected`, and no other is.
//! 4. Automatic transitions follow the table of the type's documentation
//!    (contact strictly above `contact_threshold`, loss after `loss_ticks`
//!    ticks in a row strictly below `loss_threshold` with the loss rule
//!    before the reach rule, reach at `F >= f_d − reach_band`, done after
//!    `depart_ticks` motion ticks), one per tick at most, and the event
//!    names the phases before and after.
//! 5. Outputs follow the per-phase table; `velocity` is always within
//!    `[−depart_speed, approach_speed]`; a depart commands `−depart_speed`
//!    on every tick but possibly a slower last one, and a completed depart
//!    has covered `depart_distance` (to `1e-6` of it, the documented
//!    residue).

use core::fmt::Debug;

use forcectl::{
    Phase, PhaseCommand, PhaseConfig, PhaseFault, PhaseInput, PhaseMachine, PhaseOutput, PhaseReason, PhaseSignal,
    Scalar,
};

use super::decode::{Source, epsilon_of_size, tiny_of_size};

/// Ticks after which a run stops even if input is left.
pub const MAX_TICKS: usize = 8192;

/// Runs one fuzz input; panics when a claim fails.
pub fn run(data: &[u8]) {
    let mut s = Source::new(data);
    if s.byte() & 1 == 1 { run_typed::<f32>(&mut s) } else { run_typed::<f64>(&mut s) }
}

pub(crate) fn decode<T: Scalar>(s: &mut Source, w: bool) -> PhaseConfig<T> {
    let period = s.field(w, |s| s.log_range(1e-3, 0.02));
    let contact = s.field(w, |s| if s.chance(128) { 1.0 } else { s.log_range(0.01, 10.0) });
    let loss = s.field(w, |s| if s.chance(32) { 0.0 } else { contact * s.range(0.0, 0.99) });
    let approach = s.field(w, |s| s.log_range(1e-4, 1.0));
    let depart = s.field(w, |s| s.log_range(1e-4, 1.0));
    let f = |x: f64| T::of(x);
    PhaseConfig {
        period: f(period),
        contact_threshold: f(contact),
        loss_threshold: f(loss),
        loss_ticks: if w && s.rarely(64) { s.u32() } else { 1 + u32::from(s.byte() % 8) },
        reach_band: f(s.field(w, |s| if s.chance(128) { 0.0 } else { s.range(0.0, 2.0) })),
        impact_gain_scale: f(s.field(w, |s| s.range(0.01, 1.0))),
        approach_speed: f(approach),
        reapproach_speed: f(s.field(w, |s| approach * s.range(0.01, 1.0))),
        depart_speed: f(depart),
        // Up to a few hundred ticks, so that departs complete within a run.
        depart_distance: f(s.field(w, |s| depart * period * s.range(0.3, 300.0))),
    }
}

fn run_typed<T: Scalar + Debug>(s: &mut Source) {
    let wild = s.rarely(64);
    let cfg = decode::<T>(s, wild);
    let mut m = match PhaseMachine::new(cfg) {
        Ok(m) => m,
        Err(e) => {
            let msg = e.to_string();
            assert!(wild, "a valid phase configuration was refused: {msg}");
            assert!(msg.contains(e.field), "error message without its field: {msg}");
            return;
        }
    };
    assert!(m.depart_ticks() >= 1, "a depart of no ticks");
    let mut shadow = Shadow { below: 0, departed: 0, travelled: 0.0, whole: false };
    let (mut force, mut force_ref) = (0.0_f64, s.range(0.0, 50.0));
    for _ in 0..MAX_TICKS {
        if s.is_empty() {
            break;
        }
        force = match s.byte() {
            0..=119 => force + s.range(-0.5, 0.5),
            120..=169 => s.range(-2.0, 2.0 * force_ref + 2.0),
            170..=199 => {
                let c = m.config();
                let edges = [c.contact_threshold, c.loss_threshold, T::of(force_ref) - c.reach_band];
                edges[usize::from(s.byte()) % 3].to_f64()
            }
            200..=219 => 0.0,
            220..=239 => s.wild(),
            _ => force,
        };
        if !force.is_finite() && s.chance(128) {
            force = 0.0; // leave the wild value on the next tick
        }
        if s.chance(8) {
            force_ref = if s.chance(128) { s.range(0.0, 50.0) } else { s.wild() };
        }
        let command = match s.byte() {
            0..=7 => Some(PhaseCommand::Approach),
            8..=11 => Some(PhaseCommand::Depart),
            12..=13 => Some(PhaseCommand::Abort),
            _ => None,
        };
        let x = PhaseInput { force: T::of(force), force_ref: T::of(force_ref), command };
        let before = m.phase();
        let out = m.step(&x);
        check(&m, &mut shadow, before, &x, &out);
    }
}

/// What the machine's documentation says it counts.
struct Shadow {
    /// Consecutive ticks below the loss threshold in Impact/Tracking.
    below: u32,
    /// Depart motion ticks so far.
    departed: u32,
    /// `Σ |v| T` of the current depart.
    travelled: f64,
    /// Whether the current depart was followed from its first tick.
    whole: bool,
}

fn check<T: Scalar + Debug>(m: &PhaseMachine<T>, sh: &mut Shadow, p: Phase, x: &PhaseInput<T>, out: &PhaseOutput<T>) {
    let c = m.config();
    let ctx = || format!("{p:?} with {x:?} gave {out:?}");

    // Claim 1, 2.
    assert!(out.gain_scale.finite() && out.velocity.finite(), "{}", ctx());
    let fault = if !x.force.finite() {
        Some(PhaseFault::NotFinite { signal: PhaseSignal::Force })
    } else if p.law_active() && !x.force_ref.finite() {
        Some(PhaseFault::NotFinite { signal: PhaseSignal::ForceRef })
    } else {
        None
    };
    assert_eq!(out.fault, fault, "fault: {}", ctx());

    // Claim 3: the command.
    let (commanded, rejected) = match x.command {
        Some(PhaseCommand::Abort) if p != Phase::Idle => (Some(Phase::Idle), None),
        Some(PhaseCommand::Abort) | None => (None, None),
        Some(PhaseCommand::Approach) if fault.is_none() && matches!(p, Phase::Idle | Phase::Done) => {
            (Some(Phase::Approach), None)
        }
        Some(PhaseCommand::Depart) if fault.is_none() && p != Phase::Depart => (Some(Phase::Depart), None),
        Some(cmd) => (None, Some(cmd)),
    };
    assert_eq!(out.rejected, rejected, "rejected: {}", ctx());

    // Claim 4: the automatic rules, counted as documented.
    let automatic = if commanded.is_some() || fault.is_some() {
        None
    } else {
        let f = x.force.abs();
        match p {
            Phase::Approach | Phase::Lost if f > c.contact_threshold => Some((Phase::Impact, PhaseReason::Contact)),
            Phase::Impact | Phase::Tracking => {
                let lost = if f < c.loss_threshold {
                    sh.below = sh.below.saturating_add(1);
                    sh.below >= c.loss_ticks
                } else {
                    sh.below = 0;
                    false
                };
                if lost {
                    Some((Phase::Lost, PhaseReason::ContactLost))
                } else if p == Phase::Impact && x.force >= x.force_ref - c.reach_band {
                    Some((Phase::Tracking, PhaseReason::ReferenceReached))
                } else {
                    None
                }
            }
            Phase::Depart if sh.departed >= m.depart_ticks() => Some((Phase::Done, PhaseReason::Departed)),
            _ => None,
        }
    };
    let expected = match (commanded, x.command) {
        (Some(to), Some(cmd)) => Some((to, PhaseReason::Commanded(cmd))),
        _ => automatic,
    };
    match (expected, out.event) {
        (None, None) => assert_eq!(out.phase, p, "phase changed without an event: {}", ctx()),
        (Some((to, reason)), Some(e)) => {
            assert_eq!((e.from, e.to, e.reason), (p, to, reason), "event: {}", ctx());
            assert_eq!(out.phase, to, "phase: {}", ctx());
        }
        _ => panic!("expected transition {expected:?}: {}", ctx()),
    }
    assert_eq!(m.phase(), out.phase, "phase(): {}", ctx());
    if let Some((to, _)) = expected {
        // Entering a phase restarts both counts.
        sh.below = 0;
        sh.departed = 0;
        if to == Phase::Depart {
            sh.travelled = 0.0;
            sh.whole = true;
        }
        if p == Phase::Depart && to == Phase::Done && sh.whole {
            check_depart(m, sh.travelled);
        }
        if to != Phase::Depart {
            sh.whole = false;
        }
    }
    assert_eq!(m.loss_count(), sh.below, "loss count: {}", ctx());

    // Claim 5: the outputs of the phase.
    let speed_max = c.approach_speed.to_f64();
    let v = out.velocity.to_f64();
    assert!(v >= -c.depart_speed.to_f64() && v <= speed_max, "velocity: {}", ctx());
    if fault.is_some() {
        let stop = (out.gain_scale, out.velocity, out.path_may_advance);
        assert_eq!(stop, (T::zero(), T::zero(), false), "a faulted tick did not stop: {}", ctx());
        return;
    }
    let (gain, velocity, advance) = match out.phase {
        Phase::Idle | Phase::Done => (T::zero(), T::zero(), false),
        Phase::Approach => (T::zero(), c.approach_speed, false),
        Phase::Impact => (c.impact_gain_scale, T::zero(), false),
        Phase::Tracking => (T::one(), T::zero(), true),
        Phase::Lost => (T::zero(), c.reapproach_speed, false),
        Phase::Depart => {
            sh.departed += 1;
            sh.travelled += -v * c.period.to_f64();
            let last = sh.departed == m.depart_ticks();
            assert!(v < 0.0 && (last || out.velocity == -c.depart_speed), "depart velocity: {}", ctx());
            (T::zero(), out.velocity, false)
        }
    };
    assert_eq!((out.gain_scale, out.velocity, out.path_may_advance), (gain, velocity, advance), "outputs: {}", ctx());
}

/// A depart followed from its first tick to Done covered its distance.
fn check_depart<T: Scalar>(m: &PhaseMachine<T>, travelled: f64) {
    let c = m.config();
    let (d, step) = (c.depart_distance.to_f64(), (c.depart_speed.to_f64()) * c.period.to_f64());
    let eps = epsilon_of_size(core::mem::size_of::<T>());
    // The last tick's speed `residue / T` is rounded to `T` (absolutely, to
    // the smallest normal number, when it is subnormal).
    let tiny = tiny_of_size(core::mem::size_of::<T>()) * c.period.to_f64();
    let tol = 1e-6 * d + 4.0 * eps * step + 1e-12 * d + 4.0 * tiny;
    // The documented exception: a distance whose residue per period
    // underflows in `T` is covered by one full tick.
    let one_full_tick = m.depart_ticks() == 1 && (travelled - step).abs() <= 4.0 * eps * step;
    assert!(
        (travelled - d).abs() <= tol || one_full_tick,
        "depart covered {travelled:e}, not {d:e} ({} ticks)",
        m.depart_ticks()
    );
}
