//! The parsed program: one typed statement per command line, values in SI
//! units (m, rad, m/s, rad/s, s) except where a field says otherwise.

use std::f64::consts::PI;
use std::fmt;

/// One of the six task axes of the tool frame (Nemec & Zlajpah 1994 §3: "x y z roll pitch
/// yaw"): translations along and rotations about the tool's x, y and z.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Axis {
    /// Along tool x.
    X,
    /// Along tool y.
    Y,
    /// Along tool z.
    Z,
    /// About tool x.
    Roll,
    /// About tool y.
    Pitch,
    /// About tool z.
    Yaw,
}

impl Axis {
    /// The six axes in FSEL/FTRACK order.
    pub const ALL: [Axis; 6] = [Axis::X, Axis::Y, Axis::Z, Axis::Roll, Axis::Pitch, Axis::Yaw];

    /// The axis at 0-based position `i` of an FSEL/FTRACK list.
    pub const fn at(i: usize) -> Axis {
        match i {
            0 => Axis::X,
            1 => Axis::Y,
            2 => Axis::Z,
            3 => Axis::Roll,
            4 => Axis::Pitch,
            _ => Axis::Yaw,
        }
    }

    /// 0-based position in an FSEL/FTRACK list.
    pub const fn index(self) -> usize {
        self as usize
    }

    /// `x`, `y`, `z`, `roll`, `pitch`, `yaw`.
    pub const fn name(self) -> &'static str {
        match self {
            Axis::X => "x",
            Axis::Y => "y",
            Axis::Z => "z",
            Axis::Roll => "roll",
            Axis::Pitch => "pitch",
            Axis::Yaw => "yaw",
        }
    }

    /// Whether it is a translation (x, y, z).
    pub const fn is_translational(self) -> bool {
        matches!(self, Axis::X | Axis::Y | Axis::Z)
    }

    /// The unit of a speed on this axis in RRL text: `mm/s` or `deg/s`.
    pub const fn speed_unit(self) -> &'static str {
        if self.is_translational() { "mm/s" } else { "deg/s" }
    }

    /// The unit of a force on this axis: `N` or `N m`.
    pub const fn force_unit(self) -> &'static str {
        if self.is_translational() { "N" } else { "N m" }
    }

    /// Factor from RRL units (mm, deg) to SI (m, rad) on this axis.
    pub const fn to_si(self) -> f64 {
        if self.is_translational() { MM } else { DEG }
    }
}

impl fmt::Display for Axis {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// One millimetre in metres.
pub const MM: f64 = 1e-3;
/// One degree in radians.
pub const DEG: f64 = PI / 180.0;

/// A tool transform: translation (m) and roll, pitch, yaw (rad, rotations
/// about the fixed x, y, z axes in that order: `R = Rz(yaw) Ry(pitch)
/// Rx(roll)`), as `TCP n = x y z r p y` writes it in mm and degrees.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ToolPose {
    /// Translation in the flange frame, m.
    pub translation: [f64; 3],
    /// Roll, pitch, yaw, rad.
    pub rpy: [f64; 3],
}

/// When an FTRACK ends.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Until {
    /// When digital input `n` goes high (`UNTIL SIG n`).
    Signal(u8),
    /// `t` seconds after the FTRACK started (`UNTIL TIME t`), s.
    Time(f64),
}

/// A command of the subset with its values.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Command {
    /// `MAXSP = v w`: the largest translational (m/s) and rotational (rad/s)
    /// speed of every later motion.
    MaxSpeed {
        /// m/s.
        translational: f64,
        /// rad/s.
        rotational: f64,
    },
    /// `SPEED = s`: free motions run at `fraction` of MAXSP (`s` percent).
    Speed {
        /// In (0, 1].
        fraction: f64,
    },
    /// `TCP n = x y z r p y`: defines tool `n` and makes it the active one.
    Tcp {
        /// 1 to 8.
        index: u8,
        /// Its transform in the flange frame.
        pose: ToolPose,
    },
    /// `APPRO TO n [FOR dx dy dz]`: a straight-line move to taught location
    /// `n`, offset by `offset` in the location's frame.
    Approach {
        /// 1 to 99.
        location: u16,
        /// m, in the frame of the location.
        offset: [f64; 3],
    },
    /// `DEPART FOR dx dy dz`: a straight-line move by `offset` in the
    /// current tool frame.
    Depart {
        /// m, in the tool frame.
        offset: [f64; 3],
    },
    /// `CALIBRATE FS`: sensor bias (and tool weight) out of contact; arms
    /// the adaptation.
    CalibrateFs,
    /// `FSEL s1 .. s6`: the natural constraints.
    ForceSelect {
        /// Per axis: 0 position control, `±k` force on sensor channel `k`.
        selection: [i8; 6],
    },
    /// `FTRACK c1 .. c6 UNTIL ...`: the artificial constraints, as written
    /// (RRL units: mm/s or deg/s on position axes, N or N m on force axes;
    /// which is which depends on the FSEL in force, so the checker converts).
    ForceTrack {
        /// As written.
        values: [f64; 6],
        /// When it ends.
        until: Until,
    },
    /// `HOME`: a straight-line move to the cell's home pose.
    Home,
}

impl Command {
    /// The command's keyword.
    pub const fn keyword(&self) -> &'static str {
        match self {
            Command::MaxSpeed { .. } => "MAXSP",
            Command::Speed { .. } => "SPEED",
            Command::Tcp { .. } => "TCP",
            Command::Approach { .. } => "APPRO",
            Command::Depart { .. } => "DEPART",
            Command::CalibrateFs => "CALIBRATE FS",
            Command::ForceSelect { .. } => "FSEL",
            Command::ForceTrack { .. } => "FTRACK",
            Command::Home => "HOME",
        }
    }

    /// Whether it moves the robot.
    pub const fn is_motion(&self) -> bool {
        matches!(self, Command::Approach { .. } | Command::Depart { .. } | Command::ForceTrack { .. } | Command::Home)
    }
}

/// A statement: a command and where it is written.
#[derive(Clone, Debug, PartialEq)]
pub struct Statement {
    /// 1-based line.
    pub line: usize,
    /// 1-based column of the command's keyword.
    pub column: usize,
    /// The command.
    pub command: Command,
    /// 1-based columns of the command's values, in the order written (for
    /// errors found later, e.g. by the checker).
    pub value_columns: Vec<usize>,
}

/// A parsed program: its statements in order (comments and blank lines
/// dropped).
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Program {
    /// The statements.
    pub statements: Vec<Statement>,
}
