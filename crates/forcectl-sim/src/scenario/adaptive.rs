//! Fixed or adaptive force gain on one joint whose contact stiffness changes
//! (Nemec & Zlajpah 1994 §2.3, Fig. 5–6): the engine that the stiffness experiments of
//! [`stiffness`](super::stiffness) run.
//!
//! The controller is the core's composed main tick, [`ForceController`]
//! (conditioning → FSEL routing → law → eq. 1 combination → guard), with
//! either a plain [`IncrementalPi`] (Nemec & Zlajpah 1994 eq. 9, the fixed gain) or the
//! same law behind [`Adaptive`] (RLS stiffness estimate and `K_f = K_0 /
//! K̂_se`, Nemec & Zlajpah 1994 eq. 16–18). The plant is Nemec & Zlajpah's printed `G(z)` at 10 ms
//! ([`StepPlant::Tf`]) or the joint model under the split timing
//! ([`StepPlant::Joint`]: scheduler, the core's [`AxisLink`], the
//! unilateral contact and the analog anti-alias filter at the fine step),
//! exactly as in the [force step](super::step).

use forcectl::adapt::Adaptive;
use forcectl::filter::{LowPass, LowPassConfig};
use forcectl::law::{ForceLaw, IncrementalPi, IncrementalPiConfig, Limiter, OutputLimits};
use forcectl::timing::{AxisLink, SetPoint};
use forcectl::validate::Check;
use forcectl::{
    AdaptiveGainConfig, ConditionerConfig, ConfigError, ControllerInput, ControllerOutput, ForceController,
    ForceControllerConfig, GuardConfig, Interval, Rule, Selection, StiffnessEstimatorConfig,
};
use nalgebra::Vector1;

use super::step::{EXCHANGE_CAPACITY, SplitJoint, StepPlant};
use crate::design::{DesignError, DiscreteTf, ForceLoop, ForcePath, GainSearch, joint_loop_tf};
use crate::env::{AntiAlias, Contact, ContactConfig};
use crate::metrics::{StepMetrics, StepSpec, step_metrics};
use crate::plant::{JointParams, JointPlant, JointPlantConfig, PositionLoop, TfPlant};
use crate::scheduler::{Scheduler, SchedulerConfig};
use crate::trace::Trace;

const CHECK: Check = Check::new("AdaptiveScenario");

/// Nemec & Zlajpah's nominal sensor + environment stiffness, N/rad (§2.1 table).
pub const NOMINAL_STIFFNESS: f64 = 350.0;

/// The two Nemec & Zlajpah 1994 plants the stiffness experiments run on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Riko106Plant {
    /// The printed reduced `G(z)` of §2.1 at 10 ms ([`TfPlant::riko106`]).
    Printed,
    /// The joint model of eq. 5–8 under the split timing of §3
    /// ([`SplitJoint::riko106`]) with the tracking feed-forward `K_t/n`
    /// ([`JointParams::ideal_feedforward`]) instead of the table's 15900,
    /// with which the loop is unstable above 6e-6 rad/N (see the
    /// [design module](crate::design#the-printed-numbers-of-nemec--zlajpah-1994)).
    Joint,
}

impl Riko106Plant {
    /// Both plants, printed first.
    pub const ALL: [Riko106Plant; 2] = [Riko106Plant::Printed, Riko106Plant::Joint];

    /// A short name: `"printed G(z)"` or `"joint, split timing"`.
    pub const fn name(self) -> &'static str {
        match self {
            Riko106Plant::Printed => "printed G(z)",
            Riko106Plant::Joint => "joint, split timing",
        }
    }

    /// The joint parameters of [`Riko106Plant::Joint`]: Nemec & Zlajpah's table with
    /// `K_ff = K_t/n`.
    pub fn joint_params() -> JointParams {
        let p = JointParams::riko106();
        JointParams { k_ff: p.ideal_feedforward(), ..p }
    }

    /// The plant as the scenarios drive it.
    pub fn step_plant(self) -> StepPlant {
        match self {
            Riko106Plant::Printed => StepPlant::Tf(TfPlant::riko106()),
            Riko106Plant::Joint => {
                StepPlant::Joint(SplitJoint { params: Self::joint_params(), ..SplitJoint::riko106() })
            }
        }
    }
}

/// The force-loop plant `G(z)` the design tools see for `plant` in contact
/// with stiffness `k_se` (N/rad): a [`StepPlant::Tf`] as it is (its `G(z)`
/// does not depend on the contact); a [`StepPlant::Joint`] as
/// [`joint_loop_tf`] with its anti-alias pole, the main period, the loop
/// delay of its timing (`(d + 1) T_m`, 20 ms by default) and the contact
/// spring `k_se` closing the joint's force input.
pub fn design_tf(plant: &StepPlant, k_se: f64) -> Result<DiscreteTf, ConfigError> {
    match plant {
        StepPlant::Tf(p) => Ok(p.tf()),
        StepPlant::Joint(j) => {
            let path = ForcePath {
                antialias_pole: j.antialias_pole,
                period_ns: j.link.timing.main_period_ns,
                delay_ns: j.link.timing.loop_delay_ns(),
                contact_stiffness: k_se,
            };
            joint_loop_tf(&j.params, &path)
        }
    }
}

