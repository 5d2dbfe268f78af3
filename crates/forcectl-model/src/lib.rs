//! # forcectl-model — robots as fixed-size chains, and the files they come from
//!
//! A robot arm here is a serial [`Chain<T, N>`]: `N` movable joints (revolute
//! or prismatic), each with its origin, axis and limits, the mass, centre of
//! mass and inertia of the body it carries, and a tool centre point (TCP).
//! The chain computes forward kinematics (an isometry), the geometric
//! Jacobian (6×N, linear rows then angular rows, base frame, at the TCP), its
//! derivative, and the joint-space inertia matrix `M(q)`. The
//! [`stiffness`] module maps joint stiffness to Cartesian stiffness at a pose
//! (Pérez-Ubeda et al. 2020 §4.1, eq. 12, 14, 20, 24, 32; Nemec & Zlajpah 1994 eq. 13) and [`ik`] solves the
//! inverse kinematics numerically.
//!
//! Dimensions used throughout: `N` is the number of movable joints; Cartesian
//! quantities have 6 rows, `[x y z | rx ry rz]`, translation first. Units: m,
//! rad, kg, kg m², N, N m, s. Vectors are expressed in the base frame unless a
//! doc comment says otherwise.
//!
//! ## Features
//!
//! - without features the crate is `#![no_std]` and allocates nothing: the
//!   chain, kinematics, inverse kinematics and stiffness maps build for a
//!   Cortex-M4F (`thumbv7em-none-eabihf`) and are generic over the scalar
//!   (`f32` or `f64`; any `nalgebra::RealField + Copy`);
//! - `std` (default) adds the loaders: [`urdf`] (URDF through `urdf-rs`,
//!   into a `Chain<f64, N>`), [`params`] (TOML parameter files) and
//!   [`load_arm`], with a [`ModelError`] that names the file, the element and
//!   the value at fault.
//!
//! This crate does not depend on the `forcectl` core, so the core may depend
//! on it.
//!
//! ```
//! # #[cfg(feature = "std")] {
//! let arm = forcectl_model::load_arm::<6>(
//!     concat!(env!("CARGO_MANIFEST_DIR"), "/../../models/ur3.urdf"),
//!     concat!(env!("CARGO_MANIFEST_DIR"), "/../../models/ur3.toml"),
//!     "base_link",
//!     "tool0",
//! )
//! .unwrap();
//! let q = nalgebra::SVector::<f64, 6>::zeros();
//! // At q = 0 the UR3 is stretched out along -x: x = a2 + a3, y = -(d4 + d6).
//! let flange = arm.chain.fk_tip(&q);
//! assert!((flange.translation.x - (-0.24365 - 0.21325)).abs() < 1e-12);
//! assert!((flange.translation.y - (-(0.11235 + 0.0819))).abs() < 1e-12);
//! # }
//! ```

#![cfg_attr(not(feature = "std"), no_std)]
#![forbid(unsafe_code)]

pub mod chain;
pub mod ik;
pub mod stiffness;

#[cfg(feature = "std")]
mod arm;
#[cfg(feature = "std")]
mod error;
#[cfg(feature = "std")]
pub mod params;
#[cfg(feature = "std")]
pub mod urdf;

pub use chain::{Chain, ChainError, ChainRule, Frames, Joint, JointKind, Limits, LinkInertia};
pub use ik::{IkConfig, IkError, pose_error};

#[cfg(feature = "std")]
pub use arm::{Arm, ModelFile, ModelText, arm_from_str, load_arm};
#[cfg(feature = "std")]
pub use error::ModelError;
#[cfg(feature = "std")]
pub use params::{ArmParams, DriveParams, Riko106Joint};
#[cfg(feature = "std")]
pub use urdf::UrdfChain;

/// `x` converted to the scalar `T` (rounded to nearest for `f32`).
#[inline(always)]
fn c<T: nalgebra::RealField>(x: f64) -> T {
    nalgebra::convert(x)
}
