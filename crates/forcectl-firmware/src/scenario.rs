//! The firmware's scenario: a contact task of one joint on the core's task
//! tick — approach, impact, tracking with Nemec & Zlajpah's adaptive force
//! loop (§2.1, §2.3) while the contact stiffens fourfold, contact lost and
//! found again, depart.
//!
//! The same code runs on the host (the reference) and on the Cortex-M4F
//! target; one [`Record`] per 10 ms tick is what they print and compare.
//!
//! # The run
//!
//! | tick | what happens | phases |
//! |---|---|---|
//! | 0 | the program's `Approach`; the joint at rest at 0, the surface at [`SURFACE`] | approach |
//! | ≈ 80 | the force passes 1 N | impact (half gain), tracking |
//! | [`RISE_TICK`] | the contact stiffens from [`STIFFNESS_BEFORE`] to [`STIFFNESS_AFTER`] | tracking: the estimator re-learns |
//! | [`RECEDE_TICK`] | the surface steps away to [`RECEDED`] | lost, impact, tracking |
//! | [`DEPART_TICK`] | the program's `Depart` | depart, done |
//!
//! **Why minutes of simulated time.** With Nemec & Zlajpah's `ξ = 0.997`
//! the PI of eq. 9 integrates with `K_f (1 − ξ)` per tick, and the printed
//! `G(z)` has a static gain of only 0.046 (see [`ReducedJoint`]): the closed
//! loop keeps a real pole at `z ≈ 0.9985`, a time constant of about 6.7 s.
//! The force reaches half its reference within a few ticks and the rest
//! with that time constant, so each stage is given 30 s or more to settle
//! (the run takes about a second on qemu).

use core::fmt;
use core::str::FromStr;

use forcectl::{
    Adaptive, AdaptiveGainConfig, ConditionerConfig, ConfigError, ControllerInput, ForceControllerConfig, Forgetting,
    GuardConfig, IncrementalPi, IncrementalPiConfig, OutputLimits, Phase, PhaseCommand, PhaseConfig, Scalar, Selection,
    StiffnessEstimatorConfig, TaskController, TaskControllerConfig, TaskHooks, TaskInput,
};
use nalgebra::Vector1;

use crate::plant::{Contact, DC_GAIN, ReducedJoint};

/// Main-loop period `T_s`, s (Nemec & Zlajpah 1994 §2.1 and §3).
pub const PERIOD: f64 = 0.01;
/// The tick from which the contact is stiffer: 40 s into the run, once the
/// force has settled on the design stiffness.
pub const RISE_TICK: u32 = 4000;
/// The tick from which the surface is at [`RECEDED`]: 30 s after the rise,
/// once the estimator has re-learnt the stiffness and the force settled.
pub const RECEDE_TICK: u32 = 7000;
/// The tick of the program's `Depart`: 30 s after the surface receded.
pub const DEPART_TICK: u32 = 11_000;
/// Ticks in a run: the depart and a second at rest after it.
pub const TICKS: u32 = 11_300;
/// Sensor + environment stiffness before [`RISE_TICK`], N/rad (Nemec & Zlajpah 1994
/// §2.1's `K_se`).
pub const STIFFNESS_BEFORE: f64 = 350.0;
/// Stiffness from [`RISE_TICK`] on, N/rad: four times the design value, so
/// that the fixed design gain would put the loop beyond its critical gain.
pub const STIFFNESS_AFTER: f64 = 1400.0;
/// The force reference, N, from tick 0.
pub const FORCE_REF: f64 = 10.0;
/// The contact position `q_c`, rad, before [`RECEDE_TICK`]: 5 mrad ahead of
/// the joint at rest.
pub const SURFACE: f64 = 0.005;
/// The contact position from [`RECEDE_TICK`] on, rad: 15 mrad further, more
/// than the 7 mrad the joint presses into the stiffer contact, so the
/// contact is lost.
pub const RECEDED: f64 = 0.02;
/// Approach speed along the joint, rad/s (re-approach at half of it).
pub const APPROACH_SPEED: f64 = 0.01;
/// Depart distance, rad, at the approach speed.
pub const DEPART_DISTANCE: f64 = 0.02;
/// Impact ends once the force is within this of the reference, N.
pub const REACH_BAND: f64 = 2.0;
/// The force law's gain scale during impact (Pérez-Ubeda et al. 2020 §5.3).
pub const IMPACT_GAIN_SCALE: f64 = 0.5;
/// Design force gain `K_f`, rad/N, and the adaptive law's initial and
/// largest gain (Nemec & Zlajpah 1994 §2.1). On the printed `G(z)` with `K_se = 350 N/rad`
/// the loop of eq. 9 (`ξ = 0.997`) is critical at `K_f ≈ 0.224` and has
/// `ζ = 0.5` at `K_f ≈ 0.0997`: 0.06 is well damped. At 1400 N/rad the same
/// 0.06 acts as 0.24 at 350 N/rad, beyond critical.
pub const GAIN: f64 = 0.06;
/// Zero `ξ` of the PI of Nemec & Zlajpah 1994 eq. 9 (Nemec & Zlajpah 1994 §2.1).
pub const XI: f64 = 0.997;
/// The reference loop gain `K_0 = K_f K_se` of Nemec & Zlajpah 1994 eq. 17–18
/// (`0.06 × 350 = 21`): the adaptive law keeps `K_f K̂_se = K_0`.
pub const K0: f64 = GAIN * STIFFNESS_BEFORE;

