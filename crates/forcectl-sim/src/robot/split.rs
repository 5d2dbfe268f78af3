//! The robot side of Nemec & Zlajpah 1994's split controller (§3, Fig. 7)
//! around a [`Workcell`]: the main CPU every 10 ms hands a flange pose to the
//! robot's kinematic transformation (eq. 3: inverse kinematics into joint
//! set-points), which passes through the core's [`AxisLink`] (one main tick
//! of exchange delay and the cubic interpolation: 20 ms of loop delay) to
//! the axis CPU every 1.6 ms.
//!
//! # Timing inside one main period
//!
//! The plant advances in axis periods. The main tick at `t_m` reads the
//! encoders and the sensor as the axis CPU last saw them, at the last axis
//! tick `t_a ≤ t_m` (what the axis CPU writes into the shared memory), so
//! its inputs are up to one axis period (1.6 ms) old; its set-point enters
//! the exchange at `t_m`. When the two coincide (every 40 ms) the main CPU
//! runs first, as in the [scheduler](crate::scheduler).

use forcectl::timing::{AxisLink, AxisLinkConfig, KnotVelocity, SetPoint, TimingConfig};
use forcectl::validate::Check;
use forcectl::{ConfigError, Rule};
use forcectl_model::{IkConfig, IkError};
use nalgebra::{Isometry3, SMatrix, SVector};

use crate::env::geometry::Environment;
use crate::robot::{Command, Workcell};

const CHECK: Check = Check::new("SplitArm");

/// Capacity of the set-point exchange of [`SplitArm`] (main ticks).
pub const LINK_CAPACITY: usize = 4;

/// What the main CPU reads at a main tick.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Snapshot<const M: usize> {
    /// The main tick's time, ns.
    pub time_ns: u64,
    /// When the inputs were sampled (the last axis tick), ns.
    pub sampled_ns: u64,
    /// Encoder positions, rad (the side the servo feeds back).
    pub joints: SVector<f64, 6>,
    /// The flange pose of the encoder positions (forward kinematics).
    pub flange: Isometry3<f64>,
    /// The A/D channels of the force sensor.
    pub channels: SVector<f64, M>,
}

/// The robot side of Nemec & Zlajpah's split controller around a [`Workcell`] (see
/// the [module docs](self)): [`SplitArm::snapshot`] advances the plant to
/// the next main tick and returns what the main CPU reads;
/// [`SplitArm::command`] takes the main tick's flange pose, turns it into
/// joint set-points (Nemec & Zlajpah 1994 eq. 3) and hands them to the axis CPU. Call the
/// two alternately.
#[derive(Debug)]
pub struct SplitArm<E, const M: usize> {
    cell: Workcell<E, 6>,
    link: AxisLink<f64, 6, LINK_CAPACITY>,
    timing: TimingConfig,
    wiring: SMatrix<f64, M, 6>,
    ik: IkConfig<f64>,
    setpoint: SVector<f64, 6>,
    next_main_ns: u64,
    next_axis_ns: u64,
    /// The axis set-point evaluated at the last axis tick before a main
    /// tick that falls inside its period (run after the main tick).
    pending: Option<SetPoint<f64, 6>>,
    /// Whether the plant is at the current main tick (snapshot taken).
    at_main: bool,
}

/// Iterations of the per-tick inverse kinematics (from the last set-point,
/// a few suffice); tolerances 1 nm and 1 nrad.
const IK_ITERATIONS: usize = 20;

impl<E: Environment, const M: usize> SplitArm<E, M> {
    /// Puts `cell`'s arm at rest at `q0` at time 0, the exchange at rest
    /// there. Errors: the timing (`TimingConfig`), or an axis period that is
    /// not the cell's loop period (field `axis_period_ns`).
    pub fn new(
        mut cell: Workcell<E, 6>,
        timing: TimingConfig,
        wiring: SMatrix<f64, M, 6>,
        q0: &SVector<f64, 6>,
    ) -> Result<Self, ConfigError> {
        if cell.inner().config().period_ns != timing.axis_period_ns {
            return Err(CHECK.error(
                "axis_period_ns",
                timing.axis_period_ns as f64,
                Rule::Within(forcectl::Interval::closed(
                    cell.inner().config().period_ns as f64,
                    cell.inner().config().period_ns as f64,
                )),
            ));
        }
        let mut link = AxisLink::new(AxisLinkConfig { timing, velocity: KnotVelocity::Backward1 })?;
        link.reset(0, q0);
        cell.arm_mut().rest_at(q0);
        cell.sense();
        let ik = IkConfig {
            position_tolerance: 1e-9,
            rotation_tolerance: 1e-9,
            max_iterations: IK_ITERATIONS,
            ..IkConfig::default()
        };
        Ok(Self {
            cell,
            link,
            timing,
            wiring,
            ik,
            setpoint: *q0,
            next_main_ns: 0,
            next_axis_ns: 0,
            pending: None,
            at_main: false,
        })
    }

