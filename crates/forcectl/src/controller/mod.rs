//! One main-CPU tick of a position-based force controller, composed from the
//! blocks in the order the data flow through them.
//!
//! ```text
//! raw sensor ─► Conditioner ─► Selection::forces ─► law (adaptive or not) ─► Selection::combine ─► Guard ─► command
//!   (M ch.)      bias, tool       FSEL routing,        x_f = K_f(F_d − F)       y_d = S x_f             speed, deviation,
//!                gravity, faults  sign, per axis       Nemec & Zlajpah 1994 eq. 2, 9          + (I − S) x_p (eq. 1)   force stop
//! ```
//!
//! The command goes on to the robot's own motion controller: through the
//! main→axis exchange ([`crate::timing::AxisLink`]) on a split controller
//! such as Nemec & Zlajpah's RIKO 106, or straight to the inner loop of Pérez-Ubeda et al.'s UR3.
//! The controller owns no timing: it is stepped once per main period.

mod task;

use core::fmt;

use nalgebra::SVector;

use crate::Scalar;
use crate::error::{ConfigError, Rule};
use crate::guard::{Guard, GuardConfig, GuardFault};
use crate::hybrid::Selection;
use crate::law::{ForceLaw, LawInput};
use crate::sensor::{Conditioned, Conditioner, ConditionerConfig, SensorFault};
use crate::validate::Check;

pub use task::{TaskController, TaskControllerConfig, TaskHooks, TaskInput, TaskOutput};

const CHECK: Check = Check::new("ForceController");

/// Configuration of a [`ForceController`]; the law is passed separately
/// (any [`ForceLaw`], e.g. an [`IncrementalPi`](crate::IncrementalPi), an
/// [`OuterLaw`](crate::OuterLaw), or either behind
/// [`Adaptive`](crate::adapt::Adaptive)).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ForceControllerConfig<T, const N: usize, const M: usize> {
    /// Sensor conditioning, per sensor channel.
    pub conditioner: ConditionerConfig<T, M>,
    /// Which task axes are force controlled and on which channel (FSEL).
    pub selection: Selection<N, M>,
    /// Speed, deviation and force limits, per task axis.
    pub guard: GuardConfig<T, N>,
    /// A force-controlled axis is in contact while `|f| > contact_threshold`
    /// (N; Pérez-Ubeda et al. 2020 §5.3 uses 1 N). Must be `>= 0`.
    pub contact_threshold: SVector<T, N>,
}

/// Inputs of one main tick, per task axis (`N`) or sensor channel (`M`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControllerInput<T, const N: usize, const M: usize> {
    /// The raw sensor sample (sensor units, N and N m).
    pub raw: SVector<T, M>,
    /// The tool's gravity wrench on the sensor at the current pose, sensor
    /// frame ([`ToolGravity::wrench`](crate::ToolGravity::wrench)); zero
    /// without a tool model.
    pub gravity: SVector<T, M>,
    /// Force reference `F_d` per axis (FTRACK); ignored on position axes.
    pub force_ref: SVector<T, N>,
    /// The position command `x_p` of the path (Nemec & Zlajpah 1994 eq. 1), in the units
    /// of the law's output (a position for Nemec & Zlajpah's scheme).
    pub path: SVector<T, N>,
    /// The measured position per axis.
    pub position: SVector<T, N>,
    /// The measured velocity per axis (used by PV and PIV laws).
    pub velocity: SVector<T, N>,
}

/// What stopped a tick from running normally.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Fault {
    /// The sensor sample was faulted: the law was not stepped and the last
    /// command was held.
    Sensor(SensorFault),
    /// A task limit was violated (see [`GuardFault`]).
    Guard(GuardFault),
}

impl fmt::Display for Fault {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Fault::Sensor(e) => write!(f, "sensor: {e}"),
            Fault::Guard(e) => write!(f, "guard: {e}"),
        }
    }
}

