//! `--identify` of `forcectl run` and `forcectl drive`: the identification
//! experiment on a running RRL task. Once an FTRACK's normal is in its
//! tracking phase (in contact, the reference reached) and has stayed there
//! for the settle time, a pseudo-random binary sequence
//! ([`Prbs`], one bit per main tick) of `±amplitude` m is added to the
//! command along the normal for the requested time; every signal goes to
//! the MCAP log as usual, so that `forcectl identify LOG.mcap` fits the plant
//! from that log.
//!
//! The excitation sits outside the interpreter, in two wrappers around what
//! the loop already calls:
//!
//! - [`ExcitedRobot`] moves each commanded flange pose by the tick's value
//!   along the normal (a translation of the tool in the base frame, so the
//!   tool's task coordinate along the normal moves by exactly the value);
//! - [`ExcitedLogger`] follows the FTRACK's phase events, adds the value to
//!   `/controller u[normal]` (the log holds the **applied** command, law
//!   plus excitation, as `forcectl identify --simulate` logs it), and marks
//!   the window with the `excitation` and `excitation end` phase events that
//!   `forcectl identify` reads.
//!
//! The normal's direction in the base frame is the tool's measured
//! orientation at the start of the excitation (the FTRACK's task frame up to
//! the arm's deflection, mrad at most: a gain error below 1e-6) times the
//! normal's axis. The excitation ends early when the tracking phase does
//! (contact lost, the FTRACK's UNTIL).

use std::cell::Cell;

use forcectl_cli::program::{Logger, Robot, Task};
use forcectl_log::series::{EXCITATION_END_PHASE, EXCITATION_PHASE};
use forcectl_log::{Event, EventKind, LogMessage};
use forcectl_model::IkError;
use forcectl_sim::robot::split::Snapshot;
use forcectl_sim::scenario::excite::Prbs;
use nalgebra::{Isometry3, SVector, Translation3, UnitQuaternion, Vector3};

use crate::error::CliError;

/// The options of the experiment, shared by `run` and `drive`.
#[derive(Clone, Copy, Debug, PartialEq, clap::Args)]
pub(crate) struct ExcitationArgs {
    /// The identification experiment: once the first FTRACK tracks, add a PRBS to its normal
    /// command and log it (needs --mcap); then `forcectl identify LOG.mcap`.
    #[arg(long, requires = "mcap")]
    pub(crate) identify: bool,
    /// Amplitude of the --identify PRBS, mm [default: 20 % of the FTRACK's force at the cell's
    /// nominal stiffness]; refused if it would lift off, pass the guard's force limit or step
    /// faster than MAXSP.
    #[arg(long, value_name = "MM", requires = "identify", value_parser = positive)]
    pub(crate) identify_amplitude: Option<f64>,
    /// Length of the --identify PRBS, s (the FTRACK must last that long after settling).
    #[arg(long, value_name = "S", default_value_t = 10.0, value_parser = positive)]
    pub(crate) identify_for: f64,
    /// Time in tracking before the --identify PRBS starts, s.
    #[arg(long, value_name = "S", default_value_t = 1.0, value_parser = positive)]
    pub(crate) identify_settle: f64,
}

fn positive(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok(v),
        _ => Err(format!("'{s}': expected a number > 0")),
    }
}

impl ExcitationArgs {
    /// The request, in m and s.
    pub(crate) fn request(&self) -> ExcitationRequest {
        ExcitationRequest {
            amplitude: self.identify_amplitude.map(|mm| mm * 1e-3),
            seconds: self.identify_for,
            settle: self.identify_settle,
        }
    }

    /// The checked experiment when `--identify` is given (see
    /// [`ExcitationPlan::new`]).
    pub(crate) fn excitation(
        &self,
        task: &Task,
        limits: &ExcitationLimits,
        period_ns: u64,
    ) -> Result<Option<Excitation>, CliError> {
        if !self.identify {
            return Ok(None);
        }
        Excitation::new(ExcitationPlan::new(&self.request(), task, limits, period_ns)?).map(Some)
    }
}

