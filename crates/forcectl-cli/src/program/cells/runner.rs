//! The one runner of a program on a simulated cell, recorded: the deburring
//! and the polishing cells differ only in what a row of their trace holds
//! ([`RecordedCell`]).

use forcectl_sim::design::DesignError;
use forcectl_sim::robot::split::Snapshot;
use forcectl_sim::trace::Trace;
use nalgebra::{Isometry3, SVector};

use crate::program::{CellSpec, Robot, RunConfig};
use crate::program::{ProgramError, RunError, Status, StepReport, TrackReport};

/// Columns a recorded cell's trace starts with: `time_s` (the main tick's
/// time) and `phase` ([`forcectl_sim::scenario::task::phase_code`]; -1
/// outside an FTRACK).
pub const CELL_RUN_PREFIX: [&str; 2] = ["time_s", "phase"];

/// A cell whose runs are recorded by [`run_cell`]: the columns after
/// [`CELL_RUN_PREFIX`] and their values after each main tick.
pub trait RecordedCell<const M: usize>: Robot<M> {
    /// The whole row's columns, [`CELL_RUN_PREFIX`] first.
    const COLUMNS: [&'static str; 7];
    /// The main period, s (the run stops after its time limit in ticks of
    /// this).
    const PERIOD_S: f64;

    /// The row's values after [`CELL_RUN_PREFIX`], after a main tick that
    /// logged the conditioned wrench `force` (the sensor's six components;
    /// zeros before the first).
    fn row(&self, force: &[f64; 6]) -> [f64; 5];
}

/// A program run on a simulated cell, recorded.
#[derive(Debug)]
pub struct CellRun {
    /// One row of the cell's [`RecordedCell::COLUMNS`] per main tick.
    pub trace: Trace,
    /// How each FTRACK went.
    pub tracks: Vec<TrackReport>,
    /// When each step ran.
    pub steps: Vec<StepReport>,
    /// The run's end: `Ok` or the run-time error.
    pub result: Result<(), RunError>,
}

impl CellRun {
    /// The tracking rows of the first FTRACK: (time from the start of
    /// tracking, row index).
    pub fn tracking_rows(&self) -> Vec<(f64, usize)> {
        let col = |n: &str| self.trace.column(n).unwrap_or_default();
        let tracking = forcectl_sim::scenario::task::phase_code(forcectl::Phase::Tracking);
        let rows: Vec<usize> = (0..col("time_s").len()).filter(|&k| col("phase")[k] == tracking).collect();
        let t0 = rows.first().map_or(0.0, |&k| col("time_s")[k]);
        rows.into_iter().map(|k| (col("time_s")[k] - t0, k)).collect()
    }
}

/// Why a recorded run could not start.
#[derive(Debug, thiserror::Error)]
pub enum CellRunError {
    /// The program is malformed.
    #[error("{0}")]
    Program(#[from] ProgramError),
    /// The deburring cell could not be built.
    #[error("{0}")]
    Deburr(#[from] forcectl_sim::scenario::deburr::CellError),
    /// The polishing cell could not be built.
    #[error("{0}")]
    Polish(#[from] forcectl_sim::scenario::ur3::Ur3Error),
    /// The design of the loop failed.
    #[error("{0}")]
    Design(#[from] DesignError),
    /// The interpreter refused its configuration.
    #[error("{0}")]
    Config(#[from] forcectl::ConfigError),
}

/// The last force sample logged.
#[derive(Default)]
struct LastForce([f64; 6]);

impl crate::program::Logger for LastForce {
    fn log(&mut self, _: u64, msg: forcectl_log::LogMessage) {
        if let forcectl_log::LogMessage::Force(f) = msg
            && f.conditioned.len() == 6
        {
            self.0 = std::array::from_fn(|i| f.conditioned[i]);
        }
    }
}

/// A cell that remembers the time of its last snapshot: the main tick a
/// row records.
struct Clocked<'a, C> {
    cell: &'a mut C,
    time_ns: u64,
}

impl<C: Robot<M>, const M: usize> Robot<M> for Clocked<'_, C> {
    fn period_ns(&self) -> u64 {
        self.cell.period_ns()
    }

    fn snapshot(&mut self) -> Snapshot<M> {
        let s = self.cell.snapshot();
        self.time_ns = s.time_ns;
        s
    }

    fn command(&mut self, flange: &Isometry3<f64>) -> Result<(), forcectl_model::IkError> {
        self.cell.command(flange)
    }

    fn input(&self, n: u8) -> bool {
        self.cell.input(n)
    }

    fn touching(&self) -> bool {
        self.cell.touching()
    }

    fn joint_setpoint(&self) -> SVector<f64, 6> {
        self.cell.joint_setpoint()
    }
}

/// Runs `source` on `cell`, which the controller knows as `spec`, with the
/// tuning `tuning`, and records one row per main tick, until the program
/// ends, fails, or has run for its FTRACKs' time limits and ten minutes
/// more.
pub fn run_cell<C: RecordedCell<M>, const M: usize>(
    source: &str,
    cell: &mut C,
    spec: CellSpec<M>,
    tuning: RunConfig,
) -> Result<CellRun, CellRunError> {
    let task = crate::program::check(&crate::program::parse(source)?, &spec.info())?;
    let mut interp = crate::program::Interpreter::new(&task, spec, tuning, cell.period_ns())?;
    let mut trace = Trace::new(&C::COLUMNS);
    let mut log = LastForce::default();
    let limit = (task.tracks().count() as f64 * tuning.time_limit + 600.0) / C::PERIOD_S;
    let mut ticks = 0.0;
    let mut clocked = Clocked { cell, time_ns: 0 };
    let result = loop {
        let status = crate::program::exec::step(&mut interp, &mut clocked, &mut log);
        let t = clocked.time_ns as f64 * 1e-9;
        let phase = interp.phase().map_or(-1.0, forcectl_sim::scenario::task::phase_code);
        let [a, b, c, d, e] = clocked.cell.row(&log.0);
        trace.push(&[t, phase, a, b, c, d, e]);
        ticks += 1.0;
        match status {
            Err(e) => break Err(e),
            Ok(Status::Done) => break Ok(()),
            Ok(Status::Running) if ticks > limit => break Ok(()),
            Ok(Status::Running) => {}
        }
    };
    Ok(CellRun { trace, tracks: interp.tracks().to_vec(), steps: interp.steps().to_vec(), result })
}
