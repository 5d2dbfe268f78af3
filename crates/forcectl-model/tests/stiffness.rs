//! The stiffness maps of Pérez-Ubeda et al. 2020 §4.1 and Nemec & Zlajpah 1994 eq. 13 against the physics
//! they describe: deflections measured with forward kinematics under joint
//! springs, equilibria under a preload, closed forms for series springs, and
//! the pose dependence of K_z along the polishing stroke (Pérez-Ubeda et al. 2020 Fig. 7).

mod common;

use std::f64::consts::PI;

use common::{rel, ur3};
use forcectl_model::stiffness::{
    cartesian_stiffness, cartesian_stiffness_at, cartesian_stiffness_loaded, cartesian_stiffness_loaded_at,
    geometric_stiffness, joint_stiffness, link_position_stiffness, motor_position_stiffness, series,
    velocity_integral_stiffness,
};
use forcectl_model::{Chain, IkConfig, Joint, JointKind, Limits, LinkInertia, pose_error};
use nalgebra::{
    Isometry3, Matrix2, Matrix3, Matrix6, SMatrix, SVector, Translation3, UnitQuaternion, Vector2, Vector3,
};
use proptest::prelude::*;

type V6 = SVector<f64, 6>;

fn q6() -> impl Strategy<Value = V6> {
    proptest::array::uniform6(-PI..PI).prop_map(SVector::from)
}

/// A wrench of up to 50 N and 5 N m per axis.
fn wrench() -> impl Strategy<Value = V6> {
    (proptest::array::uniform3(-50.0..50.0f64), proptest::array::uniform3(-5.0..5.0f64))
        .prop_map(|(f, m)| V6::new(f[0], f[1], f[2], m[0], m[1], m[2]))
}

/// Frobenius condition number of J.
fn cond(j: &Matrix6<f64>) -> f64 {
    j.try_inverse().map_or(f64::INFINITY, |inv| j.norm() * inv.norm())
}

/// The TCP displacement for joint displacement ±dq around q, by central
/// differences of forward kinematics (error O(|dq|³)).
fn central_dx(chain: &Chain<f64, 6>, q: &V6, dq: &V6) -> V6 {
    pose_error(&chain.fk(&(q - dq)), &chain.fk(&(q + dq))) / 2.0
}

