//! What a run reports: its errors, the statistics of each FTRACK and of
//! each step, the counters over the run.

use std::fmt;

use forcectl::{ConfigError, Phase, Refusal};
use forcectl_model::IkError;

use super::ast::{Axis, Until};

/// An error at run time, with the statement it happened in.
#[derive(Clone, Debug, PartialEq)]
pub struct RunError {
    /// 1-based line of the statement.
    pub line: usize,
    /// 1-based column of its command.
    pub column: usize,
    /// Its keyword.
    pub keyword: &'static str,
    /// Simulated time, s.
    pub time_s: f64,
    /// What went wrong.
    pub kind: RunErrorKind,
}

/// What went wrong at run time.
#[derive(Clone, Debug, PartialEq)]
pub enum RunErrorKind {
    /// CALIBRATE FS with the tool on the workpiece.
    CalibrateInContact,
    /// CALIBRATE FS refused by the calibration (spread, fault).
    CalibrationRefused(Refusal),
    /// No contact within the approach limit.
    NoContact {
        /// Travel along the normal, m.
        travelled: f64,
    },
    /// A force or torque above the limit: the guard stopped the motion.
    ForceLimit {
        /// The axis.
        axis: Axis,
        /// The force (N) or torque (N m) seen.
        value: f64,
        /// The limit.
        limit: f64,
    },
    /// The FTRACK did not end within the time limit.
    TimeLimit {
        /// The limit, s.
        limit: f64,
        /// What it waited for.
        until: Until,
    },
    /// A pose the inverse kinematics cannot reach.
    OutOfReach(IkError),
    /// The approach speed is above MAXSP.
    ApproachTooFast {
        /// m/s.
        speed: f64,
        /// MAXSP, m/s.
        limit: f64,
    },
    /// A block refused the configuration the statement led to.
    Config(ConfigError),
}

impl fmt::Display for RunError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "line {}, column {} ({}), at t = {:.2} s: ", self.line, self.column, self.keyword, self.time_s)?;
        match &self.kind {
            RunErrorKind::CalibrateInContact => f.write_str(
                "CALIBRATE FS while the tool touches the workpiece: the bias would absorb the contact force; \
                 move the tool clear (APPRO with an offset, DEPART) before calibrating",
            ),
            RunErrorKind::CalibrationRefused(r) => {
                write!(f, "{r}; keep the arm still and clear of the workpiece during CALIBRATE FS")
            }
            RunErrorKind::NoContact { travelled } => write!(
                f,
                "no contact after {:.1} mm of approach along the normal: the workpiece is not where the taught \
                 location says, or the FTRACK force has the wrong sign for the pressing direction",
                travelled * 1e3
            ),
            RunErrorKind::ForceLimit { axis, value, limit } => write!(
                f,
                "{} {value:.1} {} on {axis} exceeds the limit of {limit} {}: the motion was stopped; lower the \
                 FTRACK reference or the approach speed",
                if axis.is_translational() { "force" } else { "torque" },
                axis.force_unit(),
                axis.force_unit()
            ),
            RunErrorKind::TimeLimit { limit, until } => match until {
                Until::Signal(n) => write!(
                    f,
                    "FTRACK waited {limit} s for input {n}, which did not come: check what raises it \
                     (--signal {n}=SECONDS), or raise --time-limit"
                ),
                Until::Time(t) => write!(f, "FTRACK of {t} s exceeds the time limit of {limit} s: raise --time-limit"),
            },
            RunErrorKind::OutOfReach(e) => write!(f, "the commanded pose is out of the arm's reach ({e})"),
            RunErrorKind::ApproachTooFast { speed, limit } => write!(
                f,
                "the approach speed {:.1} mm/s is above MAXSP ({:.1} mm/s): lower --approach-speed",
                speed * 1e3,
                limit * 1e3
            ),
            RunErrorKind::Config(e) => write!(f, "configuration refused: {e}"),
        }
    }
}

impl std::error::Error for RunError {}

