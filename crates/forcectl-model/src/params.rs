//! TOML parameter files: the joint parameters of an arm (elastic-joint model
//! of Pérez-Ubeda et al. 2020 eq. 1–2, optional DC drives of Nemec & Zlajpah 1994 Fig. 1) and Nemec & Zlajpah's
//! single-joint parameter table.
//!
//! Every value is checked once here, with an error naming the file, the key
//! (and the joint) and the value; unknown keys are errors, so that a typo
//! cannot silently leave a default in place. The files in `models/` show
//! the layout; `models/README.md` says where each number comes from.

use std::path::Path;

use nalgebra::{Isometry3, SMatrix, SVector, Translation3, UnitQuaternion};
use serde::Deserialize;

use crate::error::ModelError;

/// Joint parameters of an `N`-joint arm with elastic joints (Pérez-Ubeda et al. 2020 eq. 1–2),
/// read by [`load_arm_params`].
///
/// Indices follow the chain from the base; the joint names tie them to the
/// URDF ([`crate::load_arm`] checks that they match).
#[derive(Clone, Debug, PartialEq)]
pub struct ArmParams<const N: usize> {
    /// Robot name (`robot.name`).
    pub name: String,
    /// Period of the robot's own controller, s (`robot.period`; UR3 CB3:
    /// 0.008 s).
    pub period: f64,
    /// The URDF names of the joints, from the base (`robot.joints`).
    pub joint_names: [String; N],
    /// Joint (spring) stiffness `K_q`, N m/rad, > 0 (`joints.stiffness`;
    /// Pérez-Ubeda et al. 2020 eq. 1–2 and Table 5).
    pub stiffness: SVector<f64, N>,
    /// Damping of the joint springs `D`, N m s/rad, >= 0 (`joints.damping`).
    pub damping: SVector<f64, N>,
    /// Rotor inertia on the motor side, kg m², > 0 (`joints.rotor_inertia`).
    pub rotor_inertia: SVector<f64, N>,
    /// Gear reduction, motor turns per joint turn, > 0 (`joints.reduction`;
    /// Nemec & Zlajpah's `n` is its inverse).
    pub reduction: SVector<f64, N>,
    /// Viscous friction on the link side `F_q`, N m s/rad, >= 0
    /// (`joints.link_friction`, default 0).
    pub link_friction: SVector<f64, N>,
    /// Viscous friction on the motor side `F_θ` (referred to the joint),
    /// N m s/rad, >= 0 (`joints.motor_friction`, default 0).
    pub motor_friction: SVector<f64, N>,
    /// Tool centre point in the flange frame (`tool.xyz`, m, and
    /// `tool.rpy`, rad; default identity).
    pub tool: Isometry3<f64>,
    /// Optional DC drive model per joint (`[drive]`).
    pub drive: Option<DriveParams<N>>,
}

impl<const N: usize> ArmParams<N> {
    /// `K_q` as the diagonal matrix Pérez-Ubeda et al. 2020 uses (eq. 11–12).
    pub fn stiffness_matrix(&self) -> SMatrix<f64, N, N> {
        SMatrix::from_diagonal(&self.stiffness)
    }

    /// The rotor inertia referred to the joint, `B = reduction² · rotor`
    /// (Pérez-Ubeda et al. 2020 eq. 2: "the rotor inertia in the gear ratios"), kg m².
    pub fn motor_inertia(&self) -> SVector<f64, N> {
        self.rotor_inertia.component_mul(&self.reduction.component_mul(&self.reduction))
    }
}

/// The DC drive of each joint (Nemec & Zlajpah 1994 Fig. 1, eq. 5–8), motor side.
#[derive(Clone, Debug, PartialEq)]
pub struct DriveParams<const N: usize> {
    /// Torque constant, N m/A, > 0 (`drive.torque_constant`).
    pub torque_constant: SVector<f64, N>,
    /// Back-EMF constant `K_b`, V s/rad, > 0 (`drive.back_emf`).
    pub back_emf: SVector<f64, N>,
    /// Armature resistance `R`, Ω, > 0 (`drive.resistance`).
    pub resistance: SVector<f64, N>,
    /// Effective inertia at the motor `H_eff`, N m s²/rad, > 0 (`drive.inertia`).
    pub inertia: SVector<f64, N>,
    /// Effective viscous damping at the motor `B_eff`, N m s/rad, >= 0 (`drive.damping`).
    pub damping: SVector<f64, N>,
}

