//! The fixed-rate loop around the interpreter: read the robot, tick the
//! interpreter, command the robot, log, keep the period.
//!
//! # Keeping the period ([`Pacer`])
//!
//! With pacing on, tick `k` is due at `start + k T` on a monotonic clock:
//! deadlines are computed from the start, never from the previous wake-up,
//! so lateness never accumulates into drift. After a tick's work the loop
//! sleeps until the next deadline; if that deadline has already passed the
//! tick *overran*: it is counted, its lateness (how far past the deadline
//! the work ended) kept if it is the worst, and the next tick starts at
//! once. Without pacing the loop runs as fast as it can. The clock is a
//! trait ([`Clock`]) so that the pacing is tested on a simulated clock,
//! never against the wall clock.

use std::time::{Duration, Instant};

use forcectl_log::{Axes, JointSample, LogMessage};

use super::interp::Interpreter;
use super::report::{RunError, RunErrorKind, Status};
use super::robot::{Logger, Robot};

/// A monotonic clock the loop can sleep on.
pub trait Clock {
    /// Time since an arbitrary fixed origin.
    fn now(&self) -> Duration;
    /// Sleeps until `now() >= t` (returns at once if it already is).
    fn sleep_until(&mut self, t: Duration);
}

/// The operating system's monotonic clock ([`Instant`]).
#[derive(Clone, Copy, Debug)]
pub struct SystemClock {
    origin: Instant,
}

impl Default for SystemClock {
    fn default() -> Self {
        Self { origin: Instant::now() }
    }
}

impl Clock for SystemClock {
    fn now(&self) -> Duration {
        self.origin.elapsed()
    }

    fn sleep_until(&mut self, t: Duration) {
        let now = self.now();
        if t > now {
            std::thread::sleep(t - now);
        }
    }
}

/// Overruns of a paced loop.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Overruns {
    /// Ticks whose work ended after the next tick's deadline.
    pub count: u64,
    /// The largest lateness: how far past that deadline.
    pub worst: Duration,
    /// Ticks paced.
    pub ticks: u64,
}

/// Keeps a loop at its period against a [`Clock`] (see the [module
/// docs](self)).
#[derive(Debug)]
pub struct Pacer<C> {
    clock: C,
    period: Duration,
    start: Duration,
    k: u64,
    overruns: Overruns,
}

impl<C: Clock> Pacer<C> {
    /// Starts pacing now: tick 0 is due now, tick `k` at `k · period` later.
    pub fn new(clock: C, period: Duration) -> Self {
        let start = clock.now();
        Self { clock, period, start, k: 0, overruns: Overruns::default() }
    }

    /// The deadline of tick `k`, on the clock.
    pub fn deadline(&self, k: u64) -> Duration {
        // `period · k` in whole nanoseconds: exact, no accumulated rounding.
        let ns = self.period.as_nanos().saturating_mul(u128::from(k));
        self.start + Duration::from_nanos(u64::try_from(ns).unwrap_or(u64::MAX))
    }

    /// Call at the end of each tick's work: waits for the next tick's
    /// deadline, or counts an overrun if it has passed.
    pub fn wait(&mut self) {
        self.k += 1;
        self.overruns.ticks += 1;
        let due = self.deadline(self.k);
        let now = self.clock.now();
        if now > due {
            self.overruns.count += 1;
            self.overruns.worst = self.overruns.worst.max(now - due);
        } else {
            self.clock.sleep_until(due);
        }
    }

    /// The overruns so far.
    pub fn overruns(&self) -> Overruns {
        self.overruns
    }

    /// The clock.
    pub fn clock(&self) -> &C {
        &self.clock
    }

    /// The clock, mutably.
    pub fn clock_mut(&mut self) -> &mut C {
        &mut self.clock
    }
}

/// How a run ended.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Outcome {
    /// Main ticks run.
    pub ticks: u64,
    /// Simulated time at the end, s.
    pub time_s: f64,
    /// The pacing's overruns (zero without pacing).
    pub overruns: Overruns,
    /// Whether the program ran to its end (else `max_ticks` stopped it).
    pub finished: bool,
}

