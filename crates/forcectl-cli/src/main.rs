//! `forcectl`: the forcectl controller binary.
//!
//! - `forcectl design`: root-locus design of the force loop of Nemec & Zlajpah 1994
//!   (Nemec & Zlajpah 1994, §2.1, Fig. 2): critical gain, gain for a damping
//!   ratio, the root locus as CSV and SVG.
//! - `forcectl reproduce`: runs every paper claim implemented so far and
//!   prints one table (claim, the paper's figure, ours, verdict); writes the
//!   table, plots, traces and an MCAP log into an output folder.
//! - `forcectl identify`: the force loop's plant from a logged run (ARX with
//!   delay and order selection), the design on it, a model file and a plot.
//! - `forcectl run`: an RRL task program (Nemec & Zlajpah 1994 Fig. 8; the language is
//!   [`forcectl_cli::program`]) on a simulated robot, logged to MCAP, paced
//!   to its period on request.

mod claims;
mod commands;
mod error;
mod locus;
mod output;
mod plot;

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand, ValueEnum};

use crate::error::CliError;

const ABOUT: &str = "Force control for robots that only take position or velocity commands: design and reproduction";

const LONG_ABOUT: &str = "\
Force control for robots whose controllers only take position or velocity commands.

An outer force loop turns the force error into position commands for the robot's own
motion controller (Nemec & Zlajpah 1994, adaptive force control of the RIKO 106).
This binary designs that loop, reproduces the paper's claims in the simulator and runs
task programs (an RRL subset, Nemec & Zlajpah 1994 Fig. 8) on a simulated robot.";

const AFTER_LONG_HELP: &str = "\
Examples:
  forcectl run models/programs/deburring.rrl --mcap run.mcap   Nemec & Zlajpah's Fig. 8 program on the RIKO-like arm
  forcectl run models/programs/polishing.rrl --robot models/ur3   Pérez-Ubeda et al.'s polishing task on the UR3
  forcectl design                                  Nemec & Zlajpah's printed G(z), K_se = 350 N/rad, xi = 0.997
  forcectl design --plant joint --plot locus.svg   the joint model with its 20 ms loop delay, plotted
  forcectl reproduce --out out                     every claim: table on stdout, files in out/

Units: gains K_f in rad/N (joint angle per newton of force), stiffness K_se in N/rad,
times in ms. See REPRODUCTION.md for what each claim checks and why a number differs.";

#[derive(Debug, Parser)]
#[command(name = "forcectl", version, about = ABOUT, long_about = LONG_ABOUT, after_long_help = AFTER_LONG_HELP)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

/// Which single-joint plant the force loop is designed on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub(crate) enum PlantArg {
    /// Nemec & Zlajpah's printed reduced G(z) at 10 ms (§2.1): position loop, anti-alias filter and one
    /// sample of delay already inside.
    Printed,
    /// Nemec & Zlajpah's joint model (eq. 5-8, parameter table) with the anti-alias filter a/(s+a),
    /// a = 50 rad/s, sampled with a zero-order hold at 10 ms, and the loop delay.
    Joint,
}

/// The velocity feed-forward of the joint model.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub(crate) enum FeedForwardArg {
    /// K_t/n = 2.23 V s/rad: the feed-forward that makes the joint track its command.
    Ideal,
    /// The table's 15900 as printed (the loop is then unstable above ~6e-6 rad/N).
    Table,
    /// No feed-forward.
    None,
}

/// How the MCAP log of `forcectl run` encodes its messages.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub(crate) enum LogFormatArg {
    /// JSON messages with forcectl's JSON Schemas (units in every field's description): one
    /// message per sample; Foxglove and the mcap readers decode it.
    Json,
    /// A ROS 2 bag in MCAP: geometry_msgs/WrenchStamped, sensor_msgs/JointState,
    /// geometry_msgs/PoseStamped and forcectl_msgs for the controller and events, CDR with
    /// ros2msg schemas; rosbag2, rosbags and Foxglove decode it.
    Ros2,
}

