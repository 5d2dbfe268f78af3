//! The phases of a contact task: approach, impact, force tracking, contact
//! loss, depart.
//!
//! A force-controlled task does not start in contact. Pérez-Ubeda et al. 2020
//! (§5.3 and Fig. 5) plans every experiment the same way: a free
//! movement towards the workpiece at constant speed; force control from the
//! moment the measured force surpasses 1 N; an *impact* phase with a
//! proportional gain of lower value until the reference force is reached;
//! then the lateral motion along the surface while the force is kept. Pérez-Ubeda et al. 2020
//! §3 explains the reduced gain: the change from free to constrained motion
//! is the most critical part of the task, and Zotovic & Valera (Pérez-Ubeda et al. 2020
//! ref. 32) attenuate the impact by switching off the proportional and
//! feed-forward terms, so that the energy of the impact is dissipated. Nemec & Zlajpah 1994
//! (Nemec & Zlajpah 1994, §3–4, Fig. 8) writes the same task as an RRL
//! program: `MAXSP`/`SPEED` bound the speeds, `APPRO TO p FOR d` brings the
//! tool to a point above the surface, `FTRACK c1 .. c6 UNTIL ...` tracks
//! force while moving along the free axes, `DEPART FOR d` moves away.
//!
//! [`PhaseMachine`] decides, every main tick, what the *normal* (the
//! force-controlled direction of the contact) is doing. It does not run the
//! force law: its [`PhaseOutput`] tells the caller (the composed controller)
//! whether the law is in charge and at which gain scale, which velocity to
//! command along the normal when it is not, and whether the path along the
//! free axes may advance. The mapping to Nemec & Zlajpah's program: `APPRO TO p FOR d`
//! is an ordinary position move done in [`Phase::Idle`]; `FTRACK ... UNTIL`
//! is [`PhaseCommand::Approach`] followed by [`Phase::Approach`] →
//! [`Phase::Impact`] → [`Phase::Tracking`] until the task's stop condition;
//! `DEPART FOR d` is [`PhaseCommand::Depart`]. `SPEED` and `MAXSP` bound the
//! speeds configured here (the [`Guard`](crate::Guard) enforces them again).
//!
//! # Sign conventions and units
//!
//! Along the normal, positive is *into* the surface: the pressing direction,
//! the direction in which the measured force grows, the same direction as
//! the force laws' output `u` (see [`crate::law`]). Pérez-Ubeda et al.'s "free movement
//! in the minus Z direction" is a positive normal velocity in this
//! convention. Forces in N (positive = pressing), speeds in m/s (rad/s for a
//! rotational normal), distances in m (rad), the period in s, counts in
//! ticks of [`PhaseMachine::step`].
//!
//! One machine handles one contact normal, so it is generic over the scalar
//! only, not over an axis count: a task with several force-controlled
//! directions (Nemec & Zlajpah's `FSEL 0 1 0 0 2 3`) has one contact normal (the
//! force) and the others are torques kept at zero, which need no phases.

use core::fmt;

use crate::Scalar;
use crate::error::{ConfigError, Interval, Rule};
use crate::validate::Check;

const CHECK: Check = Check::new("PhaseMachine");

/// The contact threshold of Pérez-Ubeda et al. 2020 §5.3: force control starts when the
/// measured force surpasses 1 N.
pub const DEFAULT_CONTACT_THRESHOLD: f64 = 1.0;

/// A residue of the depart distance below this fraction of it is not worth
/// a tick of its own (see [`PhaseMachine::depart_ticks`]); it is at the
/// level of `f32` rounding of the configuration.
const DEPART_RESIDUE: f64 = 1e-6;

