//! The rapier plant against the model and against `ElasticArm`: kinematics,
//! the joint springs at rest, free motion under each inner loop.

mod common;

use common::{Free, STEP_NS, cell, pose_dz, setup};
use forcectl_sim::metrics::{StepSpec, step_metrics};
use forcectl_sim::plant::ArmPlant;
use forcectl_sim::robot::{Command, Mapping, Mode, Workcell};
use nalgebra::{SVector, Vector6};

/// Every link body sits on the chain's joint frame at `q0` (rapier's
/// multibody and the chain's forward kinematics agree to 1e-12 m and rad),
/// and the encoders read back `q0`.
#[test]
fn multibody_matches_the_chain() {
    let s = setup();
    let a = s.rapier_arm(s.rapier_cfg());
    let f = s.arm.chain.frames(&s.q0);
    for i in 0..6 {
        let d = forcectl_model::pose_error(&f.joints[i], &a.link_pose(i)).norm();
        assert!(d < 1e-12, "link {i}: {d}");
    }
    assert!((a.link_position() - s.q0).norm() < 1e-12);
    assert!((a.motor_position() - s.q0).norm() < 1e-12);
}

/// The RIKO 106 of Nemec & Zlajpah 1994 from `models/riko106.*` builds the
/// same way: its link bodies sit on the chain's frames at a bent pose.
#[test]
fn riko106_multibody_matches_the_chain() {
    let arm = forcectl_sim::robot::models::riko106().unwrap();
    let q = SVector::<f64, 6>::from([0.3, -0.6, 0.9, 0.2, -0.4, 0.1]);
    let cfg = forcectl_sim::plant::ElasticArmConfig::from_arm(&arm, &q, STEP_NS);
    let mut a = forcectl_rapier::RapierArm::new(forcectl_rapier::RapierArmConfig::new(cfg)).unwrap();
    a.rest_at(&q);
    let f = arm.chain.frames(&q);
    for i in 0..6 {
        let d = forcectl_model::pose_error(&f.joints[i], &a.link_pose(i)).norm();
        assert!(d < 1e-12, "link {i}: {d}");
    }
    assert!((a.link_position() - q).norm() < 1e-12);
}

/// A constant motor torque on the elbow winds the spring up to `τ/K` at
/// rest (the link held by the others' servo is not needed: with only this
/// torque the link accelerates, so check the spring's early response
/// against ElasticArm's exact map instead): after 2 ms both plants'
/// deflection `θ − q` agree within 5 %.
#[test]
fn spring_winds_up_like_elastic_arm() {
    let s = setup();
    let mut r = s.rapier_arm(s.rapier_cfg());
    let mut e = s.elastic_arm();
    let tau = SVector::<f64, 6>::from([0.0, 0.0, 10.0, 0.0, 0.0, 0.0]);
    for _ in 0..40 {
        r.step(&tau, &Vector6::zeros());
        e.step(&tau, &SVector::zeros());
    }
    let dr = r.motor_position()[2] - r.link_position()[2];
    let de = e.motor_position()[2] - e.link_position()[2];
    assert!(de > 0.0 && ((dr - de) / de).abs() < 0.05, "rapier {dr:e}, elastic {de:e}");
}

/// The 10–90 % rise time and the overshoot of `y` on `cell` for 2 s of
/// `command(cell)`.
fn response<A: ArmPlant<6>>(
    mut c: Workcell<Free, 6, A>,
    mut command: impl FnMut(&Workcell<Free, 6, A>) -> Command,
    y: impl Fn(&Workcell<Free, 6, A>) -> f64,
    target: f64,
) -> (f64, f64) {
    let y0 = y(&c);
    let (mut t, mut v) = (vec![0.0], vec![y0]);
    for k in 1..=250 {
        let cmd = command(&c);
        c.period(&cmd);
        t.push(k as f64 * 0.008);
        v.push(y(&c));
    }
    let m = step_metrics(&t, &v, &StepSpec { t0: 0.0, initial: y0, target, band: 0.02 }).unwrap();
    (m.rise_time.unwrap_or(f64::NAN), m.overshoot_pct)
}