/// One tick of the scenario, as printed by the firmware: the tick, the task
/// phase, the force `F` (N) the controller read, its command `q_d` (rad),
/// the stiffness estimate `K̂_se` (N/rad) and the force gain `K_f` (rad/N)
/// in force in the law (the adaptive gain times the phase's gain scale).
///
/// It prints as one line of six space-separated fields; each number is
/// written in the shortest form that reads back to the same value (Rust's
/// float formatting), so [`Record::parse`] recovers it bit for bit.
///
/// ```
/// use forcectl::Phase;
/// use forcectl_firmware::scenario::Record;
/// let r = Record { tick: 3, phase: Phase::Impact, force: 9.5_f32, command: 0.61, stiffness: 350.25, gain: 0.03 };
/// let line = r.to_string();
/// assert_eq!(line, "3 impact 9.5 0.61 350.25 0.03");
/// assert_eq!(Record::<f32>::parse(&line), Some(r));
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Record<T> {
    /// Tick number `k`, from 0; the time is `k T_s`.
    pub tick: u32,
    /// The task phase from tick `k` on.
    pub phase: Phase,
    /// Measured contact force `F(k)`, N.
    pub force: T,
    /// Commanded joint position `q_d(k)`, rad.
    pub command: T,
    /// Stiffness estimate `K̂_se` after tick `k`, N/rad.
    pub stiffness: T,
    /// Force gain `K_f` in the law after tick `k`, rad/N.
    pub gain: T,
}

/// Every phase, for reading a phase back from its name.
const PHASES: [Phase; 7] =
    [Phase::Idle, Phase::Approach, Phase::Impact, Phase::Tracking, Phase::Lost, Phase::Depart, Phase::Done];

impl<T: fmt::Display> fmt::Display for Record<T> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let Record { tick, phase, force, command, stiffness, gain } = self;
        write!(f, "{tick} {phase} {force} {command} {stiffness} {gain}")
    }
}

impl<T: FromStr> Record<T> {
    /// Reads a line written by [`Record`]'s `Display`; `None` for anything
    /// else (a comment line, a wrong field count, a bad number or phase).
    pub fn parse(line: &str) -> Option<Self> {
        let mut fields = line.split_ascii_whitespace();
        let tick = fields.next()?.parse().ok()?;
        let name = fields.next()?;
        let phase = PHASES.into_iter().find(|p| p.name() == name)?;
        let mut next = || fields.next()?.parse::<T>().ok();
        let record = Record { tick, phase, force: next()?, command: next()?, stiffness: next()?, gain: next()? };
        if fields.next().is_some() { None } else { Some(record) }
    }
}

/// The law the firmware runs: Nemec & Zlajpah's incremental PI (eq. 9)
/// behind the adaptive gain (§2.3), one joint.
pub type Law<T> = Adaptive<T, IncrementalPi<T, 1>, 1>;

/// The controller the firmware runs: the core's task tick around [`Law`],
/// one joint and one sensor channel.
pub type Controller<T> = TaskController<T, Law<T>, 1, 1>;