/// The phase of the contact task along the normal.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Phase {
    /// Position control only: nothing moves along the normal on this
    /// machine's account, the force law is not in charge.
    Idle,
    /// Free-space motion towards the surface at the constant approach speed
    /// (Pérez-Ubeda et al. 2020 §5.3: constant speed in −Z; Nemec & Zlajpah 1994 Fig. 8 `FTRACK` after
    /// `APPRO`).
    Approach,
    /// In contact, the force law runs at the reduced impact gain until the
    /// force first reaches the reference (Pérez-Ubeda et al. 2020 §3, §5.3).
    Impact,
    /// Force tracking at the full gain; the path along the free axes may
    /// advance (Pérez-Ubeda et al. 2020 §5.3: "the robot started a controlled movement on the
    /// Y direction"; Nemec & Zlajpah 1994 `FTRACK`).
    Tracking,
    /// Contact lost during impact or tracking: the force law is frozen and
    /// the tool re-approaches at the bounded re-approach speed.
    Lost,
    /// Moving away from the surface at the depart speed for the depart
    /// distance (Nemec & Zlajpah 1994 Fig. 8 `DEPART FOR`).
    Depart,
    /// The depart is complete; like [`Phase::Idle`], ready for a new task.
    Done,
}

impl Phase {
    /// The phase's name, for traces and logs.
    pub const fn name(self) -> &'static str {
        match self {
            Phase::Idle => "idle",
            Phase::Approach => "approach",
            Phase::Impact => "impact",
            Phase::Tracking => "tracking",
            Phase::Lost => "lost",
            Phase::Depart => "depart",
            Phase::Done => "done",
        }
    }

    /// Whether the force law is in charge of the normal: [`Phase::Impact`]
    /// and [`Phase::Tracking`]. Also the "in contact" flag the stiffness
    /// estimator wants ([`StiffnessEstimator::step`](crate::StiffnessEstimator::step)).
    pub const fn law_active(self) -> bool {
        matches!(self, Phase::Impact | Phase::Tracking)
    }
}

impl fmt::Display for Phase {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A command of the task program.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum PhaseCommand {
    /// Start the approach (Nemec & Zlajpah 1994 `FTRACK`, Pérez-Ubeda et al. 2020 §5.3). Accepted in
    /// [`Phase::Idle`] and [`Phase::Done`].
    Approach,
    /// Move away from the surface (Nemec & Zlajpah 1994 `DEPART FOR`). Accepted in every
    /// phase but [`Phase::Depart`].
    Depart,
    /// Stop: go to [`Phase::Idle`] with zero velocity and the law frozen.
    /// Accepted in every phase, on every tick, faulted or not (a no-op in
    /// [`Phase::Idle`]).
    Abort,
}

impl fmt::Display for PhaseCommand {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            PhaseCommand::Approach => "approach",
            PhaseCommand::Depart => "depart",
            PhaseCommand::Abort => "abort",
        })
    }
}

/// Why the phase changed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum PhaseReason {
    /// The task program's command.
    Commanded(PhaseCommand),
    /// `|F| > contact_threshold` in [`Phase::Approach`] or [`Phase::Lost`].
    Contact,
    /// `F >= f_d − reach_band` in [`Phase::Impact`].
    ReferenceReached,
    /// `|F| < loss_threshold` for `loss_ticks` consecutive ticks in
    /// [`Phase::Impact`] or [`Phase::Tracking`].
    ContactLost,
    /// The depart distance has been commanded in full.
    Departed,
}

impl fmt::Display for PhaseReason {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PhaseReason::Commanded(c) => write!(f, "{c} command"),
            PhaseReason::Contact => f.write_str("contact force above threshold"),
            PhaseReason::ReferenceReached => f.write_str("force reference reached"),
            PhaseReason::ContactLost => f.write_str("contact lost"),
            PhaseReason::Departed => f.write_str("depart distance covered"),
        }
    }
}

/// A phase change, reported by the [`PhaseMachine::step`] that made it, so
/// that traces and logs can record it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct PhaseEvent {
    /// The phase before this tick.
    pub from: Phase,
    /// The phase from this tick on.
    pub to: Phase,
    /// Why.
    pub reason: PhaseReason,
}

impl fmt::Display for PhaseEvent {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} -> {} ({})", self.from, self.to, self.reason)
    }
}

/// An input signal of the [`PhaseMachine`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum PhaseSignal {
    /// [`PhaseInput::force`].
    Force,
    /// [`PhaseInput::force_ref`].
    ForceRef,
}