/// What the user asks of the experiment.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct ExcitationRequest {
    /// Amplitude, m; `None`: 20 % of the FTRACK's force at the cell's nominal
    /// stiffness.
    pub(crate) amplitude: Option<f64>,
    /// Length, s.
    pub(crate) seconds: f64,
    /// Time in tracking before it starts, s.
    pub(crate) settle: f64,
}

/// The limits the excitation must stay within.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct ExcitationLimits {
    /// The cell's nominal stiffness along the normal, N/m.
    pub(crate) stiffness: f64,
    /// The guard's force limit, N.
    pub(crate) max_force: f64,
    /// The largest step of the command per tick, m (the guard's speed limit
    /// times the period, or the link's step limit).
    pub(crate) max_step: f64,
    /// The guard's largest deviation of the command from the path, m.
    pub(crate) max_deviation: f64,
}

/// The guard's deviation limit on a translational axis, m (the
/// interpreter's FTRACK guard, program/track.rs).
pub(crate) const MAX_DEVIATION: f64 = 0.005;

/// The checked experiment.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct ExcitationPlan {
    /// Amplitude, m.
    pub(crate) amplitude: f64,
    /// Bits (ticks) of PRBS.
    pub(crate) bits: u64,
    /// PRBS order: the shortest whose period covers `bits`.
    pub(crate) order: u32,
    /// Ticks in tracking before the start.
    pub(crate) settle_ticks: u64,
    /// The normal's task axis (0 to 2).
    pub(crate) axis: usize,
}

impl ExcitationPlan {
    /// Checks `req` against the task's first FTRACK and `limits` at the main
    /// period `period_ns`.
    pub(crate) fn new(
        req: &ExcitationRequest,
        task: &Task,
        limits: &ExcitationLimits,
        period_ns: u64,
    ) -> Result<Self, CliError> {
        let usage = |m: String| Err(CliError::Usage(format!("--identify: {m}")));
        let Some((_, track)) = task.tracks().next() else {
            return usage("the program has no FTRACK to excite; excite a program that presses (an FTRACK)".into());
        };
        let force = track.normal_force().abs();
        let t = period_ns as f64 * 1e-9;
        let amplitude = req.amplitude.unwrap_or(0.2 * force / limits.stiffness);
        if !(amplitude.is_finite() && amplitude > 0.0) {
            return usage(format!("amplitude {amplitude} m: must be > 0"));
        }
        let swing = amplitude * limits.stiffness;
        if swing >= force {
            return usage(format!(
                "amplitude {:.4} mm swings the force by ±{swing:.2} N at the cell's {:.4e} N/m, not less than the \
                 FTRACK's {force} N: the tool would lift off; give a smaller --identify-amplitude",
                amplitude * 1e3,
                limits.stiffness
            ));
        }
        if force + swing > limits.max_force {
            return usage(format!(
                "amplitude {:.4} mm takes the force to {:.2} N, above the guard's {} N",
                amplitude * 1e3,
                force + swing,
                limits.max_force
            ));
        }
        if 2.0 * amplitude > limits.max_step {
            return usage(format!(
                "amplitude {:.4} mm steps the command by {:.4} mm per tick, more than the {:.4} mm the speed limit \
                 allows in {} ms; give a smaller --identify-amplitude or a larger MAXSP",
                amplitude * 1e3,
                2e3 * amplitude,
                limits.max_step * 1e3,
                t * 1e3
            ));
        }
        if amplitude > limits.max_deviation {
            return usage(format!(
                "amplitude {:.4} mm is above the guard's deviation limit {} mm",
                amplitude * 1e3,
                limits.max_deviation * 1e3
            ));
        }
        if !(req.seconds.is_finite() && req.seconds > 0.0 && req.settle.is_finite() && req.settle >= 0.0) {
            return usage(format!(
                "{} s after {} s of settling: give a length > 0 and a settle >= 0",
                req.seconds, req.settle
            ));
        }
        let bits = (req.seconds / t).round().max(1.0) as u64;
        let order = Prbs::covering(bits);
        let settle_ticks = (req.settle / t).round() as u64;
        Ok(Self { amplitude, bits, order, settle_ticks, axis: track.normal.index() })
    }

