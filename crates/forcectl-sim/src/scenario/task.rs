//! The contact task of seed 2 §5.3 (Fig. 5) on a simulated robot: approach,
//! impact, force tracking along a path, depart.
//!
//! # The task
//!
//! Seed 2 plans every experiment the same way: "a free movement in the
//! minus Z direction with constant speed, switching to force control in the
//! Z direction when the measured force surpassed a threshold of 1 N. The
//! impact control consisted of a proportional gain of less value until
//! reaching the reference force (5 N or 10 N). When the force reference was
//! reached, the robot started a controlled movement on the Y direction,
//! maintaining the pressure force over the workpiece surface." [`ContactTask`]
//! runs that task, one robot period at a time, on a [`Workcell`]: the core's
//! [`PhaseMachine`] decides the phase, the core's [`OuterLaw`] (seed 2
//! Table 1) closes the force loop, and the command goes to the robot's own
//! motion loop as a pose, an increment or a twist, according to the loop's
//! [`Mode`] (seed 2 Fig. 1). A [`Path`] gives the planned poses; the task
//! moves along it with a trapezoidal speed profile (seed 2 §5.2: "an
//! external trapezoidal trajectory generator").
//!
//! # The task frame and the hybrid command
//!
//! The task is written in a fixed task frame `R` (its axes in the base
//! frame; translations first, then rotations). The [`Selection`] (FSEL)
//! says which task axes are force controlled and on which channel of the
//! measured wrench they read their force: the wrench the sensor measures on
//! the tool ([`Workcell::measured_wrench`]), expressed in the task frame, is
//! the conditioner's six channels. One force axis is the contact normal
//! ([`TaskConfig::normal`]): the phase machine runs on it. Signs follow the
//! core (see [`forcectl::law`]): along a force axis, positive is *into* the
//! surface, the routed force is positive when pressing, and so is the
//! law's output `u`. For a tool pressing down, the task z axis points down
//! ([`TaskFrame::pressing_down`]) and the surface pushes the tool along
//! −z: FSEL `−3` on the normal.
//!
//! Every period the command `y` (task axes, in the units of the interface)
//! is seed 1 eq. 1, `y = S x_f + (I − S) x_p`:
//!
//! - `x_f`, on force axes while the law is in charge (impact, tracking): the
//!   law's output `u`;
//! - `x_p`, on position axes (and on force axes while the law is frozen):
//!   the path, in the interface's units — a pose offset from the plan (0:
//!   the plan itself) for [`Interface::Pose`]; the increment that reaches
//!   the plan's next pose, `(plan ⊖ x) + ẋ_p T`, for [`Interface::Increment`];
//!   the twist `k_s (plan ⊖ x) + ẋ_p` for [`Interface::Twist`] and
//!   [`Interface::Speedl`] (the user program servoing its plan with the gain
//!   `k_s` = [`TaskConfig::servo_gain`], as a UR script does with the actual
//!   TCP pose);
//! - on the normal while the law is not in charge (approach, lost, depart),
//!   the phase machine's velocity `v`: a target offset `a` from the plan,
//!   integrated by `v T` from the robot's measured offset `d_n` when the law
//!   let go, sent as the pose offset `a` or as the increment `a − d_n` (the
//!   loop follows an increment only partly within one period); for a twist,
//!   `v` itself.
//!
//! For [`Interface::Pose`] the law's output is therefore the offset of the
//! target from the plan along the normal: `z_d = z_p + u`, seed 2 Fig. 1a
//! and Table 2's `x_d` with `x_e` the surface measured from the plan. The
//! core's [`Guard`] then bounds the change of every force-axis command per
//! period (`max_speed · T`, in the interface's units: m for a pose offset
//! and an increment, m/s for a twist — speedl's acceleration), reports
//! position axes that stray from the plan by more than `max_deviation`, and
//! stops on a force above `max_force`.
//!
//! # One period
//!
//! 1. Read the robot at `t_k`: TCP pose and twist (link encoders), the
//!    sensor's held sample turned into the task frame.
//! 2. Condition it (the core's [`Conditioner`]) and route it
//!    ([`Selection::forces`]); a faulted sample stops the task.
//! 3. The phase machine, on the normal's force, with the task program's
//!    command: `Approach` on the first period, `Depart` once the path has
//!    been covered and [`TaskConfig::dwell_after`] has passed.
//! 4. The law: on entering [`Phase::Impact`] (from the approach or after a
//!    contact loss) its gains are scaled by the impact scale and it is
//!    engaged on the current command ([`OuterLaw::engage`]: bumpless); in
//!    impact and tracking it steps, with the gains of the phase's gain scale
//!    (changed by [`OuterLaw::set_gains`], bumpless); otherwise it is frozen
//!    (not stepped: no wind-up in the air). The impact law is Pérez-Ubeda
//!    et al. 2020 §5.3's "proportional gain of less value": the law's loop
//!    gain times the impact scale ([`forcectl::ScaledLaw`]: `K_p`, `K_d`
//!    and `K_i` together, `K_v` and `K_ff` kept), as for every law and
//!    every caller of the core's task tick.
//! 5. The command `y` (above), through the guard; a force stop is an
//!    emergency stop (seed 2 §6.1.1: "the security measures were activated,
//!    causing an emergency stop"): the phase machine is aborted, the robot
//!    is sent a stop (its pose held, a zero increment or twist) and the task
//!    ends.
//! 6. `y` in the base frame, as the loop's [`Command`]; one
//!    [`Workcell::period`].
//! 7. The path advances only while the phase machine allows it
//!    ([`PhaseOutput::path_may_advance`](forcectl::PhaseOutput), i.e. in
//!    tracking) and [`TaskConfig::dwell_before`] has passed since the
//!    reference was first reached; otherwise its speed drops to zero.
//!
//! Steps 2–5 are the core's task tick, [`TaskController`]; this task only
//! adds what the core cannot know: the path, the interface's units
//! ([`TaskHooks`]: an increment or a twist along the normal while the law
//! is not in charge), the program's commands and the record.
//!
//! # What is recorded
//!
//! Every period a row of [`TASK_COLUMNS`] ([`Trace`]) and every phase
//! change, guard fault and stop as a [`TaskEvent`]. Forces in the trace:
//! `force_n` is the conditioned force on the normal (pressing positive) the
//! controller used, `true_force_n` the same from the true contact wrench,
//! `fx_n`, `fy_n`, `fz_n` the measured force on the tool in the base frame
//! (pressing down reads `fz_n > 0`).

