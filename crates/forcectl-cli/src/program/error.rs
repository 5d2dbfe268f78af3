//! What is wrong with a program, and where.

use std::fmt;

use super::ast::Axis;

/// An error in an RRL program: the 1-based line and column of the token at
/// fault (or, for a missing token, of the place it should have been) and
/// what was found against what was expected.
///
/// Displayed as `line L, column C: message`; [`ProgramError::render`] adds
/// the file name and the source line with a caret under the column.
#[derive(Clone, Debug, PartialEq)]
pub struct ProgramError {
    /// 1-based line.
    pub line: usize,
    /// 1-based column (characters).
    pub column: usize,
    /// What is wrong.
    pub kind: ErrorKind,
}

impl ProgramError {
    pub(crate) fn new(line: usize, column: usize, kind: ErrorKind) -> Self {
        Self { line, column, kind }
    }

    /// `file:line:column: message`, then the source line and a caret under
    /// the column, as compilers print it.
    pub fn render(&self, file: &str, source: &str) -> String {
        let text = source.lines().nth(self.line.saturating_sub(1)).unwrap_or("");
        let gutter = self.line.to_string().len();
        format!(
            "{file}:{}:{}: {}\n{:gutter$} |\n{} | {text}\n{:gutter$} | {:>col$}",
            self.line,
            self.column,
            self.kind,
            "",
            self.line,
            "",
            "^",
            col = self.column
        )
    }
}

impl fmt::Display for ProgramError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "line {}, column {}: {}", self.line, self.column, self.kind)
    }
}

impl std::error::Error for ProgramError {}

/// The commands of the subset, for "expected one of" messages.
pub const COMMANDS: [&str; 9] = ["MAXSP", "SPEED", "TCP", "APPRO", "DEPART", "CALIBRATE", "FSEL", "FTRACK", "HOME"];