/// A fault found on one tick's input.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum PhaseFault {
    /// The signal was NaN or infinite on a tick where it is read: the
    /// machine held (see [`PhaseMachine::step`]).
    NotFinite {
        /// The signal.
        signal: PhaseSignal,
    },
}

impl fmt::Display for PhaseFault {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PhaseFault::NotFinite { signal: PhaseSignal::Force } => f.write_str("normal force is not finite"),
            PhaseFault::NotFinite { signal: PhaseSignal::ForceRef } => f.write_str("force reference is not finite"),
        }
    }
}

impl core::error::Error for PhaseFault {}

/// Configuration of a [`PhaseMachine`]. Forces in N, speeds in m/s,
/// distances in m, the period in s (see the [module](self) for the signs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PhaseConfig<T> {
    /// Period `T` of [`PhaseMachine::step`] (the main tick), s, `> 0`.
    pub period: T,
    /// Contact when `|F|` exceeds it (strictly), N, `>= 0`. Pérez-Ubeda et al. 2020 §5.3:
    /// 1 N ([`DEFAULT_CONTACT_THRESHOLD`]).
    pub contact_threshold: T,
    /// Contact is lost when `|F|` stays strictly below it, N, `>= 0` and
    /// `< contact_threshold` (hysteresis: a force between the two thresholds
    /// neither makes nor breaks contact). 0 disables loss detection.
    pub loss_threshold: T,
    /// Ticks `|F|` must stay below `loss_threshold`, in a row, before the
    /// contact counts as lost, `>= 1`.
    pub loss_ticks: u32,
    /// Impact ends when `F >= f_d − reach_band`, N, `>= 0` (0: when the
    /// force first reaches or crosses the reference).
    pub reach_band: T,
    /// Scale of the force law's gains during [`Phase::Impact`], in `(0, 1]`
    /// (Pérez-Ubeda et al. 2020 §5.3: "a proportional gain of less value"; Pérez-Ubeda et al. 2020 §3,
    /// Zotovic & Valera: reduced gain at impact). Their switched-off
    /// proportional term, a scale of 0, is excluded: 0 means a frozen law
    /// here ([`PhaseOutput::gain_scale`]).
    pub impact_gain_scale: T,
    /// Speed towards the surface in [`Phase::Approach`], m/s, `> 0` (Pérez-Ubeda et al. 2020
    /// §5.3: constant speed; keep it within Nemec & Zlajpah's `SPEED`/`MAXSP`). No
    /// velocity into the surface is ever commanded faster than this.
    pub approach_speed: T,
    /// Speed towards the surface in [`Phase::Lost`], m/s, `> 0` and
    /// `<= approach_speed`: the re-approach is never a lunge.
    pub reapproach_speed: T,
    /// Speed away from the surface in [`Phase::Depart`], m/s, `> 0`.
    pub depart_speed: T,
    /// Distance moved away from the surface in [`Phase::Depart`], m, `> 0`
    /// (Nemec & Zlajpah 1994 Fig. 8: `DEPART FOR 0 -10 0`, 10 mm), at most
    /// `u32::MAX · depart_speed · period`.
    pub depart_distance: T,
}

impl<T: Scalar> PhaseConfig<T> {
    /// A configuration with the Pérez-Ubeda et al. 2020 contact threshold and the following
    /// defaults, which the papers do not give and which are assumptions to
    /// tune: loss threshold 0.5 N for 3 ticks, reach band 0 N (the reference
    /// itself), impact gain scale 0.5, re-approach at half the approach
    /// speed, depart at the approach speed.
    pub fn new(period: T, approach_speed: T, depart_distance: T) -> Self {
        Self {
            period,
            contact_threshold: T::of(DEFAULT_CONTACT_THRESHOLD),
            loss_threshold: T::of(0.5),
            loss_ticks: 3,
            reach_band: T::zero(),
            impact_gain_scale: T::of(0.5),
            approach_speed,
            reapproach_speed: approach_speed * T::of(0.5),
            depart_speed: approach_speed,
            depart_distance,
        }
    }
}

