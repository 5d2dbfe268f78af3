//! The elastic-joint arm: conservation and decay, static deflection against
//! eq. 12, link vs motor encoders; Nemec & Zlajpah's joint stiffness matrix on the
//! RIKO-like arm.

use forcectl_model::pose_error;
use forcectl_model::stiffness::{cartesian_stiffness_at, joint_stiffness};
use forcectl_sim::plant::{ElasticArm, ElasticArmConfig};
use forcectl_sim::robot::ur3;
use nalgebra::{Matrix6, SVector, Vector6};

fn setup() -> (forcectl_model::Arm<6>, SVector<f64, 6>) {
    let arm = ur3::load().unwrap();
    let q0 = ur3::joints(&arm, &ur3::stroke_pose(0.05, ur3::STROKE_Z), &SVector::from(ur3::STROKE_SEED)).unwrap();
    (arm, q0)
}

/// Without damping or friction the exact discretisation conserves the
/// energy of a free oscillation (1e-9 relative over 1 s); with the
/// parameter file's damping the energy never increases and decays.
#[test]
fn free_response_conserves_or_decays() {
    let (arm, q0) = setup();
    let mut cfg = ElasticArmConfig::from_arm(&arm, &q0, 50_000);
    cfg.damping = SVector::zeros();
    let mut a = ElasticArm::new(cfg.clone()).unwrap();
    let theta = q0 + SVector::from([1e-3, -2e-3, 1e-3, 3e-3, -1e-3, 2e-3]);
    a.set_state(&q0, &theta, &SVector::zeros(), &SVector::zeros());
    let e0 = a.energy();
    let k: f64 = (0..6).map(|i| 0.5 * cfg.stiffness[i] * (theta[i] - q0[i]).powi(2)).sum();
    assert!((e0 - k).abs() < 1e-12 * k);
    for _ in 0..20_000 {
        a.step(&SVector::zeros(), &SVector::zeros());
    }
    assert!((a.energy() - e0).abs() < 1e-9 * e0, "{} vs {e0}", a.energy());

    let mut d = ElasticArm::new(ElasticArmConfig::from_arm(&arm, &q0, 50_000)).unwrap();
    d.set_state(&q0, &theta, &SVector::zeros(), &SVector::zeros());
    let mut last = d.energy();
    for _ in 0..20_000 {
        d.step(&SVector::zeros(), &SVector::zeros());
        assert!(d.energy() <= last * (1.0 + 1e-12));
        last = d.energy();
    }
    // 5 % damping of modes at 37–531 Hz: after 1 s nothing is left.
    assert!(last < 1e-6 * e0, "{last} of {e0}");
}

/// Static deflection under a wrench: with the motors held (a stiff PD on
/// the motor encoders, every fine step), the springs wind up by `K⁻¹ Jᵀ w`
/// — the link encoders read the motor encoders plus that deflection — and
/// the tool, seen from where the motor positions would put it, deflects by
/// `K_x⁻¹ w`, with `K_x = J⁻ᵀ K_q J⁻¹` of eq. 12 (within 1 %).
#[test]
fn static_deflection_is_eq12() {
    let (arm, q0) = setup();
    let cfg = ElasticArmConfig::from_arm(&arm, &q0, 50_000);
    let mut a = ElasticArm::new(cfg.clone()).unwrap();
    a.rest_at(&q0);
    let w = Vector6::new(1.0, -2.0, 10.0, 0.05, -0.1, 0.02);
    let km = 1e4;
    let dm = cfg.motor_inertia.map(|b| 2.0 * (km * b).sqrt());
    for _ in 0..40_000 {
        let tau = (q0 - a.motor_position()) * km - dm.component_mul(&a.motor_velocity());
        a.step_wrench(&tau, &w);
    }
    let (q, th) = (a.link_position(), a.motor_position());
    let jt_w = a.jacobian().transpose() * w;
    let expected = jt_w.component_div(&cfg.stiffness);
    assert!(((q - th) - expected).norm() < 1e-3 * expected.norm(), "{:?} vs {:?}", q - th, expected);
    let dx = pose_error(&arm.chain.fk(&th), &arm.chain.fk(&q));
    let kx = cartesian_stiffness_at(&arm.chain, &th, &arm.params.stiffness_matrix()).unwrap();
    let want = kx.try_inverse().unwrap() * w;
    println!("deflection {:?}\nexpected   {:?}", dx.as_slice(), want.as_slice());
    assert!((dx - want).norm() < 0.01 * want.norm());
    // The spring torques carry the wrench: K (θ − q) = −Jᵀ w.
    assert!((a.spring_torque() + jt_w).norm() < 1e-3 * jt_w.norm());
}

/// Bad parameters are refused with the field and joint named.
#[test]
fn refuses_bad_parameters() {
    let (arm, q0) = setup();
    let mut cfg = ElasticArmConfig::from_arm(&arm, &q0, 50_000);
    cfg.stiffness[3] = 0.0;
    let e = ElasticArm::new(cfg.clone()).unwrap_err();
    assert_eq!((e.field, e.axis), ("stiffness", Some(3)));
    cfg.stiffness[3] = 2729.0;
    cfg.step_ns = 0;
    assert_eq!(ElasticArm::new(cfg).unwrap_err().field, "step_ns");
}

/// Nemec & Zlajpah 1994 §2.2, eq. 13: on the RIKO-like arm the sensor/environment
/// stiffness K_sc (1e5 N/m along the tool's z, the contact normal) appears
/// in joint space as `K_sq = Jᵀ K_sc J`. A point contact along one normal
/// makes it rank one, so it couples every pair of joints that move the tool
/// along the normal fully (`|K_ij| = √(K_ii K_jj)`). Through the high gears
/// the coupling reaches the motors divided by `n²`: relative to each
/// joint's own gear stiffness it is small, which is Nemec & Zlajpah's argument that
/// the single-joint design carries over.
#[test]
fn riko_joint_stiffness_matrix_cross_coupling() {
    let riko = forcectl_sim::robot::models::riko106().unwrap();
    let q = SVector::<f64, 6>::from([0.2, -0.6, 0.9, 0.1, 0.8, 0.0]);
    let j = riko.chain.jacobian(&q);
    let n = riko.chain.fk(&q).rotation * nalgebra::Vector3::z();
    let k_se = 1e5;
    let mut k_sc = Matrix6::zeros();
    k_sc.fixed_view_mut::<3, 3>(0, 0).copy_from(&(n * n.transpose() * k_se));
    let k_sq = joint_stiffness(&j, &k_sc);
    // Independent: K_sq = k (Jᵀn)(Jᵀn)ᵀ.
    let a = j.fixed_rows::<3>(0).transpose() * n;
    assert!((k_sq - a * a.transpose() * k_se).norm() < 1e-9 * k_sq.norm());
    println!("K_sq (N m/rad):\n{k_sq:.1}");
    for i in 0..6 {
        for jj in 0..6 {
            let (kii, kjj) = (k_sq[(i, i)], k_sq[(jj, jj)]);
            if kii > 1e-6 * k_sq.norm() && kjj > 1e-6 * k_sq.norm() {
                assert!((k_sq[(i, jj)].abs() - (kii * kjj).sqrt()).abs() < 1e-9 * k_sq.norm());
            }
        }
    }
    // Relative to the gear stiffness of each joint (N m/rad at the joint).
    let rel: Vec<f64> = (0..6).map(|i| k_sq[(i, i)] / riko.params.stiffness[i]).collect();
    println!("K_sq,ii / k_gear,i = {rel:.3?}");
    assert!(rel.iter().all(|r| *r < 1.0));
}