/// What is wrong (see [`ProgramError`] for where).
#[derive(Clone, Debug, PartialEq)]
pub enum ErrorKind {
    /// A character that belongs to no token (`#`, `,`, `;`, …).
    UnexpectedCharacter {
        /// The character.
        found: char,
    },
    /// A token that starts like a number but is not one (`1.2.3`, `4O`, `10,5`).
    BadNumber {
        /// The token as written.
        text: String,
    },
    /// A line that starts with a word that is no command of the subset.
    UnknownCommand {
        /// The word as written.
        word: String,
        /// A command it is close to, if any.
        suggestion: Option<&'static str>,
    },
    /// A line that starts with something other than a command.
    ExpectedCommand {
        /// The token as written.
        found: String,
    },
    /// Too few arguments: the line ended, or a keyword came, before all
    /// the values were given.
    MissingArguments {
        /// The command.
        command: &'static str,
        /// How many values it takes.
        expected: usize,
        /// How many were given.
        found: usize,
        /// What the values are.
        what: &'static str,
    },
    /// Too many arguments: a value where the command's values have all been
    /// given.
    ExtraArgument {
        /// The command.
        command: &'static str,
        /// How many values it takes.
        expected: usize,
        /// The first value too many, as written.
        found: String,
    },
    /// A specific token was expected (a keyword, `=`, the end of the line).
    Expected {
        /// What was expected, e.g. "'=' after MAXSP".
        expected: &'static str,
        /// What was found, as written ("end of line" if nothing).
        found: String,
    },
    /// A value that must be an integer is not (`FSEL 0 1.5 …`, `TCP 1.0`).
    NotAnInteger {
        /// What the value is.
        what: &'static str,
        /// The value as written.
        found: String,
    },
    /// A value outside its range.
    OutOfRange {
        /// What the value is, with its unit.
        what: &'static str,
        /// The value as written.
        found: String,
        /// The range, e.g. "> 0" or "1 to 8".
        range: String,
    },
    /// FTRACK without FSEL before it.
    FtrackBeforeFsel,
    /// FTRACK without `UNTIL SIG n` or `UNTIL TIME t`.
    MissingUntil,
    /// `UNTIL` followed by something other than `SIG` or `TIME`.
    BadUntil {
        /// What followed, as written ("end of line" if nothing).
        found: String,
    },
    /// Two FSEL entries read the same sensor channel.
    DuplicateChannel {
        /// The channel (1-based, without sign).
        channel: u8,
        /// The axis that read it first.
        first: Axis,
        /// The axis that reads it again.
        again: Axis,
    },
    /// An FSEL channel the robot's sensor does not have.
    NoSuchChannel {
        /// The entry as written.
        found: i64,
        /// The robot.
        robot: String,
        /// Its sensor's channel count.
        channels: usize,
    },
    /// A motion before the speed limits are set.
    MotionBeforeMaxsp {
        /// The command.
        command: &'static str,
    },
    /// An FTRACK value on a position-controlled axis (a speed) above MAXSP.
    SpeedOnPositionAxis {
        /// The axis.
        axis: Axis,
        /// The value as written.
        value: f64,
        /// The limit, mm/s or deg/s.
        limit: f64,
        /// The FSEL line.
        fsel_line: usize,
    },
    /// An FTRACK value on a force-controlled axis (a force or torque) above
    /// the robot's force limit.
    ForceOnForceAxis {
        /// The axis.
        axis: Axis,
        /// The value as written.
        value: f64,
        /// The limit, N or N m.
        limit: f64,
        /// The FSEL line.
        fsel_line: usize,
    },
    /// FTRACK with no, or more than one, contact normal: a force-controlled
    /// translational axis with a non-zero force.
    ContactNormal {
        /// The translational force axes with a non-zero force.
        pressing: Vec<Axis>,
    },
    /// CALIBRATE FS while an FTRACK has left the tool on the surface.
    CalibrateInContact {
        /// The line of that FTRACK.
        ftrack_line: usize,
    },
    /// APPRO to a location the cell does not define.
    UnknownLocation {
        /// The location.
        location: u16,
        /// The cell.
        cell: String,
        /// The locations it defines.
        known: Vec<u16>,
    },
    /// UNTIL SIG on an input nothing raises.
    UnknownSignal {
        /// The input.
        signal: u8,
        /// The inputs that something raises.
        known: Vec<u8>,
    },
    /// A program without any statement.
    Empty,
}

fn axes(list: &[Axis]) -> String {
    list.iter().map(|a| a.name()).collect::<Vec<_>>().join(", ")
}

fn numbers<T: fmt::Display>(list: &[T]) -> String {
    if list.is_empty() { "none".into() } else { list.iter().map(|n| n.to_string()).collect::<Vec<_>>().join(", ") }
}