proptest! {
    #![proptest_config(common::cases(30))]

    /// Eq. 12: load the UR3's TCP with a wrench f; the joints (Table 5
    /// stiffness) yield by Δq = K_q⁻¹ Jᵀ f; forward kinematics gives the TCP
    /// displacement Δx (central differences, |Δq| = 1e-5 rad); then
    /// K_x Δx = f (relative 1e-5, at poses with cond(J) < 1e3: K_x's
    /// condition number amplifies the rounding of Δx).
    #[test]
    fn eq12_maps_measured_deflection_to_the_load(q in q6(), f in wrench()) {
        let arm = ur3();
        let j = arm.chain.jacobian(&q);
        prop_assume!(cond(&j) < 1e3 && f.norm() > 1.0);
        let k_q = arm.params.stiffness_matrix();
        let dq = k_q.try_inverse().unwrap() * j.transpose() * f;
        let scale = 1e-5 / dq.norm();
        let dx = central_dx(&arm.chain, &q, &(dq * scale));
        let k_x = cartesian_stiffness_at(&arm.chain, &q, &k_q).unwrap();
        prop_assert!(rel(&(k_x * dx), &(f * scale), 0.0) < 1e-5, "{}", rel(&(k_x * dx), &(f * scale), 0.0));
        // K_x is symmetric positive definite, as J⁻ᵀ K_q J⁻¹ with K_q > 0 must be.
        prop_assert!((k_x - k_x.transpose()).norm() <= 1e-9 * k_x.norm());
        prop_assert!(k_x.cholesky().is_some());
    }

    /// Eq. 14 with f = 0 is eq. 12: K_g vanishes and the matrices agree.
    #[test]
    fn eq14_without_load_is_eq12(q in q6()) {
        let arm = ur3();
        prop_assume!(cond(&arm.chain.jacobian(&q)) < 1e3);
        let k_q = arm.params.stiffness_matrix();
        prop_assert_eq!(geometric_stiffness(&arm.chain, &q, &V6::zeros()), Matrix6::zeros());
        let k12 = cartesian_stiffness_at(&arm.chain, &q, &k_q).unwrap();
        let k14 = cartesian_stiffness_loaded_at(&arm.chain, &q, &k_q, &V6::zeros()).unwrap();
        prop_assert_eq!(k12, k14);
    }

    /// Eq. 14 under a preload f0: deflect the joints by ±dq and ±2 dq
    /// (|dq| = 1e-4 rad) from a pose where the springs balance f0
    /// (τ0 = J(q)ᵀ f0); the new balancing wrench is
    /// f± = J(q±dq)⁻ᵀ (τ0 ± K_q dq). The measured stiffness Δf/Δx is eq. 14
    /// (relative 1e-6), not eq. 12, which misses it by the geometric term
    /// (10× larger error at least, for a preload of more than 20 N).
    #[test]
    fn eq14_is_the_stiffness_under_preload(q in q6(), f0 in wrench(), dir in proptest::array::uniform6(-1.0..1.0f64)) {
        let arm = ur3();
        let j = arm.chain.jacobian(&q);
        prop_assume!(cond(&j) < 1e3 && f0.fixed_rows::<3>(0).norm() > 20.0);
        let k_q = arm.params.stiffness_matrix();
        let dq = V6::from(dir).normalize() * 1e-4;
        let tau0 = j.transpose() * f0;
        let balance = |q: &V6, tau: &V6| arm.chain.jacobian(q).transpose().lu().solve(tau).unwrap();
        // Richardson's combination of the central differences at dq and 2 dq,
        // (8 c(dq) − c(2 dq)) / 6: error O(|dq|⁵) instead of O(|dq|³), so
        // that dq can be large enough for rounding not to matter (with plain
        // central differences at 1e-6 rad, rounding amplified by cond(J) up
        // to 1e3 reached 1.1e-6 at some poses).
        let central_df = |dq: &V6| (balance(&(q + dq), &(tau0 + k_q * dq)) - balance(&(q - dq), &(tau0 - k_q * dq))) / 2.0;
        let df = (central_df(&dq) * 8.0 - central_df(&(dq * 2.0))) / 6.0;
        let dx = (central_dx(&arm.chain, &q, &dq) * 8.0 - central_dx(&arm.chain, &q, &(dq * 2.0))) / 6.0;
        let k14 = cartesian_stiffness_loaded_at(&arm.chain, &q, &k_q, &f0).unwrap();
        let k12 = cartesian_stiffness_at(&arm.chain, &q, &k_q).unwrap();
        let e14 = rel(&(k14 * dx), &df, 0.0);
        let e12 = rel(&(k12 * dx), &df, 0.0);
        prop_assert!(e14 < 1e-6, "eq. 14 error {e14}");
        prop_assert!(e12 > 10.0 * e14, "eq. 12 error {e12} vs eq. 14 error {e14}");
    }

    /// K_g = [∂Jᵀ/∂q_n f] against central differences of J(q)ᵀ f (1e-6 N m/rad);
    /// for a pure force it is the Hessian of f·p(q) (second differences,
    /// h = 1e-4: 1e-5 N m/rad) and symmetric.
    #[test]
    fn geometric_stiffness_is_the_derivative_of_the_joint_torques(q in q6(), f in wrench()) {
        let arm = ur3();
        let kg = geometric_stiffness(&arm.chain, &q, &f);
        for n in 0..6 {
            let (mut qp, mut qm) = (q, q);
            qp[n] += 1e-6;
            qm[n] -= 1e-6;
            let fd = (arm.chain.jacobian(&qp).transpose() * f - arm.chain.jacobian(&qm).transpose() * f) / 2e-6;
            prop_assert!((kg.column(n) - fd).amax() < 1e-6);
        }
        let force = V6::new(f[0], f[1], f[2], 0.0, 0.0, 0.0);
        let kg = geometric_stiffness(&arm.chain, &q, &force);
        let phi = |q: &V6| force.fixed_rows::<3>(0).dot(&arm.chain.fk(q).translation.vector);
        let h = 1e-4;
        for a in 0..6 {
            for b in 0..6 {
                let e = |i: usize| V6::from_fn(|r, _| if r == i { h } else { 0.0 });
                let hess = (phi(&(q + e(a) + e(b))) - phi(&(q + e(a) - e(b))) - phi(&(q - e(a) + e(b)))
                    + phi(&(q - e(a) - e(b))))
                    / (4.0 * h * h);
                prop_assert!((kg[(a, b)] - hess).abs() < 1e-5, "({a}, {b}): {} vs {hess}", kg[(a, b)]);
            }
        }
        prop_assert!((kg - kg.transpose()).amax() < 1e-12);
    }

    /// Eq. 20: motor-side position control, active (K_pθ) and passive (K)
    /// stiffness in series. Diagonal case entry by entry a b / (a + b); the
    /// series deflection Δq = (K_pθ⁻¹ + K⁻¹) Jᵀ f measured with forward
    /// kinematics gives back f (relative 1e-5, |Δq| = 1e-5 rad).
    #[test]
    fn eq20_series_combination(
        q in q6(),
        f in wrench(),
        active in proptest::array::uniform6(1e3..1e5f64),
    ) {
        let arm = ur3();
        let j = arm.chain.jacobian(&q);
        prop_assume!(cond(&j) < 1e3 && f.norm() > 1.0);
        let k = arm.params.stiffness;
        let a = V6::from(active);
        let s = series(&Matrix6::from_diagonal(&a), &Matrix6::from_diagonal(&k)).unwrap();
        let closed = Matrix6::from_diagonal(&V6::from_fn(|i, _| a[i] * k[i] / (a[i] + k[i])));
        prop_assert!(rel(&s, &closed, 0.0) < 1e-14);
        let k_x = motor_position_stiffness(&j, &Matrix6::from_diagonal(&a), &Matrix6::from_diagonal(&k)).unwrap();
        prop_assert!(rel(&k_x, &cartesian_stiffness(&j, &closed).unwrap(), 0.0) < 1e-12);
        let compliance = V6::from_fn(|i, _| 1.0 / a[i] + 1.0 / k[i]);
        let dq = (j.transpose() * f).component_mul(&compliance);
        let scale = 1e-5 / dq.norm();
        let dx = central_dx(&arm.chain, &q, &(dq * scale));
        prop_assert!(rel(&(k_x * dx), &(f * scale), 0.0) < 1e-5);
    }

    /// Eq. 24 and 32 at steady state, in Pérez-Ubeda et al.'s own form: the link
    /// position loop leaves q = q_d − K_pq⁻¹ Jᵀ f (eq. 23), the PI velocity
    /// loop q = q_d + K_iq⁻¹ (K_pq q̇_d − Jᵀ f) (eq. 30); with Δx = x_d − x
    /// from forward kinematics, f = K_x Δx (eq. 24) and f = K_x Δx +
    /// J⁻ᵀ K_pq q̇_d (eq. 31–32). Δx is taken centrally, from the loads f and
    /// −f (deflections of 1e-5 rad): relative 1e-5.
    #[test]
    fn eq24_and_eq32_steady_state(
        q_d in q6(),
        f in wrench(),
        qd_d in proptest::array::uniform6(-1.0..1.0f64),
    ) {
        let arm = ur3();
        let j = arm.chain.jacobian(&q_d);
        prop_assume!(cond(&j) < 1e3 && f.norm() > 1.0);
        let k_pq = Matrix6::from_diagonal(&V6::new(4e4, 4e4, 2e4, 5e3, 5e3, 5e3));
        let k_iq = Matrix6::from_diagonal(&V6::new(9e4, 8e4, 3e4, 1e4, 1e4, 8e3));
        let jt = j.transpose();

        let f = f * (1e-5 / (k_pq.try_inverse().unwrap() * jt * f).norm());
        let q_of = |f: &V6| q_d - k_pq.try_inverse().unwrap() * jt * f;
        // (x_d − x(f) + x(−f) − x_d) / 2
        let dx = pose_error(&arm.chain.fk(&q_of(&f)), &arm.chain.fk(&q_of(&-f))) / 2.0;
        let k24 = link_position_stiffness(&j, &k_pq).unwrap();
        prop_assert!(rel(&(k24 * dx), &f, 0.0) < 1e-5, "eq. 24: {}", rel(&(k24 * dx), &f, 0.0));

        let qd_d = V6::from(qd_d) * 1e-5;
        let q_of = |f: &V6, qd: &V6| q_d + k_iq.try_inverse().unwrap() * (k_pq * qd - jt * f);
        let dx = pose_error(&arm.chain.fk(&q_of(&f, &qd_d)), &arm.chain.fk(&q_of(&-f, &-qd_d))) / 2.0;
        let k32 = velocity_integral_stiffness(&j, &k_iq).unwrap();
        let bias = jt.try_inverse().unwrap() * k_pq * qd_d;
        prop_assert!(rel(&(k32 * dx + bias), &f, 0.0) < 1e-5, "eq. 32: {}", rel(&(k32 * dx + bias), &f, 0.0));
    }

    /// Nemec & Zlajpah 1994 eq. 13: a Cartesian spring K_sc at the tool seen from the
    /// joints, K_sq = Jᵀ K_sc J: the joint torques Jᵀ K_sc Δx of a
    /// deflection Δx measured by forward kinematics equal K_sq Δq (relative
    /// 1e-6).
    #[test]
    fn nemec1994_eq13_joint_stiffness(q in q6(), dir in proptest::array::uniform6(-1.0..1.0f64), diag in proptest::array::uniform6(1e2..1e5f64)) {
        let arm = ur3();
        let k_sc = Matrix6::from_diagonal(&V6::from(diag));
        let j = arm.chain.jacobian(&q);
        let k_sq = joint_stiffness(&j, &k_sc);
        let dq = V6::from(dir).normalize() * 1e-6;
        let tau = j.transpose() * k_sc * central_dx(&arm.chain, &q, &dq);
        prop_assert!(rel(&tau, &(k_sq * dq), 1e-12) < 1e-6);
        prop_assert!((k_sq - k_sq.transpose()).amax() <= 1e-9 * k_sq.amax());
    }
}