use forcectl::validate::Check;
use forcectl::{
    ConditionerConfig, ConfigError, ControllerInput, Fault, ForceControllerConfig, GuardConfig, GuardFault, Interval,
    OuterLaw, OuterLawConfig, Phase, PhaseCommand, PhaseConfig, PhaseEvent, Rule, Selection, SensorFault,
    TaskController, TaskControllerConfig, TaskHooks, TaskInput,
};
use forcectl_model::pose_error;
use nalgebra::{Isometry3, Matrix6, Translation3, UnitQuaternion, Vector3, Vector6};

use crate::env::geometry::Environment;
use crate::metrics::{ForceMetrics, ImpactMetrics, force_metrics, impact_metrics};
use crate::robot::{Command, InnerLoopConfig, Mapping, Mode, Workcell, compose};
use crate::trace::Trace;

const CHECK: Check = Check::new("ContactTask");

/// A planned path: poses of the TCP (base frame) along an arc parameter
/// `s ∈ [0, length]` in metres.
pub trait Path {
    /// Length of the path, m (≥ 0, finite).
    fn length(&self) -> f64;
    /// The planned pose at `s` (clamped to `[0, length]`).
    fn pose(&self, s: f64) -> Isometry3<f64>;
}

/// A straight stroke from `start` to `end`: the position along the segment,
/// the orientation interpolated by slerp; `s` is the distance travelled.
///
/// ```
/// use forcectl_sim::scenario::task::{Line, Path};
/// use nalgebra::Isometry3;
/// let l = Line::new(Isometry3::translation(0.0, 0.0, 0.1), Isometry3::translation(0.0, 0.2, 0.1));
/// assert!((l.length() - 0.2).abs() < 1e-15);
/// assert!((l.pose(0.05).translation.y - 0.05).abs() < 1e-15);
/// assert_eq!(l.pose(1.0).translation.y, 0.2);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Line {
    /// The first pose.
    pub start: Isometry3<f64>,
    /// The last pose.
    pub end: Isometry3<f64>,
}

impl Line {
    /// The stroke from `start` to `end`.
    pub fn new(start: Isometry3<f64>, end: Isometry3<f64>) -> Self {
        Self { start, end }
    }
}

impl Path for Line {
    fn length(&self) -> f64 {
        (self.end.translation.vector - self.start.translation.vector).norm()
    }

    fn pose(&self, s: f64) -> Isometry3<f64> {
        let l = self.length();
        let a = if l > 0.0 { (s / l).clamp(0.0, 1.0) } else { 0.0 };
        let p = self.start.translation.vector.lerp(&self.end.translation.vector, a);
        let r = self.start.rotation.slerp(&self.end.rotation, a);
        Isometry3::from_parts(Translation3::from(p), r)
    }
}

/// A trapezoidal speed profile along a path (seed 2 §5.2): accelerate at
/// `acceleration` up to `speed`, decelerate to stop at the path's end.
///
/// ```
/// use forcectl_sim::scenario::task::SpeedProfile;
/// let p = SpeedProfile { speed: 0.01, acceleration: 0.1 };
/// let (mut s, mut v, mut ended) = (0.0, 0.0, false);
/// let mut periods = 0;
/// while !ended {
///     (s, v, ended) = p.step(s, v, 0.02, 0.008);
///     periods += 1;
/// }
/// assert_eq!(s, 0.02);
/// // 2 s at 10 mm/s plus about 0.1 s lost to each ramp.
/// assert!((periods as f64 * 0.008 - 2.1).abs() < 0.05);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpeedProfile {
    /// Cruise speed, m/s (> 0).
    pub speed: f64,
    /// Acceleration and deceleration, m/s² (> 0).
    pub acceleration: f64,
}