impl fmt::Display for ErrorKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ErrorKind::UnexpectedCharacter { found } => write!(
                f,
                "unexpected character '{found}': expected a command, a number, '=' or a comment starting with '*'"
            ),
            ErrorKind::BadNumber { text } => {
                write!(f, "bad number '{text}': expected a decimal number such as 10, -10 or 70.0")
            }
            ErrorKind::UnknownCommand { word, suggestion } => {
                write!(f, "unknown command '{word}': expected one of {}", COMMANDS.join(", "))?;
                if let Some(s) = suggestion {
                    write!(f, " (did you mean {s}?)")?;
                }
                Ok(())
            }
            ErrorKind::ExpectedCommand { found } => {
                write!(f, "expected a command ({}), found '{found}'", COMMANDS.join(", "))
            }
            ErrorKind::MissingArguments { command, expected, found, what } => {
                write!(f, "{command} takes {expected} values ({what}), found {found}")
            }
            ErrorKind::ExtraArgument { command, expected, found } => {
                write!(f, "{command} takes {expected} values; '{found}' is one too many")
            }
            ErrorKind::Expected { expected, found } => write!(f, "expected {expected}, found {found}"),
            ErrorKind::NotAnInteger { what, found } => write!(f, "{what} must be an integer, found '{found}'"),
            ErrorKind::OutOfRange { what, found, range } => write!(f, "{what} must be {range}, found {found}"),
            ErrorKind::FtrackBeforeFsel => f.write_str(
                "FTRACK before FSEL: the natural constraints must be selected first; add 'FSEL s1 .. s6' \
                 (0 = position control, k = force on sensor channel k) before this line",
            ),
            ErrorKind::MissingUntil => f.write_str(
                "FTRACK needs a stop condition: expected 'UNTIL SIG n' or 'UNTIL TIME t' after the six values",
            ),
            ErrorKind::BadUntil { found } => {
                write!(f, "expected SIG or TIME after UNTIL ('UNTIL SIG n', 'UNTIL TIME t'), found {found}")
            }
            ErrorKind::DuplicateChannel { channel, first, again } => write!(
                f,
                "FSEL reads sensor channel {channel} twice, on {} and on {}: each channel may drive one axis",
                first.name(),
                again.name()
            ),
            ErrorKind::NoSuchChannel { found, robot, channels } => write!(
                f,
                "FSEL channel {found}: the force sensor of {robot} has {channels} channels, so entries must be \
                 0 (position control) or ±1 to ±{channels}"
            ),
            ErrorKind::MotionBeforeMaxsp { command } => write!(
                f,
                "{command} moves the robot before any MAXSP: set the speed limits first with \
                 'MAXSP = v w' (mm/s, deg/s)"
            ),
            ErrorKind::SpeedOnPositionAxis { axis, value, limit, fsel_line } => {
                let unit = axis.speed_unit();
                write!(
                    f,
                    "FTRACK value {value} on {}: FSEL (line {fsel_line}) makes {} position-controlled, so the \
                     value is a speed in {unit}, and it exceeds MAXSP ({limit} {unit}); if it is meant as a \
                     force, give {} a sensor channel in FSEL",
                    axis.name(),
                    axis.name(),
                    axis.name()
                )
            }
            ErrorKind::ForceOnForceAxis { axis, value, limit, fsel_line } => {
                let unit = axis.force_unit();
                write!(
                    f,
                    "FTRACK value {value} on {}: FSEL (line {fsel_line}) makes {} force-controlled, so the value \
                     is a {} in {unit}, and it exceeds the robot's limit of {limit} {unit}; if it is meant as a \
                     speed, set {} to 0 in FSEL",
                    axis.name(),
                    axis.name(),
                    if axis.is_translational() { "force" } else { "torque" },
                    axis.name()
                )
            }
            ErrorKind::ContactNormal { pressing } if pressing.is_empty() => f.write_str(
                "FTRACK presses along no axis: one force-controlled translational axis (x, y or z) needs a \
                 non-zero force, the contact normal along which the tool approaches the surface",
            ),
            ErrorKind::ContactNormal { pressing } => write!(
                f,
                "FTRACK presses along {} at once: this subset tracks one contact normal; give the other \
                 translational force axes a force of 0",
                axes(pressing)
            ),
            ErrorKind::CalibrateInContact { ftrack_line } => write!(
                f,
                "CALIBRATE FS while the tool is in contact: FTRACK (line {ftrack_line}) ended on the surface, \
                 and the sensor must be free during calibration (Nemec & Zlajpah 1994 §3); DEPART first"
            ),
            ErrorKind::UnknownLocation { location, cell, known } => {
                write!(f, "location {location} is not taught in cell '{cell}' (it teaches: {})", numbers(known))
            }
            ErrorKind::UnknownSignal { signal, known } => write!(
                f,
                "UNTIL SIG {signal}: nothing raises input {signal} (raised: {}); pass --signal {signal}=SECONDS \
                 or use UNTIL TIME",
                numbers(known)
            ),
            ErrorKind::Empty => f.write_str("the program has no statements"),
        }
    }
}
