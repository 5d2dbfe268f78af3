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
//! runs that task, one robot period at a time, on a [`Workcell`] with any
//! [`ArmPlant`] (the elastic arm by default, or another arm model such as a
//! physics engine's): the core's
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
//! frame; translations first, then rotations). The [`Selection`](forcectl::Selection) (FSEL)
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
//!    ([`Selection::forces`](forcectl::Selection::forces)); a faulted sample stops the task.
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
//! 6. `y` in the base frame, as the loop's [`Command`](crate::robot::Command); one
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

use forcectl::{ConfigError, Interval, Rule};
use forcectl::{ControllerInput, Fault, GuardFault, OuterLaw, Phase, TaskController, TaskInput, TaskOutput};
use forcectl_model::pose_error;
use nalgebra::{Isometry3, Vector6};

use crate::env::geometry::Environment;
use crate::plant::ArmPlant;
use crate::robot::Workcell;
use crate::trace::Trace;
use config::CHECK;
use interface::mode_code;
use program::Program;

mod config;
mod frame;
mod interface;
mod path;
mod program;
mod record;

pub use config::TaskConfig;
pub use frame::TaskFrame;
pub use interface::{Interface, Speedl};
pub use path::{Line, Path, SpeedProfile};
pub use record::{Outcome, StopReason, TASK_COLUMNS, TaskEvent, TaskEventKind, TaskResult, TaskStep, phase_code};

/// The Pérez-Ubeda et al. 2020 contact task (see the [module docs](self)).
#[derive(Debug)]
pub struct ContactTask<P> {
    cfg: TaskConfig,
    path: P,
    interface: Interface,
    period: f64,
    /// The core's task tick: conditioning, routing, phases, law, eq. 1, guard.
    tick: TaskController<f64, OuterLaw<f64, 6>, 6, 6>,
    /// The approach and depart commands, the path's progress.
    program: Program,
    last_guard: Option<GuardFault>,
    tick_count: u64,
    outcome: Outcome,
    trace: Trace,
    events: Vec<TaskEvent>,
}