/// The inputs of one tick.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PhaseInput<T> {
    /// The measured (conditioned) force along the normal, N, positive =
    /// pressing. Read on every tick.
    pub force: T,
    /// The force reference `f_d` along the normal, N, positive = pressing.
    /// Read in [`Phase::Impact`] and [`Phase::Tracking`] only (the law runs
    /// on it there); any value elsewhere.
    pub force_ref: T,
    /// The task program's command of this tick, if any.
    pub command: Option<PhaseCommand>,
}

/// The outputs of one tick.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PhaseOutput<T> {
    /// The phase from this tick on (the new one on a transition tick).
    pub phase: Phase,
    /// The phase change of this tick, if any (at most one per tick).
    pub event: Option<PhaseEvent>,
    /// The scale of the force law's gains, in `[0, 1]`: `impact_gain_scale`
    /// in [`Phase::Impact`], 1 in [`Phase::Tracking`], and 0 otherwise. 0
    /// means *freeze*, not "multiply by zero": do not step the law, hold its
    /// output and its integrator.
    pub gain_scale: T,
    /// The velocity command along the normal when the law is not in charge,
    /// m/s, positive into the surface: `approach_speed` in
    /// [`Phase::Approach`], `reapproach_speed` in [`Phase::Lost`],
    /// `−depart_speed` (less on the last tick) in [`Phase::Depart`], 0
    /// otherwise. Always within `[−depart_speed, approach_speed]`.
    pub velocity: T,
    /// Whether the path along the free axes may advance on this tick: only
    /// in [`Phase::Tracking`] (Pérez-Ubeda et al. 2020 §5.3: the lateral motion starts when
    /// the reference is reached).
    pub path_may_advance: bool,
    /// The input fault of this tick, if any; the machine held.
    pub fault: Option<PhaseFault>,
    /// A command of this tick that was not carried out: not accepted in the
    /// phase (see [`PhaseCommand`]) or given on a faulted tick. The task
    /// program may issue it again.
    pub rejected: Option<PhaseCommand>,
}

