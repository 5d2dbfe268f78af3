//! Parameter files: the numbers in models/ against the papers, consistency
//! between files, and malformed files (inline edits of models/ur3.toml and
//! models/riko106_joint.toml), each an error naming file, key and value.

mod common;

use common::model;
use forcectl_model::ModelError;
use forcectl_model::load_arm;
use forcectl_model::params::{arm_params_from_str, load_arm_params, load_riko106_joint, riko106_joint_from_str};
use nalgebra::{Point3, SVector, Vector3};

fn text(name: &str) -> String {
    std::fs::read_to_string(model(name)).unwrap()
}

/// `models/<name>` with `from` replaced by `to` (exactly one occurrence).
fn edited(name: &str, from: &str, to: &str) -> String {
    let t = text(name);
    assert_eq!(t.matches(from).count(), 1, "fixture edit `{from}` is ambiguous or missing");
    t.replace(from, to)
}

fn arm_error(toml: &str) -> (ModelError, String) {
    let e = arm_params_from_str::<6>(toml, "fixture.toml").map(|_| ()).unwrap_err();
    let msg = e.to_string();
    (e, msg)
}

#[test]
fn ur3_parameters_are_perez_ubeda2020_table5() {
    let p = load_arm_params::<6>(model("ur3.toml")).unwrap();
    assert_eq!(p.name, "UR3");
    assert_eq!(p.period, 0.008); // 125 Hz, Pérez-Ubeda et al. 2020 §5.1
    assert_eq!(p.stiffness, SVector::from([13323.0, 13323.0, 4412.0, 2729.0, 2729.0, 2729.0]));
    assert_eq!(p.joint_names[5], "wrist_3_joint");
    // B = 101² · rotor inertia.
    assert!((p.motor_inertia()[0] - 101.0 * 101.0 * 3.0e-5).abs() < 1e-15);
    assert_eq!(p.stiffness_matrix()[(2, 2)], 4412.0);
    assert_eq!(p.stiffness_matrix()[(2, 3)], 0.0);
    assert_eq!(p.link_friction, SVector::<f64, 6>::zeros());
    assert!(p.drive.is_none());
    assert_eq!(p.tool * Point3::origin(), Point3::new(0.0, 0.0, 0.10));
}

/// Every entry of Nemec & Zlajpah's §2.1 table, typed from the paper.
#[test]
fn riko106_joint_is_the_papers_table() {
    let j = load_riko106_joint(model("riko106_joint.toml")).unwrap();
    let want = [
        ("K_f", j.force_gain, 0.06),
        ("xi", j.force_zero, 0.997),
        ("K_p", j.position_gain, 1400.0),
        ("K_v feed-forward", j.velocity_feedforward, 15900.0),
        ("K_v P", j.velocity_p, 1000.0),
        ("K_vi", j.velocity_i, 5000.0),
        ("K_t tachometer", j.tachometer, 0.031831),
        ("K_t torque", j.torque_constant, 0.23),
        ("K_b", j.back_emf, 0.101),
        ("R", j.resistance, 0.91),
        ("B_eff", j.damping, 0.0003),
        ("H_eff", j.inertia, 0.00046),
        ("K_se", j.environment_stiffness, 350.0),
        ("1/n", j.reduction, 70.0),
        ("a", j.anti_alias_pole, 50.0),
        ("T_s", j.period, 0.01),
    ];
    for (name, got, want) in want {
        assert_eq!(got, want, "{name}");
    }
    assert_eq!(j.gear_ratio(), 1.0 / 70.0);
}

/// The RIKO-like arm's joint 3 drive is Nemec & Zlajpah's joint; its rotor inertia
/// plus the link inertia about the elbow, referred to the motor, gives back
/// H_eff (within 5 %, the spread of M33 over the workspace).
#[test]
fn riko_joint3_is_nemec1994_joint() {
    let arm = load_arm::<6>(model("riko106.urdf"), model("riko106.toml"), "base_link", "flange").unwrap();
    let s1 = load_riko106_joint(model("riko106_joint.toml")).unwrap();
    let d = arm.params.drive.as_ref().unwrap();
    assert_eq!(arm.params.reduction[2], s1.reduction);
    assert_eq!(
        (d.torque_constant[2], d.back_emf[2], d.resistance[2], d.inertia[2], d.damping[2]),
        (s1.torque_constant, s1.back_emf, s1.resistance, s1.inertia, s1.damping)
    );
    assert_eq!(arm.params.period, s1.period);
    let q = SVector::from([0.0, -0.86, 0.10, 0.0, 0.8, 0.0]);
    let m33 = arm.link_inertia_at(&q)[2];
    let n = s1.gear_ratio();
    let h = (arm.params.motor_inertia()[2] + m33) * n * n;
    assert!(
        (h - s1.inertia).abs() < 0.05 * s1.inertia,
        "H_eff from the model {h} vs Nemec & Zlajpah 1994 {}",
        s1.inertia
    );
    assert!(arm.params.tool.translation.vector == Vector3::new(0.0, 0.0, 0.15));
}

