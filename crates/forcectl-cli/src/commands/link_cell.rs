//! The pieces `forcectl drive` and `forcectl emulate` share: a robot behind
//! a link as the interpreter's [`Robot`], a simulated cell as the
//! emulator's [`SimRobot`], and the cells by model name.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use forcectl_cli::program::cells::{
    DEBURR_APPROACH_SPEED, POLISH_APPROACH_SPEED, PolishCell, PolishCellConfig, deburr_run_config, deburr_spec,
    polish_run_config, polish_spec,
};
use forcectl_cli::program::{CellSpec, Robot, RunConfig};
use forcectl_link::emulate::{SimRobot, SimState};
use forcectl_link::link::{Fault, Interface, Link};
use forcectl_model::IkError;
use forcectl_sim::robot::split::Snapshot;
use forcectl_sim::scenario::deburr::{DeburrCell, DeburrConfig, riko_arm, wrist_sensor};
use forcectl_sim::scenario::ur3::Ur3;
use nalgebra::{Isometry3, SVector};

use crate::error::CliError;

/// The simulated cells, by `--model`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub(crate) enum Model {
    /// Nemec & Zlajpah's deburring cell (Nemec & Zlajpah 1994, §4): the RIKO-like arm, a three-channel
    /// wrist sensor, the edge with a bump; any period (the main CPU's period is the link's).
    Riko,
    /// Pérez-Ubeda et al.'s polishing cell (Pérez-Ubeda et al. 2020, §5.3): the UR3 with elastic joints at
    /// 8 ms, the six-axis HEX-EB165, the tilted plate with the pad.
    Ur3,
}

/// The deburring cell's configuration at `period_ns` (Nemec & Zlajpah's split timing
/// with that main period).
pub(crate) fn deburr_config(period_ns: u64) -> DeburrConfig {
    let mut cfg = DeburrConfig { sensor: wrist_sensor(1), ..DeburrConfig::default() };
    cfg.timing.main_period_ns = period_ns;
    cfg
}

/// The polishing cell's period, ns.
pub(crate) const UR3_PERIOD_NS: u64 = 8_000_000;

fn cell_error(e: impl std::fmt::Display) -> CliError {
    CliError::Usage(format!("the simulated cell: {e}"))
}

/// A cell of `model` at `period_ns`.
pub(crate) enum Cell {
    /// The deburring cell.
    Riko(Box<DeburrCell>),
    /// The polishing cell.
    Ur3(Box<PolishCell>),
}

impl Cell {
    pub(crate) fn new(model: Model, period_ns: u64) -> Result<(Self, Spec), CliError> {
        match model {
            Model::Riko => {
                let arm = riko_arm().map_err(cell_error)?;
                let cell = DeburrCell::new(&arm, &deburr_config(period_ns)).map_err(cell_error)?;
                let spec = deburr_spec(&cell, &arm);
                let tuning = deburr_run_config(&cell, &arm, DEBURR_APPROACH_SPEED)?;
                Ok((Cell::Riko(Box::new(cell)), Spec::Riko(spec, tuning)))
            }
            Model::Ur3 => {
                if period_ns != UR3_PERIOD_NS {
                    return Err(CliError::Usage(format!(
                        "the UR3 cell runs at 8 ms, not {} ms: give --period-ms 8 (EGM's \\SampleRate:=8)",
                        period_ns as f64 * 1e-6
                    )));
                }
                let ur3 = Ur3::load().map_err(cell_error)?;
                let cell = PolishCell::new(&ur3, &PolishCellConfig::default()).map_err(cell_error)?;
                let spec = polish_spec(&cell, &ur3.arm);
                let tuning = polish_run_config(&cell, POLISH_APPROACH_SPEED);
                Ok((Cell::Ur3(Box::new(cell)), Spec::Ur3(spec, tuning)))
            }
        }
    }
}

/// The arm of `model`'s cell, from its URDF in `models/` (built into the
/// program), flange at the tip.
pub(crate) fn arm_chain(model: Model) -> Result<forcectl_model::Chain<f64, 6>, CliError> {
    Ok(match model {
        Model::Riko => riko_arm().map_err(cell_error)?.chain,
        Model::Ur3 => Ur3::load().map_err(cell_error)?.arm.chain,
    })
}