impl SpeedProfile {
    /// One period `dt` from the position `s` and speed `v` on a path of
    /// `length`: the new position and speed, and whether the end is reached
    /// (then `s = length`, `v = 0`). The speed never exceeds what still lets
    /// the profile stop at the end, `√(2 a (length − s))`.
    pub fn step(&self, s: f64, v: f64, length: f64, dt: f64) -> (f64, f64, bool) {
        let a = self.acceleration;
        let stop = (2.0 * a * (length - s).max(0.0)).sqrt();
        let target = self.speed.min(stop);
        let v = if target > v { (v + a * dt).min(target) } else { target };
        let s = (s + v * dt).min(length);
        if s >= length - 1e-12 || (v == 0.0 && stop == 0.0) { (length, 0.0, true) } else { (s, v, false) }
    }
}

/// The axes of the task frame in the base frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TaskFrame {
    /// `R`: a task-frame vector `v_t` is `R v_t` in the base frame.
    pub rotation: UnitQuaternion<f64>,
}

impl TaskFrame {
    /// The base frame itself.
    pub fn base() -> Self {
        Self { rotation: UnitQuaternion::identity() }
    }

    /// For a tool pressing down: task z along base −z (into a horizontal
    /// surface below the tool), task y along base +y, task x along base −x
    /// (a half turn about y). The normal force reads on channel 3 with the
    /// sign reversed (the surface pushes the tool up): FSEL `−3`.
    pub fn pressing_down() -> Self {
        Self { rotation: UnitQuaternion::from_axis_angle(&Vector3::y_axis(), std::f64::consts::PI) }
    }

    /// A base-frame 6-vector (translation part, rotation part) in task axes.
    pub fn to_task(&self, v: &Vector6<f64>) -> Vector6<f64> {
        let inv = self.rotation.inverse();
        let a = inv * Vector3::new(v[0], v[1], v[2]);
        let b = inv * Vector3::new(v[3], v[4], v[5]);
        Vector6::new(a.x, a.y, a.z, b.x, b.y, b.z)
    }

    /// A task-frame 6-vector in base axes.
    pub fn to_base(&self, v: &Vector6<f64>) -> Vector6<f64> {
        let a = self.rotation * Vector3::new(v[0], v[1], v[2]);
        let b = self.rotation * Vector3::new(v[3], v[4], v[5]);
        Vector6::new(a.x, a.y, a.z, b.x, b.y, b.z)
    }

    /// Task axis `i` (0–5) as a unit vector of the base frame (of the
    /// translation part for `i < 3`, of the rotation part otherwise).
    pub fn axis(&self, i: usize) -> Vector3<f64> {
        self.rotation * Vector3::ith(i % 3, 1.0)
    }
}

/// How the task's command reaches the robot's motion loop.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Interface {
    /// [`Mode::AbsolutePosition`]: the command is the target pose, the plan
    /// offset by `R y` ([`Command::Pose`]; seed 2 Fig. 1a, UR `movel` to an
    /// absolute pose).
    Pose,
    /// [`Mode::IncrementalPosition`]: the command is the increment `R y`
    /// from the measured pose ([`Command::Increment`]; Fig. 1b).
    Increment,
    /// [`Mode::Velocity`]: the command is the twist `R y`
    /// ([`Command::Twist`]; Fig. 1c).
    Twist,
    /// A twist integrated by the robot controller into the target of its
    /// absolute position loop ([`Speedl`]), as UR's `speedl` does.
    Speedl(Speedl),
}

impl Interface {
    /// The interface a loop in `mode` takes directly.
    pub fn direct(mode: Mode) -> Self {
        match mode {
            Mode::AbsolutePosition => Interface::Pose,
            Mode::IncrementalPosition => Interface::Increment,
            Mode::Velocity => Interface::Twist,
        }
    }

    /// The loop mode the interface needs.
    pub fn mode(&self) -> Mode {
        match self {
            Interface::Pose | Interface::Speedl(_) => Mode::AbsolutePosition,
            Interface::Increment => Mode::IncrementalPosition,
            Interface::Twist => Mode::Velocity,
        }
    }

    /// A short name for tables and file names.
    pub fn name(&self) -> &'static str {
        match self {
            Interface::Pose => "absolute position",
            Interface::Increment => "incremental position",
            Interface::Twist => "velocity (P)",
            Interface::Speedl(_) => "velocity (PI, speedl)",
        }
    }
}

/// A velocity command integrated by the robot controller: every period
/// the commanded twist `ẋ_d` moves a target pose `x_T` (`x_T ← x_T ⊕ ẋ_d
/// T`, from the measured pose at the start), and the absolute position loop
/// is sent `x_T ⊕ L ẋ_d`, with the lead `L = K_dx K_px⁻¹` per Cartesian
/// axis. With the Jacobian-transpose loop `τ = Jᵀ (K_px e − K_dx ẋ)` this is
/// exactly seed 2's PI velocity loop, eq. 25 (Cartesian form):
///
/// ```text
/// τ = Jᵀ [ K_dx (ẋ_d − ẋ) + K_px ∫ (ẋ_d − ẋ) dt ]      ∫(ẋ_d − ẋ) dt = x_T − x
/// ```
///
/// with the proportional gain `K_pẋ = K_dx` of the P velocity loop and the
/// integral gain `K_iẋ = K_px`, which acts as an active stiffness (eq. 32;
/// constant for the transpose). Against a surface the integral keeps
/// pushing while `ẋ_d ≠ 0`, so any outer law settles where its output is
/// zero: "if the velocity control is a proportional-integral control, the
/// force error in steady state will be zero" (seed 2 §4.4.3). This is also
/// what UR's `speedl` does: the controller turns the commanded tool speed
/// into position set-points for its joint servos. Translations compose
/// exactly; rotations to first order in `ẋ_d T`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Speedl {
    /// `L = K_dx / K_px` per Cartesian axis, s (0 where `K_px = 0`).
    pub lead: Vector6<f64>,
    target: Option<Isometry3<f64>>,
}

