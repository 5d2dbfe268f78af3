//! # RRL: the robot programs `forcectl run` executes
//!
//! A subset of RRL, the programming language of the RIKO 106 controller
//! (Nemec & Zlajpah 1994, §3 and Fig. 8; RRL itself is Nemec & Zlajpah 1994
//! ref. 10), enough to write Nemec & Zlajpah's deburring program and Pérez-Ubeda et al.'s
//! polishing task. [`parse`] turns source text into a typed [`Program`];
//! [`check`] checks it against a robot and its cell ([`CellInfo`]) and
//! resolves it into a [`Task`], the steps the interpreter runs. Nothing is
//! stringly typed after parsing, and every error ([`ProgramError`]) carries
//! the line and column of the token at fault and says what was expected.
//!
//! ## Lexical structure
//!
//! - One statement per line. Blank lines are allowed.
//! - `*` starts a comment that runs to the end of the line, on a line of its
//!   own or after a statement.
//! - A line may start with a line number, as in Fig. 8 (`13 FTRACK ...`):
//!   an unsigned integer before the command is ignored.
//! - Commands and keywords are words, compared without regard to case
//!   (`ftrack` is `FTRACK`). Numbers are decimal: `10`, `-10`, `70.0`,
//!   `.5`, `1e3`. Values are separated by blanks, never by commas.
//!
//! ## Units and frames
//!
//! Lengths in mm, angles in degrees, speeds in mm/s and deg/s, forces in N,
//! torques in N m, times in s. The six task axes `x y z roll pitch yaw` are
//! the translations along and rotations about the axes of the **tool
//! frame** (the flange frame moved by the active TCP). A taught location is
//! a tool pose in the robot's base frame, defined by the cell (see
//! `forcectl run --help`).
//!
//! ## Commands
//!
//! | command | values | what the simulated robot does |
//! |---|---|---|
//! | `MAXSP = v w` | `v` > 0 mm/s, `w` > 0 deg/s | Sets the largest translational and rotational speed of every later motion. Required before the first motion. Bounds free motions (through SPEED), the FTRACK speeds on position axes, the approach to contact and the speed the force law may command (the guard's speed limit). |
//! | `SPEED = s` | 0 < `s` ≤ 100 | Free motions (APPRO, DEPART, HOME) run at `s` percent of MAXSP, as VAL's `SPEED` (whose `APPRO`/`DEPART` RRL follows). Default 100. Fig. 8's `SPEED = 50.0` with `MAXSP = 1000 40` gives 500 mm/s and 20 deg/s. |
//! | `TCP n = x y z r p y` | `n` 1–8; mm; deg | Defines tool `n` as the transform `Trans(x, y, z) Rz(y) Ry(p) Rx(r)` from the flange and makes it the active tool. Before any TCP the robot's own tool (its parameter file's `[tool]`) is active. |
//! | `APPRO TO n [FOR dx dy dz]` | `n` 1–99; mm | A straight-line move of the active TCP to taught location `n` offset by `(dx, dy, dz)` in the location's frame (Fig. 8: 10 mm back along −y, the pressing axis, from the start of the edge). Position control on every axis. |
//! | `DEPART FOR dx dy dz` | mm | A straight-line move by `(dx, dy, dz)` in the current tool frame. Switches force control off: after an FTRACK this is the retreat from the surface. |
//! | `CALIBRATE FS` | – | The robot holds still; the sensor bias is the mean of 0.5 s of samples (Nemec & Zlajpah 1994 §3: offsets of sensor and A/D converter, gravity on sensor and tool at this pose). Refused when the samples spread (contact, motion) or the tool touches the workpiece. Arms the adaptation of the force gain ("Calibration activates also adaptation procedure"). |
//! | `FSEL s1 .. s6` | integers | The natural constraints: `s_i = 0` puts axis `i` under position control; `s_i = ±k` under force control, reading its force on sensor channel `k` (the sign reverses the channel). Channels are 1 to the robot's channel count, each used once. Stays in force until the next FSEL. |
//! | `FTRACK c1 .. c6 UNTIL SIG n` | see right; `n` 0–15 | The artificial constraints: on a position axis `c_i` is a speed (mm/s, deg/s, along or about the task axis); on a force axis a force (N) or torque (N m) to hold. Exactly one translational force axis has a non-zero force: the **contact normal**; its sign is the pressing direction. Runs the phases below until digital input `n` is high. |
//! | `FTRACK c1 .. c6 UNTIL TIME t` | `t` > 0 s | As above, until `t` seconds after the FTRACK started. |
//! | `HOME` | – | A straight-line move to the cell's home pose. Switches force control off. |
//!
//! ## How an FTRACK runs
//!
//! The task frame is the tool frame at the start of the FTRACK; it stays
//! fixed while the FTRACK runs (rotations commanded on torque axes turn the
//! tool about the TCP, not the task frame). The phases along the normal are
//! those of the core's [`PhaseMachine`](forcectl::PhaseMachine) (Pérez-Ubeda et al. 2020
//! §5.3, Nemec & Zlajpah 1994 Fig. 8):
//!
//! 1. **approach**: the tool moves along the normal, in the pressing
//!    direction, at the approach speed (`forcectl run --approach-speed`,
//!    by default the cell's: 10 mm/s deburring, 3 mm/s polishing; at most
//!    MAXSP); the other axes hold;
//! 2. **impact**: from the first sample with the normal force above the
//!    cell's contact threshold (Pérez-Ubeda et al. 2020 §5.3 uses 1 N; the deburring cell's
//!    noisier wrist sensor 5 N), the force law runs on every force axis at
//!    half its gain until the normal force is within the cell's reach band of
//!    its reference;
//! 3. **tracking**: full gain; the position axes move at their FTRACK speeds
//!    (Nemec & Zlajpah 1994 §4: 10 mm/s along x while pressing with 70 N along y);
//! 4. **lost**: if the normal force stays below the loss threshold for three
//!    ticks the path stops, the force law freezes and the tool re-approaches at
//!    half the approach speed until contact (then impact again).
//!
//! The FTRACK ends when its UNTIL condition holds (inputs and time are read
//! once per main tick); the position axes stop there, and the next motion
//! (DEPART, APPRO, HOME) starts from the commanded pose with force control off.
//! The force law is Nemec & Zlajpah's incremental PI (eq. 9) behind the adaptive gain of
//! §2.3 (`K_f = K_0/K̂_se` per axis, `K_0` from the cell's design: the root
//! locus of Nemec & Zlajpah 1994 §2.1 for the deburring cell, Pérez-Ubeda et al. 2020 Table 6's `K_pf` for
//! the polishing cell, see [`cells`]),
//! armed by CALIBRATE FS; the guard bounds the commanded speed of every force
//! axis by MAXSP and stops the motion on a force above the cell's limit.
//!
//! FTRACK on the simulated cells goes through this interpreter, not through the
//! simulator's contact-task runner ([`forcectl_sim::scenario::task`], Pérez-Ubeda et al. 2020
//! §5.3): that runner steps a work cell at its own loop period (no main/axis
//! split and exchange delay between its command and the loop, which Nemec & Zlajpah's
//! RIKO has), drives Pérez-Ubeda et al.'s `OuterLaw` rather than Nemec & Zlajpah's adaptive
//! incremental PI, reads its wrench at the chain's TCP, which is also the
//! point its rotations turn about (Nemec & Zlajpah's wrist sensor sits 350 mm behind the
//! tool's end about which the torque axes must turn), and records a trace row
//! per period, where this loop must not allocate. The interpreter composes the
//! same core blocks in the same order (conditioning, routing, phase machine,
//! law, eq. 1 combination, guard).
//!
//! ## Errors
//!
//! The parser reports unknown commands (with a suggestion for a near miss),
//! wrong argument counts (too few: at the place of the first missing value;
//! too many: at the first extra value), bad numbers, missing keywords (`=`,
//! `TO`, `FOR`, `FS`, `UNTIL`), bad UNTIL targets, non-integer or
//! out-of-range integers (tool 1–8, location 1–99, input 0–15, FSEL entries
//! −6 to 6), non-positive speeds and durations, SPEED outside (0, 100],
//! an FSEL channel used twice, and anything after a complete statement.
//! The checker reports, against the robot and cell: an FSEL channel the
//! sensor does not have; a motion before MAXSP; FTRACK before FSEL; an
//! FTRACK value on a position axis above MAXSP (a speed: a force written on
//! the wrong axis shows up here) or on a force axis above the robot's force
//! limit (a force: a speed written on the wrong axis shows up here); an
//! FTRACK with no or several contact normals; `CALIBRATE FS` after an FTRACK
//! with no motion away from the surface in between; an APPRO location the
//! cell does not teach; `UNTIL SIG n` on an input nothing raises. At run
//! time: `CALIBRATE FS` while the tool touches the workpiece, no contact
//! within the approach distance, a force limit exceeded, an FTRACK that
//! does not end within the time limit.

mod ast;
pub mod cells;
mod check;
mod error;
pub mod exec;
pub mod interp;
mod lexer;
mod motion;
mod parse;
mod report;
mod robot;
mod track;
mod tuning;

pub use ast::{Axis, Command, DEG, MM, Program, Statement, ToolPose, Until};
pub use check::{Action, CellInfo, DEFAULT_SPEED_FRACTION, Goal, Speeds, Step, Target, Task, Track, check};
pub use error::{COMMANDS, ErrorKind, ProgramError};
pub use interp::Interpreter;
pub use parse::{MAX_CHANNEL, MAX_LOCATION, MAX_SIGNAL, MAX_TOOL, parse};
pub use report::{
    APPROACH_SETTLE, Counters, PHASES, RunError, RunErrorKind, Stats, Status, StepReport, TrackReport, phase_index,
};
pub use robot::{CellSpec, Logger, NullLogger, Robot};
pub use track::TrackLaw;
pub use tuning::RunConfig;