/// What the controller knows of a cell.
pub(crate) enum Spec {
    /// Three channels.
    Riko(CellSpec<3>, RunConfig),
    /// Six channels.
    Ur3(CellSpec<6>, RunConfig),
}

/// A [`Robot`] cell as the emulator's robot: channels into the first `M`
/// of six, inputs 0 to 15.
pub(crate) struct Sim<R, const M: usize> {
    pub(crate) cell: R,
}

impl<R: Robot<M>, const M: usize> SimRobot for Sim<R, M> {
    fn step(&mut self) -> SimState {
        let s = self.cell.snapshot();
        let mut channels = [0.0; 6];
        for (c, v) in channels.iter_mut().zip(s.channels.iter()) {
            *c = *v;
        }
        let inputs = (0..16u8).fold(0u64, |m, n| m | (u64::from(self.cell.input(n)) << n));
        SimState { flange: s.flange, joints: std::array::from_fn(|i| s.joints[i]), channels, inputs }
    }

    fn command(&mut self, flange: &Isometry3<f64>) {
        // An unreachable pose: the robot holds its last set-point.
        let _ = self.cell.command(flange);
    }
}

/// A robot behind a [`Link`] as the interpreter's [`Robot`]:
/// [`snapshot`](Robot::snapshot) waits (bounded by the link's silence
/// limit) for the robot's next packet and the newest sensor sample;
/// [`command`](Robot::command) sends the flange pose as the interface's
/// correction. The first fault is kept ([`LinkRobot::fault`]); from then on
/// the robot is not answered and the snapshot repeats.
pub(crate) struct LinkRobot<I, const M: usize> {
    pub(crate) link: Link<I>,
    period_ns: u64,
    last: Snapshot<M>,
    inputs: u64,
    dry_run: bool,
    interrupt: Arc<AtomicBool>,
    /// The first fault.
    pub(crate) fault: Option<Fault>,
}

impl<I: Interface, const M: usize> LinkRobot<I, M> {
    pub(crate) fn new(link: Link<I>, dry_run: bool, interrupt: Arc<AtomicBool>) -> Self {
        let period_ns = link.config().period.as_nanos() as u64;
        Self {
            link,
            period_ns,
            last: Snapshot {
                time_ns: 0,
                sampled_ns: 0,
                joints: SVector::zeros(),
                flange: Isometry3::identity(),
                channels: SVector::zeros(),
            },
            inputs: 0,
            dry_run,
            interrupt,
            fault: None,
        }
    }
}

impl<I: Interface, const M: usize> Robot<M> for LinkRobot<I, M> {
    fn period_ns(&self) -> u64 {
        self.period_ns
    }

    fn snapshot(&mut self) -> Snapshot<M> {
        if self.fault.is_none() && self.interrupt.load(Ordering::Relaxed) {
            self.fault = Some(Fault::Interrupted);
        }
        if self.fault.is_some() {
            return self.last;
        }
        match self.link.receive() {
            Ok(c) => {
                let t = c.index * self.period_ns;
                self.last = Snapshot {
                    time_ns: t,
                    sampled_ns: t,
                    joints: SVector::from(c.state.joints),
                    flange: c.state.flange,
                    channels: SVector::from_fn(|i, _| c.wrench[i]),
                };
                self.inputs = c.state.inputs;
            }
            Err(f) => self.fault = Some(f),
        }
        self.last
    }

    fn command(&mut self, flange: &Isometry3<f64>) -> Result<(), IkError> {
        if self.fault.is_none() {
            let r = if self.dry_run { self.link.hold() } else { self.link.answer(flange) };
            if let Err(f) = r {
                self.fault = Some(f);
            }
        }
        Ok(())
    }

    fn input(&self, n: u8) -> bool {
        n < 64 && (self.inputs >> n) & 1 == 1
    }

    /// No truth on a real cell: CALIBRATE FS's spread check refuses a
    /// calibration in contact or in motion.
    fn touching(&self) -> bool {
        false
    }

    /// The measured joints (the robot's own set-points are not sent).
    fn joint_setpoint(&self) -> SVector<f64, 6> {
        self.last.joints
    }
}