/// The root-locus design of the force loop at the nominal stiffness: the PI
/// zero `ξ`, the gain `K_f` at which the dominant pair has damping `ζ`, and
/// the reference loop gain `K_0 = K_f K_se,nominal` of the adaptive law
/// (Nemec & Zlajpah 1994 eq. 17: "Note that sensor-environment stiffness is included in
/// `K_0`").
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LoopDesign {
    /// Stiffness the design assumes, N/rad.
    pub nominal_stiffness: f64,
    /// PI zero `ξ` of eq. 9.
    pub xi: f64,
    /// Damping ratio of the dominant pair at [`gain`](Self::gain).
    pub zeta: f64,
    /// The design gain `K_f`, rad/N.
    pub gain: f64,
    /// The critical gain of the nominal loop, rad/N.
    pub critical_gain: f64,
}

impl LoopDesign {
    /// Designs on `plant` at `nominal_stiffness` (N/rad) with PI zero `xi`:
    /// [`ForceLoop::gain_for_damping`]`(zeta)` and
    /// [`ForceLoop::critical_gain`] with the default [`GainSearch`].
    pub fn new(plant: &StepPlant, nominal_stiffness: f64, xi: f64, zeta: f64) -> Result<Self, DesignError> {
        let lp = ForceLoop::new(design_tf(plant, nominal_stiffness)?, nominal_stiffness, xi)?;
        let search = GainSearch::default();
        let gain = lp.gain_for_damping(zeta, &search)?;
        let critical_gain = lp.critical_gain(&search)?;
        Ok(Self { nominal_stiffness, xi, zeta, gain, critical_gain })
    }

    /// `K_0 = K_f K_se,nominal` (dimensionless for rad and N).
    pub fn k0(&self) -> f64 {
        self.gain * self.nominal_stiffness
    }
}

/// Whether the law's gain is fixed or adapted.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum GainMode {
    /// A plain [`IncrementalPi`] at the design gain.
    Fixed,
    /// The same law behind [`Adaptive`], armed from the start (the sensor
    /// was calibrated out of contact before the run: Nemec & Zlajpah 1994 §3,
    /// "Calibration activates also adaptation procedure").
    Adaptive,
}

impl GainMode {
    /// `"fixed"` or `"adaptive"`.
    pub const fn name(self) -> &'static str {
        match self {
            GainMode::Fixed => "fixed",
            GainMode::Adaptive => "adaptive",
        }
    }
}

/// How the contact behaves at a stiffness change.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ChangeMode {
    /// The force is continuous: the new, stiffer (or softer) material takes
    /// the load where the old one held it, so the contact point moves to
    /// `q_c' = q − (q − q_c) K_old/K_new` at the change and stays there.
    /// Nothing moves at the change; the stiffness shows at the next motion.
    /// From the change on, `F = K_new (q − q_c')` with a fixed contact
    /// point, the relation the estimator's `dF = K_se dq` assumes.
    ForceContinuous,
    /// The contact point stays: at unchanged penetration the force jumps by
    /// the factor `K_new/K_old`.
    FixedContactPoint,
}

/// One change of the contact stiffness.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StiffnessChange {
    /// Time of the change, ns. On a `Tf` plant it takes effect at the first
    /// main tick at or after it, on the joint at the first fine step.
    pub at_ns: u64,
    /// New stiffness over the old one (> 0).
    pub factor: f64,
    /// What happens to the contact point.
    pub mode: ChangeMode,
}

/// A step of the force reference: `F_d = force` from `at_ns` on (0 N before
/// the first step).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReferenceStep {
    /// Time of the step, ns.
    pub at_ns: u64,
    /// New reference, N (> 0: the contact only pushes).
    pub force: f64,
}

