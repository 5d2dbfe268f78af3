//! # forcectl-sim — plants, contact and split-CPU timing for forcectl
//!
//! The simulator that the force controller is checked against before it
//! touches a robot. `std`, `f64`.
//!
//! - [`plant`]: [`TfPlant`](plant::TfPlant) (any discrete `G(z)`, Nemec & Zlajpah's
//!   reduced one by default) and [`JointPlant`](plant::JointPlant) (Nemec & Zlajpah's
//!   continuous joint, Fig. 1 and eq. 5–8, at a fine step);
//! - [`plant::ElasticArm`]: Pérez-Ubeda et al.'s elastic-joint arm (eq. 1–2) at a fine
//!   step, link and motor encoders;
//! - [`robot`]: the robot's own motion loop (absolute, incremental,
//!   velocity; Jacobian inverse or transpose; Pérez-Ubeda et al. 2020 §4) and the work cell
//!   that runs it against the workpiece;
//! - [`env`](mod@env): the unilateral contact spring (Nemec & Zlajpah 1994 eq. 4), the analog
//!   anti-alias filter, and the 3-D tool/workpiece contact
//!   ([`env::geometry`]: parry geometry, materials, pad, friction);
//! - [`sensor`]: the six-axis force sensor (sampling, noise, resolution,
//!   bias, tool weight, cross-coupling, range);
//! - [`scheduler`]: the fine plant step, the 1.6 ms axis CPU and the 10 ms
//!   main CPU (Nemec & Zlajpah 1994 §3) on integer nanoseconds;
//! - [`design`]: discrete root-locus design of the force loop (Nemec & Zlajpah 1994 §2.1,
//!   Fig. 2): characteristic polynomial, poles, critical gain, gain for a
//!   damping ratio, ZOH discretisation of the joint model;
//! - [`trace`] and [`metrics`]: recorded signals and step-response metrics;
//! - [`scenario`]: experiments that run the core's laws and timing against
//!   the plants and return a trace and metrics (the force step of Nemec & Zlajpah 1994 eq. 9).
//!
//! Units: positions in rad (joint), forces in N (Nemec & Zlajpah's joint forces,
//! with `K_se` in N/rad), times in s, or in integer ns where they are
//! configuration of the timing.

pub mod design;
pub mod env;
pub mod identify;
pub mod metrics;
pub mod plant;
pub mod robot;
pub mod scenario;
pub mod scheduler;
pub mod sensor;
pub mod sweep;
pub mod trace;

/// The workspace README's Rust examples, compiled and run as doctests.
#[cfg(doctest)]
#[doc = include_str!("../../../README.md")]
pub struct ReadmeDoctests;
