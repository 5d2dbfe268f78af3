//! The interpreter: a checked [`Task`] executed one main tick at a time
//! against a [`Robot`], with the core's blocks.
//!
//! # State, allocation, time
//!
//! [`Interpreter::new`] builds everything the run needs before the loop: the
//! steps, the per-step and per-FTRACK reports (sized to the program), the
//! event labels. [`Interpreter::tick`] then only computes: the FTRACK's
//! [`TaskController`](forcectl::TaskController) is a plain value built on
//! the stack when an FTRACK starts (its construction allocates nothing), the
//! calibration is a [`BiasCalibration`] value, and every log message is a
//! fixed-size value handed to the [`Logger`] (`forcectl run` gives it to a
//! bounded queue that never blocks). `tests/run_alloc.rs` counts the
//! allocations of the whole tick of a run of Fig. 8's program: none.
//!
//! # The controller of an FTRACK
//!
//! An FTRACK runs the core's task tick ([`forcectl::TaskController`]) in
//! the tool frame at the FTRACK's start; `program/track.rs` builds it and
//! keeps the FTRACK's path and report.

use forcectl::{BiasCalibration, BiasCalibrationConfig, CalibrationStatus, ConfigError, Fault, GuardFault, Phase};
use forcectl_log::{Axes, ControllerSample, Event, ForceSample, PoseSample, Quaternion, Vector3 as LogVec};
use forcectl_sim::robot::split::Snapshot;
use nalgebra::{Isometry3, SVector, Translation3, Vector3};

use super::ast::Axis;
use super::check::{Action, Step, Target, Task, Track};
use super::motion::{Motion, tool_transform};
use super::report::{Counters, RunError, RunErrorKind, Status, StepReport, TrackReport};
use super::robot::{CellSpec, Logger, Robot};
use super::track::{Tracking, axes6, task_coordinates, task_pose};
use super::tuning::RunConfig;

// The FTRACK state lives inline: boxing it would allocate when an FTRACK
// starts, inside the loop.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Copy, Debug)]
enum Mode<const M: usize> {
    /// Start the next step.
    Next,
    Moving(Motion),
    Calibrating {
        settle: u32,
        cal: BiasCalibration<f64, M>,
    },
    Tracking(Tracking<M>),
    Done,
}

/// Executes a [`Task`] (see the [module docs](self)).
#[derive(Debug)]
pub struct Interpreter<const M: usize> {
    steps: Vec<Step>,
    labels: Vec<&'static str>,
    cell: CellSpec<M>,
    cfg: RunConfig,
    period: f64,
    next: usize,
    current: Option<usize>,
    mode: Mode<M>,
    tool: Isometry3<f64>,
    pose_cmd: Isometry3<f64>,
    started: bool,
    bias: SVector<f64, M>,
    armed: bool,
    reports: Vec<StepReport>,
    tracks: Vec<TrackReport>,
    counters: Counters,
    /// Per axis: the stiffness estimate, its covariance, the gain, λ
    /// (for the controller log between FTRACKs: the last values).
    last_controller: ControllerSample,
}

fn axes_of<const M: usize>(v: &SVector<f64, M>) -> Axes {
    v.iter().copied().take(forcectl_log::MAX_AXES).collect()
}

fn log_vec(v: &Vector3<f64>) -> LogVec {
    LogVec { x: v.x, y: v.y, z: v.z }
}

impl<const M: usize> Interpreter<M> {
    /// Prepares `task` for the cell `cell` with the tuning `cfg` at the main
    /// period `period_ns`.
    pub fn new(task: &Task, cell: CellSpec<M>, cfg: RunConfig, period_ns: u64) -> Result<Self, ConfigError> {
        cfg.check(period_ns)?;
        let steps = task.steps.clone();
        // Leaked once per run so that the loop's events carry no allocation.
        let labels =
            steps.iter().map(|s| &*Box::leak(format!("line {}: {}", s.line, s.keyword).into_boxed_str())).collect();
        let reports = steps
            .iter()
            .map(|s| StepReport { line: s.line, keyword: s.keyword, start_s: f64::NAN, end_s: f64::NAN })
            .collect();
        let tracks = task.tracks().map(|(s, _)| TrackReport::new(s.line)).collect();
        let tool = cell.default_tool;
        Ok(Self {
            steps,
            labels,
            cell,
            cfg,
            period: period_ns as f64 * 1e-9,
            next: 0,
            current: None,
            mode: Mode::Next,
            tool,
            pose_cmd: Isometry3::identity(),
            started: false,
            bias: SVector::zeros(),
            armed: false,
            reports,
            tracks,
            counters: Counters::default(),
            last_controller: ControllerSample::default(),
        })
    }