/// The task-phase state machine of one contact normal (Pérez-Ubeda et al. 2020 §3, §5.3,
/// Fig. 5; Nemec & Zlajpah 1994 §3–4, Fig. 8).
///
/// # Transitions
///
/// At most one transition per tick. A command is looked at first; the
/// automatic rules run only on a tick without an accepted command. With
/// `F` = [`PhaseInput::force`], `f_d` = [`PhaseInput::force_ref`]:
///
/// ```text
/// Idle, Done    --Approach cmd-->                         Approach
/// any but Depart --Depart cmd-->                          Depart
/// any but Idle  --Abort cmd-->                            Idle
/// Approach, Lost --|F| > contact_threshold-->             Impact
/// Impact        --F >= f_d − reach_band-->                Tracking
/// Impact, Tracking --|F| < loss_threshold, loss_ticks in a row--> Lost
/// Depart        --depart_ticks motion ticks done-->       Done
/// ```
///
/// In [`Phase::Impact`] the loss rule is looked at before the reach rule.
/// The loss count restarts at 0 on every transition and on every tick with
/// `|F| >= loss_threshold`. Contact is "exceeds" (strict `>`), so a force of
/// exactly `contact_threshold` is not yet contact; loss is "below" (strict
/// `<`).
///
/// # Outputs per phase
///
/// ```text
/// phase     gain_scale          velocity               path_may_advance
/// Idle      0                   0                      no
/// Approach  0                   +approach_speed        no
/// Impact    impact_gain_scale   0 (the law's)          no
/// Tracking  1                   0 (the law's)          yes
/// Lost      0 (frozen)          +reapproach_speed      no
/// Depart    0                   −depart_speed          no
/// Done      0                   0                      no
/// ```
///
/// # Depart
///
/// The depart distance is the integral of the commanded velocity, not a
/// measurement: [`Phase::Depart`] commands `−depart_speed` for
/// [`depart_ticks`](Self::depart_ticks) ticks, the last one slower so that
/// `Σ |v| T = depart_distance` exactly (a residue below `1e-6` of the
/// distance is dropped), and goes to [`Phase::Done`] on the next tick. When
/// the command reaches the robot unchanged (the guard's `max_speed` at
/// least `depart_speed`), the robot has travelled that far once its loop
/// delay (Nemec & Zlajpah 1994 §3: 20 ms) has passed.
///
/// # Faults: non-finite input
///
/// `F` is read on every tick and `f_d` in [`Phase::Impact`] and
/// [`Phase::Tracking`]. If one of them is NaN or infinite, the tick is
/// *held*: no automatic transition, no loss counting (the count neither
/// grows nor restarts), no depart progress; the outputs are those of a stop
/// (gain scale 0, velocity 0, no path advance) and
/// [`PhaseOutput::fault`] names the signal. Approach and Depart commands on
/// a faulted tick are rejected; Abort is carried out (a stop needs no
/// measurement). The next finite tick continues where the held one left off.
///
/// # What the caller does
///
/// On each tick: if `gain_scale > 0`, run the force law with its gains
/// scaled by `gain_scale` (on a change of scale, e.g. Impact → Tracking,
/// with [`OuterLaw::set_gains`](crate::OuterLaw::set_gains), which is
/// bumpless); if `gain_scale == 0`, do not step the law (in
/// [`Phase::Lost`] this keeps the integrator from winding up while the tool
/// is in the air). Command `velocity` along the normal when the law is not
/// in charge. On entering [`Phase::Impact`] (from Approach or from Lost) the
/// law must take over the current normal command without a jump:
/// engaging it bumplessly ([`OuterLaw::engage`](crate::OuterLaw::engage)) is
/// the caller's job, not this machine's. Advance the free-axis path only
/// when `path_may_advance`.
///
/// # Example
///
/// ```
/// use forcectl::{Phase, PhaseCommand, PhaseConfig, PhaseInput, PhaseMachine, PhaseReason};
/// // 8 ms ticks (Pérez-Ubeda et al.'s UR3), approach at 10 mm/s, depart 10 mm (Nemec & Zlajpah 1994 Fig. 8).
/// let mut m = PhaseMachine::<f64>::new(PhaseConfig::new(0.008, 0.01, 0.01)).unwrap();
/// let tick = |m: &mut PhaseMachine<f64>, force: f64, command| {
///     m.step(&PhaseInput { force, force_ref: 5.0, command })
/// };
/// assert_eq!(tick(&mut m, 0.0, None).phase, Phase::Idle);
///
/// let out = tick(&mut m, 0.0, Some(PhaseCommand::Approach));
/// assert_eq!((out.phase, out.velocity, out.gain_scale), (Phase::Approach, 0.01, 0.0));
///
/// // 1 N is not yet contact; 1.2 N is: the law takes over at the impact gain.
/// assert_eq!(tick(&mut m, 1.0, None).phase, Phase::Approach);
/// let out = tick(&mut m, 1.2, None);
/// assert_eq!(out.event.map(|e| e.reason), Some(PhaseReason::Contact));
/// assert_eq!((out.phase, out.velocity, out.gain_scale), (Phase::Impact, 0.0, 0.5));
///
/// // The reference (5 N) is reached: full gain, the path may advance.
/// assert_eq!(tick(&mut m, 4.0, None).phase, Phase::Impact);
/// let out = tick(&mut m, 5.1, None);
/// assert_eq!((out.phase, out.gain_scale, out.path_may_advance), (Phase::Tracking, 1.0, true));
///
/// // DEPART FOR 10 mm at 10 mm/s: 125 ticks of 8 ms, then done.
/// let out = tick(&mut m, 5.0, Some(PhaseCommand::Depart));
/// assert_eq!((out.phase, out.velocity), (Phase::Depart, -0.01));
/// assert_eq!(m.depart_ticks(), 125);
/// let mut travelled = 0.01 * 0.008;
/// for _ in 1..125 {
///     travelled -= tick(&mut m, 0.0, None).velocity * 0.008;
/// }
/// assert!((travelled - 0.01).abs() < 1e-12);
/// assert_eq!(tick(&mut m, 0.0, None).phase, Phase::Done);
/// ```
#[derive(Clone, Copy, Debug)]
pub struct PhaseMachine<T> {
    cfg: PhaseConfig<T>,
    phase: Phase,
    /// Consecutive ticks with `|F| < loss_threshold` in Impact/Tracking.
    below: u32,
    /// Depart motion ticks commanded so far.
    departed: u32,
    /// Depart ticks at the full depart speed.
    depart_full: u32,
    /// Speed of the one extra, last depart tick (0: none).
    depart_last: T,
}