/// A force-holding run on one joint with a fixed or adaptive gain and an
/// optional change of the contact stiffness.
///
/// At `t = 0` the joint rests on the surface (`q = q_c = 0`, no force) and
/// the stiffness is the design's nominal one. Every main tick the measured
/// (anti-aliased) force, the position and `F_d(t)` go through
/// [`ForceController::step`]; its command is held for one period on a `Tf`
/// plant and handed to the axis CPU through the [`AxisLink`] on the joint.
/// The controller's guard and sensor range are set out of the way (10⁴ N,
/// 10⁵ rad/s) so that a limit cycle shows as the paper's simulation shows
/// it rather than as a force stop.
#[derive(Clone, Debug, PartialEq)]
pub struct AdaptiveScenario {
    /// The plant.
    pub plant: StepPlant,
    /// Fixed or adaptive gain.
    pub gain_mode: GainMode,
    /// The nominal design: `ξ`, `K_f`, `K_0`.
    pub design: LoopDesign,
    /// The stiffness estimator (used in [`GainMode::Adaptive`]). Its
    /// estimate bounds also bound the adaptive gain:
    /// `K_f ∈ [K_0/estimate_max, K_0/estimate_min]`.
    pub estimator: StiffnessEstimatorConfig<f64, 1>,
    /// The force reference, steps in time order.
    pub reference: Vec<ReferenceStep>,
    /// The stiffness change, if any.
    pub change: Option<StiffnessChange>,
    /// Simulated duration, ns (at least one main period).
    pub duration_ns: u64,
    /// Largest `|q_d|`, rad.
    pub max_command: f64,
    /// Largest `|q̇_d|`, rad/s.
    pub max_rate: f64,
    /// The controller counts the axis in contact while `|F|` exceeds this, N
    /// (the estimator updates only in contact).
    pub contact_threshold: f64,
    /// Pole `a` (rad/s) of a digital `a/(s+a)` (the core's
    /// [`LowPass`], Tustin at the main period) through which the main CPU
    /// passes the measured joint position before the controller sees it, or
    /// `None`. The force reaches the controller through the analog
    /// anti-alias filter; the same lag on the position keeps the estimator's
    /// `dF_f = K_se dx_f` true during fast transients (on the joint; the
    /// printed `G(z)` has only the filtered position, so it needs none).
    pub position_filter: Option<f64>,
}

/// Trace column names of an [`AdaptiveResult`].
pub const ADAPTIVE_COLUMNS: [&str; 12] = [
    "time_s",
    "force_ref_n",
    "force_n",
    "command_rad",
    "position_rad",
    "contact",
    "stiffness_n_per_rad",
    "estimate_n_per_rad",
    "gain_rad_per_n",
    "lambda",
    "covariance",
    "updating",
];

/// Trace and contact events of an [`AdaptiveScenario`].
#[derive(Clone, Debug, PartialEq)]
pub struct AdaptiveResult {
    /// One row per main tick, sampled at the tick: `time_s`, `force_ref_n`
    /// (`F_d`), `force_n` (the measured, filtered force the controller
    /// sees), `command_rad` (the command of the tick), `position_rad` (`y`
    /// of a `Tf` plant, the joint's `q`), `contact` (1.0 in contact),
    /// `stiffness_n_per_rad` (the true `K_se`), `estimate_n_per_rad`
    /// (`K̂_se`; NaN for a fixed gain), `gain_rad_per_n` (the `K_f` in
    /// force after the tick), `lambda` (the estimator's last forgetting
    /// factor; NaN for a fixed gain), `covariance` (the RLS covariance `P`,
    /// (s/rad)²; NaN for a fixed gain), `updating` (1.0 if the estimator
    /// updated at the tick).
    pub trace: Trace,
    /// Times of the contact losses after the first contact, s (at every
    /// plant step: the main period on `Tf`, the fine step on the joint).
    pub loss_times_s: Vec<f64>,
    /// Largest `|force_n|`, N.
    pub max_force: f64,
}

impl AdaptiveResult {
    /// All contact losses.
    pub fn contact_losses(&self) -> usize {
        self.loss_times_s.len()
    }

    /// Contact losses at times in `[from_s, to_s)`.
    pub fn losses_in(&self, from_s: f64, to_s: f64) -> usize {
        self.loss_times_s.iter().filter(|&&t| t >= from_s && t < to_s).count()
    }

    /// A column of the trace (empty if there is none of that name).
    pub fn column(&self, name: &str) -> &[f64] {
        self.trace.column(name).unwrap_or_default()
    }

    /// Step metrics of the measured force over the rows with `from_s ≤ t <
    /// to_s`, for a step at `from_s` from `initial` to `target` with
    /// settling band `band` (fraction of the step). `None` as
    /// [`step_metrics`].
    pub fn response(&self, from_s: f64, to_s: f64, initial: f64, target: f64, band: f64) -> Option<StepMetrics> {
        let t = self.column("time_s");
        let f = self.column("force_n");
        let end = t.iter().position(|&v| v >= to_s).unwrap_or(t.len());
        step_metrics(&t[..end], &f[..end], &StepSpec { t0: from_s, initial, target, band })
    }

    /// The time from which on (at or after `from_s`) every sample satisfies
    /// `|F − F_d| ≤ band · F_d`, in s after `from_s`; `None` if the last
    /// sample does not.
    pub fn within_band_after(&self, from_s: f64, band: f64) -> Option<f64> {
        let t = self.column("time_s");
        let f = self.column("force_n");
        let r = self.column("force_ref_n");
        let start = t.iter().position(|&v| v >= from_s)?;
        let outside = |k: usize| (f[k] - r[k]).abs() > band * r[k].abs();
        match (start..t.len()).rev().find(|&k| outside(k)) {
            None => Some(t[start] - from_s),
            Some(k) if k + 1 < t.len() => Some(t[k + 1] - from_s),
            Some(_) => None,
        }
    }