    /// The flange pose to command for the tick just run.
    pub fn flange_command(&self) -> Isometry3<f64> {
        self.pose_cmd * self.tool.inverse()
    }

    /// The commanded pose of the active TCP.
    pub fn tool_command(&self) -> &Isometry3<f64> {
        &self.pose_cmd
    }

    /// The active tool.
    pub fn tool(&self) -> &Isometry3<f64> {
        &self.tool
    }

    /// The sensor bias of the last CALIBRATE FS.
    pub fn bias(&self) -> &SVector<f64, M> {
        &self.bias
    }

    /// When each step ran.
    pub fn steps(&self) -> &[StepReport] {
        &self.reports
    }

    /// How each FTRACK went.
    pub fn tracks(&self) -> &[TrackReport] {
        &self.tracks
    }

    /// Counters over the run.
    pub fn counters(&self) -> &Counters {
        &self.counters
    }

    /// The step in progress: its index in the task, if any.
    pub fn current_step(&self) -> Option<usize> {
        self.current
    }

    /// The FTRACK phase in progress, if an FTRACK is running.
    pub fn phase(&self) -> Option<Phase> {
        match &self.mode {
            Mode::Tracking(t) => Some(t.phase()),
            _ => None,
        }
    }

    /// The error of the step in progress.
    fn error(&self, t: f64, kind: RunErrorKind) -> RunError {
        let s = self.current.and_then(|i| self.steps.get(i));
        RunError {
            line: s.map_or(0, |s| s.line),
            column: s.map_or(0, |s| s.column),
            keyword: s.map_or("", |s| s.keyword),
            time_s: t,
            kind,
        }
    }

    /// A run-time error from outside the interpreter (the robot's), with the
    /// statement in progress.
    pub fn fail(&self, time_ns: u64, kind: RunErrorKind) -> RunError {
        self.error(time_ns as f64 * 1e-9, kind)
    }

    /// One main tick: the inputs `s` of the robot `robot` (for its digital
    /// inputs and contact truth); then command
    /// [`flange_command`](Self::flange_command).
    pub fn tick<R: Robot<M> + ?Sized>(
        &mut self,
        s: &Snapshot<M>,
        robot: &R,
        log: &mut dyn Logger,
    ) -> Result<Status, RunError> {
        let t = s.time_ns as f64 * 1e-9;
        if !self.started {
            self.pose_cmd = s.flange * self.tool;
            self.started = true;
        }
        self.counters.ticks += 1;
        // Steps without duration, then the one that takes this tick.
        while matches!(self.mode, Mode::Next) {
            self.start_step(s, log)?;
        }
        let measured = s.flange * self.tool;
        let mut force_msg = ForceSample { measured: axes_of(&s.channels), ..Default::default() };
        let mut setpoint = self.pose_cmd.translation.vector;
        match &mut self.mode {
            Mode::Next | Mode::Done => {}
            Mode::Moving(motion) => {
                let (pose, last) = motion.step();
                self.pose_cmd = pose;
                setpoint = pose.translation.vector;
                if last {
                    self.finish_step(t);
                }
            }
            Mode::Calibrating { .. } => self.calibrate_tick(s, robot, log)?,
            Mode::Tracking(_) => {
                let (msg, sp) = self.track_tick(s, &measured, robot, log)?;
                force_msg = msg;
                setpoint = sp;
            }
        }
        log.log(s.time_ns, force_msg.into());
        let (q, p) = (measured.rotation.quaternion(), measured.translation.vector);
        log.log(
            s.time_ns,
            PoseSample {
                position: log_vec(&p),
                orientation: Quaternion { x: q.i, y: q.j, z: q.k, w: q.w },
                setpoint: log_vec(&setpoint),
                commanded: log_vec(&self.pose_cmd.translation.vector),
            }
            .into(),
        );
        log.log(s.time_ns, self.last_controller.clone().into());
        Ok(if matches!(self.mode, Mode::Done) { Status::Done } else { Status::Running })
    }