/// What the task reads of the robot at the start of a period.
struct Reading {
    /// The TCP pose (link encoders), base frame.
    x: Isometry3<f64>,
    /// The measured wrench on the tool, base frame.
    measured: Vector6<f64>,
    /// The same in task axes: the conditioner's six channels.
    raw: Vector6<f64>,
    /// The true normal force (from the contact wrench), pressing positive.
    true_force: f64,
    /// The plan's pose at the path's progress.
    plan: Isometry3<f64>,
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
    pub fn new<E: Environment, A: ArmPlant<6>>(
        cfg: TaskConfig,
        path: P,
        interface: Interface,
        cell: &Workcell<E, 6, A>,
    ) -> Result<Self, ConfigError> {
        let loop_cfg = cell.inner().config();
        let period = loop_cfg.period_s();
        if interface.mode() != loop_cfg.mode {
            let m = mode_code(loop_cfg.mode);
            return Err(CHECK.error("interface", mode_code(interface.mode()), Rule::Within(Interval::closed(m, m))));
        }
        cfg.check(period)?;
        CHECK.non_negative("path.length", path.length())?;

        let x = cell.arm().tcp_pose();
        let dev = cfg.frame.to_task(&pose_error(&path.pose(0.0), &x));
        // A pose offset starts where the robot is; an increment or a twist at rest.
        let command = match interface {
            Interface::Pose => dev,
            _ => Vector6::zeros(),
        };
        let mut tick = TaskController::new(cfg.tick(), OuterLaw::new(cfg.law)?)?;
        tick.hold(&command);
        Ok(Self {
            tick,
            program: Program::new(&cfg, period),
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
        self.program.progress()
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

    /// Step 1 of a period: the robot's state at its start.
    fn read<E: Environment, A: ArmPlant<6>>(&self, cell: &Workcell<E, 6, A>) -> Reading {
        let frame = self.cfg.frame;
        let measured = cell.measured_wrench();
        Reading {
            x: cell.arm().tcp_pose(),
            measured,
            raw: frame.to_task(&measured),
            true_force: self.cfg.selection.forces(&frame.to_task(cell.wrench()))[self.cfg.normal],
            plan: self.path.pose(self.program.progress()),
        }
    }

    /// One robot period (see the [module docs](self#one-period)). After the
    /// task has ended it only holds the robot.
    pub fn step<E: Environment, A: ArmPlant<6>>(&mut self, cell: &mut Workcell<E, 6, A>) -> TaskStep {
        let (frame, n) = (self.cfg.frame, self.cfg.normal);
        let t = self.time();
        let r = self.read(cell);
        if self.outcome != Outcome::Running {
            let f = self.tick.controller().selection().forces(&r.raw)[n];
            let cmd = self.interface.stop(&r.x);
            cell.period(&cmd);
            self.tick_count += 1;
            return TaskStep { phase: self.tick.phase(), force: f, command: cmd, outcome: self.outcome };
        }

        let command = self.program.command(self.tick_count);
        let dev = frame.to_task(&pose_error(&r.plan, &r.x));
        let plan_twist = frame.to_task(&self.program.plan_twist(&self.path));
        // The path in the interface's units; the measured position such that
        // `position − path` is the deviation from the plan, and on the
        // normal the measured offset from the plan (where its target starts
        // when the law lets go).
        let path_term = self.interface.path_term(&dev, &plan_twist, self.period, self.cfg.servo_gain);
        let mut position = path_term + dev;
        position[n] = dev[n];
        let sample = ControllerInput {
            raw: r.raw,
            gravity: Vector6::zeros(),
            force_ref: self.cfg.force_ref,
            path: path_term,
            position,
            velocity: frame.to_task(&cell.arm().tcp_twist()),
        };
        let out = self.tick.step(&TaskInput { sample, sequence: None, command }, &mut self.interface.form());
        let (ph, f) = (out.phase, out.force[n]);
        if let Some(e) = ph.event {
            self.event(TaskEventKind::Phase(e));
        }
        match out.fault {
            Some(Fault::Sensor(fault)) => return self.stop(cell, &r.x, StopReason::Sensor(fault), f),
            Some(Fault::Guard(fault @ GuardFault::ForceLimit { .. })) => {
                return self.stop(cell, &r.x, StopReason::ForceLimit(fault), f);
            }
            Some(Fault::Guard(fault)) if self.last_guard != Some(fault) => self.event(TaskEventKind::Guard(fault)),
            _ => {}
        }
        self.last_guard = match out.fault {
            Some(Fault::Guard(fault)) => Some(fault),
            _ => None,
        };

        let cmd = self.interface.command(&frame.to_base(&out.command), &r.plan, &r.x, self.period);
        self.record(cell, t, &out, &r);
        cell.period(&cmd);
        self.tick_count += 1;
        let time = self.time();
        let events = &mut self.events;
        self.program.advance(&self.path, ph.path_may_advance, ph.phase == Phase::Tracking, |kind| {
            events.push(TaskEvent { time_s: time, kind });
        });
        if ph.phase == Phase::Done {
            self.outcome = Outcome::Completed;
        } else if self.time() >= self.cfg.timeout {
            self.outcome = Outcome::Timeout;
        }
        TaskStep { phase: ph.phase, force: f, command: cmd, outcome: self.outcome }
    }

    /// One row of [`TASK_COLUMNS`] for the period starting at `t`, before
    /// the robot moves.
    fn record<E: Environment, A: ArmPlant<6>>(
        &mut self,
        cell: &Workcell<E, 6, A>,
        t: f64,
        out: &TaskOutput<f64, 6>,
        r: &Reading,
    ) {
        let n = self.cfg.normal;
        let x = &r.x;
        let (kz, active) = if self.cfg.record_stiffness {
            record::normal_stiffness(cell, &self.cfg.frame, n)
        } else {
            (f64::NAN, f64::NAN)
        };
        let rot = pose_error(&r.plan, x);
        let fd = if self.cfg.selection.is_force(n) { self.cfg.force_ref[n] } else { 0.0 };
        let ph = &out.phase;
        self.trace.push(&[
            t,
            phase_code(ph.phase),
            fd,
            out.force[n],
            r.true_force,
            r.measured[0],
            r.measured[1],
            r.measured[2],
            x.translation.x,
            x.translation.y,
            x.translation.z,
            rot[3],
            rot[4],
            rot[5],
            self.program.progress(),
            out.command[n],
            out.law[n],
            ph.gain_scale,
            kz,
            active,
            if r.true_force > 0.0 { 1.0 } else { 0.0 },
        ]);
    }

    fn stop<E: Environment, A: ArmPlant<6>>(
        &mut self,
        cell: &mut Workcell<E, 6, A>,
        x: &Isometry3<f64>,
        reason: StopReason,
        force: f64,
    ) -> TaskStep {
        self.tick.abort();
        self.event(TaskEventKind::Stop(reason));
        self.outcome = Outcome::Stopped(reason);
        let cmd = self.interface.stop(x);
        cell.period(&cmd);
        self.tick_count += 1;
        TaskStep { phase: self.tick.phase(), force, command: cmd, outcome: self.outcome }
    }

    /// Runs periods until the task ends (completed, stopped or timed out)
    /// and returns the record.
    pub fn run<E: Environment, A: ArmPlant<6>>(mut self, cell: &mut Workcell<E, 6, A>) -> TaskResult {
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