    /// One line for the run's summary.
    pub(crate) fn describe(&self, period_ns: u64) -> String {
        let t = period_ns as f64 * 1e-9;
        format!(
            "PRBS of ±{:.4} mm on the normal command (task axis {}), order {}, {:.2} s after {:.2} s in tracking",
            self.amplitude * 1e3,
            self.axis,
            self.order,
            self.bits as f64 * t,
            self.settle_ticks as f64 * t
        )
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum State {
    /// Not in tracking yet.
    Waiting,
    /// In tracking for this many ticks.
    Settling(u64),
    /// Exciting: bits sent.
    Active(u64),
    /// Over.
    Done,
}

/// The experiment's state, shared by the two wrappers.
#[derive(Debug)]
pub(crate) struct Excitation {
    plan: ExcitationPlan,
    prbs: Cell<Prbs>,
    state: Cell<State>,
    /// Tracking according to the phase events.
    tracking: Cell<bool>,
    /// The tick's value, m.
    value: Cell<f64>,
    /// The normal in the base frame.
    direction: Cell<Vector3<f64>>,
    /// The tool's last measured orientation.
    orientation: Cell<UnitQuaternion<f64>>,
    /// A phase event to log at the tick's time.
    pending: Cell<Option<&'static str>>,
    /// Start and end, ns.
    window: Cell<(Option<u64>, Option<u64>)>,
}

impl Excitation {
    pub(crate) fn new(plan: ExcitationPlan) -> Result<Self, CliError> {
        let prbs = Prbs::new(plan.order).map_err(|e| CliError::Usage(format!("--identify: {e}")))?;
        Ok(Self {
            plan,
            prbs: Cell::new(prbs),
            state: Cell::new(State::Waiting),
            tracking: Cell::new(false),
            value: Cell::new(0.0),
            direction: Cell::new(Vector3::zeros()),
            orientation: Cell::new(UnitQuaternion::identity()),
            pending: Cell::new(None),
            window: Cell::new((None, None)),
        })
    }

    /// What the run did, for its summary.
    pub(crate) fn report(&self, period_ns: u64) -> String {
        let s = |t: u64| format!("{:.2} s", t as f64 * 1e-9);
        match self.window.get() {
            (None, _) => format!(
                "  identify: {}: not started (the FTRACK did not track for the settle time)",
                self.plan.describe(period_ns)
            ),
            (Some(a), None) => {
                format!("  identify: {}: from {} to the end of the log", self.plan.describe(period_ns), s(a))
            }
            (Some(a), Some(b)) => {
                let short = if b - a < self.plan.bits * period_ns { " (cut short: tracking ended)" } else { "" };
                format!("  identify: {}: from {} to {}{short}", self.plan.describe(period_ns), s(a), s(b))
            }
        }
    }

    /// The value of the tick at `time_ns` (called at its start).
    fn tick(&self, time_ns: u64) {
        let tracking = self.tracking.get();
        let next = match self.state.get() {
            State::Waiting if tracking => State::Settling(0),
            State::Settling(_) | State::Active(_) if !tracking => State::Done,
            State::Settling(n) if n >= self.plan.settle_ticks => State::Active(0),
            State::Settling(n) => State::Settling(n + 1),
            State::Active(n) if n >= self.plan.bits => State::Done,
            s => s,
        };
        let value = match next {
            State::Active(n) => {
                if n == 0 {
                    let axis = Vector3::ith(self.plan.axis, 1.0);
                    self.direction.set(self.orientation.get() * axis);
                    self.pending.set(Some(EXCITATION_PHASE));
                    self.window.set((Some(time_ns), None));
                }
                let mut prbs = self.prbs.get();
                let v = self.plan.amplitude * prbs.next_value();
                self.prbs.set(prbs);
                self.state.set(State::Active(n + 1));
                v
            }
            State::Done => {
                if matches!(self.state.get(), State::Active(_)) {
                    self.pending.set(Some(EXCITATION_END_PHASE));
                    let (a, _) = self.window.get();
                    self.window.set((a, Some(time_ns)));
                }
                self.state.set(State::Done);
                0.0
            }
            s => {
                self.state.set(s);
                0.0
            }
        };
        self.value.set(value);
    }
}

/// A robot whose commands carry the excitation (see the [module docs](self)).
pub(crate) struct ExcitedRobot<'a, R> {
    pub(crate) robot: R,
    ex: Option<&'a Excitation>,
}

impl<'a, R> ExcitedRobot<'a, R> {
    /// `robot`, excited by `ex` if given.
    pub(crate) fn new(robot: R, ex: Option<&'a Excitation>) -> Self {
        Self { robot, ex }
    }
}

impl<R: Robot<M>, const M: usize> Robot<M> for ExcitedRobot<'_, R> {
    fn period_ns(&self) -> u64 {
        self.robot.period_ns()
    }