/// Series springs: (A⁻¹ + B⁻¹)⁻¹ for general symmetric positive definite
/// matrices, and a zero spring on either side gives zero.
#[test]
fn series_of_general_and_zero_springs() {
    let a = Matrix3::new(4.0, 1.0, 0.5, 1.0, 3.0, 0.2, 0.5, 0.2, 2.0);
    let b = Matrix3::new(2.0, -0.3, 0.0, -0.3, 5.0, 1.0, 0.0, 1.0, 1.5);
    let want = (a.try_inverse().unwrap() + b.try_inverse().unwrap()).try_inverse().unwrap();
    let got = series(&a, &b).unwrap();
    assert!(rel(&got, &want, 0.0) < 1e-14);
    assert_eq!(series(&Matrix3::zeros(), &b).unwrap(), Matrix3::zeros());
    assert_eq!(series(&a, &Matrix3::zeros()).unwrap(), Matrix3::zeros());
    assert!(series(&Matrix3::<f64>::zeros(), &Matrix3::zeros()).is_none());
    // Two 1000 N m/rad springs in series: 500.
    let s = series(&Matrix2::from_diagonal_element(1000.0), &Matrix2::from_diagonal_element(1000.0)).unwrap();
    assert_eq!(s, Matrix2::from_diagonal_element(500.0));
}