    /// The last value of a column (NaN if the trace is empty).
    pub fn last(&self, name: &str) -> f64 {
        self.column(name).last().copied().unwrap_or(f64::NAN)
    }
}

/// The contact with its stiffness schedule: the unilateral spring of
/// [`Contact`] around a contact point that [`ChangeMode::ForceContinuous`]
/// moves.
struct Surface {
    contact: Contact,
    /// Contact point, rad.
    point: f64,
    change: Option<StiffnessChange>,
    /// Loss times, s.
    losses: Vec<f64>,
}

impl Surface {
    fn new(stiffness: f64, change: Option<StiffnessChange>) -> Result<Self, ConfigError> {
        Ok(Self {
            contact: Contact::new(ContactConfig { stiffness, position: 0.0 })?,
            point: 0.0,
            change,
            losses: Vec::new(),
        })
    }

    /// Applies the change if it is due at `t_ns` with the joint at `q`.
    fn schedule(&mut self, t_ns: u64, q: f64) -> Result<(), ConfigError> {
        let Some(c) = self.change.filter(|c| t_ns >= c.at_ns) else { return Ok(()) };
        self.change = None;
        let old = self.contact.config().stiffness;
        let new = old * c.factor;
        self.contact.set_stiffness(new)?;
        if c.mode == ChangeMode::ForceContinuous && q > self.point {
            // K_old (q − c) = K_new (q − c'): the force does not jump.
            self.point = q - (q - self.point) * old / new;
        }
        Ok(())
    }

    /// The force at `q` at time `t_ns`; records a loss of contact.
    fn update(&mut self, t_ns: u64, q: f64) -> f64 {
        let was = self.contact.in_contact();
        let f = self.contact.update(q - self.point);
        if was && !self.contact.in_contact() {
            self.losses.push(t_ns as f64 * 1e-9);
        }
        f
    }

    fn stiffness(&self) -> f64 {
        self.contact.config().stiffness
    }
}

/// What a law exposes for the trace: estimate, gain, λ, covariance, updating.
trait Probe {
    fn probe(&self) -> [f64; 5];
}

impl Probe for IncrementalPi<f64, 1> {
    fn probe(&self) -> [f64; 5] {
        [f64::NAN, self.gain()[0], f64::NAN, f64::NAN, 0.0]
    }
}

impl Probe for Adaptive<f64, IncrementalPi<f64, 1>, 1> {
    fn probe(&self) -> [f64; 5] {
        let e = self.estimator();
        let updating = if e.updating()[0] { 1.0 } else { 0.0 };
        [e.estimate()[0], self.law().gain()[0], e.lambda()[0], e.covariance()[0], updating]
    }
}

/// Runs the scenario, with the controller's sensor range, guard and rate
/// limits out of the way ([`ControllerLimits::OUT_OF_THE_WAY`]) and nothing
/// perturbed: [`run_adaptive_with`]`(sc, &ControllerLimits::OUT_OF_THE_WAY,
/// &mut Unperturbed)`.
///
/// Errors: the scenario's own fields (block `"AdaptiveScenario"`:
/// `duration_ns` at least one main period, every reference force > 0 and
/// finite, the references in time order (`reference.at_ns`,
/// [`Rule::Within`] from the previous step's time), `change.factor` > 0,
/// `contact_threshold` ≥ 0; a `Tf` plant with `b0 ≠ 0`, field `plant.num`),
/// and those of the blocks it builds (`IncrementalPi`, `Limiter`,
/// `StiffnessEstimator`, `AdaptiveGain`, `Conditioner`, `Guard`,
/// `TimingConfig`, `Scheduler`, `JointPlant`, `AntiAlias`, `Contact`).
///
/// ```
/// use forcectl_sim::scenario::{GainMode, Riko106Plant, run_adaptive, stiffness::{Experiment, XI}};
/// let sc = Experiment::new(Riko106Plant::Printed, XI).unwrap().rise_scenario(GainMode::Adaptive);
/// let r = run_adaptive(&sc).unwrap();
/// assert_eq!(r.contact_losses(), 0);
/// // After the fourfold rise the estimate is the new stiffness.
/// assert!((r.last("estimate_n_per_rad") / 1400.0 - 1.0).abs() < 0.02);
/// ```
pub fn run_adaptive(sc: &AdaptiveScenario) -> Result<AdaptiveResult, ConfigError> {
    run_adaptive_with(sc, &ControllerLimits::OUT_OF_THE_WAY, &mut Unperturbed)
}

