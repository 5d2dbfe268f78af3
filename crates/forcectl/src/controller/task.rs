//! The task tick: the main tick of a contact task, with the task phases
//! between the routing and the law.
//!
//! ```text
//! raw ─► Conditioner ─► FSEL routing ─► PhaseMachine (normal force) ─► law at the phase's gain scale, ─► eq. 1 ─► Guard ─► command
//!                                          approach, impact, tracking,    engaged bumplessly on contact,
//!                                          lost, depart                   frozen out of contact
//! ```
//!
//! [`TaskController`] is the one composition of this tick: the simulator's
//! contact task and the RRL interpreter's `FTRACK` are adapters over it, and
//! what they know that the core cannot (how the robot's interface takes a
//! command along the normal) enters through [`TaskHooks`].

use nalgebra::SVector;

use super::{ControllerInput, Fault, ForceController, ForceControllerConfig};
use crate::Scalar;
use crate::error::{ConfigError, Interval, Rule};
use crate::guard::GuardFault;
use crate::law::ScaledLaw;
use crate::phase::{Phase, PhaseCommand, PhaseConfig, PhaseInput, PhaseMachine, PhaseOutput};
use crate::validate::Check;

const CHECK: Check = Check::new("TaskController");

/// Configuration of a [`TaskController`]; the law is passed separately.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TaskControllerConfig<T, const N: usize, const M: usize> {
    /// Conditioning, FSEL selection, guard and contact threshold of the
    /// main tick.
    pub controller: ForceControllerConfig<T, N, M>,
    /// The phases of the contact normal: thresholds, impact gain scale,
    /// approach, re-approach and depart speeds.
    pub phases: PhaseConfig<T>,
    /// The task axis of the contact normal (0-based), a force axis of the
    /// selection.
    pub normal: usize,
    /// `+1` when pressing increases the routed force on the normal (and a
    /// positive command moves into the surface), `−1` when pressing is
    /// along the negative axis. The phase machine sees `normal_sign · f`
    /// and its approach velocity is commanded as `normal_sign · v`.
    pub normal_sign: T,
}

/// Inputs of one task tick.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TaskInput<T, const N: usize, const M: usize> {
    /// The sample, the references and the measured motion, as for a
    /// [`ForceController`]. `position[normal]` is where the normal's
    /// target starts when the law lets go (see [`TaskController`]).
    pub sample: ControllerInput<T, N, M>,
    /// The sensor's sequence number, if it has one (a repeated number is a
    /// stale sample, [`ForceController::step_sequenced`]).
    pub sequence: Option<u32>,
    /// The task program's command of this tick, if any.
    pub command: Option<PhaseCommand>,
}

/// Outputs of one task tick.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TaskOutput<T, const N: usize> {
    /// The command for the robot's motion controller, after the guard.
    pub command: SVector<T, N>,
    /// The conditioned force routed to each axis (zero on position axes).
    pub force: SVector<T, N>,
    /// Which force-controlled axes are in contact.
    pub contact: [bool; N],
    /// The phase machine's decision of this tick (phase, event, gain
    /// scale, normal velocity, whether the path may advance).
    pub phase: PhaseOutput<T>,
    /// The law's output `x_f` (held while the law is frozen).
    pub law: SVector<T, N>,
    /// The fault of this tick, if any: a faulted sample (the command held,
    /// the phases held) or a guard fault.
    pub fault: Option<Fault>,
}

/// What a caller knows about its robot interface that the task tick cannot:
/// how a command along the normal, and on the other force axes, is formed
/// while the law is not in charge. The defaults are those of a position
/// interface (the command is a position); `()` implements them.
///
/// An incremental interface sends `target − position` on the normal and
/// the path on the other force axes; a velocity interface sends the
/// velocity itself and the path.
pub trait TaskHooks<T: Scalar> {
    /// The command along the normal while the law is not in charge, given
    /// the normal's `target` position (integrated at the phase's velocity
    /// from where the robot was when the law let go), the measured
    /// `position` of this tick, and the phase's `velocity` along the task
    /// axis (`normal_sign` applied). Default: `target`.
    #[inline]
    fn normal_command(&mut self, target: T, position: T, velocity: T) -> T {
        let _ = (position, velocity);
        target
    }