/// Rapier's rigid-body dynamics are the chain's: a unit torque on each
/// motor for 0.1 s from rest gives the joint velocities `(M(q0) + B)⁻¹ τ t`
/// of the URDF bodies and rotors within 1 % (the joint springs ring about
/// that; their stiffness makes the deviation small).
#[test]
fn multibody_dynamics_match_the_chain_inertia() {
    let s = setup();
    let m = s.arm.chain.mass_matrix(&s.q0) + nalgebra::Matrix6::from_diagonal(&s.elastic.motor_inertia);
    let inv = m.try_inverse().unwrap();
    for j in 0..6 {
        let mut r = s.rapier_arm(s.rapier_cfg());
        let mut tau = SVector::<f64, 6>::zeros();
        tau[j] = 1.0;
        for _ in 0..2000 {
            r.step(&tau, &Vector6::zeros());
        }
        let predicted = inv * tau * 0.1;
        let err = (r.link_velocity() - predicted).norm() / predicted.norm();
        println!("joint {j}: |q̇ − (M+B)⁻¹τt| / |(M+B)⁻¹τt| = {err:.4}");
        assert!(err < 0.01, "joint {j}: {err}");
    }
}

/// The 10–90 % rise time of the tool's `z` velocity under the velocity
/// loop `mapping` (gains of `s`) on the rigid-joint model `(M + B) q̈ = τ`
/// with the chain's full link inertia `M(q0)` or only its diagonal
/// (ElasticArm's model), the torque held over each 8 ms period (exact for
/// a rigid body: `q̇` grows linearly within the period).
fn rigid_velocity_rise(s: &common::Setup, mapping: Mapping, full: bool) -> f64 {
    let m = s.arm.chain.mass_matrix(&s.q0);
    let m = if full { m } else { nalgebra::Matrix6::from_diagonal(&m.diagonal()) };
    let inv = (m + nalgebra::Matrix6::from_diagonal(&s.elastic.motor_inertia)).try_inverse().unwrap();
    let j = s.arm.chain.jacobian(&s.q0);
    let c = s.loop_cfg(Mode::Velocity, mapping);
    let vd = Vector6::new(0.0, 0.0, 0.01, 0.0, 0.0, 0.0);
    let qd_ref = j.lu().solve(&vd).unwrap();
    let mut qd = SVector::<f64, 6>::zeros();
    let (mut t, mut y) = (vec![0.0], vec![0.0]);
    for k in 1..=250 {
        let tau = match mapping {
            Mapping::JacobianTranspose => j.transpose() * c.cartesian_gain.component_mul(&(vd - j * qd)),
            Mapping::JacobianInverse => c.joint_gain.component_mul(&(qd_ref - qd)),
        };
        qd += inv * tau * 0.008;
        t.push(k as f64 * 0.008);
        y.push((j * qd)[2]);
    }
    step_metrics(&t, &y, &StepSpec { t0: 0.0, initial: 0.0, target: 0.01, band: 0.02 }).unwrap().rise_time.unwrap()
}