impl Speedl {
    /// For the absolute Jacobian-transpose position loop `cfg`: the lead
    /// from its gains. Errors: `mode`/`mapping` of another loop
    /// ([`Rule::Within`] the one allowed value: 0 = absolute position,
    /// 1 = Jacobian transpose).
    pub fn new(cfg: &InnerLoopConfig<6>) -> Result<Self, ConfigError> {
        let check = Check::new("Speedl");
        if cfg.mode != Mode::AbsolutePosition {
            return Err(check.error("mode", mode_code(cfg.mode), Rule::Within(Interval::closed(0.0, 0.0))));
        }
        if cfg.mapping != Mapping::JacobianTranspose {
            return Err(check.error("mapping", 0.0, Rule::Within(Interval::closed(1.0, 1.0))));
        }
        let lead = Vector6::from_fn(|i, _| {
            let k = cfg.cartesian_gain[i];
            if k > 0.0 { cfg.cartesian_damping[i] / k } else { 0.0 }
        });
        Ok(Self { lead, target: None })
    }

    /// The integrated target `x_T` (`None` before the first command).
    pub fn target(&self) -> Option<&Isometry3<f64>> {
        self.target.as_ref()
    }

    /// The pose command for the twist `twist` (base frame) held over the
    /// next `period` s, the robot at `measured`; advances `x_T`.
    pub fn command(&mut self, twist: &Vector6<f64>, measured: &Isometry3<f64>, period: f64) -> Command {
        let x_t = *self.target.get_or_insert(*measured);
        let pose = compose(&x_t, &self.lead.component_mul(twist));
        self.target = Some(compose(&x_t, &(twist * period)));
        Command::Pose(pose)
    }

    /// Holds the target where it is (a stop): the command without lead.
    pub fn hold(&mut self, measured: &Isometry3<f64>) -> Command {
        Command::Pose(*self.target.get_or_insert(*measured))
    }
}

fn mode_code(mode: Mode) -> f64 {
    match mode {
        Mode::AbsolutePosition => 0.0,
        Mode::IncrementalPosition => 1.0,
        Mode::Velocity => 2.0,
    }
}

/// Configuration of a [`ContactTask`]. Periods (of the law's limits, the
/// guard and the phase machine) must be the motion loop's.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TaskConfig {
    /// The task frame.
    pub frame: TaskFrame,
    /// FSEL on the task axes; channels are the measured wrench in the task
    /// frame `(F_x, F_y, F_z, T_x, T_y, T_z)`.
    pub selection: Selection<6, 6>,
    /// The task axis of the contact normal (0–5), a force axis.
    pub normal: usize,
    /// Force reference per task axis (N, N m; pressing positive), used on
    /// force axes.
    pub force_ref: Vector6<f64>,
    /// The outer law (seed 2 Table 1), at full gain; its limits bound `u`
    /// in the interface's units.
    pub law: OuterLawConfig<f64, 6>,
    /// Sensor conditioning of the six channels.
    pub conditioner: ConditionerConfig<f64, 6>,
    /// Task limits.
    pub guard: GuardConfig<f64, 6>,
    /// Phases of the normal: thresholds, impact gain scale, speeds, depart.
    pub phases: PhaseConfig<f64>,
    /// Path speed, m/s (> 0).
    pub speed: f64,
    /// Path acceleration and deceleration, m/s² (> 0).
    pub acceleration: f64,
    /// `k_s`, the gain with which twists and increments servo the plan on
    /// position axes, 1/s (≥ 0).
    pub servo_gain: f64,
    /// Time in tracking, after the reference is first reached, before the
    /// path starts moving, s (≥ 0).
    pub dwell_before: f64,
    /// Time at the end of the path before the depart, s (≥ 0).
    pub dwell_after: f64,
    /// The task stops after this time, s (> 0).
    pub timeout: f64,
    /// Record eq. 12's stiffness and the loop's active stiffness along the
    /// normal every period (two Jacobians and a 6×6 inverse each).
    pub record_stiffness: bool,
}