    /// The command on another force axis while the law is not in charge,
    /// given its `last` command and the `path` on it. Default: `last` (the
    /// pose the law left is held, no jump back to the path).
    #[inline]
    fn held_command(&mut self, last: T, path: T) -> T {
        let _ = path;
        last
    }
}

/// Entry `i` of `v`; `i < N` is checked when the controller is built, so
/// this never takes the zero (and the step path has no bounds check that
/// could panic).
#[inline(always)]
fn at<T: Scalar, const N: usize>(v: &SVector<T, N>, i: usize) -> T {
    v.get(i).copied().unwrap_or_else(T::zero)
}

/// The position interface: the defaults of [`TaskHooks`].
impl<T: Scalar> TaskHooks<T> for () {}

/// The main tick of a contact task (Pérez-Ubeda et al. 2020 §5.3, Fig. 5;
/// Nemec & Zlajpah 1994 §3–4, Fig. 8's `FTRACK`): conditioning, FSEL
/// routing, the [`PhaseMachine`] on the normal force, the force law at the
/// phase's gain scale, the hybrid combination `y_d = S x_f + (I − S) x_p`
/// (Nemec & Zlajpah 1994 eq. 1) and the guard.
///
/// Per tick, with `n` the normal and `σ` = `normal_sign`:
///
/// 1. The sample is conditioned and routed ([`ForceController`]'s first
///    stage). A faulted sample holds everything: the phase machine sees a
///    non-finite force (it holds, an `Abort` is still carried out), the law
///    is not stepped, the last command is held, [`Fault::Sensor`].
/// 2. The phase machine steps on `σ f_n` and `σ f_d,n` with the program's
///    command.
/// 3. The law. On entering [`Phase::Impact`] (from the approach or after a
///    loss) it is engaged on the last command (bumpless) and stepped; in
///    impact and tracking it steps at the phase's gain scale
///    ([`ScaledLaw`]: one meaning of the scale for every law, bumpless,
///    changed only when the phase changes it);
///    otherwise it is frozen (not stepped: no wind-up in the air, the
///    estimator of an adaptive law learns nothing out of contact).
/// 4. The force axes' commands: the law's output while it is in charge.
///    Otherwise the normal follows a target that starts at the measured
///    `position[n]` when the law lets go (not at the law's last command,
///    which lies inside the surface by what the loop's compliance needed
///    for the force: re-approaching from there would be a lunge) and moves
///    by `σ v T` per tick, sent through [`TaskHooks::normal_command`]; the
///    other force axes through [`TaskHooks::held_command`].
/// 5. Eq. 1 with the path on the position axes, then the guard (speed on
///    force axes, deviation on position axes, the latched force stop). A
///    force stop also aborts the phases ([`abort`](Self::abort)): the law
///    freezes behind the held command.
///
/// The path along the free axes is the caller's: advance it only while
/// [`PhaseOutput::path_may_advance`].
///
/// ```
/// use forcectl::controller::{ControllerInput, ForceControllerConfig, TaskController, TaskControllerConfig, TaskInput};
/// use forcectl::{ConditionerConfig, GuardConfig, IncrementalPi, IncrementalPiConfig, OutputLimits, Phase};
/// use forcectl::{PhaseCommand, PhaseConfig, Selection};
/// use nalgebra::Vector1;
/// let v = Vector1::<f64>::new;
/// let period = 0.01;
/// let cfg = TaskControllerConfig {
///     controller: ForceControllerConfig {
///         conditioner: ConditionerConfig { range: v(200.0), saturation: v(200.0), deadband: v(0.0), bias: v(0.0), stuck_samples: 0 },
///         selection: Selection::new([1]).unwrap(),
///         guard: GuardConfig { max_speed: v(0.05), max_deviation: v(0.1), max_force: v(150.0), period },
///         contact_threshold: v(1.0),
///     },
///     // Approach at 10 mm/s, depart 5 mm; tracking within 0.2 N of the reference.
///     phases: PhaseConfig { reach_band: 0.2, ..PhaseConfig::new(period, 0.01, 0.005) },
///     normal: 0,
///     normal_sign: 1.0,
/// };
/// let limits = OutputLimits { max: v(1.0), max_rate: v(0.05), period };
/// let pi = IncrementalPi::new(IncrementalPiConfig { gain: v(2e-5), xi: v(0.5), limits }).unwrap();
/// let mut task = TaskController::new(cfg, pi).unwrap();
/// // A surface 2 mm away with a 20 N/mm contact, an ideal position loop.
/// let (mut x, surface, k) = (0.0_f64, 0.002, 20_000.0);
/// let mut phases = Vec::new();
/// for tick in 0..400 {
///     let f = k * (x - surface).max(0.0);
///     let sample = ControllerInput { raw: v(f), gravity: v(0.0), force_ref: v(10.0), path: v(0.0), position: v(x), velocity: v(0.0) };
///     let command = (tick == 0).then_some(PhaseCommand::Approach);
///     let out = task.step(&TaskInput { sample, sequence: None, command }, &mut ());
///     phases.push(out.phase.phase);
///     x = out.command[0];
/// }
/// assert!(phases.contains(&Phase::Approach) && phases.contains(&Phase::Impact));
/// assert_eq!(task.phase(), Phase::Tracking);
/// assert!((k * (x - surface) - 10.0).abs() < 1e-3);
/// ```
#[derive(Clone, Copy, Debug)]
pub struct TaskController<T: Scalar, L, const N: usize, const M: usize> {
    controller: ForceController<T, L, N, M>,
    phases: PhaseMachine<T>,
    normal: usize,
    sign: T,
    /// The normal's target position while the law is not in charge.
    target: Option<T>,
    /// The gain scale in force in the law (1: as configured).
    scale: T,
}