/// The limits of the controller that [`run_adaptive_with`] builds: the
/// conditioner's measuring range and stuck check, the guard's speed and
/// force limits (per the one force axis, in its units: N, rad/s).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControllerLimits {
    /// The conditioner's measuring range (and saturation), N: a reading
    /// with `|F|` above it is a sensor fault.
    pub sensor_range: f64,
    /// The conditioner's stuck check: identical readings in a row that make
    /// a fault (0: off).
    pub stuck_samples: u32,
    /// The guard's largest commanded speed, rad/s.
    pub max_speed: f64,
    /// The guard's force stop, N.
    pub max_force: f64,
    /// A speed limit on the axis side, rad/s: the axis CPU limits the rate
    /// of its interpolated set-point (the core's
    /// [`Limiter`] at the axis period) and clamps its
    /// velocity, whatever the exchange delivers; `None`: no limit. Joint
    /// plant only.
    pub axis_max_speed: Option<f64>,
}

impl ControllerLimits {
    /// The limits of the stiffness experiments: range and force stop at
    /// 10⁴ N, speed at 10⁵ rad/s, no stuck check, so that a limit cycle
    /// shows as the paper's simulation shows it rather than as a stop.
    pub const OUT_OF_THE_WAY: Self =
        Self { sensor_range: 1e4, stuck_samples: 0, max_speed: 1e5, max_force: 1e4, axis_max_speed: None };
}

/// When a main tick runs, relative to its slot `k T_m` on the scheduler.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum MainTiming {
    /// At its slot.
    OnTime,
    /// This many ns after its slot (an overrun of the main loop): the sample
    /// is read, the controller runs and the set-point is handed over then,
    /// at the first plant step at or after it. A delay of a main period or
    /// more counts as [`MainTiming::Skipped`].
    Late(u64),
    /// Not at all: no sample, no controller step, no hand-over.
    Skipped,
}

/// What becomes of the set-point a main tick hands over to the axis CPU.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Handover {
    /// Handed over at once (into the exchange's delay line).
    OnTime,
    /// Handed over this many ns later, at the first plant step at or after
    /// it (before the next main tick's hand-over in any case).
    Late(u64),
    /// Never handed over.
    Lost,
}

/// One sample as the main CPU reads it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    /// The reading, N.
    pub value: f64,
    /// Its sequence number (see [`ForceController::step_sequenced`]).
    pub sequence: u32,
}

/// What a [`Perturbation`] sees of one main tick, after the controller ran.
#[derive(Clone, Copy, Debug)]
pub struct MainTickView<'a> {
    /// When the tick ran, ns.
    pub t_ns: u64,
    /// The sample the controller was given.
    pub sample: Sample,
    /// The true contact force at the tick, N (the plant's, before the
    /// anti-alias filter and any perturbation).
    pub true_force: f64,
    /// The joint position at the tick, rad.
    pub position: f64,
    /// The joint's state `(q, ω, z)` ([`JointPlant::state`]); `None` on a
    /// `Tf` plant.
    pub joint: Option<[f64; 3]>,
    /// The controller's output of the tick.
    pub output: &'a ControllerOutput<f64, 1>,
    /// The force reference of the tick, N.
    pub force_ref: f64,
    /// The adaptive law's stiffness estimate after the tick, N/rad (`None`
    /// for a fixed gain).
    pub estimate: Option<f64>,
}

/// A perturbation of the closed loop of [`run_adaptive_with`], called at
/// the points where a fault can enter: when a main tick runs, what it reads,
/// what it hands over, where the surface is, and after the controller
/// ran (where a supervisor may act on the controller). It also observes the
/// axis set-points and the true contact force. Every method has a default
/// that perturbs nothing, so a fault implements only what it touches.
///
/// On a [`StepPlant::Tf`] there is no split timing: `main_timing` and
/// `handover` are not called, `axis_tick` neither, `surface_shift` and
/// `plant_step` are called once per main tick.
pub trait Perturbation {
    /// When the main tick of slot `slot_ns` runs (called at the slot).
    fn main_timing(&mut self, _slot_ns: u64) -> MainTiming {
        MainTiming::OnTime
    }

    /// The sample the main tick at `t_ns` reads, given what a healthy
    /// sensor delivers: `reading` (the anti-aliased force, N) with a new
    /// sequence number `sequence`.
    fn sample(&mut self, _t_ns: u64, reading: f64, sequence: u32) -> Sample {
        Sample { value: reading, sequence }
    }

    /// Called after the controller's step at every main tick; may act on
    /// the controller (clear a stop, re-engage) and may replace the command
    /// that is handed over (`Some(q_d)`, rad; e.g. to hold the robot).
    fn supervise<L: ForceLaw<f64, 1>>(
        &mut self,
        _view: &MainTickView<'_>,
        _ctl: &mut ForceController<f64, L, 1, 1>,
    ) -> Option<f64> {
        None
    }

    /// What becomes of the set-point handed over at `t_ns`.
    fn handover(&mut self, _t_ns: u64) -> Handover {
        Handover::OnTime
    }