/// The trace columns of a [`ContactTask`], one row per robot period at the
/// period's start:
///
/// - `time_s`; `phase` (0 idle, 1 approach, 2 impact, 3 tracking, 4 lost,
///   5 depart, 6 done; [`phase_code`]);
/// - `force_ref_n`, `force_n` (conditioned, on the normal, pressing
///   positive), `true_force_n` (the same from the true contact wrench);
/// - `fx_n`, `fy_n`, `fz_n`: the measured force on the tool, base frame;
/// - `x_m`, `y_m`, `z_m`: the TCP (link encoders), base frame;
///   `rot_x_rad`, `rot_y_rad`, `rot_z_rad`: its orientation relative to the
///   plan's, as a rotation vector in the base frame;
/// - `path_s_m`: the path parameter;
/// - `command_n`: the normal's command sent (interface units: m offset, m
///   increment or m/s);
/// - `u_n`: the law's output on the normal; `gain_scale`;
/// - `kz_n_per_m`: seed 2 eq. 12's Cartesian stiffness `J⁻ᵀ K_q J⁻¹` along
///   the normal at the link positions; `active_k_n`: `1 / (n C n)` with `C`
///   the inverse of the loop's active matrix
///   ([`InnerLoopConfig::active_matrix`]: N/m for position loops, N s/m for
///   the velocity loop); both NaN unless [`TaskConfig::record_stiffness`];
/// - `contact`: 1 while the true normal force is positive.
pub const TASK_COLUMNS: [&str; 21] = [
    "time_s",
    "phase",
    "force_ref_n",
    "force_n",
    "true_force_n",
    "fx_n",
    "fy_n",
    "fz_n",
    "x_m",
    "y_m",
    "z_m",
    "rot_x_rad",
    "rot_y_rad",
    "rot_z_rad",
    "path_s_m",
    "command_n",
    "u_n",
    "gain_scale",
    "kz_n_per_m",
    "active_k_n",
    "contact",
];

/// The trace code of a phase (see [`TASK_COLUMNS`]).
pub const fn phase_code(p: Phase) -> f64 {
    match p {
        Phase::Idle => 0.0,
        Phase::Approach => 1.0,
        Phase::Impact => 2.0,
        Phase::Tracking => 3.0,
        Phase::Lost => 4.0,
        Phase::Depart => 5.0,
        Phase::Done => 6.0,
    }
}

/// Something that happened during a task.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum TaskEventKind {
    /// A phase change.
    Phase(PhaseEvent),
    /// The guard reported a fault (a deviation or a non-finite input; a
    /// force limit is a [`TaskEventKind::Stop`]), at its onset.
    Guard(GuardFault),
    /// The path started moving.
    PathStart,
    /// The path reached its end.
    PathEnd,
    /// The task stopped the robot.
    Stop(StopReason),
}

/// Why a task stopped the robot.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum StopReason {
    /// The guard's force stop (an emergency stop).
    ForceLimit(GuardFault),
    /// A faulted sensor sample.
    Sensor(SensorFault),
}

/// A [`TaskEventKind`] at a time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TaskEvent {
    /// Time, s (the period's start).
    pub time_s: f64,
    /// What.
    pub kind: TaskEventKind,
}

/// How a task ended.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Outcome {
    /// Still running.
    Running,
    /// The depart was completed ([`Phase::Done`]).
    Completed,
    /// The task stopped the robot.
    Stopped(StopReason),
    /// [`TaskConfig::timeout`] passed.
    Timeout,
}

/// The state of a task after one period.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TaskStep {
    /// The phase after the period's decision.
    pub phase: Phase,
    /// The normal force the controller used, N.
    pub force: f64,
    /// The command sent.
    pub command: Command,
    /// How the task stands.
    pub outcome: Outcome,
}

/// The seed-2 contact task (see the [module docs](self)).
#[derive(Debug)]
pub struct ContactTask<P> {
    cfg: TaskConfig,
    path: P,
    interface: Interface,
    period: f64,
    /// The core's task tick: conditioning, routing, phases, law, eq. 1, guard.
    tick: TaskController<f64, OuterLaw<f64, 6>, 6, 6>,
    s: f64,
    path_speed: f64,
    tracking_ticks: u64,
    dwell_before_ticks: u64,
    dwell_after_ticks: u64,
    end_ticks: u64,
    path_started: bool,
    path_ended: bool,
    depart_sent: bool,
    last_guard: Option<GuardFault>,
    tick_count: u64,
    outcome: Outcome,
    trace: Trace,
    events: Vec<TaskEvent>,
}

/// How the robot's interface takes the normal's command while the law is
/// not in charge ([`TaskHooks`]): a pose offset is the target itself (the
/// defaults), an increment the step from the measured offset to the target,
/// a twist the phase's velocity; the other force axes of an increment or a
/// twist follow the path.
#[derive(Clone, Copy, Debug)]
enum Form {
    Pose,
    Increment,
    Twist,
}

impl TaskHooks<f64> for Form {
    fn normal_command(&mut self, target: f64, position: f64, velocity: f64) -> f64 {
        match self {
            Form::Pose => target,
            Form::Increment => target - position,
            Form::Twist => velocity,
        }
    }

    fn held_command(&mut self, last: f64, path: f64) -> f64 {
        match self {
            Form::Pose => last,
            Form::Increment | Form::Twist => path,
        }
    }
}

impl Interface {
    fn form(&self) -> Form {
        match self {
            Interface::Pose => Form::Pose,
            Interface::Increment => Form::Increment,
            Interface::Twist | Interface::Speedl(_) => Form::Twist,
        }
    }
}

fn ticks(seconds: f64, period: f64) -> u64 {
    (seconds / period).round() as u64
}