/// The joint's position interface, as the task tick needs to know it
/// ([`TaskHooks`]): the printed `G(z)` settles the joint at `G(1) q_d`
/// ([`DC_GAIN`]), so the command that brings the joint to a target
/// position while the law is not in charge (approach, lost, depart) is
/// `target / G(1)`. Where the law lets go of a settled joint this is the
/// law's last command, so the hand-over is bumpless.
#[derive(Clone, Copy, Debug)]
pub struct JointInterface<T> {
    dc_gain: T,
}

impl<T: Scalar> JointInterface<T> {
    /// The interface of [`ReducedJoint`].
    pub fn new() -> Self {
        Self { dc_gain: T::of(DC_GAIN) }
    }
}

impl<T: Scalar> Default for JointInterface<T> {
    fn default() -> Self {
        Self::new()
    }
}

impl<T: Scalar> TaskHooks<T> for JointInterface<T> {
    #[inline]
    fn normal_command(&mut self, target: T, position: T, velocity: T) -> T {
        let _ = (position, velocity);
        target / self.dc_gain
    }
}

/// Builds the [`Controller`] of the scenario; `adaptive = false` leaves the
/// estimator disarmed, so the law keeps the design gain (the non-adaptive
/// loop of Nemec & Zlajpah 1994 Fig. 5).
///
/// - conditioning: range and saturation 500 N, no deadband, no bias (the
///   sensor counts as calibrated, so adaptation is armed at once), no stuck
///   check (the noise-free simulated force repeats exactly once settled);
/// - FSEL 1: the joint is force controlled on channel 1, the contact
///   normal, pressing along `+q`; contact above 1 N;
/// - phases: approach at [`APPROACH_SPEED`], contact above 1 N, lost below
///   0.5 N for 3 ticks, impact at [`IMPACT_GAIN_SCALE`] until the force is
///   within [`REACH_BAND`] of the reference, re-approach at half the approach
///   speed, depart by [`DEPART_DISTANCE`] at the approach speed;
/// - guard: 200 rad/s command speed, 200 N force stop;
/// - PI: `K_f = 0.06` rad/N, `ξ = 0.997`, `|q_d| <= 2 rad`, 200 rad/s;
/// - estimator: [`StiffnessEstimatorConfig::nominal`] around 350 N/rad
///   (filter `b = 50 ms`) with an excitation threshold of 0.1 mrad/s, the
///   estimate bounded to `[350, 7000]` N/rad (no contact is softer than the
///   design's, so `K_f` never exceeds the design gain), and the variable
///   forgetting of Fortescue et al. with `Σ0 = 0.01 (N/s)²` (the simulated
///   force has no noise) and `λ >= 0.5`, so that it forgets the old
///   stiffness within a few updates once the prediction error shows it;
/// - adaptive gain: `K_0 = 21`, `K_f` within `[0.001, 0.06]` rad/N.
pub fn controller<T: Scalar>(adaptive: bool) -> Result<Controller<T>, ConfigError> {
    let v = |x: f64| Vector1::new(T::of(x));
    let period = T::of(PERIOD);
    let controller = ForceControllerConfig {
        conditioner: ConditionerConfig {
            range: v(500.0),
            saturation: v(500.0),
            deadband: v(0.0),
            bias: v(0.0),
            stuck_samples: 0,
        },
        selection: Selection::new([1])?,
        guard: GuardConfig { max_speed: v(200.0), max_deviation: v(1.0), max_force: v(200.0), period },
        contact_threshold: v(1.0),
    };
    let phases = PhaseConfig {
        reach_band: T::of(REACH_BAND),
        impact_gain_scale: T::of(IMPACT_GAIN_SCALE),
        ..PhaseConfig::new(period, T::of(APPROACH_SPEED), T::of(DEPART_DISTANCE))
    };
    let config = TaskControllerConfig { controller, phases, normal: 0, normal_sign: T::one() };
    let limits = OutputLimits { max: v(2.0), max_rate: v(200.0), period };
    let pi = IncrementalPi::new(IncrementalPiConfig { gain: v(GAIN), xi: v(XI), limits })?;
    let mut estimator = StiffnessEstimatorConfig::nominal(v(STIFFNESS_BEFORE), v(1e-4));
    estimator.estimate_min = v(STIFFNESS_BEFORE);
    estimator.forgetting = Forgetting::Variable { sigma0: v(0.01), lambda_min: T::of(0.5) };
    let gain = AdaptiveGainConfig { k0: v(K0), gain_min: v(0.001), gain_max: v(GAIN), initial_gain: v(GAIN) };
    let mut law = Adaptive::new(pi, estimator, gain)?;
    if adaptive {
        law.arm();
    }
    TaskController::new(config, law)
}