    /// Puts the arm at rest at `q0` again with the clock at 0 (the
    /// exchange at rest there).
    pub fn restart(&mut self, q0: &SVector<f64, 6>) {
        self.cell.arm_mut().rest_at(q0);
        self.cell.sense();
        self.link.reset(0, q0);
        self.setpoint = *q0;
        (self.next_main_ns, self.next_axis_ns, self.pending, self.at_main) = (0, 0, None, false);
    }

    /// The work cell (the simulated truth: arm state, true wrench).
    pub fn cell(&self) -> &Workcell<E, 6> {
        &self.cell
    }

    /// The work cell, to change the environment.
    pub fn cell_mut(&mut self) -> &mut Workcell<E, 6> {
        &mut self.cell
    }

    /// The timing.
    pub fn timing(&self) -> &TimingConfig {
        &self.timing
    }

    /// The last joint set-point handed to the axis CPU, rad.
    pub fn setpoint(&self) -> &SVector<f64, 6> {
        &self.setpoint
    }

    /// The time of the next main tick (the current one after a snapshot), ns.
    pub fn main_time_ns(&self) -> u64 {
        self.next_main_ns
    }

    /// Advances the plant to the next main tick and returns the main CPU's
    /// inputs. Calling it again before [`SplitArm::command`] returns the same.
    pub fn snapshot(&mut self) -> Snapshot<M> {
        if !self.at_main {
            let (t_m, t_ax) = (self.next_main_ns, self.timing.axis_period_ns);
            loop {
                let t_a = self.next_axis_ns;
                if t_a >= t_m {
                    break; // a common instant: the main CPU first
                }
                let sp = self.link.axis_tick(t_a);
                if t_a + t_ax > t_m {
                    self.pending = Some(sp); // the main tick falls inside this axis period
                    break;
                }
                self.axis_period(&sp);
            }
            self.at_main = true;
        }
        let enc = crate::robot::Encoders::of(self.cell.arm(), self.cell.inner().config().encoder);
        let flange = self.cell.arm().chain().fk(&enc.position);
        Snapshot {
            time_ns: self.next_main_ns,
            sampled_ns: self.next_axis_ns,
            joints: enc.position,
            flange,
            channels: self.wiring * self.cell.reading(),
        }
    }

    /// The main tick's command: the flange pose, turned into joint
    /// set-points by the inverse kinematics from the last set-point and
    /// handed to the exchange; then the plant runs on. If the pose has no
    /// solution the last set-point is handed over again and the error
    /// returned.
    pub fn command(&mut self, flange: &Isometry3<f64>) -> Result<(), IkError> {
        let solved = self.cell.arm().chain().inverse_kinematics(flange, &self.setpoint, &self.ik);
        if let Ok(q) = solved {
            self.setpoint = q;
        }
        self.hand_over();
        solved.map(|_| ())
    }

    /// The main tick hands over the last set-point again (no new command).
    pub fn hold(&mut self) {
        self.hand_over();
    }

    fn hand_over(&mut self) {
        if !self.at_main {
            self.snapshot();
        }
        self.link.main_tick(self.next_main_ns, &SetPoint::at_rest(self.setpoint));
        self.next_main_ns += self.timing.main_period_ns;
        self.at_main = false;
        if let Some(sp) = self.pending.take() {
            self.axis_period(&sp);
        }
    }

    fn axis_period(&mut self, sp: &SetPoint<f64, 6>) {
        let target = self.cell.arm().chain().fk(&sp.position);
        self.cell.period(&Command::Pose(target));
        self.next_axis_ns += self.timing.axis_period_ns;
    }
}