impl core::error::Error for Fault {}

/// A sample after the first stage of a main tick: conditioned, and routed
/// to the task axes as the law's input.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Routed<T, const N: usize, const M: usize> {
    /// The conditioned sample and its fault.
    pub(crate) conditioned: Conditioned<T, M>,
    /// The law's input: the routed force, the reference on force axes, the
    /// contact flags, the measured motion.
    pub(crate) law: LawInput<T, N>,
}

/// Outputs of one main tick.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControllerOutput<T, const N: usize> {
    /// The command `y_d` for the robot's motion controller, after the guard.
    pub command: SVector<T, N>,
    /// The conditioned force routed to each axis (zero on position axes).
    pub force: SVector<T, N>,
    /// Which force-controlled axes are in contact.
    pub contact: [bool; N],
    /// The fault of this tick, if any; the caller decides whether to stop.
    pub fault: Option<Fault>,
}

/// The main-CPU force controller of Nemec & Zlajpah 1994 §2–3 and Pérez-Ubeda et al. 2020 Fig. 1:
/// conditioning, FSEL routing, the force law on every task axis, the hybrid
/// combination `y_d = S x_f + (I − S) x_p` (Nemec & Zlajpah 1994 eq. 1) and the task
/// guard. `L` is the law; `N` task axes, `M` sensor channels.
///
/// A faulted sensor sample never reaches the law: the tick holds the last
/// command and reports [`Fault::Sensor`]. The law is stepped on every axis
/// (position axes see `F_d = F = 0`, so an integrating law holds there); its
/// output is used only on force axes.
///
/// ```
/// use forcectl::controller::{ControllerInput, ForceController, ForceControllerConfig};
/// use forcectl::{ConditionerConfig, GuardConfig, IncrementalPi, IncrementalPiConfig, OutputLimits, Selection};
/// use nalgebra::Vector1;
/// let v = Vector1::<f64>::new;
/// let cfg = ForceControllerConfig {
///     conditioner: ConditionerConfig {
///         range: v(200.0), saturation: v(200.0), deadband: v(0.0), bias: v(0.0), stuck_samples: 0,
///     },
///     selection: Selection::new([1]).unwrap(),
///     guard: GuardConfig { max_speed: v(1.0), max_deviation: v(0.1), max_force: v(150.0), period: 0.01 },
///     contact_threshold: v(1.0),
/// };
/// let limits = OutputLimits { max: v(1.0), max_rate: v(1.0), period: 0.01 };
/// // An ideal inner loop is far faster than Nemec & Zlajpah's joint: a small K_f K_se.
/// let pi = IncrementalPi::new(IncrementalPiConfig { gain: v(0.002), xi: v(0.5), limits }).unwrap();
/// let mut ctl = ForceController::new(cfg, pi).unwrap();
/// // A single joint pressing on a 350 N/rad spring at q = 0, with an ideal
/// // position loop that reaches the command one tick later.
/// let mut q: f64 = 0.0;
/// for _ in 0..300 {
///     let f = 350.0 * q;
///     let input = ControllerInput {
///         raw: v(f), gravity: v(0.0), force_ref: v(10.0), path: v(0.0), position: v(q), velocity: v(0.0),
///     };
///     q = ctl.step(&input).command[0];
/// }
/// assert!((350.0 * q - 10.0).abs() < 1e-6);
/// ```
#[derive(Clone, Copy, Debug)]
pub struct ForceController<T: Scalar, L, const N: usize, const M: usize> {
    conditioner: Conditioner<T, M>,
    selection: Selection<N, M>,
    law: L,
    guard: Guard<T, N>,
    contact_threshold: SVector<T, N>,
}