#[test]
fn negative_stiffness_names_key_joint_and_value() {
    let t = edited("ur3.toml", "stiffness = [13323.0, 13323.0, 4412.0,", "stiffness = [13323.0, 13323.0, -4412.0,");
    let (e, msg) = arm_error(&t);
    assert!(matches!(e, ModelError::Param { .. }));
    assert_eq!(msg, "fixture.toml: `joints.stiffness[2] (elbow_joint)` = -4412 must be finite and > 0");
}

#[test]
fn wrong_array_length() {
    let t = edited("ur3.toml", "damping = [4.8, 5.0, 1.9, 0.52, 0.25, 0.082]", "damping = [4.8, 5.0, 1.9, 0.52, 0.25]");
    let (e, msg) = arm_error(&t);
    assert!(matches!(e, ModelError::Length { found: 5, expected: 6, .. }));
    assert_eq!(msg, "fixture.toml: `joints.damping` has 5 entries, expected 6 (one per joint)");
    // The same file read for a 7-joint arm: the joint list is too short.
    let e = arm_params_from_str::<7>(&text("ur3.toml"), "ur3.toml").map(|_| ()).unwrap_err();
    assert_eq!(e.to_string(), "ur3.toml: `robot.joints` has 6 entries, expected 7 (one per joint)");
    let t = edited("ur3.toml", "xyz = [0.0, 0.0, 0.10]", "xyz = [0.0, 0.10]");
    assert_eq!(arm_error(&t).1, "fixture.toml: `tool.xyz` has 2 entries, expected 3 (one per joint)");
}

#[test]
fn bad_numbers() {
    // Not a TOML number at all: the TOML reader names line and key.
    let t = edited("ur3.toml", "period = 0.008", "period = 0,008");
    let (e, msg) = arm_error(&t);
    assert!(matches!(e, ModelError::Toml { .. }));
    assert!(msg.starts_with("fixture.toml: TOML parse error at line"), "{msg}");
    assert!(msg.contains("period = 0,008"), "{msg}");
    // A string where a number belongs, inside an array.
    let t = edited("ur3.toml", "reduction = [101.0, 101.0, 101.0,", "reduction = [101.0, \"101\", 101.0,");
    let (_, msg) = arm_error(&t);
    assert!(msg.contains("reduction = [101.0, \"101\""), "{msg}");
    assert!(msg.contains("invalid type: string \"101\", expected f64"), "{msg}");
    // NaN and infinity are TOML numbers, but not parameters.
    let t = edited("ur3.toml", "period = 0.008", "period = nan");
    assert_eq!(arm_error(&t).1, "fixture.toml: `robot.period` = NaN must be finite and > 0");
    let t = edited("ur3.toml", "rotor_inertia = [3.0e-5,", "rotor_inertia = [inf,");
    assert_eq!(
        arm_error(&t).1,
        "fixture.toml: `joints.rotor_inertia[0] (shoulder_pan_joint)` = inf must be finite and > 0"
    );
}

#[test]
fn unknown_and_missing_keys() {
    let t = edited("ur3.toml", "damping = [", "dampng = [");
    let (_, msg) = arm_error(&t);
    assert!(msg.contains("unknown field `dampng`"), "{msg}");
    let t = edited("ur3.toml", "[robot]\nname = \"UR3\"\n", "[robot]\n");
    let (_, msg) = arm_error(&t);
    assert!(msg.contains("missing field `name`"), "{msg}");
}

#[test]
fn nemec1994_rules() {
    let t = edited("riko106_joint.toml", "zero = 0.997", "zero = 1.2");
    let e = riko106_joint_from_str(&t, "s1.toml").unwrap_err();
    assert_eq!(e.to_string(), "s1.toml: `force_loop.zero` = 1.2 must lie in (0, 1]");
    let t = edited("riko106_joint.toml", "stiffness = 350.0", "stiffness = -350.0");
    let e = riko106_joint_from_str(&t, "s1.toml").unwrap_err();
    assert_eq!(e.to_string(), "s1.toml: `environment.stiffness` = -350 must be finite and > 0");
    let t = edited("riko106_joint.toml", "resistance = 0.91", "");
    let e = riko106_joint_from_str(&t, "s1.toml").unwrap_err();
    assert!(e.to_string().contains("missing field `resistance`"), "{e}");
}

/// A parameter file whose joints are not the URDF's, in order.
#[test]
fn joint_names_must_match_the_urdf() {
    let dir = tempfile::tempdir().unwrap();
    let params = dir.path().join("ur3.toml");
    std::fs::write(
        &params,
        edited("ur3.toml", "\"elbow_joint\", \"wrist_1_joint\"", "\"wrist_1_joint\", \"elbow_joint\""),
    )
    .unwrap();
    let urdf = model("ur3.urdf");
    let e = load_arm::<6>(&urdf, &params, "base_link", "tool0").map(|_| ()).unwrap_err();
    assert!(matches!(e, ModelError::JointName { index: 2, .. }));
    assert_eq!(
        e.to_string(),
        format!(
            "{}: `robot.joints[2]` = \"wrist_1_joint\", but joint 2 of the chain in {urdf} is `elbow_joint`",
            params.display()
        )
    );
    let e = load_arm::<6>(&urdf, dir.path().join("missing.toml"), "base_link", "tool0").map(|_| ()).unwrap_err();
    assert!(matches!(e, ModelError::Io { .. }));
}