impl<T: Scalar, L: ScaledLaw<T, N>, const N: usize, const M: usize> TaskController<T, L, N, M> {
    /// Validates the configuration (each block validates its own; `normal`
    /// below `N` and a force axis, `normal_sign` ±1) and starts in
    /// [`Phase::Idle`], the command held at zero.
    pub fn new(cfg: TaskControllerConfig<T, N, M>, law: L) -> Result<Self, ConfigError> {
        CHECK.rule("normal", cfg.normal as f64, Rule::Below(N as f64))?;
        if !cfg.controller.selection.is_force(cfg.normal) {
            let k = cfg.controller.selection.fsel()[cfg.normal];
            return Err(CHECK
                .error("controller.selection.fsel", f64::from(k), Rule::Within(Interval::closed(1.0, M as f64)))
                .at_axis(cfg.normal));
        }
        let sign = CHECK.finite("normal_sign", cfg.normal_sign)?;
        if sign != T::one() && sign != -T::one() {
            return Err(CHECK.error("normal_sign", sign.to_f64(), Rule::Within(Interval::closed(-1.0, 1.0))));
        }
        Ok(Self {
            controller: ForceController::new(cfg.controller, law)?,
            phases: PhaseMachine::new(cfg.phases)?,
            normal: cfg.normal,
            sign,
            target: None,
            scale: T::one(),
        })
    }