impl<T: Scalar> PhaseMachine<T> {
    /// Validates the configuration; starts in [`Phase::Idle`].
    pub fn new(cfg: PhaseConfig<T>) -> Result<Self, ConfigError> {
        let period = CHECK.positive("period", cfg.period)?;
        let contact = CHECK.non_negative("contact_threshold", cfg.contact_threshold)?;
        let loss = CHECK.non_negative("loss_threshold", cfg.loss_threshold)?;
        if loss >= contact {
            return Err(CHECK.error("loss_threshold", loss.to_f64(), Rule::BelowField("contact_threshold")));
        }
        CHECK.rule("loss_ticks", f64::from(cfg.loss_ticks), Rule::AtLeast(1.0))?;
        CHECK.non_negative("reach_band", cfg.reach_band)?;
        CHECK.within("impact_gain_scale", cfg.impact_gain_scale, Interval::open_closed(0.0, 1.0))?;
        let approach = CHECK.positive("approach_speed", cfg.approach_speed)?;
        CHECK.positive("reapproach_speed", cfg.reapproach_speed)?;
        CHECK.rule("reapproach_speed", cfg.reapproach_speed, Rule::AtMost(approach.to_f64()))?;
        let depart = CHECK.positive("depart_speed", cfg.depart_speed)?;
        let distance = CHECK.positive("depart_distance", cfg.depart_distance)?;

        // The depart in whole ticks at full speed plus one shorter tick,
        // worked out in f64 once (configuration values are exact in f64).
        let (v, t, d) = (depart.to_f64(), period.to_f64(), distance.to_f64());
        let step = v * t;
        if !step.is_finite() {
            return Err(CHECK.error("depart_speed", v, Rule::AtMost(f64::MAX / t)));
        }
        if step <= 0.0 {
            // Both positive, the product underflowed.
            return Err(CHECK.error("depart_speed", v, Rule::AtLeast(f64::MIN_POSITIVE / t)));
        }
        let max_distance = step * f64::from(u32::MAX);
        if d > max_distance {
            return Err(CHECK.error("depart_distance", d, Rule::AtMost(max_distance)));
        }
        let full = nalgebra::ComplexField::floor(d / step);
        let residue = d - full * step;
        // `full <= u32::MAX` because `d <= u32::MAX · step`.
        let mut depart_full = full as u32;
        let depart_last = if residue > DEPART_RESIDUE * d { T::of(residue / period.to_f64()) } else { T::zero() };
        if depart_full == 0 && depart_last == T::zero() {
            // Only when `residue / T` underflows in `T` (a distance below
            // f32's smallest number times the period): one full tick.
            depart_full = 1;
        }
        Ok(Self { cfg, phase: Phase::Idle, below: 0, departed: 0, depart_full, depart_last })
    }

    /// One main tick: the command, then the automatic rules (see the type's
    /// documentation). Never fails; every output is finite.
    pub fn step(&mut self, x: &PhaseInput<T>) -> PhaseOutput<T> {
        let fault = self.check(x);
        let (mut next, rejected) = match x.command {
            Some(PhaseCommand::Abort) if self.phase != Phase::Idle => {
                (Some((Phase::Idle, PhaseReason::Commanded(PhaseCommand::Abort))), None)
            }
            Some(PhaseCommand::Abort) | None => (None, None),
            Some(c) => match self.target(c) {
                Some(to) if fault.is_none() => (Some((to, PhaseReason::Commanded(c))), None),
                _ => (None, Some(c)),
            },
        };
        if next.is_none() && fault.is_none() {
            next = self.automatic(x);
        }
        let event = next.map(|(to, reason)| {
            let e = PhaseEvent { from: self.phase, to, reason };
            self.enter(to);
            e
        });
        let mut out = PhaseOutput {
            phase: self.phase,
            event,
            gain_scale: T::zero(),
            velocity: T::zero(),
            path_may_advance: false,
            fault,
            rejected,
        };
        if fault.is_none() {
            self.drive(&mut out);
        }
        out
    }

