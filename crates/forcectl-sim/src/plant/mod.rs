//! Plants: what the force controller drives.
//!
//! - [`TfPlant`]: any stable discrete transfer function at the force loop's
//!   period; by default Nemec & Zlajpah's printed reduced `G(z)`.
//! - [`JointPlant`]: Nemec & Zlajpah's continuous single-joint model (motor, gear,
//!   velocity PI loop, position loop; eq. 5–8), integrated at a fine step,
//!   with the position loop analog or on the axis CPU.
//! - [`ElasticArm`]: Pérez-Ubeda et al.'s `N`-joint arm with elastic joints (eq. 1–2),
//!   link and motor sides, external wrench through `Jᵀ`.
//! - [`ArmPlant`]: what the motion loop and the work cell need of an arm,
//!   implemented by [`ElasticArm`] and by other arm models.

pub mod arm;
pub mod arm_plant;
pub mod joint;
pub mod tf;

pub use arm::{ElasticArm, ElasticArmConfig};
pub use arm_plant::ArmPlant;
pub use joint::{JointParams, JointPlant, JointPlantConfig, PositionLoop};
pub use tf::{RIKO106_G_DEN, RIKO106_G_NUM, RIKO106_G_PERIOD_NS, TfPlant};