/// The closed loop of the scenario: the [`Controller`] against the
/// [`ReducedJoint`] through its [`JointInterface`], pressing on a
/// [`Contact`] (see [the run](self#the-run)), with the force reference
/// [`FORCE_REF`] throughout. It yields one [`Record`] per tick, [`TICKS`]
/// in all.
///
/// Per tick `k`: the contact force `F(k)` is read at `q(k)`, the task tick
/// turns it (and the program's command of the tick) into `q_d(k)`, and the
/// joint moves to `q(k+1)`.
///
/// ```
/// use forcectl::Phase;
/// use forcectl_firmware::scenario::{Scenario, TICKS};
/// let records: Vec<_> = Scenario::<f64>::new().unwrap().collect();
/// assert_eq!(records.len(), TICKS as usize);
/// assert_eq!(records[0].phase, Phase::Approach);
/// assert_eq!(records.last().unwrap().phase, Phase::Done);
/// ```
#[derive(Clone, Copy, Debug)]
pub struct Scenario<T: Scalar> {
    controller: Controller<T>,
    interface: JointInterface<T>,
    joint: ReducedJoint<T>,
    tick: u32,
    faults: u32,
}

impl<T: Scalar> Scenario<T> {
    /// The adaptive loop at rest, 5 mrad from the surface.
    pub fn new() -> Result<Self, ConfigError> {
        Self::build(true)
    }

    /// The same loop with the design gain kept fixed (adaptation disarmed).
    pub fn fixed_gain() -> Result<Self, ConfigError> {
        Self::build(false)
    }

    fn build(adaptive: bool) -> Result<Self, ConfigError> {
        Ok(Self {
            controller: controller(adaptive)?,
            interface: JointInterface::new(),
            joint: ReducedJoint::new(),
            tick: 0,
            faults: 0,
        })
    }

    /// The contact at tick `k`.
    pub fn contact(tick: u32) -> Contact<T> {
        let stiffness = if tick < RISE_TICK { STIFFNESS_BEFORE } else { STIFFNESS_AFTER };
        let surface = if tick < RECEDE_TICK { SURFACE } else { RECEDED };
        Contact { surface: T::of(surface), stiffness: T::of(stiffness) }
    }

    /// The task program's command at tick `k`.
    pub fn program(tick: u32) -> Option<PhaseCommand> {
        match tick {
            0 => Some(PhaseCommand::Approach),
            DEPART_TICK => Some(PhaseCommand::Depart),
            _ => None,
        }
    }

    /// Runs one tick; `None` once [`TICKS`] ticks have run.
    pub fn step(&mut self) -> Option<Record<T>> {
        let tick = self.tick;
        if tick >= TICKS {
            return None;
        }
        let q = self.joint.position();
        let force = Self::contact(tick).force(q);
        let zero = Vector1::new(T::zero());
        let sample = ControllerInput {
            raw: Vector1::new(force),
            gravity: zero,
            force_ref: Vector1::new(T::of(FORCE_REF)),
            path: zero,
            position: Vector1::new(q),
            // Eq. 9 and the estimator do not use the velocity.
            velocity: zero,
        };
        let input = TaskInput { sample, sequence: None, command: Self::program(tick) };
        let out = self.controller.step(&input, &mut self.interface);
        if out.fault.is_some() {
            self.faults = self.faults.saturating_add(1);
        }
        let command = out.command.x;
        self.joint.step(command);
        self.tick = tick + 1;
        let law = self.controller.controller().law();
        Some(Record {
            tick,
            phase: out.phase.phase,
            force: out.force.x,
            command,
            stiffness: law.estimator().estimate().x,
            gain: law.law().gain().x,
        })
    }

    /// The task tick (for its state).
    pub fn controller(&self) -> &Controller<T> {
        &self.controller
    }

    /// The joint position `q`, rad, of the next tick.
    pub fn position(&self) -> T {
        self.joint.position()
    }

    /// Ticks so far on which the controller reported a fault.
    pub fn faults(&self) -> u32 {
        self.faults
    }
}

impl<T: Scalar> Iterator for Scenario<T> {
    type Item = Record<T>;

    fn next(&mut self) -> Option<Record<T>> {
        self.step()
    }
}