/// Running mean, deviation and range.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Stats {
    /// Samples.
    pub n: u64,
    /// Mean.
    pub mean: f64,
    m2: f64,
    /// Smallest.
    pub min: f64,
    /// Largest.
    pub max: f64,
}

impl Stats {
    pub(super) fn push(&mut self, x: f64) {
        if self.n == 0 {
            self.min = x;
            self.max = x;
        }
        self.n += 1;
        let d = x - self.mean;
        self.mean += d / self.n as f64;
        self.m2 += d * (x - self.mean);
        self.min = self.min.min(x);
        self.max = self.max.max(x);
    }

    /// Standard deviation (population), 0 below two samples.
    pub fn std(&self) -> f64 {
        if self.n < 2 { 0.0 } else { (self.m2 / self.n as f64).sqrt() }
    }
}

/// Time after entering the approach or the re-approach from which
/// [`TrackReport::approach_speed_max`] counts, s.
pub const APPROACH_SETTLE: f64 = 0.1;

/// Index of a phase in [`TrackReport::phase_seconds`].
pub const fn phase_index(p: Phase) -> usize {
    match p {
        Phase::Idle => 0,
        Phase::Approach => 1,
        Phase::Impact => 2,
        Phase::Tracking => 3,
        Phase::Lost => 4,
        Phase::Depart => 5,
        Phase::Done => 6,
    }
}

/// The phases in [`phase_index`] order.
pub const PHASES: [Phase; 7] =
    [Phase::Idle, Phase::Approach, Phase::Impact, Phase::Tracking, Phase::Lost, Phase::Depart, Phase::Done];

/// How one FTRACK went.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrackReport {
    /// Its line.
    pub line: usize,
    /// Start and end, s (end NaN while running).
    pub start_s: f64,
    /// End, s.
    pub end_s: f64,
    /// Time spent in each phase ([`phase_index`]), s.
    pub phase_seconds: [f64; 7],
    /// When each phase was first entered, s (NaN: never).
    pub phase_first: [f64; 7],
    /// Contact losses (tracking or impact to lost).
    pub contact_losses: u32,
    /// The normal force during tracking, N (sign: positive pressing).
    pub normal: Stats,
    /// Per axis, the force or torque during tracking (force axes).
    pub tracking: [Stats; 6],
    /// Per axis, the largest `|F|` over the whole FTRACK.
    pub peak: [f64; 6],
    /// The largest measured speed towards the surface along the normal
    /// while approaching or re-approaching, m/s, from
    /// [`APPROACH_SETTLE`] after the phase began (before that the robot
    /// still answers the phase change: after a contact loss, the servo's
    /// deflection under the last contact force springs back).
    pub approach_speed_max: f64,
    /// The largest normal force after a re-contact (lost → impact and what
    /// followed until tracking), N.
    pub recontact_peak: f64,
}

impl TrackReport {
    pub(super) fn new(line: usize) -> Self {
        Self {
            line,
            start_s: f64::NAN,
            end_s: f64::NAN,
            phase_seconds: [0.0; 7],
            phase_first: [f64::NAN; 7],
            contact_losses: 0,
            normal: Stats::default(),
            tracking: [Stats::default(); 6],
            peak: [0.0; 6],
            approach_speed_max: 0.0,
            recontact_peak: 0.0,
        }
    }
}

/// When a step ran.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepReport {
    /// Its line.
    pub line: usize,
    /// Its keyword.
    pub keyword: &'static str,
    /// Start, s (NaN: not reached).
    pub start_s: f64,
    /// End, s (NaN: not finished).
    pub end_s: f64,
}

/// Counters over the whole run.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Counters {
    /// Ticks run.
    pub ticks: u64,
    /// Guard deviation reports (a position axis off its path).
    pub deviations: u64,
    /// Sensor faults (the sample was held).
    pub sensor_faults: u64,
}

/// Whether the program has more to do.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Status {
    /// Still running.
    Running,
    /// Every step is done.
    Done,
}
