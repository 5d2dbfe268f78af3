//! The UR3 of Pérez-Ubeda et al. 2020 §5 as the simulator uses it: the model files, the
//! tool-down polishing pose and its inverse kinematics.

use std::f64::consts::PI;

use forcectl_model::{Arm, IkConfig, IkError, ModelError};
use nalgebra::{Isometry3, SVector, Translation3, UnitQuaternion};

/// The polishing stroke's fixed coordinates: the TCP at x = −0.30 m,
/// z = 0.10 m, tool pointing down, moving along y (the pose of the model
/// crate's stiffness test and of `models/README.md`).
pub const STROKE_X: f64 = -0.30;
/// See [`STROKE_X`].
pub const STROKE_Z: f64 = 0.10;

/// A joint position near the stroke's middle, to seed the inverse kinematics.
pub const STROKE_SEED: [f64; 6] = [0.3, -1.3, 1.8, -2.1, -PI / 2.0, 1.8];

/// `models/ur3.urdf` and `models/ur3.toml` as built into the program (TCP
/// 0.10 m below the flange: the centre of the probe's ball); see
/// [`models`](super::models).
pub fn load() -> Result<Arm<6>, ModelError> {
    super::models::ur3()
}

/// The TCP pointing straight down (tool z along −z of the base) at `(x, y, z)`.
pub fn tool_down(x: f64, y: f64, z: f64) -> Isometry3<f64> {
    Isometry3::from_parts(Translation3::new(x, y, z), UnitQuaternion::from_euler_angles(PI, 0.0, 0.0))
}

/// The stroke pose at lateral position `y` and height `z`.
pub fn stroke_pose(y: f64, z: f64) -> Isometry3<f64> {
    tool_down(STROKE_X, y, z)
}

/// The joint position of `pose`, by the chain's inverse kinematics from
/// `seed` (default tolerances, 2e-13 m and rad).
pub fn joints(arm: &Arm<6>, pose: &Isometry3<f64>, seed: &SVector<f64, 6>) -> Result<SVector<f64, 6>, IkError> {
    arm.chain.inverse_kinematics(pose, seed, &IkConfig::default())
}
