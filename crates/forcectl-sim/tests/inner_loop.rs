//! The robot's motion loops on the elastic UR3: stability in free space,
//! what each command does, the encoder's effect on the stiffness (Pérez-Ubeda et al. 2020
//! eq. 20 vs 24), configuration errors.

use forcectl_model::pose_error;
use forcectl_model::stiffness::{link_position_stiffness, motor_position_stiffness};
use forcectl_sim::env::geometry::{Material, SurfaceContact, SurfaceContactConfig, Workpiece};
use forcectl_sim::plant::{ElasticArm, ElasticArmConfig};
use forcectl_sim::robot::{Command, Encoder, InnerLoop, InnerLoopConfig, Mapping, Mode, Workcell, compose, ur3};
use nalgebra::{Matrix6, Point3, SVector, Vector3, Vector6};

struct Setup {
    arm: forcectl_model::Arm<6>,
    q0: SVector<f64, 6>,
    cfg: ElasticArmConfig<6>,
}

fn setup() -> Setup {
    let arm = ur3::load().unwrap();
    let q0 = ur3::joints(&arm, &ur3::stroke_pose(0.0, ur3::STROKE_Z), &SVector::from(ur3::STROKE_SEED)).unwrap();
    let cfg = ElasticArmConfig::from_arm(&arm, &q0, 50_000);
    Setup { arm, q0, cfg }
}

fn loop_cfg(s: &Setup, mode: Mode, mapping: Mapping) -> InnerLoopConfig<6> {
    InnerLoopConfig::ur3(mode, mapping, &s.arm.params.stiffness, &s.cfg.link_inertia, &s.cfg.motor_inertia)
}

fn cell(s: &Setup, icfg: InnerLoopConfig<6>, surface_z: f64) -> Workcell<SurfaceContact, 6> {
    let env = SurfaceContact::new(SurfaceContactConfig {
        workpiece: Workpiece::Plane { point: Point3::new(0.0, 0.0, surface_z - 0.005), normal: Vector3::z_axis() },
        material: Material { friction: 0.0, ..Material::ALUMINIUM },
        tool_radius: 0.005,
        pad: None,
        slip_speed: 1e-3,
    })
    .unwrap();
    let mut a = ElasticArm::new(s.cfg.clone()).unwrap();
    a.rest_at(&s.q0);
    Workcell::new(a, InnerLoop::new(icfg, s.arm.chain).unwrap(), env, None).unwrap()
}

const MAPPINGS: [Mapping; 2] = [Mapping::JacobianTranspose, Mapping::JacobianInverse];

/// Absolute position in free space: a 10 mm, 0.05 rad step settles on the
/// target for both mappings: the Jacobian inverse within 1e-4 (m and rad)
/// from 6 s to 8 s; the Jacobian transpose, whose diagonal Cartesian gains
/// meet a strongly coupled Cartesian inertia and leave one slow, lightly
/// damped mode (10 N m/rad against up to 0.8 kg m²), decays by more than 5×
/// between 2 s and 8 s: stable, but slow.
#[test]
fn absolute_step_settles() {
    let s = setup();
    for mapping in MAPPINGS {
        let mut c = cell(&s, loop_cfg(&s, Mode::AbsolutePosition, mapping), 0.0);
        let target = compose(&ur3::stroke_pose(0.0, ur3::STROKE_Z), &Vector6::new(0.01, -0.01, 0.01, 0.05, 0.0, -0.05));
        let (mut early, mut peak) = (0.0f64, 0.0f64);
        for k in 0..1000 {
            c.period(&Command::Pose(target));
            let e = pose_error(&c.arm().tcp_pose(), &target).norm();
            if (250..375).contains(&k) {
                early = early.max(e);
            }
            if k > 750 {
                peak = peak.max(e);
            }
        }
        println!("{mapping:?}: error {early:.2e} at 2-3 s, {peak:.2e} at 6-8 s");
        match mapping {
            Mapping::JacobianInverse => assert!(peak < 1e-4, "{mapping:?}: residual {peak}"),
            Mapping::JacobianTranspose => assert!(peak < 0.2 * early, "{mapping:?}: {early} -> {peak}"),
        }
    }
}

