//! # forcectl-rapier — the arms, tools and workpieces as a rapier world
//!
//! A second, independent physics for the simulator: the UR3 and the RIKO 106
//! of `models/` as [rapier](https://rapier.rs) multibodies with elastic
//! joints ([`RapierArm`]), the tool and the workpieces as colliders, and the
//! F/T sensor reading the solver's contact impulses. The arm implements
//! [`forcectl_sim::plant::ArmPlant`], so it takes
//! [`ElasticArm`](forcectl_sim::plant::ElasticArm)'s place in a
//! [`Workcell`](forcectl_sim::robot::Workcell) under the same inner loops,
//! sensor model and environment. `README.md` has the cross-check against the
//! hand-written plants.
//!
//! A crate of its own: rapier is a large dependency and the core and the
//! default workspace members do not compile it.

pub mod arm;

pub use arm::{ContactModel, RapierArm, RapierArmConfig, WorkpieceCollider, rapier_contact_for};