impl From<LogFormatArg> for forcectl_log::LogFormat {
    fn from(f: LogFormatArg) -> Self {
        match f {
            LogFormatArg::Json => forcectl_log::LogFormat::Json,
            LogFormatArg::Ros2 => forcectl_log::LogFormat::Ros2,
        }
    }
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Root-locus design of the force loop: critical gain and the gain for a damping ratio.
    #[command(
        long_about = "\
Root-locus design of Nemec & Zlajpah's force loop (§2.1, Fig. 2): the PI law of eq. 9,
K_f (1 - xi z^-1)/(1 - z^-1), around the plant G(z) and the stiffness K_se, closed with unity
feedback. Prints the critical gain (the smallest K_f at which a closed-loop pole reaches the
unit circle), the gain at which the dominant complex pair has damping ratio zeta, and their
ratio; writes the root locus as CSV and as an SVG plot on request.",
        after_long_help = "\
Examples:
  forcectl design
      Nemec & Zlajpah's printed G(z): critical 0.2244 rad/N, zeta = 0.5 at 0.0997 rad/N, ratio 2.25
      (the paper prints 0.132 and 0.06, ratio 2.2)
  forcectl design --kse 595
      the stiffness at which the printed G(z) gives the paper's 0.132 rad/N
  forcectl design --plant joint --feedforward table
      the joint with the table's velocity feed-forward 15900
  forcectl design --xi 0.8 --csv locus.csv --plot locus.svg
      another PI zero, with the root locus written out"
    )]
    Design(DesignArgs),
    /// Run every paper claim implemented so far: one table on stdout, files in --out.
    #[command(
        long_about = "\
Runs every claim implemented of Nemec & Zlajpah 1994 and Pérez-Ubeda et al. 2020 in the
simulator and prints one table: the claim (parameters chosen by us rather than the paper in
capitals), the paper's words with their location, the criterion derived from them, ours, and a
verdict (PASS, or DIFFERS with the reason), then the PASS and DIFFERS counts. DIFFERS is a
result, not an error: the exit status is non-zero only when a run fails. Progress goes to
stderr. The table (claims.md, claims.csv), the plots (figures/*.svg), the traces
(traces/*.csv), tables 6 and 7 (tables/*.csv) and MCAP logs of the adaptive runs (logs/*.mcap)
go into the output folder. The folder is written
beside its final place and renamed into it at the end: on an error nothing is left behind, and
an existing folder is replaced only by a complete new one.",
        after_long_help = "\
Examples:
  forcectl reproduce                  writes out/
  forcectl reproduce --out /tmp/repro
  cargo run --release -p forcectl-cli -- reproduce --out out"
    )]
    Reproduce(ReproduceArgs),
    /// Identify the force loop's plant from a logged run and design the gain on it.
    #[command(long_about = IDENTIFY_LONG_ABOUT, after_long_help = IDENTIFY_AFTER_LONG_HELP)]
    Identify(IdentifyArgs),
    /// Run an RRL task program (Nemec & Zlajpah 1994 Fig. 8) on a simulated robot.
    #[command(long_about = RUN_LONG_ABOUT, after_long_help = RUN_AFTER_LONG_HELP)]
    Run(RunArgs),
    /// Run an RRL task or a constant-force hold on a robot: KUKA RSI or ABB EGM.
    #[command(long_about = DRIVE_LONG_ABOUT)]
    Drive(commands::drive::DriveArgs),
    /// Serve a robot interface from the simulator on loopback: a test and demo tool.
    #[command(long_about = EMULATE_LONG_ABOUT)]
    Emulate(commands::emulate::EmulateArgs),
}

const DRIVE_LONG_ABOUT: &str = "\
Runs an RRL task program (as forcectl run) or a constant-force hold on a robot through its
external-control interface: KUKA RSI (XML over UDP, relative Cartesian corrections RKorr in the
base frame, 4 or 12 ms) or ABB EGM (protobuf over UDP, position guidance). The force comes from
an ATI Net F/T stream (--sensor netft://ADDR) or, on EGM, from the robot's measuredForce. Each
cycle: wait for the robot's packet, read the newest force sample, run the interpreter's main tick,
send the correction before the deadline. Packets from any address but --robot-addr are dropped.
Lost, duplicated, reordered, late and malformed packets, a silent robot, a stale or jumping
sensor and a correction beyond the limits each have a documented action (README, forcectl_link
docs); Ctrl-C and every fault end the run with zero corrections sent and the reason printed.
--dry-run answers with zero corrections while the controller runs: check signs and frames first.
--mcap logs the loop as forcectl run does; --identify adds run's identification experiment
(a bounded PRBS on the FTRACK's normal, also within --max-speed) for forcectl identify.

Examples:
  forcectl drive --robot rsi --listen 127.0.0.1:49501 --robot-addr 127.0.0.1:49500 \\
      --sensor netft://127.0.0.1:49502 --model riko --period-ms 12 --program models/programs/deburring.rrl
  forcectl drive --robot egm --listen 127.0.0.1:49501 --robot-addr 127.0.0.1:49500 \\
      --model ur3 --period-ms 8 --hold z=10N --hold-for 20";

const EMULATE_LONG_ABOUT: &str = "\
A test and demo tool, not a robot: serves KUKA RSI or ABB EGM from a simulated cell (the arm,
the contact, the force sensor) at the interface's period on the loopback address, and with
--sensor netft an ATI Net F/T stream of the cell's sensor, so that forcectl drive runs the whole
cell on one machine. Faults can be injected at chosen cycles (--inject) to see the driver's
handling.

Example (beside the first forcectl drive example):
  forcectl emulate --robot rsi --model riko --sensor netft --period-ms 12 --cycles 3000";
const IDENTIFY_LONG_ABOUT: &str = "\
Identifies the force loop's plant from a logged run and designs the gain on it, closing the loop
of Nemec & Zlajpah 1994 (plant model -> root locus -> gain) from data instead of a typed-in G(z).

From the MCAP log it reads one axis: the command, /controller u[axis] (the force law's output,
rad for a joint, m for a Cartesian axis), and the force, /force conditioned[axis] (or measured[axis]
when the log has no conditioned force), joined on their tick times, inside the excitation window
(phase events 'excitation' and 'excitation end') when the log marks one. It fits the ARX model
  A(z^-1) y(k) = z^-d B(z^-1) u(k) + c + e(k)
by least squares for every delay d up to --max-delay and orders up to --max-order, refines each to
the output-error model (Steiglitz-McBride; --arx keeps plain least squares), and keeps the one with
the least Akaike criterion on the held-out last 30 % of the samples. It prints the delay, the
coefficients with their 95 % intervals, poles, zeros, the simulation fit on the held-out part, and
the design on the identified model: the critical gain (from the root locus), the gain for --zeta,
the gain margin (the critical gain over the design gain, also when the locus leaves through z = -1,
which frequency-response tools miss) and phase margin, and the adaptive law's K_0 = K_f K_se when
the log gives the stiffness. --model writes the model as TOML (forcectl design --model reads it, and
the Python module's forcectl.read_model); --plot draws measured against predicted force.

--simulate makes the run first, in the simulator, and writes it to the log: a force step in
contact on a plant of Nemec & Zlajpah 1994 (printed: the printed G(z) at 350 N/rad; joint: the joint
under the split timing), then a maximum-length PRBS of --amplitude on the command for --duration,
with the HEX-EB165-like sensor's noise (0.1 N) and resolution (0.05 N) on the measured force.

A log the identification cannot use gets an error that says what to record instead: too short,
no excitation (a constant command, or a model that reproduces under 50 % of the held-out force),
a clipped force, no contact, or a missing channel or axis.";

const IDENTIFY_AFTER_LONG_HELP: &str = "\
Examples:
  forcectl identify run.mcap --simulate printed --model identified.toml --plot fit.svg
      a 10 s experiment on the printed G(z), identified: delay 1, critical gain ~0.224 rad/N
  forcectl design --model identified.toml
      the root locus and the gains of the identified model
  forcectl identify run.mcap --simulate joint --amplitude 0.005
      the joint under the split timing, a smaller excitation
  forcectl identify deburr.mcap --axis 2 --max-delay 20
      a log of forcectl run, its third force axis
  forcectl identify run.mcap
      a log of forcectl run --identify or forcectl drive --identify --mcap";

const RUN_LONG_ABOUT: &str = "\
Runs a task program written in the RRL subset of Nemec & Zlajpah 1994 (Fig. 8) on a simulated robot: the
program is parsed and checked against the robot and its cell first (a bad program is reported
with file, line and column, and nothing is written), then executed by a fixed-rate loop at the
robot's main period (10 ms on the RIKO, 8 ms on the UR3): the force controller of the core (incremental PI of
Nemec & Zlajpah 1994 eq. 9 behind the adaptive gain of §2.3, the hybrid combination of eq. 1, the guard, the
task phases) against the simulated arm, logging to MCAP off the loop through a bounded queue.
At the end it prints the steps with their times, per FTRACK the phases and the force
statistics, the pacing's overruns and the log's message counts and drops.

The language (lengths mm, angles deg, speeds mm/s and deg/s, forces N, torques N m, times s;
the six axes x y z roll pitch yaw of the tool frame; '*' starts a comment; a leading line
number is ignored; one statement per line):
  MAXSP = v w                  largest translational (mm/s) and rotational (deg/s) speed of every
                               later motion; required before the first motion
  SPEED = s                    free motions at s % of MAXSP (0 < s <= 100; default 100)
  TCP n = x y z r p y          define tool n (1-8) from the flange and make it active
  APPRO TO n [FOR dx dy dz]    straight line to taught location n, offset in its frame
  DEPART FOR dx dy dz          straight line by an offset in the tool frame; ends force control
  CALIBRATE FS                 sensor bias from 0.5 s at rest, out of contact; arms adaptation
  FSEL s1 .. s6                per axis 0 = position control, +-k = force on sensor channel k
                               (the sign reverses the channel)
  FTRACK c1 .. c6 UNTIL SIG n  speeds (position axes) and forces (force axes) until input n
  FTRACK c1 .. c6 UNTIL TIME t ... until t s have passed
  HOME                         straight line to the cell's home pose
An FTRACK approaches the surface along its contact normal (the one translational force axis with
a non-zero force, pressing in the direction of its sign) at --approach-speed, switches to force
control at contact, runs the impact phase at half gain until the force is reached, then moves
along the position axes; a lost contact stops the path and re-approaches at half speed.
The full reference is the documentation of forcectl_cli::program.

The robot (--robot) is a model path without extension: models/riko106 loads models/riko106.urdf
and models/riko106.toml (the .urdf with its .toml beside it works too). Its file stem chooses the
simulated cell; there are two:
  riko106  Nemec & Zlajpah's deburring cell (§4): the RIKO-like arm under the split timing (10 ms main
           CPU, 1.6 ms axis CPU, 20 ms loop delay), Fig. 8's tool with a three-channel wrist
           sensor (channel 1 the normal force, 2 and 3 the torques about the tool's y and z), an
           edge with a bump; location 1 is the start of the edge, input 0 the switch at its end;
           approach at 10 mm/s.
  ur3      Pérez-Ubeda et al.'s polishing cell (§5.3, §6.3): the UR3 with elastic joints, its Cartesian
           position loop at 8 ms, the HEX-EB165 six-axis sensor at the TCP (channels Fx Fy Fz
           Tx Ty Tz in the tool frame), the ball with the flexible polishing pad pointing down
           on an aluminium plate 1 mm lower than taught and tilted; location 1 is the TCP on the
           taught plate at the stroke's start, home 50 mm above it; no inputs; approach at 3 mm/s
           (faster, the pad rebounds the tool at contact).

The MCAP log (--mcap) has the channels /force, /pose, /joints, /controller and /events; with
--log-format ros2 it is a ROS 2 bag instead (/force/measured and /force/reference as
geometry_msgs/WrenchStamped in tool0, /joint_states as sensor_msgs/JointState, /tcp_pose as
geometry_msgs/PoseStamped in base_link, ...), for rosbag2, rosbags and ROS 2 viewers. json stays
the default: one message per sample, units in its schema, readable by any JSON tool. The loop
never waits for it (a full queue drops and counts messages). A run that fails after the log was
created still finishes the log, with a fault event, and exits with status 1.

--identify runs the identification experiment on the task: once the first FTRACK has tracked for
--identify-settle s, a maximum-length PRBS of +-amplitude (--identify-amplitude, mm) is added to
its normal command for --identify-for s, checked first against the guard (no lift-off, the force
limit, the deviation limit, the step MAXSP allows per tick); the log's /controller u holds the
applied command and 'excitation' events mark the window, for forcectl identify.";

const RUN_AFTER_LONG_HELP: &str = "\
Examples:
  forcectl run models/programs/deburring.rrl
      Fig. 8 on the RIKO-like deburring cell, as fast as possible
  forcectl run models/programs/deburring.rrl --mcap deburr.mcap --realtime
      the same at its 10 ms period against the wall clock, logged
  forcectl run models/programs/polishing.rrl --robot models/ur3 --mcap polish.mcap
      Pérez-Ubeda et al.'s polishing task on the UR3: 5 N, then 10 N, logged
  forcectl run my.rrl --signal 0=12.5
      input 0 goes high 12.5 s into the run (for UNTIL SIG 0)
  forcectl run hold.rrl --mcap run.mcap --identify && forcectl identify run.mcap
      10 s of PRBS on a hold's normal command, then its plant and gains from the log";

/// Arguments of `forcectl run`.
#[derive(Debug, clap::Args)]
pub(crate) struct RunArgs {
    /// The RRL program.
    #[arg(value_name = "PROGRAM.rrl")]
    pub(crate) program: PathBuf,
    /// The robot model: a path without extension (models/riko106) or the .urdf.
    #[arg(long, value_name = "PATH", default_value = "models/riko106")]
    pub(crate) robot: PathBuf,
    /// Write the run as an MCAP log; its folder must exist.
    #[arg(long, value_name = "FILE.mcap")]
    pub(crate) mcap: Option<PathBuf>,
    /// Encoding of the --mcap log: json (forcectl's schemas, one message per sample) or ros2
    /// (a ROS 2 bag: standard messages, CDR).
    #[arg(long, value_enum, default_value = "json", value_name = "FORMAT")]
    pub(crate) log_format: LogFormatArg,
    /// Keep the main period against the wall clock (sleep to each deadline; overruns reported).
    #[arg(long)]
    pub(crate) realtime: bool,
    /// Speed of the approach to contact along the FTRACK's normal, mm/s (at most MAXSP)
    /// [default: the cell's, 10 on riko106, 3 on ur3].
    #[arg(long, value_name = "MM/S", value_parser = positive, allow_negative_numbers = true)]
    pub(crate) approach_speed: Option<f64>,
    /// Raise digital input N at SECONDS of simulated time (repeatable).
    #[arg(long, value_name = "N=SECONDS", value_parser = commands::run::parse_signal)]
    pub(crate) signal: Vec<(u8, f64)>,
    /// Longest FTRACK, s of simulated time.
    #[arg(long, value_name = "S", default_value_t = 120.0, value_parser = positive, allow_negative_numbers = true)]
    pub(crate) time_limit: f64,
    /// Seed of the simulated sensor's noise.
    #[arg(long, default_value_t = 1)]
    pub(crate) seed: u64,
    /// The identification experiment (--identify and its settings).
    #[command(flatten)]
    pub(crate) excitation: commands::excitation::ExcitationArgs,
}

/// The plant of `forcectl identify --simulate`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub(crate) enum SimulateArg {
    /// The printed G(z) of Nemec & Zlajpah 1994 at 350 N/rad: 30 N held at 0.06 rad/N, settled
    /// 25 s, then a PRBS of +-1 rad.
    Printed,
    /// The joint of Nemec & Zlajpah 1994 under the split timing (20 ms loop delay) at 350 N/rad:
    /// 30 N held at 1e-3 rad/N, then a PRBS of +-0.01 rad.
    Joint,
}

/// Arguments of `forcectl identify`.
#[derive(Debug, clap::Args)]
pub(crate) struct IdentifyArgs {
    /// The MCAP log to identify from (with --simulate: to write first).
    #[arg(value_name = "LOG.mcap")]
    pub(crate) log: PathBuf,
    /// Make the run in the simulator first and write it to LOG.mcap.
    #[arg(long, value_enum)]
    pub(crate) simulate: Option<SimulateArg>,
    /// PRBS amplitude of --simulate, rad [default: 1 on printed, 0.01 on joint].
    #[arg(long, value_name = "RAD", value_parser = positive, allow_negative_numbers = true)]
    pub(crate) amplitude: Option<f64>,
    /// Length of the excitation of --simulate, s [default: 10.23, one PRBS period of order 10].
    #[arg(long, value_name = "S", value_parser = positive, allow_negative_numbers = true)]
    pub(crate) duration: Option<f64>,
    /// Force held during the excitation of --simulate, N [default: 30].
    #[arg(long, value_name = "N", value_parser = positive, allow_negative_numbers = true)]
    pub(crate) force: Option<f64>,
    /// Seed of the simulated sensor's noise.
    #[arg(long, default_value_t = 1)]
    pub(crate) seed: u64,
    /// The axis of the force task [default: the one whose command varies most].
    #[arg(long, value_name = "N")]
    pub(crate) axis: Option<usize>,
    /// Largest order na = nb tried (1 to 8).
    #[arg(long, value_name = "N", default_value_t = 4, value_parser = clap::value_parser!(u64).range(1..=8))]
    pub(crate) max_order: u64,
    /// Largest delay tried, samples (1 to 50).
    #[arg(long, value_name = "N", default_value_t = 10, value_parser = clap::value_parser!(u64).range(1..=50))]
    pub(crate) max_delay: u64,
    /// Samples with |force| at or below this are out of contact, N.
    #[arg(long, value_name = "N", default_value_t = 0.5, value_parser = non_negative, allow_negative_numbers = true)]
    pub(crate) contact_force: f64,
    /// Plain ARX least squares instead of the output-error refinement.
    #[arg(long)]
    pub(crate) arx: bool,
    /// Zero xi of the PI law of eq. 9 for the design, in [0, 1].
    #[arg(long, value_name = "X", default_value_t = 0.997, value_parser = unit_interval, allow_negative_numbers = true)]
    pub(crate) xi: f64,
    /// Damping ratio of the dominant pair for the design gain, in (0, 1).
    #[arg(long, value_name = "Z", default_value_t = 0.5, value_parser = open_unit_interval, allow_negative_numbers = true)]
    pub(crate) zeta: f64,
    /// Write the identified model as TOML.
    #[arg(long, value_name = "FILE.toml")]
    pub(crate) model: Option<PathBuf>,
    /// Draw measured against predicted force on the held-out part as SVG.
    #[arg(long, value_name = "FILE.svg")]
    pub(crate) plot: Option<PathBuf>,
}

/// Arguments of `forcectl design`.
#[derive(Debug, clap::Args)]
pub(crate) struct DesignArgs {
    /// The plant: Nemec & Zlajpah's printed G(z), or the joint model built from the parameter table.
    #[arg(long, value_enum, default_value = "printed")]
    pub(crate) plant: PlantArg,
    /// Sensor + environment stiffness K_se, N/rad (> 0).
    #[arg(long, value_name = "N/rad", default_value_t = 350.0, value_parser = positive, allow_negative_numbers = true)]
    pub(crate) kse: f64,
    /// Zero xi of the PI law of eq. 9, in [0, 1] (0: pure integrator; 1: proportional).
    #[arg(long, value_name = "X", default_value_t = 0.997, value_parser = unit_interval, allow_negative_numbers = true)]
    pub(crate) xi: f64,
    /// Loop delay, ms, a multiple of the 10 ms sampling time. Joint: the delay of the split
    /// timing [default: 20]. Printed: delay added to G(z), which has its own sample already
    /// [default: 0].
    #[arg(long, value_name = "MS", value_parser = non_negative, allow_negative_numbers = true)]
    pub(crate) delay_ms: Option<f64>,
    /// Damping ratio of the dominant pair for the design gain, in (0, 1).
    #[arg(long, value_name = "Z", default_value_t = 0.5, value_parser = open_unit_interval, allow_negative_numbers = true)]
    pub(crate) zeta: f64,
    /// Design on an identified model (the TOML of forcectl identify --model) instead of --plant;
    /// its gain already contains the stiffness, so --kse is not used.
    #[arg(long, value_name = "FILE.toml", conflicts_with_all = ["plant", "feedforward", "delay_ms", "kse"])]
    pub(crate) model: Option<PathBuf>,
    /// Velocity feed-forward of the joint model (only with --plant joint) [default: ideal].
    #[arg(long, value_enum)]
    pub(crate) feedforward: Option<FeedForwardArg>,
    /// Write the root locus as CSV: one row per gain and closed-loop pole (gain in rad/N,
    /// branch, real and imaginary part, modulus, damping ratio).
    #[arg(long, value_name = "FILE")]
    pub(crate) csv: Option<PathBuf>,
    /// Draw the root locus as SVG: unit circle, branches, open-loop poles (x) and zeros (o),
    /// the poles at the critical gain and at the design gain.
    #[arg(long, value_name = "FILE.svg")]
    pub(crate) plot: Option<PathBuf>,
}

/// Arguments of `forcectl reproduce`.
#[derive(Debug, clap::Args)]
pub(crate) struct ReproduceArgs {
    /// Output folder; its parent must exist. Replaced as a whole when the run succeeds.
    #[arg(long, value_name = "DIR", default_value = "out")]
    pub(crate) out: PathBuf,
}

fn number(s: &str) -> Result<f64, String> {
    let v: f64 = s.trim().parse().map_err(|_| format!("'{s}' is not a number"))?;
    if v.is_finite() { Ok(v) } else { Err(format!("{s} is not a finite number")) }
}

fn positive(s: &str) -> Result<f64, String> {
    let v = number(s)?;
    if v > 0.0 { Ok(v) } else { Err(format!("must be > 0, got {v}")) }
}

fn non_negative(s: &str) -> Result<f64, String> {
    let v = number(s)?;
    if v >= 0.0 { Ok(v) } else { Err(format!("must be >= 0, got {v}")) }
}

fn unit_interval(s: &str) -> Result<f64, String> {
    let v = number(s)?;
    if (0.0..=1.0).contains(&v) { Ok(v) } else { Err(format!("must be in [0, 1], got {v}")) }
}

fn open_unit_interval(s: &str) -> Result<f64, String> {
    let v = number(s)?;
    if v > 0.0 && v < 1.0 { Ok(v) } else { Err(format!("must be in (0, 1), got {v}")) }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result: Result<(), CliError> = match cli.command {
        Command::Design(args) => commands::design::run(&args),
        Command::Reproduce(args) => commands::reproduce::run(&args),
        Command::Identify(args) => commands::identify::run(&args),
        Command::Run(args) => commands::run::run(&args),
        Command::Drive(args) => commands::drive::run(&args),
        Command::Emulate(args) => commands::emulate::run(&args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