impl<T: Scalar, L: ForceLaw<T, N>, const N: usize, const M: usize> ForceController<T, L, N, M> {
    /// Validates the configuration (each block validates its own) and takes
    /// the law as it is.
    pub fn new(cfg: ForceControllerConfig<T, N, M>, law: L) -> Result<Self, ConfigError> {
        CHECK.each("contact_threshold", &cfg.contact_threshold, Rule::NonNegative)?;
        Ok(Self {
            conditioner: Conditioner::new(cfg.conditioner)?,
            selection: cfg.selection,
            law,
            guard: Guard::new(cfg.guard)?,
            contact_threshold: cfg.contact_threshold,
        })
    }

    /// One main tick.
    #[inline]
    pub fn step(&mut self, input: &ControllerInput<T, N, M>) -> ControllerOutput<T, N> {
        let routed = self.route(input, None);
        self.act(input, &routed)
    }

    /// One main tick on a sample that carries the sensor's sequence number
    /// (see [`Conditioner::step_sequenced`]): as [`step`](Self::step), and a
    /// sample whose number is the previous one's — the sensor delivered
    /// nothing new, a dropout — is [`Fault::Sensor`]`(`[`SensorFault::Stale`]`)`
    /// on the tick it arrives: the law is not stepped and the last command
    /// is held, as for any faulted sample. The next new sample continues the
    /// law where it stopped.
    ///
    /// Without the number the caller could only re-send the old reading,
    /// which the law would take for a valid one: an integrating law keeps
    /// integrating the last error for the whole dropout while the true force
    /// moves on, and the stuck check sees it only after `stuck_samples`.
    ///
    /// ```
    /// use forcectl::controller::{ControllerInput, Fault, ForceController, ForceControllerConfig};
    /// use forcectl::{ConditionerConfig, GuardConfig, IncrementalPi, IncrementalPiConfig, OutputLimits, Selection, SensorFault};
    /// use nalgebra::Vector1;
    /// let v = Vector1::<f64>::new;
    /// let cfg = ForceControllerConfig {
    ///     conditioner: ConditionerConfig { range: v(200.0), saturation: v(200.0), deadband: v(0.0), bias: v(0.0), stuck_samples: 0 },
    ///     selection: Selection::new([1]).unwrap(),
    ///     guard: GuardConfig { max_speed: v(1.0), max_deviation: v(0.1), max_force: v(150.0), period: 0.01 },
    ///     contact_threshold: v(1.0),
    /// };
    /// let limits = OutputLimits { max: v(1.0), max_rate: v(1.0), period: 0.01 };
    /// let pi = IncrementalPi::new(IncrementalPiConfig { gain: v(0.002), xi: v(0.5), limits }).unwrap();
    /// let mut ctl = ForceController::new(cfg, pi).unwrap();
    /// let input = ControllerInput { raw: v(2.0), gravity: v(0.0), force_ref: v(10.0), path: v(0.0), position: v(0.0), velocity: v(0.0) };
    /// let first = ctl.step_sequenced(&input, 1);
    /// assert_eq!(first.fault, None);
    /// // The same sample again: stale, the command holds.
    /// let again = ctl.step_sequenced(&input, 1);
    /// assert_eq!(again.fault, Some(Fault::Sensor(SensorFault::Stale { channel: 0 })));
    /// assert_eq!(again.command, first.command);
    /// ```
    #[inline]
    pub fn step_sequenced(&mut self, input: &ControllerInput<T, N, M>, sequence: u32) -> ControllerOutput<T, N> {
        let routed = self.route(input, Some(sequence));
        self.act(input, &routed)
    }

    /// The law at full gain on a routed sample, then the hybrid combination
    /// and the guard.
    #[inline]
    fn act(&mut self, input: &ControllerInput<T, N, M>, routed: &Routed<T, N, M>) -> ControllerOutput<T, N> {
        if routed.conditioned.fault.is_some() {
            return self.finish(input, routed, None);
        }
        let x_f = self.law.step(&routed.law);
        self.finish(input, routed, Some(&x_f))
    }

