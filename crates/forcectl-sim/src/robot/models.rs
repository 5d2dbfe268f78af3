//! The robot models of `models/`, built into the program: the scenarios and
//! the Python module load them without the repository at run time (a
//! binary or an installed wheel runs anywhere). `forcectl_model::load_arm`
//! reads other models from files.

use forcectl_model::{Arm, ModelError, ModelText, arm_from_str};

/// `models/ur3.urdf`: Pérez-Ubeda et al.'s UR3 (kinematics and inertias).
pub const UR3_URDF: ModelText<'static> =
    ModelText { file: "models/ur3.urdf", text: include_str!("../../../../models/ur3.urdf") };
/// `models/ur3.toml`: its joint stiffness, damping and drives (Pérez-Ubeda et al. 2020 Table 5).
pub const UR3_PARAMS: ModelText<'static> =
    ModelText { file: "models/ur3.toml", text: include_str!("../../../../models/ur3.toml") };
/// `models/riko106.urdf`: Nemec & Zlajpah's RIKO 106 deburring arm.
pub const RIKO106_URDF: ModelText<'static> =
    ModelText { file: "models/riko106.urdf", text: include_str!("../../../../models/riko106.urdf") };
/// `models/riko106.toml`: its joint parameters.
pub const RIKO106_PARAMS: ModelText<'static> =
    ModelText { file: "models/riko106.toml", text: include_str!("../../../../models/riko106.toml") };

/// The UR3, base link to `tool0` (TCP 0.10 m below the flange: the centre
/// of the probe's ball).
pub fn ur3() -> Result<Arm<6>, ModelError> {
    arm_from_str::<6>(UR3_URDF, UR3_PARAMS, "base_link", "tool0")
}

/// The RIKO 106, base link to flange.
pub fn riko106() -> Result<Arm<6>, ModelError> {
    arm_from_str::<6>(RIKO106_URDF, RIKO106_PARAMS, "base_link", "flange")
}
