//! The robot's side of the controller split: its own motion loop, which the
//! force controller only sends commands to (Pérez-Ubeda et al. 2020 §3–4), and the work cell
//! that runs it on the elastic arm against the workpiece.
//!
//! - [`InnerLoop`]: absolute position, incremental position or velocity
//!   commands, each by Jacobian inverse or Jacobian transpose (Pérez-Ubeda et al. 2020
//!   Fig. 1–2, eq. 37, 39, 55, 57), at the robot's period;
//! - [`Workcell`]: arm + motion loop + force sensor + environment, one robot
//!   period at a time;
//! - [`split::SplitArm`]: the main CPU/axis CPU split of Nemec & Zlajpah
//!   1994 §3 around a work cell, and [`riko::RikoServo`], the RIKO-like
//!   arm's axis servo.

pub mod cell;
pub mod inner;
pub mod models;
pub mod riko;
pub mod split;
pub mod ur3;

pub use cell::Workcell;
pub use inner::{
    Command, Encoder, Encoders, InnerLoop, InnerLoopConfig, Mapping, Mode, UR3_CARTESIAN_DAMPING,
    UR3_CARTESIAN_STIFFNESS, UR3_JOINT_GAIN_PER_STIFFNESS, UR3_PERIOD_NS, compose,
};
