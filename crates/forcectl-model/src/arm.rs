//! An arm: the chain from a URDF plus its joint parameters from a TOML file.

use std::path::Path;

use nalgebra::SVector;

use crate::chain::Chain;
use crate::error::ModelError;
use crate::params::{ArmParams, arm_params_from_str};
use crate::urdf::chain_from_str;

/// A robot arm ready for a simulator or a controller: its kinematic and
/// inertial chain (TCP set from the parameter file's `[tool]`) and its joint
/// parameters, the joints of both in the same order.
#[derive(Clone, Debug)]
pub struct Arm<const N: usize> {
    /// The chain from the base link to the tip link, TCP at `params.tool`.
    pub chain: Chain<f64, N>,
    /// Joint stiffness, damping, inertias, gears, period, tool.
    pub params: ArmParams<N>,
    /// The URDF names of the chain's joints, from the base.
    pub joint_names: [String; N],
    /// The base link.
    pub base: String,
    /// The tip link (flange).
    pub tip: String,
}

impl<const N: usize> Arm<N> {
    /// Per-joint inertia for the decoupled elastic-arm model at the working
    /// pose `q` (Nemec & Zlajpah 1994 eq. 11; Pérez-Ubeda et al. 2020 §4's low-speed assumptions): the link
    /// side `diag M(q)`, kg m². The motor side is `params.motor_inertia()`.
    pub fn link_inertia_at(&self, q: &SVector<f64, N>) -> SVector<f64, N> {
        self.chain.diagonal_inertia(q)
    }
}

/// Loads an arm: the chain from link `base` to link `tip` of the URDF file
/// `urdf`, and the parameter file `params`, whose `robot.joints` must name
/// the chain's movable joints in order.
///
/// ```
/// let arm = forcectl_model::load_arm::<6>(
///     concat!(env!("CARGO_MANIFEST_DIR"), "/../../models/ur3.urdf"),
///     concat!(env!("CARGO_MANIFEST_DIR"), "/../../models/ur3.toml"),
///     "base_link",
///     "tool0",
/// )
/// .unwrap();
/// assert_eq!(arm.params.stiffness[0], 13323.0); // N m/rad, Pérez-Ubeda et al. 2020 Table 5
/// ```
pub fn load_arm<const N: usize>(
    urdf: impl AsRef<Path>,
    params: impl AsRef<Path>,
    base: &str,
    tip: &str,
) -> Result<Arm<N>, ModelError> {
    let (urdf, params) = (ModelFile::read(urdf.as_ref())?, ModelFile::read(params.as_ref())?);
    arm_from_str(urdf.text(), params.text(), base, tip)
}

/// A model file read into memory, named by its path.
#[derive(Clone, Debug)]
pub struct ModelFile {
    file: String,
    text: String,
}

impl ModelFile {
    /// Reads `path` (error: [`ModelError::Io`] naming it).
    pub fn read(path: &Path) -> Result<Self, ModelError> {
        let file = path.display().to_string();
        match std::fs::read_to_string(path) {
            Ok(text) => Ok(Self { file, text }),
            Err(source) => Err(ModelError::Io { file, source }),
        }
    }

    /// Its name and text, for [`arm_from_str`].
    pub fn text(&self) -> ModelText<'_> {
        ModelText { file: &self.file, text: &self.text }
    }
}

/// The text of a model file and the name errors give it.
#[derive(Clone, Copy, Debug)]
pub struct ModelText<'a> {
    /// The file's name, for error messages.
    pub file: &'a str,
    /// Its contents.
    pub text: &'a str,
}

/// Like [`load_arm`], from the texts of the URDF and the parameter file
/// (for models built into a program with `include_str!`).
pub fn arm_from_str<const N: usize>(
    urdf: ModelText<'_>,
    params: ModelText<'_>,
    base: &str,
    tip: &str,
) -> Result<Arm<N>, ModelError> {
    let loaded = chain_from_str::<N>(urdf.text, urdf.file, base, tip)?;
    let arm_params = arm_params_from_str::<N>(params.text, params.file)?;
    for (i, (name, expected)) in arm_params.joint_names.iter().zip(loaded.joint_names.iter()).enumerate() {
        if name != expected {
            return Err(ModelError::JointName {
                file: params.file.into(),
                urdf: urdf.file.into(),
                index: i,
                name: name.clone(),
                expected: expected.clone(),
            });
        }
    }
    let chain = loaded.chain.with_tcp(arm_params.tool).map_err(|e| ModelError::Invalid {
        file: params.file.into(),
        element: "[tool]".into(),
        field: e.field.into(),
        problem: e.rule.to_string(),
    })?;
    Ok(Arm { chain, params: arm_params, joint_names: loaded.joint_names, base: loaded.base, tip: loaded.tip })
}