    /// At every axis tick: the axis set-point (after the axis speed limit, if
    /// any) and the link's starvation
    /// ([`AxisLink::starved_ns`]).
    fn axis_tick(&mut self, _t_ns: u64, _setpoint: &SetPoint<f64, 1>, _starved_ns: Option<u64>) {}

    /// How far the surface has moved away from the joint at `t_ns`, rad
    /// (the contact point is displaced by it; 0: where it was).
    fn surface_shift(&mut self, _t_ns: u64) -> f64 {
        0.0
    }

    /// After every plant step: the true contact force at `t_ns`, N.
    fn plant_step(&mut self, _t_ns: u64, _force: f64) {}
}

/// The [`Perturbation`] that perturbs nothing.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Unperturbed;

impl Perturbation for Unperturbed {}

/// Runs the scenario with the controller limits `limits` and the
/// perturbation `perturbation` (fault injection).
///
/// The controller is stepped with [`ForceController::step_sequenced`] on the
/// sample of [`Perturbation::sample`]; unperturbed, every sample is new, and
/// the run is [`run_adaptive`]'s. Errors as [`run_adaptive`], and the
/// `Conditioner` and `Guard` refuse non-positive limits.
pub fn run_adaptive_with<P: Perturbation>(
    sc: &AdaptiveScenario,
    limits: &ControllerLimits,
    perturbation: &mut P,
) -> Result<AdaptiveResult, ConfigError> {
    let main_ns = match &sc.plant {
        StepPlant::Tf(p) => p.period_ns(),
        StepPlant::Joint(j) => j.link.timing.main_period_ns,
    };
    if sc.duration_ns < main_ns {
        return Err(CHECK.error("duration_ns", sc.duration_ns as f64, Rule::AtLeast(main_ns as f64)));
    }
    let mut prev = 0;
    for (i, r) in sc.reference.iter().enumerate() {
        CHECK.positive("reference.force", r.force).map_err(|e| e.at_axis(i))?;
        if r.at_ns < prev {
            let interval = Interval::closed(prev as f64, f64::INFINITY);
            return Err(CHECK.error("reference.at_ns", r.at_ns as f64, Rule::Within(interval)).at_axis(i));
        }
        prev = r.at_ns;
    }
    if let Some(c) = &sc.change {
        CHECK.positive("change.factor", c.factor)?;
    }
    CHECK.non_negative("contact_threshold", sc.contact_threshold)?;
    if let StepPlant::Tf(p) = &sc.plant
        && !p.is_strictly_proper()
    {
        return Err(CHECK.error("plant.num", p.tf().num[0], Rule::Within(Interval::closed(0.0, 0.0))).at_axis(0));
    }

    let period = main_ns as f64 * 1e-9;
    let v = Vector1::new;
    let output = OutputLimits { max: v(sc.max_command), max_rate: v(sc.max_rate), period };
    let pi = IncrementalPi::<f64, 1>::new(IncrementalPiConfig {
        gain: v(sc.design.gain),
        xi: v(sc.design.xi),
        limits: output,
    })?;
    let cfg = controller_config(period, sc.contact_threshold, limits);
    let surface = Surface::new(sc.design.nominal_stiffness, sc.change)?;
    match sc.gain_mode {
        GainMode::Fixed => simulate(sc, ForceController::new(cfg, pi)?, surface, limits, perturbation),
        GainMode::Adaptive => {
            let k0 = sc.design.k0();
            let gain = AdaptiveGainConfig {
                k0: v(k0),
                gain_min: v(k0 / sc.estimator.estimate_max[0]),
                gain_max: v(k0 / sc.estimator.estimate_min[0]),
                initial_gain: v(sc.design.gain),
            };
            let mut law = Adaptive::new(pi, sc.estimator, gain)?;
            law.arm();
            simulate(sc, ForceController::new(cfg, law)?, surface, limits, perturbation)
        }
    }
}

/// The controller around one force axis read on one sensor channel.
fn controller_config(
    period: f64,
    contact_threshold: f64,
    limits: &ControllerLimits,
) -> ForceControllerConfig<f64, 1, 1> {
    let v = Vector1::new;
    ForceControllerConfig {
        conditioner: ConditionerConfig {
            range: v(limits.sensor_range),
            saturation: v(limits.sensor_range),
            deadband: v(0.0),
            bias: v(0.0),
            stuck_samples: limits.stuck_samples,
        },
        selection: match Selection::new([1]) {
            Ok(s) => s,
            // One axis on channel 1 of a one-channel sensor: always valid.
            Err(e) => unreachable!("FSEL 1 refused: {e}"),
        },
        guard: GuardConfig {
            max_speed: v(limits.max_speed),
            max_deviation: v(1.0),
            max_force: v(limits.max_force),
            period,
        },
        contact_threshold: v(contact_threshold),
    }
}