/// One pass of the loop body: snapshot, tick, joint log, command. Returns
/// the interpreter's status.
pub fn step<R: Robot<M> + ?Sized, const M: usize>(
    interp: &mut Interpreter<M>,
    robot: &mut R,
    log: &mut dyn Logger,
) -> Result<Status, RunError> {
    let s = robot.snapshot();
    let status = interp.tick(&s, robot, log)?;
    let q_d = robot.joint_setpoint();
    log.log(
        s.time_ns,
        LogMessage::Joints(JointSample {
            q: Axes::new(),
            q_d: Axes::from([q_d[0], q_d[1], q_d[2], q_d[3], q_d[4], q_d[5]]),
            theta: Axes::from([s.joints[0], s.joints[1], s.joints[2], s.joints[3], s.joints[4], s.joints[5]]),
            dq: Axes::new(),
            dtheta: Axes::new(),
        }),
    );
    robot.command(&interp.flange_command()).map_err(|e| interp.fail(s.time_ns, RunErrorKind::OutOfReach(e)))?;
    Ok(status)
}

/// Runs the program to its end (or the first error), at most `max_ticks`
/// main ticks, pacing each tick with `pacer` if given.
pub fn run<R: Robot<M> + ?Sized, C: Clock, const M: usize>(
    interp: &mut Interpreter<M>,
    robot: &mut R,
    log: &mut dyn Logger,
    mut pacer: Option<&mut Pacer<C>>,
    max_ticks: u64,
) -> Result<Outcome, RunError> {
    let period = robot.period_ns();
    let mut ticks = 0;
    let finished = loop {
        let status = step(interp, robot, log)?;
        ticks += 1;
        if let Some(p) = pacer.as_deref_mut() {
            p.wait();
        }
        if status == Status::Done {
            break true;
        }
        if ticks >= max_ticks {
            break false;
        }
    };
    let overruns = pacer.map(|p| p.overruns()).unwrap_or_default();
    Ok(Outcome { ticks, time_s: (ticks * period) as f64 * 1e-9, overruns, finished })
}

/// A [`Logger`] onto a [`LogSink`](forcectl_log::LogSink): every message
/// goes to the sink's bounded queue with `try_log`, which never blocks and
/// does not allocate; a message the full queue refuses is dropped and
/// counted by the sink.
#[derive(Debug)]
pub struct SinkLogger<'a> {
    sink: &'a forcectl_log::LogSink,
}

impl<'a> SinkLogger<'a> {
    /// Logs onto `sink`.
    pub fn new(sink: &'a forcectl_log::LogSink) -> Self {
        Self { sink }
    }
}

impl Logger for SinkLogger<'_> {
    fn log(&mut self, time_ns: u64, msg: LogMessage) {
        // A refused message is counted by the sink; the loop goes on.
        let _ = self.sink.try_log(time_ns, msg);
    }
}

/// A robot with extra digital inputs raised at fixed times (`forcectl run
/// --signal N=SECONDS`): input `n` is high from its time on (simulated time
/// of the main ticks), or when the robot's own input is.
#[derive(Debug)]
pub struct WithSignals<R> {
    /// The robot.
    pub robot: R,
    signals: Vec<(u8, u64)>,
    now_ns: u64,
}

impl<R> WithSignals<R> {
    /// `robot` with input `n` raised at `t_ns` for every `(n, t_ns)`.
    pub fn new(robot: R, signals: Vec<(u8, u64)>) -> Self {
        Self { robot, signals, now_ns: 0 }
    }
}

impl<R: Robot<M>, const M: usize> Robot<M> for WithSignals<R> {
    fn period_ns(&self) -> u64 {
        self.robot.period_ns()
    }

    fn snapshot(&mut self) -> forcectl_sim::robot::split::Snapshot<M> {
        let s = self.robot.snapshot();
        self.now_ns = s.time_ns;
        s
    }

    fn command(&mut self, flange: &nalgebra::Isometry3<f64>) -> Result<(), forcectl_model::IkError> {
        self.robot.command(flange)
    }

    fn input(&self, n: u8) -> bool {
        self.robot.input(n) || self.signals.iter().any(|&(k, t)| k == n && self.now_ns >= t)
    }

    fn touching(&self) -> bool {
        self.robot.touching()
    }

    fn joint_setpoint(&self) -> nalgebra::SVector<f64, 6> {
        self.robot.joint_setpoint()
    }
}