/// Nemec & Zlajpah's parameter table for the third joint of the RIKO 106 (§2.1), read
/// by [`load_riko106_joint`].
///
/// The printed table repeats two symbols: `K_v` is both the velocity
/// feed-forward gain (15900) and the proportional velocity gain
/// (1000 V s/rad), and `K_t` is both the tachometer gain (0.031831, printed
/// "V/rad", read V s/rad) and the torque constant (0.23 N m/A, the `K_i` of
/// eq. 6–8). The names below say which is which.
#[derive(Clone, Debug, PartialEq)]
pub struct Riko106Joint {
    /// `K_f`, gain of the PI force controller (eq. 9), rad/N (0.06).
    pub force_gain: f64,
    /// `ξ`, zero of the PI force controller `K_f (1 − ξ z⁻¹)/(1 − z⁻¹)` (0.997).
    pub force_zero: f64,
    /// `K_p`, position loop gain, 1/s (1400).
    pub position_gain: f64,
    /// The first `K_v`: velocity feed-forward gain (15900; unit not printed).
    pub velocity_feedforward: f64,
    /// The second `K_v`: proportional velocity gain, V s/rad (1000).
    pub velocity_p: f64,
    /// `K_vi`: integral velocity gain, V/rad (5000).
    pub velocity_i: f64,
    /// The first `K_t`: tachometer gain, V s/rad (0.031831).
    pub tachometer: f64,
    /// The second `K_t` (`K_i` in eq. 6–8): motor torque constant, N m/A (0.23).
    pub torque_constant: f64,
    /// `K_b`: back-EMF constant, V s/rad (0.101).
    pub back_emf: f64,
    /// `R`: motor resistance, Ω (0.91).
    pub resistance: f64,
    /// `B_eff`: effective damping, N m s/rad (0.0003).
    pub damping: f64,
    /// `H_eff`: effective inertia, N m s²/rad (0.00046).
    pub inertia: f64,
    /// `K_se`: sensor/environment stiffness, N/rad (350).
    pub environment_stiffness: f64,
    /// `1/n`: gear reduction, motor turns per joint turn (70).
    pub reduction: f64,
    /// `a`: pole of the anti-alias filter `a/(s+a)`, rad/s (50).
    pub anti_alias_pole: f64,
    /// `T_s`: sampling time of the force loop, s (0.01).
    pub period: f64,
}

impl Riko106Joint {
    /// Nemec & Zlajpah's gear ratio `n = 1/reduction` (1/70).
    pub fn gear_ratio(&self) -> f64 {
        1.0 / self.reduction
    }
}