fn reference_at(steps: &[ReferenceStep], t_ns: u64) -> f64 {
    steps.iter().take_while(|s| s.at_ns <= t_ns).last().map_or(0.0, |s| s.force)
}

struct Recorder<'a, L, P> {
    ctl: ForceController<f64, L, 1, 1>,
    sc: &'a AdaptiveScenario,
    trace: Trace,
    position_filter: Option<LowPass<f64, 1>>,
    perturbation: &'a mut P,
    /// Sequence number of the next new sample.
    sequence: u32,
}

impl<L: ForceLaw<f64, 1> + Probe, P: Perturbation> Recorder<'_, L, P> {
    /// One main tick at `t_ns`: the sample, the controller, the supervisor;
    /// records the row and returns the command to hand over.
    fn main_tick(&mut self, t_ns: u64, reading: f64, true_force: f64, plant: Plant, surface: &Surface) -> f64 {
        let v = Vector1::new;
        let f_d = reference_at(&self.sc.reference, t_ns);
        let position = plant.position;
        let seen = match &mut self.position_filter {
            Some(lp) => lp.step(&v(position))[0],
            None => position,
        };
        let sample = self.perturbation.sample(t_ns, reading, self.sequence);
        self.sequence = self.sequence.wrapping_add(1);
        let input = ControllerInput {
            raw: v(sample.value),
            gravity: v(0.0),
            force_ref: v(f_d),
            path: v(0.0),
            position: v(seen),
            velocity: v(0.0),
        };
        let out = self.ctl.step_sequenced(&input, sample.sequence);
        let estimate = Some(self.ctl.law().probe()[0]).filter(|k| !k.is_nan());
        let view = MainTickView {
            t_ns,
            sample,
            true_force,
            position,
            joint: plant.joint,
            output: &out,
            force_ref: f_d,
            estimate,
        };
        let q_d = self.perturbation.supervise(&view, &mut self.ctl).unwrap_or(out.command[0]);
        let [estimate, gain, lambda, covariance, updating] = self.ctl.law().probe();
        let contact = if surface.contact.in_contact() { 1.0 } else { 0.0 };
        let row = [
            t_ns as f64 * 1e-9,
            f_d,
            sample.value,
            q_d,
            position,
            contact,
            surface.stiffness(),
            estimate,
            gain,
            lambda,
            covariance,
            updating,
        ];
        self.trace.push(&row);
        q_d
    }
}

/// The plant as a main tick sees it.
#[derive(Clone, Copy)]
struct Plant {
    position: f64,
    joint: Option<[f64; 3]>,
}

impl Plant {
    fn tf(position: f64) -> Self {
        Self { position, joint: None }
    }

    fn joint(plant: &JointPlant) -> Self {
        Self { position: plant.position(), joint: Some(plant.state()) }
    }
}

fn simulate<L: ForceLaw<f64, 1> + Probe, P: Perturbation>(
    sc: &AdaptiveScenario,
    ctl: ForceController<f64, L, 1, 1>,
    mut surface: Surface,
    limits: &ControllerLimits,
    perturbation: &mut P,
) -> Result<AdaptiveResult, ConfigError> {
    let period = match &sc.plant {
        StepPlant::Tf(p) => p.period_ns(),
        StepPlant::Joint(j) => j.link.timing.main_period_ns,
    } as f64
        * 1e-9;
    let position_filter = match sc.position_filter {
        Some(pole) => Some(LowPass::new(LowPassConfig { pole, period })?),
        None => None,
    };
    let mut rec =
        Recorder { ctl, sc, trace: Trace::new(&ADAPTIVE_COLUMNS), position_filter, perturbation, sequence: 0 };
    match &sc.plant {
        StepPlant::Tf(p) => {
            let mut plant = p.clone();
            let period = plant.period_ns();
            let mut t = 0;
            while t < sc.duration_ns {
                // Strictly proper: y(k) is known before u(k).
                let y = plant.output();
                let q = y - rec.perturbation.surface_shift(t);
                surface.schedule(t, q)?;
                let force = surface.update(t, q);
                rec.perturbation.plant_step(t, force);
                let q_d = rec.main_tick(t, force, force, Plant::tf(y), &surface);
                plant.step(q_d);
                t += period;
            }
        }
        StepPlant::Joint(j) => joint(&mut rec, j, &mut surface, limits.axis_max_speed)?,
    }
    let f = rec.trace.column("force_n").unwrap_or_default();
    let max_force = f.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    Ok(AdaptiveResult { trace: rec.trace, loss_times_s: surface.losses, max_force })
}

/// Work of the main side that a perturbation has put off to a later time.
#[derive(Clone, Copy, Debug, Default)]
struct Pending {
    /// A late main tick: when it runs.
    main: Option<u64>,
    /// A late hand-over: when, and the command.
    handover: Option<(u64, f64)>,
}