    fn finish_step(&mut self, t: f64) {
        if let Some(r) = self.current.and_then(|i| self.reports.get_mut(i)) {
            r.end_s = t;
        }
        self.mode = Mode::Next;
    }

    /// Starts step `self.next` (or ends the program).
    fn start_step(&mut self, s: &Snapshot<M>, log: &mut dyn Logger) -> Result<(), RunError> {
        let t = s.time_ns as f64 * 1e-9;
        let Some(step) = self.steps.get(self.next).copied() else {
            self.current = None;
            self.mode = Mode::Done;
            log.log(s.time_ns, Event::message("program done").into());
            return Ok(());
        };
        let index = self.next;
        self.next += 1;
        self.current = Some(index);
        if let Some(r) = self.reports.get_mut(index) {
            r.start_s = t;
        }
        if let Some(label) = self.labels.get(index) {
            log.log(s.time_ns, Event::message(*label).into());
        }
        match step.action {
            Action::SetTool { pose, .. } => {
                let flange = self.pose_cmd * self.tool.inverse();
                self.tool = tool_transform(&pose);
                self.pose_cmd = flange * self.tool;
                self.finish_step(t);
            }
            Action::Move { target, speed } => {
                let to = self.move_target(target);
                self.mode = Mode::Moving(Motion::new(self.pose_cmd, to, speed, self.period));
            }
            Action::Calibrate => {
                let cal = BiasCalibration::new(BiasCalibrationConfig {
                    samples: self.cfg.calibration_samples,
                    max_spread: self.cell.calibration_spread,
                })
                .map_err(|e| self.error(t, RunErrorKind::Config(e)))?;
                self.mode = Mode::Calibrating { settle: self.cfg.calibration_settle, cal };
            }
            Action::Track(track) => self.start_track(&track, step.line, s)?,
        }
        Ok(())
    }

    /// Where a move to `target` ends: a taught location offset in its own
    /// frame, an offset from the commanded pose, or the home pose with the
    /// active tool.
    fn move_target(&self, target: Target) -> Isometry3<f64> {
        match target {
            Target::Location { location, offset } => {
                let loc = self.cell.locations.iter().find(|(n, _)| *n == location).map(|(_, p)| *p);
                // The checker refused unknown locations.
                let loc = loc.unwrap_or(self.pose_cmd);
                loc * Translation3::new(offset[0], offset[1], offset[2])
            }
            Target::Relative { offset } => self.pose_cmd * Translation3::new(offset[0], offset[1], offset[2]),
            Target::Home => self.cell.home * self.tool,
        }
    }

    /// Starts the FTRACK `track` of line `line`: refuses an approach faster
    /// than its MAXSP and builds its task tick from the commanded pose.
    fn start_track(&mut self, track: &Track, line: usize, s: &Snapshot<M>) -> Result<(), RunError> {
        let t = s.time_ns as f64 * 1e-9;
        let report = self.tracks.iter().position(|r| r.line == line && r.start_s.is_nan()).unwrap_or(0);
        if self.cfg.approach_speed > track.limits.translational {
            let (speed, limit) = (self.cfg.approach_speed, track.limits.translational);
            return Err(self.error(t, RunErrorKind::ApproachTooFast { speed, limit }));
        }
        let calibration = (self.bias, self.armed);
        let tracking =
            Tracking::start(track, report, s.time_ns, self.pose_cmd, &self.cell, &self.cfg, self.period, calibration)
                .map_err(|e| self.error(t, RunErrorKind::Config(e)))?;
        if let Some(r) = self.tracks.get_mut(report) {
            r.start_s = t;
        }
        self.mode = Mode::Tracking(tracking);
        Ok(())
    }