    /// One task tick (see the type's documentation). Never fails; the
    /// command is finite and within the guard's limits.
    pub fn step<H: TaskHooks<T>>(&mut self, input: &TaskInput<T, N, M>, hooks: &mut H) -> TaskOutput<T, N> {
        let n = self.normal;
        let sample = &input.sample;
        let routed = self.controller.route(sample, input.sequence);
        let faulted = routed.conditioned.fault.is_some();
        let force = if faulted { T::of(f64::NAN) } else { self.sign * at(&routed.law.force, n) };
        let phase = self.phases.step(&PhaseInput {
            force,
            force_ref: self.sign * at(&routed.law.force_ref, n),
            command: input.command,
        });
        let x_f = if faulted { None } else { Some(self.force_commands(sample, &routed.law, &phase, hooks)) };
        let out = self.controller.finish(sample, &routed, x_f.as_ref());
        if matches!(out.fault, Some(Fault::Guard(GuardFault::ForceLimit { .. }))) {
            // The guard holds the command until it is cleared; the law must
            // not go on integrating behind it.
            self.abort();
        }
        TaskOutput {
            command: out.command,
            force: out.force,
            contact: out.contact,
            phase,
            law: *self.controller.law().output(),
            fault: out.fault,
        }
    }

    /// Steps 3 and 4 of the tick: the law, or the phase's motion of the
    /// normal while it is frozen.
    #[inline]
    fn force_commands<H: TaskHooks<T>>(
        &mut self,
        sample: &ControllerInput<T, N, M>,
        law_input: &crate::law::LawInput<T, N>,
        phase: &PhaseOutput<T>,
        hooks: &mut H,
    ) -> SVector<T, N> {
        let last = *self.controller.guard().command();
        if phase.gain_scale > T::zero() {
            self.target = None;
            let law = self.controller.law_mut();
            if phase.gain_scale != self.scale {
                law.rescale_gain(self.scale, phase.gain_scale);
                self.scale = phase.gain_scale;
            }
            if phase.event.is_some_and(|e| e.to == Phase::Impact) {
                law.engage(&last, law_input);
            }
            return law.step(law_input);
        }
        let n = self.normal;
        let position = at(&sample.position, n);
        let start = match self.target {
            Some(a) if a.finite() => a,
            _ if position.finite() => position,
            _ => at(&last, n),
        };
        let velocity = self.sign * phase.velocity;
        let target = start + velocity * self.phases.config().period;
        self.target = Some(target);
        let selection = *self.controller.selection();
        SVector::from_fn(|i, _| {
            if i == n {
                hooks.normal_command(target, position, velocity)
            } else if selection.is_force(i) {
                hooks.held_command(last[i], sample.path[i])
            } else {
                T::zero()
            }
        })
    }

    /// Stops the task: the phase machine goes to [`Phase::Idle`] (the law
    /// frozen, no motion along the normal). The guard's last command stays.
    /// Done by the tick itself on a force stop.
    pub fn abort(&mut self) {
        let abort = PhaseInput { force: T::zero(), force_ref: T::zero(), command: Some(PhaseCommand::Abort) };
        self.phases.step(&abort);
        self.target = None;
    }

    /// Takes over from the robot's current command `command` (a task
    /// starting where the robot is): the guard holds it, the law is not
    /// touched (it is engaged on contact).
    pub fn hold(&mut self, command: &SVector<T, N>) {
        self.controller.guard_mut().reset(command);
    }

    /// The current phase.
    pub fn phase(&self) -> Phase {
        self.phases.phase()
    }

    /// The phase machine (its configuration and counters).
    pub fn phases(&self) -> &PhaseMachine<T> {
        &self.phases
    }

    /// The composed main tick (its law, conditioner, guard and selection).
    pub fn controller(&self) -> &ForceController<T, L, N, M> {
        &self.controller
    }

    /// The composed main tick, mutably (to arm adaptation, clear a force
    /// stop, set the bias after a calibration).
    pub fn controller_mut(&mut self) -> &mut ForceController<T, L, N, M> {
        &mut self.controller
    }

    /// The normal's task axis.
    pub fn normal(&self) -> usize {
        self.normal
    }
}