/// Nemec & Zlajpah 1994 eq. 13 for a planar two-link arm by hand (links 0.3 m, 0.2 m,
/// q = (0, π/2)): J's x, y and rz rows are (−0.2, −0.2), (0.3, 0), (1, 1);
/// K_sc = diag(100, 200, 0, 0, 0, 5) gives K_sq = [[27, 9], [9, 9]].
#[test]
fn nemec1994_eq13_planar_by_hand() {
    let joint = |x: f64| Joint {
        kind: JointKind::Revolute,
        origin: Isometry3::translation(x, 0.0, 0.0),
        axis: Vector3::z_axis(),
        limits: Limits::unlimited(),
    };
    let arm =
        Chain::new([joint(0.0), joint(0.3)], [LinkInertia::zero(); 2], Isometry3::translation(0.2, 0.0, 0.0)).unwrap();
    let j = arm.jacobian(&Vector2::new(0.0, PI / 2.0));
    let k_sc = Matrix6::from_diagonal(&V6::new(100.0, 200.0, 0.0, 0.0, 0.0, 5.0));
    let k_sq = joint_stiffness(&j, &k_sc);
    assert!((k_sq - Matrix2::new(27.0, 9.0, 9.0, 9.0)).amax() < 1e-12, "{k_sq}");
}