fn joint<L: ForceLaw<f64, 1> + Probe, P: Perturbation>(
    rec: &mut Recorder<'_, L, P>,
    j: &SplitJoint,
    surface: &mut Surface,
    axis_max_speed: Option<f64>,
) -> Result<(), ConfigError> {
    let timing = j.link.timing;
    let sched = Scheduler::new(SchedulerConfig {
        plant_step_ns: j.plant_step_ns,
        axis_period_ns: timing.axis_period_ns,
        main_period_ns: timing.main_period_ns,
    })?;
    let mut link = AxisLink::<f64, 1, EXCHANGE_CAPACITY>::new(j.link)?;
    let mut plant = JointPlant::new(JointPlantConfig {
        params: j.params,
        step_ns: j.plant_step_ns,
        position_loop: PositionLoop::Sampled,
    })?;
    let mut aa = AntiAlias::new(j.antialias_pole, j.plant_step_ns)?;
    let mut axis_limit = match axis_max_speed {
        Some(max) => {
            let limits = OutputLimits {
                max: Vector1::new(f64::MAX),
                max_rate: Vector1::new(max),
                period: timing.axis_period_ns as f64 * 1e-9,
            };
            Some((Limiter::new(limits)?, max))
        }
        None => None,
    };
    link.reset(0, &Vector1::new(0.0));
    plant.reset(0.0, 0.0);
    let mut force = surface.update(0, plant.position());
    let duration = rec.sc.duration_ns;
    let mut pending = Pending::default();
    // The main side at `t`: the controller, then the hand-over of its command.
    let main = |rec: &mut Recorder<'_, L, P>,
                link: &mut AxisLink<f64, 1, EXCHANGE_CAPACITY>,
                pending: &mut Pending,
                t: u64,
                reading: f64,
                force: f64,
                plant: &JointPlant,
                surface: &Surface| {
        let q_d = rec.main_tick(t, reading, force, Plant::joint(plant), surface);
        if let Some((_, q)) = pending.handover.take() {
            // A late hand-over still due goes first.
            link.main_tick(t, &SetPoint::at_rest(Vector1::new(q)));
        }
        match rec.perturbation.handover(t) {
            Handover::OnTime => link.main_tick(t, &SetPoint::at_rest(Vector1::new(q_d))),
            Handover::Late(d) => pending.handover = Some((t.saturating_add(d), q_d)),
            Handover::Lost => {}
        }
    };
    // Work put off to `t` or earlier, at time `t`.
    let due = |rec: &mut Recorder<'_, L, P>,
               link: &mut AxisLink<f64, 1, EXCHANGE_CAPACITY>,
               pending: &mut Pending,
               t: u64,
               reading: f64,
               force: f64,
               plant: &JointPlant,
               surface: &Surface| {
        if let Some((at, q)) = pending.handover
            && at <= t
        {
            pending.handover = None;
            link.main_tick(t, &SetPoint::at_rest(Vector1::new(q)));
        }
        if pending.main.is_some_and(|at| at <= t) {
            pending.main = None;
            main(rec, link, pending, t, reading, force, plant, surface);
        }
    };
    for tick in sched.take_while(|t| t.time_ns < duration) {
        due(rec, &mut link, &mut pending, tick.time_ns, aa.output(), force, &plant, surface);
        if tick.main {
            match rec.perturbation.main_timing(tick.time_ns) {
                MainTiming::OnTime => {
                    main(rec, &mut link, &mut pending, tick.time_ns, aa.output(), force, &plant, surface)
                }
                MainTiming::Late(d) if d > 0 && d < timing.main_period_ns => {
                    pending.main = Some(tick.time_ns + d);
                }
                MainTiming::Late(0) => {
                    main(rec, &mut link, &mut pending, tick.time_ns, aa.output(), force, &plant, surface)
                }
                MainTiming::Late(_) | MainTiming::Skipped => {}
            }
        }
        if tick.axis {
            let mut sp = link.axis_tick(tick.time_ns);
            if let Some((limiter, max)) = &mut axis_limit {
                let q = limiter.step(&sp.position);
                sp = SetPoint::new(q, sp.velocity.map(|v| v.clamp(-*max, *max)));
            }
            rec.perturbation.axis_tick(tick.time_ns, &sp, link.starved_ns(tick.time_ns));
            plant.command(sp.position[0], sp.velocity[0]);
        }
        for s in 0..tick.plant_steps {
            let t = tick.time_ns + s * j.plant_step_ns;
            if s > 0 {
                due(rec, &mut link, &mut pending, t, aa.output(), force, &plant, surface);
            }
            // The contact pushes back on the joint: joint force −F.
            plant.step(-force);
            let t_next = t + j.plant_step_ns;
            let q = plant.position() - rec.perturbation.surface_shift(t_next);
            surface.schedule(t_next, q)?;
            let next = surface.update(t_next, q);
            rec.perturbation.plant_step(t_next, next);
            aa.step(force, next);
            force = next;
        }
    }
    Ok(())
}