    /// The current phase.
    pub const fn phase(&self) -> Phase {
        self.phase
    }

    /// The configuration.
    pub const fn config(&self) -> &PhaseConfig<T> {
        &self.cfg
    }

    /// Consecutive ticks `|F|` has been below the loss threshold in the
    /// current Impact/Tracking phase.
    pub const fn loss_count(&self) -> u32 {
        self.below
    }

    /// The number of motion ticks of a depart: `⌈depart_distance /
    /// (depart_speed T)⌉`, less one when the remainder of the division is
    /// below `1e-6` of the distance.
    pub fn depart_ticks(&self) -> u32 {
        self.depart_full.saturating_add(u32::from(self.depart_last > T::zero()))
    }

    /// The fault of this tick's input, if any.
    fn check(&self, x: &PhaseInput<T>) -> Option<PhaseFault> {
        if !x.force.finite() {
            Some(PhaseFault::NotFinite { signal: PhaseSignal::Force })
        } else if self.phase.law_active() && !x.force_ref.finite() {
            Some(PhaseFault::NotFinite { signal: PhaseSignal::ForceRef })
        } else {
            None
        }
    }

    /// Where an Approach or Depart command leads from the current phase, if
    /// it is accepted there.
    fn target(&self, c: PhaseCommand) -> Option<Phase> {
        match (c, self.phase) {
            (PhaseCommand::Approach, Phase::Idle | Phase::Done) => Some(Phase::Approach),
            (PhaseCommand::Depart, p) if p != Phase::Depart => Some(Phase::Depart),
            _ => None,
        }
    }

    /// The automatic rules, on a tick with finite inputs and no command.
    fn automatic(&mut self, x: &PhaseInput<T>) -> Option<(Phase, PhaseReason)> {
        let f = x.force.abs();
        match self.phase {
            Phase::Approach | Phase::Lost if f > self.cfg.contact_threshold => {
                Some((Phase::Impact, PhaseReason::Contact))
            }
            Phase::Impact | Phase::Tracking => {
                if f < self.cfg.loss_threshold {
                    self.below = self.below.saturating_add(1);
                    if self.below >= self.cfg.loss_ticks {
                        return Some((Phase::Lost, PhaseReason::ContactLost));
                    }
                } else {
                    self.below = 0;
                }
                let reached = self.phase == Phase::Impact && x.force >= x.force_ref - self.cfg.reach_band;
                reached.then_some((Phase::Tracking, PhaseReason::ReferenceReached))
            }
            Phase::Depart if self.departed >= self.depart_ticks() => Some((Phase::Done, PhaseReason::Departed)),
            _ => None,
        }
    }

    fn enter(&mut self, to: Phase) {
        self.phase = to;
        self.below = 0;
        self.departed = 0;
    }

    /// The outputs of the current phase on a tick with finite inputs.
    fn drive(&mut self, out: &mut PhaseOutput<T>) {
        match self.phase {
            Phase::Idle | Phase::Done => {}
            Phase::Approach => out.velocity = self.cfg.approach_speed,
            Phase::Impact => out.gain_scale = self.cfg.impact_gain_scale,
            Phase::Tracking => {
                out.gain_scale = T::one();
                out.path_may_advance = true;
            }
            Phase::Lost => out.velocity = self.cfg.reapproach_speed,
            Phase::Depart => {
                // `departed < depart_ticks()` here: the tick that reaches it
                // leaves for Done before driving.
                let speed = if self.departed < self.depart_full { self.cfg.depart_speed } else { self.depart_last };
                out.velocity = -speed;
                self.departed = self.departed.saturating_add(1);
            }
        }
    }
}