/// Free motion: a 5 mm step of the TCP height under each of the six inner
/// loops of Pérez-Ubeda et al. 2020 (absolute and incremental position, and
/// a 10 mm/s velocity step, each by Jacobian transpose and inverse), same
/// gains, no contact.
///
/// - Position loops: the rapier arm's rise time is within 5 % of
///   ElasticArm's and its overshoot within 5 percentage points.
/// - Velocity loops: the plants disagree by more than 5 %, and the model
///   is the main cause: ElasticArm keeps only the diagonal of `M(q)` (the
///   low-speed assumption of Pérez-Ubeda et al. 2020 §4), the multibody has
///   the full, coupled inertia, and a velocity loop, without position
///   stiffness, feels the inertia directly. Jacobian inverse: rapier
///   0.117 s, ElasticArm 0.090 s (+31 %); the rigid-joint model
///   ([`rigid_velocity_rise`]) gives 0.121 s with the full and 0.097 s with
///   the diagonal inertia, and the ratio of the plants' rise times is
///   checked against the rigid model's within 10 %. Jacobian transpose:
///   rapier 0.414 s, ElasticArm 0.516 s (−20 %); the rigid model gives
///   0.505 s and 0.539 s, so the inertia explains only 6 % and rapier is
///   18 % faster than its own rigid model. It is not the engine's
///   integration (rapier's rigid dynamics match `(M + B)⁻¹ τ` to 0.5 %,
///   `multibody_dynamics_match_the_chain_inertia`, and a 10 µs step gives
///   the same 0.412 s); what is left is the joint springs' modes with the
///   full inertia under a sampled Cartesian loop near its damping limit
///   (`InnerLoopConfig::ur3`), not explained further yet. The bound here,
///   25 %, only guards that measured gap.
#[test]
fn inner_loop_steps_match_elastic_arm() {
    let s = setup();
    let z0 = pose_dz(0.0).translation.z;
    for mode in [Mode::AbsolutePosition, Mode::IncrementalPosition, Mode::Velocity] {
        for mapping in [Mapping::JacobianTranspose, Mapping::JacobianInverse] {
            let target = pose_dz(0.005);
            let run = |arm_is_rapier: bool| {
                let command = |c_pose: nalgebra::Isometry3<f64>| match mode {
                    Mode::AbsolutePosition => Command::Pose(target),
                    Mode::IncrementalPosition => Command::Increment(forcectl_model::pose_error(&c_pose, &target)),
                    Mode::Velocity => Command::Twist(Vector6::new(0.0, 0.0, 0.01, 0.0, 0.0, 0.0)),
                };
                let yz = |p: nalgebra::Isometry3<f64>, tw: Vector6<f64>| match mode {
                    Mode::Velocity => tw[2],
                    _ => p.translation.z,
                };
                let goal = match mode {
                    Mode::Velocity => 0.01,
                    _ => z0 + 0.005,
                };
                if arm_is_rapier {
                    let c = cell(s.rapier_arm(s.rapier_cfg()), s.inner(mode, mapping), Free);
                    response(
                        c,
                        |c| command(c.arm().tcp_pose()),
                        |c| {
                            yz(
                                c.arm().tcp_pose(),
                                c.arm().chain().jacobian(&c.arm().link_position()) * c.arm().link_velocity(),
                            )
                        },
                        goal,
                    )
                } else {
                    let c = cell(s.elastic_arm(), s.inner(mode, mapping), Free);
                    response(c, |c| command(c.arm().tcp_pose()), |c| yz(c.arm().tcp_pose(), c.arm().tcp_twist()), goal)
                }
            };
            let (tr_r, os_r) = run(true);
            let (tr_e, os_e) = run(false);
            println!(
                "{mode:?} {mapping:?}: rise {:.4} s rapier, {:.4} s elastic ({:+.1} %); overshoot {os_r:.2} % vs {os_e:.2} %",
                tr_r,
                tr_e,
                100.0 * (tr_r - tr_e) / tr_e
            );
            if mode == Mode::Velocity {
                let (full, diag) = (rigid_velocity_rise(&s, mapping, true), rigid_velocity_rise(&s, mapping, false));
                println!("  rigid model: full M {full:.4} s, diagonal M {diag:.4} s");
                if mapping == Mapping::JacobianInverse {
                    let (got, predicted) = (tr_r / tr_e, full / diag);
                    assert!((got / predicted - 1.0).abs() < 0.10, "{mode:?} {mapping:?}: ratio {got} vs {predicted}");
                } else {
                    assert!(((tr_r - tr_e) / tr_e).abs() < 0.25, "{mode:?} {mapping:?}: rise {tr_r} vs {tr_e}");
                }
            } else {
                assert!(((tr_r - tr_e) / tr_e).abs() < 0.05, "{mode:?} {mapping:?}: rise {tr_r} vs {tr_e}");
                assert!((os_r - os_e).abs() < 5.0, "{mode:?} {mapping:?}: overshoot {os_r} vs {os_e}");
            }
        }
    }
    let _ = STEP_NS;
}