// ---------------------------------------------------------------------------
// The file layouts.

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ArmFile {
    robot: RobotSection,
    joints: JointsSection,
    tool: Option<ToolSection>,
    drive: Option<DriveSection>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RobotSection {
    name: String,
    period: f64,
    joints: Vec<String>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct JointsSection {
    stiffness: Vec<f64>,
    damping: Vec<f64>,
    rotor_inertia: Vec<f64>,
    reduction: Vec<f64>,
    link_friction: Option<Vec<f64>>,
    motor_friction: Option<Vec<f64>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ToolSection {
    xyz: Option<Vec<f64>>,
    rpy: Option<Vec<f64>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct DriveSection {
    torque_constant: Vec<f64>,
    back_emf: Vec<f64>,
    resistance: Vec<f64>,
    inertia: Vec<f64>,
    damping: Vec<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Riko106File {
    force_loop: Riko106Force,
    position_loop: Riko106Position,
    velocity_loop: Riko106Velocity,
    motor: Riko106Motor,
    load: Riko106Load,
    environment: Riko106Environment,
    timing: Riko106Timing,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Riko106Force {
    gain: f64,
    zero: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Riko106Position {
    gain: f64,
    velocity_feedforward: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Riko106Velocity {
    p: f64,
    i: f64,
    tachometer: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Riko106Motor {
    torque_constant: f64,
    back_emf: f64,
    resistance: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Riko106Load {
    damping: f64,
    inertia: f64,
    reduction: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Riko106Environment {
    stiffness: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Riko106Timing {
    period: f64,
    anti_alias_pole: f64,
}

// ---------------------------------------------------------------------------
// Checking values.

#[derive(Clone, Copy)]
enum Rule {
    Positive,
    NonNegative,
    Finite,
    /// In `(0, 1]`.
    UnitInterval,
}

impl Rule {
    fn holds(self, v: f64) -> bool {
        v.is_finite()
            && match self {
                Rule::Positive => v > 0.0,
                Rule::NonNegative => v >= 0.0,
                Rule::Finite => true,
                Rule::UnitInterval => v > 0.0 && v <= 1.0,
            }
    }

    fn text(self) -> &'static str {
        match self {
            Rule::Positive => "must be finite and > 0",
            Rule::NonNegative => "must be finite and >= 0",
            Rule::Finite => "must be finite",
            Rule::UnitInterval => "must lie in (0, 1]",
        }
    }
}

/// Checks values and array lengths of one file, naming keys (and joints).
struct Checker<'a> {
    file: &'a str,
    joint_names: &'a [String],
}

impl Checker<'_> {
    fn scalar(&self, key: &str, v: f64, rule: Rule) -> Result<f64, ModelError> {
        if rule.holds(v) {
            Ok(v)
        } else {
            Err(ModelError::Param {
                file: self.file.into(),
                key: key.into(),
                value: v.to_string(),
                problem: rule.text().into(),
            })
        }
    }

    fn array<const N: usize>(&self, key: &str, v: &[f64], rule: Rule) -> Result<SVector<f64, N>, ModelError> {
        if v.len() != N {
            return Err(ModelError::Length { file: self.file.into(), key: key.into(), found: v.len(), expected: N });
        }
        for (i, &x) in v.iter().enumerate() {
            let key = match self.joint_names.get(i) {
                Some(name) => format!("{key}[{i}] ({name})"),
                None => format!("{key}[{i}]"),
            };
            self.scalar(&key, x, rule)?;
        }
        Ok(SVector::from_column_slice(v))
    }

    fn vec3(&self, key: &str, v: &Option<Vec<f64>>) -> Result<[f64; 3], ModelError> {
        let Some(v) = v else { return Ok([0.0; 3]) };
        let a = Checker { file: self.file, joint_names: &[] }.array::<3>(key, v, Rule::Finite)?;
        Ok([a[0], a[1], a[2]])
    }
}

fn read(path: &Path) -> Result<(String, String), ModelError> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|source| ModelError::Io { file: file.clone(), source })?;
    Ok((file, text))
}

fn parse<T: serde::de::DeserializeOwned>(text: &str, file: &str) -> Result<T, ModelError> {
    toml::from_str(text).map_err(|e| ModelError::Toml { file: file.into(), message: e.to_string().trim_end().into() })
}

/// Reads an arm parameter file (layout: `models/ur3.toml`).
///
/// ```
/// let p = forcectl_model::params::load_arm_params::<6>(concat!(env!("CARGO_MANIFEST_DIR"), "/../../models/ur3.toml"))
///     .unwrap();
/// assert_eq!(p.stiffness[2], 4412.0); // Pérez-Ubeda et al. 2020 Table 5, k3
/// assert_eq!(p.period, 0.008);
/// ```
pub fn load_arm_params<const N: usize>(path: impl AsRef<Path>) -> Result<ArmParams<N>, ModelError> {
    let (file, text) = read(path.as_ref())?;
    arm_params_from_str(&text, &file)
}

/// Like [`load_arm_params`], from TOML text; `file` names the source in errors.
pub fn arm_params_from_str<const N: usize>(text: &str, file: &str) -> Result<ArmParams<N>, ModelError> {
    let f: ArmFile = parse(text, file)?;
    let names = &f.robot.joints;
    if names.len() != N {
        return Err(ModelError::Length {
            file: file.into(),
            key: "robot.joints".into(),
            found: names.len(),
            expected: N,
        });
    }
    let ck = Checker { file, joint_names: names };
    let j = &f.joints;
    let zeros = vec![0.0; N];
    let tool = match &f.tool {
        None => Isometry3::identity(),
        Some(t) => {
            let [x, y, z] = ck.vec3("tool.xyz", &t.xyz)?;
            let [r, p, w] = ck.vec3("tool.rpy", &t.rpy)?;
            Isometry3::from_parts(Translation3::new(x, y, z), UnitQuaternion::from_euler_angles(r, p, w))
        }
    };
    let drive = match &f.drive {
        None => None,
        Some(d) => Some(DriveParams {
            torque_constant: ck.array("drive.torque_constant", &d.torque_constant, Rule::Positive)?,
            back_emf: ck.array("drive.back_emf", &d.back_emf, Rule::Positive)?,
            resistance: ck.array("drive.resistance", &d.resistance, Rule::Positive)?,
            inertia: ck.array("drive.inertia", &d.inertia, Rule::Positive)?,
            damping: ck.array("drive.damping", &d.damping, Rule::NonNegative)?,
        }),
    };
    Ok(ArmParams {
        name: f.robot.name.clone(),
        period: ck.scalar("robot.period", f.robot.period, Rule::Positive)?,
        joint_names: core::array::from_fn(|i| names[i].clone()),
        stiffness: ck.array("joints.stiffness", &j.stiffness, Rule::Positive)?,
        damping: ck.array("joints.damping", &j.damping, Rule::NonNegative)?,
        rotor_inertia: ck.array("joints.rotor_inertia", &j.rotor_inertia, Rule::Positive)?,
        reduction: ck.array("joints.reduction", &j.reduction, Rule::Positive)?,
        link_friction: ck.array(
            "joints.link_friction",
            j.link_friction.as_ref().unwrap_or(&zeros),
            Rule::NonNegative,
        )?,
        motor_friction: ck.array(
            "joints.motor_friction",
            j.motor_friction.as_ref().unwrap_or(&zeros),
            Rule::NonNegative,
        )?,
        tool,
        drive,
    })
}

/// Reads Nemec & Zlajpah's single-joint parameter file (layout: `models/riko106_joint.toml`).
///
/// ```
/// let j = forcectl_model::params::load_riko106_joint(concat!(env!("CARGO_MANIFEST_DIR"), "/../../models/riko106_joint.toml"))
///     .unwrap();
/// assert_eq!(j.environment_stiffness, 350.0);
/// assert!((j.gear_ratio() - 1.0 / 70.0).abs() < 1e-18);
/// ```
pub fn load_riko106_joint(path: impl AsRef<Path>) -> Result<Riko106Joint, ModelError> {
    let (file, text) = read(path.as_ref())?;
    riko106_joint_from_str(&text, &file)
}

/// Like [`load_riko106_joint`], from TOML text; `file` names the source in errors.
pub fn riko106_joint_from_str(text: &str, file: &str) -> Result<Riko106Joint, ModelError> {
    let f: Riko106File = parse(text, file)?;
    let ck = Checker { file, joint_names: &[] };
    use Rule::{NonNegative, Positive, UnitInterval};
    Ok(Riko106Joint {
        force_gain: ck.scalar("force_loop.gain", f.force_loop.gain, Positive)?,
        force_zero: ck.scalar("force_loop.zero", f.force_loop.zero, UnitInterval)?,
        position_gain: ck.scalar("position_loop.gain", f.position_loop.gain, Positive)?,
        velocity_feedforward: ck.scalar(
            "position_loop.velocity_feedforward",
            f.position_loop.velocity_feedforward,
            NonNegative,
        )?,
        velocity_p: ck.scalar("velocity_loop.p", f.velocity_loop.p, Positive)?,
        velocity_i: ck.scalar("velocity_loop.i", f.velocity_loop.i, NonNegative)?,
        tachometer: ck.scalar("velocity_loop.tachometer", f.velocity_loop.tachometer, Positive)?,
        torque_constant: ck.scalar("motor.torque_constant", f.motor.torque_constant, Positive)?,
        back_emf: ck.scalar("motor.back_emf", f.motor.back_emf, Positive)?,
        resistance: ck.scalar("motor.resistance", f.motor.resistance, Positive)?,
        damping: ck.scalar("load.damping", f.load.damping, NonNegative)?,
        inertia: ck.scalar("load.inertia", f.load.inertia, Positive)?,
        reduction: ck.scalar("load.reduction", f.load.reduction, Positive)?,
        environment_stiffness: ck.scalar("environment.stiffness", f.environment.stiffness, Positive)?,
        anti_alias_pole: ck.scalar("timing.anti_alias_pole", f.timing.anti_alias_pole, Positive)?,
        period: ck.scalar("timing.period", f.timing.period, Positive)?,
    })
}