impl<P: Path> ContactTask<P> {
    /// Validates `cfg` against `cell` (the interface must match its loop's
    /// mode, every period must be the loop's) and starts in
    /// [`Phase::Idle`], the command holding the robot where it is. Errors
    /// name the field: `normal` (not below 6, and a force axis of the
    /// selection: `|fsel| ∈ [1, 6]`), `law.limits.period`, `guard.period`,
    /// `phases.period`, `speed`, `acceleration`, `servo_gain`,
    /// `dwell_before`, `dwell_after`, `timeout`, `path.length`, `interface`
    /// (the loop mode it needs, 0 absolute, 1 incremental, 2 velocity), and
    /// those of the core's blocks.
    pub fn new<E: Environment>(
        cfg: TaskConfig,
        path: P,
        interface: Interface,
        cell: &Workcell<E, 6>,
    ) -> Result<Self, ConfigError> {
        let loop_cfg = cell.inner().config();
        let period = loop_cfg.period_s();
        if interface.mode() != loop_cfg.mode {
            let m = mode_code(loop_cfg.mode);
            return Err(CHECK.error("interface", mode_code(interface.mode()), Rule::Within(Interval::closed(m, m))));
        }
        CHECK.rule("normal", cfg.normal as f64, Rule::Below(6.0))?;
        let k = cfg.selection.fsel()[cfg.normal].unsigned_abs() as f64;
        CHECK.within("selection.fsel", k, Interval::closed(1.0, 6.0)).map_err(|e| e.at_axis(cfg.normal))?;
        let same = |field: &'static str, v: f64| {
            if (v - period).abs() > 1e-12 * period {
                Err(CHECK.error(field, v, Rule::Within(Interval::closed(period, period))))
            } else {
                Ok(())
            }
        };
        same("law.limits.period", cfg.law.limits.period)?;
        same("guard.period", cfg.guard.period)?;
        same("phases.period", cfg.phases.period)?;
        CHECK.each("force_ref", &cfg.force_ref, Rule::Finite)?;
        CHECK.positive("speed", cfg.speed)?;
        CHECK.positive("acceleration", cfg.acceleration)?;
        CHECK.non_negative("servo_gain", cfg.servo_gain)?;
        CHECK.non_negative("dwell_before", cfg.dwell_before)?;
        CHECK.non_negative("dwell_after", cfg.dwell_after)?;
        CHECK.positive("timeout", cfg.timeout)?;
        let length = path.length();
        CHECK.non_negative("path.length", length)?;