    fn snapshot(&mut self) -> Snapshot<M> {
        let s = self.robot.snapshot();
        if let Some(ex) = self.ex {
            ex.tick(s.time_ns);
        }
        s
    }

    fn command(&mut self, flange: &Isometry3<f64>) -> Result<(), IkError> {
        match self.ex {
            Some(ex) if ex.value.get() != 0.0 => {
                let shift = Translation3::from(ex.direction.get() * ex.value.get());
                self.robot.command(&(shift * flange))
            }
            _ => self.robot.command(flange),
        }
    }

    fn input(&self, n: u8) -> bool {
        self.robot.input(n)
    }

    fn touching(&self) -> bool {
        self.robot.touching()
    }

    fn joint_setpoint(&self) -> SVector<f64, 6> {
        self.robot.joint_setpoint()
    }
}

/// A logger that records the excitation (see the [module docs](self)).
pub(crate) struct ExcitedLogger<'a> {
    inner: &'a mut dyn Logger,
    ex: Option<&'a Excitation>,
}

impl<'a> ExcitedLogger<'a> {
    /// Logs onto `inner`, with `ex`'s excitation if given.
    pub(crate) fn new(inner: &'a mut dyn Logger, ex: Option<&'a Excitation>) -> Self {
        Self { inner, ex }
    }
}

impl Logger for ExcitedLogger<'_> {
    fn log(&mut self, time_ns: u64, mut msg: LogMessage) {
        if let Some(ex) = self.ex {
            if let Some(phase) = ex.pending.take() {
                self.inner.log(time_ns, Event::phase(phase).into());
            }
            match &mut msg {
                LogMessage::Event(e) if e.kind == EventKind::Phase => match &*e.text {
                    "tracking" => ex.tracking.set(true),
                    "lost" | "depart" | "until" | "done" | "approach" | "impact" => ex.tracking.set(false),
                    _ => {}
                },
                LogMessage::Pose(p) => {
                    let q = &p.orientation;
                    let q = nalgebra::Quaternion::new(q.w, q.x, q.y, q.z);
                    ex.orientation.set(UnitQuaternion::from_quaternion(q));
                }
                LogMessage::Controller(c) => {
                    if let Some(u) = c.u.get_mut(ex.plan.axis) {
                        *u += ex.value.get();
                    }
                }
                _ => {}
            }
        }
        self.inner.log(time_ns, msg);
    }
}
