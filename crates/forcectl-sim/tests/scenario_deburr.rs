//! The deburring cell's pieces against closed forms: the edge profile, the
//! tool on the flange, the split controller's timing, the contact at
//! location 1.

use forcectl_sim::env::edge::EdgeProfile;
use forcectl_sim::env::geometry::{Environment, LinearSpring, series};
use forcectl_sim::env::tool::ToolOnFlange;
use forcectl_sim::scenario::deburr::{DEBURR_MATERIAL, DeburrCell, DeburrConfig, WRIST_COMPLIANCE, riko_arm};
use nalgebra::{Isometry3, Matrix6, Translation3, Vector3, Vector6};

#[test]
fn edge_profile_heights() {
    let p = EdgeProfile::bump(-0.03, 0.22, 0.05, 0.04, 0.004);
    // h = H/2 (1 - cos 2 pi u): 0 at both ends, H in the middle, H/2 at a quarter.
    assert_eq!(p.height(0.0), 0.0);
    assert!((p.height(0.07) - 0.004).abs() < 1e-12);
    assert!((p.height(0.06) - 0.002).abs() < 1e-12);
    assert!(p.height(0.0901).abs() < 1e-12 && p.height(0.2) == 0.0);
    let d = EdgeProfile::drop(0.0, 0.2, 0.1, 0.005);
    assert_eq!((d.height(0.05), d.height(0.15)), (0.0, -0.005));
    // The strip: two vertices per point, two triangles per segment.
    let forcectl_sim::env::geometry::Workpiece::Mesh { vertices, triangles, .. } =
        p.workpiece(Isometry3::identity(), 0.05)
    else {
        panic!()
    };
    assert_eq!((vertices.len(), triangles.len()), (2 * p.points.len(), 2 * (p.points.len() - 1)));
}

#[test]
fn the_tool_refers_the_wrench_to_the_flange() {
    // A bilateral spring of 1000 N/m along x resting where the tool's end is
    // (0.35 m along the flange's y) with the flange at the origin: moving the
    // flange 1 mm along x gives -1 N along x at the tool's end.
    let tool = Isometry3::translation(0.0, 0.35, 0.0);
    let mut k = Matrix6::zeros();
    k[(0, 0)] = 1000.0;
    let spring = LinearSpring { stiffness: k, rest: tool };
    let mut env = ToolOnFlange::new(spring, tool);
    let flange = Isometry3::translation(0.001, 0.0, 0.0);
    let w = env.wrench(&flange, &Vector6::zeros());
    // f = (-1, 0, 0) at r = (0, 0.35, 0): m = r x f = (0, 0, 0.35).
    assert!((w - Vector6::new(-1.0, 0.0, 0.0, 0.0, 0.0, 0.35)).norm() < 1e-12, "{w:?}");
    assert!((env.wrench_at_tool() - Vector6::new(-1.0, 0.0, 0.0, 0.0, 0.0, 0.0)).norm() < 1e-12);
    assert!((env.tool_pose().translation.vector - Vector3::new(0.001, 0.35, 0.0)).norm() < 1e-15);
}

#[test]
fn location_1_touches_and_the_wrist_compliance_is_in_series() {
    let arm = riko_arm().unwrap();
    let mut cell = DeburrCell::new(&arm, &DeburrConfig::default()).unwrap();
    cell.rest_at_location();
    assert_eq!(cell.true_force().1, 0.0, "location 1 is touching, not pressing");
    // 1 mm further along the tool's y: the pad and aluminium in series.
    let q = cell
        .tool_chain()
        .inverse_kinematics(
            &(cell.location * Translation3::new(0.0, 0.001, 0.0)),
            &cell.location_joints,
            &Default::default(),
        )
        .unwrap();
    cell.robot.restart(&q);
    let k = series(DEBURR_MATERIAL.stiffness, WRIST_COMPLIANCE.stiffness);
    let (along, norm) = cell.true_force();
    assert!((along - k * 0.001).abs() < 1e-6 * k, "{along} vs {}", k * 0.001);
    assert!((norm - along).abs() < 1e-9);
    // The sensor's channel 1 reads that force (plus the tool's weight and the bias).
    let s = cell.robot.snapshot();
    assert!(s.channels[0] > 0.0);
}

#[test]
fn the_main_cpu_reads_the_last_axis_tick_and_hands_over_every_10_ms() {
    let arm = riko_arm().unwrap();
    let mut cell = DeburrCell::new(&arm, &DeburrConfig::default()).unwrap();
    let home = cell.home * cell.tool.inverse();
    let mut last = None;
    for k in 0..60u64 {
        let s = cell.robot.snapshot();
        assert_eq!(s.time_ns, k * 10_000_000);
        // The inputs are those of the last axis tick at or before the main tick.
        assert!(s.sampled_ns <= s.time_ns && s.time_ns - s.sampled_ns < 1_600_000, "{s:?}");
        assert_eq!(s.sampled_ns % 1_600_000, 0);
        // A 1 mm step of the flange pose at 100 ms.
        let target = if k >= 10 { Isometry3::translation(0.0, 0.0, 0.001) * home } else { home };
        cell.robot.command(&target).unwrap();
        // The set-point is the inverse kinematics of the command.
        let fk = cell.robot.cell().arm().chain().fk(cell.robot.setpoint());
        assert!((fk.translation.vector - target.translation.vector).norm() < 1e-8);
        if k == 59 {
            last = Some(s);
        }
    }
    // Half a second later the flange has followed the step (servo settled).
    let s = last.unwrap();
    assert!((s.flange.translation.z - home.translation.z - 0.001).abs() < 2e-5, "{:?}", s.flange.translation);
}