/// A singular Jacobian gives no Cartesian stiffness: the UR3 stretched out
/// (q = 0, elbow straight) and with the wrist aligned (q5 = 0).
#[test]
fn singular_poses_have_no_cartesian_stiffness() {
    let arm = ur3();
    let k_q = arm.params.stiffness_matrix();
    for q in [[0.0; 6], [0.3, -1.0, 0.0, -1.0, 1.2, 0.0], [0.3, -1.0, 1.2, -1.0, 0.0, 0.0]] {
        let q = V6::from(q);
        assert!(cartesian_stiffness_at(&arm.chain, &q, &k_q).is_none(), "q = {q:?}");
        assert!(cartesian_stiffness_loaded_at(&arm.chain, &q, &k_q, &V6::repeat(1.0)).is_none());
        assert!(motor_position_stiffness(&arm.chain.jacobian(&q), &k_q, &k_q).is_none());
    }
    assert!(cartesian_stiffness(&Matrix2::new(1.0, 2.0, 2.0, 4.0), &Matrix2::identity()).is_none());
    assert!(cartesian_stiffness_loaded(&Matrix2::<f64>::zeros(), &Matrix2::identity(), &Matrix2::zeros()).is_none());
}

/// The f32 path agrees with f64 within f32 precision (relative 1e-3 on a
/// well-conditioned pose; J is inverted, so the error is cond(J) ε).
#[test]
fn f32_stiffness_agrees_with_f64() {
    let arm = ur3();
    let q = V6::from([0.2, -1.2, 1.5, -1.9, -1.5, 0.3]);
    let k_q = arm.params.stiffness_matrix();
    let k64 = cartesian_stiffness_at(&arm.chain, &q, &k_q).unwrap();
    let c32: Chain<f32, 6> = arm.chain.cast();
    let k32 = cartesian_stiffness_at(&c32, &q.map(|v| v as f32), &k_q.map(|v| v as f32)).unwrap().map(f64::from);
    assert!(rel(&k32, &k64, 0.0) < 1e-3, "{}", rel(&k32, &k64, 0.0));
}