        let x = cell.arm().tcp_pose();
        let dev = cfg.frame.to_task(&pose_error(&path.pose(0.0), &x));
        // A pose offset starts where the robot is; an increment or a twist at rest.
        let command = match interface {
            Interface::Pose => dev,
            _ => Vector6::zeros(),
        };
        let controller = ForceControllerConfig {
            conditioner: cfg.conditioner,
            selection: cfg.selection,
            guard: cfg.guard,
            contact_threshold: Vector6::repeat(cfg.phases.contact_threshold),
        };
        let tick_cfg = TaskControllerConfig { controller, phases: cfg.phases, normal: cfg.normal, normal_sign: 1.0 };
        let mut tick = TaskController::new(tick_cfg, OuterLaw::new(cfg.law)?)?;
        tick.hold(&command);
        Ok(Self {
            tick,
            s: 0.0,
            path_speed: 0.0,
            tracking_ticks: 0,
            dwell_before_ticks: ticks(cfg.dwell_before, period),
            dwell_after_ticks: ticks(cfg.dwell_after, period),
            end_ticks: 0,
            path_started: false,
            path_ended: false,
            depart_sent: false,
            last_guard: None,
            tick_count: 0,
            outcome: Outcome::Running,
            trace: Trace::new(&TASK_COLUMNS),
            events: Vec::new(),
            cfg,
            path,
            interface,
            period,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &TaskConfig {
        &self.cfg
    }

    /// The current phase.
    pub fn phase(&self) -> Phase {
        self.tick.phase()
    }

    /// The path parameter, m.
    pub fn progress(&self) -> f64 {
        self.s
    }

    /// The law (its gains in force, integral, output).
    pub fn law(&self) -> &OuterLaw<f64, 6> {
        self.tick.controller().law()
    }

    /// How the task stands.
    pub fn outcome(&self) -> Outcome {
        self.outcome
    }

    /// Time of the next period, s.
    pub fn time(&self) -> f64 {
        self.tick_count as f64 * self.period
    }

    fn event(&mut self, kind: TaskEventKind) {
        self.events.push(TaskEvent { time_s: self.time(), kind });
    }

    /// The plan's twist at `s` moving at `speed` (base frame).
    fn plan_twist(&self, speed: f64) -> Vector6<f64> {
        let l = self.path.length();
        if speed == 0.0 || l == 0.0 {
            return Vector6::zeros();
        }
        let ds = (1e-4 * l).min(1e-4);
        let (a, b) = if self.s + ds <= l { (self.s, self.s + ds) } else { (self.s - ds, self.s) };
        pose_error(&self.path.pose(a), &self.path.pose(b)) * (speed / ds)
    }

    /// One robot period (see the [module docs](self#one-period)). After the
    /// task has ended it only holds the robot.
    pub fn step<E: Environment>(&mut self, cell: &mut Workcell<E, 6>) -> TaskStep {
        let frame = self.cfg.frame;
        let n = self.cfg.normal;
        let t = self.time();
        let x = cell.arm().tcp_pose();
        let twist = cell.arm().tcp_twist();
        let measured = cell.measured_wrench();
        let raw = frame.to_task(&measured);
        let true_f = self.cfg.selection.forces(&frame.to_task(cell.wrench()))[n];
        let plan = self.path.pose(self.s);
        let dev = frame.to_task(&pose_error(&plan, &x));
        let plan_twist = frame.to_task(&self.plan_twist(self.path_speed));

        if self.outcome != Outcome::Running {
            let f = self.tick.controller().selection().forces(&raw)[n];
            let cmd = self.stop_command(&x);
            cell.period(&cmd);
            self.tick_count += 1;
            return TaskStep { phase: self.tick.phase(), force: f, command: cmd, outcome: self.outcome };
        }

        // The task program.
        let program = if self.tick_count == 0 {
            Some(PhaseCommand::Approach)
        } else if self.path_ended && !self.depart_sent && self.end_ticks >= self.dwell_after_ticks {
            self.depart_sent = true;
            Some(PhaseCommand::Depart)
        } else {
            None
        };
        // The path in the interface's units; the measured position such that
        // `position − path` is the deviation from the plan, and on the
        // normal the measured offset from the plan (where its target starts
        // when the law lets go).
        let path_term = match self.interface {
            Interface::Pose => Vector6::zeros(),
            Interface::Increment => -dev + plan_twist * self.period,
            Interface::Twist | Interface::Speedl(_) => -dev * self.cfg.servo_gain + plan_twist,
        };
        let mut position = path_term + dev;
        position[n] = dev[n];
        let sample = ControllerInput {
            raw,
            gravity: Vector6::zeros(),
            force_ref: self.cfg.force_ref,
            path: path_term,
            position,
            velocity: frame.to_task(&twist),
        };
        let out = self.tick.step(&TaskInput { sample, sequence: None, command: program }, &mut self.interface.form());
        let (ph, f) = (out.phase, out.force);
        if let Some(e) = ph.event {
            self.event(TaskEventKind::Phase(e));
        }
        match out.fault {
            Some(Fault::Sensor(fault)) => return self.stop(cell, &x, StopReason::Sensor(fault), f[n]),
            Some(Fault::Guard(fault @ GuardFault::ForceLimit { .. })) => {
                return self.stop(cell, &x, StopReason::ForceLimit(fault), f[n]);
            }
            Some(Fault::Guard(fault)) if self.last_guard != Some(fault) => self.event(TaskEventKind::Guard(fault)),
            _ => {}
        }
        self.last_guard = match out.fault {
            Some(Fault::Guard(fault)) => Some(fault),
            _ => None,
        };

        let yb = frame.to_base(&out.command);
        let cmd = match &mut self.interface {
            Interface::Pose => Command::Pose(compose(&plan, &yb)),
            Interface::Increment => Command::Increment(yb),
            Interface::Twist => Command::Twist(yb),
            Interface::Speedl(s) => s.command(&yb, &x, self.period),
        };

        let (kz, active) = if self.cfg.record_stiffness { self.stiffness(cell) } else { (f64::NAN, f64::NAN) };
        let rot = pose_error(&plan, &x);
        let fd = if self.cfg.selection.is_force(n) { self.cfg.force_ref[n] } else { 0.0 };
        self.trace.push(&[
            t,
            phase_code(ph.phase),
            fd,
            f[n],
            true_f,
            measured[0],
            measured[1],
            measured[2],
            x.translation.x,
            x.translation.y,
            x.translation.z,
            rot[3],
            rot[4],
            rot[5],
            self.s,
            out.command[n],
            out.law[n],
            ph.gain_scale,
            kz,
            active,
            if true_f > 0.0 { 1.0 } else { 0.0 },
        ]);

        cell.period(&cmd);
        self.tick_count += 1;
        self.advance(ph.path_may_advance, ph.phase == Phase::Tracking);
        if ph.phase == Phase::Done {
            self.outcome = Outcome::Completed;
        } else if self.time() >= self.cfg.timeout {
            self.outcome = Outcome::Timeout;
        }
        TaskStep { phase: ph.phase, force: f[n], command: cmd, outcome: self.outcome }
    }

    /// The path's trapezoidal profile over one period.
    fn advance(&mut self, may: bool, tracking: bool) {
        if tracking {
            self.tracking_ticks += 1;
        }
        if self.path_ended {
            self.end_ticks += 1;
            return;
        }
        let allowed = may && self.tracking_ticks > self.dwell_before_ticks;
        if !allowed {
            self.path_speed = 0.0;
            return;
        }
        if !self.path_started {
            self.path_started = true;
            self.event(TaskEventKind::PathStart);
        }
        let profile = SpeedProfile { speed: self.cfg.speed, acceleration: self.cfg.acceleration };
        let (s, v, ended) = profile.step(self.s, self.path_speed, self.path.length(), self.period);
        (self.s, self.path_speed) = (s, v);
        if ended {
            self.path_ended = true;
            self.event(TaskEventKind::PathEnd);
        }
    }

    fn stop_command(&mut self, x: &Isometry3<f64>) -> Command {
        match &mut self.interface {
            Interface::Pose => Command::Pose(*x),
            Interface::Increment => Command::Increment(Vector6::zeros()),
            Interface::Twist => Command::Twist(Vector6::zeros()),
            Interface::Speedl(s) => s.hold(x),
        }
    }

    fn stop<E: Environment>(
        &mut self,
        cell: &mut Workcell<E, 6>,
        x: &Isometry3<f64>,
        reason: StopReason,
        force: f64,
    ) -> TaskStep {
        self.tick.abort();
        self.event(TaskEventKind::Stop(reason));
        self.outcome = Outcome::Stopped(reason);
        let cmd = self.stop_command(x);
        cell.period(&cmd);
        self.tick_count += 1;
        TaskStep { phase: self.tick.phase(), force, command: cmd, outcome: self.outcome }
    }

    /// Eq. 12's stiffness and the loop's active stiffness along the normal.
    fn stiffness<E: Environment>(&self, cell: &Workcell<E, 6>) -> (f64, f64) {
        let n = self.cfg.normal;
        let d = self.cfg.frame.axis(n);
        let q = cell.arm().link_position();
        let chain = cell.arm().chain();
        let block = if n < 3 { 0 } else { 3 };
        let along = |m: &Matrix6<f64>| d.dot(&(m.fixed_view::<3, 3>(block, block) * d));
        let kq = Matrix6::from_diagonal(&cell.arm().config().stiffness);
        let kz = forcectl_model::stiffness::cartesian_stiffness_at(chain, &q, &kq).map_or(f64::NAN, |k| along(&k));
        let active = cell
            .inner()
            .config()
            .active_matrix(chain, &q)
            .and_then(|k| k.try_inverse())
            .map_or(f64::NAN, |c| 1.0 / along(&c));
        (kz, active)
    }

    /// Runs periods until the task ends (completed, stopped or timed out)
    /// and returns the record.
    pub fn run<E: Environment>(mut self, cell: &mut Workcell<E, 6>) -> TaskResult {
        while self.outcome == Outcome::Running {
            self.step(cell);
        }
        self.finish()
    }

    /// The record so far.
    pub fn finish(self) -> TaskResult {
        TaskResult { trace: self.trace, events: self.events, outcome: self.outcome, period: self.period }
    }
}

/// The record of a task: trace, events, outcome, and the metrics of its
/// windows.
#[derive(Clone, Debug)]
pub struct TaskResult {
    /// One row of [`TASK_COLUMNS`] per period.
    pub trace: Trace,
    /// Phase changes, guard faults, path start and end, stops.
    pub events: Vec<TaskEvent>,
    /// How it ended.
    pub outcome: Outcome,
    /// The robot period, s.
    pub period: f64,
}

impl TaskResult {
    /// A column of the trace (empty for an unknown name).
    pub fn column(&self, name: &str) -> &[f64] {
        self.trace.column(name).unwrap_or(&[])
    }

    /// The time of the first event matching `pred`.
    pub fn first(&self, pred: impl Fn(&TaskEventKind) -> bool) -> Option<f64> {
        self.events.iter().find(|e| pred(&e.kind)).map(|e| e.time_s)
    }

    /// First contact: the first change into [`Phase::Impact`].
    pub fn contact_time(&self) -> Option<f64> {
        self.first(|k| matches!(k, TaskEventKind::Phase(e) if e.to == Phase::Impact))
    }

    /// When the path started and stopped moving (the stroke): `(start,
    /// end)`, the end the last period's time if the path never ended.
    pub fn stroke(&self) -> Option<(f64, f64)> {
        let start = self.first(|k| matches!(k, TaskEventKind::PathStart))?;
        let last = self.column("time_s").last().copied()?;
        let end = self.first(|k| matches!(k, TaskEventKind::PathEnd)).unwrap_or(last);
        Some((start, end))
    }

    /// Contact losses: changes into [`Phase::Lost`].
    pub fn contact_losses(&self) -> usize {
        self.events.iter().filter(|e| matches!(e.kind, TaskEventKind::Phase(p) if p.to == Phase::Lost)).count()
    }

    /// Whether the task ended in an emergency stop (the guard's force stop).
    pub fn emergency_stop(&self) -> Option<f64> {
        self.first(|k| matches!(k, TaskEventKind::Stop(StopReason::ForceLimit(_))))
    }

    /// The samples of `column` at times in `[from, to]`, with their times.
    pub fn window(&self, column: &str, from: f64, to: f64) -> (Vec<f64>, Vec<f64>) {
        let t = self.column("time_s");
        let y = self.column(column);
        t.iter().zip(y).filter(|(t, _)| **t >= from && **t <= to).map(|(t, y)| (*t, *y)).unzip()
    }

    /// The force-tracking metrics of the normal force (`force_n`, what the
    /// controller measured) over the stroke, pick band `±band` N.
    pub fn tracking_metrics(&self, band: f64) -> Option<ForceMetrics> {
        let (from, to) = self.stroke()?;
        let (t, f) = self.window("force_n", from, to);
        let fd = self.column("force_ref_n").last().copied()?;
        force_metrics(&t, &f, fd, band)
    }

    /// The impact metrics of the normal force from the first contact to the
    /// start of the stroke (or the end of the run), settling band `±band` N.
    pub fn impact_metrics(&self, band: f64) -> Option<ImpactMetrics> {
        let c = self.contact_time()?;
        let end = match self.stroke() {
            Some((s, _)) => s,
            None => self.column("time_s").last().copied()?,
        };
        let fd = self.column("force_ref_n").last().copied()?;
        impact_metrics(self.column("time_s"), self.column("force_n"), fd, c, end, band)
    }
}