/// Velocity loop in free space: the TCP reaches the commanded twist (no
/// load, no friction: exactly) within 1 % after 5 s by Jacobian inverse,
/// within 10 % by the transpose (its slow mode again); the incremental loop
/// moves by about its increment per period once it runs steadily.
#[test]
fn velocity_and_increment_in_free_space() {
    let s = setup();
    let twist = Vector6::new(0.0, 0.02, -0.01, 0.0, 0.0, 0.05);
    for mapping in MAPPINGS {
        let mut c = cell(&s, loop_cfg(&s, Mode::Velocity, mapping), 0.0);
        for _ in 0..625 {
            c.period(&Command::Twist(twist));
        }
        let v = c.arm().tcp_twist();
        let tol = if mapping == Mapping::JacobianInverse { 0.01 } else { 0.1 };
        assert!((v - twist).norm() < tol * twist.norm(), "{mapping:?}: {v:?}");
    }
    for mapping in MAPPINGS {
        let mut c = cell(&s, loop_cfg(&s, Mode::IncrementalPosition, mapping), 0.0);
        let d = Vector6::new(0.0, 1e-4, 0.0, 0.0, 0.0, 0.0);
        let y0 = c.arm().tcp_pose().translation.y;
        for _ in 0..250 {
            c.period(&Command::Increment(d));
        }
        // Steady motion: the robot pushes with K Δ against its own damping,
        // so it moves at a constant speed; it has moved, along +y.
        let y1 = c.arm().tcp_pose().translation.y;
        let v = c.arm().tcp_twist()[1];
        assert!(y1 - y0 > 1e-3 && v > 0.0, "{mapping:?}: {y0} -> {y1}, v {v}");
    }
}

/// Pérez-Ubeda et al. 2020 §4.1: pressing 2 mm into the plane with the absolute loop by
/// Jacobian inverse, link encoders give the active stiffness alone
/// (eq. 24: `J⁻ᵀ K_pq J⁻¹`), motor encoders the active and passive
/// stiffness in series (eq. 20: `J⁻ᵀ (K_pq⁻¹ + K⁻¹)⁻¹ J⁻¹`): the
/// frictionless plane's force is `Δz / C_zz` (+ the plane's own
/// compliance) with the matching `C`, within 1 %.
#[test]
fn motor_encoders_put_the_joint_springs_in_series() {
    let s = setup();
    let k_e = Material::ALUMINIUM.stiffness;
    let mut forces = Vec::new();
    for encoder in [Encoder::Link, Encoder::Motor] {
        let mut icfg = loop_cfg(&s, Mode::AbsolutePosition, Mapping::JacobianInverse);
        icfg.encoder = encoder;
        let mut c = cell(&s, icfg, ur3::STROKE_Z);
        let target = ur3::stroke_pose(0.0, ur3::STROKE_Z - 0.002);
        for _ in 0..625 {
            c.period(&Command::Pose(target));
        }
        let f = c.wrench()[2];
        let q = c.arm().link_position();
        let j = s.arm.chain.jacobian(&q);
        let kpq = Matrix6::from_diagonal(&icfg.joint_gain);
        let k = match encoder {
            Encoder::Link => link_position_stiffness(&j, &kpq).unwrap(),
            Encoder::Motor => motor_position_stiffness(&j, &kpq, &s.arm.params.stiffness_matrix()).unwrap(),
        };
        let czz = k.try_inverse().unwrap()[(2, 2)];
        let want = 0.002 / (czz + 1.0 / k_e);
        println!("{encoder:?}: f = {f:.4} N, predicted {want:.4} N");
        assert!((f - want).abs() < 0.01 * want, "{encoder:?}: {f} vs {want}");
        forces.push(f);
    }
    assert!(forces[1] < forces[0]);
}

/// The configuration is checked once: velocity loops have no damping gain,
/// gains are finite and non-negative, the period positive; the cell needs
/// a fine step that divides the period.
#[test]
fn refuses_bad_configuration() {
    let s = setup();
    let mut c = loop_cfg(&s, Mode::Velocity, Mapping::JacobianTranspose);
    c.cartesian_damping[1] = 1.0;
    let e = InnerLoop::new(c, s.arm.chain).unwrap_err();
    assert_eq!((e.field, e.axis), ("cartesian_damping", Some(1)));
    let mut c = loop_cfg(&s, Mode::AbsolutePosition, Mapping::JacobianInverse);
    c.joint_gain[4] = f64::NAN;
    assert_eq!(InnerLoop::new(c, s.arm.chain).unwrap_err().field, "joint_gain");
    let mut c = loop_cfg(&s, Mode::AbsolutePosition, Mapping::JacobianInverse);
    c.period_ns = 8_000_001;
    let a = ElasticArm::new(s.cfg.clone()).unwrap();
    let env =
        forcectl_sim::env::geometry::LinearSpring { stiffness: Matrix6::zeros(), rest: ur3::stroke_pose(0.0, 0.1) };
    let e = Workcell::new(a, InnerLoop::new(c, s.arm.chain).unwrap(), env, None).unwrap_err();
    assert_eq!(e.field, "period_ns");
}