/// Pérez-Ubeda et al. 2020 Fig. 7's mechanism. The UR3 polishes with the tool pointing down
/// at x = −0.30 m, z = 0.10 m and moves laterally along y from −0.20 m to
/// +0.20 m. Along the stroke the joint configuration changes, so eq. 12's
/// K_z = K_x[z, z] with Table 5's joint stiffness changes: it peaks mid-
/// stroke and falls towards both ends, by more than 20 % of its peak. The
/// pose is symmetric about the base z axis, so K_z(y) = K_z(−y). The end
/// value is checked against an independent estimate from inverse
/// kinematics alone: K_z = Σ k_i (∂q_i/∂z)² with ∂q/∂z by finite
/// differences of IK solutions.
#[test]
fn kz_varies_along_the_lateral_stroke() {
    let arm = ur3();
    let k_q = arm.params.stiffness_matrix();
    let down = UnitQuaternion::from_euler_angles(PI, 0.0, 0.0);
    let target = |y: f64, z: f64| Isometry3::from_parts(Translation3::new(-0.30, y, z), down);
    let ik = IkConfig::default();
    let mut seed = V6::from([0.3, -1.3, 1.8, -2.1, -PI / 2.0, 1.8]);
    let mut kz = Vec::new();
    println!("   y [m]    K_z [N/m]   (UR3, eq. 12, Table 5 stiffness, TCP 0.10 m)");
    for i in 0..=40 {
        let y = -0.20 + 0.01 * i as f64;
        let q = arm.chain.inverse_kinematics(&target(y, 0.10), &seed, &ik).unwrap();
        assert!(arm.chain.within_limits(&q));
        let k = cartesian_stiffness_at(&arm.chain, &q, &k_q).unwrap()[(2, 2)];
        println!("  {y:+.2}    {k:10.1}");
        kz.push(k);
        seed = q;
    }
    let max = kz.iter().cloned().fold(f64::MIN, f64::max);
    let min = kz.iter().cloned().fold(f64::MAX, f64::min);
    println!("  K_z from {min:.0} to {max:.0} N/m: {:.1} % of the peak", 100.0 * (max - min) / max);
    assert!((max - min) / max > 0.20);
    // Peak in the middle, falling monotonically towards both ends.
    assert_eq!(kz[20], max);
    for i in 0..20 {
        assert!(kz[i] < kz[i + 1] && kz[40 - i] < kz[39 - i], "not monotonic at step {i}");
        assert!((kz[i] - kz[40 - i]).abs() < 1e-6 * max, "not symmetric at step {i}");
    }
    // Independent check at the end of the stroke.
    let q = arm.chain.inverse_kinematics(&target(0.20, 0.10), &seed, &ik).unwrap();
    let h = 1e-6;
    let qp = arm.chain.inverse_kinematics(&target(0.20, 0.10 + h), &q, &ik).unwrap();
    let qm = arm.chain.inverse_kinematics(&target(0.20, 0.10 - h), &q, &ik).unwrap();
    let dq_dz = (qp - qm) / (2.0 * h);
    let kz_ik: f64 = (0..6).map(|i| arm.params.stiffness[i] * dq_dz[i] * dq_dz[i]).sum();
    assert!((kz_ik - kz[40]).abs() < 1e-4 * kz[40], "{kz_ik} vs {}", kz[40]);
}

/// The matrix-level maps for a non-6 dimension (a planar arm's 2×2
/// translational Jacobian) are the hand-computed congruence.
#[test]
fn planar_cartesian_stiffness_by_hand() {
    let j = Matrix2::new(-0.2, -0.2, 0.3, 0.0);
    let k = cartesian_stiffness(&j, &Matrix2::from_diagonal_element(1000.0)).unwrap();
    // J⁻¹ = [[0, 10/3], [−5, −10/3]]: K = 1000 J⁻ᵀ J⁻¹.
    let inv = Matrix2::new(0.0, 10.0 / 3.0, -5.0, -10.0 / 3.0);
    let want: SMatrix<f64, 2, 2> = inv.transpose() * inv * 1000.0;
    assert!((k - want).amax() < 1e-9);
    assert!((k[(0, 0)] - 25000.0).abs() < 1e-9 && (k[(1, 1)] - 22222.222222222223).abs() < 1e-9);
}
