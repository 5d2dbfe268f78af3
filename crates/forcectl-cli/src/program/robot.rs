//! What the interpreter needs of a robot and knows of its cell: the main
//! CPU's inputs and command once per main tick ([`Robot`]), where its log
//! messages go ([`Logger`]), and the cell's poses, signals and limits
//! ([`CellSpec`]).

use forcectl_log::LogMessage;
use forcectl_model::IkError;
use forcectl_sim::robot::split::Snapshot;
use nalgebra::{Isometry3, SVector};

use super::check::CellInfo;

/// What the interpreter needs of a robot: the main CPU's inputs and its
/// command, once per main tick, and the cell's digital inputs.
pub trait Robot<const M: usize> {
    /// The main period, ns.
    fn period_ns(&self) -> u64;
    /// Advances the robot to the next main tick; the main CPU's inputs.
    fn snapshot(&mut self) -> Snapshot<M>;
    /// The main tick's flange pose (base frame). An unreachable pose is an
    /// error; the robot then holds its last set-point.
    fn command(&mut self, flange: &Isometry3<f64>) -> Result<(), IkError>;
    /// Digital input `n`.
    fn input(&self, n: u8) -> bool;
    /// Whether the tool touches the workpiece (the simulator's truth; on a
    /// real cell, the check CALIBRATE FS would make against the cell's
    /// model of where the workpiece is).
    fn touching(&self) -> bool;
    /// The joint set-point last handed to the robot's servo, rad (for logs).
    fn joint_setpoint(&self) -> SVector<f64, 6>;
}

/// Where the interpreter's log messages go; [`Interpreter::tick`](super::Interpreter::tick) calls it
/// a few times per tick and it must not block.
pub trait Logger {
    /// One message stamped `time_ns`.
    fn log(&mut self, time_ns: u64, msg: LogMessage);
}

/// A logger that drops everything.
#[derive(Clone, Copy, Debug, Default)]
pub struct NullLogger;

impl Logger for NullLogger {
    fn log(&mut self, _: u64, _: LogMessage) {}
}

/// What the controller knows of the robot and its cell.
#[derive(Clone, Debug, PartialEq)]
pub struct CellSpec<const M: usize> {
    /// The robot's name.
    pub robot: String,
    /// The cell's name.
    pub cell: String,
    /// The tool before any TCP statement (the robot's parameter file).
    pub default_tool: Isometry3<f64>,
    /// The home pose of the flange (HOME moves the active TCP to
    /// `home · tool`).
    pub home: Isometry3<f64>,
    /// The taught locations: tool poses in the base frame.
    pub locations: Vec<(u16, Isometry3<f64>)>,
    /// The digital inputs something raises.
    pub signals: Vec<u8>,
    /// Force limit of the guard and the checker, N.
    pub max_force: f64,
    /// Torque limit, N m.
    pub max_torque: f64,
    /// The sensor's range per channel (a larger reading is a sensor fault).
    pub sensor_range: SVector<f64, M>,
    /// Largest spread of a channel during CALIBRATE FS (noise, not contact).
    pub calibration_spread: SVector<f64, M>,
}

impl<const M: usize> CellSpec<M> {
    /// What the checker needs.
    pub fn info(&self) -> CellInfo {
        CellInfo {
            robot: self.robot.clone(),
            cell: self.cell.clone(),
            channels: M,
            locations: self.locations.iter().map(|(n, _)| *n).collect(),
            signals: self.signals.clone(),
            max_force: self.max_force,
            max_torque: self.max_torque,
        }
    }
}