    /// One tick of CALIBRATE FS: the arm settles, then the calibration
    /// collects; done, it sets the bias and arms adaptation.
    fn calibrate_tick<R: Robot<M> + ?Sized>(
        &mut self,
        s: &Snapshot<M>,
        robot: &R,
        log: &mut dyn Logger,
    ) -> Result<(), RunError> {
        let t = s.time_ns as f64 * 1e-9;
        if robot.touching() {
            return Err(self.error(t, RunErrorKind::CalibrateInContact));
        }
        let Mode::Calibrating { settle, cal } = &mut self.mode else { return Ok(()) };
        if *settle > 0 {
            *settle -= 1;
            return Ok(());
        }
        match cal.step(&s.channels, None, &SVector::zeros(), false) {
            CalibrationStatus::Collecting { .. } => {}
            CalibrationStatus::Done(c) => {
                self.bias = c.bias;
                self.armed = true;
                log.log(s.time_ns, Event::message("sensor calibrated, adaptation armed").into());
                self.finish_step(t);
            }
            CalibrationStatus::Refused(r) => return Err(self.error(t, RunErrorKind::CalibrationRefused(r))),
        }
        Ok(())
    }

    /// One tick of an FTRACK; returns the force message and the path
    /// set-point (base frame) of the tick.
    fn track_tick<R: Robot<M> + ?Sized>(
        &mut self,
        s: &Snapshot<M>,
        measured: &Isometry3<f64>,
        robot: &R,
        log: &mut dyn Logger,
    ) -> Result<(ForceSample, Vector3<f64>), RunError> {
        let t = s.time_ns as f64 * 1e-9;
        let period = self.period;
        let Mode::Tracking(tr) = &mut self.mode else { unreachable!("track_tick runs in an FTRACK") };
        let x = task_coordinates(&tr.frame, measured);
        let elapsed = (s.time_ns - tr.started_ns) as f64 * 1e-9;
        let done = tr.until(elapsed, period, |k| robot.input(k));
        let tick = tr.step(&s.channels, x, period);
        let (out, tr) = (tick.out, *tr);
        if let Some(e) = out.phase.event {
            log.log(s.time_ns, Event::phase(e.to.name()).into());
        }
        if let Some(r) = self.tracks.get_mut(tr.report) {
            tr.record(r, &tick, t, period);
        }
        match out.fault {
            Some(Fault::Guard(GuardFault::ForceLimit { axis })) => {
                let axis = Axis::at(axis);
                let limit = if axis.is_translational() { self.cell.max_force } else { self.cell.max_torque };
                let value = out.force[axis.index()];
                return Err(self.error(t, RunErrorKind::ForceLimit { axis, value, limit }));
            }
            Some(Fault::Guard(GuardFault::Deviation { .. })) => self.counters.deviations += 1,
            Some(Fault::Sensor(_)) => self.counters.sensor_faults += 1,
            _ => {}
        }
        if tr.travelled > self.cfg.approach_limit && matches!(tr.phase(), Phase::Approach | Phase::Lost) {
            return Err(self.error(t, RunErrorKind::NoContact { travelled: tr.travelled }));
        }
        if elapsed > self.cfg.time_limit {
            let (limit, until) = (self.cfg.time_limit, tr.track.until);
            return Err(self.error(t, RunErrorKind::TimeLimit { limit, until }));
        }
        self.pose_cmd = task_pose(&tr.frame, &out.command);
        let setpoint = task_pose(&tr.frame, &tr.path).translation.vector;
        self.last_controller = tr.controller_sample(&tick);
        let msg = ForceSample {
            measured: axes_of(&s.channels),
            reference: axes6(&tick.force_ref),
            conditioned: axes6(&out.force),
            sensor_fault: matches!(out.fault, Some(Fault::Sensor(_))),
        };
        if done && !tr.ended {
            if let Mode::Tracking(live) = &mut self.mode {
                live.ended = true;
            }
            if let Some(r) = self.tracks.get_mut(tr.report) {
                r.end_s = t;
            }
            log.log(s.time_ns, Event::phase("until").into());
            // The FTRACK ends; force control holds the contact until the next
            // motion takes over from the commanded pose.
            self.finish_step(t);
        }
        Ok((msg, setpoint))
    }
}