    /// The first stage of a main tick: the sample conditioned (with the
    /// sensor's sequence number, if it has one), routed to the task axes by
    /// FSEL, the contact flags and the law's input.
    #[inline]
    pub(crate) fn route(&mut self, input: &ControllerInput<T, N, M>, sequence: Option<u32>) -> Routed<T, N, M> {
        let conditioned = match sequence {
            Some(k) => self.conditioner.step_sequenced(&input.raw, &input.gravity, k),
            None => self.conditioner.step(&input.raw, &input.gravity),
        };
        let force = self.selection.forces(&conditioned.value);
        let contact = self.contact(&force);
        let law = self.law_input(input, force, contact);
        Routed { conditioned, law }
    }

    /// The last stage of a main tick: the force axes' commands `x_f`
    /// combined with the path (eq. 1) and guarded. Without `x_f` (a faulted
    /// sample) the last command is held and the sensor fault reported.
    #[inline]
    pub(crate) fn finish(
        &mut self,
        input: &ControllerInput<T, N, M>,
        routed: &Routed<T, N, M>,
        x_f: Option<&SVector<T, N>>,
    ) -> ControllerOutput<T, N> {
        let (force, contact) = (routed.law.force, routed.law.contact);
        let (Some(x_f), None) = (x_f, routed.conditioned.fault) else {
            let fault = routed.conditioned.fault.map(Fault::Sensor);
            return ControllerOutput { command: *self.guard.command(), force, contact, fault };
        };
        let y_d = self.selection.combine(x_f, &input.path);
        let guarded = self.guard.step(&self.selection, &y_d, &input.path, &input.position, &force);
        ControllerOutput { command: guarded.command, force, contact, fault: guarded.fault.map(Fault::Guard) }
    }

    /// Takes over from the robot's current command `command` without a
    /// step: the law is engaged on it (bumpless, see [`ForceLaw::engage`])
    /// and the guard holds it. Call it when force control is switched on
    /// mid-task. `input` gives the forces the law sees at that instant.
    pub fn engage(&mut self, command: &SVector<T, N>, input: &ControllerInput<T, N, M>) {
        let routed = self.route(input, None);
        self.law.engage(command, &routed.law);
        self.guard.reset(command);
    }

    /// The guard, mutably (to hold a command when a task starts).
    pub(crate) fn guard_mut(&mut self) -> &mut Guard<T, N> {
        &mut self.guard
    }

    /// Clears a latched force stop (see [`Guard::clear`]).
    pub fn clear_fault(&mut self) {
        self.guard.clear();
    }

    /// The law (for its state: gains, estimates, integrals).
    pub fn law(&self) -> &L {
        &self.law
    }

    /// The law, mutably (to arm adaptation, retune gains).
    pub fn law_mut(&mut self) -> &mut L {
        &mut self.law
    }

    /// The conditioner (for its state: last good value, stale samples).
    pub fn conditioner(&self) -> &Conditioner<T, M> {
        &self.conditioner
    }

    /// The guard (for its state: the held command, a latched stop).
    pub fn guard(&self) -> &Guard<T, N> {
        &self.guard
    }

    /// The conditioner (to set the bias after a calibration).
    pub fn conditioner_mut(&mut self) -> &mut Conditioner<T, M> {
        &mut self.conditioner
    }

    /// The selection in force.
    pub fn selection(&self) -> &Selection<N, M> {
        &self.selection
    }

    fn contact(&self, force: &SVector<T, N>) -> [bool; N] {
        core::array::from_fn(|i| self.selection.is_force(i) && force[i].abs() > self.contact_threshold[i])
    }

    fn law_input(&self, input: &ControllerInput<T, N, M>, force: SVector<T, N>, contact: [bool; N]) -> LawInput<T, N> {
        let force_ref =
            SVector::from_fn(|i, _| if self.selection.is_force(i) { input.force_ref[i] } else { T::zero() });
        LawInput { force_ref, force, velocity: input.velocity, position: input.position, contact }
    }
}
