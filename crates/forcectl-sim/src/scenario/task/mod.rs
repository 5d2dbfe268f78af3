//! The contact task of Pérez-Ubeda et al. 2020 §5.3 (Fig. 5) on a simulated robot: approach,
//! impact, force tracking along a path, depart.
//!
//! # The task
//!
//! Pérez-Ubeda et al. 2020 plans every experiment the same way: "a free movement in the
//! minus Z direction with constant speed, switching to force control in the
//! Z direction when the measured force surpassed a threshold of 1 N. The
//! impact control consisted of a proportional gain of less value until
//! reaching the reference force (5 N or 10 N). When the force reference was
//! reached, the robot started a controlled movement on the Y direction,
//! maintaining the pressure force over the workpiece surface." [`ContactTask`]
//! runs that task, one robot period at a time, on a [`Workcell`]: the core's
//! [`PhaseMachine`](forcectl::PhaseMachine) decides the phase, the core's [`OuterLaw`] (Pérez-Ubeda et al. 2020
//! Table 1) closes the force loop, and the command goes to the robot's own
//! motion loop as a pose, an increment or a twist, according to the loop's
//! [`Mode`](crate::robot::Mode) (Pérez-Ubeda et al. 2020 Fig. 1). A [`Path`] gives the planned poses; the task
//! moves along it with a trapezoidal speed profile (Pérez-Ubeda et al. 2020 §5.2: "an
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
//! is Nemec & Zlajpah 1994 eq. 1, `y = S x_f + (I − S) x_p`:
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
//! target from the plan along the normal: `z_d = z_p + u`, Pérez-Ubeda et al. 2020 Fig. 1a
//! and Table 2's `x_d` with `x_e` the surface measured from the plan. The
//! core's [`Guard`](forcectl::Guard) then bounds the change of every force-axis command per
//! period (`max_speed · T`, in the interface's units: m for a pose offset
//! and an increment, m/s for a twist — speedl's acceleration), reports
//! position axes that stray from the plan by more than `max_deviation`, and
//! stops on a force above `max_force`.
//!
//! # One period
//!
//! 1. Read the robot at `t_k`: TCP pose and twist (link encoders), the
//!    sensor's held sample turned into the task frame.
//! 2. Condition it (the core's [`Conditioner`](forcectl::Conditioner)) and route it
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
//!    et al. 2020 §5.3's "proportional gain of less value": `K_p` and `K_d`
//!    times the impact scale and the integral held
//!    ([`forcectl::ScaledLaw`]: an integrator fed the large errors of the
//!    impact would carry them into the tracking as an overshoot); the
//!    damping `K_v`, which dissipates the impact, and the feed-forward
//!    `K_ff`, which holds the static force, are kept.
//! 5. The command `y` (above), through the guard; a force stop is an
//!    emergency stop (Pérez-Ubeda et al. 2020 §6.1.1: "the security measures were activated,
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
//! ([`TaskHooks`](forcectl::TaskHooks): an increment or a twist along the normal while the law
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
    OuterLaw, OuterLawConfig, Phase, PhaseCommand, PhaseConfig, Rule, Selection, TaskController, TaskControllerConfig,
    TaskInput, TaskOutput,
};
use forcectl_model::pose_error;
use nalgebra::{Isometry3, Matrix6, Vector6};

use crate::env::geometry::Environment;
use crate::robot::{Command, Workcell, compose};
use crate::trace::Trace;
use interface::mode_code;

const CHECK: Check = Check::new("ContactTask");

mod frame;
mod interface;
mod path;
mod record;

pub use frame::TaskFrame;
pub use interface::{Interface, Speedl};
pub use path::{Line, Path, SpeedProfile};
pub use record::{Outcome, StopReason, TASK_COLUMNS, TaskEvent, TaskEventKind, TaskResult, TaskStep, phase_code};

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
    /// The outer law (Pérez-Ubeda et al. 2020 Table 1), at full gain; its limits bound `u`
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

/// The Pérez-Ubeda et al. 2020 contact task (see the [module docs](self)).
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

        self.record(cell, t, &out, &measured, &plan, true_f);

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

    /// One row of [`TASK_COLUMNS`] for the period starting at `t`, before
    /// the robot moves.
    fn record<E: Environment>(
        &mut self,
        cell: &Workcell<E, 6>,
        t: f64,
        out: &TaskOutput<f64, 6>,
        measured: &Vector6<f64>,
        plan: &Isometry3<f64>,
        true_f: f64,
    ) {
        let n = self.cfg.normal;
        let x = cell.arm().tcp_pose();
        let (kz, active) = if self.cfg.record_stiffness { self.stiffness(cell) } else { (f64::NAN, f64::NAN) };
        let rot = pose_error(plan, &x);
        let fd = if self.cfg.selection.is_force(n) { self.cfg.force_ref[n] } else { 0.0 };
        let ph = &out.phase;
        self.trace.push(&[
            t,
            phase_code(ph.phase),
            fd,
            out.force[n],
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
